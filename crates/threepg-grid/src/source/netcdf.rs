//! Grids from CF NetCDF files (NetCDF-4 or classic, through the netCDF-C library): climate
//! variables with dimensions `(time, y, x)` or `(time, cell)`, site and species values with
//! `(y, x)` or `(cell)`, an optional `mask` (0: skip the cell), coordinates, the CRS of the
//! variables' `grid_mapping`, and the time axis' `units` and `calendar`. Fill values
//! (`_FillValue`, `missing_value`) are no data; packed values (`scale_factor`, `add_offset`)
//! are unpacked. Climate units are checked against the model's ([`crate::cf::check_units`]).
//! Values are read block by block: for a regular grid, the rows that hold the block's cells.

use super::{checked, GridSource};
use crate::cell::{CLIMATE_OPTIONAL, CLIMATE_REQUIRED, SITE_VALUES, SPECIES_VALUES};
use crate::grid::{Attr, Coord, Crs, Grid, Layout};
use crate::{cf, CellData, GridError};
use netcdf::{AttributeValue, Extent};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A grid read from NetCDF files.
pub struct NetcdfGrid {
    files: Vec<(PathBuf, netcdf::File)>,
    grid: Grid,
    /// Where each of the grid's site, species and climate variables is, and the mask.
    site: Vec<Source>,
    species: Vec<Source>,
    climate: Vec<Source>,
    mask: Option<Source>,
    /// Columns of a regular grid (1 for a list of cells).
    nx: usize,
    /// Time steps.
    nt: usize,
}

/// A variable: its file and name, and its fill values and packing.
#[derive(Debug, Clone)]
struct Source {
    file: usize,
    name: String,
    fills: Vec<f64>,
    scale: f64,
    offset: f64,
}

fn attr_text(v: &netcdf::Variable, name: &str) -> Option<String> {
    match v.attribute_value(name)?.ok()? {
        AttributeValue::Str(s) => Some(s),
        AttributeValue::Strs(s) => Some(s.join(" ")),
        _ => None,
    }
}

fn attr_numbers(value: AttributeValue) -> Option<Vec<f64>> {
    use AttributeValue as A;
    Some(match value {
        A::Uchar(x) => vec![x as f64],
        A::Uchars(x) => x.into_iter().map(f64::from).collect(),
        A::Schar(x) => vec![x as f64],
        A::Schars(x) => x.into_iter().map(f64::from).collect(),
        A::Ushort(x) => vec![x as f64],
        A::Ushorts(x) => x.into_iter().map(f64::from).collect(),
        A::Short(x) => vec![x as f64],
        A::Shorts(x) => x.into_iter().map(f64::from).collect(),
        A::Uint(x) => vec![x as f64],
        A::Uints(x) => x.into_iter().map(f64::from).collect(),
        A::Int(x) => vec![x as f64],
        A::Ints(x) => x.into_iter().map(f64::from).collect(),
        A::Ulonglong(x) => vec![x as f64],
        A::Ulonglongs(x) => x.into_iter().map(|v| v as f64).collect(),
        A::Longlong(x) => vec![x as f64],
        A::Longlongs(x) => x.into_iter().map(|v| v as f64).collect(),
        A::Float(x) => vec![x as f64],
        A::Floats(x) => x.into_iter().map(f64::from).collect(),
        A::Double(x) => vec![x],
        A::Doubles(x) => x,
        A::Str(_) | A::Strs(_) => return None,
    })
}

/// A NetCDF attribute as the grid keeps it.
pub(crate) fn attr(value: AttributeValue) -> Option<Attr> {
    match value {
        AttributeValue::Str(s) => Some(Attr::Text(s)),
        AttributeValue::Strs(s) => Some(Attr::Text(s.join(" "))),
        other => attr_numbers(other).map(Attr::Numbers),
    }
}

fn attributes(v: &netcdf::Variable, skip: &[&str]) -> Vec<(String, Attr)> {
    v.attributes()
        .filter(|a| !skip.contains(&a.name()))
        .filter_map(|a| Some((a.name().to_string(), attr(a.value().ok()?)?)))
        .collect()
}

