//! Particles out of a recorded PointCloud2, found by field name (`x`, `y`, `z`, and `vorticity`
//! and `kind` if present), so clouds of other layouts than the node's render too.

use crate::ros::msgs::{from_cdr, PointCloud2, PointField};
use anyhow::{bail, Context};

/// One particle as the renderer needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    /// m, world axes.
    pub position: [f32; 3],
    /// |ω|, 1/s (0 when the cloud has no `vorticity` field).
    pub omega: f32,
    /// The node's `kind` field (0 when absent).
    pub kind: u32,
}

fn float_field(cloud: &PointCloud2, name: &str) -> Option<usize> {
    cloud
        .fields
        .iter()
        .find(|f| f.name == name && f.datatype == PointField::FLOAT32)
        .map(|f| f.offset as usize)
}

/// Decodes a CDR-encoded PointCloud2 into particles. Points with a non-finite position are
/// dropped. `what` names the message in errors (bag, topic, time).
pub fn decode(cdr: &[u8], what: &dyn Fn() -> String) -> anyhow::Result<Vec<Particle>> {
    let cloud: PointCloud2 =
        from_cdr(cdr).with_context(|| format!("{}: not a PointCloud2", what()))?;
    if cloud.is_bigendian {
        bail!("{}: big-endian clouds are not supported", what());
    }
    let (Some(x), Some(y), Some(z)) = (
        float_field(&cloud, "x"),
        float_field(&cloud, "y"),
        float_field(&cloud, "z"),
    ) else {
        bail!("{}: the cloud has no FLOAT32 fields x, y and z", what());
    };
    let vort = float_field(&cloud, "vorticity");
    let kind = cloud
        .fields
        .iter()
        .find(|f| f.name == "kind" && f.datatype == PointField::UINT32)
        .map(|f| f.offset as usize);
    let step = cloud.point_step as usize;
    let n = (cloud.width as usize) * (cloud.height.max(1) as usize);
    let need = [Some(x), Some(y), Some(z), vort, kind]
        .iter()
        .flatten()
        .map(|o| o + 4)
        .max()
        .unwrap_or(12);
    if step < need || cloud.data.len() < n * step {
        bail!(
            "{}: point_step {step} and {} bytes do not hold {n} points",
            what(),
            cloud.data.len()
        );
    }
    let mut out = Vec::with_capacity(n);
    for p in cloud.data.chunks_exact(step).take(n) {
        let f = |o: usize| f32::from_le_bytes([p[o], p[o + 1], p[o + 2], p[o + 3]]);
        let position = [f(x), f(y), f(z)];
        if position.iter().any(|v| !v.is_finite()) {
            continue;
        }
        out.push(Particle {
            position,
            omega: vort.map_or(0.0, |o| f(o).abs()),
            kind: kind.map_or(0, |o| {
                u32::from_le_bytes([p[o], p[o + 1], p[o + 2], p[o + 3]])
            }),
        });
    }
    Ok(out)
}
