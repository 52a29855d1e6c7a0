//! The first pass over a bag: which topics hold the fluid and the bodies, when the fluid clouds
//! were recorded, how far the particles go and how strong |ω| gets. It fixes what every frame
//! shares — the camera, the colour scale, the particle size — before the first frame is drawn.

use super::points::{decode, Particle};
use crate::bag::for_each_message;
use anyhow::bail;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// The message type rendered.
pub const CLOUD_TYPE: &str = "sensor_msgs/msg/PointCloud2";

/// |ω| values kept from each cloud for the colour scale's percentile.
const OMEGA_SAMPLES_PER_CLOUD: usize = 4096;

/// Which topics to render; `None` finds them by name.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Topics {
    /// The fluid cloud; by default the PointCloud2 topic ending in `/points`.
    pub points: Option<String>,
    /// The body cloud; by default the PointCloud2 topic ending in `/solid_points` (optional).
    pub solid: Option<String>,
}

/// What the first pass learnt about one bag.
#[derive(Clone, Debug)]
pub struct BagSurvey {
    pub bag: PathBuf,
    pub points_topic: String,
    pub solid_topic: Option<String>,
    /// Log times (ns, simulated) of the fluid clouds inside the time window.
    pub fluid_times: Vec<u64>,
    /// Bounding box (m) of the fluid in the window and the bodies up to its end.
    pub min: [f32; 3],
    pub max: [f32; 3],
    /// A strided sample of |ω| (1/s) over the fluid clouds in the window.
    pub omega_samples: Vec<f32>,
    /// The first fluid cloud in the window (its spacing sizes the discs).
    pub first_cloud: Vec<Particle>,
    /// The first body cloud (its spacing sizes the body discs); empty without bodies.
    pub first_bodies: Vec<Particle>,
}

#[derive(Default)]
struct TopicAcc {
    times: Vec<u64>,
    min: [f32; 3],
    max: [f32; 3],
    samples: Vec<f32>,
    first: Option<Vec<Particle>>,
}

impl TopicAcc {
    fn add(&mut self, t: u64, particles: Vec<Particle>, sample: bool) {
        if self.times.is_empty() {
            self.min = [f32::INFINITY; 3];
            self.max = [f32::NEG_INFINITY; 3];
        }
        self.times.push(t);
        for p in &particles {
            for k in 0..3 {
                self.min[k] = self.min[k].min(p.position[k]);
                self.max[k] = self.max[k].max(p.position[k]);
            }
        }
        if sample {
            let stride = particles.len().div_ceil(OMEGA_SAMPLES_PER_CLOUD).max(1);
            self.samples
                .extend(particles.iter().step_by(stride).map(|p| p.omega));
        }
        if self.first.is_none() {
            self.first = Some(particles);
        }
    }
}

fn is_points(topic: &str) -> bool {
    topic == "points" || topic.ends_with("/points")
}

fn is_solid(topic: &str) -> bool {
    topic == "solid_points" || topic.ends_with("/solid_points")
}

