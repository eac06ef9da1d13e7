//! Against Python SALib on the same designs: `salib_reference.py` builds SALib's Morris and
//! Saltelli designs with fixed seeds, evaluates them and analyses them; this test analyses the
//! same designs and outputs and asserts that the point estimates agree to 1e-12 (relative). The
//! other way round too: threepg's own designs (written here before the script runs) analysed by
//! SALib and by threepg.
//!
//! The interpreter is the one named by `THREEPG_PYTHON` (with SALib >= 1.6 installed). Without
//! it the test says so and passes, unless `THREEPG_REQUIRE_PYTHON=1`, when it fails.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use threepg_sensitivity::morris::MorrisOptions;
use threepg_sensitivity::sobol::SobolOptions;
use threepg_sensitivity::{morris, sobol, testfns, BootstrapOptions, Factor, Matrix, Problem};

const TOLERANCE: f64 = 1e-12;
const SOBOL_G_A: [f64; 8] = [0.0, 1.0, 4.5, 9.0, 99.0, 99.0, 99.0, 99.0];

/// What the comparison needs, for `threepg_testkit::python::interpreter`'s message.
const NEEDS: &str = "the comparison with Python SALib (a Python with SALib >= 1.6: python3 -m venv /tmp/venv && \
                     /tmp/venv/bin/pip install SALib)";

fn write_matrix(path: &Path, m: &Matrix) {
    let text: String =
        m.iter_rows().map(|r| r.iter().map(f64::to_string).collect::<Vec<_>>().join(",") + "\n").collect();
    std::fs::write(path, text).unwrap();
}

/// threepg's designs and outputs for SALib to analyse, listed in `threepg_cases.csv`.
fn write_threepg_designs(out: &Path) {
    std::fs::create_dir_all(out).unwrap();
    let mut list = String::from("case,method,second_order,levels\n");
    let mut add = |name: &str, method: &str, second_order: bool, levels: usize, x: &Matrix, y: &Matrix| {
        write_matrix(&out.join(format!("{name}_X.csv")), x);
        write_matrix(&out.join(format!("{name}_Y.csv")), y);
        list += &format!("{name},{method},{},{levels}\n", u8::from(second_order));
    };
    let ishigami = problem_for("ishigami");
    let two = |x: &[f64]| vec![testfns::ishigami(x, 7.0, 0.1), x[0] * x[1].powi(2) + (x[2] / 4.0).exp()];
    let x =
        morris::sample(&ishigami, &MorrisOptions { trajectories: 50, pool: Some(200), seed: 21, ..Default::default() })
            .unwrap();
    add("threepg_morris_ishigami", "morris", false, 20, &x, &x.evaluate(2, two).unwrap());
    let sobol_g = problem_for("sobol_g");
    let x = morris::sample(&sobol_g, &MorrisOptions { levels: 4, trajectories: 100, seed: 22, ..Default::default() })
        .unwrap();
    add(
        "threepg_morris_sobol_g",
        "morris",
        false,
        4,
        &x,
        &x.evaluate(1, |x| vec![testfns::sobol_g(x, &SOBOL_G_A)]).unwrap(),
    );
    let d =
        sobol::sample(&ishigami, &SobolOptions { n: 512, second_order: true, seed: 23, ..Default::default() }).unwrap();
    add("threepg_sobol_ishigami", "sobol", true, 0, &d.x, &d.x.evaluate(2, two).unwrap());
    let d =
        sobol::sample(&sobol_g, &SobolOptions { n: 256, second_order: false, seed: 24, ..Default::default() }).unwrap();
    add(
        "threepg_sobol_sobol_g",
        "sobol",
        false,
        0,
        &d.x,
        &d.x.evaluate(1, |x| vec![testfns::sobol_g(x, &SOBOL_G_A)]).unwrap(),
    );
    std::fs::write(out.join("threepg_cases.csv"), list).unwrap();
}

/// Runs the reference script into a fresh folder and returns it.
fn reference_data(python: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("threepg-salib-reference-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    write_threepg_designs(&out);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/salib_reference.py");
    let status = Command::new(python).arg(&script).arg(&out).status().expect("could not start THREEPG_PYTHON");
    assert!(status.success(), "{} {} failed: {status}", python, script.display());
    out
}