/// A dimension's name and length.
type Dim = (String, usize);

fn dims(v: &netcdf::Variable) -> Vec<Dim> {
    v.dimensions().iter().map(|d| (d.name(), d.len())).collect()
}

/// The EPSG code named by a grid mapping's attributes (`epsg_code = "EPSG:2056"`, or the last
/// `AUTHORITY["EPSG","2056"]` / `ID["EPSG",2056]` of its WKT).
fn epsg(attributes: &[(String, Attr)]) -> Option<u32> {
    let text = |n: &str| {
        attributes.iter().find_map(|(k, a)| match a {
            Attr::Text(t) if k == n => Some(t.clone()),
            _ => None,
        })
    };
    if let Some(code) =
        text("epsg_code").and_then(|t| t.to_ascii_uppercase().strip_prefix("EPSG:")?.trim().parse().ok())
    {
        return Some(code);
    }
    let wkt = text("crs_wkt").or_else(|| text("spatial_ref"))?;
    let at = wkt.rfind("\"EPSG\",")?;
    wkt[at + 7..].trim_start_matches(['"', ' ']).split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
}

impl NetcdfGrid {
    /// Opens the grid's files (their variables joined by name; each at most once).
    pub fn open(paths: &[&Path]) -> Result<NetcdfGrid, GridError> {
        let mut files = Vec::new();
        for p in paths {
            let f = netcdf::open(p)
                .map_err(|e| GridError::Input(format!("{}: cannot open as NetCDF: {e}", p.display())))?;
            files.push((p.to_path_buf(), f));
        }
        let shown = |i: usize| files[i].0.display().to_string();
        let find = |name: &str| -> Result<Option<usize>, GridError> {
            let mut at = None;
            for (i, (_, f)) in files.iter().enumerate() {
                if f.variable(name).is_some() {
                    if let Some(j) = at {
                        return Err(GridError::Input(format!(
                            "variable `{name}` is in two files: {} and {}",
                            shown(j),
                            shown(i)
                        )));
                    }
                    at = Some(i);
                }
            }
            Ok(at)
        };
        let source = |file: usize, name: &str| -> Source {
            let v = files[file].1.variable(name).expect("found");
            let mut fills = Vec::new();
            for a in ["_FillValue", "missing_value"] {
                if let Some(Ok(value)) = v.attribute_value(a) {
                    fills.extend(attr_numbers(value).unwrap_or_default());
                }
            }
            let number = |a: &str, default: f64| {
                v.attribute_value(a)
                    .and_then(|r| r.ok())
                    .and_then(attr_numbers)
                    .and_then(|x| x.first().copied())
                    .unwrap_or(default)
            };
            Source {
                file,
                name: name.to_string(),
                fills,
                scale: number("scale_factor", 1.0),
                offset: number("add_offset", 0.0),
            }
        };
        let mut climate = Vec::new();
        let mut climate_names = Vec::new();
        for name in CLIMATE_REQUIRED.iter().chain(CLIMATE_OPTIONAL.iter()) {
            if let Some(f) = find(name)? {
                climate.push(source(f, name));
                climate_names.push(*name);
            }
        }
        let all_names = || paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        if !climate.is_empty() {
            if let Some(missing) = CLIMATE_REQUIRED.iter().find(|n| !climate_names.contains(n)) {
                return Err(GridError::Input(format!(
                    "{}: the climate variable `{missing}` is missing (a grid with climate needs {})",
                    all_names(),
                    CLIMATE_REQUIRED.join(", ")
                )));
            }
        }
        let mut site = Vec::new();
        let mut site_names = Vec::new();
        for name in SITE_VALUES {
            if let Some(f) = find(name)? {
                site.push(source(f, name));
                site_names.push(name);
            }
        }
        let mut species = Vec::new();
        let mut species_names = Vec::new();
        for name in SPECIES_VALUES {
            if let Some(f) = find(name)? {
                species.push(source(f, name));
                species_names.push(name);
            }
        }
        let Some(first) = climate.first().or(site.first()).or(species.first()).cloned() else {
            return Err(GridError::Input(format!(
                "{}: no site, species or climate variable (named as r3PG's columns: {}, {}, {})",
                all_names(),
                CLIMATE_REQUIRED.join(", "),
                SITE_VALUES.join(", "),
                SPECIES_VALUES.join(", ")
            )));
        };
        let var = |s: &Source| files[s.file].1.variable(&s.name).expect("found");
        // the spatial dimensions: a climate variable's after its time, else a site variable's
        let (spatial, time): (Vec<Dim>, Option<Dim>) = match climate.first() {
            Some(c) => {
                let d = dims(&var(c));
                if !(2..=3).contains(&d.len()) {
                    return Err(GridError::Input(format!(
                        "{}: variable `{}` has dimensions ({}); climate needs (time, y, x) or (time, cell)",
                        shown(c.file),
                        c.name,
                        d.iter().map(|x| x.0.as_str()).collect::<Vec<_>>().join(", ")
                    )));
                }
                (d[1..].to_vec(), Some(d[0].clone()))
            }
            None => (dims(&var(&first)), None),
        };
        if !(1..=2).contains(&spatial.len()) {
            return Err(GridError::Input(format!(
                "{}: variable `{}` has {} spatial dimensions; a grid has (y, x) or (cell)",
                shown(first.file),
                first.name,
                spatial.len()
            )));
        }
        let spatial_names = spatial.iter().map(|x| x.0.as_str()).collect::<Vec<_>>().join(", ");
        for s in climate.iter() {
            let d = dims(&var(s));
            if d.len() != spatial.len() + 1 || d[1..] != spatial[..] || Some(&d[0]) != time.as_ref() {
                return Err(GridError::Input(format!(
                    "{}: variable `{}` has dimensions ({}), not ({}, {spatial_names}) as `{}`",
                    shown(s.file),
                    s.name,
                    d.iter().map(|x| x.0.as_str()).collect::<Vec<_>>().join(", "),
                    time.as_ref().map_or("time", |t| t.0.as_str()),
                    climate[0].name
                )));
            }
        }
        let mask = find("mask")?.map(|f| source(f, "mask"));
        for s in site.iter().chain(&species).chain(&mask) {
            let d = dims(&var(s));
            if d != spatial {
                return Err(GridError::Input(format!(
                    "{}: variable `{}` has dimensions ({}), not the grid's ({spatial_names})",
                    shown(s.file),
                    s.name,
                    d.iter().map(|x| x.0.as_str()).collect::<Vec<_>>().join(", ")
                )));
            }
        }
        for s in &climate {
            if let Some(units) = attr_text(&var(s), "units") {
                cf::check_units(&s.name, &units)
                    .map_err(|e| GridError::Input(format!("{}: variable `{}`: {e}", shown(s.file), s.name)))?;
            }
        }
        // coordinates: the variables named after the dimensions
        let coordinate = |name: &str, len: usize| -> Result<Coord, GridError> {
            for (path, f) in &files {
                if let Some(v) = f.variable(name) {
                    if dims(&v) == [(name.to_string(), len)] {
                        let values: Vec<f64> = v
                            .get_values::<f64, _>(..)
                            .map_err(|e| GridError::Input(format!("{}: coordinate `{name}`: {e}", path.display())))?;
                        return Ok(Coord {
                            name: name.to_string(),
                            values,
                            attributes: attributes(&v, &["_FillValue"]),
                        });
                    }
                }
            }
            Ok(Coord::new(name, (0..len).map(|i| i as f64).collect()))
        };
        let months = match &time {
            Some((name, n)) => {
                let (path, f) = files
                    .iter()
                    .find(|(_, f)| f.variable(name).is_some())
                    .ok_or_else(|| GridError::Input(format!("{}: no time coordinate `{name}`", shown(first.file))))?;
                let v = f.variable(name).expect("found");
                let at = |m: String| GridError::Input(format!("{}: time coordinate `{name}`: {m}", path.display()));
                let units = attr_text(&v, "units")
                    .ok_or_else(|| at("it has no `units` (e.g. days since 1900-01-01)".into()))?;
                let values: Vec<f64> = v.get_values::<f64, _>(..).map_err(|e| at(e.to_string()))?;
                let months = cf::months(&values, &units, attr_text(&v, "calendar").as_deref()).map_err(at)?;
                for (i, w) in months.windows(2).enumerate() {
                    if w[1] != w[0].plus(1) {
                        return Err(at(format!(
                            "step {} is in {} after {}: the climate needs one step per month, without gaps",
                            i + 2,
                            w[1],
                            w[0]
                        )));
                    }
                }
                Some((*months.first().ok_or_else(|| at("the time axis is empty".into()))?, *n))
            }
            None => None,
        };
        let layout = if spatial.len() == 2 {
            Layout::Regular { y: coordinate(&spatial[0].0, spatial[0].1)?, x: coordinate(&spatial[1].0, spatial[1].1)? }
        } else {
            let (name, n) = &spatial[0];
            let ids = match files.iter().find_map(|(_, f)| f.variable(name).filter(|v| dims(v) == spatial)) {
                Some(v) if matches!(v.vartype(), netcdf::types::NcVariableType::String) => (0..*n)
                    .map(|i| v.get_string(i).map_err(|e| GridError::Input(format!("coordinate `{name}`: {e}"))))
                    .collect::<Result<Vec<_>, _>>()?,
                _ => coordinate(name, *n)?.values.iter().map(|v| threepg_io::Num(*v).to_string()).collect(),
            };
            let pair = |a: &str, b: &str| -> Result<Option<(Coord, Coord)>, GridError> {
                let has = |v: &str| files.iter().any(|(_, f)| f.variable(v).is_some_and(|v| dims(&v) == spatial));
                if has(a) && has(b) {
                    let read = |v: &str| -> Result<Coord, GridError> {
                        let (path, f) = files.iter().find(|(_, f)| f.variable(v).is_some()).expect("found");
                        let var = f.variable(v).expect("found");
                        Ok(Coord {
                            name: v.to_string(),
                            values: var
                                .get_values::<f64, _>(..)
                                .map_err(|e| GridError::Input(format!("{}: `{v}`: {e}", path.display())))?,
                            attributes: attributes(&var, &["_FillValue"]),
                        })
                    };
                    Ok(Some((read(a)?, read(b)?)))
                } else {
                    Ok(None)
                }
            };
            Layout::List { ids, xy: pair("x", "y")?.or(pair("lon", "lat")?), noun: "cell" }
        };
        let crs = attr_text(&var(&first), "grid_mapping").and_then(|name| {
            let v = files.iter().find_map(|(_, f)| f.variable(&name))?;
            let attributes = attributes(&v, &[]);
            Some(Crs { epsg: epsg(&attributes), name, attributes })
        });
        let global = files[first.file]
            .1
            .attributes()
            .filter(|a| ["title", "institution", "source", "references", "comment"].contains(&a.name()))
            .filter_map(|a| Some((a.name().to_string(), attr(a.value().ok()?)?)))
            .collect();
        let nx = if spatial.len() == 2 { spatial[1].1 } else { 1 };
        let nt = time.as_ref().map_or(0, |t| t.1);
        let grid = Grid {
            layout,
            crs,
            site: site_names,
            species: species_names,
            climate: climate_names,
            months,
            attributes: global,
        };
        Ok(NetcdfGrid { files, grid, site, species, climate, mask, nx, nt })
    }

