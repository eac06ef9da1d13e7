//! Trajectory plots: one panel per variable, one line per species, labelled axes with units,
//! and observations as points. PNG or SVG, drawn with a vendored font (DejaVu Sans) so that it
//! works on a machine without fonts.

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;
use threepg_core::{FullOutput, Var, YearMonth};
use threepg_diff::{LogLikelihood, Observation};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Observed values to draw as points.
#[derive(Debug, Clone, Default)]
pub struct Observations {
    pub points: Vec<Observation>,
}

impl Observations {
    /// Reads a table with a `date` column (YYYY-MM), optionally `species`, and one column per
    /// output variable (as `observ_solling.csv`); empty cells are skipped. Without a `species`
    /// column the observations belong to the first species.
    pub fn read(path: &Path, species: &[String]) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let points = LogLikelihood::observations_from_csv(&text, species).map_err(|e| format!("{}, {e}", path.display()))?;
        Ok(Observations { points })
    }
}

/// Decimal year of the middle of a month (for the time axis).
fn year_of(d: YearMonth) -> f64 {
    d.year as f64 + (d.month as f64 - 0.5) / 12.0
}

/// Draws the trajectories of `vars` to `path` (`.png` or `.svg`, `width` × `height` pixels).
pub fn draw(
    path: &Path,
    out: &FullOutput,
    species: &[&str],
    vars: &[Var],
    obs: &Observations,
    size: (u32, u32),
) -> Result<(), String> {
    REGISTER.call_once(|| {
        // the font is compiled in and valid: registering it cannot fail
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let result = match ext.as_str() {
        "png" => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            panels(&root, out, species, vars, obs).and_then(|_| root.present().map_err(|e| e.to_string()))
        }
        "svg" => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            panels(&root, out, species, vars, obs).and_then(|_| root.present().map_err(|e| e.to_string()))
        }
        _ => return Err(format!("{}: plots are written as .png or .svg", path.display())),
    };
    result.map_err(|e| format!("drawing {}: {e}", path.display()))
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

fn panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    out: &FullOutput,
    species: &[&str],
    vars: &[Var],
    obs: &Observations,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let cols = (vars.len() as f64).sqrt().ceil().max(1.0) as usize;
    let rows = vars.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    let x0 = year_of(out.dates[0]);
    let x1 = year_of(*out.dates.last().unwrap_or(&out.dates[0])).max(x0 + 1.0 / 12.0);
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
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{} ({})", info.name, info.group), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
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
            .draw()
            .map_err(err)?;
        for (s, line) in series.into_iter().enumerate() {
            let colour = COLOURS[s % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                .map_err(err)?
                .label(species[s].to_string())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        for &(s, x, y) in &points {
            let colour = COLOURS[s % COLOURS.len()];
            chart.draw_series(std::iter::once(Circle::new((x, y), 4, colour.filled()))).map_err(err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}
