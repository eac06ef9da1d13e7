//! Figures of `threepg sensitivity`: the Morris `μ*`–`σ` plane with labelled points, and
//! horizontal bars with confidence whiskers for Sobol and DGSM indices. One panel per
//! objective; PNG or SVG with the font and the axis ticks of [`crate::plot`].

use crate::plot::{tick_label, tick_step};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One bar series of a panel: a value and the half-width of its confidence interval per factor.
pub struct Bars {
    /// Legend label (`S1`, `ST`, `ST_upper`).
    pub label: &'static str,
    pub values: Vec<f64>,
    pub conf: Vec<f64>,
}

/// What a panel shows.
pub enum Kind {
    /// Morris: `μ*` (x) against `σ` (y), one labelled point per factor.
    Plane { mu_star: Vec<f64>, sigma: Vec<f64> },
    /// Sobol or DGSM: one row per factor (the largest first), a bar per series.
    Bars(Vec<Bars>),
}

/// One panel: the analysis of one objective.
pub struct Panel {
    pub title: String,
    pub kind: Kind,
}

/// Most factors shown as bars (the largest by the first series), and most points labelled in
/// the Morris plane (the largest `μ*`).
const MAX_BARS: usize = 30;
const MAX_LABELS: usize = 15;

const COLOURS: [RGBColor; 3] = [RGBColor(0, 114, 178), RGBColor(213, 94, 0), RGBColor(0, 158, 115)];

/// The default size: 700 × 520 pixels per panel, side by side up to two columns.
pub fn default_size(panels: usize, kind_is_bars: bool) -> (u32, u32) {
    let cols = panels.clamp(1, 2) as u32;
    let rows = panels.max(1).div_ceil(2) as u32;
    (700 * cols, if kind_is_bars { 640 } else { 520 } * rows)
}

/// Draws `panels` (factor names `names`) to `path` (`.png` or `.svg`); messages name `shown`.
pub fn draw(path: &Path, shown: &Path, names: &[String], panels: &[Panel], size: (u32, u32)) -> Result<(), String> {
    crate::render!(path, shown, size, |root| all(root, names, panels))
}

fn all<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, names: &[String], panels: &[Panel]) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let cols = panels.len().clamp(1, 2);
    let areas = root.split_evenly((panels.len().max(1).div_ceil(cols), cols));
    for (area, panel) in areas.iter().zip(panels) {
        match &panel.kind {
            Kind::Plane { mu_star, sigma } => plane(area, &panel.title, names, mu_star, sigma),
            Kind::Bars(series) => bars(area, &panel.title, names, series),
        }
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// `[0, max]` padded by 8 % (room for labels and whiskers), `[0, 1]` when everything is 0.
fn upper(values: impl Iterator<Item = f64>) -> f64 {
    let max = values.filter(|v| v.is_finite()).fold(0.0, f64::max);
    if max > 0.0 {
        max * 1.08
    } else {
        1.0
    }
}

fn plane<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    names: &[String],
    mu_star: &[f64],
    sigma: &[f64],
) -> DrawResult<DB> {
    let (x1, y1) = (upper(mu_star.iter().copied()), upper(sigma.iter().copied()));
    let (xs, ys) = (tick_step(x1), tick_step(y1));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc("μ* (mean |elementary effect|, per range of the factor)")
        .y_desc("σ (sd of the elementary effects)")
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 14))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|x| tick_label(*x, xs))
        .y_label_formatter(&|y| tick_label(*y, ys))
        .draw()?;
    // σ = μ*: above it, non-linearity and interactions dominate the factor's effect
    let diagonal = x1.min(y1);
    chart.draw_series(LineSeries::new([(0.0, 0.0), (diagonal, diagonal)], BLACK.mix(0.3).stroke_width(1)))?;
    let points = mu_star.iter().zip(sigma).map(|(&m, &s)| (m, s)).filter(|(m, s)| m.is_finite() && s.is_finite());
    chart.draw_series(points.map(|p| Circle::new(p, 4, COLOURS[0].filled())))?;
    let mut order: Vec<usize> = (0..names.len()).filter(|&j| mu_star[j] > 0.0 && mu_star[j].is_finite()).collect();
    order.sort_by(|&a, &b| mu_star[b].total_cmp(&mu_star[a]));
    let style = TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Left, VPos::Bottom));
    for &j in order.iter().take(MAX_LABELS) {
        if sigma[j].is_finite() {
            let (px, py) = chart.backend_coord(&(mu_star[j], sigma[j]));
            area.draw(&Text::new(names[j].clone(), (px + 5 - area_x(area), py - 3 - area_y(area)), style.clone()))?;
        }
    }
    Ok(())
}