    /// The values of `s` for the rows (or cells) holding `cells`, unpacked, fill values as
    /// NaN, and the index of cell `k` in them is `(k − first) + offset`; per time step if
    /// `timed`, one after the other.
    fn values(&self, s: &Source, cells: &Range<usize>, timed: bool) -> Result<(Vec<f64>, usize, usize), GridError> {
        let (path, f) = &self.files[s.file];
        let v = f.variable(&s.name).expect("opened");
        let regular = matches!(self.grid.layout, Layout::Regular { .. });
        let (first, count, per_step) = if regular {
            let (r0, r1) = (cells.start / self.nx, (cells.end - 1) / self.nx + 1);
            (r0 * self.nx, (r1 - r0) * self.nx, (r1 - r0) * self.nx)
        } else {
            (cells.start, cells.len(), cells.len())
        };
        let mut extents: Vec<Extent> = Vec::new();
        if timed {
            extents.push((0..self.nt).into());
        }
        if regular {
            extents.push((first / self.nx..(first + count) / self.nx).into());
            extents.push((0..self.nx).into());
        } else {
            extents.push((first..first + count).into());
        }
        let mut values: Vec<f64> = v
            .get_values::<f64, _>(extents.as_slice())
            .map_err(|e| GridError::Input(format!("{}: reading `{}`: {e}", path.display(), s.name)))?;
        for x in &mut values {
            if s.fills.contains(x) || x.is_nan() {
                *x = f64::NAN;
            } else if s.scale != 1.0 || s.offset != 0.0 {
                *x = *x * s.scale + s.offset;
            }
        }
        Ok((values, cells.start - first, per_step))
    }
}

