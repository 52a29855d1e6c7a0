//! The sweep's charts, each written as SVG and PNG from one drawing function generic over the
//! plotters backend. Text uses DejaVu Sans embedded in the binary (assets/): plotters' default
//! text path needs system fonts through fontconfig, which a bare machine or CI image lacks.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::Once;

const SIZE: (u32, u32) = (900, 600);
const FONT: &str = "sans-serif";

/// Colours of the series, in order (a colour-blind-safe palette, Wong 2011).
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(240, 228, 66),
];

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans does not parse"));
    });
}

/// A series of the accuracy or scaling chart: name and (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Draws one chart into `<dir>/<stem>.svg` and `.png`; returns both paths.
macro_rules! render {
    ($dir:expr, $stem:expr, $draw:ident ( $($arg:expr),* )) => {{
        register_font();
        let svg = $dir.join(format!("{}.svg", $stem));
        let png = $dir.join(format!("{}.png", $stem));
        {
            let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
            $draw(&root, $($arg),*).map_err(|e| anyhow::anyhow!("{}: {e}", svg.display()))?;
            root.present().map_err(|e| anyhow::anyhow!("{}: {e}", svg.display()))?;
        }
        {
            let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
            $draw(&root, $($arg),*).map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
            root.present().map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
        }
        Ok(vec![svg, png])
    }};
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A positive range covering the values with a margin, for a log axis; [1, 10] when empty.
fn log_range(vals: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return 1.0..10.0;
    }
    // plotters labels a log axis from the first power of ten in range: start at one.
    // Just below it: the axis starts its labels at the first power of ten ≥ the start, and
    // 10^floor(log10 x) can round to a hair above the power.
    let lo = 10f64.powf((lo / 1.3).log10().floor());
    lo * 0.999..(hi * 1.3).max(lo * 10.0)
}

/// A log-axis tick label, for mantissas 1, 2 and 5 only: the axis puts a grid line at every
/// 1..9 × 10^k, and labelling all of them overlaps.
fn log_tick(v: &f64) -> String {
    let m = v / 10f64.powf(v.log10().floor());
    if [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|t| (m - t).abs() < 1e-6 * t)
    {
        tick(v)
    } else {
        String::new()
    }
}

/// A tick label: plain decimals where short, else scientific.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
enum Mark {
    Dot,
    Line,
    Square,
}

/// A legend in its own panel right of the plot, so it never hides data.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, RGBColor, Mark)],
) -> DrawResult<DB> {
    let style = TextStyle::from((FONT, 14).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (name, c, mark)) in entries.iter().enumerate() {
        let y = 70 + 24 * k as i32;
        match mark {
            Mark::Dot => area.draw(&Circle::new((16, y), 5, c.filled()))?,
            Mark::Line => area.draw(&PathElement::new(vec![(6, y), (26, y)], c.stroke_width(2)))?,
            Mark::Square => area.draw(&Rectangle::new([(9, y - 7), (23, y + 7)], c.filled()))?,
        }
        area.draw(&Text::new(name.clone(), (34, y), style.clone()))?;
    }
    Ok(())
}

const LEGEND_W: u32 = 250;

/// Error against wall seconds per simulated second, log-log, one series per method, the Pareto
/// front as a black step line through its points.
pub fn accuracy(
    dir: &Path,
    stem: &str,
    title: &str,
    error: &str,
    series: &[Series],
    front: &[(f64, f64)],
) -> anyhow::Result<Vec<PathBuf>> {
    render!(dir, stem, draw_accuracy(title, error, series, front))
}

fn draw_accuracy<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    error: &str,
    series: &[Series],
    front: &[(f64, f64)],
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (plot, side) = root.split_horizontally(SIZE.0 - LEGEND_W);
    let all = || series.iter().flat_map(|s| s.points.iter());
    let xr = log_range(all().map(|p| p.0));
    let yr = log_range(all().map(|p| p.1));
    // An error of exactly 0 has no place on a log axis: drawn on its floor instead of dropped,
    // since it may be on the front.
    let floor = yr.start;
    let place = |p: &(f64, f64)| (p.0, if p.1 > 0.0 { p.1 } else { floor });
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, (FONT, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.log_scale(), yr.log_scale())?;
    chart
        .configure_mesh()
        .x_desc("wall seconds per simulated second")
        .y_desc(error)
        .x_label_formatter(&log_tick)
        .y_label_formatter(&log_tick)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()?;
    let mut entries = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let mut pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| p.0 > 0.0 && p.1 >= 0.0 && p.0.is_finite() && p.1.is_finite())
            .map(place)
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(1)))?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, c.filled())))?;
        entries.push((s.name.clone(), c, Mark::Dot));
    }
    entries.push(("Pareto front".to_string(), BLACK, Mark::Line));
    legend(&side, &entries)?;
    let mut f: Vec<(f64, f64)> = front
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 >= 0.0)
        .map(place)
        .collect();
    f.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The front as a staircase: each point holds its error until a cheaper-to-beat one.
    let mut stairs = Vec::new();
    for (i, p) in f.iter().enumerate() {
        if i > 0 {
            stairs.push((p.0, f[i - 1].1));
        }
        stairs.push(*p);
    }
    chart.draw_series(LineSeries::new(stairs, BLACK.stroke_width(2)))?;
    chart.draw_series(f.iter().map(|&p| Circle::new(p, 9, BLACK.stroke_width(2))))?;
    Ok(())
}

