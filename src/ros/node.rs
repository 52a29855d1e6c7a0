//! The node's loop: inputs → rig targets → one world step → outputs, paced to the wall clock.
//! Every header.stamp is the simulated time of the step that produced it, the time /clock says.

use super::bridge::{from_ros, Bridge, BridgeOptions};
use super::cloud::{self, CloudPoint, KIND_FLUID, KIND_SOLID};
use super::foxglove::Foxglove;
use super::inputs::{
    check_frame, finite_vector, pose_to_isometry, RateLimitedLog, Reject, StampOrder,
};
use super::lowpass::WrenchFilter;
use super::msgs::*;
use super::param_table::NodeConfig;
use super::record::Recorder;
use super::replay::{Input, InputTopics, Replay};
use crate::scene::{build_dim, Scene};
use crate::sim::axes::from_sim;
use crate::sim::bodies::{BodyKind, Drive};
use crate::sim::probes::ProbeAnchor;
use crate::sim::world::World;
use anyhow::anyhow;
use nalgebra::{Isometry3, Vector3};
use ros2_client::dds::Publisher;
use ros2_client::ParameterValue;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What the loop reads: the node's parameters (validated upstream; the runtime-settable ones
/// change through the parameter services, checked against the same table), the run's length and
/// whether to print progress.
#[derive(Clone, Debug)]
pub struct RunSettings {
    pub params: NodeConfig,
    /// s of simulated time (`duration`, or the scene's); 0 = until stopped.
    pub duration: f64,
    /// Print progress once per wall second.
    pub progress: bool,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            params: NodeConfig::defaults(),
            duration: 0.0,
            progress: true,
        }
    }
}

impl RunSettings {
    /// Applies a runtime parameter change, validated by the parameter table; false when the name
    /// is not a runtime parameter or the value has the wrong type or is out of range.
    pub fn apply(&mut self, name: &str, v: &ParameterValue) -> bool {
        from_ros(v).is_some_and(|v| self.params.set(name, v).is_ok())
    }
}

/// What a run did, for the summary line.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    pub sim_time: f64,
    pub wall_time: f64,
    pub steps: u64,
    /// Per link: peak |force| (N) and |torque| (N·m) the fluid put on it.
    pub peak_wrench: Vec<(String, f64, f64)>,
    /// Time spent building and publishing messages, s.
    pub publish_time: f64,
    pub stopped_by_signal: bool,
    /// The recorded bag: its directory, messages per topic as written, and whether it finished
    /// cleanly (else the error).
    pub bag: Option<BagReport>,
    /// With `foxglove.enabled`: the time of each step and of its Foxglove work.
    pub foxglove: Option<FoxgloveTiming>,
}

/// Per step, the node's own timers: the wall time of the step with its outputs (pacing sleep
/// excluded) and the part of it spent on Foxglove (serializing and queueing), in s, and whether
/// the clouds went out in it.
#[derive(Clone, Debug, Default)]
pub struct FoxgloveTiming {
    pub steps: Vec<(f32, f32, bool)>,
}

impl FoxgloveTiming {
    /// (median step, median Foxglove work) in s over the steps `which` selects.
    pub fn medians(&self, which: impl Fn(bool) -> bool) -> Option<(f64, f64)> {
        let sel: Vec<&(f32, f32, bool)> = self.steps.iter().filter(|s| which(s.2)).collect();
        if sel.is_empty() {
            return None;
        }
        let median = |mut v: Vec<f32>| {
            v.sort_by(f32::total_cmp);
            v[v.len() / 2] as f64
        };
        Some((
            median(sel.iter().map(|s| s.0).collect()),
            median(sel.iter().map(|s| s.1).collect()),
        ))
    }

    /// Total Foxglove work over total step time: its share of the run.
    pub fn share(&self) -> f64 {
        let (step, work) = self
            .steps
            .iter()
            .fold((0.0, 0.0), |(a, b), s| (a + s.0 as f64, b + s.1 as f64));
        work / step.max(1e-12)
    }
}

#[derive(Clone, Debug)]
pub struct BagReport {
    pub dir: PathBuf,
    pub counts: BTreeMap<String, u64>,
    pub finished: Result<u64, String>,
}

