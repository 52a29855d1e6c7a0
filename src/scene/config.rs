//! The scene file: typed sections, unknown keys are errors, and every error names the file and the
//! field. All errors and tolerances are fractions (0.001 = 0.1%), never percent.

use crate::sim::pressure::Method;
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// 2 (the vertical x–z plane, z up) or 3.
    pub dim: u8,
    pub fluid: FluidSection,
    #[serde(default)]
    pub solver: SolverSection,
    pub time: TimeSection,
    /// Gravity, m/s², world frame [x, y, z] (2D: [x, z] also accepted).
    #[serde(default = "default_gravity")]
    pub gravity: Vec<f64>,
    /// 2D forces are per unit depth times this, m.
    #[serde(default = "one")]
    pub depth_2d: f64,
    pub tank: TankSection,
    #[serde(default)]
    pub fluid_blocks: Vec<BlockSection>,
    #[serde(default)]
    pub settle: SettleSection,
    /// Rigid, kinematic and deformable bodies (a later release).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bodies: Option<serde_yaml::Value>,
    /// Solid-induced turbulence (a later release).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turbulence: Option<serde_yaml::Value>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSection {
    /// Particle spacing r0, m.
    pub spacing: f64,
    /// Support radius h, m; default 2·spacing (the paper's Table I).
    #[serde(default)]
    pub support: Option<f64>,
    /// ρ0, kg/m³.
    #[serde(default = "water_density")]
    pub rest_density: f64,
    /// Dynamic viscosity μ, Pa·s.
    #[serde(default)]
    pub viscosity: f64,
    /// XSPH ε, dimensionless (0 = off).
    #[serde(default)]
    pub xsph: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    #[serde(default = "default_method")]
    pub method: Method,
    /// Allowed mean compression, a fraction (0.001 = 0.1%).
    #[serde(default = "default_eta")]
    pub eta: f64,
    #[serde(default = "three")]
    pub min_iterations: usize,
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// PCISPH: fraction of the last step's pressure to start from; 0 = Solenthaler & Pajarola.
    #[serde(default)]
    pub warm_start: f64,
    /// WCSPH speed of sound, m/s; default sqrt(2|g|H/η), H the deepest fluid block, so that the
    /// Tait equation's compression at hydrostatic and falling-column pressures is about η.
    #[serde(default)]
    pub speed_of_sound: Option<f64>,
}