/// A heat map: `cells[row][col]` indexes `legend` (name, colour); columns and rows labelled.
pub struct HeatMap<'a> {
    pub title: &'a str,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    pub cols: Vec<String>,
    pub rows: Vec<String>,
    pub cells: Vec<Vec<usize>>,
    pub legend: Vec<(&'a str, RGBColor)>,
}

pub fn heat_map(dir: &Path, stem: &str, map: &HeatMap) -> anyhow::Result<Vec<PathBuf>> {
    render!(dir, stem, draw_heat_map(map))
}

fn draw_heat_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, m: &HeatMap) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (plot, side) = root.split_horizontally(SIZE.0 - LEGEND_W);
    let (nx, ny) = (m.cols.len().max(1) as f64, m.rows.len().max(1) as f64);
    let longest = m.rows.iter().map(|r| r.chars().count()).max().unwrap_or(4) as u32;
    // Unit cells on plain axes; the axis labels are drawn by hand at the cell centres (plotters'
    // segmented axes add a spare segment and would not line up with the cells).
    let mut chart = ChartBuilder::on(&plot)
        .caption(m.title, (FONT, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size((longest * 7 + 20).min(360))
        .build_cartesian_2d(0.0..nx, 0.0..ny)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc(m.x_desc)
        .y_desc(m.y_desc)
        .axis_desc_style((FONT, 16))
        .draw()?;
    for (j, row) in m.cells.iter().enumerate() {
        chart.draw_series(row.iter().enumerate().map(|(i, &k)| {
            let (x, y) = (i as f64, j as f64);
            Rectangle::new([(x, y), (x + 1.0, y + 1.0)], m.legend[k].1.filled())
        }))?;
        chart.draw_series(row.iter().enumerate().map(|(i, _)| {
            let (x, y) = (i as f64, j as f64);
            Rectangle::new([(x, y), (x + 1.0, y + 1.0)], WHITE.stroke_width(1))
        }))?;
    }
    let font = TextStyle::from((FONT, 13).into_font());
    for (i, c) in m.cols.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
        root.draw(&Text::new(
            c.clone(),
            (px, py + 6),
            font.pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
    }
    for (j, r) in m.rows.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(0.0, j as f64 + 0.5));
        root.draw(&Text::new(
            r.clone(),
            (px - 6, py),
            font.pos(Pos::new(HPos::Right, VPos::Center)),
        ))?;
    }
    let entries: Vec<(String, RGBColor, Mark)> = m
        .legend
        .iter()
        .map(|(n, c)| (n.to_string(), *c, Mark::Square))
        .collect();
    legend(&side, &entries)?;
    Ok(())
}

/// Lines on log-log axes (scaling) or log y (largest stable Δt); `fits` adds dashed lines.
pub struct Lines<'a> {
    pub title: &'a str,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    pub log_x: bool,
    pub series: Vec<Series>,
    /// Per series, a fitted curve drawn dashed (same colour).
    pub fits: Vec<Vec<(f64, f64)>>,
}

pub fn lines(dir: &Path, stem: &str, l: &Lines) -> anyhow::Result<Vec<PathBuf>> {
    render!(dir, stem, draw_lines(l))
}

fn draw_lines<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, l: &Lines) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (plot, side) = root.split_horizontally(SIZE.0 - LEGEND_W);
    let all = || l.series.iter().flat_map(|s| s.points.iter());
    let xr = log_range(all().map(|p| p.0));
    let yr = log_range(all().map(|p| p.1));
    let entries: Vec<(String, RGBColor, Mark)> = l
        .series
        .iter()
        .enumerate()
        .map(|(k, s)| (s.name.clone(), PALETTE[k % PALETTE.len()], Mark::Dot))
        .collect();
    legend(&side, &entries)?;
    let mut cb = ChartBuilder::on(&plot);
    cb.caption(l.title, (FONT, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80);
    // Two coordinate types, so two branches; the drawing after them is shared by a macro.
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(l.x_desc)
                .y_desc(l.y_desc)
                .x_label_formatter(&|v| if l.log_x { log_tick(v) } else { tick(v) })
                .y_label_formatter(&log_tick)
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16))
                .draw()?;
            for (k, s) in l.series.iter().enumerate() {
                let c = PALETTE[k % PALETTE.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
                    .collect();
                chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?;
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, c.filled())))?;
                if let Some(f) = l.fits.get(k) {
                    chart.draw_series(DashedLineSeries::new(f.clone(), 8, 5, c.stroke_width(1)))?;
                }
            }
        }};
    }
    if l.log_x {
        body!(cb.build_cartesian_2d(xr.log_scale(), yr.log_scale())?);
    } else {
        let (lo, hi) = (xr.start, xr.end);
        body!(cb.build_cartesian_2d(lo..hi, yr.log_scale())?);
    }
    Ok(())
}
