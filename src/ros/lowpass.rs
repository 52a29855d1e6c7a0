//! The published wrench's low-pass (`wrench_lowpass_hz`): a second-order Butterworth filter per
//! component, as a force/torque sensor's own filter would smooth it. Each step integrates
//! y'' + 2ζω y' + ω² y = ω² x (ζ = 1/√2, ω = 2π f_c) implicitly over the step's Δt, so it stays
//! stable whatever f_c·Δt and follows a varying Δt. Below the cutoff the output lags the input by
//! the group delay 2ζ/ω = √2 / (2π f_c) ≈ 0.225 / f_c s (22.5 ms at 10 Hz), plus about one step.

const ZETA: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// One filtered value: the output and its rate, started at the first input.
#[derive(Clone, Copy, Debug, Default)]
struct Channel {
    y: f64,
    rate: f64,
    started: bool,
}

impl Channel {
    fn update(&mut self, x: f64, dt: f64, hz: f64) -> f64 {
        if !self.started || hz <= 0.0 {
            *self = Channel {
                y: x,
                rate: 0.0,
                started: true,
            };
            return x;
        }
        let w = 2.0 * std::f64::consts::PI * hz;
        self.rate =
            (self.rate + dt * w * w * (x - self.y)) / (1.0 + 2.0 * ZETA * w * dt + w * w * dt * dt);
        self.y += dt * self.rate;
        self.y
    }
}

/// Force and torque (6 channels) of every body.
#[derive(Clone, Debug, Default)]
pub struct WrenchFilter {
    channels: Vec<[Channel; 6]>,
    out: Vec<[f64; 6]>,
}

impl WrenchFilter {
    /// Feeds one step's wrenches (force then torque, any frame) of every body; `hz` 0 passes
    /// them through.
    pub fn update(&mut self, wrenches: impl ExactSizeIterator<Item = [f64; 6]>, dt: f64, hz: f64) {
        let n = wrenches.len();
        self.channels.resize(n, [Channel::default(); 6]);
        self.out.resize(n, [0.0; 6]);
        for ((c, o), x) in self.channels.iter_mut().zip(&mut self.out).zip(wrenches) {
            for k in 0..6 {
                o[k] = c[k].update(x[k], dt, hz);
            }
        }
    }

    /// The filtered wrench of body k (force, torque); None before its first update.
    pub fn get(&self, k: usize) -> Option<[f64; 6]> {
        self.out.get(k).copied()
    }

    /// Forgets every body's history (after a reset).
    pub fn clear(&mut self) {
        self.channels.clear();
        self.out.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        f: &mut WrenchFilter,
        x: impl Fn(f64) -> f64,
        dt: f64,
        hz: f64,
        t_end: f64,
    ) -> Vec<(f64, f64, f64)> {
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < t_end {
            let v = x(t);
            f.update(std::iter::once([v, 0.0, 0.0, 0.0, 0.0, 0.0]), dt, hz);
            out.push((t, v, f.get(0).unwrap()[0]));
            t += dt;
        }
        out
    }

    #[test]
    fn off_passes_through_and_on_settles_to_a_step() {
        let mut f = WrenchFilter::default();
        let s = run(
            &mut f,
            |t| if t > 0.1 { 21.0 } else { 0.0 },
            0.002,
            0.0,
            0.3,
        );
        assert!(s.iter().all(|(_, x, y)| x == y));
        let mut f = WrenchFilter::default();
        let s = run(
            &mut f,
            |t| if t > 0.1 { 21.0 } else { 0.0 },
            0.002,
            10.0,
            0.6,
        );
        assert!(
            (s.last().unwrap().2 - 21.0).abs() < 1e-3,
            "settles to the step"
        );
        // Butterworth: a small overshoot (4% continuous), no ringing beyond it.
        let max = s.iter().map(|p| p.2).fold(0.0, f64::max);
        assert!(max < 21.0 * 1.06, "overshoot {max}");
    }

    #[test]
    fn noise_above_the_cutoff_is_cut_and_slow_change_lags_by_the_group_delay() {
        // ±2 N alternating every 1 ms step (500 Hz) on 21 N, cut at 20 Hz: 1/625 of it passes.
        let mut f = WrenchFilter::default();
        let s = run(
            &mut f,
            |t| {
                21.0 + if ((t / 0.001).round() as i64) % 2 == 0 {
                    2.0
                } else {
                    -2.0
                }
            },
            0.001,
            20.0,
            1.0,
        );
        let tail: Vec<f64> = s[500..].iter().map(|p| p.2 - 21.0).collect();
        let rms = (tail.iter().map(|d| d * d).sum::<f64>() / tail.len() as f64).sqrt();
        assert!(rms < 0.05, "residual noise {rms} N");
        // A 1 Hz sine through a 20 Hz filter lags by √2/(2π·20) = 11.3 ms.
        let mut f = WrenchFilter::default();
        let s = run(
            &mut f,
            |t| (2.0 * std::f64::consts::PI * t).sin(),
            0.0005,
            20.0,
            3.0,
        );
        let lag = |k: usize| {
            // The output's zero crossing after the input's, in s.
            let t_in = s[k..]
                .windows(2)
                .find(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
                .unwrap()[1]
                .0;
            let t_out = s[k..]
                .windows(2)
                .find(|w| w[0].2 < 0.0 && w[1].2 >= 0.0 && w[1].0 >= t_in)
                .unwrap()[1]
                .0;
            t_out - t_in
        };
        let want = std::f64::consts::SQRT_2 / (2.0 * std::f64::consts::PI * 20.0);
        let got = lag(2000);
        assert!((got - want).abs() < 0.0015, "lag {got} s against {want} s");
    }
}
