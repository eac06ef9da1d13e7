//! Draws as an ArviZ `InferenceData` store: a Zarr (format 2) directory with the groups
//! `posterior` (one array per quantity, dims `chain, draw`), `sample_stats` (`lp` and the
//! sampler's statistics, same dims) and optionally `observed_data`, with consolidated metadata.
//!
//! Zarr format 2 (<https://zarr-specs.readthedocs.io/en/latest/v2/v2.0.html>) is JSON metadata
//! beside raw chunks; each array here is one uncompressed little-endian chunk, and xarray's
//! dimension names go in the `_ARRAY_DIMENSIONS` attribute. Python opens it with
//! `arviz.from_zarr(path)` (zarr < 3) or
//! `arviz.InferenceData.from_datatree(xarray.open_datatree(path, engine="zarr"))`.
//!
//! The store is written beside its destination and renamed into place when complete, so a
//! failed or interrupted write leaves no half-written store.

use crate::draws::Draws;
use crate::CalibrationError;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

/// Observed values for the `observed_data` group: per observed variable, its labelled values
/// (e.g. label `"2010-12 Picea abies"`); written as a 1-D array over the dimension
/// `<variable>_obs`, whose coordinate holds the labels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Observed {
    /// `(variable, [(label, value)])`.
    pub variables: Vec<(String, Vec<(String, f64)>)>,
}

/// An array to write: its dimensions, shape, dtype and bytes.
struct Array {
    dims: Vec<String>,
    shape: Vec<usize>,
    dtype: String,
    bytes: Vec<u8>,
}

impl Array {
    fn f64s(dims: &[&str], shape: Vec<usize>, values: impl IntoIterator<Item = f64>) -> Self {
        let bytes = values.into_iter().flat_map(f64::to_le_bytes).collect();
        Array { dims: dims.iter().map(|d| d.to_string()).collect(), shape, dtype: "<f8".into(), bytes }
    }

    fn index(dim: &str, n: usize) -> Self {
        let bytes = (0..n as i64).flat_map(i64::to_le_bytes).collect();
        Array { dims: vec![dim.to_string()], shape: vec![n], dtype: "<i8".into(), bytes }
    }

    /// Fixed-width unicode strings (numpy's `<U{n}`: UTF-32 little-endian, zero-padded).
    fn strings(dim: &str, values: &[String]) -> Self {
        let width = values.iter().map(|s| s.chars().count()).max().unwrap_or(0).max(1);
        let mut bytes = Vec::with_capacity(values.len() * width * 4);
        for s in values {
            let n = s.chars().count();
            bytes.extend(s.chars().flat_map(|c| (c as u32).to_le_bytes()));
            bytes.extend(std::iter::repeat(0u8).take((width - n) * 4));
        }
        Array { dims: vec![dim.to_string()], shape: vec![values.len()], dtype: format!("<U{width}"), bytes }
    }

    fn metadata(&self) -> (Value, Value) {
        let fill = if self.dtype == "<f8" { json!("NaN") } else { Value::Null };
        let zarray = json!({
            "zarr_format": 2, "shape": self.shape, "chunks": self.shape.iter().map(|&n| n.max(1)).collect::<Vec<_>>(),
            "dtype": self.dtype, "compressor": null, "fill_value": fill, "order": "C", "filters": null,
        });
        (zarray, json!({ "_ARRAY_DIMENSIONS": self.dims }))
    }
}

/// A group: attributes and arrays.
struct Group {
    name: &'static str,
    arrays: Vec<(String, Array)>,
}

