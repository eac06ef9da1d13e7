//! Trajectory plots: one panel per variable, one line per species, labelled axes with units,
//! and observations as points. PNG or SVG, drawn with a vendored font (DejaVu Sans) so that it
//! works on a machine without fonts.

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;
use threepg_core::Observation;
use threepg_core::{FullOutput, Var, YearMonth};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Observed values to draw as points.
#[derive(Debug, Clone, Default)]
pub struct Observations {
    pub points: Vec<Observation>,
}

impl Observations {
    /// Reads a table with a `date` column (YYYY-MM), optionally `species`, and one column per
    /// output variable (as `observ_solling.csv`; `threepg_io::read_observations`); empty cells
    /// are skipped. Without a `species` column the observations belong to the first species.
    pub fn read(path: &Path, species: &[String]) -> Result<Self, String> {
        let points = threepg_io::read_observations(path, species).map_err(|e| e.to_string())?;
        Ok(Observations { points })
    }
}

/// Draws a figure with `$draw` (a closure-like `|root| expression` taking a `&DrawingArea` of
/// either backend and returning `Result<(), String>`) into `$path`, a `.png` or `.svg` of
/// `$size` pixels; errors name `$shown`. (A macro, because the drawing code is generic over
/// plotters' backends.)
#[macro_export]
macro_rules! render {
    ($path:expr, $shown:expr, $size:expr, |$root:ident| $draw:expr) => {{
        use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};
        $crate::plot::register_vendored_font();
        let (path, shown): (&std::path::Path, &std::path::Path) = ($path, $shown);
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let result: Result<(), String> = match ext.as_str() {
            "png" => {
                let root = BitMapBackend::new(path, $size).into_drawing_area();
                let $root = &root;
                $draw.and_then(|_| root.present().map_err(|e| e.to_string()))
            }
            "svg" => {
                let root = SVGBackend::new(path, $size).into_drawing_area();
                let $root = &root;
                $draw.and_then(|_| root.present().map_err(|e| e.to_string()))
            }
            _ => return Err(format!("{}: plots are written as .png or .svg", shown.display())),
        };
        // the backends' errors are debug text (`ImageError(IoError(Os {..}))`): say it in words
        result.map_err(|_| format!("drawing {}: the picture could not be written (is the disk full?)", shown.display()))
    }};
}

