//! `threepg calibrate` on the built-in example with observations simulated at known parameter
//! values: the optimisers recover them, the samplers' outputs are complete and reproducible, a
//! DEzs run resumed from its checkpoint equals an uninterrupted one, and bad input exits 2
//! naming the place, writing nothing.

mod common;
use common::{assert_input_error, s, stderr, stdout, threepg};

use std::fs;
use std::path::{Path, PathBuf};

/// The example stand, and year-end observations of stem biomass and dbh simulated with
/// alphaCx = 0.05 and pFS20 = 0.2 (set through a parameter-set table).
fn setup(dir: &Path) -> (PathBuf, PathBuf) {
    let stand = dir.join("stand");
    assert!(threepg(&["example", s(&stand)]).status.success());
    let obs = observe(dir, &stand, "observations.csv", 0.0);
    (stand, obs)
}

/// Year-end observations of `stand`'s stem biomass and dbh simulated with alphaCx = 0.05 and
/// pFS20 = 0.2, stem biomass off by +noise, −noise, +noise, … t/ha.
fn observe(dir: &Path, stand: &Path, name: &str, noise: f64) -> PathBuf {
    let sets = dir.join("truth.csv");
    fs::write(&sets, "alphaCx,pFS20\n0.05,0.2\n").unwrap();
    let out =
        threepg(&["run", s(stand), "--parameter-sets", s(&sets), "--variables", "biom_stem,dbh", "--at", &decembers()]);
    assert!(out.status.success(), "{}", stderr(&out));
    // run,species,variable,date,value (long) -> date,biom_stem,dbh
    let text = stdout(&out);
    let mut header = text.lines().next().unwrap().split(',').map(str::to_string).collect::<Vec<_>>();
    header.iter_mut().for_each(|h| *h = h.trim().to_string());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("{name} in {header:?}"));
    let (date, var, value) = (col("date"), col("variable"), col("value"));
    let mut rows: Vec<(String, String, String)> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let d = f[date][..7].to_string();
        match rows.iter_mut().find(|r| r.0 == d) {
            Some(r) => {
                if f[var] == "dbh" {
                    r.2 = f[value].into()
                } else {
                    r.1 = f[value].into()
                }
            }
            None if f[var] == "dbh" => rows.push((d, String::new(), f[value].into())),
            None => rows.push((d, f[value].into(), String::new())),
        }
    }
    let obs = dir.join(name);
    let body: String = rows
        .iter()
        .enumerate()
        .map(|(k, (d, b, h))| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let b = if noise == 0.0 { b.clone() } else { format!("{:?}", b.parse::<f64>().unwrap() + sign * noise) };
            format!("{d},{b},{h}\n")
        })
        .collect();
    fs::write(&obs, format!("date,biom_stem,dbh\n{body}")).unwrap();
    obs
}

fn decembers() -> String {
    (2000..2030).map(|y| format!("{y}-12")).collect::<Vec<_>>().join(",")
}

const PRIORS: &str = "param_name,default,min,max
alphaCx,0.06,0.03,0.08
pFS20,0.3,0.1,0.5
err_biom_stem,1,0.05,5
err_dbh,0.2,0.01,2
";

fn priors(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

/// `parameter -> estimate` of estimate.csv.
fn estimates(out: &Path) -> Vec<(String, f64)> {
    let text = fs::read_to_string(out.join("estimate.csv")).unwrap();
    assert!(text.starts_with("parameter,estimate,start,min,max,loglik_gradient\n"), "{text}");
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[1].parse().unwrap())
        })
        .collect()
}