/// The left and top pixel of `area` within the picture (text is drawn in the area's own
/// coordinates, the chart maps to the picture's).
fn area_x<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> i32 {
    area.get_base_pixel().0
}

fn area_y<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> i32 {
    area.get_base_pixel().1
}

fn bars<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    names: &[String],
    series: &[Bars],
) -> DrawResult<DB> {
    let Some(first) = series.first() else { return Ok(()) };
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by(|&a, &b| first.values[b].total_cmp(&first.values[a]).then(a.cmp(&b)));
    order.truncate(MAX_BARS);
    let n = order.len();
    let top = series.iter().flat_map(|s| order.iter().map(move |&j| s.values[j] + s.conf[j].max(0.0)));
    let x1 = upper(top);
    let xs = tick_step(x1);
    let longest = order.iter().map(|&j| names[j].chars().count()).max().unwrap_or(4) as u32;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(16 + 7 * longest)
        .build_cartesian_2d(0.0..x1, -0.5..(n as f64 - 0.5))?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_labels(6)
        .x_label_formatter(&|x| tick_label(*x, xs))
        .x_desc(series.iter().map(|s| s.label).collect::<Vec<_>>().join(", "))
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 14))
        .draw()?;
    let k = series.len() as f64;
    let height = 0.8 / k;
    let label = TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
    for (row, &j) in order.iter().enumerate() {
        // the largest at the top
        let y = (n - 1 - row) as f64;
        for (s, bars) in series.iter().enumerate() {
            let (lo, hi) = (y + 0.4 - (s as f64 + 1.0) * height, y + 0.4 - s as f64 * height);
            let (v, c) = (bars.values[j], bars.conf[j]);
            if !v.is_finite() {
                continue;
            }
            let colour = COLOURS[s % COLOURS.len()];
            chart.draw_series(std::iter::once(Rectangle::new(
                [(0.0, lo), (v.max(0.0), hi)],
                colour.mix(0.8).filled(),
            )))?;
            if c.is_finite() && c > 0.0 {
                let mid = 0.5 * (lo + hi);
                let whisker = [((v - c).max(0.0), mid), (v + c, mid)];
                chart.draw_series(LineSeries::new(whisker, BLACK.stroke_width(1)))?;
                for x in [(v - c).max(0.0), v + c] {
                    chart.draw_series(LineSeries::new(
                        [(x, mid - 0.3 * height), (x, mid + 0.3 * height)],
                        BLACK.stroke_width(1),
                    ))?;
                }
            }
        }
        let (px, py) = chart.backend_coord(&(0.0, y));
        area.draw(&Text::new(names[j].clone(), (px - 6 - area_x(area), py - area_y(area)), label.clone()))?;
    }
    // legend, top right
    let legend = TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let (w, _) = area.dim_in_pixel();
    for (s, bars) in series.iter().enumerate() {
        let (x, y) = (w as i32 - 150, 40 + 20 * s as i32);
        area.draw(&Rectangle::new([(x, y - 6), (x + 18, y + 6)], COLOURS[s % COLOURS.len()].mix(0.8).filled()))?;
        area.draw(&Text::new(format!("{} (± CI)", bars.label), (x + 24, y), legend.clone()))?;
    }
    Ok(())
}
