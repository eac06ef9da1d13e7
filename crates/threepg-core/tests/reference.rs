//! Every r3PG reference case of `../shared/reference`, run from the inputs r3PG's preparation
//! handed to its core (`resolved/`), compared with r3PG's output value by value:
//! `|ours − r3PG| ≤ 1e−10 · max(|ours|, |r3PG|) + 1e−12`, NaN where r3PG has NaN, missing where
//! r3PG's cell is empty, infinities equal. The same with `output_first_call.csv` where it exists.
//!
//! The location of the data is `THREEPG_SHARED` (default: `../shared` beside the project).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use threepg_core::*;

fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("THREEPG_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    if dir.join("reference").is_dir() {
        Some(dir)
    } else {
        eprintln!("\n*** SKIPPED: r3PG reference data not found at {} (set THREEPG_SHARED) ***\n", dir.display());
        None
    }
}

fn read(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let headers = r.headers().unwrap().clone();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            headers.iter().zip(rec.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect()
        })
        .collect()
}

fn num(s: &str) -> f64 {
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
        .map(|(i, r)| Species {
            name: names[i].clone(),
            planted: YearMonth::new(num(&r["year_p"]) as i32, num(&r["month_p"]) as u32),
            fertility: num(&r["fertility"]),
            stems_n: num(&r["stems_n"]),
            biom_stem: num(&r["biom_stem"]),
            biom_root: num(&r["biom_root"]),
            biom_foliage: num(&r["biom_foliage"]),
            parameters: Parameters::from_slice(&pars[i]),
            size_dist: SizeDist::from_slice(&sd[i]),
            thinning: thin
                .iter()
                .filter(|t| t["species"] == names[i] && !t["age"].is_empty())
                .map(|t| Thinning {
                    age: num(&t["age"]),
                    stems_n: num(&t["stems_n"]),
                    stem: num(&t["stem"]),
                    root: num(&t["root"]),
                    foliage: num(&t["foliage"]),
                })
                .collect(),
        })
        .collect();
    let clim = read(&res.join("climate.csv"));
    let col = |k: &str| clim.iter().map(|r| num(&r[k])).collect::<Vec<f64>>();
    Inputs {
        site: Site {
            latitude: num(&site["latitude"]),
            altitude: num(&site["altitude"]),
            soil_class: num(&site["soil_class"]) as i32,
            asw_i: num(&site["asw_i"]),
            asw_min: num(&site["asw_min"]),
            asw_max: num(&site["asw_max"]),
            from: YearMonth::new(num(&site["year_i"]) as i32, num(&site["month_i"]) as u32),
        },
        species,
        climate: Climate {
            tmp_min: col("tmp_min"),
            tmp_max: col("tmp_max"),
            tmp_ave: col("tmp_ave"),
            prcp: col("prcp"),
            srad: col("srad"),
            frost_days: col("frost_days"),
            vpd_day: col("vpd_day"),
            co2: col("co2"),
            d13catm: col("d13catm"),
        },
        settings,
    }
}

struct Worst {
    rel: f64,
    what: String,
}

/// Compares a run with an r3PG output table; returns the failures (at most a few) and the worst
/// relative difference.
fn compare(out: &FullOutput, names: &[String], table: &Path) -> (Vec<String>, Worst, usize) {
    let mut failures = Vec::new();
    let mut worst = Worst { rel: 0.0, what: "-".into() };
    let mut n = 0;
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
                    let scale = v.abs().max(e.abs());
                    let rel = if scale > 0.0 { (v - e).abs() / scale } else { 0.0 };
                    if rel > worst.rel {
                        worst = Worst { rel, what: place.clone() };
                    }
                    ((v - e).abs() > 1e-10 * scale + 1e-12).then(|| format!("{place}: r3PG {e:e}, ours {v:e} (rel {rel:.2e})"))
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
    (failures, worst, n)
}

#[test]
fn every_reference_case_matches_r3pg() {
    let Some(shared) = shared_dir() else { return };
    let mut cases: Vec<PathBuf> = std::fs::read_dir(shared.join("reference"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("case.json").exists())
        .collect();
    cases.sort();
    assert!(cases.len() >= 22, "expected the 22 reference cases, found {}", cases.len());
    let mut all_failures = Vec::new();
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
            run(&inputs, &RunOptions { first_call }, &mut out);
            let (failures, worst, n) = compare(&out, &names, &table);
            println!(
                "{name:<40} {file:<22} {n:>6} values  max rel diff {:.3e}  at {}{}",
                worst.rel,
                worst.what,
                if failures.is_empty() { "" } else { "  FAILED" }
            );
            all_failures.extend(failures.into_iter().map(|f| format!("{name}/{file}: {f}")));
        }
    }
    assert!(all_failures.is_empty(), "differences from r3PG:\n{}", all_failures.join("\n"));
}
