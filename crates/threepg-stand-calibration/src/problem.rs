//! The calibration problem: stands, their observations and the prior table's calibrated space,
//! as one log-likelihood of the calibrated parameters (natural coordinates).

use crate::Error;
use threepg_batch::Kernel;
use threepg_core::{FullOutput, Inputs, Observation, RunOptions, YearMonth};
use threepg_diff::Objective as Target;
use threepg_problem::joint::split;
use threepg_problem::likelihood::{is_sigma, likelihood};
use threepg_problem::{Joint, Objective, ParameterSpace, Part, StandObjective};

/// One calibrated stand.
pub struct Stand {
    /// Its label (a folder or file name on the command line, a list name in R): it names the
    /// stand's own sigmas (`err_VARIABLE@LABEL`) and its lines in reports.
    pub label: String,
    /// Its prepared inputs.
    pub inputs: Inputs<f64>,
    /// Its observations, inside the simulated months ([`simulated`]).
    pub observations: Vec<Observation>,
}

/// Whether several stands share their error sigmas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SigmaSharing {
    /// One sigma per observed variable for all stands.
    #[default]
    Shared,
    /// Every stand its own sigmas: the `err_` rows are copied per stand as `err_VARIABLE@STAND`.
    PerStand,
}

/// Observations kept by [`simulated`].
pub struct Simulated {
    /// The observations inside the simulated months.
    pub observations: Vec<Observation>,
    /// How many were outside and left out.
    pub left_out: usize,
    /// The first simulated month.
    pub first: YearMonth,
    /// The last simulated month.
    pub last: YearMonth,
}

/// The observations inside the months that `inputs` simulate. One outside is an error naming
/// it ([`Error::Outside`]), unless `ignore_outside` (then it is left out and counted); none left
/// is [`Error::NoObservations`].
pub fn simulated(points: Vec<Observation>, inputs: &Inputs<f64>, ignore_outside: bool) -> Result<Simulated, Error> {
    let (first, last) = (inputs.date(0), inputs.date(inputs.n_months() - 1));
    let inside = |p: &Observation| first <= p.date && p.date <= last;
    if let Some(o) = points.iter().find(|p| !inside(p)).filter(|_| !ignore_outside) {
        return Err(Error::Outside { variable: o.variable.name(), date: o.date, first, last });
    }
    let before = points.len();
    let observations: Vec<Observation> = points.into_iter().filter(inside).collect();
    if observations.is_empty() {
        return Err(Error::NoObservations);
    }
    Ok(Simulated { left_out: before - observations.len(), observations, first, last })
}

/// Stands sharing the calibrated parameters of a prior table, and their joint Gaussian
/// log-likelihood on the calibrated space (natural coordinates).
pub struct CalibrationProblem {
    stands: Vec<Stand>,
    space: ParameterSpace,
    likelihood: Joint<StandObjective>,
    unused: Vec<&'static str>,
}

impl CalibrationProblem {
    /// The problem of `stands` calibrated on the factors of `priors` (rows with a range; the
    /// others fixed), the standard deviations `sigmas` (`VARIABLE`, sd) given for observed
    /// variables without an `err_` row, with several stands sharing the sigmas or each having
    /// its own (`sharing`), every run with `options` on `kernel`.
    ///
    /// # Errors
    /// Nothing to calibrate, a sigma whose range reaches 0, two stands with one label, sigmas
    /// that threepg-diff rejects, a stand whose inputs lack a calibrated parameter.
    pub fn new(
        stands: Vec<Stand>,
        priors: ParameterSpace,
        sigmas: &[(String, f64)],
        sharing: SigmaSharing,
        options: RunOptions,
        kernel: Kernel,
    ) -> Result<Self, Error> {
        if priors.dim() == 0 {
            return Err(Error::NothingToCalibrate);
        }
        if let Some(f) = priors.factors().iter().find(|f| is_sigma(&f.name) && f.lower <= 0.0) {
            return Err(Error::SigmaAtZero {
                at: f.origin.as_ref().map(|o| format!("{o}, column \"min\": ")).unwrap_or_default(),
                name: f.name.clone(),
                lower: f.lower,
                upper: f.upper,
            });
        }
        let labels: Vec<String> = stands.iter().map(|s| s.label.clone()).collect();
        if let Some(k) = (1..labels.len()).find(|&k| labels[..k].contains(&labels[k])) {
            return Err(Error::SameLabel(labels[k].clone()));
        }
        let per_stand = sharing == SigmaSharing::PerStand && stands.len() > 1;
        let (joint, locals) = split(&priors, &labels, |f| per_stand && is_sigma(&f.name)).map_err(Error::Priors)?;
        let mut parts = Vec::with_capacity(stands.len());
        let mut unused: Vec<&'static str> = Vec::new();
        for (stand, (local, coordinates)) in stands.iter().zip(locals) {
            let (ll, left_out) = likelihood(stand.observations.clone(), sigmas, &local).map_err(Error::Sigma)?;
            for v in left_out {
                if !unused.contains(&v) {
                    unused.push(v);
                }
            }
            let objective = StandObjective::new(&stand.inputs, &Target::LogLikelihood(ll), &local)
                .map_err(|e| {
                    Error::Stand(if stands.len() > 1 { format!("stand {}: {e}", stand.label) } else { e.to_string() })
                })?
                .with_options(options)
                .with_kernel(kernel);
            parts.push(Part { objective, coordinates });
        }
        let likelihood = Joint::new(joint.dim(), parts).map_err(Error::Eval)?;
        Ok(CalibrationProblem { stands, space: joint, likelihood, unused })
    }

