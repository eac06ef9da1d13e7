//! Figures of `threepg calibrate` and `threepg predict`: posterior predictive bands with the
//! observations as points, and per quantity the trace of every chain beside its marginal
//! histogram. PNG or SVG with the font and the axis ticks of [`crate::plot`].

use crate::plot::{tick_label, tick_step, y_range, year_of, COLOURS};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use threepg_calibration::predictive::Band;
use threepg_calibration::Draws;
use threepg_core::{Observation, YearMonth};

/// A band to draw: its title, unit, the dates of its rows and observations.
pub struct BandPanel<'a> {
    pub title: String,
    pub unit: &'static str,
    pub band: &'a Band,
    pub dates: Vec<YearMonth>,
    pub observed: Vec<&'a Observation>,
}

/// Draws one panel per band: the area between the lowest and highest quantile, the middle
/// quantile as a line, the observations as points.
pub fn bands(path: &Path, shown: &Path, panels: &[BandPanel], labels: (&str, &str)) -> Result<(), String> {
    let cols = (panels.len() as f64).sqrt().ceil().max(1.0) as usize;
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (600 * cols as u32, 400 * rows as u32);
    crate::render!(path, shown, size, |root| band_panels(root, panels, cols, labels))
}

fn band_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[BandPanel],
    cols: usize,
    (outer, middle): (&str, &str),
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((panels.len().div_ceil(cols).max(1), cols));
    let colour = COLOURS[0];
    for (area, p) in areas.iter().zip(panels) {
        let q = p.band.values.first().map_or(0, Vec::len);
        let at = |m: usize, k: usize| p.band.values[m].get(k).copied().unwrap_or(f64::NAN);
        let x: Vec<f64> = p.dates.iter().map(|&d| year_of(d)).collect();
        let finite = |m: &usize| p.band.values[*m].iter().all(|v| v.is_finite());
        let months: Vec<usize> = (0..p.band.months.len()).filter(finite).collect();
        let ys =
            months.iter().flat_map(|&m| p.band.values[m].iter().copied()).chain(p.observed.iter().map(|o| o.value));
        let (lo, hi) = y_range(ys);
        let (x0, x1) = (x.first().copied().unwrap_or(0.0), x.last().copied().unwrap_or(1.0).max(x[0] + 0.1));
        let step = tick_step(hi - lo);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("year")
            .y_desc(if p.unit.is_empty() { "-" } else { p.unit })
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .x_labels(6)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_labels(6)
            .y_label_formatter(&|y| tick_label(*y, step))
            .draw()
            .map_err(err)?;
        if q >= 2 {
            let upper = months.iter().map(|&m| (x[m], at(m, q - 1)));
            let lower = months.iter().rev().map(|&m| (x[m], at(m, 0)));
            let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.25).filled())))
                .map_err(err)?
                .label(outer)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.mix(0.25).filled()));
        }
        let line: Vec<(f64, f64)> = months.iter().map(|&m| (x[m], at(m, q / 2))).collect();
        chart
            .draw_series(LineSeries::new(line, colour.stroke_width(2)))
            .map_err(err)?
            .label(middle)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        if !p.observed.is_empty() {
            let points = p.observed.iter().map(|o| Circle::new((year_of(o.date), o.value), 4, BLACK.filled()));
            chart
                .draw_series(points)
                .map_err(err)?
                .label("observed")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Draws, per quantity, the trace of every chain (left) and the histogram of all draws
/// (right), one row per quantity.
pub fn traces(path: &Path, shown: &Path, draws: &Draws) -> Result<(), String> {
    let size = (1100, 170 * draws.dim().max(1) as u32);
    crate::render!(path, shown, size, |root| trace_rows(root, draws))
}

fn trace_rows<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, draws: &Draws) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let rows = root.split_evenly((draws.dim().max(1), 1));
    let n = draws.draws();
    for (q, row) in rows.iter().enumerate().take(draws.dim()) {
        let name = &draws.names[q];
        let chains = draws.quantity(q);
        let all: Vec<f64> = chains.iter().flatten().copied().filter(|v| v.is_finite()).collect();
        let (lo, hi) = y_range(all.iter().copied());
        let step = tick_step(hi - lo);
        let (left, right) = row.split_horizontally(row.dim_in_pixel().0 * 2 / 3);
        let mut trace = ChartBuilder::on(&left)
            .caption(name, ("sans-serif", 14))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n.max(1) as f64, lo..hi)
            .map_err(err)?;
        trace
            .configure_mesh()
            .label_style(("sans-serif", 11))
            .x_labels(5)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_labels(4)
            .y_label_formatter(&|y| tick_label(*y, step))
            .draw()
            .map_err(err)?;
        for (c, chain) in chains.iter().enumerate() {
            let colour = COLOURS[c % COLOURS.len()];
            let line = chain.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(d, &v)| (d as f64, v));
            trace.draw_series(LineSeries::new(line, colour.mix(0.7).stroke_width(1))).map_err(err)?;
        }
        // the marginal histogram: 40 bins over the trace's range
        let bins = 40;
        let width = (hi - lo) / bins as f64;
        let mut counts = vec![0usize; bins];
        for v in &all {
            counts[(((v - lo) / width) as usize).min(bins - 1)] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.05;
        let mut hist = ChartBuilder::on(&right)
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(10)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(err)?;
        hist.configure_mesh()
            .label_style(("sans-serif", 11))
            .x_labels(4)
            .x_label_formatter(&|x| tick_label(*x, step))
            .y_labels(0)
            .disable_y_mesh()
            .draw()
            .map_err(err)?;
        let bars = counts.iter().enumerate().map(|(b, &k)| {
            let x = lo + b as f64 * width;
            Rectangle::new([(x, 0.0), (x + width, k as f64)], COLOURS[0].mix(0.6).filled())
        });
        hist.draw_series(bars).map_err(err)?;
    }
    Ok(())
}
