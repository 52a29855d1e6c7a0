//! Packing particles into sensor_msgs/PointCloud2 with the node's fixed layout:
//! little-endian, point_step 32, `x y z speed vorticity density lifetime` FLOAT32 at 0..24 and
//! `kind` UINT32 at 28. Fields of a stage that is off are present and 0.

use super::msgs::{Header, PointCloud2, PointField};
use rayon::prelude::*;

pub const POINT_STEP: usize = 32;

/// Particle kinds in the `kind` field.
pub const KIND_FLUID: u32 = 0;
pub const KIND_BOUNDARY_LAYER: u32 = 1;
pub const KIND_VORTEX: u32 = 2;
pub const KIND_SOLID: u32 = 3;

/// One point, in world axes (2D scenes: (x, 0, z)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CloudPoint {
    pub position: [f32; 3],
    pub speed: f32,
    pub vorticity: f32,
    pub density: f32,
    pub lifetime: f32,
    pub kind: u32,
}

pub fn fields() -> Vec<PointField> {
    let f = |name: &str, offset: u32, datatype: u8| PointField {
        name: name.to_string(),
        offset,
        datatype,
        count: 1,
    };
    vec![
        f("x", 0, PointField::FLOAT32),
        f("y", 4, PointField::FLOAT32),
        f("z", 8, PointField::FLOAT32),
        f("speed", 12, PointField::FLOAT32),
        f("vorticity", 16, PointField::FLOAT32),
        f("density", 20, PointField::FLOAT32),
        f("lifetime", 24, PointField::FLOAT32),
        f("kind", 28, PointField::UINT32),
    ]
}

fn write(p: &CloudPoint, out: &mut [u8]) {
    let vals = [
        p.position[0],
        p.position[1],
        p.position[2],
        p.speed,
        p.vorticity,
        p.density,
        p.lifetime,
    ];
    for (k, v) in vals.iter().enumerate() {
        out[4 * k..4 * k + 4].copy_from_slice(&v.to_le_bytes());
    }
    out[28..32].copy_from_slice(&p.kind.to_le_bytes());
}

/// Fills `cloud` with `count` points, point `k` given by `point(k)`, in parallel. Reuses the
/// message's buffers, so a steady stream allocates nothing after the first cloud.
pub fn fill<F>(cloud: &mut PointCloud2, header: Header, count: usize, point: F)
where
    F: Fn(usize) -> CloudPoint + Sync,
{
    cloud.header = header;
    cloud.height = 1;
    cloud.width = count as u32;
    if cloud.fields.is_empty() {
        cloud.fields = fields();
    }
    cloud.is_bigendian = false;
    cloud.point_step = POINT_STEP as u32;
    cloud.row_step = (POINT_STEP * count) as u32;
    cloud.is_dense = true;
    cloud.data.resize(POINT_STEP * count, 0);
    cloud
        .data
        .par_chunks_mut(POINT_STEP * 1024)
        .enumerate()
        .for_each(|(c, chunk)| {
            for (k, out) in chunk.chunks_exact_mut(POINT_STEP).enumerate() {
                write(&point(c * 1024 + k), out);
            }
        });
}

/// Reads point `k` back (tests and tools).
pub fn read(cloud: &PointCloud2, k: usize) -> CloudPoint {
    let b = &cloud.data[k * POINT_STEP..(k + 1) * POINT_STEP];
    let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    CloudPoint {
        position: [f(0), f(4), f(8)],
        speed: f(12),
        vorticity: f(16),
        density: f(20),
        lifetime: f(24),
        kind: u32::from_le_bytes([b[28], b[29], b[30], b[31]]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_round_trips() {
        let mut c = PointCloud2::default();
        fill(&mut c, Header::default(), 3000, |k| CloudPoint {
            position: [k as f32, 0.5, -1.0],
            speed: 2.0,
            vorticity: 0.0,
            density: 1000.0,
            lifetime: 0.0,
            kind: (k % 4) as u32,
        });
        assert_eq!(c.data.len(), 32 * 3000);
        assert_eq!(c.row_step, 32 * 3000);
        assert_eq!(c.fields.len(), 8);
        assert_eq!(c.fields[7].name, "kind");
        assert_eq!(c.fields[7].offset, 28);
        assert_eq!(c.fields[7].datatype, PointField::UINT32);
        let p = read(&c, 2047);
        assert_eq!(p.position, [2047.0, 0.5, -1.0]);
        assert_eq!(p.kind, 3);
        assert_eq!(p.density, 1000.0);
    }
}