impl Default for SolverSection {
    fn default() -> Self {
        Self {
            method: default_method(),
            eta: default_eta(),
            min_iterations: 3,
            max_iterations: default_max_iterations(),
            warm_start: 0.0,
            speed_of_sound: None,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// Time step, s: fixed, or the largest allowed when `cfl` is set.
    pub dt: f64,
    /// CFL number λ: Δt ≤ λ·h/v_max (WCSPH: λ·h/(c + v_max)).
    #[serde(default)]
    pub cfl: Option<f64>,
    /// Simulated time of a run, s.
    #[serde(default = "one")]
    pub duration: f64,
    /// Guard: a speed above this stops the run, m/s; default 10·sqrt(2|g|·tank height), at
    /// least 10 m/s.
    #[serde(default)]
    pub max_speed: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSection {
    /// Inner corner of the tank (the walls' geometric surfaces), m.
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Axes that wrap instead of having walls: any of x, y, z.
    #[serde(default)]
    pub periodic: Vec<String>,
    /// Compute the fluid's force on each tank face every step (costs one pass over the walls).
    #[serde(default)]
    pub forces: bool,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSection {
    /// A box filled with a lattice at the fluid spacing, particles at cell centres
    /// (min + (k + ½)·r0), round((max − min)/r0) per axis.
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleSection {
    /// Velocities are damped while t < time, s.
    #[serde(default)]
    pub time: f64,
    /// Damping rate, 1/s: v ← v·exp(−damping·Δt) each step.
    #[serde(default)]
    pub damping: f64,
}

fn default_gravity() -> Vec<f64> {
    vec![0.0, 0.0, -9.81]
}
fn one() -> f64 {
    1.0
}
fn three() -> usize {
    3
}
fn water_density() -> f64 {
    1000.0
}
fn default_method() -> Method {
    Method::Pcisph
}
fn default_eta() -> f64 {
    0.001
}
fn default_max_iterations() -> usize {
    100
}

/// A scene that could not be read: the file, the field (dotted path) and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field}: {message}")]
pub struct SceneError {
    pub file: String,
    pub field: String,
    pub message: String,
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError {
            file: file.clone(),
            field: "(file)".into(),
            message: e.to_string(),
        })?;
        Self::from_yaml(&text, &file, &[])
    }

    /// Parses `text` (named `file` in errors), applies `overrides` (dotted key, YAML value) and
    /// validates.
    pub fn from_yaml(
        text: &str,
        file: &str,
        overrides: &[(String, String)],
    ) -> Result<Scene, SceneError> {
        let err = |field: &str, message: String| SceneError {
            file: file.to_string(),
            field: field.to_string(),
            message,
        };
        let mut value: serde_yaml::Value =
            serde_yaml::from_str(text).map_err(|e| err("(syntax)", e.to_string()))?;
        for (key, raw) in overrides {
            let v: serde_yaml::Value =
                serde_yaml::from_str(raw).map_err(|e| err(key, format!("bad value: {e}")))?;
            set_dotted(&mut value, key, v).map_err(|m| err(key, m))?;
        }
        let scene: Scene = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            err(
                if path == "." { "(top level)" } else { &path },
                e.into_inner().to_string(),
            )
        })?;
        scene.validate().map_err(|(f, m)| err(&f, m))?;
        Ok(scene)
    }

    pub fn support(&self) -> f64 {
        self.fluid.support.unwrap_or(2.0 * self.fluid.spacing)
    }

    /// Index of an axis name in this scene's dimension (2D: x → 0, z → 1).
    pub fn axis_index(&self, name: &str) -> Option<usize> {
        match (self.dim, name) {
            (_, "x") => Some(0),
            (2, "z") => Some(1),
            (3, "y") => Some(1),
            (3, "z") => Some(2),
            _ => None,
        }
    }

    /// A vector given as [x, z] or [x, y, z] in 2D, [x, y, z] in 3D, in simulation axes.
    pub fn vector(&self, v: &[f64]) -> Option<Vec<f64>> {
        match (self.dim, v.len()) {
            (2, 2) | (3, 3) => Some(v.to_vec()),
            (2, 3) => Some(vec![v[0], v[2]]),
            _ => None,
        }
    }

    fn validate(&self) -> Result<(), (String, String)> {
        let e = |f: &str, m: &str| Err((f.to_string(), m.to_string()));
        if self.dim != 2 && self.dim != 3 {
            return e("dim", "must be 2 or 3");
        }
        let positive = |f: &str, v: f64| -> Result<(), (String, String)> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((f.to_string(), format!("must be a positive number, got {v}")))
            }
        };
        positive("fluid.spacing", self.fluid.spacing)?;
        if let Some(h) = self.fluid.support {
            positive("fluid.support", h)?;
            if h < self.fluid.spacing || h > 5.0 * self.fluid.spacing {
                return e(
                    "fluid.support",
                    "must lie between 1 and 5 times fluid.spacing",
                );
            }
        }
        positive("fluid.rest_density", self.fluid.rest_density)?;
        if !(self.fluid.viscosity.is_finite() && self.fluid.viscosity >= 0.0) {
            return e("fluid.viscosity", "must be ≥ 0 (Pa·s)");
        }
        if !(0.0..1.0).contains(&self.fluid.xsph) {
            return e("fluid.xsph", "must lie in [0, 1)");
        }
        if !(self.solver.eta > 0.0 && self.solver.eta < 1.0) {
            return e(
                "solver.eta",
                "must be a fraction in (0, 1), e.g. 0.001 for 0.1%",
            );
        }
        if self.solver.min_iterations < 1 {
            return e("solver.min_iterations", "must be at least 1");
        }
        if self.solver.max_iterations < self.solver.min_iterations {
            return e("solver.max_iterations", "must be ≥ solver.min_iterations");
        }
        if !(0.0..=1.0).contains(&self.solver.warm_start) {
            return e("solver.warm_start", "must lie in [0, 1]");
        }
        if let Some(c) = self.solver.speed_of_sound {
            positive("solver.speed_of_sound", c)?;
        }
        positive("time.dt", self.time.dt)?;
        if let Some(c) = self.time.cfl {
            if !(c > 0.0 && c <= 1.0) {
                return e("time.cfl", "must lie in (0, 1]");
            }
        }
        if !(self.time.duration.is_finite() && self.time.duration >= 0.0) {
            return e("time.duration", "must be ≥ 0 (s)");
        }
        if let Some(v) = self.time.max_speed {
            positive("time.max_speed", v)?;
        }
        if self.gravity.len() != 3 && !(self.dim == 2 && self.gravity.len() == 2) {
            return e("gravity", "must be [x, y, z] (2D: [x, z] also accepted)");
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return e("gravity", "must be finite");
        }
        positive("depth_2d", self.depth_2d)?;
        let (lo, hi) = match (self.vector(&self.tank.min), self.vector(&self.tank.max)) {
            (Some(a), Some(b)) => (a, b),
            (None, _) => return e("tank.min", self.vector_shape()),
            (_, None) => return e("tank.max", self.vector_shape()),
        };
        for k in 0..lo.len() {
            if !(lo[k].is_finite() && hi[k].is_finite() && hi[k] > lo[k]) {
                return e("tank.max", "must exceed tank.min along every axis");
            }
        }
        for (i, a) in self.tank.periodic.iter().enumerate() {
            if self.axis_index(a).is_none() {
                return Err((
                    format!("tank.periodic[{i}]"),
                    format!("unknown axis '{a}' for a {}D scene", self.dim),
                ));
            }
        }
        if self.fluid_blocks.is_empty() {
            return e("fluid_blocks", "needs at least one block of fluid");
        }
        for (i, b) in self.fluid_blocks.iter().enumerate() {
            let f = |s: &str| format!("fluid_blocks[{i}].{s}");
            let (Some(bl), Some(bh)) = (self.vector(&b.min), self.vector(&b.max)) else {
                return Err((f("min"), self.vector_shape().into()));
            };
            for k in 0..bl.len() {
                if !(bl[k].is_finite() && bh[k].is_finite() && bh[k] > bl[k]) {
                    return Err((f("max"), "must exceed min along every axis".into()));
                }
            }
        }
        if !(self.settle.time.is_finite() && self.settle.time >= 0.0) {
            return e("settle.time", "must be ≥ 0 (s)");
        }
        if !(self.settle.damping.is_finite() && self.settle.damping >= 0.0) {
            return e("settle.damping", "must be ≥ 0 (1/s)");
        }
        if self.bodies.as_ref().is_some_and(|b| !b.is_null()) {
            return e(
                "bodies",
                "bodies are not supported by this version of fluid_node yet",
            );
        }
        if self.turbulence.as_ref().is_some_and(|b| !b.is_null()) {
            return e(
                "turbulence",
                "turbulence is not supported by this version of fluid_node yet",
            );
        }
        Ok(())
    }

    fn vector_shape(&self) -> &'static str {
        if self.dim == 2 {
            "must be [x, z] or [x, y, z]"
        } else {
            "must be [x, y, z]"
        }
    }
}