    /// The stands.
    pub fn stands(&self) -> &[Stand] {
        &self.stands
    }

    /// The calibrated space (with several stands and per-stand sigmas, their copies named
    /// `NAME@STAND`).
    pub fn space(&self) -> &ParameterSpace {
        &self.space
    }

    /// The log-likelihood on the natural coordinates of [`Self::space`].
    pub fn likelihood(&self) -> &Joint<StandObjective> {
        &self.likelihood
    }

    /// The run options of every stand's runs.
    pub fn options(&self) -> &RunOptions {
        self.likelihood.parts()[0].objective.options()
    }

    /// The observed variables left out of the likelihood for want of a standard deviation.
    pub fn unused(&self) -> &[&'static str] {
        &self.unused
    }

    /// The calibrated parameters' names.
    pub fn names(&self) -> Vec<String> {
        self.space.factors().iter().map(|f| f.name.clone()).collect()
    }

    /// The root mean square error and the number of observations per stand and observed
    /// variable of the model at the natural point `x` (the variable's name, prefixed by the
    /// stand's label when there are several), in the variable's unit.
    pub fn rmse(&self, x: &[f64]) -> Result<Vec<(String, f64, usize)>, Error> {
        let mut per: Vec<(String, f64, usize)> = Vec::new();
        for (stand, part) in self.stands.iter().zip(self.likelihood.parts()) {
            let local: Vec<f64> = part.coordinates.iter().map(|&i| x[i]).collect();
            let (inputs, _) = part.objective.at(&local).map_err(Error::Eval)?;
            let mut out = FullOutput::with_capacity(inputs.n_months(), inputs.species.len());
            threepg_core::run(&inputs, part.objective.options(), &mut out);
            let from = inputs.site.from.index();
            for o in &stand.observations {
                let m = (o.date.index() - from) as usize;
                let sim = out.get(m, o.species, o.variable).unwrap_or(f64::NAN);
                let name = self.labelled(stand, o.variable.name());
                match per.iter_mut().find(|p| p.0 == name) {
                    Some(p) => {
                        p.1 += (sim - o.value).powi(2);
                        p.2 += 1;
                    }
                    None => per.push((name, (sim - o.value).powi(2), 1)),
                }
            }
        }
        Ok(per.into_iter().map(|(n, s, k)| (n, (s / k as f64).sqrt(), k)).collect())
    }

    /// `name`, prefixed by the stand's label when there are several stands.
    fn labelled(&self, stand: &Stand, name: &str) -> String {
        if self.stands.len() > 1 {
            format!("{}: {name}", stand.label)
        } else {
            name.to_string()
        }
    }

    /// The parameters whose likelihood gradient is exactly zero at every point of `at`
    /// (natural coordinates): not identified by the observations there.
    pub fn not_identified(&self, at: &[&[f64]]) -> Vec<String> {
        let mut zero = vec![true; self.space.dim()];
        for x in at {
            let mut g = vec![0.0; self.space.dim()];
            if self.likelihood.value_and_gradient(x, &mut g).is_ok() {
                zero.iter_mut().zip(&g).for_each(|(z, g)| *z &= *g == 0.0);
            }
        }
        self.names().into_iter().zip(zero).filter(|(_, z)| *z).map(|(n, _)| n).collect()
    }

    /// The observed values by variable, each labelled by its month and species (and stand),
    /// for the `observed_data` group of an ArviZ store.
    pub fn observed_variables(&self) -> Vec<(String, Vec<(String, f64)>)> {
        let mut out: Vec<(String, Vec<(String, f64)>)> = Vec::new();
        for stand in &self.stands {
            for o in &stand.observations {
                let label = self.labelled(stand, &format!("{} {}", o.date, stand.inputs.species[o.species].name));
                let name = o.variable.name().to_string();
                match out.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, v)) => v.push((label, o.value)),
                    None => out.push((name, vec![(label, o.value)])),
                }
            }
        }
        out
    }
}
