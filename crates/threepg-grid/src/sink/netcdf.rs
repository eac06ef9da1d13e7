//! The statistics as a CF NetCDF-4 file on the input's grid: dimensions `time` (the output
//! months, as month-end days since 1970-01-01), `species`, `quantile`, `draw` (with
//! `--every-draw`) and the grid's `(y, x)` or `(cell)`, with its coordinates, CRS and global
//! attributes kept. Per output variable: `VAR(time, species, quantile, y, x)` (the quantiles),
//! `VAR_mean` and `VAR_sd`, `VAR_n` (the draws with a finite value) and `VAR_draws`, with
//! `units`, `long_name` and `grid_mapping`. Cells without data, and those outside a slice of
//! the cells, are NaN (`VAR_n`: -1).

use super::{GridSink, OutputLayout};
use crate::grid::{Attr, Layout};
use crate::{CellStats, GridError};
use netcdf::{AttributeValue, Extent};
use std::path::{Path, PathBuf};

/// A NetCDF file written block by block.
pub struct NetcdfSink {
    path: PathBuf,
    file: Option<netcdf::FileMut>,
    layout: Option<OutputLayout>,
}

impl NetcdfSink {
    /// A sink creating the file `path` (replacing one that exists).
    pub fn new(path: &Path) -> Self {
        NetcdfSink { path: path.to_path_buf(), file: None, layout: None }
    }
}

/// An attribute as NetCDF writes it.
pub(crate) fn attribute(a: &Attr) -> AttributeValue {
    match a {
        Attr::Text(t) => AttributeValue::Str(t.clone()),
        Attr::Numbers(x) if x.len() == 1 => AttributeValue::Double(x[0]),
        Attr::Numbers(x) => AttributeValue::Doubles(x.clone()),
    }
}

impl NetcdfSink {
    fn error(&self, e: impl std::fmt::Display) -> GridError {
        GridError::Output(format!("{}: {e}", self.path.display()))
    }

    /// The grid's dimensions' names.
    fn spatial(layout: &OutputLayout) -> Vec<String> {
        match &layout.grid.layout {
            Layout::Regular { x, y } => vec![y.name.clone(), x.name.clone()],
            Layout::List { .. } => vec!["cell".into()],
        }
    }
}