#[test]
fn optimisers_recover_the_parameters_that_made_the_observations() {
    let tmp = tempfile::tempdir().unwrap();
    let (stand, obs) = setup(tmp.path());
    let pri = priors(tmp.path(), "priors.csv", PRIORS);
    for method in ["lbfgs", "adam"] {
        let out = tmp.path().join(method);
        let mut args = vec!["calibrate", s(&stand), "--observations", s(&obs), "--priors", s(&pri), "--method", method];
        args.extend(["--parameters", "alphaCx,pFS20", "--estimate", "mle", "-o", s(&out)]);
        if method == "adam" {
            args.extend(["--learning-rate", "0.02", "--iterations", "3000", "--starts", "3", "--seed", "4"]);
        }
        let o = threepg(&args);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        let est = estimates(&out);
        assert_eq!(est.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(), ["alphaCx", "pFS20"]);
        // L-BFGS converges; Adam's fixed-length steps end within a few of them
        let tolerance = if method == "lbfgs" { 1e-4 } else { 1e-3 };
        assert!((est[0].1 - 0.05).abs() < tolerance, "{method}: alphaCx {}", est[0].1);
        assert!((est[1].1 - 0.2).abs() < 20.0 * tolerance, "{method}: pFS20 {}", est[1].1);
        let starts = fs::read_to_string(out.join("starts.csv")).unwrap();
        assert_eq!(starts.lines().count(), if method == "adam" { 4 } else { 2 }, "{starts}");
        let said = stdout(&o);
        assert!(said.contains("RMSE") && said.contains("biom_stem"), "{said}");
    }
}

