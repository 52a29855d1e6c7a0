//! The sweep file (YAML): which cases, settings and grids to run. Parsed strictly (unknown keys
//! are errors naming the field), then checked against the case list, so a typo fails before an
//! hour of runs rather than after.

use crate::cases;
use crate::sim::pressure::Method;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole sweep: any of the three studies; absent ones are skipped.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Worker threads for the accuracy and stability runs (default: all cores). Scaling runs
    /// use their own list.
    #[serde(default)]
    pub threads: Option<usize>,
    #[serde(default)]
    pub accuracy: Option<Accuracy>,
    /// Stability maps, each a heat map of outcome over Δt × variant (× spacing).
    #[serde(default)]
    pub stability: Vec<StabilityMap>,
    #[serde(default)]
    pub scaling: Option<Scaling>,
}

/// A named setting of the solver: one chart series or one row of a stability map.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    pub name: String,
    /// pcisph, dfsph or wcsph (default: the case's).
    #[serde(default)]
    pub method: Option<String>,
    /// Turbulence on or off (default: the case's).
    #[serde(default)]
    pub turbulence: Option<bool>,
    /// Dotted scene overrides, e.g. `solver.eta: 0.001`, `turbulence.dissipation: false`.
    #[serde(default)]
    pub set: BTreeMap<String, serde_yaml::Value>,
}

/// Accuracy against cost: every case × series × resolution, each run for the case's duration.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Accuracy {
    pub series: Vec<Variant>,
    pub cases: Vec<AccuracyCase>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccuracyCase {
    pub case: String,
    /// The case's JSON fields that are errors; one chart each.
    pub errors: Vec<ErrorField>,
    /// Target fluid particle counts (the resolutions); empty = the case's own.
    #[serde(default)]
    pub particles: Vec<usize>,
    /// Overrides for every run of this case (e.g. a shorter settle in a quick sweep).
    #[serde(default)]
    pub set: BTreeMap<String, serde_yaml::Value>,
}

/// An error read from a case's JSON: `front_error`, or `{field: wake_fraction, complement:
/// true}` for a figure where 1 is perfect (the error is then 1 − value).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ErrorField {
    Field(String),
    Full {
        field: String,
        #[serde(default)]
        complement: bool,
        /// Column and chart name (default: the field, or `one_minus_<field>`).
        #[serde(default)]
        name: Option<String>,
    },
}

impl ErrorField {
    pub fn field(&self) -> &str {
        match self {
            ErrorField::Field(f) | ErrorField::Full { field: f, .. } => f,
        }
    }

    pub fn name(&self) -> String {
        match self {
            ErrorField::Field(f) => f.clone(),
            ErrorField::Full { name: Some(n), .. } => n.clone(),
            ErrorField::Full {
                field,
                complement: true,
                ..
            } => format!("one_minus_{field}"),
            ErrorField::Full { field, .. } => field.clone(),
        }
    }

    /// The error from the figure: |value| (errors here are relative, sign is direction only),
    /// or 1 − value for a complement.
    pub fn error(&self, value: f64) -> f64 {
        match self {
            ErrorField::Full {
                complement: true, ..
            } => 1.0 - value,
            _ => value.abs(),
        }
    }
}

/// One stability map: every Δt × variant × resolution is run for `duration` at a fixed Δt (the
/// scene's CFL limit is removed, so the step is the one named).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityMap {
    /// Chart name (`stability_<name>`).
    pub name: String,
    pub case: String,
    /// Simulated seconds per cell.
    pub duration: f64,
    pub dt: Vec<f64>,
    pub variants: Vec<Variant>,
    /// Target fluid particle counts; more than one adds the largest-stable-Δt map.
    #[serde(default)]
    pub particles: Vec<usize>,
    /// The thickness of the case's body, m: the largest stable Δt is then charted against the
    /// body's thickness in particle spacings (thickness / r0) instead of against r0.
    #[serde(default)]
    pub thickness: Option<f64>,
    #[serde(default)]
    pub set: BTreeMap<String, serde_yaml::Value>,
}

