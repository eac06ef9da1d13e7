//! Morris: design properties, trajectory selection, analysis on functions with known effects,
//! non-finite outputs, bad arguments, independence of the thread count.

use std::f64::consts::PI;
use threepg_sensitivity::morris::{analyze, sample, spread, MorrisOptions};
use threepg_sensitivity::{testfns, BootstrapOptions, Error, Factor, Matrix, Problem};

fn problem() -> Problem {
    Problem::new(vec![
        Factor::new("a", -PI, PI),
        Factor::new("b", 0.0, 10.0),
        Factor::new("c", 1e-3, 2e-3),
        Factor::new("d", -5.0, -1.0),
    ])
    .unwrap()
}

/// The grid level of `x` for factor `f` on `levels` levels, checking that it is one.
fn level(f: &Factor, x: f64, levels: usize) -> usize {
    let l = (x - f.min) / f.width() * (levels - 1) as f64;
    let rounded = l.round();
    assert!((l - rounded).abs() < 1e-9, "{x} is not on the {levels}-level grid of {f:?}");
    rounded as usize
}

#[test]
fn design_is_one_at_a_time_on_the_grid_with_the_jump() {
    let problem = problem();
    let k = problem.dim();
    for (levels, jump) in [(20, None), (4, None), (6, Some(1)), (5, Some(3))] {
        let options = MorrisOptions { levels, jump, trajectories: 50, seed: 3, ..Default::default() };
        let x = sample(&problem, &options).unwrap();
        assert_eq!((x.rows(), x.cols()), (50 * (k + 1), k));
        let jump = jump.unwrap_or(levels / 2);
        let mut levels_seen = vec![vec![false; levels]; k];
        for t in 0..50 {
            let mut moved = vec![false; k];
            for s in 0..=k {
                let row = x.row(t * (k + 1) + s);
                for (j, f) in problem.factors().iter().enumerate() {
                    levels_seen[j][level(f, row[j], levels)] = true;
                }
                if s == 0 {
                    continue;
                }
                let before = x.row(t * (k + 1) + s - 1);
                let changed: Vec<usize> = (0..k).filter(|&j| row[j] != before[j]).collect();
                assert_eq!(changed.len(), 1, "trajectory {t} step {s} changes {changed:?}");
                let j = changed[0];
                assert!(!moved[j], "factor {j} moves twice in trajectory {t}");
                moved[j] = true;
                let f = &problem.factors()[j];
                let steps = level(f, row[j], levels) as i64 - level(f, before[j], levels) as i64;
                assert_eq!(steps.unsigned_abs() as usize, jump);
            }
        }
        // Every level that a jump can start or end on is visited (50 trajectories are plenty for
        // these grids), and no other: with 5 levels and a jump of 3, level 2 never is.
        for seen in &levels_seen {
            let reachable: Vec<bool> = (0..levels).map(|l| l + jump < levels || l >= jump).collect();
            assert_eq!(seen, &reachable, "levels {levels}, jump {jump}");
        }
    }
}

#[test]
fn default_jump_is_salibs_delta() {
    // SALib: Δ = p / (2 (p - 1)) of the range.
    let problem = Problem::new(vec![Factor::new("u", 0.0, 1.0), Factor::new("v", 0.0, 1.0)]).unwrap();
    let x = sample(&problem, &MorrisOptions { trajectories: 20, ..Default::default() }).unwrap();
    let delta = 20.0 / (2.0 * 19.0);
    for t in 0..20 {
        for s in 1..3 {
            let (a, b) = (x.row(t * 3 + s - 1), x.row(t * 3 + s));
            let moved: f64 = a.iter().zip(b).map(|(p, q)| (q - p).abs()).sum();
            assert!((moved - delta).abs() < 1e-12, "{moved} vs {delta}");
        }
    }
}

#[test]
fn same_seed_same_design_other_seed_other_design() {
    let problem = problem();
    let options = MorrisOptions { trajectories: 10, seed: 42, ..Default::default() };
    let a = sample(&problem, &options).unwrap();
    assert_eq!(a, sample(&problem, &options).unwrap());
    assert_ne!(a, sample(&problem, &MorrisOptions { seed: 43, ..options }).unwrap());
}

#[test]
fn selected_trajectories_are_more_dispersed_than_random_ones() {
    let problem = problem();
    let r = 10;
    let selected =
        sample(&problem, &MorrisOptions { trajectories: r, pool: Some(100), seed: 5, ..Default::default() }).unwrap();
    let chosen = spread(&problem, &selected).unwrap();
    let random: Vec<f64> = (0..20)
        .map(|seed| {
            spread(&problem, &sample(&problem, &MorrisOptions { trajectories: r, seed, ..Default::default() }).unwrap())
                .unwrap()
        })
        .collect();
    let best_random = random.iter().cloned().fold(0.0, f64::max);
    let mean_random = random.iter().sum::<f64>() / random.len() as f64;
    assert!(chosen > best_random, "selected spread {chosen} vs best of 20 random designs {best_random}");
    assert!(chosen > 1.05 * mean_random, "selected spread {chosen} vs mean random {mean_random}");
}

