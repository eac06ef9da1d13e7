//! Packing the `f64` inputs of several runs into the inputs of one lane-wise run.

use crate::lanes::Pack;
use crate::BatchError;
use threepg_core::{Climate, Inputs};

/// Why run `b` cannot share lanes with run `a` (`None` if it can): runs of one batch must have
/// the same settings, species count, planting dates, start date, length, soil class and
/// number of thinning events per species. Everything else (parameters, initial state,
/// latitude, soil water, climate values, thinning values) may differ per run.
pub fn incompatibility(a: &Inputs<f64>, b: &Inputs<f64>) -> Option<String> {
    if a.settings != b.settings {
        return Some(format!("settings differ ({:?} vs {:?})", b.settings.values(), a.settings.values()));
    }
    if a.species.len() != b.species.len() {
        return Some(format!("{} species instead of {}", b.species.len(), a.species.len()));
    }
    if a.n_months() != b.n_months() {
        return Some(format!("{} months instead of {}", b.n_months(), a.n_months()));
    }
    if a.site.from != b.site.from {
        return Some(format!("starts in {} instead of {}", b.site.from, a.site.from));
    }
    if a.site.soil_class != b.site.soil_class {
        return Some(format!("soil class {} instead of {}", b.site.soil_class, a.site.soil_class));
    }
    for (s, (x, y)) in a.species.iter().zip(&b.species).enumerate() {
        if x.planted != y.planted {
            return Some(format!("species {s} planted {} instead of {}", y.planted, x.planted));
        }
        if x.thinning.len() != y.thinning.len() {
            return Some(format!(
                "species {s} has {} thinning events instead of {}",
                y.thinning.len(),
                x.thinning.len()
            ));
        }
    }
    let c = (&a.climate, &b.climate);
    let lens = |c: &Climate<f64>| {
        [
            c.tmp_min.len(),
            c.tmp_max.len(),
            c.tmp_ave.len(),
            c.prcp.len(),
            c.srad.len(),
            c.frost_days.len(),
            c.vpd_day.len(),
            c.co2.len(),
            c.d13catm.len(),
        ]
    };
    if lens(c.0) != lens(c.1) {
        return Some("climate columns of different lengths".into());
    }
    None
}

/// The runs `0..n` (`run(i)`) in groups that can share lanes ([`incompatibility`]): each group
/// in increasing order, the groups in order of their first run.
pub fn compatible_groups<'a>(n: usize, run: impl Fn(usize) -> &'a Inputs<f64>) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        let r = run(i);
        match groups.iter_mut().find(|g| incompatibility(run(g[0]), r).is_none()) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// The inputs of `runs.len() == P::N` runs as one lane-wise input (lane `i` = `runs[i]`).
/// `first` is the index of `runs[0]` in the batch (for error messages).
pub fn pack<P: Pack>(runs: &[Inputs<f64>], first: usize) -> Result<Inputs<P>, BatchError> {
    assert_eq!(runs.len(), P::N, "pack: need one run per lane");
    let r0 = &runs[0];
    for (i, r) in runs.iter().enumerate().skip(1) {
        if let Some(reason) = incompatibility(r0, r) {
            return Err(BatchError::Incompatible { run: first + i, reason });
        }
    }
    if P::N == 1 {
        // one lane: lift (exactly the f64 values)
        return Ok(r0.lift::<P>());
    }
    Ok(Inputs::gather(
        runs,
        |get| P::gather(|i| get(&runs[i])),
        |columns| (0..columns[0].len()).map(|m| P::gather(|i| columns[i][m])).collect(),
        P::cst,
    ))
}