fn read_matrix(path: &Path) -> Matrix {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.is_empty())
        .map(|l| {
            l.split(',').map(|v| v.trim().parse().unwrap_or_else(|e| panic!("{}: {v}: {e}", path.display()))).collect()
        })
        .collect();
    Matrix::from_rows(&rows).unwrap()
}

/// The rows of a CSV file with a header, as strings.
fn read_table(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines().skip(1).filter(|l| !l.is_empty()).map(|l| l.split(',').map(str::to_owned).collect()).collect()
}

fn problem_for(case: &str) -> Problem {
    if case.contains("ishigami") {
        Problem::new((1..=3).map(|i| Factor::new(format!("x{i}"), -PI, PI)).collect()).unwrap()
    } else {
        Problem::new((1..=8).map(|i| Factor::new(format!("x{i}"), 0.0, 1.0)).collect()).unwrap()
    }
}

/// Compares and returns the largest relative difference.
fn check(what: &str, ours: f64, salib: f64) -> f64 {
    let scale = ours.abs().max(salib.abs());
    let rel = if scale == 0.0 { 0.0 } else { (ours - salib).abs() / scale };
    assert!(rel <= TOLERANCE, "{what}: threepg {ours:e}, SALib {salib:e}, relative difference {rel:e}");
    rel
}

#[test]
fn point_estimates_agree_with_salib() {
    let Some(python) = threepg_testkit::python::interpreter(NEEDS) else { return };
    let dir = reference_data(&python);
    let bootstrap = BootstrapOptions { num_resamples: 100, ..Default::default() };
    let mut compared = 0;
    let mut threepg_cases = 0;
    // Largest relative differences on SALib's designs and on threepg's.
    let mut worst = [0.0f64; 2];
    for case in read_table(&dir.join("cases.csv")) {
        let (name, method, second_order) = (&case[0], &case[1], case[2] == "1");
        let ours = usize::from(name.starts_with("threepg_"));
        threepg_cases += ours;
        let worst = &mut worst[ours];
        let problem = problem_for(name);
        let x = read_matrix(&dir.join(format!("{name}_X.csv")));
        let y = read_matrix(&dir.join(format!("{name}_Y.csv")));
        if method == "morris" {
            let result = morris::analyze(&problem, &x, &y, &bootstrap).unwrap();
            for row in read_table(&dir.join(format!("{name}_morris.csv"))) {
                let (o, j): (usize, usize) = (row[0].parse().unwrap(), row[1].parse().unwrap());
                let s = &result.objectives[o].stats;
                for (label, ours, col) in [("mu", s.mu[j], 2), ("mu_star", s.mu_star[j], 3), ("sigma", s.sigma[j], 4)] {
                    *worst = worst.max(check(
                        &format!("{name} objective {o} {label}[{j}]"),
                        ours,
                        row[col].parse().unwrap(),
                    ));
                    compared += 1;
                }
            }
        } else {
            let result = sobol::analyze(&problem, &x, &y, second_order, &bootstrap).unwrap();
            for row in read_table(&dir.join(format!("{name}_sobol.csv"))) {
                let (o, j): (usize, usize) = (row[0].parse().unwrap(), row[1].parse().unwrap());
                let s = &result.objectives[o];
                for (label, ours, col) in [("S1", s.s1[j], 2), ("ST", s.st[j], 3)] {
                    *worst = worst.max(check(
                        &format!("{name} objective {o} {label}[{j}]"),
                        ours,
                        row[col].parse().unwrap(),
                    ));
                    compared += 1;
                }
            }
            if second_order {
                for row in read_table(&dir.join(format!("{name}_s2.csv"))) {
                    let [o, i, j]: [usize; 3] = std::array::from_fn(|c| row[c].parse().unwrap());
                    let ours = result.objectives[o].s2.as_ref().unwrap().get(i, j);
                    *worst =
                        worst.max(check(&format!("{name} objective {o} S2[{i},{j}]"), ours, row[3].parse().unwrap()));
                    compared += 1;
                }
            }
        }
    }
    eprintln!(
        "compared {compared} point estimates with SALib; largest relative difference {:e} on SALib's designs, {:e} on threepg's",
        worst[0], worst[1]
    );
    assert_eq!(threepg_cases, 4, "SALib did not analyse threepg's designs");
    assert!(compared > 250, "only {compared} values compared");
    let _ = std::fs::remove_dir_all(&dir);
}
