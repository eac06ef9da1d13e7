//! Several stands calibrated together: one parameter vector, each stand's objective on its part
//! of it, and the sum of their values (the log-likelihood of all the observations when the
//! stands' errors are independent).
//!
//! [`split`] makes the parameter spaces: the factors shared by every stand appear once in the
//! joint space, the others (typically the error sigmas, when every stand has its own) once per
//! stand, named `NAME@STAND`; each stand's own space holds its factors under their plain names,
//! so that its [`crate::StandObjective`] resolves them as for a single stand. [`Joint`] is the
//! objective on the joint space.

use crate::error::{EvalError, SpaceError};
use crate::objective::{check_dim, Bulk, Objective};
use crate::space::{Factor, ParameterSpace};

/// One stand's objective and where its coordinates lie in the joint vector.
#[derive(Debug, Clone)]
pub struct Part<O> {
    /// The stand's objective, on its own coordinates in the order of `coordinates`.
    pub objective: O,
    /// For each of the stand's coordinates, its index in the joint vector.
    pub coordinates: Vec<usize>,
}

/// `f(x) = Σ_s f_s(x[coordinates_s])`, in the order of the parts (so the sum has the same bits
/// whichever way it is evaluated); the gradient adds every part's entries into the joint ones.
#[derive(Debug, Clone)]
pub struct Joint<O> {
    dim: usize,
    parts: Vec<Part<O>>,
}

impl<O: Objective> Joint<O> {
    /// The sum of `parts` on vectors of `dim` coordinates.
    ///
    /// # Errors
    /// [`EvalError::Dimension`] when a part's objective does not take as many coordinates as it
    /// maps, or maps one outside `dim`.
    pub fn new(dim: usize, parts: Vec<Part<O>>) -> Result<Self, EvalError> {
        for p in &parts {
            if p.objective.dim() != p.coordinates.len() {
                return Err(EvalError::Dimension { expected: p.objective.dim(), got: p.coordinates.len() });
            }
            if let Some(&i) = p.coordinates.iter().find(|&&i| i >= dim) {
                return Err(EvalError::Dimension { expected: dim, got: i + 1 });
            }
        }
        Ok(Joint { dim, parts })
    }

    /// The parts, in order.
    pub fn parts(&self) -> &[Part<O>] {
        &self.parts
    }
}

fn restrict(x: &[f64], coordinates: &[usize]) -> Vec<f64> {
    coordinates.iter().map(|&i| x[i]).collect()
}

impl<O: Objective> Objective for Joint<O> {
    fn dim(&self) -> usize {
        self.dim
    }

    fn value(&self, x: &[f64]) -> Result<f64, EvalError> {
        check_dim(self.dim, x)?;
        let mut sum = 0.0;
        for p in &self.parts {
            sum += p.objective.value(&restrict(x, &p.coordinates))?;
        }
        Ok(sum)
    }

    fn value_and_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64, EvalError> {
        check_dim(self.dim, x)?;
        grad.fill(0.0);
        let mut sum = 0.0;
        for p in &self.parts {
            let mut g = vec![0.0; p.coordinates.len()];
            match p.objective.value_and_gradient(&restrict(x, &p.coordinates), &mut g) {
                Ok(v) => sum += v,
                Err(e) => {
                    grad.fill(f64::NAN);
                    return Err(e);
                }
            }
            for (&i, g) in p.coordinates.iter().zip(&g) {
                grad[i] += g;
            }
        }
        Ok(sum)
    }

    /// Every part's bulk form on all the points (each stand on the batch engine), then the sums.
    fn values(&self, points: &[Vec<f64>], bulk: &Bulk) -> Vec<Result<f64, EvalError>> {
        let mut out: Vec<Result<f64, EvalError>> =
            points.iter().map(|x| check_dim(self.dim, x).map(|()| 0.0)).collect();
        let ok: Vec<usize> = (0..points.len()).filter(|&k| out[k].is_ok()).collect();
        for p in &self.parts {
            let local: Vec<Vec<f64>> = ok.iter().map(|&k| restrict(&points[k], &p.coordinates)).collect();
            for (&k, v) in ok.iter().zip(p.objective.values(&local, bulk)) {
                if let Ok(sum) = &mut out[k] {
                    match v {
                        Ok(v) => *sum += v,
                        Err(e) => out[k] = Err(e),
                    }
                }
            }
        }
        out
    }
}

/// One stand's own space and the joint indices of its coordinates.
pub type StandSpace = (ParameterSpace, Vec<usize>);

