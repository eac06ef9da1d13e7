//! Time of one gradient of the Solling log-likelihood (the r3PG vignette: solling_vignette_s1
//! inputs, observ_solling.csv, σ = error_solling.csv defaults) w.r.t. the vignette's 26
//! calibration parameters (20 model + 6 σ) and w.r.t. all 82 species parameters, forward and
//! reverse, as a ratio to one f64 run of the same objective measured in the same process.
//!
//! `CARGO_TARGET_DIR=/tmp/target-diff cargo run --release -p threepg-diff --features bench --example bench_gradient`

use threepg_testkit::shared;

use std::time::Instant;
use threepg_core::{RunOptions, PARAMETERS};
use threepg_diff::*;

/// Median seconds of `f` over enough repetitions to fill about `budget` seconds.
fn time(budget: f64, mut f: impl FnMut()) -> f64 {
    let t0 = Instant::now();
    f();
    let once = t0.elapsed().as_secs_f64();
    let reps = ((budget / once.max(1e-9)) as usize).clamp(3, 2000);
    let mut ts: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    ts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    ts[reps / 2]
}

fn main() {
    let Some(shared) = shared::dir() else { return };
    let inputs = shared::resolved_inputs(&shared.join("reference/solling_vignette_s1"));
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let observations = threepg_io::read_observations(&shared.join("data/solling/observ_solling.csv"), &names).unwrap();
    let ll = LogLikelihood { observations, sigmas: shared::solling_sigmas(&shared) };
    let objective = Objective::LogLikelihood(ll.clone());
    let opt = RunOptions::default();
    let mut w26: Vec<Wrt> = shared::VIGNETTE_20.iter().map(|n| Wrt::parameter(n, 0)).collect();
    w26.extend(ll.sigmas.iter().map(|s| Wrt::sigma(s.0)));
    let w82: Vec<Wrt> = PARAMETERS.iter().map(|p| Wrt::parameter(p.name, 0)).collect();

    let budget = 2.0;
    let t_f64 = time(budget, || {
        std::hint::black_box(value(&inputs, &opt, &objective));
    });
    let ll_value = value(&inputs, &opt, &objective);
    println!(
        "Solling log-likelihood = {ll_value} ({} months, {} observed cells)",
        inputs.n_months(),
        ll.observations.len()
    );
    println!("f64 run of the objective: {:.3} ms", t_f64 * 1e3);
    let g = reverse_gradient(&inputs, &opt, &w26, &objective).unwrap();
    println!("tape: {} nodes, {:.1} MB", g.tape_nodes, g.tape_bytes as f64 / 1e6);
    println!("{:<34} {:>10} {:>8} {:>8} {:>6}", "gradient", "ms", "f64 ms", "x f64", "runs");
    // interleaved: each repetition times one f64 run and one gradient back to back, so that the
    // ratio survives a machine shared with other jobs; medians of both and of the ratios
    let report = |label: &str, f: &mut dyn FnMut() -> Gradient| {
        let g = f();
        assert_eq!(g.value, ll_value);
        let t0 = Instant::now();
        f();
        let reps = ((budget / t0.elapsed().as_secs_f64()) as usize).clamp(5, 500);
        let (mut tf, mut tg, mut ratio) = (vec![], vec![], vec![]);
        for _ in 0..reps {
            let t = Instant::now();
            std::hint::black_box(value(&inputs, &opt, &objective));
            let a = t.elapsed().as_secs_f64();
            let t = Instant::now();
            std::hint::black_box(f());
            let b = t.elapsed().as_secs_f64();
            tf.push(a);
            tg.push(b);
            ratio.push(b / a);
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(|a, b| a.partial_cmp(b).unwrap());
            v[v.len() / 2]
        };
        let (mf, mg, mr) = (med(&mut tf), med(&mut tg), med(&mut ratio));
        println!("{label:<34} {:>10.3} {:>8.3} {:>8.2} {:>6}", mg * 1e3, mf * 1e3, mr, g.runs);
    };
    report("26 (20 par + 6 sigma), reverse", &mut || reverse_gradient(&inputs, &opt, &w26, &objective).unwrap());
    report("26, forward Dual<16> (2 passes)", &mut || forward_gradient::<16>(&inputs, &opt, &w26, &objective).unwrap());
    report("26, forward Dual<26> (1 pass)", &mut || forward_gradient::<26>(&inputs, &opt, &w26, &objective).unwrap());
    report("82 parameters, reverse", &mut || reverse_gradient(&inputs, &opt, &w82, &objective).unwrap());
    report("82, forward Dual<16> (6 passes)", &mut || forward_gradient::<16>(&inputs, &opt, &w82, &objective).unwrap());
    report("82, forward Dual<26> (4 passes)", &mut || forward_gradient::<26>(&inputs, &opt, &w82, &objective).unwrap());
}
