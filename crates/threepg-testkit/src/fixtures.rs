//! Stands built from the built-in example (`threepg_core::example`): no reference data needed.

use threepg_core::example;
use threepg_core::{Inputs, Settings, Thinning, Var, YearMonth};

/// The built-in example: one Norway spruce cohort, 2000–2029, thinned at 40 and 50 years.
pub fn example() -> Inputs<f64> {
    example::inputs()
}

/// The example with a second cohort of the same species planted `years_later` years after the
/// start (masked, r3PG's NA, in every month before its planting), with 1000 trees/ha.
pub fn with_late_cohort(years_later: i64) -> Inputs<f64> {
    let mut inputs = example::inputs();
    let mut young = example::species();
    young.name = "Picea abies (planted later)".to_string();
    young.planted = inputs.site.from.plus(12 * years_later);
    young.stems_n = 1000.0;
    young.biom_stem = 2.0;
    young.biom_root = 1.0;
    young.biom_foliage = 0.5;
    young.thinning.clear();
    inputs.species.push(young);
    inputs
}

/// The example with a second, identical cohort ("copy"): half the trees and stocks each, no
/// thinnings, with `settings`.
pub fn two_cohorts(settings: Settings) -> Inputs<f64> {
    let mut inputs = example::inputs();
    inputs.species.push(inputs.species[0].clone());
    inputs.species[1].name = "copy".into();
    for sp in &mut inputs.species {
        sp.stems_n /= 2.0;
        sp.biom_stem /= 2.0;
        sp.biom_root /= 2.0;
        sp.biom_foliage /= 2.0;
        sp.thinning.clear();
    }
    inputs.settings = settings;
    inputs
}

/// The example with its first thinning (at 40 years) leaving `stems_n` trees/ha of the first
/// cohort: 0 removes every tree, after which r3PG masks the cohort.
pub fn thinned_to(mut inputs: Inputs<f64>, stems_n: f64) -> Inputs<f64> {
    let first: &mut Thinning<f64> = &mut inputs.species[0].thinning[0];
    first.stems_n = stems_n;
    inputs
}

/// Synthetic observations of the example: `(date, species, variable, value)` for every
/// December of the run for `variables` of `species`, taken from `values(month_row, variable)`.
pub fn yearly_observations(
    inputs: &Inputs<f64>,
    species: usize,
    variables: &[Var],
    values: &mut dyn FnMut(usize, Var) -> f64,
) -> Vec<(YearMonth, usize, Var, f64)> {
    let from = inputs.site.from;
    (0..inputs.n_months())
        .map(|m| (m, from.plus(m as i64)))
        .filter(|(_, d)| d.month == 12)
        .flat_map(|(m, d)| variables.iter().map(move |&v| (m, d, v)).collect::<Vec<_>>())
        .map(|(m, d, v)| (d, species, v, values(m, v)))
        .collect()
}
