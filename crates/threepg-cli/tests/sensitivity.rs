//! `threepg sensitivity`: the model commands on the built-in example, the separate sample and
//! analyze steps on a function evaluated here, reproducibility, and bad input (exit 2 naming
//! the file, row and column).

mod common;
use common::{assert_input_error, s, stderr, threepg, BIN};

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), stderr(&o));
    o
}

const FACTORS: &str = "param_name,default,min,max
alphaCx,0.05,0.03,0.07
pFS20,0.15,0.1,0.3
cVPD,5,2,8
gammaN1,,,
";

/// `factor -> row` of a result table.
fn table(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

#[test]
fn morris_on_the_example_writes_its_table_and_figure_and_names_the_flat_factor() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.csv");
    fs::write(&f, FACTORS).unwrap();
    let (t, p) = (dir.path().join("morris.csv"), dir.path().join("morris.png"));
    let o = ok(threepg(&[
        "sensitivity",
        "morris",
        "--example",
        "--factors",
        s(&f),
        "--objective",
        "biom_stem@last",
        "--trajectories",
        "12",
        "--levels",
        "6",
        "--output",
        s(&t),
        "--plot",
        s(&p),
    ]));
    let (header, rows) = table(&t);
    assert_eq!(header, "factor,mu,mu_star,sigma,mu_star_conf");
    let names: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(names, ["alphaCx", "pFS20", "cVPD"]);
    // more light-use efficiency, more stem; cVPD is read by 3-PGmix's light model only
    assert!(num(&rows[0][1]) > 0.0 && num(&rows[0][2]) > 1.0, "{rows:?}");
    assert_eq!((num(&rows[2][2]), num(&rows[2][3])), (0.0, 0.0));
    let e = stderr(&o);
    assert!(e.contains("cVPD: not read by the model under the chosen settings (light_model=1"), "{e}");
    let img = image::open(&p).unwrap();
    assert_eq!((img.width(), img.height()), (700, 520));
}

#[test]
fn results_depend_on_the_seed_only_not_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.csv");
    fs::write(&f, FACTORS).unwrap();
    let run = |threads: &str, seed: &str, method: &str| {
        let o = Command::new(BIN)
            .env("RAYON_NUM_THREADS", threads)
            .args([
                "sensitivity",
                method,
                "--example",
                "--factors",
                s(&f),
                "--objective",
                "biom_stem@last",
                "--objective",
                "mean:dbh@2001-12..2029-12/12",
                "--n",
                "16",
                "--seed",
                seed,
                "--resamples",
                "50",
            ])
            .output()
            .unwrap();
        String::from_utf8(ok(o).stdout).unwrap()
    };
    for method in ["sobol", "dgsm"] {
        let one = run("1", "5", method);
        assert_eq!(one, run("2", "5", method), "{method}");
        assert_ne!(one, run("2", "6", method), "{method}: another seed, another design");
        let header = one.lines().next().unwrap();
        let expected = if method == "sobol" {
            "objective,factor,S1,S1_conf,ST,ST_conf"
        } else {
            "objective,factor,nu,nu_scaled,ST_upper"
        };
        assert_eq!(header, expected);
        assert_eq!(one.lines().filter(|l| l.starts_with("mean:dbh@")).count(), 3, "{one}");
    }
}

#[test]
fn sample_and_analyze_as_separate_steps() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.csv");
    fs::write(&f, "param_name,default,min,max\na,0.5,0,2\nb,1,1,3\n").unwrap();
    let design = dir.path().join("design.csv");
    ok(threepg(&[
        "sensitivity",
        "sample",
        "morris",
        "--factors",
        s(&f),
        "--trajectories",
        "8",
        "--levels",
        "4",
        "--output",
        s(&design),
    ]));
    let text = fs::read_to_string(&design).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("a,b"));
    // y = 3 a - b^2 evaluated "elsewhere"
    let mut values = String::from("y\n");
    let mut rows = 0;
    for l in lines {
        let v: Vec<f64> = l.split(',').map(num).collect();
        assert!([0.0, 2.0 / 3.0, 4.0 / 3.0, 2.0].contains(&v[0]), "a on the 4-level grid: {l}");
        values.push_str(&format!("{}\n", 3.0 * v[0] - v[1] * v[1]));
        rows += 1;
    }
    assert_eq!(rows, 8 * 3);
    let vfile = dir.path().join("values.csv");
    fs::write(&vfile, values).unwrap();
    let out = dir.path().join("morris.csv");
    ok(threepg(&[
        "sensitivity",
        "analyze",
        "morris",
        "--factors",
        s(&f),
        "--design",
        s(&design),
        "--values",
        s(&vfile),
        "--output",
        s(&out),
        "--plot",
        s(&dir.path().join("m.svg")),
    ]));
    let (header, rows) = table(&out);
    assert_eq!(header, "factor,mu,mu_star,sigma,mu_star_conf");
    // a is linear: every effect is 3 per unit, 6 per range of 2, so mu = mu* = 6 and sigma = 0
    assert!((num(&rows[0][1]) - 6.0).abs() < 1e-12 && (num(&rows[0][2]) - 6.0).abs() < 1e-12, "{rows:?}");
    assert!(num(&rows[0][3]).abs() < 1e-12);
    // b: -(b1 + b2) (b2 - b1) per unit, times the range 2: negative everywhere
    assert!(num(&rows[1][1]) < -4.0 && num(&rows[1][3]) > 0.0, "{rows:?}");
    assert!(fs::read_to_string(dir.path().join("m.svg")).unwrap().contains("<svg"));

    // the design's columns must be the factors
    fs::write(&f, "param_name,default,min,max\na,0.5,0,2\nc,1,1,3\n").unwrap();
    let o = threepg(&[
        "sensitivity",
        "analyze",
        "morris",
        "--factors",
        s(&f),
        "--design",
        s(&design),
        "--values",
        s(&vfile),
    ]);
    assert_input_error(&o, &["design.csv, row 1: column `b` is not a factor of --factors (a, c)"]);
    // the values must have one row per design row
    fs::write(&f, "param_name,default,min,max\na,0.5,0,2\nb,1,1,3\n").unwrap();
    fs::write(&vfile, "y\n1\n2\n").unwrap();
    let o = threepg(&[
        "sensitivity",
        "analyze",
        "morris",
        "--factors",
        s(&f),
        "--design",
        s(&design),
        "--values",
        s(&vfile),
    ]);
    assert_input_error(&o, &["values.csv: 2 rows of values for the 24 rows of the design"]);
    fs::write(&vfile, "y\n1\nx\n").unwrap();
    let o = threepg(&[
        "sensitivity",
        "analyze",
        "morris",
        "--factors",
        s(&f),
        "--design",
        s(&design),
        "--values",
        s(&vfile),
    ]);
    assert_input_error(&o, &["values.csv, row 3, column \"y\": `x` is not a number"]);
}

