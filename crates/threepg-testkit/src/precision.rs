//! How far a float32 run is from the `f64` model: the measure that docs/single-precision.md and docs/gpu.md
//! print for `--precision single`.

use threepg_core::{FullOutput, Var};

/// The main outputs whose error is measured.
pub const MAIN_VARS: [Var; 9] =
    [Var::biom_stem, Var::biom_foliage, Var::dbh, Var::height, Var::lai, Var::stems_n, Var::volume, Var::asw, Var::gpp];

/// The error of a float32 run against the `f64` run `want`.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// The largest relative error of each of [`MAIN_VARS`] over every month and species (values
    /// near zero are compared with a thousandth of the variable's largest magnitude in the run).
    pub worst: [f64; 9],
    /// Values that are NA (masked) in one run and not in the other.
    pub masks_differ: usize,
}

impl Error {
    /// The largest of [`Error::worst`].
    pub fn largest(&self) -> f64 {
        self.worst.iter().fold(0.0, |a, &b| a.max(b))
    }

    /// `biom_stem=8.0e-7 biom_foliage=...`
    pub fn line(&self) -> String {
        let parts: Vec<String> =
            MAIN_VARS.iter().zip(&self.worst).map(|(v, w)| format!("{}={w:.1e}", v.name())).collect();
        parts.join(" ")
    }
}

/// The error of `got(month, species, var)` against `want` (a non-finite error counts as ∞).
pub fn error(got: impl Fn(usize, usize, Var) -> Option<f64>, want: &FullOutput) -> Error {
    let mut e = Error { worst: [0.0; 9], masks_differ: 0 };
    for (k, &var) in MAIN_VARS.iter().enumerate() {
        for s in 0..want.n_species {
            let scale = (0..want.n_months())
                .filter_map(|m| want.get(m, s, var))
                .filter(|x| x.is_finite())
                .fold(0.0f64, |a, x| a.max(x.abs()));
            for m in 0..want.n_months() {
                match (got(m, s, var), want.get(m, s, var)) {
                    (Some(a), Some(b)) if b.is_finite() => {
                        let d = if a == b { 0.0 } else { (a - b).abs() / b.abs().max(1e-3 * scale) };
                        e.worst[k] = e.worst[k].max(if d.is_nan() { f64::INFINITY } else { d });
                    }
                    (None, None) | (Some(_), Some(_)) => {}
                    _ => e.masks_differ += 1,
                }
            }
        }
    }
    e
}
