//! Dam-break impact on a wall against Lobovsky et al. 2014 (the shared reference's section 1b):
//! pressure on the far wall at 3, 30 and 80 mm, compared through the robust figures the reference
//! names (arrival, impulse, plateau) and the impact peak.
//!
//! Units: T = t·√(g/H), P = p/(ρ0·g·H). A curve is piecewise linear through its samples in their
//! order (the digitised curves rise vertically at an impact: several samples share one T).

use super::reference::LOBOVSKY_WALL_PRESSURE_CSV;

/// A pressure signal in T and P.
#[derive(Clone, Debug, Default)]
pub struct Curve {
    pub t: Vec<f64>,
    pub p: Vec<f64>,
}

/// P above which a probe counts as struck: the reference's arrival rule.
pub const ARRIVAL_P: f64 = 0.1;
/// The window after each probe's own arrival for the impulse and the peak, in T.
pub const IMPACT_WINDOW: f64 = 1.0;
/// The centred window both the signal and the data are averaged over for the peak, in T.
pub const PEAK_AVERAGE: f64 = 0.02;
/// The plateau's window, in T: after the impact, before the reflected wave returns.
pub const PLATEAU: (f64, f64) = (3.5, 5.5);
/// The probes whose arrivals fit the common time shift: the two with a sharp impact (the 80 mm
/// one rises slowly, so its first P > 0.1 is no time mark).
pub const SHIFT_SENSORS: [f64; 2] = [0.003, 0.03];

impl Curve {
    /// ∫ P dT over [a, b].
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        let mut s = 0.0;
        for k in 1..self.t.len() {
            let (t0, t1) = (self.t[k - 1], self.t[k]);
            let (lo, hi) = (t0.max(a), t1.min(b));
            if hi <= lo || t1 <= t0 {
                continue;
            }
            let at = |t: f64| self.p[k - 1] + (self.p[k] - self.p[k - 1]) * (t - t0) / (t1 - t0);
            s += 0.5 * (at(lo) + at(hi)) * (hi - lo);
        }
        s
    }

    /// The first T at which P exceeds `ARRIVAL_P`.
    pub fn arrival(&self) -> Option<f64> {
        self.t
            .iter()
            .zip(&self.p)
            .find(|(_, &p)| p > ARRIVAL_P)
            .map(|(&t, _)| t)
    }

    /// The largest mean over a centred window `PEAK_AVERAGE` wide, centred at a sample in [a, b].
    pub fn averaged_peak(&self, a: f64, b: f64) -> f64 {
        let w = 0.5 * PEAK_AVERAGE;
        self.t
            .iter()
            .filter(|&&t| t >= a && t <= b)
            .map(|&t| self.integral(t - w, t + w) / PEAK_AVERAGE)
            .fold(f64::NAN, f64::max)
    }

    /// The curve with `shift` added to every T.
    pub fn shifted(&self, shift: f64) -> Curve {
        Curve {
            t: self.t.iter().map(|t| t + shift).collect(),
            p: self.p.clone(),
        }
    }
}

/// The four figures of one probe's curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figures {
    /// First T with P > 0.1 (NaN: never struck).
    pub arrival: f64,
    /// ∫ P dT over one unit of T from the arrival.
    pub impulse: f64,
    /// The largest P averaged over 0.02 in T, in that window.
    pub peak: f64,
    /// Mean P over T 3.5–5.5.
    pub plateau: f64,
}

pub fn figures(c: &Curve) -> Figures {
    let plateau = c.integral(PLATEAU.0, PLATEAU.1) / (PLATEAU.1 - PLATEAU.0);
    match c.arrival() {
        Some(a) => Figures {
            arrival: a,
            impulse: c.integral(a, a + IMPACT_WINDOW),
            peak: c.averaged_peak(a, a + IMPACT_WINDOW),
            plateau,
        },
        None => Figures {
            arrival: f64::NAN,
            impulse: 0.0,
            peak: 0.0,
            plateau,
        },
    }
}

/// The data copy's curves by sensor height above the floor, m, lowest first. An unparsable or
/// incomplete copy is an error naming the line.
pub fn reference() -> Result<Vec<(f64, Curve)>, String> {
    let mut out: Vec<(f64, Curve)> = Vec::new();
    let mut rows = LOBOVSKY_WALL_PRESSURE_CSV
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
    match rows.next() {
        Some((_, h)) if h.trim() == "sensor_z_m,T,P" => {}
        other => {
            return Err(format!(
                "Lobovsky copy: header {other:?}, not sensor_z_m,T,P"
            ))
        }
    }
    for (n, line) in rows {
        let v: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("Lobovsky copy, line {}: {e}: '{line}'", n + 1))?;
        if v.len() != 3 {
            return Err(format!("Lobovsky copy, line {}: 3 columns expected", n + 1));
        }
        let curve = match out.iter_mut().find(|(z, _)| (z - v[0]).abs() < 1e-9) {
            Some((_, c)) => c,
            None => {
                out.push((v[0], Curve::default()));
                &mut out.last_mut().unwrap().1
            }
        };
        curve.t.push(v[1]);
        curve.p.push(v[2]);
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    if out.len() != 3 || out.iter().any(|(_, c)| c.t.len() < 20) {
        return Err(format!(
            "Lobovsky copy: expected three sensors of at least 20 samples, got {:?}",
            out.iter().map(|(z, c)| (*z, c.t.len())).collect::<Vec<_>>()
        ));
    }
    Ok(out)
}