#[test]
fn selection_finds_the_brute_force_optimum_of_small_pools() {
    // The pool of `sample` with `pool = Some(m)` is the design of `trajectories = m` (same stream).
    let problem = problem();
    let k = problem.dim();
    let (m, r) = (9, 3);
    for seed in 0..5 {
        let pool = sample(&problem, &MorrisOptions { trajectories: m, levels: 4, seed, ..Default::default() }).unwrap();
        let selected =
            sample(&problem, &MorrisOptions { trajectories: r, levels: 4, pool: Some(m), seed, ..Default::default() })
                .unwrap();
        let trajectory = |t: usize| pool.as_slice()[t * (k + 1) * k..(t + 1) * (k + 1) * k].to_vec();
        let mut best = 0.0f64;
        for a in 0..m {
            for b in a + 1..m {
                for c in b + 1..m {
                    let rows = [trajectory(a), trajectory(b), trajectory(c)].concat();
                    best = best.max(spread(&problem, &Matrix::new(r * (k + 1), k, rows).unwrap()).unwrap());
                }
            }
        }
        let got = spread(&problem, &selected).unwrap();
        assert!(got >= best * (1.0 - 1e-12), "seed {seed}: selected spread {got}, best subset {best}");
    }
}

#[test]
fn linear_function_has_exact_effects() {
    // f = Σ c_i x_i: every effect per fraction of range is c_i (max_i - min_i), per unit c_i.
    let problem = problem();
    let c = [2.0, -0.5, 300.0, 0.0];
    let x = sample(&problem, &MorrisOptions { trajectories: 30, seed: 9, ..Default::default() }).unwrap();
    let y = x.evaluate(2, |x| vec![x.iter().zip(&c).map(|(x, c)| x * c).sum(), 1.0]).unwrap();
    let result = analyze(&problem, &x, &y, &BootstrapOptions::default()).unwrap();
    let linear = &result.objectives[0];
    for (j, f) in problem.factors().iter().enumerate() {
        let expected = c[j] * f.width();
        let tol = 1e-9 * (1.0 + expected.abs());
        assert!((linear.stats.mu[j] - expected).abs() < tol, "mu[{j}] = {}", linear.stats.mu[j]);
        assert!((linear.stats.mu_star[j] - expected.abs()).abs() < tol);
        assert!(linear.stats.sigma[j] < tol, "sigma[{j}] = {}", linear.stats.sigma[j]);
        assert!(linear.mu_star_conf[j] < tol);
        assert!((linear.per_unit.mu[j] - c[j]).abs() < 1e-9 * (1.0 + c[j].abs()));
    }
    assert_eq!((linear.effects.rows(), linear.effects.cols()), (30, 4));
    // A constant objective: no effects at all.
    assert!(result.objectives[1].stats.mu_star.iter().all(|&m| m == 0.0));
}

#[test]
fn ishigami_ranking_and_confidence() {
    let problem = Problem::new((1..=3).map(|i| Factor::new(format!("x{i}"), -PI, PI)).collect()).unwrap();
    let x = sample(&problem, &MorrisOptions { trajectories: 1000, seed: 1, ..Default::default() }).unwrap();
    let y = x.evaluate(1, |x| vec![testfns::ishigami(x, 7.0, 0.1)]).unwrap();
    let m = &analyze(&problem, &x, &y, &BootstrapOptions { seed: 4, ..Default::default() }).unwrap().objectives[0];
    // x1 acts through sin x1 (1 + 0.1 x3^4): always positive effect with Δ ≈ 0.53 of the range;
    // x3 only interacts, so its μ ≈ 0 but μ* and σ are large; x2's effect averages to ~0.
    let s = &m.stats;
    assert!(s.mu_star[0] > s.mu_star[2] && s.mu_star[2] > s.mu_star[1], "{s:?}");
    assert!(s.mu[2].abs() < 0.2 * s.mu_star[2], "{s:?}");
    assert!(s.sigma[2] > s.mu_star[2], "{s:?}");
    for j in 0..3 {
        // The bootstrap CI of μ* is about 1.96 σ(|EE|) / sqrt(r).
        assert!(m.mu_star_conf[j] > 0.0 && m.mu_star_conf[j] < 4.0 * s.sigma[j] / (1000f64).sqrt(), "{m:?}");
    }
}

