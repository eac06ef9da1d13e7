//! `threepg predict`: bands from hand-written draws equal the runs of those parameter values
//! (bitwise with exact math), CSV and Zarr draws give the same table, and bad input exits 2.

mod common;
use common::{assert_input_error, s, stderr, stdout, threepg};

use std::fs;
use std::path::Path;

/// `date,species,variable -> values` of a long table with a header.
fn rows(text: &str) -> Vec<Vec<String>> {
    text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

/// Three draws of alphaCx (and an error sigma, which is not a model input).
const DRAWS: &str = "chain,draw,alphaCx,err_dbh,lp,diverging
0,0,0.04,1.0,-10,0
1,0,0.06,1.1,-11,0
2,0,0.05,0.9,-12,1
";

#[test]
fn bands_are_the_quantiles_of_the_runs_at_the_draws() {
    let tmp = tempfile::tempdir().unwrap();
    let draws = tmp.path().join("draws.csv");
    fs::write(&draws, DRAWS).unwrap();
    let o = threepg(&[
        "predict",
        "--example",
        "--draws",
        s(&draws),
        "--variables",
        "biom_stem,lai",
        "--quantiles",
        "0,50,100",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("3 draws of 3 run"), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(table.starts_with("date,species,variable,q0,q50,q100,draws\n"), "{}", &table[..80]);
    // the same three runs through --parameter-sets
    let sets = tmp.path().join("sets.csv");
    fs::write(&sets, "alphaCx\n0.04\n0.06\n0.05\n").unwrap();
    let months: Vec<String> = (2000..2030).flat_map(|y| (1..=12).map(move |m| format!("{y}-{m:02}"))).collect();
    let at = months.join(",");
    let runs =
        threepg(&["run", "--example", "--parameter-sets", s(&sets), "--variables", "biom_stem,lai", "--at", &at]);
    assert!(runs.status.success(), "{}", stderr(&runs));
    let runs = stdout(&runs);
    let header: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (date, var, value) = (col("date"), col("variable"), col("value"));
    let band = rows(&table);
    let mut checked = 0;
    for b in &band {
        let mut v: Vec<f64> = rows(&runs)
            .iter()
            .filter(|r| r[date] == b[0] && r[var] == b[2])
            .map(|r| r[value].parse().unwrap())
            .collect();
        if v.is_empty() {
            continue;
        }
        assert_eq!(v.len(), 3, "{b:?}");
        v.sort_by(f64::total_cmp);
        let q: Vec<f64> = b[3..6].iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(q, v, "{b:?}");
        assert_eq!(b[6], "3");
        checked += 1;
    }
    assert_eq!(checked, 2 * 360, "rows compared");
}

#[test]
fn zarr_draws_give_the_same_bands_and_a_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = tmp.path().join("stand");
    assert!(threepg(&["example", s(&stand)]).status.success());
    // observations of the truth, then a short NUTS calibration writing both forms of draws
    let obs = tmp.path().join("obs.csv");
    fs::write(&obs, "date,biom_stem\n2005-12,120\n2010-12,150\n2015-12,185\n").unwrap();
    let priors = tmp.path().join("priors.csv");
    fs::write(&priors, "param_name,default,min,max\nalphaCx,0.06,0.03,0.08\nerr_biom_stem,5,1,20\n").unwrap();
    let cal = tmp.path().join("cal");
    let o = threepg(&[
        "calibrate",
        s(&stand),
        "--observations",
        s(&obs),
        "--priors",
        s(&priors),
        "--method",
        "nuts",
        "--chains",
        "2",
        "--tune",
        "50",
        "--draws",
        "50",
        "--plot",
        s(&tmp.path().join("trace.png")),
        "-o",
        s(&cal),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::metadata(tmp.path().join("trace.png")).unwrap().len() > 1000);
    let predict = |draws: &Path, out: &str, plot: Option<&Path>| {
        let out = tmp.path().join(out);
        let mut a = vec!["predict", s(&stand), "--draws", s(draws), "--n", "40", "-o", s(&out)];
        if let Some(p) = plot {
            a.extend(["--plot", s(p), "--observations", s(&obs)]);
        }
        let o = threepg(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        fs::read_to_string(out).unwrap()
    };
    let png = tmp.path().join("bands.png");
    let from_csv = predict(&cal.join("draws.csv"), "a.csv", Some(&png));
    let from_zarr = predict(&cal.join("posterior.zarr"), "b.csv", None);
    assert_eq!(from_csv, from_zarr);
    assert!(fs::metadata(&png).unwrap().len() > 1000);
    // three variables by default, every output row (the initial state and 359 months)
    assert_eq!(from_csv.lines().count(), 1 + 3 * 360, "{}", &from_csv[..200]);
}

#[test]
fn bad_predict_input_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let draws = tmp.path().join("draws.csv");
    fs::write(&draws, DRAWS).unwrap();
    let d = s(&draws);
    assert_input_error(&threepg(&["predict", "--example", "--draws", d, "--variables", "biomass"]), &["biomass"]);
    assert_input_error(&threepg(&["predict", "--example", "--draws", d, "--quantiles", "50,2.5"]), &["--quantiles"]);
    assert_input_error(&threepg(&["predict", "--example", "--draws", d, "--quantiles", "150"]), &["150"]);
    let bad = tmp.path().join("bad.csv");
    fs::write(&bad, "chain,draw,alphaCy,lp\n0,0,0.05,-1\n").unwrap();
    assert_input_error(&threepg(&["predict", "--example", "--draws", s(&bad)]), &["bad.csv", "alphaCy"]);
    fs::write(&bad, "chain,draw,alphaCx,lp\n0,0,zero,-1\n").unwrap();
    assert_input_error(&threepg(&["predict", "--example", "--draws", s(&bad)]), &["bad.csv, row 2", "alphaCx", "zero"]);
    assert_input_error(&threepg(&["predict", "--example", "--draws", "missing.csv"]), &["missing.csv"]);
}
