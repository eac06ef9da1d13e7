//! Why a factor has no effect on an objective: the flat-factor report.
//!
//! A factor is flat when its derivative (DGSM) or every elementary effect (Morris) is exactly
//! zero at every point sampled. The reason is known when the model never reads the input under
//! the chosen settings (threepg-io's record of which parameters a setting uses, the same that
//! decides whether an NA parameter is an error), when it is a size-distribution coefficient
//! without the bias correction, or when it is an error sigma of observations that the objective
//! does not contain. Otherwise the model reads the input but the objective does not move with
//! it anywhere in the box: the input feeds only other outputs (the height allometry `aH`,
//! `nHB`, `nHC` of 3-PGpjs feeds height, not stem biomass), or a clamp, switch or threshold is
//! active at every point sampled (as `latitude` or a thinning age, whose derivatives are zero
//! by construction) — that is said, without a more precise reason.

use threepg_core::Inputs;
use threepg_diff::{Objective as Target, Wrt};

/// Why the factor `wrt` does not affect `target` on the stand `inputs` (the stand with the
/// fixed rows of the factor tables applied, as `StandObjective::inputs` gives it; a setting
/// that depends on another factor is judged at the stand's own value of it).
pub fn reason(wrt: &Wrt, inputs: &Inputs<f64>, target: &Target) -> String {
    match wrt {
        Wrt::Parameter { name, species } => match inputs.species.get(*species) {
            Some(sp)
                if threepg_io::parameter_use(name, &sp.parameters, &inputs.settings, inputs.site.soil_class)
                    .is_none() =>
            {
                format!("not read by the model under the chosen settings ({})", settings(inputs))
            }
            _ => unknown(),
        },
        Wrt::SizeDist { .. } if !inputs.settings.correct_bias => {
            "size-distribution coefficients are read only with correct_bias = 1".to_string()
        }
        Wrt::Sigma { variable } if !target.sigmas().0.contains(variable) => {
            format!("the objective contains no observations of {}", variable.name())
        }
        _ => unknown(),
    }
}

fn unknown() -> String {
    "read by the model, but no change of it reaches the objective at any point sampled (it feeds only other \
     outputs, or a clamp, switch or threshold holds the objective still throughout the box)"
        .to_string()
}

/// The six settings as `light_model=1, ...`.
fn settings(inputs: &Inputs<f64>) -> String {
    let values = inputs.settings.values();
    threepg_core::inputs::SETTING_NAMES
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
