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
//! sweep (`threepg-diff`); bulk evaluations run on the batch engine's lanes with elementary
//! functions that compute bit for bit what one `f64` run computes: sixteen points at a time
//! with the batch engine's vector `exp`/`ln`/`pow` where they compute this machine's C
//! library's bits (`threepg_batch::kernels::agrees_with_libm`), else eight at a time with the
//! C library itself. So a point's value does not depend on the bulk, its place in it or the
//! thread count. With [`Kernel::Vector`] ([`StandObjective::with_kernel`]) the vector kernels
//! run in any case (on another C library within 1e-12 of the `f64` values).
//!
//! An objective can carry several targets ([`StandObjective::new_many`]): its value is the
//! first's, and [`StandObjective::values_all`] computes all of them from the same runs (an
//! output and the log-likelihood terms of a sensitivity analysis). A coordinate that sets an
//! error sigma applies to the targets that have that sigma and leaves the others alone (their
//! derivative with respect to it is 0).

use crate::error::{finite, EvalError, Origin, SpaceError};
use crate::objective::{check_dim, Bulk, Objective};
use crate::space::ParameterSpace;
use rayon::prelude::*;
use std::sync::{Mutex, OnceLock};
use threepg_batch::{pack::pack, BatchError, Kernel, LaneWidth, Lanes, Libm, Pack, Vector};
use threepg_core::{Inputs, RunOptions, Site, Species, PARAMETERS, SIZE_DIST};
use threepg_diff::{Mode, NanCells, Objective as Target, Wrt};

/// Points per pass of the model in a bulk evaluation: eight with the C library's functions,
/// sixteen with the vector kernels (the batch engine's choices).
type ExactLane = Lanes<8, Libm>;
type FastLane = Lanes<16, Vector>;

/// A 3-PG objective on parameter vectors.
#[derive(Debug, Clone)]
pub struct StandObjective {
    inputs: Inputs<f64>,
    /// What is computed: the value is the first's (never empty).
    targets: Vec<Target>,
    wrt: Vec<Wrt>,
    options: RunOptions,
    mode: Mode,
    kernel: Kernel,
    /// The stand packed on every lane of each kernel's lanes, made at the first bulk
    /// evaluation and copied by every later one (the points are written into the copies).
    packed: Packed,
}

/// [`StandObjective::inputs`] on every lane of [`ExactLane`] and [`FastLane`], or why not, and
/// the copies of them that earlier bulk evaluations have finished with.
#[derive(Debug, Clone, Default)]
struct Packed {
    exact: OnceLock<Result<Inputs<ExactLane>, BatchError>>,
    fast: OnceLock<Result<Inputs<FastLane>, BatchError>>,
    exact_spares: Spares<ExactLane>,
    fast_spares: Spares<FastLane>,
}

/// Packed copies of the stand for bulk evaluations to reuse. A copy holds the climate on every
/// lane (hundreds of KB for a long stand): copying, allocating and freeing one per task took
/// about 5 % of a DEzs generation. Reuse is safe because every task writes all of its points'
/// coordinates into its copy before running it, and a run only reads its inputs.
struct Spares<P>(Mutex<Vec<Inputs<P>>>);

impl<P> Default for Spares<P> {
    fn default() -> Self {
        Spares(Mutex::new(Vec::new()))
    }
}

/// A clone of the objective starts with no spares of its own.
impl<P> Clone for Spares<P> {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<P> std::fmt::Debug for Spares<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Spares")
    }
}

impl<P: Pack> Spares<P> {
    /// A spare copy, or a new one of `template`; it comes back to `self` when dropped.
    fn take<'a>(&'a self, template: &Inputs<P>) -> Borrowed<'a, P> {
        let spare = self.0.lock().unwrap_or_else(|e| e.into_inner()).pop();
        Borrowed { copy: Some(spare.unwrap_or_else(|| template.clone())), home: self }
    }
}

/// A packed copy taken from [`Spares`] for one task.
struct Borrowed<'a, P> {
    copy: Option<Inputs<P>>,
    home: &'a Spares<P>,
}