fn draws_groups(draws: &Draws) -> Result<[Group; 2], CalibrationError> {
    let (chains, n, dim) = (draws.chains.len(), draws.draws(), draws.dim());
    if chains == 0 || n == 0 {
        return Err(CalibrationError::Options("no draws to write".into()));
    }
    let coords =
        || vec![("chain".to_string(), Array::index("chain", chains)), ("draw".to_string(), Array::index("draw", n))];
    let dims = ["chain", "draw"];
    let mut posterior = Group { name: "posterior", arrays: coords() };
    for (q, name) in draws.names.iter().enumerate() {
        let values = draws.chains.iter().flat_map(|c| (0..n).map(move |d| c.values[d * dim + q]));
        posterior.arrays.push((name.clone(), Array::f64s(&dims, vec![chains, n], values)));
    }
    let mut stats = Group { name: "sample_stats", arrays: coords() };
    let lp = draws.chains.iter().flat_map(|c| c.log_density[..n].iter().copied());
    stats.arrays.push(("lp".into(), Array::f64s(&dims, vec![chains, n], lp)));
    if let Some(first) = draws.chains.first() {
        for (name, _) in &first.stats {
            let values = draws.chains.iter().flat_map(|c| {
                let s = c.stat(name).unwrap_or(&[]);
                (0..n).map(move |d| s.get(d).copied().unwrap_or(f64::NAN))
            });
            stats.arrays.push((name.clone(), Array::f64s(&dims, vec![chains, n], values)));
        }
    }
    Ok([posterior, stats])
}

fn observed_group(observed: &Observed) -> Group {
    let mut group = Group { name: "observed_data", arrays: Vec::new() };
    for (variable, values) in &observed.variables {
        let dim = format!("{variable}_obs");
        let labels: Vec<String> = values.iter().map(|(l, _)| l.clone()).collect();
        group.arrays.push((dim.clone(), Array::strings(&dim, &labels)));
        group.arrays.push((variable.clone(), Array::f64s(&[&dim], vec![values.len()], values.iter().map(|v| v.1))));
    }
    group
}

/// Writes `draws` (and `observed`, if any) as an InferenceData Zarr store at `path` (a
/// directory, replaced if it exists). `attributes` go into every group's attributes (e.g. the
/// method, the seed, the program version).
pub fn write_zarr(
    path: &Path,
    draws: &Draws,
    observed: Option<&Observed>,
    attributes: &[(&str, String)],
) -> Result<(), CalibrationError> {
    let mut groups: Vec<Group> = draws_groups(draws)?.into();
    if let Some(observed) = observed.filter(|o| !o.variables.is_empty()) {
        groups.push(observed_group(observed));
    }
    let file_name = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "draws".into());
    let staging: PathBuf = path.with_file_name(format!(".{file_name}.partial-{}", std::process::id()));
    let result = write_store(&staging, &groups, attributes).and_then(|()| {
        if path.is_dir() {
            std::fs::remove_dir_all(path).map_err(|e| io(path, e))?;
        }
        std::fs::rename(&staging, path).map_err(|e| io(path, e))
    });
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&staging);
    }
    result
}

fn io(path: &Path, source: std::io::Error) -> CalibrationError {
    CalibrationError::Io { path: path.display().to_string(), source }
}

fn write_json(path: &Path, value: &Value) -> Result<(), CalibrationError> {
    std::fs::write(path, serde_json::to_vec_pretty(value).unwrap_or_default()).map_err(|e| io(path, e))
}

fn write_store(root: &Path, groups: &[Group], attributes: &[(&str, String)]) -> Result<(), CalibrationError> {
    if root.exists() {
        std::fs::remove_dir_all(root).map_err(|e| io(root, e))?;
    }
    let mut consolidated = Map::new();
    let mut put = |key: String, value: Value, file: &Path| -> Result<(), CalibrationError> {
        write_json(file, &value)?;
        consolidated.insert(key, value);
        Ok(())
    };
    std::fs::create_dir_all(root).map_err(|e| io(root, e))?;
    put(".zgroup".into(), json!({ "zarr_format": 2 }), &root.join(".zgroup"))?;
    put(".zattrs".into(), json!({}), &root.join(".zattrs"))?;
    let attrs: Map<String, Value> = attributes.iter().map(|(k, v)| (k.to_string(), json!(v))).collect();
    for group in groups {
        let dir = root.join(group.name);
        std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
        put(format!("{}/.zgroup", group.name), json!({ "zarr_format": 2 }), &dir.join(".zgroup"))?;
        put(format!("{}/.zattrs", group.name), Value::Object(attrs.clone()), &dir.join(".zattrs"))?;
        for (name, array) in &group.arrays {
            let adir = dir.join(name);
            std::fs::create_dir_all(&adir).map_err(|e| io(&adir, e))?;
            let (zarray, zattrs) = array.metadata();
            put(format!("{}/{name}/.zarray", group.name), zarray, &adir.join(".zarray"))?;
            put(format!("{}/{name}/.zattrs", group.name), zattrs, &adir.join(".zattrs"))?;
            let chunk = adir.join(vec!["0"; array.shape.len()].join("."));
            std::fs::write(&chunk, &array.bytes).map_err(|e| io(&chunk, e))?;
        }
    }
    write_json(&root.join(".zmetadata"), &json!({ "zarr_consolidated_format": 1, "metadata": consolidated }))
}

