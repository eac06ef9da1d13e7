#[path = "../tests/common/mod.rs"]
mod common;
use threepg_core::*;
fn main() {
    let shared = common::shared_dir().unwrap();
    let name = std::env::args().nth(1).unwrap();
    let case = shared.join("reference").join(&name);
    let inputs = common::resolved_inputs(&case);
    let names: Vec<String> = inputs.species.iter().map(|s| s.name.clone()).collect();
    let mut out = FullOutput::new();
    run(&inputs, &RunOptions::default(), &mut out);
    let rows = common::read(&case.join("output.csv"));
    let mut diffs: Vec<(usize, String, String, f64, f64)> = vec![];
    for r in rows {
        if r["value"].is_empty() { continue; }
        let m: usize = r["month_index"].parse().unwrap();
        let s = names.iter().position(|x| x == &r["species"]).unwrap();
        let v = Var::from_name(&r["variable"]).unwrap();
        let e = common::num(&r["value"]);
        let o = out.get(m - 1, s, v).unwrap();
        if e != o && !(e.is_nan() && o.is_nan()) { diffs.push((m, r["variable"].clone(), r["species"].clone(), e, o)); }
    }
    diffs.sort_by_key(|d| d.0);
    for d in diffs.iter().take(12) { println!("{:?} rel {:.2e}", d, ((d.3-d.4)/d.3).abs()); }
    println!("total differing cells: {}", diffs.len());
}