impl GridSource for NetcdfGrid {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn read(&mut self, cells: Range<usize>) -> Result<Vec<Option<CellData>>, GridError> {
        let read = |list: &[Source], timed: bool| -> Result<Vec<(Vec<f64>, usize, usize)>, GridError> {
            list.iter().map(|s| self.values(s, &cells, timed)).collect()
        };
        let (site, species, climate) =
            (read(&self.site, false)?, read(&self.species, false)?, read(&self.climate, true)?);
        let mask = self.mask.as_ref().map(|m| self.values(m, &cells, false)).transpose()?;
        let mut out = Vec::with_capacity(cells.len());
        for (i, k) in cells.clone().enumerate() {
            if let Some((m, offset, _)) = &mask {
                let v = m[offset + i];
                if v.is_nan() || v == 0.0 {
                    out.push(None);
                    continue;
                }
            }
            let data = CellData {
                site: site.iter().map(|(v, o, _)| v[o + i]).collect(),
                species: species.iter().map(|(v, o, _)| v[o + i]).collect(),
                climate: climate
                    .iter()
                    .map(|(v, o, step)| (0..self.nt).map(|t| v[t * step + o + i]).collect())
                    .collect(),
                climate_table: None,
            };
            let files = || self.files.iter().map(|(p, _)| p.display().to_string()).collect::<Vec<_>>().join(", ");
            out.push(checked(&self.grid, k, data).map_err(|e| GridError::Input(format!("{}: {e}", files())))?);
        }
        Ok(out)
    }
}