/// Reads the `posterior` group (and `lp` of `sample_stats`) of a store as [`write_zarr`] writes
/// it: uncompressed little-endian `f8` arrays of shape `(chain, draw)` in one chunk. Quantities
/// come in the order of their names; other layouts (compressed, chunked) are an error saying so.
pub fn read_zarr(path: &Path) -> Result<Draws, CalibrationError> {
    let shown = path.display().to_string();
    let bad = |what: String| CalibrationError::Draws(format!("{shown}: {what}"));
    let meta_path = path.join(".zmetadata");
    let text = std::fs::read_to_string(&meta_path).map_err(|e| bad(format!("no consolidated metadata ({e})")))?;
    let meta: Value = serde_json::from_str(&text).map_err(|e| bad(format!(".zmetadata is not JSON ({e})")))?;
    let meta =
        meta.get("metadata").and_then(Value::as_object).ok_or_else(|| bad(".zmetadata has no `metadata`".into()))?;
    let read = |group: &str, name: &str| -> Result<(usize, usize, Vec<f64>), CalibrationError> {
        let zarray =
            meta.get(&format!("{group}/{name}/.zarray")).ok_or_else(|| bad(format!("no array {group}/{name}")))?;
        let shape: Vec<usize> = zarray["shape"]
            .as_array()
            .map(|a| a.iter().filter_map(|v| v.as_u64()).map(|v| v as usize).collect())
            .unwrap_or_default();
        let simple = zarray["dtype"] == "<f8"
            && zarray["compressor"].is_null()
            && zarray["chunks"] == zarray["shape"]
            && shape.len() == 2;
        if !simple {
            return Err(bad(format!("{group}/{name} is not an uncompressed (chain, draw) float64 array in one chunk, as threepg writes them")));
        }
        let chunk = path.join(group).join(name).join("0.0");
        let bytes = std::fs::read(&chunk).map_err(|e| bad(format!("{group}/{name}: {e}")))?;
        if bytes.len() != shape[0] * shape[1] * 8 {
            return Err(bad(format!("{group}/{name}: the chunk has {} bytes for shape {shape:?}", bytes.len())));
        }
        let values = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))).collect();
        Ok((shape[0], shape[1], values))
    };
    let mut names: Vec<String> = meta
        .keys()
        .filter_map(|k| k.strip_prefix("posterior/")?.strip_suffix("/.zarray").map(str::to_string))
        .filter(|n| n != "chain" && n != "draw")
        .collect();
    names.sort();
    if names.is_empty() {
        return Err(bad("the posterior group has no quantities".into()));
    }
    let (chains, n, lp) = read("sample_stats", "lp")?;
    let mut draws = Draws { names: names.clone(), chains: (0..chains).map(|_| crate::Chain::default()).collect() };
    for (c, chain) in draws.chains.iter_mut().enumerate() {
        chain.log_density = lp[c * n..(c + 1) * n].to_vec();
        chain.values = vec![0.0; n * names.len()];
    }
    for (q, name) in names.iter().enumerate() {
        let (c_, n_, values) = read("posterior", name)?;
        if (c_, n_) != (chains, n) {
            return Err(bad(format!("posterior/{name} has shape ({c_}, {n_}), lp ({chains}, {n})")));
        }
        for (c, chain) in draws.chains.iter_mut().enumerate() {
            for d in 0..n {
                chain.values[d * names.len() + q] = values[c * n + d];
            }
        }
    }
    Ok(draws)
}