impl<P> std::ops::Deref for Borrowed<'_, P> {
    type Target = Inputs<P>;
    fn deref(&self) -> &Inputs<P> {
        self.copy.as_ref().expect("a borrowed copy until it is dropped")
    }
}

impl<P> std::ops::DerefMut for Borrowed<'_, P> {
    fn deref_mut(&mut self) -> &mut Inputs<P> {
        self.copy.as_mut().expect("a borrowed copy until it is dropped")
    }
}

impl<P> Drop for Borrowed<'_, P> {
    fn drop(&mut self) {
        if let Some(copy) = self.copy.take() {
            self.home.0.lock().unwrap_or_else(|e| e.into_inner()).push(copy);
        }
    }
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
fn suggest(name: &str, targets: &[Target]) -> Option<String> {
    // `NAME:SPECIES` of a parameter: compare the name, keep the species
    let (head, tail) = match name.split_once(':') {
        Some((h, t)) if !threepg_diff::wrt::KEYWORDS.contains(&h) && !t.contains(':') => (h, Some(t)),
        _ => (name, None),
    };
    let mut known: Vec<String> = PARAMETERS.iter().map(|p| p.name.to_string()).collect();
    known.extend(SIZE_DIST.iter().map(|p| format!("size_dist:{}", p.name)));
    known.extend(Site::<f64>::NUMBERS.iter().map(|s| format!("site:{s}")));
    known.extend(Species::<f64>::INITIAL.iter().map(|s| format!("initial:{s}")));
    for v in targets.iter().flat_map(|t| t.sigmas().0) {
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

/// The `Wrt` of `name` for the first of `targets` that has it ([`resolve`]); the first error
/// if none has.
fn resolve_any(name: &str, inputs: &Inputs<f64>, targets: &[Target]) -> Result<Wrt, String> {
    let mut first = None;
    for t in targets {
        match resolve(name, inputs, t) {
            Ok(w) => return Ok(w),
            Err(e) => first = first.or(Some(e)),
        }
    }
    Err(first.unwrap_or_else(|| "the objective has no targets".into()))
}

/// Sets `wrt` to `value`: an error sigma in every target that has it, anything else in the
/// inputs.
fn apply(inputs: &mut Inputs<f64>, targets: &mut [Target], wrt: &Wrt, value: f64) -> Result<(), String> {
    if let Wrt::Sigma { variable } = wrt {
        let mut set = false;
        for t in targets.iter_mut() {
            set |= t.set_sigma(*variable, value);
        }
        return if set {
            Ok(())
        } else {
            Err(format!("{wrt}: no target has a standard deviation for `{}`", variable.name()))
        };
    }
    threepg_diff::set(inputs, &mut targets[0], wrt, value)
}

impl StandObjective {
    /// The objective `target` of the stand `inputs` on the factors of `space` (their names
    /// resolved by [`resolve`]), with the space's fixed values applied to the inputs. Errors
    /// name the table row of an unknown factor, with the closest known name.
    pub fn new(inputs: &Inputs<f64>, target: &Target, space: &ParameterSpace) -> Result<Self, SpaceError> {
        Self::new_many(inputs, std::slice::from_ref(target), space)
    }

    /// [`StandObjective::new`] with several targets (at least one), computed from the same
    /// runs by [`StandObjective::values_all`]; the objective's value is the first target's. A
    /// factor must be known to one of the targets (an error sigma to a log-likelihood that has
    /// it).
    pub fn new_many(inputs: &Inputs<f64>, targets: &[Target], space: &ParameterSpace) -> Result<Self, SpaceError> {
        assert!(!targets.is_empty(), "an objective needs at least one target");
        let unknown = |name: &str, origin: &Option<Origin>, reason: String| SpaceError::UnknownName {
            at: origin.clone().unwrap_or(Origin { file: "(given)".into(), row: 0 }),
            name: name.to_string(),
            suggestion: suggest(name, targets),
            reason,
        };
        let (mut inputs, mut targets) = (inputs.clone(), targets.to_vec());
        for f in space.fixed() {
            let wrt = resolve_any(&f.name, &inputs, &targets).map_err(|r| unknown(&f.name, &f.origin, r))?;
            if let Some(v) = f.value {
                apply(&mut inputs, &mut targets, &wrt, v).map_err(|r| unknown(&f.name, &f.origin, r))?;
            }
        }
        let wrt = space
            .factors()
            .iter()
            .map(|f| resolve_any(&f.name, &inputs, &targets).map_err(|r| unknown(&f.name, &f.origin, r)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(StandObjective {
            inputs,
            targets,
            wrt,
            options: RunOptions::default(),
            mode: Mode::Reverse,
            kernel: Kernel::Libm,
            packed: Packed::default(),
        })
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
        let targets = vec![target.clone()];
        Ok(StandObjective {
            inputs: inputs.clone(),
            targets,
            wrt,
            options: RunOptions::default(),
            mode: Mode::Reverse,
            kernel: Kernel::Libm,
            packed: Packed::default(),
        })
    }

    /// The same objective with bulk evaluations on `kernel`'s lanes ([`Kernel::Libm`] by
    /// default: bit for bit the `f64` values, on the vector kernels where they agree with the
    /// C library; [`Kernel::Vector`]: the vector kernels in any case).
    /// Single values and gradients are always the `f64` model's.
    pub fn with_kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }

    /// The stand, with the fixed values of the space applied (the factors at the stand's own
    /// values).
    pub fn inputs(&self) -> &Inputs<f64> {
        &self.inputs
    }

    /// The targets, in order (the objective's value is the first's).
    pub fn targets(&self) -> &[Target] {
        &self.targets
    }

    /// The run options.
    pub fn options(&self) -> &RunOptions {
        &self.options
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

    /// The stand and targets with the point `x` applied (e.g. to run the model at an estimate).
    pub fn at(&self, x: &[f64]) -> Result<(Inputs<f64>, Vec<Target>), EvalError> {
        check_dim(self.wrt.len(), x)?;
        let (mut inputs, mut targets) = (self.inputs.clone(), self.targets.clone());
        for (index, (w, &v)) in self.wrt.iter().zip(x).enumerate() {
            apply(&mut inputs, &mut targets, w, v).map_err(|reason| EvalError::Factor {
                index,
                factor: w.to_string(),
                reason,
            })?;
        }
        Ok((inputs, targets))
    }

    /// Whether `target` is not finite at `inputs` whatever the model computes: a
    /// log-likelihood with a standard deviation that is not positive and finite for a variable
    /// it has observations of in the simulated period (`ln σ` and `(y − ŷ)² / σ²` are then not
    /// finite). Such points are not run.
    fn hopeless(inputs: &Inputs<f64>, target: &Target) -> bool {
        let Target::LogLikelihood(l) = target else { return false };
        let (from, n_m) = (inputs.site.from.index(), inputs.n_months() as i64);
        let observed = |v| {
            l.observations.iter().any(|o| {
                let row = o.date.index() - from;
                o.variable == v && (0..n_m).contains(&row) && o.species < inputs.species.len()
            })
        };
        l.sigmas.iter().any(|&(v, s)| !(s > 0.0 && s.is_finite()) && observed(v))
    }

    /// Whether the first `n` targets are all [`StandObjective::hopeless`] at `x` (only the
    /// coordinates that set error sigmas are looked at; `false` for a point of the wrong
    /// dimension, whose error the run reports).
    fn skipped(&self, x: &[f64], n: usize) -> bool {
        self.known_nonfinite(x).iter().take(n).all(|&h| h)
    }

    /// Per target, whether its value at `x` is not finite whatever the model computes (a
    /// log-likelihood with an error sigma ≤ 0 or not finite, for a variable it has
    /// observations of). Looks at the coordinates that set error sigmas only: no run. All
    /// `false` for a point of the wrong dimension.
    pub fn known_nonfinite(&self, x: &[f64]) -> Vec<bool> {
        if x.len() != self.wrt.len() {
            return vec![false; self.targets.len()];
        }
        let mut targets = self.targets.clone();
        for (w, &v) in self.wrt.iter().zip(x) {
            if let Wrt::Sigma { variable } = w {
                for t in targets.iter_mut() {
                    t.set_sigma(*variable, v);
                }
            }
        }
        targets.iter().map(|t| Self::hopeless(&self.inputs, t)).collect()
    }

    /// The values of the first `n` targets at up to `P::N` points in one pass of the model on
    /// lanes: per point, one result per target. `packed` holds the stand on every lane (as
    /// [`pack`] makes it from copies of [`StandObjective::inputs`]); the points' coordinates are
    /// written into their lanes (padding lanes get the first point), which is what packing the
    /// stands with the points applied gives, without copying the stand per point.
    fn lane_values<P: Pack>(
        &self,
        packed: &mut Inputs<P>,
        points: &[Vec<f64>],
        n: usize,
    ) -> Vec<Result<Vec<Result<f64, EvalError>>, EvalError>> {
        // per point, the sigmas of each target (error sigmas are the targets', not inputs)
        let applied: Vec<Result<Vec<Vec<f64>>, EvalError>> = points
            .iter()
            .map(|x| {
                check_dim(self.wrt.len(), x)?;
                let mut targets = self.targets[..n].to_vec();
                for (w, &v) in self.wrt.iter().zip(x) {
                    if let Wrt::Sigma { variable } = w {
                        for t in targets.iter_mut() {
                            t.set_sigma(*variable, v);
                        }
                    }
                }
                Ok(targets.iter().map(|t| t.sigmas().1).collect())
            })
            .collect();
        let ok: Vec<(usize, &Vec<Vec<f64>>)> =
            applied.iter().enumerate().filter_map(|(i, r)| r.as_ref().ok().map(|s| (i, s))).collect();
        let Some(&(_, first)) = ok.first() else {
            return applied.into_iter().map(|r| r.map(|_| Vec::new())).collect();
        };
        let lane = |l: usize| ok.get(l).copied().unwrap_or(ok[0]);
        for (j, w) in self.wrt.iter().enumerate() {
            if matches!(w, Wrt::Sigma { .. }) {
                continue;
            }
            match threepg_diff::wrt::input_slot(packed, w) {
                Ok(slot) => *slot = P::gather(|l| points[lane(l).0][j]),
                // every `wrt` was checked when the objective was built
                Err(reason) => {
                    let e = EvalError::Factor { index: j, factor: w.to_string(), reason };
                    return applied.into_iter().map(|_| Err(e.clone())).collect();
                }
            }
        }
        let sigmas: Vec<Vec<P>> =
            (0..n).map(|t| (0..first[t].len()).map(|k| P::gather(|l| lane(l).1[t][k])).collect()).collect();
        let y = threepg_diff::evaluate_all(packed, &self.options, &self.targets[..n], &sigmas, NanCells::Propagate);
        let mut k = 0;
        applied
            .into_iter()
            .map(|r| {
                r?;
                k += 1;
                Ok(y.iter().map(|v| finite(v.lane(k - 1))).collect())
            })
            .collect()
    }

    /// [`StandObjective::lane_values`] of `points`, `P::N` at a time on the current thread
    /// pool, each worker with its own packed copy of the stand.
    fn on_lanes<P: Pack>(
        &self,
        template: &OnceLock<Result<Inputs<P>, BatchError>>,
        spares: &Spares<P>,
        points: &[Vec<f64>],
        n: usize,
    ) -> Vec<Result<Vec<Result<f64, EvalError>>, EvalError>> {
        if points.is_empty() {
            return Vec::new();
        }
        let template =
            match template.get_or_init(|| pack::<P>(&vec![self.inputs.clone(); P::N], 0, &mut Default::default())) {
                Ok(packed) => packed,
                Err(e) => return points.iter().map(|_| Err(EvalError::Batch(e.clone()))).collect(),
            };
        points
            .par_chunks(P::N)
            .map_init(|| spares.take(template), |packed, c| self.lane_values::<P>(packed, c, n))
            .flatten_iter()
            .collect()
    }

    /// The values of the first `n` targets at `points`, on the lanes of the kernel and the
    /// threads of `bulk`.
    /// Points where every target is [`StandObjective::hopeless`] are not run (their results
    /// are −∞, non-finite); the others are packed onto lanes in order.
    fn bulk_values(
        &self,
        points: &[Vec<f64>],
        n: usize,
        bulk: &Bulk,
    ) -> Vec<Result<Vec<Result<f64, EvalError>>, EvalError>> {
        let skipped: Vec<bool> = points.iter().map(|x| self.skipped(x, n)).collect();
        let run: Vec<Vec<f64>> = points.iter().zip(&skipped).filter(|(_, &s)| !s).map(|(x, _)| x.clone()).collect();
        let mut values = bulk
            .install(|| match threepg_batch::implementation(self.kernel, LaneWidth::Auto).0 {
                Kernel::Libm => self.on_lanes(&self.packed.exact, &self.packed.exact_spares, &run, n),
                Kernel::Vector => self.on_lanes(&self.packed.fast, &self.packed.fast_spares, &run, n),
            })
            .into_iter();
        let never = || vec![Err(EvalError::NonFinite { value: f64::NEG_INFINITY }); n];
        skipped
            .iter()
            .map(|&s| if s { Ok(never()) } else { values.next().expect("one result per point run") })
            .collect()
    }

    /// The values of every target at every point, from one run per point (on the batch
    /// engine's lanes and the threads of `bulk`): per point, one result per target (a
    /// non-finite value is [`EvalError::NonFinite`] for that target alone); a point that cannot
    /// be evaluated at all gives the same error for every target.
    pub fn values_all(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Vec<Result<f64, EvalError>>> {
        let n = self.targets.len();
        self.bulk_values(points, n, bulk).into_iter().map(|r| r.unwrap_or_else(|e| vec![Err(e); n])).collect()
    }

    /// The value of target `k` at `x`, and its gradient written into `grad` (0 for an error
    /// sigma that the target does not have; NaN entries on error).
    pub fn value_and_gradient_of(&self, k: usize, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        check_dim(self.wrt.len(), grad)?;
        let result = self.at(x).and_then(|(inputs, targets)| {
            let target = &targets[k];
            let own: Vec<usize> =
                (0..self.wrt.len()).filter(|&j| threepg_diff::get(&inputs, target, &self.wrt[j]).is_ok()).collect();
            let wrt: Vec<Wrt> = own.iter().map(|&j| self.wrt[j].clone()).collect();
            // every `wrt` was checked when the objective was built and `at` applied them: an
            // error here names the first one the inputs no longer have
            let g = threepg_diff::gradient_nan(&inputs, &self.options, &wrt, target, self.mode, NanCells::Propagate)
                .map_err(|reason| {
                    let index = own
                        .iter()
                        .copied()
                        .find(|&j| threepg_diff::get(&inputs, target, &self.wrt[j]).is_err())
                        .unwrap_or(0);
                    EvalError::Factor { index, factor: self.wrt[index].to_string(), reason }
                })?;
            Ok((g, own))
        });
        match result {
            Ok((g, own)) => {
                grad.fill(0.0);
                for (&j, d) in own.iter().zip(&g.gradient) {
                    grad[j] = *d;
                }
                finite(g.value).inspect_err(|_| grad.fill(f64::NAN))
            }
            Err(e) => {
                grad.fill(f64::NAN);
                Err(e)
            }
        }
    }
}

impl Objective for StandObjective {
    fn dim(&self) -> usize {
        self.wrt.len()
    }

    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        let (inputs, targets) = self.at(x)?;
        let t = &targets[0];
        if Self::hopeless(&inputs, t) {
            return Err(EvalError::NonFinite { value: f64::NEG_INFINITY });
        }
        finite(threepg_diff::evaluate_with(&inputs, &self.options, t, &t.sigmas().1, NanCells::Propagate))
    }

    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        self.value_and_gradient_of(0, x, grad)
    }

    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        self.bulk_values(points, 1, bulk).into_iter().map(|r| r.and_then(|mut v| v.remove(0))).collect()
    }
}