/// ms per step against particle count, per thread count.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scaling {
    pub case: String,
    pub particles: Vec<usize>,
    /// Timed steps per run (the median step is reported).
    pub steps: u64,
    #[serde(default)]
    pub warmup_steps: u64,
    pub threads: Vec<usize>,
    #[serde(default)]
    pub set: BTreeMap<String, serde_yaml::Value>,
}

/// The quick spec `fluid_bench sweep --quick` runs (and the test): the same pipeline, small cells.
pub const QUICK: &str = include_str!("../../config/sweeps/quick.yaml");

impl Spec {
    /// Parses and checks a spec; `file` names it in errors.
    pub fn from_yaml(text: &str, file: &str) -> anyhow::Result<Spec> {
        let de = serde_yaml::Deserializer::from_str(text);
        let spec: Spec = serde_path_to_error::deserialize(de)
            .map_err(|e| anyhow::anyhow!("{file}: field {}: {}", e.path(), e.inner()))?;
        spec.check().map_err(|m| anyhow::anyhow!("{file}: {m}"))?;
        Ok(spec)
    }

    fn check(&self) -> Result<(), String> {
        let case = |name: &str, at: &str| {
            cases::find(name)
                .map(|_| ())
                .ok_or_else(|| format!("{at}: unknown case '{name}' (fluid_bench --list)"))
        };
        let variants = |vs: &[Variant], at: &str| -> Result<(), String> {
            if vs.is_empty() {
                return Err(format!("{at}: no entries"));
            }
            for v in vs {
                if let Some(m) = &v.method {
                    parse_method(m).map_err(|e| format!("{at} '{}': {e}", v.name))?;
                }
            }
            Ok(())
        };
        if let Some(a) = &self.accuracy {
            variants(&a.series, "accuracy.series")?;
            for c in &a.cases {
                case(&c.case, "accuracy.cases")?;
                if c.errors.is_empty() {
                    return Err(format!("accuracy.cases '{}': no errors listed", c.case));
                }
            }
        }
        for m in &self.stability {
            case(&m.case, &format!("stability '{}'", m.name))?;
            variants(&m.variants, &format!("stability '{}' variants", m.name))?;
            if m.dt.is_empty() || m.dt.iter().any(|&d| !(d.is_finite() && d > 0.0)) {
                return Err(format!(
                    "stability '{}': dt must list positive steps (s)",
                    m.name
                ));
            }
            if !(m.duration.is_finite() && m.duration > 0.0) {
                return Err(format!(
                    "stability '{}': duration must be positive (s)",
                    m.name
                ));
            }
            if m.thickness.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
                return Err(format!(
                    "stability '{}': thickness must be positive (m)",
                    m.name
                ));
            }
        }
        if let Some(s) = &self.scaling {
            case(&s.case, "scaling")?;
            if s.particles.is_empty() || s.threads.is_empty() || s.steps == 0 {
                return Err("scaling: particles, threads and steps must be non-empty".into());
            }
        }
        Ok(())
    }
}

pub fn parse_method(s: &str) -> Result<Method, String> {
    match s {
        "pcisph" => Ok(Method::Pcisph),
        "dfsph" => Ok(Method::Dfsph),
        "wcsph" => Ok(Method::Wcsph),
        _ => Err(format!("unknown method '{s}' (pcisph|dfsph|wcsph)")),
    }
}

/// Scene overrides as the case runner takes them: (dotted key, YAML text).
pub fn overrides(maps: &[&BTreeMap<String, serde_yaml::Value>]) -> Vec<(String, String)> {
    maps.iter()
        .flat_map(|m| m.iter())
        .map(|(k, v)| {
            let text = serde_yaml::to_string(v).unwrap_or_default();
            (k.clone(), text.trim().to_string())
        })
        .collect()
}
