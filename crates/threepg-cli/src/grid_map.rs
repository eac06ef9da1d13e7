//! The map of `threepg grid --map`: two panels, the median over the draws of the first output
//! (its first variable, species and month) and the width of the interval between the first and
//! last quantiles, each cell coloured on a viridis scale with a colour bar, axes in the grid's
//! coordinates. PNG or SVG with the font of [`crate::plot`].

use crate::plot::{tick_label, tick_step};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;
use threepg_grid::{CellStats, GridError, GridSink, Layout, OutputLayout};

/// Collects, per cell with data, its coordinates and the two mapped values.
#[derive(Default)]
pub struct MapCollector {
    layout: Option<OutputLayout>,
    /// (x, y, middle, width) per cell.
    cells: Vec<(f64, f64, f64, f64)>,
    /// The statistics mapped: the middle one and the interval's ends (or the sd).
    middle: usize,
    width: Width,
}

#[derive(Default, Clone, Copy)]
enum Width {
    #[default]
    None,
    Interval(usize, usize),
    Sd(usize),
}

impl GridSink for MapCollector {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        if !layout.grid.has_coordinates() {
            return Err(GridError::Input("--map: the grid's cells have no x and y coordinates".into()));
        }
        let nq = layout.quantiles.len();
        self.middle = match layout.quantiles.iter().position(|&q| q == 0.5) {
            Some(i) => i,
            None if layout.moments => nq,
            None if nq > 0 => nq / 2,
            None => return Err(GridError::Input("--map: give quantiles or keep the mean".into())),
        };
        self.width = if nq >= 2 {
            Width::Interval(0, nq - 1)
        } else if layout.moments {
            Width::Sd(nq + 1)
        } else {
            Width::None
        };
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let layout = self.layout.as_ref().ok_or_else(|| GridError::Output("write before begin".into()))?;
        let n_stats = layout.stats.len();
        for (i, stats) in cells.iter().enumerate() {
            let (Some(stats), Some((x, y))) = (stats, layout.grid.xy(first + i)) else { continue };
            let v = &stats.values[..n_stats];
            let width = match self.width {
                Width::Interval(a, b) => v[b] - v[a],
                Width::Sd(s) => v[s],
                Width::None => f64::NAN,
            };
            self.cells.push((x, y, v[self.middle], width));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), GridError> {
        Ok(())
    }
}

impl MapCollector {
    /// Draws the map to `path` (`.png` or `.svg`); messages name `shown`.
    pub fn draw(&self, path: &Path, shown: &Path) -> Result<(), String> {
        let layout = self.layout.as_ref().ok_or("no grid was run")?;
        let (xs, ys): (Vec<f64>, Vec<f64>) = self.cells.iter().map(|c| (c.0, c.1)).unzip();
        let range = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let ((x0, x1), (y0, y1)) = (range(&xs), range(&ys));
        if !(x0.is_finite() && y0.is_finite()) {
            return Err("--map: no cell has data".into());
        }
        // cell size: the grid's spacing (a regular grid), else 1/100 of the extent
        let (dx, dy) = match &layout.grid.layout {
            Layout::Regular { x, y } => (spacing(&x.values), spacing(&y.values)),
            Layout::List { .. } => ((x1 - x0).max(1e-9) / 100.0, (y1 - y0).max(1e-9) / 100.0),
        };
        let (x0, x1, y0, y1) = (x0 - dx / 2.0, x1 + dx / 2.0, y0 - dy / 2.0, y1 + dy / 2.0);
        let panel_w = 640u32;
        let map_h = ((panel_w as f64 - 160.0) * (y1 - y0) / (x1 - x0)).clamp(200.0, 900.0) as u32;
        let size = (2 * panel_w, map_h + 110);
        let var = layout.variables[0];
        let what = format!("{} ({}), {}", var.name(), layout.species[0], layout.months[0]);
        let pct = |q: f64| threepg_io::Num(q * 100.0).to_string();
        let middle_title = if self.middle < layout.quantiles.len() {
            format!("{what}: {} % quantile", pct(layout.quantiles[self.middle]))
        } else {
            format!("{what}: mean")
        };
        let width_title = match self.width {
            Width::Interval(a, b) => {
                format!("width of the {}–{} % interval", pct(layout.quantiles[a]), pct(layout.quantiles[b]))
            }
            Width::Sd(_) => "standard deviation over the draws".to_string(),
            Width::None => "(no interval)".to_string(),
        };
        let names = match &layout.grid.layout {
            Layout::Regular { x, y } => (axis_name(x), axis_name(y)),
            Layout::List { xy: Some((x, y)), .. } => (axis_name(x), axis_name(y)),
            Layout::List { xy: None, .. } => ("x".to_string(), "y".to_string()),
        };
        let unit = var.info().unit;
        let panels = [
            (middle_title, self.cells.iter().map(|c| (c.0, c.1, c.2)).collect::<Vec<_>>()),
            (width_title, self.cells.iter().map(|c| (c.0, c.1, c.3)).collect::<Vec<_>>()),
        ];
        let bounds = (x0, x1, y0, y1, dx, dy);
        crate::render!(path, shown, size, |root| draw_all(root, &panels, bounds, &names, unit))
    }
}

fn spacing(v: &[f64]) -> f64 {
    if v.len() < 2 {
        1.0
    } else {
        ((v[v.len() - 1] - v[0]) / (v.len() - 1) as f64).abs()
    }
}

fn axis_name(c: &threepg_grid::Coord) -> String {
    let label = c.text("long_name").unwrap_or(&c.name).to_string();
    match c.text("units") {
        Some(u) => format!("{label} ({u})"),
        None => label,
    }
}

type Panel = (String, Vec<(f64, f64, f64)>);

fn draw_all<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    (x0, x1, y0, y1, dx, dy): (f64, f64, f64, f64, f64, f64),
    names: &(String, String),
    unit: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    for (area, (title, cells)) in root.split_evenly((1, 2)).iter().zip(panels) {
        let (map, bar) = area.split_horizontally(area.dim_in_pixel().0 - 90);
        let values: Vec<f64> = cells.iter().map(|c| c.2).filter(|v| v.is_finite()).collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (0.0, 1.0)
        };
        let colour = |v: f64| ViridisRGB.get_color(((v - lo) / (hi - lo)).clamp(0.0, 1.0) as f32);
        let mut chart = ChartBuilder::on(&map)
            .caption(title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        let (sx, sy) = (tick_step(x1 - x0), tick_step(y1 - y0));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&names.0)
            .y_desc(&names.1)
            .x_label_formatter(&|v| tick_label(*v, sx))
            .y_label_formatter(&|v| tick_label(*v, sy))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(cells.iter().filter(|c| c.2.is_finite()).map(|&(x, y, v)| {
                Rectangle::new([(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)], colour(v).filled())
            }))
            .map_err(|e| e.to_string())?;
        // the colour bar
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(50)
            .margin_right(5)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(|e| e.to_string())?;
        let step = tick_step(hi - lo);
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(unit)
            .y_label_formatter(&|v| tick_label(*v, step))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        let n = 100;
        scale
            .draw_series((0..n).map(|i| {
                let (a, b) = (lo + (hi - lo) * i as f64 / n as f64, lo + (hi - lo) * (i + 1) as f64 / n as f64);
                Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0).filled())
            }))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}