/// Makes the vendored font plotters' "sans-serif" (once per process).
pub(crate) fn register_vendored_font() {
    REGISTER.call_once(|| {
        // the font is compiled in and valid: registering it cannot fail
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Decimal year of the middle of a month (for the time axis).
pub(crate) fn year_of(d: YearMonth) -> f64 {
    d.year as f64 + (d.month as f64 - 0.5) / 12.0
}

/// Draws the trajectories of `vars` to `path` (`.png` or `.svg`, `width` × `height` pixels);
/// messages name `shown`.
pub fn draw(
    path: &Path,
    shown: &Path,
    out: &FullOutput,
    species: &[&str],
    vars: &[Var],
    obs: &Observations,
    size: (u32, u32),
) -> Result<(), String> {
    crate::render!(path, shown, size, |root| panels(root, out, species, vars, obs))
}

pub(crate) const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Height of the legend strip above the panels (pixels).
const LEGEND: u32 = 30;

fn panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    out: &FullOutput,
    species: &[&str],
    vars: &[Var],
    obs: &Observations,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    // one legend for the whole figure, above the panels, where it hides nothing
    let (legend, body) = root.split_vertically(LEGEND);
    let font = ("sans-serif", 14).into_font();
    let mut x = 10;
    for (s, name) in species.iter().enumerate() {
        let colour = COLOURS[s % COLOURS.len()];
        legend.draw(&PathElement::new(vec![(x, 15), (x + 24, 15)], colour.stroke_width(2))).map_err(err)?;
        legend.draw(&Text::new(name.to_string(), (x + 30, 8), font.clone())).map_err(err)?;
        x += 30 + 9 * name.chars().count() as i32 + 24;
    }
    if !obs.points.is_empty() {
        legend.draw(&Circle::new((x + 4, 15), 4, BLACK.filled())).map_err(err)?;
        legend.draw(&Text::new("observed", (x + 14, 8), font.clone())).map_err(err)?;
    }
    let cols = (vars.len() as f64).sqrt().ceil().max(1.0) as usize;
    let rows = vars.len().div_ceil(cols);
    let areas = body.split_evenly((rows, cols));
    let first = year_of(out.dates[0]);
    let last = year_of(*out.dates.last().unwrap_or(&out.dates[0])).max(first + 1.0 / 12.0);
    // room for a point's full circle at either edge
    let xpad = ((last - first) * 0.02).max(1.0 / 12.0);
    let (x0, x1) = (first - xpad, last + xpad);
    for (area, &v) in areas.iter().zip(vars) {
        let info = v.info();
        let series: Vec<Vec<(f64, f64)>> = (0..species.len())
            .map(|s| {
                (0..out.n_months())
                    .filter_map(|m| out.get(m, s, v).filter(|x| x.is_finite()).map(|x| (year_of(out.dates[m]), x)))
                    .collect()
            })
            .collect();
        let points: Vec<(usize, f64, f64)> =
            obs.points.iter().filter(|p| p.variable == v).map(|p| (p.species, year_of(p.date), p.value)).collect();
        let ys = series.iter().flatten().map(|p| p.1).chain(points.iter().map(|p| p.2));
        let (lo, hi) = y_range(ys);
        let step = tick_step(hi - lo);
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{} ({})", info.name, info.group), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("year")
            .y_desc(if info.unit.is_empty() { "-".to_string() } else { info.unit.to_string() })
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .x_labels(6)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_labels(6)
            .y_label_formatter(&|y| tick_label(*y, step))
            .draw()
            .map_err(err)?;
        for (s, line) in series.into_iter().enumerate() {
            let colour = COLOURS[s % COLOURS.len()];
            chart.draw_series(LineSeries::new(line, colour.stroke_width(2))).map_err(err)?;
        }
        for &(s, x, y) in &points {
            let colour = COLOURS[s % COLOURS.len()];
            chart.draw_series(std::iter::once(Circle::new((x, y), 4, colour.filled()))).map_err(err)?;
        }
    }
    Ok(())
}

/// The y axis of a panel: the values' range padded by 5 % on each side, so that points at the
/// extremes show whole. A flat series (all values equal to within round-off, as `height_rel`
/// of a single species) gets a range of ±10 % around its value (±1 around 0), so that its ticks
/// differ.
pub(crate) fn y_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-9 * scale || scale == 0.0 {
        let mid = 0.5 * (lo + hi);
        let half = if mid == 0.0 { 1.0 } else { 0.1 * mid.abs() };
        return (mid - half, mid + half);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// About the distance between two of six ticks over a span (a power of ten times 1, 2 or 5).
pub(crate) fn tick_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|&s| s >= raw).unwrap_or(10.0 * p)
}

/// A tick value as people write it: as many decimals as the tick step needs, no `-0`, no `.0`.
pub(crate) fn tick_label(y: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let y = if y.abs() < 1e-9 * step { 0.0 } else { y };
    let s = format!("{y:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_read_as_people_write_them() {
        assert_eq!(tick_label(1400.0, tick_step(1000.0)), "1400");
        assert_eq!(tick_label(-0.0, 0.2), "0.0");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(-1e-13, 1.0), "0");
        assert_eq!(tick_label(-1e-17, 0.05), "0.00");
        assert_eq!(tick_label(0.3, tick_step(0.6)), "0.3");
        assert_eq!(tick_label(0.25, tick_step(0.3)), "0.25");
        assert_eq!(tick_label(3.0, tick_step(6.0)), "3");
        // a flat series of round-off noise gets distinct ticks
        let (lo, hi) = y_range([1.0, 1.0 + 2e-16, 1.0 - 1e-16].into_iter());
        assert!((lo - 0.9).abs() < 1e-12 && (hi - 1.1).abs() < 1e-12, "{lo} {hi}");
        let step = tick_step(hi - lo);
        let labels: Vec<String> = (0..5).map(|k| tick_label(0.9 + k as f64 * step, step)).collect();
        assert_eq!(labels, ["0.90", "0.95", "1.00", "1.05", "1.10"]);
        assert_eq!(y_range([0.0, 0.0].into_iter()), (-1.0, 1.0));
        let (lo, hi) = y_range([10.0, 20.0].into_iter());
        assert!(lo < 10.0 && hi > 20.0);
    }
}
