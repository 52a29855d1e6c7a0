//! The vorticity colour scale of the paper's Fig. 5: "red to yellow to blue colors illustrate that
//! the magnitude of ω changes from large to small". The stops are ColorBrewer's RdYlBu (11
//! classes), a diverging red–yellow–blue scale that stays readable in print, read from the blue
//! end: |ω| = 0 is dark blue, |ω| ≥ `color_max` is dark red.

/// RdYlBu from the blue end (value 0) to the red end (value 1), sRGB.
const STOPS: [[u8; 3]; 11] = [
    [49, 54, 149],
    [69, 117, 180],
    [116, 173, 209],
    [171, 217, 233],
    [224, 243, 248],
    [255, 255, 191],
    [254, 224, 144],
    [253, 174, 97],
    [244, 109, 67],
    [215, 48, 39],
    [165, 0, 38],
];

/// The colour of `u` in [0, 1] (clamped; NaN is 0): 0 blue, 0.5 pale yellow, 1 red, linear in
/// sRGB between the stops.
pub fn rd_yl_bu(u: f32) -> [u8; 3] {
    let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
    let x = u * (STOPS.len() - 1) as f32;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f32;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    std::array::from_fn(|c| (a[c] as f32 + f * (b[c] as f32 - a[c] as f32)).round() as u8)
}

/// The colour of a particle with vorticity magnitude `omega` (1/s) on a scale that ends at
/// `color_max` (1/s).
pub fn vorticity_color(omega: f32, color_max: f32) -> [u8; 3] {
    if color_max > 0.0 {
        rd_yl_bu(omega.abs() / color_max)
    } else {
        rd_yl_bu(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_is_blue_large_is_red_middle_is_yellow() {
        let [r, g, b] = rd_yl_bu(0.0);
        assert!(b > r + 60 && b > g + 60, "0 → blue, got {r} {g} {b}");
        let [r, g, b] = rd_yl_bu(1.0);
        assert!(r > g + 100 && r > b + 100, "1 → red, got {r} {g} {b}");
        let [r, g, b] = rd_yl_bu(0.5);
        assert!(r > 200 && g > 200 && b < r, "0.5 → yellow, got {r} {g} {b}");
        // Yellow sits between red and blue in the orange half: more green than the red end.
        let [_, g, _] = rd_yl_bu(0.75);
        assert!(g > 80 && g < 200, "0.75 → orange");
    }

    #[test]
    fn clamps_and_hits_the_stops() {
        assert_eq!(rd_yl_bu(-3.0), STOPS[0]);
        assert_eq!(rd_yl_bu(7.0), STOPS[10]);
        assert_eq!(rd_yl_bu(f32::NAN), STOPS[0]);
        for (k, s) in STOPS.iter().enumerate() {
            assert_eq!(rd_yl_bu(k as f32 / 10.0), *s);
        }
    }

    #[test]
    fn scale_uses_the_magnitude_and_saturates() {
        assert_eq!(vorticity_color(-20.0, 10.0), STOPS[10]);
        assert_eq!(vorticity_color(5.0, 10.0), STOPS[5]);
        assert_eq!(vorticity_color(3.0, 0.0), STOPS[0]);
    }

    #[test]
    fn interpolates_monotonically_in_red_along_the_warm_half() {
        // From the yellow middle to the red end the blue channel only falls.
        let mut last = 255u8;
        for i in 50..=100 {
            let [_, _, b] = rd_yl_bu(i as f32 / 100.0);
            assert!(b <= last);
            last = b;
        }
    }
}