/// The model's units of a climate variable, as CF `units`.
fn model_units(name: &str) -> &'static str {
    match name {
        "tmp_min" | "tmp_max" | "tmp_ave" => "degC",
        "prcp" => "mm month-1",
        "srad" => "MJ m-2 d-1",
        "frost_days" => "days",
        "vpd_day" => "mbar",
        "co2" => "ppm",
        "d13catm" => "per mil",
        _ => "1",
    }
}

/// Writes the cells of `source` as a CF NetCDF-4 input file that [`NetcdfGrid::open`] reads
/// back to the same values: site, species and climate variables on the grid's dimensions
/// (NaN and `mask = 0` where a cell has no data), its coordinates, CRS and attributes, and a
/// `time` axis of the months (days since 1970-01-01 of each month's first day). For the
/// synthetic grid, or to turn tables by cell into NetCDF.
pub fn write_grid(source: &mut dyn GridSource, path: &Path) -> Result<(), GridError> {
    let err = |e: netcdf::Error| GridError::Output(format!("{}: {e}", path.display()));
    let grid = source.grid().clone();
    let n = grid.n_cells();
    let mut f = netcdf::create(path).map_err(err)?;
    let spatial: Vec<String> = match &grid.layout {
        Layout::Regular { x, y } => {
            f.add_dimension(&y.name, y.values.len()).map_err(err)?;
            f.add_dimension(&x.name, x.values.len()).map_err(err)?;
            vec![y.name.clone(), x.name.clone()]
        }
        Layout::List { ids, .. } => {
            f.add_dimension("cell", ids.len()).map_err(err)?;
            vec!["cell".into()]
        }
    };
    let coords: Vec<(crate::Coord, Vec<String>)> = match &grid.layout {
        Layout::Regular { x, y } => vec![(y.clone(), vec![y.name.clone()]), (x.clone(), vec![x.name.clone()])],
        Layout::List { xy: Some((x, y)), .. } => vec![(x.clone(), spatial.clone()), (y.clone(), spatial.clone())],
        Layout::List { xy: None, .. } => vec![],
    };
    for (c, dims) in &coords {
        let dims: Vec<&str> = dims.iter().map(String::as_str).collect();
        let mut v = f.add_variable::<f64>(&c.name, &dims).map_err(err)?;
        for (k, a) in &c.attributes {
            v.put_attribute(k, crate::sink::netcdf::attribute(a)).map_err(err)?;
        }
        v.put_values(&c.values, ..).map_err(err)?;
    }
    if let Layout::List { ids, .. } = &grid.layout {
        let mut v = f.add_string_variable("cell", &["cell"]).map_err(err)?;
        for (i, id) in ids.iter().enumerate() {
            v.put_string(id, i).map_err(err)?;
        }
    }
    if let Some(crs) = &grid.crs {
        let mut c = f.add_variable::<i32>(&crs.name, &[]).map_err(err)?;
        for (k, a) in &crs.attributes {
            c.put_attribute(k, crate::sink::netcdf::attribute(a)).map_err(err)?;
        }
    }
    let nt = grid.months.map_or(0, |m| m.1);
    if let Some((first, nt)) = grid.months {
        f.add_dimension("time", nt).map_err(err)?;
        let mut t = f.add_variable::<f64>("time", &["time"]).map_err(err)?;
        t.put_attribute("units", "days since 1970-01-01").map_err(err)?;
        t.put_attribute("calendar", "proleptic_gregorian").map_err(err)?;
        let days: Vec<f64> = (0..nt).map(|i| (first.plus(i as i64 - 1).end_days() + 1) as f64).collect();
        t.put_values(&days, ..).map_err(err)?;
    }
    let dims: Vec<&str> = spatial.iter().map(String::as_str).collect();
    let mut timed: Vec<&str> = vec!["time"];
    timed.extend(&dims);
    let names: Vec<(&str, bool)> = grid
        .site
        .iter()
        .chain(&grid.species)
        .map(|s| (*s, false))
        .chain(grid.climate.iter().map(|s| (*s, true)))
        .collect();
    for &(name, is_climate) in &names {
        let mut v = f.add_variable::<f64>(name, if is_climate { &timed } else { &dims }).map_err(err)?;
        v.set_fill_value(f64::NAN).map_err(err)?;
        if is_climate {
            v.put_attribute("units", model_units(name)).map_err(err)?;
        }
        if let Some(crs) = &grid.crs {
            v.put_attribute("grid_mapping", crs.name.as_str()).map_err(err)?;
        }
    }
    f.add_variable::<i32>("mask", &dims).map_err(err)?.put_attribute("long_name", "1: cell with data").map_err(err)?;
    for (k, a) in &grid.attributes {
        f.add_attribute(k, crate::sink::netcdf::attribute(a)).map_err(err)?;
    }
    f.add_attribute("Conventions", "CF-1.8").map_err(err)?;
    // every variable in full: one value per cell (per month), NaN without data
    let data = source.read(0..n)?;
    let mut columns: Vec<Vec<f64>> = names.iter().map(|&(_, c)| vec![f64::NAN; if c { nt * n } else { n }]).collect();
    let mut mask = vec![0i32; n];
    for (k, d) in data.iter().enumerate() {
        let Some(d) = d else { continue };
        mask[k] = 1;
        let values = d.site.iter().chain(&d.species).map(|&v| vec![v]).chain(d.climate.iter().cloned());
        for (col, (vals, &(_, is_climate))) in columns.iter_mut().zip(values.zip(&names)) {
            if is_climate {
                for (t, v) in vals.iter().enumerate() {
                    col[t * n + k] = *v;
                }
            } else {
                col[k] = vals[0];
            }
        }
    }
    for (&(name, _), col) in names.iter().zip(&columns) {
        f.variable_mut(name).expect("defined").put_values(col, ..).map_err(err)?;
    }
    f.variable_mut("mask").expect("defined").put_values(&mask, ..).map_err(err)?;
    f.close().map_err(err)
}