/// One probe against its sensor, after the common shift.
#[derive(Clone, Debug)]
pub struct ProbeComparison {
    pub name: String,
    /// Sensor height above the floor, m.
    pub z: f64,
    pub sim: Figures,
    pub data: Figures,
    /// Arrival after the shift minus the data's, in T.
    pub arrival_error: f64,
    /// Relative errors (sim / data − 1).
    pub impulse_error: f64,
    pub peak_error: f64,
    pub plateau_error: f64,
}

#[derive(Clone, Debug)]
pub struct Comparison {
    /// The one time shift added to every simulated T: the mean lag of the simulated arrivals at
    /// `SHIFT_SENSORS` behind the data's.
    pub shift: f64,
    pub probes: Vec<ProbeComparison>,
}

/// Compares simulated probe curves (name, height above the floor in m, curve in T and P) with
/// the sensor at the same height; probes at no sensor's height are left out, and none at any is
/// an error.
pub fn compare(probes: &[(String, f64, Curve)]) -> Result<Comparison, String> {
    let data = reference()?;
    let same = |a: f64, b: f64| (a - b).abs() < 1e-4;
    // Each probe with its sensor's figures.
    let paired: Vec<(&(String, f64, Curve), Figures)> = probes
        .iter()
        .filter_map(|p| {
            let (_, c) = data.iter().find(|(s, _)| same(*s, p.1))?;
            Some((p, figures(c)))
        })
        .collect();
    if paired.is_empty() {
        return Err("no probe sits at a Lobovsky sensor's height (3, 30 or 80 mm)".into());
    }
    let lags: Vec<f64> = paired
        .iter()
        .filter(|((_, z, _), _)| SHIFT_SENSORS.iter().any(|s| same(*s, *z)))
        .map(|((_, _, c), d)| d.arrival - figures(c).arrival)
        .collect();
    let shift = if lags.is_empty() {
        0.0
    } else {
        lags.iter().sum::<f64>() / lags.len() as f64
    };
    let mut out = Vec::new();
    for ((name, z, c), d) in paired {
        let s = figures(&c.shifted(shift));
        out.push(ProbeComparison {
            name: name.clone(),
            z: *z,
            sim: s,
            data: d,
            arrival_error: s.arrival - d.arrival,
            impulse_error: s.impulse / d.impulse - 1.0,
            peak_error: s.peak / d.peak - 1.0,
            plateau_error: s.plateau / d.plateau - 1.0,
        });
    }
    Ok(Comparison { shift, probes: out })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_copy_gives_the_reference_figures() {
        // The figures the reference's README quotes, from the copy the tests read.
        let data = reference().expect("the Lobovsky copy parses");
        let f: Vec<Figures> = data.iter().map(|(_, c)| figures(c)).collect();
        for (got, want) in f.iter().map(|f| f.arrival).zip([2.43, 2.52, 2.77]) {
            assert!((got - want).abs() < 0.006, "arrival {got} against {want}");
        }
        for (got, want) in f.iter().map(|f| f.impulse).zip([1.23, 1.03, 0.47]) {
            assert!((got - want).abs() < 0.02, "impulse {got} against {want}");
        }
        for (got, want) in f.iter().map(|f| f.plateau).zip([0.59, 0.59, 0.52]) {
            assert!((got - want).abs() < 0.02, "plateau {got} against {want}");
        }
        // Averaged over 0.02 in T the 30 mm peak (1.52 raw) and the 80 mm maximum (0.58) hold.
        assert!((f[1].peak - 1.52).abs() < 0.03, "30 mm peak {}", f[1].peak);
        assert!(
            (f[2].peak - 0.58).abs() < 0.02,
            "80 mm maximum {}",
            f[2].peak
        );
    }

    #[test]
    fn a_curve_compared_with_the_data_itself_has_no_error() {
        let data = reference().unwrap();
        let probes: Vec<(String, f64, Curve)> = data
            .iter()
            .map(|(z, c)| (format!("p{z}"), *z, c.shifted(-0.05)))
            .collect();
        let c = compare(&probes).unwrap();
        assert!((c.shift - 0.05).abs() < 1e-9);
        for p in &c.probes {
            assert!(p.arrival_error.abs() < 1e-9 && p.impulse_error.abs() < 1e-6);
            assert!(p.peak_error.abs() < 1e-6 && p.plateau_error.abs() < 1e-6);
        }
    }
}
