//! Lists the output values of one r3PG reference case that are not bitwise equal to r3PG's,
//! earliest month first (a tool for hunting the last-bit differences).
//!
//! ```text
//! cargo run --release -p threepg-core --example reference_diff -- mixture_height2_bias
//! ```

use threepg_testkit::shared;

use threepg_core::*;

fn main() {
    let Some(shared) = shared::dir() else { return };
    let Some(name) = std::env::args().nth(1) else {
        eprintln!("usage: reference_diff CASE   (a folder of {}/reference)", shared.display());
        return;
    };
    let case = shared.join("reference").join(&name);
    let inputs = shared::resolved_inputs(&case);
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let mut out = FullOutput::new();
    run(&inputs, &RunOptions::default(), &mut out);
    let mut diffs = Vec::new();
    for r in shared::read(&case.join("output.csv")) {
        if r["value"].is_empty() {
            continue;
        }
        let m: usize = r["month_index"].parse().expect("month index");
        let s = names.iter().position(|x| x == &r["species"]).expect("species of the case");
        let v = Var::from_name(&r["variable"]).expect("output variable");
        let (theirs, ours) = (shared::num(&r["value"]), out.get(m - 1, s, v).unwrap_or(f64::NAN));
        if theirs.to_bits() != ours.to_bits() && !(theirs.is_nan() && ours.is_nan()) {
            diffs.push((m, r["variable"].clone(), r["species"].clone(), theirs, ours));
        }
    }
    diffs.sort_by_key(|d| d.0);
    for (m, var, sp, theirs, ours) in diffs.iter().take(20) {
        println!(
            "month {m:>4} {var:<24} {sp:<24} r3PG {theirs:<24e} ours {ours:<24e} rel {:.2e}",
            ((theirs - ours) / theirs).abs()
        );
    }
    println!("{name}: {} values not bitwise equal to r3PG's", diffs.len());
}