#[test]
fn a_sobol_size_that_is_not_a_power_of_two_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.csv");
    fs::write(&f, "param_name,default,min,max\na,0.5,0,2\nb,1,1,3\n").unwrap();
    let o = ok(threepg(&["sensitivity", "sample", "sobol", "--factors", s(&f), "--n", "12"]));
    assert!(stderr(&o).contains("warning: N = 12 is not a power of two"), "{}", stderr(&o));
    assert_eq!(String::from_utf8(o.stdout).unwrap().lines().count(), 1 + 12 * 4);
}

#[test]
fn non_finite_points_are_reported_and_strict_makes_them_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.csv");
    fs::write(&f, "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\nerr_dbh,1,0,2\n").unwrap();
    let obs = dir.path().join("obs.csv");
    fs::write(&obs, "date,dbh,height\n2010-12,25,20\n2020-12,30,24\n").unwrap();
    let args = [
        "sensitivity",
        "morris",
        "--example",
        "--factors",
        s(&f),
        "--observations",
        s(&obs),
        "--trajectories",
        "20",
        "--levels",
        "4",
    ];
    let o = ok(threepg(&args));
    let e = stderr(&o);
    assert!(e.contains("note: observed variables without a --sigma are left out of the likelihood: height"), "{e}");
    // trajectories through err_dbh = 0 (level 0 of 4) are dropped without being run
    assert!(e.contains(" of 60 points not run: their trajectories have an error sigma <= 0"), "{e}");
    assert!(e.contains("trajectories dropped (a non-finite value at one of their points)"), "{e}");
    let out = String::from_utf8(o.stdout).unwrap();
    assert_eq!(out.lines().count(), 3, "{out}");
    let o = threepg(&[&args[..], &["--strict"]].concat());
    assert_input_error(&o, &["--strict: loglik is not finite at", "of the 60 points of the design"]);
}

#[test]
fn bad_input_exits_with_2_and_names_the_file_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("ranges.csv");
    let model = |table: &str, extra: &[&str]| {
        fs::write(&f, table).unwrap();
        let base = ["sensitivity", "morris", "--example", "--factors", s(&f), "--objective", "biom_stem@last"];
        let trajectories: &[&str] = if extra.contains(&"--trajectories") { &[] } else { &["--trajectories", "4"] };
        threepg(&[&base[..], trajectories, extra].concat())
    };
    let o = model("param_name,default,min,max\nalphaCx,0.05,0.07,0.03\n", &[]);
    assert_input_error(&o, &["ranges.csv, row 2", "alphaCx"]);
    let o = model("param_name,default,min,max\nalphaCx,0.5,0.03,0.07\n", &[]);
    assert_input_error(&o, &["ranges.csv, row 2", "alphaCx", "0.5"]);
    let o = model("param_name,default,min,max\npFS20,0.15,0.1,0.3\nalphaCy,0.05,0.03,0.07\n", &[]);
    assert_input_error(&o, &["ranges.csv, row 3", "alphaCy", "alphaCx"]);
    let o = model("param_name,default,min,max\nalphaCx,0.05,0.03,x\n", &[]);
    assert_input_error(&o, &["ranges.csv, row 2, column \"max\": `x` is not a number"]);
    let o = model(FACTORS, &["--levels", "1"]);
    assert_input_error(&o, &["number of Morris levels must be at least 2, got 1"]);
    let o = model(FACTORS, &["--trajectories", "1"]);
    assert_input_error(&o, &["at least 2, got 1"]);
    let o = model(FACTORS, &["--objective", "biom_stam@last"]);
    assert_input_error(&o, &["--objective `biom_stam@last`: unknown output variable `biom_stam`"]);
    let o = model(FACTORS, &["--objective", "mean:dbh@2031-12..2032-12"]);
    assert_input_error(&o, &["--objective `mean:dbh@2031-12..2032-12`", "not a simulated month"]);
    let o = model(FACTORS, &["--objective", "loglik"]);
    assert_input_error(&o, &["a log-likelihood needs observations"]);
    let o = model(FACTORS, &["--plot", s(&dir.path().join("m.pdf"))]);
    assert_input_error(&o, &["m.pdf: plots are written as .png or .svg"]);
}
