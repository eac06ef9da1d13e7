//! Packing the `f64` inputs of several runs into the inputs of one lane-wise run.

use crate::lanes::Pack;
use crate::BatchError;
use threepg_core::{Climate, Inputs, Parameters, Site, SizeDist, Species, Thinning};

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
    let g = |f: &dyn Fn(&Inputs<f64>) -> f64| P::gather(|i| f(&runs[i]));
    let col = |f: &dyn Fn(&Climate<f64>) -> &Vec<f64>| -> Vec<P> {
        (0..f(&r0.climate).len()).map(|m| P::gather(|i| f(&runs[i].climate)[m])).collect()
    };
    let species = (0..r0.species.len())
        .map(|s| {
            let sp0 = &r0.species[s];
            let pars: Vec<Vec<f64>> = runs.iter().map(|r| r.species[s].parameters.to_vec()).collect();
            let sd: Vec<Vec<f64>> = runs.iter().map(|r| r.species[s].size_dist.to_vec()).collect();
            let pars: Vec<P> = (0..pars[0].len()).map(|k| P::gather(|i| pars[i][k])).collect();
            let sd: Vec<P> = (0..sd[0].len()).map(|k| P::gather(|i| sd[i][k])).collect();
            let th = |e: usize, f: &dyn Fn(&Thinning<f64>) -> f64| P::gather(|i| f(&runs[i].species[s].thinning[e]));
            Species {
                name: sp0.name.clone(),
                planted: sp0.planted,
                fertility: g(&|r| r.species[s].fertility),
                stems_n: g(&|r| r.species[s].stems_n),
                biom_stem: g(&|r| r.species[s].biom_stem),
                biom_root: g(&|r| r.species[s].biom_root),
                biom_foliage: g(&|r| r.species[s].biom_foliage),
                parameters: Parameters::from_slice(&pars),
                size_dist: SizeDist::from_slice(&sd),
                thinning: (0..sp0.thinning.len())
                    .map(|e| Thinning {
                        age: th(e, &|t| t.age),
                        stems_n: th(e, &|t| t.stems_n),
                        stem: th(e, &|t| t.stem),
                        root: th(e, &|t| t.root),
                        foliage: th(e, &|t| t.foliage),
                    })
                    .collect(),
            }
        })
        .collect();
    Ok(Inputs {
        site: Site {
            latitude: g(&|r| r.site.latitude),
            altitude: g(&|r| r.site.altitude),
            soil_class: r0.site.soil_class,
            asw_i: g(&|r| r.site.asw_i),
            asw_min: g(&|r| r.site.asw_min),
            asw_max: g(&|r| r.site.asw_max),
            from: r0.site.from,
        },
        species,
        climate: Climate {
            tmp_min: col(&|c| &c.tmp_min),
            tmp_max: col(&|c| &c.tmp_max),
            tmp_ave: col(&|c| &c.tmp_ave),
            prcp: col(&|c| &c.prcp),
            srad: col(&|c| &c.srad),
            frost_days: col(&|c| &c.frost_days),
            vpd_day: col(&|c| &c.vpd_day),
            co2: col(&|c| &c.co2),
            d13catm: col(&|c| &c.d13catm),
        },
        settings: r0.settings,
    })
}
