//! The parameter draws that every cell is run at.

use crate::GridError;
use std::path::Path;
use threepg_batch::ParameterTable;
use threepg_calibration::{predictive, Draws};
use threepg_core::{Inputs, Var};
use threepg_diff::{Objective as Target, Wrt};

/// Parameter draws: rows of a parameter-set table (`--parameter-sets`), or draws of a
/// posterior that `threepg calibrate` wrote (its model inputs; the error sigmas `err_*` are
/// left aside). Draws are applied after a cell's own values.
#[derive(Debug, Clone)]
pub enum DrawSet {
    /// A parameter-set table: one draw per run of the table.
    Sets(ParameterTable),
    /// Points of named inputs (`alphaCx`, `alphaCx:SPECIES`, `site:fertility`, ...).
    Points {
        /// The inputs' names, as in the posterior.
        names: Vec<String>,
        /// The draws, one value per name.
        points: Vec<Vec<f64>>,
        /// The id of each draw (`chain.draw`).
        ids: Vec<String>,
    },
}

impl DrawSet {
    /// Reads a `draws.csv` of `threepg calibrate` (the header `chain,draw,...,lp`) keeping `n`
    /// draws evenly spaced over the chains, or else a parameter-set table.
    pub fn read(path: &Path, n: usize) -> Result<DrawSet, GridError> {
        let text = std::fs::read_to_string(path).map_err(|e| GridError::Input(format!("{}: {e}", path.display())))?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        if text.starts_with("chain,draw,") {
            let draws =
                Draws::from_csv(text, &path.display().to_string()).map_err(|e| GridError::Input(e.to_string()))?;
            return Ok(DrawSet::posterior(&draws, n));
        }
        let table = ParameterTable::from_csv(text.as_bytes())
            .map_err(|e| GridError::Input(format!("{}: {e}", path.display())))?;
        Ok(DrawSet::Sets(table))
    }

    /// `n` draws of a posterior, evenly spaced over the chains one after the other (all of
    /// them where there are fewer), without its error sigmas.
    pub fn posterior(draws: &Draws, n: usize) -> DrawSet {
        let keep: Vec<usize> =
            (0..draws.dim()).filter(|&q| !threepg_problem::likelihood::is_sigma(&draws.names[q])).collect();
        let all = draws.points();
        let per_chain = draws.draws();
        let chosen = predictive::thin(all.len(), n);
        DrawSet::Points {
            names: keep.iter().map(|&q| draws.names[q].clone()).collect(),
            points: chosen.iter().map(|&i| keep.iter().map(|&q| all[i][q]).collect()).collect(),
            ids: chosen.iter().map(|&i| format!("{}.{}", i / per_chain.max(1), i % per_chain.max(1))).collect(),
        }
    }

    /// One draw that changes nothing: each cell runs once, with the stand's parameters.
    pub fn stand_parameters() -> DrawSet {
        DrawSet::Sets(ParameterTable::new(&[], None, vec![vec![]]).expect("an empty table is valid"))
    }

    /// Number of draws.
    pub fn len(&self) -> usize {
        match self {
            DrawSet::Sets(t) => t.n_runs(),
            DrawSet::Points { points, .. } => points.len(),
        }
    }

    /// Whether there are no draws.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The id of draw `k`: the table's run id, or `chain.draw` of a posterior.
    pub fn id(&self, k: usize) -> String {
        match self {
            DrawSet::Sets(t) => t.run_id(k).to_string(),
            DrawSet::Points { ids, .. } => ids[k].clone(),
        }
    }

    /// Resolves the draws against a cell's inputs: `Err` names the column that does not fit.
    pub(crate) fn resolve(&self, inputs: &Inputs<f64>) -> Result<Resolved<'_>, GridError> {
        match self {
            DrawSet::Sets(t) => {
                t.check(inputs).map_err(|e| GridError::Input(format!("--draws: {e}")))?;
                Ok(Resolved::Sets(t))
            }
            DrawSet::Points { names, points, .. } => {
                let target = dummy_target();
                let wrt = names
                    .iter()
                    .map(|n| {
                        Wrt::parse(n, inputs)
                            .and_then(|w| threepg_diff::get(inputs, &target, &w).map(|_| w))
                            .map_err(|e| GridError::Input(format!("--draws: column `{n}`: {e}")))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                let resolved = Resolved::Points { wrt, points };
                for k in 0..points.len() {
                    resolved.apply(inputs, k)?;
                }
                Ok(resolved)
            }
        }
    }
}

/// An output target for setting inputs (no sigmas, so every `Wrt` is an input).
fn dummy_target() -> Target {
    Target::Output { species: 0, variable: Var::biom_stem, month: 0 }
}

/// Draws resolved against the stand's structure (the same for every cell).
pub(crate) enum Resolved<'a> {
    Sets(&'a ParameterTable),
    Points { wrt: Vec<Wrt>, points: &'a [Vec<f64>] },
}

impl Resolved<'_> {
    /// `inputs` at draw `k`.
    pub(crate) fn apply(&self, inputs: &Inputs<f64>, k: usize) -> Result<Inputs<f64>, GridError> {
        match self {
            Resolved::Sets(t) => Ok(t.apply(inputs, k)),
            Resolved::Points { wrt, points } => {
                let mut out = inputs.clone();
                let mut target = dummy_target();
                for (w, &v) in wrt.iter().zip(&points[k]) {
                    threepg_diff::set(&mut out, &mut target, w, v)
                        .map_err(|e| GridError::Input(format!("--draws: draw {}: {w}: {e}", k + 1)))?;
                }
                Ok(out)
            }
        }
    }
}