/// Recording, replay and Foxglove for a run.
#[derive(Default)]
pub struct RunIo {
    pub recorder: Option<Recorder>,
    /// The Foxglove server, started (`foxglove.enabled`); its channels are made here.
    pub foxglove: Option<Foxglove>,
    /// `replay.bag` and `replay.offset`.
    pub replay: Option<(PathBuf, f64)>,
}

/// A periodic output at `rate` Hz of simulated time (0 = every step).
struct Ticker {
    next: f64,
}

impl Ticker {
    fn due(&mut self, t: f64, rate: f64) -> bool {
        if rate <= 0.0 {
            return true;
        }
        if t + 1e-12 >= self.next {
            let period = 1.0 / rate;
            self.next = ((t / period).floor() + 1.0) * period;
            true
        } else {
            false
        }
    }
}

fn vec3(v: &Vector3<f64>) -> super::msgs::Vector3 {
    super::msgs::Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn transform(p: &Isometry3<f64>) -> Transform {
    let q = p.rotation.quaternion();
    Transform {
        translation: vec3(&p.translation.vector),
        rotation: Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

/// Runs the node on `world` until `duration` or `stop`. `scene` and `file` rebuild the world on
/// `~/reset`.
pub fn run<const D: usize>(
    world: &mut World<D>,
    scene: &Scene,
    file: &str,
    settings: &mut RunSettings,
    options: &BridgeOptions,
    io: RunIo,
    stop: Arc<AtomicBool>,
) -> anyhow::Result<Summary> {
    let mut bridge = Bridge::new(options)?;
    let RunIo {
        mut recorder,
        mut foxglove,
        replay,
    } = io;
    let setup = (|| {
        if let Some(r) = recorder.as_mut() {
            r.register(&bridge.topics)?;
        }
        if let Some(f) = foxglove.as_mut() {
            f.register(&bridge.topics)?;
        }
        replay
            .map(|(path, offset)| {
                let pose_links: Vec<String> = bridge
                    .poses
                    .iter()
                    .map(|(t, _)| link_of(t).to_string())
                    .collect();
                let poses: Vec<String> = bridge.poses.iter().map(|p| p.0.clone()).collect();
                let wrench_cmds: Vec<String> =
                    bridge.wrench_cmds.iter().map(|p| p.0.clone()).collect();
                Replay::load(
                    &path,
                    offset,
                    &InputTopics {
                        joint_states: &bridge.joint_states.0,
                        poses: &poses,
                        wrench_cmds: &wrench_cmds,
                        tf: &bridge.names.tf,
                        pose_links: &pose_links,
                    },
                )
            })
            .transpose()
    })();
    let result = setup.and_then(|mut replay| {
        if let Some(r) = &replay {
            let what: Vec<String> = r.counts.iter().map(|(t, n)| format!("{t} ({n})")).collect();
            eprintln!(
                "fluid_node: replaying {} as input: {}; live inputs are ignored",
                r.remaining(),
                what.join(", ")
            );
        }
        run_loop(
            world,
            scene,
            file,
            settings,
            &mut bridge,
            &mut Sinks {
                rec: &mut recorder,
                fox: &mut foxglove,
            },
            replay.as_mut(),
            &stop,
        )
    });
    bridge.shutdown();
    if let Some(f) = foxglove {
        f.shutdown();
    }
    // The bag is finished whatever ended the run: the end of duration, a signal or an error.
    let report = recorder.map(|r| BagReport {
        dir: r.dir().to_path_buf(),
        counts: r.counts().clone(),
        finished: r
            .finish()
            .map(|s| s.message_count())
            .map_err(|e| format!("{e:#}")),
    });
    match result {
        Ok(mut s) => {
            s.bag = report;
            Ok(s)
        }
        Err(e) => {
            if let Some(r) = report {
                eprintln!("fluid_node: bag {} closed after the error", r.dir.display());
            }
            Err(e)
        }
    }
}

/// ".../<link>/pose" → link.
fn link_of(topic: &str) -> &str {
    let mut parts = topic.rsplit('/');
    parts.next();
    parts.next().unwrap_or("")
}

/// Where outputs go besides DDS.
struct Sinks<'a> {
    rec: &'a mut Option<Recorder>,
    fox: &'a mut Option<Foxglove>,
}

/// Publishes `m`, records the same message and sends it to Foxglove.
fn emit<M: ros2_client::Message + Serialize>(
    p: &Publisher<M>,
    topic: &str,
    out: &mut Sinks,
    t: f64,
    m: M,
) {
    if let Some(r) = out.rec.as_mut() {
        r.record(topic, t, &m);
    }
    if let Some(f) = out.fox.as_mut() {
        f.publish(topic, t, &m);
    }
    let _ = p.publish(m);
}

struct Inputs {
    joint_order: StampOrder,
    pose_order: Vec<StampOrder>,
    wrench_order: Vec<StampOrder>,
    /// Joint name → rig index.
    joint_rig: BTreeMap<String, usize>,
    /// Pose topic index → rig index; wrench command topic index → body index.
    pose_rig: Vec<usize>,
    wrench_body: Vec<usize>,
    log: RateLimitedLog,
}

#[allow(clippy::too_many_arguments)]
fn run_loop<const D: usize>(
    w: &mut World<D>,
    scene: &Scene,
    file: &str,
    s: &mut RunSettings,
    bridge: &mut Bridge,
    out: &mut Sinks,
    mut replay: Option<&mut Replay>,
    stop: &AtomicBool,
) -> anyhow::Result<Summary> {
    let mut inputs = index_inputs(w, bridge);
    let mut summary = Summary {
        peak_wrench: w
            .bodies
            .list
            .iter()
            .map(|b| (b.name.clone(), 0.0, 0.0))
            .collect(),
        foxglove: out.fox.as_ref().map(|_| FoxgloveTiming::default()),
        ..Default::default()
    };
    publish_latched(w, s, bridge, out);
    let (mut cloud_tick, mut tf_tick, mut wrench_tick) = (
        Ticker { next: 0.0 },
        Ticker { next: 0.0 },
        Ticker { next: 0.0 },
    );
    let mut fluid_cloud = PointCloud2::default();
    let mut solid_cloud = PointCloud2::default();
    let start = Instant::now();
    // Pacing restarts from here after a pause or a reset, so the node never races to catch up.
    let (mut pace_wall, mut pace_sim) = (Instant::now(), w.time());
    let mut last_progress = Instant::now();
    // Solves that stopped at the iteration limit short of eta, reported at most once a second.
    let (mut unconverged, mut last_unconverged_error) = (0u64, 0.0 as crate::sim::Real);
    let mut last_warning: Option<Instant> = None;
    let mut paused = false;
    // Output at t = 0 so subscribers see the initial state.
    let ambient = scene.ambient_pressure;
    // The published wrench, low-passed when `wrench_lowpass_hz` asks (the bag records it too).
    let mut filter = WrenchFilter::default();
    filter.update(link_wrenches(w), 0.0, 0.0);
    publish_step(
        w,
        (s, ambient, &filter),
        bridge,
        out,
        &mut fluid_cloud,
        &mut solid_cloud,
        [true; 3],
    );
    if let Some(f) = out.fox.as_mut() {
        f.take_busy();
    }
    let mut ignored_live = false;
    loop {
        if let Some(r) = out.rec.as_mut() {
            r.tick();
        }
        if stop.load(Ordering::Relaxed) {
            summary.stopped_by_signal = true;
            break;
        }
        if s.duration > 0.0 && w.time() >= s.duration - 1e-9 {
            break;
        }
        // Services and runtime parameters.
        while let Ok(Some((id, _))) = bridge.reset.receive_request() {
            if let Some(r) = out.rec.as_mut() {
                r.restarted(w.time());
            }
            *w = build_dim::<D>(scene, file).map_err(|e| anyhow!("~/reset: {e}"))?;
            inputs = index_inputs(w, bridge);
            filter.clear();
            filter.update(link_wrenches(w), 0.0, 0.0);
            (cloud_tick, tf_tick, wrench_tick) = (
                Ticker { next: 0.0 },
                Ticker { next: 0.0 },
                Ticker { next: 0.0 },
            );
            (pace_wall, pace_sim) = (Instant::now(), 0.0);
            eprintln!("fluid_node: reset to t = 0");
            let _ = bridge.reset.send_response(
                id,
                TriggerResponse {
                    success: true,
                    message: "scene rebuilt at t = 0".into(),
                },
            );
        }
        while let Ok(Some((id, req))) = bridge.pause.receive_request() {
            paused = req.data;
            eprintln!(
                "fluid_node: {}",
                if paused {
                    "paused (~/pause)"
                } else {
                    "resumed (~/pause)"
                }
            );
            (pace_wall, pace_sim) = (Instant::now(), w.time());
            let _ = bridge.pause.send_response(
                id,
                TriggerResponse {
                    success: true,
                    message: if paused { "paused" } else { "running" }.into(),
                },
            );
        }
        while let Ok((name, value)) = bridge.parameter_changes.try_recv() {
            let before = format!("{:?}", s.params.value(&name));
            if s.apply(&name, &value) && format!("{:?}", s.params.value(&name)) != before {
                eprintln!("fluid_node: parameter {name} set to {value:?}");
                (pace_wall, pace_sim) = (Instant::now(), w.time());
            }
        }
        // ros2-client takes any Boolean for its built-in use_sim_time without asking the
        // validator. Setting it at runtime changes nothing here: the loop never reads the node's
        // clock, it publishes /clock from the simulation. (Reading the parameter from this loop
        // each step stalled it behind the spinner's parameter service; measured.)
        if paused {
            std::thread::sleep(Duration::from_millis(10));
            continue;
        }
        let step_start = Instant::now();
        let t = w.time();
        let live = live_inputs(bridge);
        let received = match replay.as_deref_mut() {
            Some(r) => {
                if !live.is_empty() && !ignored_live {
                    eprintln!(
                        "fluid_node: replaying a bag: live input on {} ignored (and not recorded)",
                        live[0].0
                    );
                    ignored_live = true;
                }
                r.due(t)
            }
            None => live,
        };
        for (topic, input) in received {
            if let Some(r) = out.rec.as_mut() {
                match &input {
                    Input::Joint(m) => r.record(&topic, t, m),
                    Input::Pose(_, m) if topic != bridge.names.tf => r.record(&topic, t, m),
                    Input::WrenchCmd(_, m) => r.record(&topic, t, m),
                    Input::Pose(..) => {}
                }
            }
            apply_input(w, s, &mut inputs, &topic, input, t);
        }
        let dt = w.next_dt() as f64;
        {
            let bodies = &mut w.bodies;
            for (ri, rig) in bodies.rigs.iter_mut().enumerate() {
                let r = rig.drive(&mut bodies.list, t, dt, s.params.pose_speed_limit);
                if r.clamped {
                    let pose_topic = bridge
                        .poses
                        .iter()
                        .zip(&inputs.pose_rig)
                        .find(|(_, &i)| i == ri)
                        .map(|((t, _), _)| t.clone());
                    let topic = match pose_topic {
                        Some(t) if r.by_pose => t,
                        _ => bridge.joint_states.0.clone(),
                    };
                    if let Some(line) = inputs.log.warn(
                        &format!("clamp {topic}"),
                        &format!(
                            "{topic}: commanded motion of {:.2} m/s exceeds pose_speed_limit {:.2} m/s; moving toward the target at the limit",
                            r.requested_speed, s.params.pose_speed_limit
                        ),
                    ) {
                        eprintln!("fluid_node: warning: {line}");
                    }
                }
            }
        }
        let st = *w.step()?;
        filter.update(link_wrenches(w), st.dt as f64, s.params.wrench_lowpass_hz);
        for (b, peak) in w.bodies.list.iter().zip(summary.peak_wrench.iter_mut()) {
            peak.1 = peak.1.max(b.wrench.force.norm());
            peak.2 = peak.2.max(b.wrench.torque.norm());
        }
        let t = w.time();
        let p0 = Instant::now();
        let cloud = cloud_tick.due(t, s.params.cloud_rate);
        let tf = s.params.publish_tf && tf_tick.due(t, s.params.tf_rate);
        let wrench = wrench_tick.due(t, s.params.wrench_rate);
        publish_step(
            w,
            (s, ambient, &filter),
            bridge,
            out,
            &mut fluid_cloud,
            &mut solid_cloud,
            [cloud, tf, wrench],
        );
        summary.publish_time += p0.elapsed().as_secs_f64();
        if let (Some(f), Some(timing)) = (out.fox.as_mut(), summary.foxglove.as_mut()) {
            let busy = f.take_busy().as_secs_f32();
            timing
                .steps
                .push((step_start.elapsed().as_secs_f32(), busy, cloud));
        }
        if st.hit_max_iterations {
            unconverged += 1;
            last_unconverged_error = st.predicted_error;
        }
        if unconverged > 0 && last_warning.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
            warn_unconverged(w, unconverged, last_unconverged_error);
            unconverged = 0;
            last_warning = Some(Instant::now());
        }
        if s.progress && last_progress.elapsed() >= Duration::from_secs(1) {
            eprintln!(
                "t = {:.3} s  step {}  dt {:.2e} s  {} iterations  compression {:.5}  max speed {:.3} m/s  real-time factor {:.2}",
                st.time,
                st.step,
                st.dt,
                st.iterations,
                st.density_error_avg,
                st.max_speed,
                t / start.elapsed().as_secs_f64()
            );
            last_progress = Instant::now();
        }
        if s.params.real_time_factor > 0.0 {
            let due =
                pace_wall + Duration::from_secs_f64((t - pace_sim) / s.params.real_time_factor);
            let now = Instant::now();
            if due > now {
                // Sleep in slices so a signal is noticed promptly even at small factors.
                let mut left = due - now;
                while left > Duration::ZERO && !stop.load(Ordering::Relaxed) {
                    let slice = left.min(Duration::from_millis(50));
                    std::thread::sleep(slice);
                    left = left.saturating_sub(slice);
                }
            }
        }
    }
    // Solves since the last warning would otherwise go unreported.
    if unconverged > 0 {
        warn_unconverged(w, unconverged, last_unconverged_error);
    }
    summary.sim_time = w.time();
    summary.wall_time = start.elapsed().as_secs_f64();
    summary.steps = w.steps();
    Ok(summary)
}

fn warn_unconverged<const D: usize>(w: &World<D>, count: u64, last_error: crate::sim::Real) {
    eprintln!(
        "fluid_node: warning: {count} pressure solves stopped at solver.max_iterations = {} short of solver.eta = {} since the last warning; last mean compression {last_error:.5}",
        w.params.solve.max_iterations, w.params.solve.eta
    );
}

fn index_inputs<const D: usize>(w: &World<D>, bridge: &Bridge) -> Inputs {
    let mut joint_rig = BTreeMap::new();
    for (ri, rig) in w.bodies.rigs.iter().enumerate() {
        for j in &rig.joints {
            joint_rig.insert(j.clone(), ri);
        }
    }
    let pose_rig = bridge
        .poses
        .iter()
        .map(|(t, _)| {
            let l = link_of(t);
            w.bodies
                .rigs
                .iter()
                .position(|r| r.root_link == l)
                .unwrap_or(usize::MAX)
        })
        .collect();
    let wrench_body = bridge
        .wrench_cmds
        .iter()
        .map(|(t, _)| {
            let l = link_of(t);
            w.bodies
                .list
                .iter()
                .position(|b| b.name == l)
                .unwrap_or(usize::MAX)
        })
        .collect();
    Inputs {
        joint_order: StampOrder::default(),
        pose_order: vec![StampOrder::default(); bridge.poses.len()],
        wrench_order: vec![StampOrder::default(); bridge.wrench_cmds.len()],
        joint_rig,
        pose_rig,
        wrench_body,
        log: RateLimitedLog::new(Duration::from_secs(1)),
    }
}

fn warn(log: &mut RateLimitedLog, topic: &str, r: &Reject) {
    let key = format!("{topic} {:?}", std::mem::discriminant(r));
    if let Some(line) = log.warn(&key, &format!("{topic}: {r}")) {
        eprintln!("fluid_node: warning: {line}");
    }
}

/// Drains every live input topic, in a fixed order: joint states, poses, wrench commands.
fn live_inputs(bridge: &Bridge) -> Vec<(String, Input)> {
    let mut out = Vec::new();
    while let Ok(Some((m, _))) = bridge.joint_states.1.take() {
        out.push((bridge.joint_states.0.clone(), Input::Joint(m)));
    }
    for (k, (topic, sub)) in bridge.poses.iter().enumerate() {
        while let Ok(Some((m, _))) = sub.take() {
            out.push((topic.clone(), Input::Pose(k, m)));
        }
    }
    for (k, (topic, sub)) in bridge.wrench_cmds.iter().enumerate() {
        while let Ok(Some((m, _))) = sub.take() {
            out.push((topic.clone(), Input::WrenchCmd(k, m)));
        }
    }
    out
}

/// Turns one input message into a rig target or an applied wrench, or rejects it with a
/// warning naming `topic`.
fn apply_input<const D: usize>(
    w: &mut World<D>,
    s: &RunSettings,
    inp: &mut Inputs,
    topic: &str,
    input: Input,
    now: f64,
) {
    match input {
        Input::Joint(m) => {
            // JointState frames are conventionally empty or the robot's: only positions matter.
            if !m.position.is_empty() && m.position.len() != m.name.len() {
                let r = Reject::Lengths {
                    names: m.name.len(),
                    positions: m.position.len(),
                };
                return warn(&mut inp.log, topic, &r);
            }
            if m.position.iter().any(|p| !p.is_finite()) {
                return warn(&mut inp.log, topic, &Reject::NotFinite);
            }
            let span = match inp.joint_order.accept(m.header.stamp) {
                Ok(span) => span,
                Err(r) => return warn(&mut inp.log, topic, &r),
            };
            for (name, q) in m.name.iter().zip(&m.position) {
                match inp.joint_rig.get(name) {
                    Some(&ri) => w.bodies.rigs[ri].command_joint(name, *q, now, span),
                    None => warn(&mut inp.log, topic, &Reject::UnknownJoint(name.clone())),
                }
            }
        }
        Input::Pose(k, m) => {
            let pose = check_frame(&m.header.frame_id, &s.params.world_frame)
                .and_then(|_| pose_to_isometry(&m.pose));
            let pose = match pose {
                Ok(p) => p,
                Err(r) => return warn(&mut inp.log, topic, &r),
            };
            let span = match inp.pose_order[k].accept(m.header.stamp) {
                Ok(span) => span,
                Err(r) => return warn(&mut inp.log, topic, &r),
            };
            let ri = inp.pose_rig[k];
            if let Some(rig) = w.bodies.rigs.get_mut(ri) {
                if D == 2 && !crate::scene::planar(&pose) {
                    let r = Reject::Frame {
                        got: "a pose out of the x–z plane".into(),
                        expected: "y = 0, rotation about y (2D scene)".into(),
                    };
                    return warn(&mut inp.log, topic, &r);
                }
                rig.command_base(pose, now, span);
            }
        }
        Input::WrenchCmd(k, m) => {
            let Some(b) = w.bodies.list.get_mut(inp.wrench_body[k]) else {
                return;
            };
            let (f, tq) = match (
                finite_vector(&m.wrench.force),
                finite_vector(&m.wrench.torque),
            ) {
                (Ok(f), Ok(t)) => (f, t),
                _ => return warn(&mut inp.log, topic, &Reject::NotFinite),
            };
            if let Err(r) = inp.wrench_order[k].accept(m.header.stamp) {
                return warn(&mut inp.log, topic, &r);
            }
            // In the world frame or the link's own; torque about the link origin, as the
            // wrench the node publishes. The body takes world axes and torque about its COM.
            let frame = m.header.frame_id.trim_start_matches('/');
            let (f, tq) = if frame == b.name {
                (b.pose.rotation * f, b.pose.rotation * tq)
            } else if check_frame(frame, &s.params.world_frame).is_ok() {
                (f, tq)
            } else {
                let r = Reject::Frame {
                    got: frame.to_string(),
                    expected: format!("{} or {}", s.params.world_frame, b.name),
                };
                return warn(&mut inp.log, topic, &r);
            };
            let lever = b.com_world() - b.pose.translation.vector;
            b.applied_force = f;
            b.applied_torque = tq - lever.cross(&f);
        }
    }
}

/// Every body's wrench in its link frame (force, torque), as the node publishes it.
fn link_wrenches<const D: usize>(w: &World<D>) -> impl ExactSizeIterator<Item = [f64; 6]> + '_ {
    w.bodies.list.iter().map(|b| {
        let (f, t) = (&b.wrench.force_link, &b.wrench.torque_link);
        [f.x, f.y, f.z, t.x, t.y, t.z]
    })
}

