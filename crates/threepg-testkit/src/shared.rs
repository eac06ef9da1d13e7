//! r3PG's reference data (outside the project, at `THREEPG_SHARED` or `../shared`): where it
//! is, and a case's resolved inputs (the inputs as r3PG's compiled core received them).

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use threepg_core::{Climate, Inputs, Parameters, Settings, Site, SizeDist, Species, Thinning, YearMonth};

/// The folder of r3PG's reference data: `THREEPG_SHARED`, or `../shared` beside the workspace.
/// `None` (with a `SKIPPED` line on standard error, visible without `--nocapture`) where it
/// has no `reference/` folder; a panic instead where `THREEPG_REQUIRE_SHARED` is set (CI).
pub fn dir() -> Option<PathBuf> {
    let dir = std::env::var_os("THREEPG_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    if dir.join("reference").is_dir() {
        Some(dir)
    } else {
        assert!(
            std::env::var_os("THREEPG_REQUIRE_SHARED").is_none(),
            "r3PG reference data not found at {} but THREEPG_REQUIRE_SHARED is set",
            dir.display()
        );
        // straight to the standard error handle, which the test harness does not capture (it
        // captures `eprintln!`): the skip shows in a plain `cargo test`
        let line =
            format!("*** SKIPPED: r3PG reference data not found at {} (set THREEPG_SHARED) ***\n", dir.display());
        let _ = std::io::stderr().write_all(line.as_bytes());
        None
    }
}

/// Every reference case where the data is ([`dir`]; at least 22), by folder name, with its
/// resolved inputs; none without the data.
pub fn named_cases() -> Vec<(String, Inputs<f64>)> {
    let Some(dir) = dir() else { return Vec::new() };
    let cases = cases(&dir);
    assert!(cases.len() >= 22, "{} reference cases", cases.len());
    cases.iter().map(|c| (c.file_name().unwrap().to_string_lossy().into(), resolved_inputs(c))).collect()
}

/// The built-in example, alone and with a cohort planted five years after the start (no
/// reference data needed), then every reference case where the data is ([`named_cases`]).
pub fn examples_and_cases() -> Vec<(String, Inputs<f64>)> {
    let mut stands = vec![
        ("example".to_string(), crate::fixtures::example()),
        ("example_late_cohort".to_string(), crate::fixtures::with_late_cohort(5)),
    ];
    stands.extend(named_cases());
    stands
}

/// The rows of a CSV file as maps from column name to cell text (panics with the path on error:
/// test data).
pub fn read(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let headers = r.headers().unwrap().clone();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            headers.iter().zip(rec.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect()
        })
        .collect()
}

/// A cell as a number: empty or `NA` is NaN.
pub fn num(s: &str) -> f64 {
    if s.is_empty() || s == "NA" {
        f64::NAN
    } else {
        s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
    }
}

fn table_by_species(path: &Path, names: &[String]) -> Vec<Vec<f64>> {
    let rows = read(path);
    names.iter().map(|n| rows.iter().map(|r| num(&r[n])).collect()).collect()
}

/// The inputs of a case as r3PG's core received them.
pub fn resolved_inputs(case: &Path) -> Inputs<f64> {
    let res = case.join("resolved");
    let site = &read(&res.join("site.csv"))[0];
    let mut settings = Settings::default();
    for row in read(&res.join("settings.csv")) {
        settings.set(&row["setting"], row["value"].parse().unwrap()).unwrap();
    }
    let species_rows = read(&res.join("species.csv"));
    let names: Vec<String> = species_rows.iter().map(|r| r["species"].clone()).collect();
    let pars = table_by_species(&res.join("parameters.csv"), &names);
    let sd = table_by_species(&res.join("size_dist.csv"), &names);
    let thin = if res.join("thinning.csv").exists() { read(&res.join("thinning.csv")) } else { vec![] };
    let species = species_rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Species::from_numbers(
                |name| num(&r[name]),
                names[i].clone(),
                YearMonth::new(num(&r["year_p"]) as i32, num(&r["month_p"]) as u32),
                Parameters::from_slice(&pars[i]),
                SizeDist::from_slice(&sd[i]),
                thin.iter()
                    .filter(|t| t["species"] == names[i] && !t["age"].is_empty())
                    .map(|t| Thinning::from_numbers(|field| num(&t[field])))
                    .collect(),
            )
        })
        .collect();
    let clim = read(&res.join("climate.csv"));
    let col = |k: &str| clim.iter().map(|r| num(&r[k])).collect::<Vec<f64>>();
    Inputs {
        site: Site::from_numbers(
            |name| num(&site[name]),
            num(&site["soil_class"]) as i32,
            YearMonth::new(num(&site["year_i"]) as i32, num(&site["month_i"]) as u32),
        ),
        species,
        climate: Climate::from_numbers(col).into(),
        settings,
    }
}

/// Every reference case folder, sorted by name.
pub fn cases(shared: &Path) -> Vec<PathBuf> {
    let mut cases: Vec<PathBuf> = std::fs::read_dir(shared.join("reference"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("case.json").exists())
        .collect();
    cases.sort();
    cases
}

/// The settings of a case as `name=value,...` (the form of `threepg run --settings`).
pub fn settings_arg(case: &Path) -> String {
    read(&case.join("resolved/settings.csv"))
        .iter()
        .map(|r| format!("{}={}", r["setting"], r["value"]))
        .collect::<Vec<_>>()
        .join(",")
}

/// The standard deviations of the vignette's error table (`data/solling/error_solling.csv`:
/// `param_name` = `err_<variable>`, `default` = σ), in its row order.
pub fn solling_sigmas(shared: &Path) -> Vec<(threepg_core::Var, f64)> {
    read(&shared.join("data/solling/error_solling.csv"))
        .iter()
        .map(|row| {
            let name = &row["param_name"];
            let var = name.strip_prefix("err_").and_then(threepg_core::Var::from_name);
            (var.unwrap_or_else(|| panic!("error_solling.csv: `{name}` is not err_<variable>")), num(&row["default"]))
        })
        .collect()
}

/// The 20 parameters the r3PG vignette calibrates for Solling (the top of its Morris ranking).
pub const VIGNETTE_20: [&str; 20] = [
    "nWS",
    "aWS",
    "nHB",
    "nHC",
    "Tmin",
    "fN0",
    "aH",
    "fNn",
    "rhoMax",
    "pRn",
    "rAge",
    "Tmax",
    "thinPower",
    "alphaCx",
    "Topt",
    "gammaN1",
    "rhoMin",
    "mS",
    "MaxAge",
    "pFS20",
];
