//! `threepg run --sites`: every site's runs are bit for bit `threepg run` of a stand folder with
//! the site's values and climate written in, crossed with or zipped to parameter sets; bad
//! tables are input errors naming the file, row and column.

mod common;
use common::{assert_input_error, s, stderr, threepg};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The example stand as a folder (`threepg example`).
fn example(dir: &Path) -> PathBuf {
    let stand = dir.join("stand");
    let r = threepg(&["example", s(&stand)]);
    assert!(r.status.success(), "{}", stderr(&r));
    stand
}

/// `table`'s one CSV text with the columns `values` of every data row set.
fn with_values(text: &str, values: &[(&str, &str)]) -> String {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut out = header.join(",") + "\n";
    for line in lines {
        let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
        for (name, v) in values {
            let c = header.iter().position(|h| h == name).unwrap();
            fields[c] = v.to_string();
        }
        out += &(fields.join(",") + "\n");
    }
    out
}

/// A copy of the stand folder with site values, species values and a climate file of its own.
fn site_folder(
    stand: &Path,
    dir: &Path,
    site: &[(&str, &str)],
    species: &[(&str, &str)],
    climate: Option<&Path>,
) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    for f in std::fs::read_dir(stand).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dir.join(f.file_name().unwrap())).unwrap();
    }
    let edit = |name: &str, values: &[(&str, &str)]| {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        std::fs::write(dir.join(name), with_values(&text, values)).unwrap();
    };
    edit("site.csv", site);
    edit("species.csv", species);
    if let Some(c) = climate {
        std::fs::copy(c, dir.join("climate.csv")).unwrap();
    }
    dir.to_path_buf()
}

