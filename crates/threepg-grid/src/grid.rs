//! The cells of a grid: their layout and coordinates, and what the grid's files give per cell.

use crate::GridError;
use std::ops::Range;
use threepg_core::YearMonth;

/// An attribute value carried from the input to the output (NetCDF attributes, CRS).
#[derive(Debug, Clone, PartialEq)]
pub enum Attr {
    /// Text.
    Text(String),
    /// Numbers.
    Numbers(Vec<f64>),
}

/// A coordinate: its name, its values and its attributes (`units`, `standard_name`, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Coord {
    /// Name (`x`, `y`, `lon`, `lat`, `E`, ...).
    pub name: String,
    /// Values: one per column (x) or row (y) of a regular grid, one per cell of a list.
    pub values: Vec<f64>,
    /// Attributes, in order.
    pub attributes: Vec<(String, Attr)>,
}

impl Coord {
    /// A coordinate without attributes.
    pub fn new(name: &str, values: Vec<f64>) -> Self {
        Coord { name: name.to_string(), values, attributes: Vec::new() }
    }

    /// The text attribute `name`, if any.
    pub fn text(&self, name: &str) -> Option<&str> {
        self.attributes.iter().find_map(|(n, a)| match a {
            Attr::Text(t) if n == name => Some(t.as_str()),
            _ => None,
        })
    }
}

/// A coordinate reference system: a CF grid-mapping variable's name and attributes (such as
/// `grid_mapping_name`, `crs_wkt`, `spatial_ref`), and the EPSG code where known.
#[derive(Debug, Clone, PartialEq)]
pub struct Crs {
    /// The grid-mapping variable's name (`crs` by default).
    pub name: String,
    /// Its attributes.
    pub attributes: Vec<(String, Attr)>,
    /// The EPSG code, if known (GeoTIFF and map labels).
    pub epsg: Option<u32>,
}

/// How the cells are laid out.
#[derive(Debug, Clone, PartialEq)]
pub enum Layout {
    /// A regular grid of `y.len()` rows by `x.len()` columns; cell `k` is row `k / nx`,
    /// column `k % nx` (row-major, as NetCDF stores `(y, x)`).
    Regular {
        /// Column coordinate.
        x: Coord,
        /// Row coordinate.
        y: Coord,
    },
    /// A list of cells with ids, optionally with a coordinate pair per cell.
    List {
        /// The id of each cell, as written in the input.
        ids: Vec<String>,
        /// Per-cell x and y, if the input has them.
        xy: Option<(Coord, Coord)>,
        /// What the input calls its entries, in messages: `cell`, or `site` (a table of sites).
        noun: &'static str,
    },
}

/// A grid: the layout of its cells and the names of the values its files give per cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The cells.
    pub layout: Layout,
    /// The CRS, if the input names one.
    pub crs: Option<Crs>,
    /// Site values given per cell (names of [`crate::SITE_VALUES`]), in the order of
    /// [`crate::CellData::site`].
    pub site: Vec<&'static str>,
    /// Species initial values given per cell (names of [`crate::SPECIES_VALUES`]; each sets
    /// every species of the stand), in the order of [`crate::CellData::species`].
    pub species: Vec<&'static str>,
    /// Climate variables given per cell (names of [`crate::CLIMATE_REQUIRED`] and
    /// [`crate::CLIMATE_OPTIONAL`]), in the order of [`crate::CellData::climate`]; empty when
    /// every cell takes the stand's climate.
    pub climate: Vec<&'static str>,
    /// The first month of the per-cell climate and its number of months (the same for every
    /// cell); `None` without per-cell climate.
    pub months: Option<(YearMonth, usize)>,
    /// Global attributes of the input carried to the outputs (`title`, `source`, ...).
    pub attributes: Vec<(String, Attr)>,
}

impl Grid {
    /// Number of cells (with data or not).
    pub fn n_cells(&self) -> usize {
        match &self.layout {
            Layout::Regular { x, y } => x.values.len() * y.values.len(),
            Layout::List { ids, .. } => ids.len(),
        }
    }

    /// How messages name cell `k`: `cell 17 (y = 1200500, x = 2600500)` or `cell "CH-17"`.
    pub fn describe(&self, k: usize) -> String {
        match &self.layout {
            Layout::Regular { x, y } => {
                let nx = x.values.len();
                let (row, col) = (k / nx, k % nx);
                format!(
                    "cell {k} ({} = {}, {} = {})",
                    y.name,
                    threepg_io::Num(y.values[row]),
                    x.name,
                    threepg_io::Num(x.values[col])
                )
            }
            Layout::List { ids, noun, .. } => format!("{noun} `{}`", ids[k]),
        }
    }

    /// What messages call the cells: `cell`, or `site` for a table of sites.
    pub fn noun(&self) -> &'static str {
        match &self.layout {
            Layout::List { noun, .. } => noun,
            Layout::Regular { .. } => "cell",
        }
    }

    /// Whether the cells have x and y coordinates.
    pub fn has_coordinates(&self) -> bool {
        !matches!(self.layout, Layout::List { xy: None, .. })
    }

    /// The x and y of cell `k`, if the grid has coordinates.
    pub fn xy(&self, k: usize) -> Option<(f64, f64)> {
        match &self.layout {
            Layout::Regular { x, y } => {
                let nx = x.values.len();
                Some((x.values[k % nx], y.values[k / nx]))
            }
            Layout::List { xy: Some((x, y)), .. } => Some((x.values[k], y.values[k])),
            Layout::List { xy: None, .. } => None,
        }
    }

    /// The id of cell `k` in tables by cell: its index for a regular grid, its id for a list.
    pub fn id(&self, k: usize) -> String {
        match &self.layout {
            Layout::Regular { .. } => k.to_string(),
            Layout::List { ids, .. } => ids[k].clone(),
        }
    }
}

/// Parses a slice of cells `START:END` (0-based, END excluded; either may be left out:
/// `:1000`, `1000:`) of a grid of `n` cells.
pub fn parse_cells(text: &str, n: usize) -> Result<Range<usize>, GridError> {
    let bad = |why: &str| GridError::Input(format!("--cells `{text}`: {why}"));
    let (a, b) = text.split_once(':').ok_or_else(|| bad("give START:END, e.g. 0:1000 (0-based, END excluded)"))?;
    let number = |s: &str, default: usize| -> Result<usize, GridError> {
        let s = s.trim();
        if s.is_empty() {
            Ok(default)
        } else {
            s.parse::<usize>().map_err(|_| bad(&format!("`{s}` is not a cell index (0, 1, 2, ...)")))
        }
    };
    let (start, end) = (number(a, 0)?, number(b, n)?);
    if start >= end {
        return Err(bad("START must be less than END"));
    }
    if end > n {
        return Err(bad(&format!("the grid has {n} cells (0 to {})", n.saturating_sub(1))));
    }
    Ok(start..end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_slices() {
        assert_eq!(parse_cells("0:10", 100).unwrap(), 0..10);
        assert_eq!(parse_cells(":10", 100).unwrap(), 0..10);
        assert_eq!(parse_cells("90:", 100).unwrap(), 90..100);
        assert!(parse_cells("10:10", 100).unwrap_err().to_string().contains("less than END"));
        assert!(parse_cells("0:101", 100).unwrap_err().to_string().contains("100 cells (0 to 99)"));
        assert!(parse_cells("a:3", 100).unwrap_err().to_string().contains("`a` is not a cell index"));
        assert!(parse_cells("7", 100).unwrap_err().to_string().contains("START:END"));
    }
}