#[test]
fn trajectories_with_non_finite_outputs_are_dropped_and_counted() {
    let problem = problem();
    let k = problem.dim();
    let x = sample(&problem, &MorrisOptions { trajectories: 40, seed: 2, ..Default::default() }).unwrap();
    // Undefined in a corner: a > 2 and b > 8.
    let f = |x: &[f64]| if x[0] > 2.0 && x[1] > 8.0 { f64::NAN } else { x[0] + x[1] };
    let y = x.evaluate(1, |x| vec![f(x)]).unwrap();
    let touching = (0..40).filter(|t| (0..=k).any(|s| !f(x.row(t * (k + 1) + s)).is_finite())).count();
    assert!(touching > 0 && touching < 40);
    let m = &analyze(&problem, &x, &y, &BootstrapOptions::default()).unwrap().objectives[0];
    assert_eq!(m.trajectories_dropped, touching);
    assert_eq!(m.trajectories_used, 40 - touching);
    assert!((m.stats.mu[0] - 2.0 * PI).abs() < 1e-9 && m.stats.mu.iter().all(|v| v.is_finite()));
    // Nothing finite: an error, not NaN.
    let nan = Matrix::from_column(vec![f64::NAN; x.rows()]);
    assert!(matches!(
        analyze(&problem, &x, &nan, &BootstrapOptions::default()),
        Err(Error::TooFewValid { valid: 0, .. })
    ));
}

#[test]
fn bad_arguments_are_errors() {
    let problem = problem();
    let bad = |o: MorrisOptions| sample(&problem, &o).unwrap_err();
    assert!(matches!(bad(MorrisOptions { levels: 1, ..Default::default() }), Error::TooSmall { value: 1, .. }));
    assert!(matches!(bad(MorrisOptions { trajectories: 1, ..Default::default() }), Error::TooSmall { value: 1, .. }));
    assert!(matches!(
        bad(MorrisOptions { jump: Some(20), ..Default::default() }),
        Error::InvalidJump { jump: 20, levels: 20 }
    ));
    assert!(matches!(bad(MorrisOptions { jump: Some(0), ..Default::default() }), Error::InvalidJump { .. }));
    assert!(matches!(
        bad(MorrisOptions { trajectories: 10, pool: Some(5), ..Default::default() }),
        Error::PoolTooSmall { pool: 5, select: 10 }
    ));
    assert!(matches!(Problem::new(vec![Factor::new("a", 1.0, 1.0)]), Err(Error::InvalidBounds { .. })));
    assert!(matches!(Problem::new(vec![Factor::new("a", 0.0, f64::NAN)]), Err(Error::InvalidBounds { .. })));
    assert!(matches!(
        Problem::new(vec![Factor::new("a", 0.0, 1.0), Factor::new("a", 0.0, 2.0)]),
        Err(Error::DuplicateFactor { .. })
    ));
    assert!(matches!(Problem::new(vec![]), Err(Error::NoFactors)));

    let x = sample(&problem, &MorrisOptions { trajectories: 3, seed: 1, ..Default::default() }).unwrap();
    let y = Matrix::zeros(x.rows(), 1);
    let b = BootstrapOptions::default();
    assert!(matches!(analyze(&problem, &x, &Matrix::zeros(x.rows() - 1, 1), &b), Err(Error::ShapeMismatch { .. })));
    let three = Problem::new(problem.factors()[..3].to_vec()).unwrap();
    assert!(matches!(analyze(&three, &x, &y, &b), Err(Error::ShapeMismatch { expected: 3, found: 4, .. })));
    // A row that moves two factors at once.
    let mut rows: Vec<Vec<f64>> = x.iter_rows().map(<[f64]>::to_vec).collect();
    rows[2] = rows[1].iter().zip(&rows[3]).map(|(a, b)| 0.5 * (a + b) + 0.1).collect();
    let broken = Matrix::from_rows(&rows).unwrap();
    assert!(matches!(analyze(&problem, &broken, &y, &b), Err(Error::NotATrajectory { trajectory: 0, .. })));
    assert!(matches!(
        analyze(&problem, &x, &y, &BootstrapOptions { num_resamples: 1, ..b }),
        Err(Error::TooSmall { value: 1, .. })
    ));
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let problem = problem();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
            let x =
                sample(&problem, &MorrisOptions { trajectories: 20, pool: Some(60), seed: 8, ..Default::default() })
                    .unwrap();
            let y = x.evaluate(1, |x| vec![x[0] * x[1] + x[2].exp() + x[3].sin()]).unwrap();
            (x.clone(), analyze(&problem, &x, &y, &BootstrapOptions::default()).unwrap())
        })
    };
    assert_eq!(run(1), run(3));
}