/// Sets `a.b.c` in a YAML mapping, creating intermediate maps.
fn set_dotted(root: &mut serde_yaml::Value, key: &str, v: serde_yaml::Value) -> Result<(), String> {
    let mut cur = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        if p.is_empty() {
            return Err("empty component in dotted name".into());
        }
        if cur.is_null() {
            *cur = serde_yaml::Value::Mapping(Default::default());
        }
        let map = cur
            .as_mapping_mut()
            .ok_or_else(|| format!("'{}' is not a section", parts[..i].join(".")))?;
        let k = serde_yaml::Value::String(p.to_string());
        if i + 1 == parts.len() {
            map.insert(k, v);
            return Ok(());
        }
        cur = map.entry(k).or_insert(serde_yaml::Value::Null);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = "dim: 2\nfluid: {spacing: 0.01}\ntime: {dt: 0.001}\ntank: {min: [0, 0], max: [1, 1]}\nfluid_blocks: [{min: [0, 0], max: [0.5, 0.5]}]\n";

    fn error_of(text: &str) -> SceneError {
        Scene::from_yaml(text, "scene.yaml", &[]).unwrap_err()
    }

    #[test]
    fn minimal_scene_takes_defaults() {
        let s = Scene::from_yaml(MIN, "scene.yaml", &[]).unwrap();
        assert_eq!(s.support(), 0.02);
        assert_eq!(s.solver.method, Method::Pcisph);
        assert_eq!(s.solver.min_iterations, 3);
        assert_eq!(s.fluid.rest_density, 1000.0);
        assert_eq!(s.gravity, vec![0.0, 0.0, -9.81]);
    }

    #[test]
    fn unknown_keys_are_errors_naming_file_and_field() {
        let e = error_of(&MIN.replace("spacing: 0.01", "spacing: 0.01, spacng: 2"));
        assert_eq!(e.file, "scene.yaml");
        assert_eq!(e.field, "fluid.spacng");
        assert!(e.message.contains("unknown field"), "{e}");
        let e = error_of(&format!("{MIN}colour: blue\n"));
        assert!(e.message.contains("colour"), "{e}");
    }

    #[test]
    fn bad_values_name_their_field() {
        let e = error_of(&MIN.replace("spacing: 0.01", "spacing: -1"));
        assert_eq!(e.field, "fluid.spacing");
        let e = error_of(&MIN.replace("dt: 0.001", "dt: fast"));
        assert_eq!(e.field, "time.dt");
        let e = error_of(&MIN.replace("max: [1, 1]", "max: [1, 1, 1, 1]"));
        assert_eq!(e.field, "tank.max");
        let e = error_of(&format!("{MIN}solver: {{eta: 5}}\n"));
        assert_eq!(e.field, "solver.eta");
        let e = error_of(&format!("{MIN}solver: {{method: sph}}\n"));
        assert_eq!(e.field, "solver.method");
        let e = error_of(&MIN.replace("tank: {", "tank: {periodic: [y], "));
        assert_eq!(e.field, "tank.periodic[0]");
        let e = error_of("dim: [2\n");
        assert_eq!(e.field, "(syntax)");
        let e = error_of(&MIN.replace("dim: 2", "dim: 4"));
        assert_eq!(e.field, "dim");
    }

    #[test]
    fn dotted_overrides_apply_before_validation() {
        let s = Scene::from_yaml(
            MIN,
            "scene.yaml",
            &[
                ("fluid.viscosity".into(), "0.3".into()),
                ("solver.method".into(), "wcsph".into()),
            ],
        )
        .unwrap();
        assert_eq!(s.fluid.viscosity, 0.3);
        assert_eq!(s.solver.method, Method::Wcsph);
        let e = Scene::from_yaml(MIN, "scene.yaml", &[("fluid.spacing.x".into(), "1".into())])
            .unwrap_err();
        assert_eq!(e.field, "fluid.spacing.x");
    }
}
