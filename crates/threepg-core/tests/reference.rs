//! Every r3PG reference case of `../shared/reference`, run from the inputs r3PG's preparation
//! handed to its core (`resolved/`), compared with r3PG's output value by value:
//! `|ours − r3PG| ≤ 1e−10 · max(|ours|, |r3PG|) + 1e−12`, NaN where r3PG has NaN, missing where
//! r3PG's cell is empty, infinities equal. The same with `output_first_call.csv` where it exists.
//!
//! The location of the data is `THREEPG_SHARED` (default: `../shared` beside the project).

use threepg_testkit::shared;

use std::path::Path;
use threepg_core::*;
use threepg_testkit::shared::*;

struct Worst {
    rel: f64,
    what: String,
}

/// Compares a run with an r3PG output table; returns the failures (at most a few) and the worst
/// relative difference.
fn compare(out: &FullOutput, names: &[String], table: &Path) -> (Vec<String>, Worst, usize, usize) {
    let mut failures = Vec::new();
    let mut worst = Worst { rel: 0.0, what: "-".into() };
    let mut n = 0;
    let mut not_bitwise = 0;
    let mut rdr = csv::Reader::from_path(table).unwrap();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let m: usize = rec[0].parse().unwrap();
        let s = names.iter().position(|x| x == &rec[2]).unwrap();
        let var = Var::from_name(&rec[5]).unwrap_or_else(|| panic!("unknown variable {}", &rec[5]));
        let expected = &rec[6];
        let ours = out.get(m - 1, s, var);
        n += 1;
        let place = format!("{} of {} in month {} ({})", &rec[5], &rec[2], m, &rec[1]);
        let bad = match (expected.is_empty(), ours) {
            (true, None) => None,
            (true, Some(v)) => Some(format!("{place}: r3PG masks it, we have {v}")),
            (false, None) => Some(format!("{place}: we mask it, r3PG has {expected}")),
            (false, Some(v)) => {
                let e = num(expected);
                if e.is_nan() || v.is_nan() {
                    (e.is_nan() != v.is_nan()).then(|| format!("{place}: r3PG {e}, ours {v}"))
                } else if e.is_infinite() || v.is_infinite() {
                    (e != v).then(|| format!("{place}: r3PG {e}, ours {v}"))
                } else {
                    if v.to_bits() != e.to_bits() {
                        not_bitwise += 1;
                    }
                    let scale = v.abs().max(e.abs());
                    let rel = if scale > 0.0 { (v - e).abs() / scale } else { 0.0 };
                    if rel > worst.rel {
                        worst = Worst { rel, what: place.clone() };
                    }
                    ((v - e).abs() > 1e-10 * scale + 1e-12)
                        .then(|| format!("{place}: r3PG {e:e}, ours {v:e} (rel {rel:.2e})"))
                }
            }
        };
        if let Some(b) = bad {
            if failures.len() < 8 {
                failures.push(b);
            } else if failures.len() == 8 {
                failures.push("...".into());
            }
        }
    }
    (failures, worst, n, not_bitwise)
}

#[test]
fn every_reference_case_matches_r3pg() {
    let Some(shared) = shared::dir() else { return };
    let cases = cases(&shared);
    assert!(cases.len() >= 22, "expected the 22 reference cases, found {}", cases.len());
    let mut all_failures = Vec::new();
    let mut total_not_bitwise = 0;
    for case in &cases {
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        let inputs = resolved_inputs(case);
        let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
        for (file, first_call) in [("output.csv", false), ("output_first_call.csv", true)] {
            let table = case.join(file);
            if !table.exists() {
                continue;
            }
            let mut out = FullOutput::new();
            run(&inputs, &RunOptions { first_call, ..RunOptions::default() }, &mut out);
            let (failures, worst, n, not_bitwise) = compare(&out, &names, &table);
            total_not_bitwise += not_bitwise;
            println!(
                "{name:<34} {file:<22} {n:>6} values, {not_bitwise:>4} not bitwise  max rel diff {:.3e}  at {}{}",
                worst.rel,
                worst.what,
                if failures.is_empty() { "" } else { "  FAILED" }
            );
            all_failures.extend(failures.into_iter().map(|f| format!("{name}/{file}: {f}")));
        }
    }
    assert!(all_failures.is_empty(), "differences from r3PG:\n{}", all_failures.join("\n"));
    // With glibc's vector math library (x86-64 GNU/Linux), every value is bitwise r3PG's (see
    // docs/r3pg-differences.md).
    if cfg!(threepg_libmvec) {
        assert_eq!(total_not_bitwise, 0, "values not bitwise equal to r3PG's");
    }
    println!("values not bitwise equal to r3PG's: {total_not_bitwise}");
}
