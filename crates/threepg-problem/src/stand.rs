//! The 3-PG implementation of [`Objective`]: a stand (its inputs), what to compute of it (an
//! output at a month, or the Gaussian log-likelihood of observations: `threepg-diff`'s
//! objectives), and the inputs that the coordinates of a point set (`Wrt`s). The only place of
//! the problem layer that knows about stands.
//!
//! A log-likelihood with an observed cell that the model computes as NaN (a stand that became
//! non-finite, r3PG's D4) is a recoverable failure ([`EvalError::NonFinite`]), not the sum of
//! the other cells as in the r3PG vignette (`threepg_diff::NanCells::Propagate`).
//!
//! Values are the `f64` model's, bit for bit; gradients come from one taped run and one reverse
//! sweep (`threepg-diff`); bulk evaluations run eight points at a time on the batch engine's
//! lanes with the C library's elementary functions, which compute bit for bit what one `f64`
//! run computes, so a point's value does not depend on the bulk, its place in it or the
//! thread count.

use crate::error::{finite, EvalError, Origin, SpaceError};
use crate::objective::{check_dim, Bulk, Objective};
use crate::space::ParameterSpace;
use rayon::prelude::*;
use threepg_batch::{pack::pack, Lanes, Libm, Pack};
use threepg_core::{Inputs, RunOptions, PARAMETERS, SIZE_DIST};
use threepg_diff::{Mode, NanCells, Objective as Target, Wrt};

/// Points per pass of the model in a bulk evaluation.
const LANES: usize = 8;
type Lane = Lanes<LANES, Libm>;

/// A 3-PG objective on parameter vectors.
#[derive(Debug, Clone)]
pub struct StandObjective {
    inputs: Inputs<f64>,
    target: Target,
    wrt: Vec<Wrt>,
    options: RunOptions,
    mode: Mode,
}

/// The `Wrt` that `name` denotes for these inputs and this target: a `Wrt` specification
/// (`alphaCx`, `alphaCx:SPECIES`, `initial:biom_stem:SPECIES`, ...), or the vignette's
/// `err_VARIABLE` for `sigma:VARIABLE`. `Err` says why not.
pub fn resolve(name: &str, inputs: &Inputs<f64>, target: &Target) -> Result<Wrt, String> {
    let spec = match name.strip_prefix("err_") {
        Some(v) => format!("sigma:{v}"),
        None => name.to_string(),
    };
    let wrt = Wrt::parse(&spec, inputs)?;
    threepg_diff::get(inputs, target, &wrt)?;
    Ok(wrt)
}

/// The known name closest to `name`, if one is close (for "did you mean").
fn suggest(name: &str, target: &Target) -> Option<String> {
    // `NAME:SPECIES` of a parameter: compare the name, keep the species
    let (head, tail) = match name.split_once(':') {
        Some((h, t)) if !threepg_diff::wrt::KEYWORDS.contains(&h) && !t.contains(':') => (h, Some(t)),
        _ => (name, None),
    };
    let mut known: Vec<String> = PARAMETERS.iter().map(|p| p.name.to_string()).collect();
    known.extend(SIZE_DIST.iter().map(|p| format!("size_dist:{}", p.name)));
    known.extend(["latitude", "altitude", "asw_i", "asw_min", "asw_max"].map(|s| format!("site:{s}")));
    known.extend(["fertility", "stems_n", "biom_stem", "biom_root", "biom_foliage"].map(|s| format!("initial:{s}")));
    for v in target.sigmas().0 {
        known.push(format!("err_{}", v.name()));
        known.push(format!("sigma:{}", v.name()));
    }
    let lower = head.to_lowercase();
    let best =
        known.iter().map(|k| (strsim::damerau_levenshtein(&lower, &k.to_lowercase()), k)).min_by_key(|(d, _)| *d)?;
    let close = best.0 <= 2.max(head.len() / 4) && best.0 < head.len();
    match tail {
        _ if !close => None,
        // the parameter is right: the species is not (the reason says so)
        Some(_) if best.0 == 0 => None,
        Some(t) => Some(format!("{}:{t}", best.1)),
        None => Some(best.1.clone()),
    }
}

