//! Trajectory plots: one panel per variable, one line per species, labelled axes with units,
//! and observations as points. PNG or SVG, drawn with a vendored font (DejaVu Sans) so that it
//! works on a machine without fonts.

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;
use threepg_core::{FullOutput, Var, YearMonth};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Observed values: (species, or None for every species; date; variable; value).
#[derive(Debug, Clone, Default)]
pub struct Observations {
    pub points: Vec<(Option<String>, YearMonth, Var, f64)>,
}

impl Observations {
    /// Reads a table with a `date` column (YYYY-MM or YYYY-MM-DD), optionally `species`, and
    /// one column per output variable (as `observ_solling.csv`); empty cells are skipped.
    pub fn read(path: &Path) -> Result<Self, String> {
        let place = path.display();
        let mut rdr = csv::Reader::from_path(path).map_err(|e| format!("{place}: {e}"))?;
        let headers = rdr.headers().map_err(|e| format!("{place}: {e}"))?.clone();
        let date_col = headers.iter().position(|h| h == "date").ok_or_else(|| format!("{place}: no `date` column"))?;
        let species_col = headers.iter().position(|h| h == "species");
        let mut vars = Vec::new();
        for (i, h) in headers.iter().enumerate() {
            if i == date_col || Some(i) == species_col {
                continue;
            }
            let v = Var::from_name(h).ok_or_else(|| format!("{place}, column \"{h}\": not an output variable of the model"))?;
            vars.push((i, v));
        }
        let mut points = Vec::new();
        for (r, rec) in rdr.records().enumerate() {
            let row = r + 2;
            let rec = rec.map_err(|e| format!("{place}, row {row}: {e}"))?;
            let d = &rec[date_col];
            let date = parse_month(d).ok_or_else(|| format!("{place}, row {row}, column \"date\": `{d}` is not YYYY-MM"))?;
            let sp = species_col.map(|c| rec[c].to_string());
            for &(i, v) in &vars {
                let cell = rec[i].trim();
                if cell.is_empty() || cell == "NA" {
                    continue;
                }
                let x: f64 = cell
                    .parse()
                    .map_err(|_| format!("{place}, row {row}, column \"{}\": `{cell}` is not a number", v.name()))?;
                points.push((sp.clone(), date, v, x));
            }
        }
        Ok(Observations { points })
    }
}

fn parse_month(s: &str) -> Option<YearMonth> {
    let mut it = s.trim().split('-');
    let y = it.next()?.parse().ok()?;
    let m = it.next()?.parse().ok().filter(|m| (1..=12).contains(m))?;
    Some(YearMonth::new(y, m))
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
        let points: Vec<(usize, f64, f64)> = obs
            .points
            .iter()
            .filter(|p| p.2 == v)
            .flat_map(|p| {
                let idx: Vec<usize> = match &p.0 {
                    Some(name) => species.iter().position(|s| s == name).into_iter().collect(),
                    None => (0..species.len()).collect(),
                };
                idx.into_iter().map(move |s| (s, year_of(p.1), p.3))
            })
            .collect();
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