#[test]
fn several_stands_share_the_parameters_and_have_their_own_sigmas() {
    let tmp = tempfile::tempdir().unwrap();
    let north = tmp.path().join("north");
    assert!(threepg(&["example", s(&north)]).status.success());
    // a second stand: the same, on a better site
    let south = tmp.path().join("south");
    assert!(threepg(&["example", s(&south)]).status.success());
    let species = fs::read_to_string(south.join("species.csv")).unwrap();
    assert!(species.contains(",0.5,1500,"), "{species}");
    fs::write(south.join("species.csv"), species.replace(",0.5,1500,", ",0.8,1500,")).unwrap();
    let (obs_n, obs_s) = (observe(tmp.path(), &north, "north.csv", 0.5), observe(tmp.path(), &south, "south.csv", 3.0));
    let pri = priors(tmp.path(), "priors.csv", PRIORS);
    let calibrate = |sigmas: &str, out: &Path| {
        let stand = format!("{}={}", s(&south), s(&obs_s));
        let mut a = vec!["calibrate", s(&north), "--observations", s(&obs_n), "--stand", &stand, "--priors", s(&pri)];
        a.extend(["--parameters", "alphaCx,pFS20,err_biom_stem", "--sigmas", sigmas, "--method", "lbfgs"]);
        a.extend(["--estimate", "mle", "--starts", "3", "-o", s(out)]);
        let o = threepg(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        (estimates(out), stdout(&o))
    };
    let (est, said) = calibrate("per-stand", &tmp.path().join("per"));
    let names: Vec<&str> = est.iter().map(|e| e.0.as_str()).collect();
    assert_eq!(names, ["alphaCx", "pFS20", "err_biom_stem@north", "err_biom_stem@south"]);
    assert!((est[0].1 - 0.05).abs() < 2e-3, "alphaCx {}", est[0].1);
    // the maximum-likelihood sigma is the RMSE of each stand's residuals (about the noise)
    let rmse = |stand: &str| -> f64 {
        let line = said.lines().find(|l| l.trim_start().starts_with(&format!("{stand}: biom_stem:"))).unwrap();
        line.split("-> ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    assert!((est[2].1 - rmse("north")).abs() < 1e-3, "north sigma {} RMSE {}", est[2].1, rmse("north"));
    assert!((est[3].1 - rmse("south")).abs() < 1e-3, "south sigma {} RMSE {}", est[3].1, rmse("south"));
    assert!((est[2].1 - 0.5).abs() < 0.1 && (est[3].1 - 3.0).abs() < 0.6, "{est:?}");
    // shared: one sigma for both, between the two
    let (est, _) = calibrate("shared", &tmp.path().join("shared"));
    assert_eq!(est.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(), ["alphaCx", "pFS20", "err_biom_stem"]);
    assert!(est[2].1 > 1.0 && est[2].1 < 2.9, "shared sigma {}", est[2].1);
    // a --stand without its observations, and two stands of one label
    let out = tmp.path().join("bad");
    let call = |stand: &str| {
        threepg(&[
            "calibrate",
            s(&north),
            "--observations",
            s(&obs_n),
            "--stand",
            stand,
            "--priors",
            s(&pri),
            "--method",
            "lbfgs",
            "-o",
            s(&out),
        ])
    };
    assert_input_error(&call(s(&south)), &["--stand", "INPUT=OBSERVATIONS"]);
    assert_input_error(&call(&format!("{}={}", s(&north), s(&obs_n))), &["two stands are labelled `north`"]);
    assert!(!out.join("estimate.csv").exists());
}

#[test]
fn samplers_write_draws_summary_and_store_and_dezs_resumes_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let (stand, obs) = setup(tmp.path());
    let pri = priors(tmp.path(), "priors.csv", PRIORS);
    let base = |method: &str, out: &Path| {
        let mut a: Vec<String> =
            ["calibrate", s(&stand), "--observations", s(&obs), "--priors", s(&pri), "--method", method]
                .iter()
                .map(|x| x.to_string())
                .collect();
        a.extend(["--parameters", "alphaCx,pFS20,err_biom_stem", "--seed", "9", "-o", s(out)].map(String::from));
        a
    };
    let run = |args: Vec<String>| {
        let o = threepg(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    // NUTS: 2 short chains
    let nuts_out = tmp.path().join("nuts");
    let mut a = base("nuts", &nuts_out);
    // (with a correction, which the store's attributes record)
    a.extend(["--chains", "2", "--tune", "60", "--draws", "60", "--correct", "D13"].map(String::from));
    let o = run(a);
    let attrs = fs::read_to_string(nuts_out.join("posterior.zarr/posterior/.zattrs")).unwrap();
    assert!(attrs.contains("\"threepg_corrections\": \"D13\""), "{attrs}");
    let draws = fs::read_to_string(nuts_out.join("draws.csv")).unwrap();
    assert!(draws.starts_with("chain,draw,alphaCx,pFS20,err_biom_stem,lp,diverging,step_size,n_steps\n"), "{draws}");
    assert_eq!(draws.lines().count(), 1 + 120);
    let summary = fs::read_to_string(nuts_out.join("summary.csv")).unwrap();
    assert!(summary.starts_with(",mean,sd,hdi_3%,hdi_97%,mcse_mean,mcse_sd,ess_bulk,ess_tail,r_hat\n"), "{summary}");
    assert_eq!(summary.lines().count(), 4);
    assert!(nuts_out.join("posterior.zarr/posterior/alphaCx/.zarray").exists());
    assert!(stdout(&o).contains("R-hat"));
    // the posterior of alphaCx sits at the truth (the observations are exact, sigma small)
    let alpha: Vec<f64> = draws.lines().skip(1).map(|l| l.split(',').nth(2).unwrap().parse().unwrap()).collect();
    let mean = alpha.iter().sum::<f64>() / alpha.len() as f64;
    assert!((mean - 0.05).abs() < 2e-3, "posterior mean alphaCx {mean}");

    // DEzs: 200 generations at once, and 200 as 50 + resume, with a checkpoint
    let whole = tmp.path().join("whole");
    let mut a = base("dezs", &whole);
    a.extend(["--iterations", "200", "--burnin", "60"].map(String::from));
    run(a);
    let ckpt = tmp.path().join("dezs.ckpt");
    let split = tmp.path().join("split");
    let mut a = base("dezs", &split);
    a.extend(
        ["--iterations", "50", "--burnin", "60", "--checkpoint", s(&ckpt), "--checkpoint-every", "25"]
            .map(String::from),
    );
    let o = run(a);
    assert!(ckpt.exists());
    assert!(stderr(&o).contains("no draws yet"), "{}", stderr(&o));
    assert!(!split.join("draws.csv").exists());
    let mut a = base("dezs", &split);
    // without --burnin the resumed run takes the checkpoint's (60), not half of 200
    a.extend(["--iterations", "200", "--checkpoint", s(&ckpt)].map(String::from));
    let o = run(a);
    assert!(stderr(&o).contains("resuming"), "{}", stderr(&o));
    assert_eq!(fs::read(whole.join("draws.csv")).unwrap(), fs::read(split.join("draws.csv")).unwrap());
    // --thin 7: the draws of generations 63, 70, ..., 196 of the same run
    let thinned = tmp.path().join("thinned");
    let mut a = base("dezs", &thinned);
    a.extend(["--iterations", "200", "--burnin", "60", "--thin", "7"].map(String::from));
    run(a);
    let rows = |dir: &Path| -> Vec<(usize, String)> {
        let table = fs::read_to_string(dir.join("draws.csv")).unwrap();
        table
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[0].parse().unwrap(), f[2..6].join(","))
            })
            .collect()
    };
    let (all, kept) = (rows(&whole), rows(&thinned));
    assert_eq!(kept.len(), 3 * 20);
    for chain in 0..3 {
        let of =
            |r: &[(usize, String)]| r.iter().filter(|(c, _)| *c == chain).map(|(_, v)| v.clone()).collect::<Vec<_>>();
        let every: Vec<String> =
            of(&all).into_iter().enumerate().filter(|(d, _)| (61 + d) % 7 == 0).map(|x| x.1).collect();
        assert_eq!((of(&kept).len(), of(&all).len()), (20, 140), "chain {chain}");
        assert_eq!(of(&kept), every, "chain {chain}");
    }
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let (stand, obs) = setup(tmp.path());
    let pri = priors(tmp.path(), "priors.csv", PRIORS);
    let out = tmp.path().join("out");
    let call = |extra: &[&str], priors: &Path, obs: &Path| {
        let mut a = vec!["calibrate", s(&stand), "--observations", s(obs), "--priors", s(priors), "-o", s(&out)];
        a.extend_from_slice(extra);
        threepg(&a)
    };
    // a sigma range that reaches 0
    let zero = priors(tmp.path(), "zero.csv", "param_name,default,min,max\nalphaCx,0.06,0.03,0.08\nerr_dbh,0.2,0,2\n");
    assert_input_error(&call(&["--method", "lbfgs"], &zero, &obs), &["zero.csv, row 3", "err_dbh", "reaches 0"]);
    // an unknown parameter chosen
    assert_input_error(
        &call(&["--method", "lbfgs", "--parameters", "alphaC"], &pri, &obs),
        &["--parameters", "did you mean `alphaCx`"],
    );
    // an observation outside the simulated months, and an unknown variable
    let late = tmp.path().join("late.csv");
    fs::write(&late, "date,biom_stem\n2031-12,100\n").unwrap();
    assert_input_error(
        &call(&["--method", "lbfgs"], &pri, &late),
        &["late.csv", "2031-12", "outside the simulated months"],
    );
    let unknown = tmp.path().join("unknown.csv");
    fs::write(&unknown, "date,biomass\n2010-12,100\n").unwrap();
    assert_input_error(&call(&["--method", "lbfgs"], &pri, &unknown), &["unknown.csv", "biomass"]);
    // a start outside the prior
    let outside =
        priors(tmp.path(), "outside.csv", "param_name,default,min,max\nalphaCx,0.1,0.03,0.08\nerr_dbh,0.2,0.01,2\n");
    let o = call(&["--method", "lbfgs", "--start", "defaults", "--allow-outside-defaults"], &outside, &obs);
    assert_input_error(&o, &["--start defaults", "alphaCx"]);
    // counts of 0
    for option in ["--starts", "--memory", "--window", "--thin"] {
        assert_input_error(&call(&["--method", "lbfgs", option, "0"], &pri, &obs), &[option, "at least 1"]);
    }
    // a checkpoint for a method without one, and a checkpoint of another problem
    assert_input_error(&call(&["--method", "nuts", "--checkpoint", "x.ckpt"], &pri, &obs), &["--checkpoint"]);
    let ckpt = tmp.path().join("c.ckpt");
    let o = call(
        &["--method", "dezs", "--iterations", "20", "--checkpoint", s(&ckpt), "--parameters", "alphaCx,pFS20"],
        &pri,
        &obs,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    fs::remove_dir_all(&out).unwrap();
    let o = call(
        &["--method", "dezs", "--iterations", "40", "--checkpoint", s(&ckpt), "--parameters", "alphaCx"],
        &pri,
        &obs,
    );
    assert_input_error(&o, &["c.ckpt"]);
    // nothing was written by the failures
    assert!(!out.join("draws.csv").exists() && !out.join("estimate.csv").exists());
}