impl StandObjective {
    /// The objective `target` of the stand `inputs` on the factors of `space` (their names
    /// resolved by [`resolve`]), with the space's fixed values applied to the inputs. Errors
    /// name the table row of an unknown factor, with the closest known name.
    pub fn new(inputs: &Inputs<f64>, target: &Target, space: &ParameterSpace) -> Result<Self, SpaceError> {
        let unknown = |name: &str, origin: &Option<Origin>, reason: String| SpaceError::UnknownName {
            at: origin.clone().unwrap_or(Origin { file: "(given)".into(), row: 0 }),
            name: name.to_string(),
            suggestion: suggest(name, target),
            reason,
        };
        let (mut inputs, mut target) = (inputs.clone(), target.clone());
        for f in space.fixed() {
            let wrt = resolve(&f.name, &inputs, &target).map_err(|r| unknown(&f.name, &f.origin, r))?;
            if let Some(v) = f.value {
                threepg_diff::set(&mut inputs, &mut target, &wrt, v).map_err(|r| unknown(&f.name, &f.origin, r))?;
            }
        }
        let wrt = space
            .factors()
            .iter()
            .map(|f| resolve(&f.name, &inputs, &target).map_err(|r| unknown(&f.name, &f.origin, r)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(StandObjective { inputs, target, wrt, options: RunOptions::default(), mode: Mode::Reverse })
    }

    /// The objective `target` of `inputs` with the coordinates `wrt` (checked).
    pub fn with_wrt(inputs: &Inputs<f64>, target: &Target, wrt: Vec<Wrt>) -> Result<Self, EvalError> {
        for (index, w) in wrt.iter().enumerate() {
            threepg_diff::get(inputs, target, w).map_err(|reason| EvalError::Factor {
                index,
                factor: w.to_string(),
                reason,
            })?;
        }
        Ok(StandObjective {
            inputs: inputs.clone(),
            target: target.clone(),
            wrt,
            options: RunOptions::default(),
            mode: Mode::Reverse,
        })
    }

    /// The same objective with run options (r3PG's first-call behaviour, ...).
    pub fn with_options(mut self, options: RunOptions) -> Self {
        self.options = options;
        self
    }

    /// The same objective with gradients in `mode` (reverse by default; forward gives the same
    /// values to rounding, in one run per 16 coordinates).
    pub fn with_mode(mut self, mode: Mode) -> Self {
        self.mode = mode;
        self
    }

    /// The inputs the coordinates set, in order.
    pub fn wrt(&self) -> &[Wrt] {
        &self.wrt
    }

    /// The stand and target with the point `x` applied.
    fn at(&self, x: &[f64]) -> Result<(Inputs<f64>, Target), EvalError> {
        check_dim(self.wrt.len(), x)?;
        let (mut inputs, mut target) = (self.inputs.clone(), self.target.clone());
        for (index, (w, &v)) in self.wrt.iter().zip(x).enumerate() {
            threepg_diff::set(&mut inputs, &mut target, w, v).map_err(|reason| EvalError::Factor {
                index,
                factor: w.to_string(),
                reason,
            })?;
        }
        Ok((inputs, target))
    }

    /// The values of up to [`LANES`] points in one pass of the model on lanes.
    fn lane_values(&self, points: &[Vec<f64>]) -> Vec<Result<f64, EvalError>> {
        let applied: Vec<Result<(Inputs<f64>, Vec<f64>), EvalError>> =
            points.iter().map(|x| self.at(x).map(|(i, t)| (i, t.sigmas().1))).collect();
        let ok: Vec<&(Inputs<f64>, Vec<f64>)> = applied.iter().filter_map(|r| r.as_ref().ok()).collect();
        let Some(&first) = ok.first() else {
            return applied.into_iter().map(|r| r.map(|_| f64::NAN)).collect();
        };
        // padding lanes compute the first point again and are discarded
        let lane = |i: usize| ok.get(i).copied().unwrap_or(first);
        let runs: Vec<Inputs<f64>> = (0..LANES).map(|i| lane(i).0.clone()).collect();
        let sigmas: Vec<Lane> = (0..first.1.len()).map(|k| Lane::gather(|i| lane(i).1[k])).collect();
        let y = match pack::<Lane>(&runs, 0) {
            Ok(packed) => {
                threepg_diff::evaluate_with(&packed, &self.options, &self.target, &sigmas, NanCells::Propagate)
            }
            Err(e) => return applied.into_iter().map(|_| Err(EvalError::Batch(e.clone()))).collect(),
        };
        let mut k = 0;
        applied
            .into_iter()
            .map(|r| {
                r?;
                k += 1;
                finite(y.lane(k - 1))
            })
            .collect()
    }
}

impl Objective for StandObjective {
    fn dim(&self) -> usize {
        self.wrt.len()
    }

    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        let (inputs, target) = self.at(x)?;
        finite(threepg_diff::evaluate_with(&inputs, &self.options, &target, &target.sigmas().1, NanCells::Propagate))
    }

    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        check_dim(self.wrt.len(), grad)?;
        let result = self.at(x).and_then(|(inputs, target)| {
            // every `wrt` was checked when the objective was built and `at` applied them: an
            // error here names the first one the inputs no longer have
            threepg_diff::gradient_nan(&inputs, &self.options, &self.wrt, &target, self.mode, NanCells::Propagate)
                .map_err(|reason| {
                    let index =
                        self.wrt.iter().position(|w| threepg_diff::get(&inputs, &target, w).is_err()).unwrap_or(0);
                    EvalError::Factor { index, factor: self.wrt[index].to_string(), reason }
                })
        });
        match result {
            Ok(g) => {
                grad.copy_from_slice(&g.gradient);
                finite(g.value)
            }
            Err(e) => {
                grad.fill(f64::NAN);
                Err(e)
            }
        }
    }

    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        bulk.install(|| points.par_chunks(LANES).flat_map_iter(|chunk| self.lane_values(chunk)).collect())
    }
}