/// The example's climate 1.5 °C warmer and with 20 % less rain.
fn warmer(stand: &Path, path: &Path) {
    let text = std::fs::read_to_string(stand.join("climate.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut out = header.join(",") + "\n";
    for line in lines {
        let fields: Vec<String> = line
            .split(',')
            .zip(&header)
            .map(|(f, h)| match *h {
                "tmp_min" | "tmp_max" | "tmp_ave" => (f.parse::<f64>().unwrap() + 1.5).to_string(),
                "prcp" => (f.parse::<f64>().unwrap() * 0.8).to_string(),
                _ => f.to_string(),
            })
            .collect();
        out += &(fields.join(",") + "\n");
    }
    std::fs::write(path, out).unwrap();
}

/// The rows of a long table as (key columns, value text), keyed by every column but the value.
fn rows(text: &str) -> HashMap<Vec<String>, String> {
    text.lines()
        .skip(1)
        .map(|l| {
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            let v = f.pop().unwrap();
            (f, v)
        })
        .collect()
}

fn ok(args: &[&str]) -> String {
    let r = threepg(args);
    assert!(r.status.success(), "{args:?}: {}", stderr(&r));
    assert!(!stderr(&r).contains("panicked"));
    String::from_utf8(r.stdout).unwrap()
}

const VARS: &str = "biom_stem,dbh,asw";
const AT: &str = "2010-06,last";

#[test]
fn each_sites_runs_are_the_runs_of_its_own_stand_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example(tmp.path());
    warmer(&stand, &tmp.path().join("warm.csv"));
    // three sites: the second with its own climate file, the third on another soil class (a
    // separate group of lanes): (site, latitude, asw_max, soil_class, fertility, stems_n, climate)
    let table = [
        ("north", "55.1", "180", "3", "0.45", "1500", ""),
        ("warm", "48.2", "160", "3", "0.6", "1200", "warm.csv"),
        ("sand", "51.76", "120", "1", "0.3", "1800", ""),
    ];
    let sites = tmp.path().join("sites.csv");
    let mut text = String::from("site,latitude,asw_max,soil_class,fertility,stems_n,climate\n");
    for (site, lat, asw, soil, fert, stems, climate) in table {
        text += &format!("{site},{lat},{asw},{soil},{fert},{stems},{climate}\n");
    }
    std::fs::write(&sites, text).unwrap();
    let sets = tmp.path().join("sets.csv");
    std::fs::write(&sets, "run,alphaCx,pFS20\na,0.05,0.8\nb,0.06,0.9\nc,0.055,0.75\n").unwrap();
    // each site's own stand folder
    let folders: Vec<(&str, PathBuf)> = table
        .iter()
        .map(|&(site, lat, asw, soil, fert, stems, climate)| {
            let site_values = [("latitude", lat), ("asw_max", asw), ("soil_class", soil)];
            let own = (!climate.is_empty()).then(|| tmp.path().join(climate));
            (
                site,
                site_folder(
                    &stand,
                    &tmp.path().join(site),
                    &site_values,
                    &[("fertility", fert), ("stems_n", stems)],
                    own.as_deref(),
                ),
            )
        })
        .collect();
    let crossed =
        ok(&["run", s(&stand), "--sites", s(&sites), "--parameter-sets", s(&sets), "--variables", VARS, "--at", AT]);
    assert!(crossed.starts_with("site,run,species,variable,date,value\n"), "{crossed}");
    let crossed_rows = rows(&crossed);
    assert_eq!(crossed_rows.len(), 3 * 3 * 3 * 2);
    let zipped = rows(&ok(&[
        "run",
        s(&stand),
        "--sites",
        s(&sites),
        "--parameter-sets",
        s(&sets),
        "--pairing",
        "zip",
        "--variables",
        VARS,
        "--at",
        AT,
    ]));
    assert_eq!(zipped.len(), 3 * 3 * 2);
    let alone = ok(&["run", s(&stand), "--sites", s(&sites), "--variables", VARS, "--at", AT]);
    assert!(alone.starts_with("site,species,variable,date,value\n"), "{alone}");
    let alone = rows(&alone);
    assert_eq!(alone.len(), 3 * 3 * 2);
    for (k, (site, folder)) in folders.iter().enumerate() {
        // with the parameter sets: the folder's own batch of the same sets
        let own = rows(&ok(&["run", s(folder), "--parameter-sets", s(&sets), "--variables", VARS, "--at", AT]));
        assert_eq!(own.len(), 3 * 3 * 2);
        for (key, v) in &own {
            let mut at_site = vec![site.to_string()];
            at_site.extend(key.iter().cloned());
            assert_eq!(crossed_rows.get(&at_site), Some(v), "{at_site:?}");
            if key[0] == ["a", "b", "c"][k] {
                assert_eq!(zipped.get(&at_site), Some(v), "zipped {at_site:?}");
            }
        }
        // without: the folder's single run
        let single = ok(&["run", s(folder), "--variables", VARS, "--every", "month"]);
        for (key, v) in &alone {
            if key[0] != *site {
                continue;
            }
            let found = single.lines().find(|l| {
                let f: Vec<&str> = l.split(',').collect();
                f[0] == key[3] && f[1] == key[1] && f[3] == key[2]
            });
            assert_eq!(found.map(|l| l.rsplit(',').next().unwrap()), Some(v.as_str()), "{key:?}");
        }
    }
    // the sites really differ: the warm and the sandy site from the northern one
    let last = |site: &str| {
        alone[&vec![site.to_string(), "Picea abies".into(), "biom_stem".into(), "2029-12-31".into()]].clone()
    };
    assert_ne!(last("warm"), last("north"));
    assert_ne!(last("sand"), last("north"));
    // the crossed run with more options
    let crossed_with = |more: &[&str]| -> Vec<String> {
        let mut args: Vec<String> = ["run", s(&stand), "--sites", s(&sites), "--parameter-sets", s(&sets)]
            .iter()
            .chain(&["--variables", VARS, "--at", AT])
            .map(|a| a.to_string())
            .collect();
        args.extend(more.iter().map(|a| a.to_string()));
        args
    };
    // the same bytes on one thread
    let one_thread = Command::new(common::BIN).args(crossed_with(&[])).env("RAYON_NUM_THREADS", "1").output().unwrap();
    assert_eq!(String::from_utf8(one_thread.stdout).unwrap(), crossed);
    // the generated kernel (compiled for this CPU: the GPU's path) gives the same table, one
    // kernel per soil class
    let args = crossed_with(&["--device", "cpu-kernel"]);
    assert_eq!(ok(&args.iter().map(String::as_str).collect::<Vec<_>>()), crossed);
    // and Parquet the same values
    let pq = tmp.path().join("runs.parquet");
    let args = crossed_with(&["-o", s(&pq)]);
    ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let reader = SerializedFileReader::new(std::fs::File::open(&pq).unwrap()).unwrap();
    let mut n = 0;
    for row in reader.get_row_iter(None).unwrap() {
        let fields: Vec<String> =
            row.unwrap().get_column_iter().map(|(_, f)| f.to_string().trim_matches('"').to_string()).collect();
        let v: f64 = fields[5].parse().unwrap();
        let want: f64 = crossed_rows[&fields[..5].to_vec()].parse().unwrap();
        assert_eq!(v.to_bits(), want.to_bits(), "{fields:?}");
        n += 1;
    }
    assert_eq!(n, crossed_rows.len());
}

/// The example's average year (12 rows) written out as the months 2000-01 to 2029-12 with
/// `year` and `month` columns.
fn monthly(average: &Path, path: &Path) {
    let text = std::fs::read_to_string(average).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().strip_prefix("month,").unwrap().to_string();
    let rows: Vec<String> = lines.map(|l| l.split_once(',').unwrap().1.to_string()).collect();
    let mut out = format!("year,month,{header}\n");
    for year in 2000..2030 {
        for (m, row) in rows.iter().enumerate() {
            out += &format!("{year},{},{row}\n", m + 1);
        }
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn a_long_climate_table_by_site_gives_each_site_its_climate() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example(tmp.path());
    let (cool, warm) = (tmp.path().join("cool.csv"), tmp.path().join("warm.csv"));
    monthly(&stand.join("climate.csv"), &cool);
    warmer(&stand, &tmp.path().join("warm12.csv"));
    monthly(&tmp.path().join("warm12.csv"), &warm);
    // the long table: each site its series
    let mut long = String::new();
    for (site, file) in [("cool", &cool), ("warm", &warm)] {
        let text = std::fs::read_to_string(file).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        if long.is_empty() {
            long = format!("site,{header}\n");
        }
        for l in lines {
            long += &format!("{site},{l}\n");
        }
    }
    let climate = tmp.path().join("climate_by_site.csv");
    std::fs::write(&climate, long).unwrap();
    let sites = tmp.path().join("sites.csv");
    std::fs::write(&sites, "site,fertility\ncool,0.5\nwarm,0.5\n").unwrap();
    let out = rows(&ok(&["run", s(&stand), "--sites", s(&sites), "--climate", s(&climate), "--variables", VARS]));
    assert_eq!(out.len(), 2 * 3);
    let mut last = Vec::new();
    for (site, file) in [("cool", &cool), ("warm", &warm)] {
        let folder = site_folder(&stand, &tmp.path().join(site), &[], &[], Some(file));
        let single = ok(&["run", s(&folder), "--variables", "biom_stem"]);
        let want = single.lines().last().unwrap().rsplit(',').next().unwrap().to_string();
        let key: Vec<String> = [site, "Picea abies", "biom_stem", "2029-12-31"].iter().map(|x| x.to_string()).collect();
        assert_eq!(out[&key], want, "{site}");
        last.push(want);
    }
    assert_ne!(last[0], last[1]);
}

#[test]
fn bad_tables_of_sites_are_input_errors_naming_the_place() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example(tmp.path());
    let sites = tmp.path().join("sites.csv");
    let sets = tmp.path().join("sets.csv");
    std::fs::write(&sets, "run,alphaCx\na,0.05\nb,0.06\nc,0.07\n").unwrap();
    let run = |table: &str, extra: &[&str]| {
        std::fs::write(&sites, table).unwrap();
        let mut args = vec!["run", s(&stand), "--sites", s(&sites), "--variables", "biom_stem"];
        args.extend_from_slice(extra);
        threepg(&args)
    };
    assert_input_error(&run("name,latitude\na,50\n", &[]), &["sites.csv", "`site`"]);
    assert_input_error(
        &run("site,latitude,fertility\na,50,0.5\nb,,0.5\n", &[]),
        &["sites.csv, row 3, column `latitude`", "no value"],
    );
    assert_input_error(&run("site,latitude,wetness\na,50,1\n", &[]), &["sites.csv, column 3", "`wetness`"]);
    assert_input_error(&run("site,x,latitude\na,1,50\n", &[]), &["`x`", "grid"]);
    assert_input_error(&run("site,latitude\na,50\na,51\n", &[]), &["site `a` is given twice", "rows 2 and 3"]);
    assert_input_error(&run("site,latitude\n", &[]), &["no sites"]);
    assert_input_error(&run("site,latitude\na,abc\n", &[]), &["row 2", "`latitude`", "abc"]);
    assert_input_error(
        &run("site,climate\na,missing.csv\n", &[]),
        &["sites.csv, row 2, column `climate`", "missing.csv", "not there"],
    );
    assert_input_error(&run("site,latitude\na,95\n", &[]), &["site `a`", "latitude"]);
    assert_input_error(
        &run("site,latitude\na,50\nb,51\n", &["--parameter-sets", s(&sets), "--pairing", "zip"]),
        &["--pairing zip", "2 sites", "3 parameter sets"],
    );
    assert_input_error(&run("site,latitude\na,50\n", &["--pairing", "zip"]), &["--pairing zip", "--parameter-sets"]);
    std::fs::write(&sets, "run,alphaCxx\na,0.05\n").unwrap();
    assert_input_error(&run("site,latitude\na,50\n", &["--parameter-sets", s(&sets)]), &["sets.csv", "alphaCxx"]);
    // the climate table by site: a site without rows, a site not in the table of sites
    let climate = tmp.path().join("by_site.csv");
    std::fs::write(&climate, "site,year,month,tmp_min,tmp_max,prcp,srad,frost_days\na,2000,1,-3,2,80,3,20\n").unwrap();
    assert_input_error(
        &run("site,latitude\na,50\nb,51\n", &["--climate", s(&climate)]),
        &["by_site.csv", "site `b` has no rows"],
    );
    assert_input_error(&run("site,latitude\nb,51\n", &["--climate", s(&climate)]), &["by_site.csv, row 2", "site `a`"]);
    std::fs::write(tmp.path().join("x.csv"), "month,tmp_min\n").unwrap();
    std::fs::write(&sites, "site,climate\na,x.csv\n").unwrap();
    assert_input_error(
        &threepg(&["run", s(&stand), "--sites", s(&sites), "--climate", s(&climate), "--variables", "biom_stem"]),
        &["climate one way"],
    );
    // options that need --sites, and outputs that need choosing
    assert_eq!(
        threepg(&["run", s(&stand), "--climate", s(&climate), "--variables", "biom_stem"]).status.code(),
        Some(2)
    );
    assert_eq!(threepg(&["run", s(&stand), "--pairing", "zip"]).status.code(), Some(2));
    std::fs::write(&sites, "site,latitude\na,50\n").unwrap();
    assert_input_error(&threepg(&["run", s(&stand), "--sites", s(&sites)]), &["--sites", "--variables"]);
    // a warning of one site's preparation names the site
    std::fs::write(&sites, "site,asw_max\na,200\nb,100\n").unwrap();
    let r = threepg(&["run", s(&stand), "--sites", s(&sites), "--variables", "biom_stem"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let e = stderr(&r);
    assert!(e.contains("warning: site `b`: ") && e.contains("asw_i") && !e.contains("site `a`"), "{e}");
    // nothing is written where a run fails
    let out = tmp.path().join("out.csv");
    std::fs::write(&sites, "site,latitude\na,50\nb,95\n").unwrap();
    assert_input_error(
        &threepg(&["run", s(&stand), "--sites", s(&sites), "--variables", "biom_stem", "-o", s(&out)]),
        &["site `b`"],
    );
    assert!(!out.exists());
}