impl GridSink for NetcdfSink {
    fn begin(&mut self, layout: &OutputLayout) -> Result<(), GridError> {
        let mut f = netcdf::create(&self.path).map_err(|e| self.error(e))?;
        let err = |e: netcdf::Error| GridError::Output(format!("{}: {e}", self.path.display()));
        let spatial = Self::spatial(layout);
        f.add_dimension("time", layout.months.len()).map_err(err)?;
        f.add_dimension("species", layout.species.len()).map_err(err)?;
        let nq = layout.quantiles.len();
        if nq > 0 {
            f.add_dimension("quantile", nq).map_err(err)?;
        }
        if !layout.draws.is_empty() {
            f.add_dimension("draw", layout.draws.len()).map_err(err)?;
        }
        let put_coord = |f: &mut netcdf::FileMut, c: &crate::Coord, dims: &[&str]| -> Result<(), GridError> {
            let mut v = f.add_variable::<f64>(&c.name, dims).map_err(err)?;
            for (k, a) in &c.attributes {
                v.put_attribute(k, attribute(a)).map_err(err)?;
            }
            v.put_values(&c.values, ..).map_err(err)?;
            Ok(())
        };
        match &layout.grid.layout {
            Layout::Regular { x, y } => {
                f.add_dimension(&y.name, y.values.len()).map_err(err)?;
                f.add_dimension(&x.name, x.values.len()).map_err(err)?;
                put_coord(&mut f, y, &[y.name.as_str()])?;
                put_coord(&mut f, x, &[x.name.as_str()])?;
            }
            Layout::List { ids, xy, .. } => {
                f.add_dimension("cell", ids.len()).map_err(err)?;
                let mut v = f.add_string_variable("cell", &["cell"]).map_err(err)?;
                v.put_attribute("long_name", "cell id").map_err(err)?;
                for (i, id) in ids.iter().enumerate() {
                    v.put_string(id, i).map_err(err)?;
                }
                if let Some((x, y)) = xy {
                    put_coord(&mut f, x, &["cell"])?;
                    put_coord(&mut f, y, &["cell"])?;
                }
            }
        }
        {
            let mut t = f.add_variable::<f64>("time", &["time"]).map_err(err)?;
            t.put_attribute("units", "days since 1970-01-01").map_err(err)?;
            t.put_attribute("calendar", "proleptic_gregorian").map_err(err)?;
            t.put_attribute("long_name", "last day of the output month").map_err(err)?;
            let days: Vec<f64> = layout.months.iter().map(|m| m.end_days() as f64).collect();
            t.put_values(&days, ..).map_err(err)?;
        }
        {
            let mut s = f.add_string_variable("species", &["species"]).map_err(err)?;
            for (i, name) in layout.species.iter().enumerate() {
                s.put_string(name, i).map_err(err)?;
            }
        }
        if nq > 0 {
            let mut q = f.add_variable::<f64>("quantile", &["quantile"]).map_err(err)?;
            q.put_attribute("long_name", "probability of the quantile over the draws").map_err(err)?;
            q.put_values(&layout.quantiles, ..).map_err(err)?;
        }
        if !layout.draws.is_empty() {
            let mut d = f.add_string_variable("draw", &["draw"]).map_err(err)?;
            for (i, id) in layout.draws.iter().enumerate() {
                d.put_string(id, i).map_err(err)?;
            }
        }
        if let Some(crs) = &layout.grid.crs {
            let mut c = f.add_variable::<i32>(&crs.name, &[]).map_err(err)?;
            for (k, a) in &crs.attributes {
                c.put_attribute(k, attribute(a)).map_err(err)?;
            }
        }
        let with = |extra: &[&str]| -> Vec<String> {
            let mut d = vec!["time".to_string(), "species".to_string()];
            d.extend(extra.iter().map(|s| s.to_string()));
            d.extend(spatial.iter().cloned());
            d
        };
        for var in &layout.variables {
            let info = var.info();
            let mut add = |name: String, dims: Vec<String>, what: &str, int: bool| -> Result<(), GridError> {
                let dims: Vec<&str> = dims.iter().map(String::as_str).collect();
                let mut v = if int {
                    let mut v = f.add_variable::<i32>(&name, &dims).map_err(err)?;
                    v.set_fill_value(-1i32).map_err(err)?;
                    v
                } else {
                    let mut v = f.add_variable::<f64>(&name, &dims).map_err(err)?;
                    v.set_fill_value(f64::NAN).map_err(err)?;
                    v.put_attribute("units", info.unit).map_err(err)?;
                    v
                };
                v.put_attribute("long_name", format!("{}: {what}", info.description)).map_err(err)?;
                if let Some(crs) = &layout.grid.crs {
                    v.put_attribute("grid_mapping", crs.name.as_str()).map_err(err)?;
                }
                Ok(())
            };
            if nq > 0 {
                add(var.name().to_string(), with(&["quantile"]), "quantiles over the draws", false)?;
            }
            if layout.moments {
                add(format!("{}_mean", var.name()), with(&[]), "mean over the draws", false)?;
                add(format!("{}_sd", var.name()), with(&[]), "standard deviation over the draws", false)?;
            }
            add(format!("{}_n", var.name()), with(&[]), "draws with a finite value", true)?;
            if !layout.draws.is_empty() {
                add(format!("{}_draws", var.name()), with(&["draw"]), "every draw", false)?;
            }
        }
        f.add_attribute("Conventions", "CF-1.8").map_err(err)?;
        for (k, a) in &layout.grid.attributes {
            f.add_attribute(k, attribute(a)).map_err(err)?;
        }
        for (k, v) in &layout.metadata {
            f.add_attribute(k, v.as_str()).map_err(err)?;
        }
        f.add_attribute("history", format!("threepg grid {}", env!("CARGO_PKG_VERSION"))).map_err(err)?;
        self.file = Some(f);
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn write(&mut self, first: usize, cells: &[Option<CellStats>]) -> Result<(), GridError> {
        let (Some(f), Some(layout)) = (self.file.as_mut(), self.layout.as_ref()) else {
            return Err(GridError::Output("write before begin".into()));
        };
        let path = self.path.display().to_string();
        let err = |e: netcdf::Error| GridError::Output(format!("{path}: {e}"));
        // runs of consecutive cells in one row of the grid (the whole block for a list)
        let nx = match &layout.grid.layout {
            Layout::Regular { x, .. } => x.values.len(),
            Layout::List { ids, .. } => ids.len().max(1),
        };
        let regular = matches!(layout.grid.layout, Layout::Regular { .. });
        let mut segments = Vec::new();
        let mut k = first;
        while k < first + cells.len() {
            let end = ((k / nx + 1) * nx).min(first + cells.len());
            segments.push(k..end);
            k = end;
        }
        let (nt, ns) = (layout.months.len(), layout.species.len());
        let nq = layout.quantiles.len();
        let n_stats = layout.stats.len();
        let nd = layout.draws.len();
        for (v, var) in layout.variables.iter().enumerate() {
            for seg in &segments {
                let len = seg.len();
                let place = |extra: Option<usize>| -> Vec<Extent> {
                    let mut e: Vec<Extent> = vec![(0..nt).into(), (0..ns).into()];
                    if let Some(n) = extra {
                        e.push((0..n).into());
                    }
                    if regular {
                        e.push((seg.start / nx).into());
                        e.push((seg.start % nx..seg.start % nx + len).into());
                    } else {
                        e.push((seg.start..seg.end).into());
                    }
                    e
                };
                // values laid out [time][species][extra][cell]
                let gather = |width: usize, get: &dyn Fn(&CellStats, usize, usize) -> f64| -> Vec<f64> {
                    let mut out = vec![f64::NAN; nt * ns * width * len];
                    for t in 0..nt {
                        for s in 0..ns {
                            let o = layout.output(v, t, s);
                            for j in 0..width {
                                for (c, k) in seg.clone().enumerate() {
                                    if let Some(stats) = &cells[k - first] {
                                        out[((t * ns + s) * width + j) * len + c] = get(stats, o, j);
                                    }
                                }
                            }
                        }
                    }
                    out
                };
                let name = var.name();
                if nq > 0 {
                    let q = gather(nq, &|st, o, j| st.values[o * n_stats + j]);
                    f.variable_mut(name).expect("defined").put_values(&q, place(Some(nq)).as_slice()).map_err(err)?;
                }
                if layout.moments {
                    for (suffix, j) in [("mean", nq), ("sd", nq + 1)] {
                        let m = gather(1, &|st, o, _| st.values[o * n_stats + j]);
                        f.variable_mut(&format!("{name}_{suffix}"))
                            .expect("defined")
                            .put_values(&m, place(None).as_slice())
                            .map_err(err)?;
                    }
                }
                let n: Vec<i32> = gather(1, &|st, o, _| st.n[o] as f64)
                    .into_iter()
                    .map(|x| if x.is_nan() { -1 } else { x as i32 })
                    .collect();
                f.variable_mut(&format!("{name}_n"))
                    .expect("defined")
                    .put_values(&n, place(None).as_slice())
                    .map_err(err)?;
                if nd > 0 {
                    let d = gather(nd, &|st, o, j| st.draws[o * nd + j]);
                    f.variable_mut(&format!("{name}_draws"))
                        .expect("defined")
                        .put_values(&d, place(Some(nd)).as_slice())
                        .map_err(err)?;
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), GridError> {
        if let Some(f) = self.file.take() {
            f.close().map_err(|e| self.error(e))?;
        }
        Ok(())
    }
}

/// A variable's name, length and dimensions (name, length).
type VariableShape = (String, usize, Vec<(String, usize)>);

/// The `threepg_cells` slice `START:END` of a grid output.
fn slice_of(f: &netcdf::File, path: &Path) -> Result<(usize, usize), GridError> {
    let text = f.attribute("threepg_cells").and_then(|a| a.value().ok()).and_then(|v| match v {
        AttributeValue::Str(s) => Some(s),
        _ => None,
    });
    let parsed = text.as_deref().and_then(|t| {
        let (a, b) = t.split_once(':')?;
        Some((a.parse().ok()?, b.parse().ok()?))
    });
    parsed.ok_or_else(|| {
        GridError::Input(format!("{}: not an output of `threepg grid` (no threepg_cells attribute)", path.display()))
    })
}

/// The values of variable `name` of `f` as doubles (numbers) or texts (strings).
enum Values {
    Numbers(Vec<f64>, bool),
    Texts(Vec<String>),
}

fn read_values(v: &netcdf::Variable) -> Result<Values, netcdf::Error> {
    use netcdf::types::{IntType, NcVariableType as T};
    Ok(match v.vartype() {
        T::String => Values::Texts((0..v.len()).map(|i| v.get_string(i)).collect::<Result<_, _>>()?),
        T::Int(IntType::I32) => Values::Numbers(v.get_values::<f64, _>(..)?, true),
        _ => Values::Numbers(v.get_values::<f64, _>(..)?, false),
    })
}

/// Joins the outputs of `threepg grid --cells` runs (`parts`, in any order; their slices must
/// follow one another without gaps or overlaps) into one file `out`: the values of every cell
/// from the part that ran it, everything else from the first part. The result has the values
/// of one run over the joined slices, bit for bit.
pub fn merge(parts: &[&Path], out: &Path) -> Result<(), GridError> {
    fn err(p: &Path) -> impl Fn(netcdf::Error) -> GridError + '_ {
        move |e| GridError::Input(format!("{}: {e}", p.display()))
    }
    let mut files = Vec::new();
    for p in parts {
        let f =
            netcdf::open(p).map_err(|e| GridError::Input(format!("{}: cannot open as NetCDF: {e}", p.display())))?;
        let slice = slice_of(&f, p)?;
        files.push((slice, *p, f));
    }
    files.sort_by_key(|x| x.0);
    let Some(((start, _), first_path, first)) = files.first() else {
        return Err(GridError::Input("no files to merge".into()));
    };
    for w in files.windows(2) {
        if w[1].0 .0 != w[0].0 .1 {
            return Err(GridError::Input(format!(
                "{} has cells {}:{} and {} cells {}:{}: the slices must follow one another without gaps or overlaps",
                w[0].1.display(),
                w[0].0 .0,
                w[0].0 .1,
                w[1].1.display(),
                w[1].0 .0,
                w[1].0 .1
            )));
        }
    }
    let end = files.last().map_or(0, |x| x.0 .1);
    let shape = |f: &netcdf::File| -> Vec<VariableShape> {
        f.variables()
            .map(|v| (v.name(), v.len(), v.dimensions().iter().map(|d| (d.name(), d.len())).collect()))
            .collect()
    };
    let reference = shape(first);
    for (_, p, f) in &files[1..] {
        if shape(f) != reference {
            return Err(GridError::Input(format!(
                "{} and {} hold different variables or dimensions: they are not slices of one grid run",
                first_path.display(),
                p.display()
            )));
        }
    }
    // the grid's dimensions: those after time, species and the statistic of a count variable
    let count = reference
        .iter()
        .find(|(name, _, _)| name.ends_with("_n"))
        .ok_or_else(|| GridError::Input(format!("{}: not an output of `threepg grid`", first_path.display())))?;
    let spatial: Vec<(String, usize)> = count.2[2..].to_vec();
    let n_cells: usize = spatial.iter().map(|d| d.1).product();
    let w = err(out);
    let mut o = netcdf::create(out).map_err(&w)?;
    for d in first.dimensions() {
        o.add_dimension(&d.name(), d.len()).map_err(&w)?;
    }
    for a in first.attributes() {
        let value = if a.name() == "threepg_cells" {
            AttributeValue::Str(format!("{start}:{end}"))
        } else {
            a.value().map_err(err(first_path))?
        };
        o.add_attribute(a.name(), value).map_err(&w)?;
    }
    for v in first.variables() {
        let name = v.name();
        let dims: Vec<String> = v.dimensions().iter().map(|d| d.name()).collect();
        let dims: Vec<&str> = dims.iter().map(String::as_str).collect();
        let per_cell = dims.len() >= spatial.len()
            && dims[dims.len() - spatial.len()..].iter().zip(&spatial).all(|(a, b)| *a == b.0)
            && !spatial.iter().any(|s| s.0 == name);
        match read_values(&v).map_err(err(first_path))? {
            Values::Texts(texts) => {
                let mut nv = o.add_string_variable(&name, &dims).map_err(&w)?;
                for a in v.attributes() {
                    nv.put_attribute(a.name(), a.value().map_err(err(first_path))?).map_err(&w)?;
                }
                for (i, t) in texts.iter().enumerate() {
                    nv.put_string(t, i).map_err(&w)?;
                }
            }
            Values::Numbers(mut values, int) => {
                if per_cell {
                    for ((a, b), p, f) in &files {
                        let part = f.variable(&name).expect("same variables");
                        let Values::Numbers(theirs, _) = read_values(&part).map_err(err(p))? else { unreachable!() };
                        for (i, x) in theirs.into_iter().enumerate() {
                            if (*a..*b).contains(&(i % n_cells)) {
                                values[i] = x;
                            }
                        }
                    }
                }
                let fill = v.attribute_value("_FillValue").and_then(|r| r.ok());
                if int {
                    let mut nv = o.add_variable::<i32>(&name, &dims).map_err(&w)?;
                    if let Some(f) = fill.and_then(|f| attr_number(&f)) {
                        nv.set_fill_value(f as i32).map_err(&w)?;
                    }
                    copy_attributes(&v, &mut nv).map_err(&w)?;
                    let ints: Vec<i32> = values.iter().map(|&x| x as i32).collect();
                    nv.put_values(&ints, ..).map_err(&w)?;
                } else {
                    let mut nv = o.add_variable::<f64>(&name, &dims).map_err(&w)?;
                    if let Some(f) = fill.and_then(|f| attr_number(&f)) {
                        nv.set_fill_value(f).map_err(&w)?;
                    }
                    copy_attributes(&v, &mut nv).map_err(&w)?;
                    if !dims.is_empty() {
                        nv.put_values(&values, ..).map_err(&w)?;
                    }
                }
            }
        }
    }
    o.close().map_err(&w)
}

fn attr_number(v: &AttributeValue) -> Option<f64> {
    match v {
        AttributeValue::Double(x) => Some(*x),
        AttributeValue::Float(x) => Some(*x as f64),
        AttributeValue::Int(x) => Some(*x as f64),
        _ => None,
    }
}

fn copy_attributes(from: &netcdf::Variable, to: &mut netcdf::VariableMut) -> Result<(), netcdf::Error> {
    for a in from.attributes() {
        if a.name() != "_FillValue" {
            to.put_attribute(a.name(), a.value()?)?;
        }
    }
    Ok(())
}