/// The joint space of stands labelled `stands` that share the factors of `space` except those
/// for which `own` is true, which every stand has a copy of (named `NAME@STAND` in the joint
/// space). Returns the joint space and, per stand, its own space (plain names, in the joint
/// order, with `space`'s fixed values) and the joint indices of its coordinates.
///
/// # Errors
/// [`SpaceError::Duplicate`] when two stands have the same label and something is per stand
/// (their copies would have one name), or a copy's name clashes with a factor of `space`.
pub fn split(
    space: &ParameterSpace,
    stands: &[String],
    own: impl Fn(&Factor) -> bool,
) -> Result<(ParameterSpace, Vec<StandSpace>), SpaceError> {
    let mut joint: Vec<Factor> = Vec::new();
    let mut locals: Vec<(Vec<Factor>, Vec<usize>)> = vec![(Vec::new(), Vec::new()); stands.len()];
    for f in space.factors() {
        if own(f) {
            for (s, label) in stands.iter().enumerate() {
                locals[s].0.push(f.clone());
                locals[s].1.push(joint.len());
                joint.push(Factor { name: format!("{}@{label}", f.name), ..f.clone() });
            }
        } else {
            for local in locals.iter_mut() {
                local.0.push(f.clone());
                local.1.push(joint.len());
            }
            joint.push(f.clone());
        }
    }
    let joint = ParameterSpace::assembled(joint, space.fixed().to_vec())?;
    let locals = locals
        .into_iter()
        .map(|(factors, at)| Ok((ParameterSpace::assembled(factors, space.fixed().to_vec())?, at)))
        .collect::<Result<Vec<_>, SpaceError>>()?;
    Ok((joint, locals))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::FnObjective;

    fn quadratic(centre: Vec<f64>) -> impl Fn(&[f64], &mut [f64]) -> f64 + Sync {
        move |x: &[f64], g: &mut [f64]| {
            let mut v = 0.0;
            for i in 0..x.len() {
                v -= (x[i] - centre[i]).powi(2);
                g[i] = -2.0 * (x[i] - centre[i]);
            }
            v
        }
    }

    #[test]
    fn the_joint_objective_sums_the_parts_and_scatters_their_gradients() {
        // x = (shared, own of stand a, own of stand b)
        let a = FnObjective::new(2, quadratic(vec![1.0, 2.0]));
        let b = FnObjective::new(2, quadratic(vec![3.0, -1.0]));
        let joint = Joint::new(
            3,
            vec![
                Part { objective: &a as &dyn Objective, coordinates: vec![0, 1] },
                Part { objective: &b, coordinates: vec![0, 2] },
            ],
        )
        .unwrap();
        let x = [0.5, 1.0, 0.0];
        let mut g = [0.0; 3];
        let v = joint.value_and_gradient(&x, &mut g).unwrap();
        // −(0.5−1)² − (1−2)² − (0.5−3)² − (0+1)²
        assert_eq!(v, -(0.25 + 1.0 + 6.25 + 1.0));
        assert_eq!(g, [-2.0 * (0.5 - 1.0) - 2.0 * (0.5 - 3.0), 2.0, -2.0]);
        assert_eq!(joint.value(&x).unwrap(), v);
        let points = vec![x.to_vec(), vec![2.0, 2.0, -1.0], vec![1.0]];
        let bulk = joint.values(&points, &Bulk::default());
        assert_eq!(bulk[0].as_ref().unwrap(), &v);
        assert_eq!(bulk[1].as_ref().unwrap(), &(-1.0 - 1.0));
        assert!(matches!(bulk[2], Err(EvalError::Dimension { expected: 3, got: 1 })));
        assert!(matches!(
            Joint::new(2, vec![Part { objective: &a as &dyn Objective, coordinates: vec![0, 2] }]),
            Err(EvalError::Dimension { expected: 2, got: 3 })
        ));
    }

    #[test]
    fn split_copies_the_own_factors_per_stand_and_keeps_plain_names_in_each_stand() {
        let space = ParameterSpace::from_csv(
            "param_name,default,min,max\nalphaCx,0.05,0.02,0.09\nerr_biom_stem,1,0.1,5\nfNn,,,\nk,0.5,0.1,0.9\n",
            "priors.csv",
        )
        .unwrap();
        let stands = ["north".to_string(), "south".to_string()];
        let (joint, locals) = split(&space, &stands, |f| f.name.starts_with("err_")).unwrap();
        let names: Vec<&str> = joint.factors().iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["alphaCx", "err_biom_stem@north", "err_biom_stem@south", "k"]);
        assert_eq!(locals[0].1, [0, 1, 3]);
        assert_eq!(locals[1].1, [0, 2, 3]);
        let local: Vec<&str> = locals[1].0.factors().iter().map(|f| f.name.as_str()).collect();
        assert_eq!(local, ["alphaCx", "err_biom_stem", "k"]);
        assert_eq!(locals[1].0.fixed().len(), 1);
        assert_eq!(joint.factors()[2].lower, 0.1);
        // a default outside its range, accepted when the table was read, stays accepted
        let outside = ParameterSpace::from_csv_with(
            "param_name,default,min,max\nk,1.5,0.1,0.9\n",
            "p.csv",
            crate::space::OutsideDefault::Allow,
        )
        .unwrap();
        assert_eq!(split(&outside, &stands, |_| true).unwrap().1[1].0.factors()[0].default, 1.5);
        // shared sigmas: one space for all
        let (shared, locals) = split(&space, &stands, |_| false).unwrap();
        assert_eq!(shared.dim(), 3);
        assert_eq!(locals[1].1, [0, 1, 2]);
        // two stands of one name cannot each have their own sigma
        let twice = ["a".to_string(), "a".to_string()];
        assert!(matches!(split(&space, &twice, |f| f.name.starts_with("err_")), Err(SpaceError::Duplicate { .. })));
    }
}
