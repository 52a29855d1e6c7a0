//! The rules for commands from outside, kept apart from DDS so they are tested
//! directly: which messages are accepted, and over what span a target is reached.
//!
//! - A stamp older than the last accepted one on the same topic is dropped.
//! - Otherwise stamps only set the spacing of interpolation between consecutive messages; they
//!   are never compared with the simulation clock, and stamp 0 means "now".
//! - A NaN, a quaternion off unit length by more than 1e-3 (smaller errors are normalised), or a
//!   frame other than the world frame (an empty frame_id is the world frame) is rejected; the body
//!   keeps its last good target.

use super::msgs::{Pose, Time};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::fmt;
use std::time::{Duration, Instant};

/// Largest accepted deviation of a commanded quaternion's norm from 1.
pub const QUATERNION_TOLERANCE: f64 = 1e-3;

#[derive(Clone, Debug, PartialEq)]
pub enum Reject {
    NotFinite,
    Quaternion { norm: f64 },
    Frame { got: String, expected: String },
    OutOfOrder { stamp: f64, last: f64 },
    UnknownJoint(String),
    Lengths { names: usize, positions: usize },
}

impl fmt::Display for Reject {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reject::NotFinite => write!(f, "a value is NaN or infinite; message rejected"),
            Reject::Quaternion { norm } => write!(
                f,
                "orientation quaternion has norm {norm:.6} (more than {QUATERNION_TOLERANCE} off unit length); message rejected"
            ),
            Reject::Frame { got, expected } => write!(
                f,
                "frame_id '{got}' is not the world frame '{expected}'; message rejected"
            ),
            Reject::OutOfOrder { stamp, last } => write!(
                f,
                "stamp {stamp:.9} s is older than the last accepted {last:.9} s; message dropped"
            ),
            Reject::UnknownJoint(j) => write!(f, "no joint named '{j}' in the scene; ignored"),
            Reject::Lengths { names, positions } => write!(
                f,
                "{names} names but {positions} positions; message rejected"
            ),
        }
    }
}

/// Checks a frame id against the world frame.
pub fn check_frame(frame_id: &str, world_frame: &str) -> Result<(), Reject> {
    let f = frame_id.strip_prefix('/').unwrap_or(frame_id);
    if f.is_empty() || f == world_frame {
        Ok(())
    } else {
        Err(Reject::Frame {
            got: frame_id.to_string(),
            expected: world_frame.to_string(),
        })
    }
}

/// A pose message as an isometry: finite, quaternion normalised when within tolerance.
pub fn pose_to_isometry(p: &Pose) -> Result<Isometry3<f64>, Reject> {
    let (t, q) = (&p.position, &p.orientation);
    let vals = [t.x, t.y, t.z, q.x, q.y, q.z, q.w];
    if vals.iter().any(|v| !v.is_finite()) {
        return Err(Reject::NotFinite);
    }
    let quat = Quaternion::new(q.w, q.x, q.y, q.z);
    let norm = quat.norm();
    if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(Reject::Quaternion { norm });
    }
    Ok(Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::from_quaternion(quat),
    ))
}

/// A finite vector from a message.
pub fn finite_vector(v: &super::msgs::Vector3) -> Result<Vector3<f64>, Reject> {
    if [v.x, v.y, v.z].iter().all(|c| c.is_finite()) {
        Ok(Vector3::new(v.x, v.y, v.z))
    } else {
        Err(Reject::NotFinite)
    }
}

/// Per topic: the last accepted stamp, for ordering and interpolation spans.
#[derive(Clone, Debug, Default)]
pub struct StampOrder {
    last: Option<Time>,
}

impl StampOrder {
    /// Accepts `stamp` and returns the span (s) over which its target should be reached, or
    /// rejects it as out of order. Stamp 0 means "now": span 0 and no effect on ordering.
    pub fn accept(&mut self, stamp: Time) -> Result<f64, Reject> {
        if stamp.is_zero() {
            return Ok(0.0);
        }
        let span = match self.last {
            Some(last) if stamp.as_nanos() < last.as_nanos() => {
                return Err(Reject::OutOfOrder {
                    stamp: stamp.as_secs(),
                    last: last.as_secs(),
                })
            }
            Some(last) => (stamp.as_nanos() - last.as_nanos()) as f64 * 1e-9,
            None => 0.0,
        };
        self.last = Some(stamp);
        Ok(span)
    }

    pub fn reset(&mut self) {
        self.last = None;
    }
}

/// Warnings at most once per `period` per key, counting what was held back.
pub struct RateLimitedLog {
    period: Duration,
    last: BTreeMap<String, (Instant, u64)>,
}

impl RateLimitedLog {
    pub fn new(period: Duration) -> Self {
        RateLimitedLog {
            period,
            last: BTreeMap::new(),
        }
    }

    /// The line to print for this warning now, or `None` when it is held back.
    pub fn warn(&mut self, key: &str, message: &str) -> Option<String> {
        let now = Instant::now();
        match self.last.get_mut(key) {
            Some((t, held)) if now.duration_since(*t) < self.period => {
                *held += 1;
                None
            }
            Some((t, held)) => {
                let line = if *held > 0 {
                    format!("{message} ({held} more since the last warning)")
                } else {
                    message.to_string()
                };
                *t = now;
                *held = 0;
                Some(line)
            }
            None => {
                self.last.insert(key.to_string(), (now, 0));
                Some(message.to_string())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::msgs::{Point, Quaternion as Q};
    use super::*;

    fn pose(x: f64, q: [f64; 4]) -> Pose {
        Pose {
            position: Point { x, y: 0.0, z: 0.0 },
            orientation: Q {
                x: q[0],
                y: q[1],
                z: q[2],
                w: q[3],
            },
        }
    }

    #[test]
    fn poses_are_checked() {
        assert!(pose_to_isometry(&pose(1.0, [0.0, 0.0, 0.0, 1.0])).is_ok());
        // Within tolerance: normalised.
        let p = pose_to_isometry(&pose(1.0, [0.0, 0.0, 0.0, 1.0005])).unwrap();
        assert!((p.rotation.quaternion().norm() - 1.0).abs() < 1e-12);
        assert!(matches!(
            pose_to_isometry(&pose(1.0, [0.0, 0.0, 0.0, 1.01])),
            Err(Reject::Quaternion { .. })
        ));
        assert_eq!(
            pose_to_isometry(&pose(f64::NAN, [0.0, 0.0, 0.0, 1.0])),
            Err(Reject::NotFinite)
        );
        assert!(check_frame("", "world").is_ok());
        assert!(check_frame("world", "world").is_ok());
        assert!(check_frame("map", "world").is_err());
    }

    #[test]
    fn stamps_order_and_span() {
        let mut s = StampOrder::default();
        let t = |sec: i32, nanosec: u32| Time { sec, nanosec };
        assert_eq!(s.accept(t(10, 0)), Ok(0.0));
        assert!((s.accept(t(10, 500_000_000)).unwrap() - 0.5).abs() < 1e-12);
        assert!(matches!(s.accept(t(10, 0)), Err(Reject::OutOfOrder { .. })));
        assert_eq!(s.accept(t(0, 0)), Ok(0.0));
        assert!((s.accept(t(11, 0)).unwrap() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn warnings_are_rate_limited() {
        let mut log = RateLimitedLog::new(Duration::from_secs(3600));
        assert!(log.warn("a", "x").is_some());
        assert!(log.warn("a", "x").is_none());
        assert!(log.warn("b", "x").is_some());
    }
}