/// A probe's frame: `probe_<name>`.
pub fn probe_frame(name: &str) -> String {
    format!("probe_{name}")
}

fn is_static(b: &crate::sim::bodies::Body) -> bool {
    b.kind == BodyKind::Kinematic && matches!(b.drive, Drive::Fixed)
}

/// /tf_static (the tank and fixed bodies, one message) and /robot_description, once: both are
/// transient local, so late subscribers get them.
fn publish_latched<const D: usize>(
    w: &World<D>,
    s: &RunSettings,
    bridge: &Bridge,
    out: &mut Sinks,
) {
    let t = w.time();
    let header = Header {
        stamp: Time::from_secs(w.time()),
        frame_id: s.params.world_frame.clone(),
    };
    let commanded: BTreeSet<&str> = w
        .bodies
        .rigs
        .iter()
        .flat_map(|r| {
            r.links
                .iter()
                .filter(|l| l.1.is_some())
                .map(|l| l.0.as_str())
        })
        .collect();
    let lo = from_sim::<D>(&w.domain.lo);
    let mut transforms = vec![TransformStamped {
        header: header.clone(),
        child_frame_id: "tank".into(),
        transform: transform(&Isometry3::translation(lo.x, lo.y, lo.z)),
    }];
    for b in &w.bodies.list {
        if is_static(b) && !commanded.contains(b.name.as_str()) {
            transforms.push(TransformStamped {
                header: header.clone(),
                child_frame_id: b.name.clone(),
                transform: transform(&b.pose),
            });
        }
    }
    // Each probe's frame, fixed to its link (which /tf moves) or to the tank.
    for p in w.probes() {
        let (parent, offset) = match p.anchor {
            ProbeAnchor::Link(k) => (w.bodies.list[k].name.clone(), p.offset),
            ProbeAnchor::Tank => ("tank".to_string(), p.offset - lo),
        };
        transforms.push(TransformStamped {
            header: Header {
                stamp: header.stamp,
                frame_id: parent,
            },
            child_frame_id: probe_frame(&p.name),
            transform: transform(&Isometry3::translation(offset.x, offset.y, offset.z)),
        });
    }
    let n = &bridge.names;
    emit(
        &bridge.tf_static,
        &n.tf_static,
        out,
        t,
        TfMessage { transforms },
    );
    if let Some(rig) = w.bodies.rigs.iter().find(|r| !r.urdf.is_empty()) {
        let m = StringMsg {
            data: rig.urdf.clone(),
        };
        emit(&bridge.robot_description, &n.robot_description, out, t, m);
    }
}