fn list(topics: &BTreeMap<String, String>) -> String {
    if topics.is_empty() {
        return "none".into();
    }
    topics
        .iter()
        .map(|(t, ty)| format!("{t} ({ty})"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads `bag` once. `window` is the simulated-time range (ns) of the frames; bodies recorded
/// before it count too, since a frame shows the latest body cloud.
pub fn survey(bag: &Path, topics: &Topics, window: (u64, u64)) -> anyhow::Result<BagSurvey> {
    let mut all: BTreeMap<String, String> = BTreeMap::new();
    let mut accs: HashMap<String, TopicAcc> = HashMap::new();
    let wants_points = |t: &str| match &topics.points {
        Some(p) => t == p,
        None => is_points(t),
    };
    let wants_solid = |t: &str| match &topics.solid {
        Some(s) => t == s,
        None => is_solid(t),
    };
    for_each_message(bag, |m| {
        all.entry(m.topic.clone())
            .or_insert_with(|| m.type_name.clone());
        if m.type_name != CLOUD_TYPE || m.log_time > window.1 {
            return Ok(());
        }
        let points = wants_points(&m.topic) && m.log_time >= window.0;
        if !points && !wants_solid(&m.topic) {
            return Ok(());
        }
        let what = || {
            format!(
                "{}: {} at t = {:.6} s",
                bag.display(),
                m.topic,
                m.log_time as f64 * 1e-9
            )
        };
        let particles = decode(&m.data, &what)?;
        accs.entry(m.topic.clone())
            .or_default()
            .add(m.log_time, particles, points);
        Ok(())
    })?;
    let clouds: BTreeMap<String, String> = all
        .iter()
        .filter(|(_, ty)| *ty == CLOUD_TYPE)
        .map(|(t, ty)| (t.clone(), ty.clone()))
        .collect();
    let points_topic = match &topics.points {
        Some(p) if clouds.contains_key(p) => p.clone(),
        Some(p) => bail!(
            "no {CLOUD_TYPE} messages on {p} in {}; topics with messages: {}",
            bag.display(),
            list(&all)
        ),
        None => {
            let found: Vec<&String> = clouds.keys().filter(|t| is_points(t)).collect();
            match found.as_slice() {
                [one] => (*one).clone(),
                [] => bail!(
                    "no {CLOUD_TYPE} messages on a topic ending in /points in {}; topics with messages: {}; name one with --points-topic",
                    bag.display(),
                    list(&all)
                ),
                many => bail!(
                    "{} has several {CLOUD_TYPE} topics ending in /points ({}); choose one with --points-topic",
                    bag.display(),
                    many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                ),
            }
        }
    };
    let solid_topic = match &topics.solid {
        Some(s) if clouds.contains_key(s) => Some(s.clone()),
        Some(s) => bail!(
            "no {CLOUD_TYPE} messages on {s} in {}; topics with messages: {}",
            bag.display(),
            list(&all)
        ),
        // Several candidates: the one in the fluid topic's namespace, else none (a warning-free
        // picture of the fluid alone beats a guess).
        None => {
            let prefix = points_topic.strip_suffix("points").unwrap_or("");
            let found: Vec<&String> = clouds.keys().filter(|t| is_solid(t)).collect();
            match found.as_slice() {
                [one] => Some((*one).clone()),
                many => many
                    .iter()
                    .find(|t| t.strip_suffix("solid_points") == Some(prefix))
                    .map(|t| (*t).clone()),
            }
        }
    };
    let Some(fluid) = accs.remove(&points_topic) else {
        bail!(
            "no message on {points_topic} in {} within the time window {:.3}..{:.3} s",
            bag.display(),
            window.0 as f64 * 1e-9,
            window.1 as f64 * 1e-9
        );
    };
    let (mut min, mut max) = (fluid.min, fluid.max);
    let solid = solid_topic.as_ref().and_then(|s| accs.remove(s));
    if let Some(s) = &solid {
        for k in 0..3 {
            min[k] = min[k].min(s.min[k]);
            max[k] = max[k].max(s.max[k]);
        }
    }
    if min.iter().chain(&max).any(|v| !v.is_finite()) {
        bail!(
            "the clouds on {points_topic} in {} have no points within the time window",
            bag.display()
        );
    }
    Ok(BagSurvey {
        bag: bag.to_path_buf(),
        points_topic,
        solid_topic,
        fluid_times: fluid.times,
        min,
        max,
        omega_samples: fluid.samples,
        first_cloud: fluid.first.unwrap_or_default(),
        first_bodies: solid.and_then(|s| s.first).unwrap_or_default(),
    })
}

/// The `q`-quantile (0..1) of `values`; `None` if empty.
pub fn quantile(values: &[f32], q: f64) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    let k = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    let (_, x, _) = v.select_nth_unstable_by(k, f32::total_cmp);
    Some(*x)
}

/// The median nearest-neighbour distance (m) of `points`, from at most 1000 of them, or `None`
/// with fewer than two points. A hash grid keeps it linear: the cell size comes from the
/// occupied volume, which is refined twice from the bounding box's guess.
pub fn median_spacing(points: &[Particle]) -> Option<f32> {
    if points.len() < 2 {
        return None;
    }
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p.position[k]);
            hi[k] = hi[k].max(p.position[k]);
        }
    }
    let ext: Vec<f64> = (0..3).map(|k| (hi[k] - lo[k]) as f64).collect();
    let big = ext.iter().cloned().fold(0.0, f64::max);
    if big <= 0.0 {
        return None;
    }
    // Flat axes (a 2D scene's y) do not count as dimensions.
    let dims: Vec<f64> = ext.iter().cloned().filter(|e| *e > 1e-6 * big).collect();
    let d = dims.len() as f64;
    let n = points.len() as f64;
    let mut s = (dims.iter().product::<f64>() / n).powf(1.0 / d);
    let cell_of = |p: &Particle, c: f64| -> [i64; 3] {
        std::array::from_fn(|k| ((p.position[k] - lo[k]) as f64 / c).floor() as i64)
    };
    for _ in 0..2 {
        let c = 2.0 * s;
        let occupied: std::collections::HashSet<[i64; 3]> =
            points.iter().map(|p| cell_of(p, c)).collect();
        s = (occupied.len() as f64 * c.powf(d) / n).powf(1.0 / d);
    }
    let c = 2.0 * s;
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(cell_of(p, c)).or_default().push(i as u32);
    }
    let stride = points.len().div_ceil(1000).max(1);
    let mut nearest: Vec<f32> = Vec::new();
    for i in (0..points.len()).step_by(stride) {
        let p = &points[i];
        let home = cell_of(p, c);
        let mut best = f32::INFINITY;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [home[0] + dx, home[1] + dy, home[2] + dz];
                    for &j in grid.get(&key).into_iter().flatten() {
                        if j as usize == i {
                            continue;
                        }
                        let q = &points[j as usize];
                        let r2: f32 = (0..3)
                            .map(|k| (p.position[k] - q.position[k]).powi(2))
                            .sum();
                        if r2 > 0.0 {
                            best = best.min(r2);
                        }
                    }
                }
            }
        }
        if best.is_finite() {
            nearest.push(best.sqrt());
        }
    }
    quantile(&nearest, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f32, y: f32, z: f32) -> Particle {
        Particle {
            position: [x, y, z],
            omega: 0.0,
            kind: 0,
        }
    }

    #[test]
    fn spacing_of_a_lattice_in_a_mostly_empty_box() {
        // A 2D block of 40×30 at 0.01 m in the x–z plane, plus one stray point far away.
        let mut pts: Vec<Particle> = (0..1200)
            .map(|k| at((k % 40) as f32 * 0.01, 0.0, (k / 40) as f32 * 0.01))
            .collect();
        pts.push(at(5.0, 0.0, 3.0));
        let s = median_spacing(&pts).unwrap();
        assert!((s - 0.01).abs() < 1e-4, "spacing {s}");
        // And in 3D.
        let pts: Vec<Particle> = (0..1000)
            .map(|k| {
                at(
                    (k % 10) as f32 * 0.02,
                    ((k / 10) % 10) as f32 * 0.02,
                    (k / 100) as f32 * 0.02,
                )
            })
            .collect();
        let s = median_spacing(&pts).unwrap();
        assert!((s - 0.02).abs() < 2e-4, "spacing {s}");
    }

    #[test]
    fn quantiles() {
        let v: Vec<f32> = (0..=100).map(|k| k as f32).collect();
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&v, 0.0), Some(0.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
