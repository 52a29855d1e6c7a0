//! Reference data built into the binary (copies of published tables, sources in each file's
//! header; a test checks the copies against the originals when those are present).

/// Martin & Moyce 1952, surge front: (T = t·sqrt(2g/a), Z = x/a).
pub const MARTIN_MOYCE_FRONT_CSV: &str = include_str!("dambreak_martin_moyce_1952_surge_front.csv");
/// Martin & Moyce 1952, residual column height: (τ = t·sqrt(g/a), H = η/(2a)).
pub const MARTIN_MOYCE_HEIGHT_CSV: &str =
    include_str!("dambreak_martin_moyce_1952_column_height.csv");

/// Lobovsky et al. 2014, dam-break wall pressure at 3, 30 and 80 mm: (sensor z in m, T =
/// t·√(g/H), P = p/(ρ0·g·H)).
pub const LOBOVSKY_WALL_PRESSURE_CSV: &str =
    include_str!("dambreak_lobovsky_2014_wall_pressure.csv");

/// 2D numerical flow past a circular cylinder at Re = 100 and 200 (Braza 1986, Liu 1998, Calhoun
/// 2002, Russell & Wang 2003): study, Re, Cd mean, Cd amplitude, Cl amplitude, St.
pub const CYLINDER_LITERATURE_CSV: &str =
    include_str!("cylinder_circular_2d_numerical_literature.csv");

/// The first two numeric columns of a `#`-commented CSV with one header line.
pub fn two_columns(csv: &str) -> Vec<(f64, f64)> {
    csv.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .filter_map(|l| {
            let mut it = l.split(',');
            let a = it.next()?.trim().parse().ok()?;
            let b = it.next()?.trim().parse().ok()?;
            Some((a, b))
        })
        .collect()
}