#[allow(clippy::too_many_arguments)]
fn publish_step<const D: usize>(
    w: &World<D>,
    (s, ambient, filter): (&RunSettings, f64, &WrenchFilter),
    bridge: &Bridge,
    out: &mut Sinks,
    fluid_cloud: &mut PointCloud2,
    solid_cloud: &mut PointCloud2,
    [cloud, tf, wrench]: [bool; 3],
) {
    let t = w.time();
    let n = &bridge.names;
    let stamp = Time::from_secs(t);
    let header = Header {
        stamp,
        frame_id: s.params.world_frame.clone(),
    };
    emit(&bridge.clock, &n.clock, out, t, Clock { clock: stamp });
    if wrench {
        let by_name: BTreeMap<&str, usize> = w
            .bodies
            .list
            .iter()
            .enumerate()
            .map(|(k, b)| (b.name.as_str(), k))
            .collect();
        for (topic, p) in &bridge.wrenches {
            let link = topic.rsplit('/').nth(1).unwrap_or("");
            let found = by_name
                .get(link)
                .and_then(|&k| filter.get(k).map(|f| (k, f)));
            if let Some((k, f)) = found {
                let m = WrenchStamped {
                    header: Header {
                        stamp,
                        frame_id: w.bodies.list[k].name.clone(),
                    },
                    wrench: Wrench {
                        force: vec3(&Vector3::new(f[0], f[1], f[2])),
                        torque: vec3(&Vector3::new(f[3], f[4], f[5])),
                    },
                };
                emit(p, topic, out, t, m);
            }
        }
        // Absolute pressure: the gauge reading over the ambient pressure above the surface.
        for ((topic, p), (probe, gauge)) in bridge
            .probes
            .iter()
            .zip(w.probes().iter().zip(w.probe_pressures()))
        {
            let m = FluidPressure {
                header: Header {
                    stamp,
                    frame_id: probe_frame(&probe.name),
                },
                fluid_pressure: ambient + gauge,
                variance: 0.0,
            };
            emit(p, topic, out, t, m);
        }
    }
    if tf {
        let mut transforms = Vec::new();
        let mut named = BTreeSet::new();
        for b in &w.bodies.list {
            named.insert(b.name.clone());
            if is_static(b) {
                continue;
            }
            transforms.push(TransformStamped {
                header: header.clone(),
                child_frame_id: b.name.clone(),
                transform: transform(&b.pose),
            });
        }
        // Links outside the fluid still move with their robot.
        for rig in &w.bodies.rigs {
            for ((name, _), pose) in rig.links.iter().zip(rig.link_poses()) {
                if !named.contains(name) {
                    transforms.push(TransformStamped {
                        header: header.clone(),
                        child_frame_id: name.clone(),
                        transform: transform(&pose),
                    });
                }
            }
        }
        if !transforms.is_empty() {
            emit(&bridge.tf, &n.tf, out, t, TfMessage { transforms });
        }
    }
    if cloud {
        let k = s.params.cloud_decimation.max(1);
        let f = &w.fluid;
        let n = f.len().div_ceil(k);
        let turb = w.turbulence();
        cloud::fill(fluid_cloud, header.clone(), n, |i| {
            let j = i * k;
            let p = from_sim::<D>(&f.x[j]);
            // The instantaneous velocity U + u^v, and the turbulence fields when it is on.
            let (speed, vorticity, lifetime, kind) = match turb {
                Some(t) => (
                    (f.v[j] + t.fluctuating_velocity(j)).norm(),
                    t.vorticity_magnitude(j),
                    t.lifetime(j),
                    t.kind(j) as u32,
                ),
                None => (f.v[j].norm(), 0.0, 0.0, KIND_FLUID),
            };
            CloudPoint {
                position: [p.x as f32, p.y as f32, p.z as f32],
                speed,
                vorticity,
                density: f.density[j],
                lifetime,
                kind,
            }
        });
        emit(
            &bridge.points,
            &bridge.names.points,
            out,
            t,
            fluid_cloud.clone(),
        );
        let first = w.first_body_particle();
        let walls = &w.walls;
        let m = (walls.len() - first).div_ceil(k);
        cloud::fill(solid_cloud, header, m, |i| {
            let j = first + i * k;
            let p = from_sim::<D>(&walls.x[j]);
            CloudPoint {
                position: [p.x as f32, p.y as f32, p.z as f32],
                speed: walls.v[j].norm(),
                vorticity: 0.0,
                density: 0.0,
                lifetime: 0.0,
                kind: KIND_SOLID,
            }
        });
        emit(
            &bridge.solid_points,
            &bridge.names.solid_points,
            out,
            t,
            solid_cloud.clone(),
        );
    }
}
