//! Packing the `f64` inputs of several runs into the inputs of one lane-wise run.

use crate::lanes::Pack;
use crate::BatchError;
use std::sync::Arc;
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

/// The lane-wise climate of the last pack whose runs all shared one climate (the parameter
/// sets or draws of one stand), for the next packs of the same climate: they then reuse it
/// instead of broadcasting every month of every series again (one per thread of a batch).
pub struct ClimateCache<P> {
    last: Option<Kept<P>>,
}

/// A climate and its lane-wise copy.
struct Kept<P> {
    source: Arc<Climate<f64>>,
    packed: Arc<Climate<P>>,
}

impl<P> Default for ClimateCache<P> {
    fn default() -> Self {
        Self { last: None }
    }
}

/// The inputs of `runs.len() == P::N` runs as one lane-wise input (lane `i` = `runs[i]`).
/// `first` is the index of `runs[0]` in the batch (for error messages). A climate that all the
/// runs share (one `Arc`) is broadcast once and kept in `cache` for the next packs of it.
pub fn pack<P: Pack>(runs: &[Inputs<f64>], first: usize, cache: &mut ClimateCache<P>) -> Result<Inputs<P>, BatchError> {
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
    let gather = |climates: &[&Climate<f64>]| {
        Arc::new(Climate::gather(
            climates,
            |columns| (0..columns[0].len()).map(|m| P::gather(|i| columns[i][m])).collect(),
            P::cst,
        ))
    };
    let climate = |climates: &[&Climate<f64>]| {
        if !runs.iter().all(|r| Arc::ptr_eq(&r.climate, &r0.climate)) {
            return gather(climates);
        }
        match &cache.last {
            Some(kept) if Arc::ptr_eq(&kept.source, &r0.climate) => kept.packed.clone(),
            _ => {
                let packed = gather(climates);
                cache.last = Some(Kept { source: r0.climate.clone(), packed: packed.clone() });
                packed
            }
        }
    };
    Ok(Inputs::gather(runs, |get| P::gather(|i| get(&runs[i])), climate))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Lanes;
    use threepg_core::Real;

    type L4 = Lanes<4>;

    /// The packs of one shared climate reuse one lane-wise copy; equal values in another `Arc`,
    /// or runs with climates of their own, pack to the same numbers.
    #[test]
    fn a_shared_climate_is_broadcast_once_and_packs_as_a_copied_one() {
        let base = threepg_core::example::inputs();
        let mut cache = ClimateCache::<L4>::default();
        let runs = vec![base.clone(); 4];
        let a = pack::<L4>(&runs, 0, &mut cache).unwrap();
        let b = pack::<L4>(&runs, 4, &mut cache).unwrap();
        assert!(Arc::ptr_eq(&a.climate, &b.climate));
        // the same values in a climate of their own: a new lane-wise copy, the same numbers
        let mut copied = runs.clone();
        for r in &mut copied {
            r.climate = Arc::new((*base.climate).clone());
        }
        let c = pack::<L4>(&copied, 8, &mut cache).unwrap();
        assert!(!Arc::ptr_eq(&a.climate, &c.climate));
        assert_eq!(a.climate, c.climate);
        // a new shared climate replaces the kept one
        let mut other = base.clone();
        Arc::make_mut(&mut other.climate).prcp[5] += 1.0;
        let d = pack::<L4>(&vec![other.clone(); 4], 12, &mut cache).unwrap();
        assert_eq!(d.climate.prcp[5], L4::cst(base.climate.prcp[5] + 1.0));
        assert!(Arc::ptr_eq(&cache.last.as_ref().unwrap().source, &other.climate));
        // one run with a climate of its own in lane 2: lane by lane
        let mut mixed = runs.clone();
        mixed[2] = other;
        let e = pack::<L4>(&mixed, 16, &mut cache).unwrap();
        let expect =
            |m: usize, i: usize| if i == 2 { base.climate.prcp[m] + f64::from(m == 5) } else { base.climate.prcp[m] };
        for m in 0..base.n_months() {
            assert_eq!(e.climate.prcp[m], L4::gather(|i| expect(m, i)), "month {m}");
        }
    }
}
