//! The command line under a newcomer's probes: odd output targets (special files, links,
//! modes, concurrent writers), closed pipes, signals, bad parameter-set tables, outputs that
//! must be checked before any work, and the messages and notes that tell a user what happened.
//! Everything here runs on the built-in example (no reference data needed).

mod common;
use common::{assert_input_error, s, stderr, stdout, threepg, BIN};

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The files of `dir` whose names start with `.` (threepg's temporaries).
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .collect()
}

/// The built-in example as tables in `dir`.
fn example_dir(dir: &Path) -> PathBuf {
    let stand = dir.join("stand");
    let o = threepg(&["example", s(&stand)]);
    assert!(o.status.success(), "{}", stderr(&o));
    stand
}

/// The example's output as r3PG's long table (the reference for the file targets below).
fn example_table() -> String {
    let o = threepg(&["run", "--example"]);
    assert!(o.status.success());
    stdout(&o)
}

#[test]
fn the_simulated_months_are_exactly_from_to_even_with_a_repeated_climate_row() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example_dir(tmp.path());
    // the example's mean year as a monthly series 2000-01..2029-12, then its last row again
    let mean = fs::read_to_string(stand.join("climate.csv")).unwrap();
    let mut lines = mean.lines();
    let header = lines.next().unwrap();
    let rows: Vec<&str> = lines.collect();
    let mut series = format!("year,{header}\n");
    for year in 2000..=2029 {
        for r in &rows {
            series += &format!("{year},{r}\n");
        }
    }
    let last = series.lines().last().unwrap().to_string();
    fs::write(stand.join("climate.csv"), &series).unwrap();
    let o = threepg(&["run", s(&stand), "--variables", "stems_n", "--months", "12"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).lines().last().unwrap().starts_with("2029-12-31"));
    fs::write(stand.join("climate.csv"), format!("{series}{last}\n")).unwrap();
    let out = tmp.path().join("out.csv");
    let o = threepg(&["run", s(&stand), "-o", s(&out)]);
    assert_input_error(&o, &["climate.csv", "month 2029-12 appears twice, in rows 361 and 362"]);
    assert!(!out.exists());
}

#[test]
fn special_files_links_and_modes_are_written_in_place() {
    let tmp = tempfile::tempdir().unwrap();
    let expected = example_table();
    // /dev/null stays the device
    let o = threepg(&["run", "--example", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!fs::symlink_metadata("/dev/null").unwrap().is_file());
    // a link: the file it points to gets the table, the link stays a link
    let target = tmp.path().join("target.csv");
    fs::write(&target, "old").unwrap();
    let link = tmp.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = threepg(&["run", "--example", "-o", s(&link)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert_eq!(fs::read_to_string(&target).unwrap(), expected);
    // a file's permissions are kept
    use std::os::unix::fs::PermissionsExt;
    let file = tmp.path().join("mode.csv");
    fs::write(&file, "old").unwrap();
    fs::set_permissions(&file, fs::Permissions::from_mode(0o640)).unwrap();
    let o = threepg(&["run", "--example", "-o", s(&file)]);
    assert!(o.status.success());
    assert_eq!(fs::metadata(&file).unwrap().permissions().mode() & 0o777, 0o640);
    assert_eq!(fs::read_to_string(&file).unwrap(), expected);
    // `-` is standard output
    let o = threepg(&["run", "--example", "-o", "-"]);
    assert_eq!(stdout(&o), expected);
    assert!(!Path::new("-").exists());
    assert!(temporaries(tmp.path()).is_empty());
}

#[test]
fn concurrent_writers_of_one_file_never_leave_a_mixed_file() {
    let tmp = tempfile::tempdir().unwrap();
    let expected = example_table();
    let out = tmp.path().join("out.csv");
    for _ in 0..3 {
        let children: Vec<_> = (0..4)
            .map(|_| {
                Command::new(BIN).args(["run", "--example", "-o", s(&out)]).stderr(Stdio::piped()).spawn().unwrap()
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", stderr(&o));
        }
        assert_eq!(fs::read_to_string(&out).unwrap(), expected);
    }
    assert!(temporaries(tmp.path()).is_empty());
}

/// Runs `command` in bash and returns its standard error.
fn bash(command: &str) -> String {
    let o = Command::new("bash").args(["-c", command]).output().unwrap();
    stderr(&o)
}

#[test]
fn a_closed_pipe_stops_quietly() {
    for sub in ["parameters", "variables"] {
        // the reader is gone before threepg writes: every write fails with EPIPE
        let e = bash(&format!("( sleep 0.3; '{BIN}' {sub}; echo status=$? >&2 ) | true"));
        assert_eq!(e, "status=141\n", "{sub}");
        let e = bash(&format!("set -o pipefail; '{BIN}' {sub} | head -1 > /dev/null"));
        assert!(e.is_empty(), "{sub}: {e}");
    }
    let e = bash(&format!("'{BIN}' run --example | head -1 > /dev/null"));
    assert!(e.is_empty(), "{e}");
}

#[test]
fn ctrl_c_and_sigterm_leave_no_temporary_behind() {
    for signal in ["-INT", "-TERM"] {
        let tmp = tempfile::tempdir().unwrap();
        let stand = example_dir(tmp.path());
        // a run long enough to be stopped while it writes (96,000 months)
        let site = fs::read_to_string(stand.join("site.csv")).unwrap().replace("2029-12", "9999-12");
        fs::write(stand.join("site.csv"), site).unwrap();
        let outdir = tmp.path().join("out");
        fs::create_dir(&outdir).unwrap();
        let out = outdir.join("out.csv");
        let mut child =
            Command::new(BIN).args(["run", s(&stand), "-o", s(&out)]).stderr(Stdio::null()).spawn().unwrap();
        let start = std::time::Instant::now();
        while temporaries(&outdir).is_empty() {
            assert!(start.elapsed().as_secs() < 30, "no temporary appeared");
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
        Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{signal}: {status:?}");
        assert!(temporaries(&outdir).is_empty(), "{signal}: {:?}", temporaries(&outdir));
        assert!(!out.exists());
    }
}

/// A parameter-set table with `text`, run on the example; the result.
fn sets(tmp: &Path, text: &str, extra: &[&str]) -> Output {
    let path = tmp.join("sets.csv");
    fs::write(&path, text).unwrap();
    let mut args = vec!["run", "--example", "--parameter-sets", s(&path), "--variables", "biom_stem"];
    args.extend_from_slice(extra);
    threepg(&args)
}

#[test]
fn bad_parameter_set_tables_are_errors_naming_row_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    assert_input_error(
        &sets(t, "run,alphaCx\n1,0.05\n1,0.06\n", &[]),
        &["sets.csv", "row 3", "run `1` is given twice, in rows 2 and 3"],
    );
    assert_input_error(
        &sets(t, "run,species,alphaCx\n1,Picea abies,0.05\n1,Picea abies,0.06\n", &[]),
        &["row 3", "species `Picea abies` is given twice"],
    );
    assert_input_error(
        &sets(t, "run,alphaCx,alphaCx\n1,0.05,0.06\n", &[]),
        &["column `alphaCx` appears twice (columns 2 and 3)"],
    );
    assert_input_error(
        &sets(t, "run,alphaCx\n1,Inf\n", &[]),
        &["row 2, column `alphaCx`", "`Inf` is not a finite number"],
    );
    assert_input_error(
        &sets(t, "run,alphaCx\n1,NaN\n", &[]),
        &["row 2, column `alphaCx`", "`NaN` is not a finite number"],
    );
    assert_input_error(&sets(t, "run,alphaCx\n1,1e400\n", &[]), &["`1e400` is not a finite number"]);
    assert_input_error(
        &sets(t, "run,alphaCx\n1,0.05\n2,1e308\n", &[]),
        &["row 3, column `alphaCx`", "`1e308` is implausibly large"],
    );
    assert_input_error(&sets(t, "", &[]), &["sets.csv", "empty"]);
    assert_input_error(&sets(t, "run,alphaCx\n", &[]), &["sets.csv", "no parameter set"]);
    assert_input_error(
        &sets(t, "run,alphaCX\n1,0.05\n", &[]),
        &["unknown parameter `alphaCX`", "did you mean `alphaCx`"],
    );
    // without a run column the rows are numbered (documented)
    let o = sets(t, "alphaCx\n0.05\n0.06\n", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ids: Vec<String> = stdout(&o).lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect();
    assert_eq!(ids, ["1", "2"]);
}

#[test]
fn parameter_sets_honour_or_reject_the_output_options() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let text = "run,alphaCx\na,0.05\nb,0.06\n";
    let csv = sets(t, text, &[]);
    assert!(csv.status.success());
    // Parquet by extension: a real Parquet file with the same rows
    let pq = t.join("runs.parquet");
    let o = sets(t, text, &["-o", s(&pq)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = parquet_rows(&pq);
    let expected: Vec<String> = stdout(&csv).lines().skip(1).map(str::to_string).collect();
    assert_eq!(rows, expected);
    assert_input_error(&sets(t, text, &["--format", "wide"]), &["--format wide"]);
    assert_input_error(&sets(t, text, &["--every", "year"]), &["--at"]);
    assert_input_error(&sets(t, text, &["--format", "wide", "-o", s(&t.join("w.parquet"))]), &["Parquet"]);
    assert_input_error(&sets(t, text, &["--format", "parquet"]), &["needs --output"]);
    // single runs: one format never goes under another's name
    let o = threepg(&["run", "--example", "--format", "wide", "-o", s(&t.join("x.parquet"))]);
    assert_input_error(&o, &["x.parquet"]);
    let o = threepg(&["run", "--example", "--format", "parquet", "-o", s(&t.join("x.csv"))]);
    assert_input_error(&o, &["x.csv"]);
    assert!(!t.join("x.parquet").exists() && !t.join("x.csv").exists());
}

/// The rows of a Parquet file as comma-joined text (numbers in threepg's format).
fn parquet_rows(path: &Path) -> Vec<String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let reader = SerializedFileReader::new(fs::File::open(path).unwrap()).unwrap();
    reader
        .get_row_iter(None)
        .unwrap()
        .map(|row| {
            let row = row.unwrap();
            row.get_column_iter()
                .map(|(_, f)| match f {
                    parquet::record::Field::Str(s) => s.clone(),
                    parquet::record::Field::Double(x) => {
                        let s = format!("{x:?}");
                        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
                    }
                    other => panic!("unexpected field {other:?}"),
                })
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

#[test]
fn long_parquet_tables_are_written_in_row_groups() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example_dir(tmp.path());
    // 2,400 months x about 100 variables: more rows than one row group holds
    let site = fs::read_to_string(stand.join("site.csv")).unwrap().replace("2029-12", "2199-12");
    fs::write(stand.join("site.csv"), site).unwrap();
    let (pq, csv) = (tmp.path().join("all.parquet"), tmp.path().join("all.csv"));
    for out in [&pq, &csv] {
        let o = threepg(&["run", s(&stand), "-o", s(out)]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let reader = SerializedFileReader::new(fs::File::open(&pq).unwrap()).unwrap();
    let meta = reader.metadata();
    let rows: i64 = meta.row_groups().iter().map(|g| g.num_rows()).sum();
    assert_eq!(rows as usize, fs::read_to_string(&csv).unwrap().lines().count() - 1);
    assert!(meta.num_row_groups() >= 2, "{} row groups", meta.num_row_groups());
}

#[test]
fn every_output_is_checked_before_work_and_committed_only_together() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let out = t.join("out.csv");
    // the plot's folder is missing: exit 2, the table is not written
    let o = threepg(&["run", "--example", "-o", s(&out), "--plot", s(&t.join("nodir/p.png"))]);
    assert_input_error(&o, &["nodir", "does not exist"]);
    assert!(!out.exists());
    // an unsupported picture format: exit 2, an existing table is left as it was
    fs::write(&out, "before").unwrap();
    let o = threepg(&["run", "--example", "-o", s(&out), "--plot", s(&t.join("p.jpg"))]);
    assert_input_error(&o, &["p.jpg", ".png or .svg"]);
    assert_eq!(fs::read_to_string(&out).unwrap(), "before");
    // missing folders are user errors (2) for every command that writes
    let missing = t.join("missing/out.csv");
    let m = s(&missing);
    let sets_file = t.join("sets.csv");
    fs::write(&sets_file, "alphaCx\n0.05\n").unwrap();
    for args in [
        vec!["run", "--example", "-o", m],
        vec!["run", "--example", "-o", s(&t.join("missing/out.parquet"))],
        vec!["plot", "--example", "-o", s(&t.join("missing/p.png"))],
        vec!["gradient", "--example", "--wrt", "alphaCx", "--objective", "variable:biom_stem@last", "-o", m],
        vec!["run", "--example", "--parameter-sets", s(&sets_file), "--variables", "dbh", "-o", m],
    ] {
        assert_input_error(&threepg(&args), &["does not exist"]);
    }
    // a file where a folder should be
    fs::write(t.join("file"), "").unwrap();
    assert_input_error(&threepg(&["run", "--example", "-o", s(&t.join("file/out.csv"))]), &["file/out.csv"]);
    assert_input_error(&threepg(&["run", "--example", "-o", s(t)]), &["is a folder"]);
    assert!(temporaries(t).is_empty());
}

#[test]
fn observation_tables_with_a_byte_order_mark_are_read() {
    let tmp = tempfile::tempdir().unwrap();
    let obs = tmp.path().join("obs.csv");
    fs::write(&obs, "\u{feff}date,dbh,height\n2005-01,25,20\n2010-01,28,22\n1990-01,20,15\n").unwrap();
    let png = tmp.path().join("p.png");
    let o = threepg(&["plot", "--example", "--observations", s(&obs), "--variables", "dbh", "-o", s(&png)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 observed values are outside the simulated period"), "{}", stderr(&o));
    let o = threepg(&["gradient", "--example", "--wrt", "alphaCx", "--observations", s(&obs), "--sigma", "dbh=1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("without a --sigma are left out of the likelihood: height"), "{}", stderr(&o));
    let o = threepg(&["run", "--example", "--observations", s(&obs), "-o", "/dev/null"]);
    assert!(stderr(&o).contains("only drawn with --plot"), "{}", stderr(&o));
}

#[test]
fn settings_given_twice_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example_dir(tmp.path());
    fs::write(stand.join("settings.csv"), "setting,value\nlight_model,1\nlight_model,2\n").unwrap();
    assert_input_error(&threepg(&["run", s(&stand)]), &["settings.csv", "light_model is given twice, in rows 2 and 3"]);
    let o = threepg(&["run", "--example", "--settings", "light_model=1,light_model=2"]);
    assert_input_error(&o, &["--settings", "light_model is given twice"]);
}

#[test]
fn thinnings_that_can_never_happen_as_written_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example_dir(tmp.path());
    // the example is 30 years old at the start and thinned at 40 and 50
    for (age, needle) in
        [("-5", "at or before the planting"), ("0", "at or before the planting"), ("10", "already passed at the start")]
    {
        fs::write(
            stand.join("thinning.csv"),
            format!("species,age,stems_n,stem,root,foliage\nPicea abies,{age},500,1,1,1\n"),
        )
        .unwrap();
        assert_input_error(&threepg(&["run", s(&stand)]), &["thinning.csv, row 2", needle]);
        // r3PG's replay (docs/r3pg-differences.md D15) stays available
        let o = threepg(&["run", s(&stand), "--replay-past-thinnings", "-o", "/dev/null"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    fs::write(
        stand.join("thinning.csv"),
        "species,age,stems_n,stem,root,foliage\nPicea abies,40,500,1,1,1\nPicea abies,40,400,1,1,1\n",
    )
    .unwrap();
    assert_input_error(&threepg(&["run", s(&stand)]), &["two thinnings at age 40, in rows 2 and 3"]);
}

#[test]
fn messages_quote_what_the_user_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let stand = example_dir(tmp.path());
    let site = fs::read_to_string(stand.join("site.csv")).unwrap();
    fs::write(stand.join("site.csv"), site.replacen("2000-01", "01.2000", 1)).unwrap();
    assert_input_error(&threepg(&["run", s(&stand)]), &["`01.2000` is not a year-month"]);
    fs::write(stand.join("site.csv"), &site).unwrap();
    // NaN is not "empty"
    let species = fs::read_to_string(stand.join("species.csv")).unwrap();
    let mut fields: Vec<String> = species.lines().nth(1).unwrap().split(',').map(str::to_string).collect();
    let header = species.lines().next().unwrap();
    fields[2] = "NaN".into();
    fs::write(stand.join("species.csv"), format!("{header}\n{}\n", fields.join(","))).unwrap();
    let o = threepg(&["run", s(&stand)]);
    assert_input_error(&o, &["fertility", "NaN is not a finite number"]);
    assert!(!stderr(&o).contains("is empty"), "{}", stderr(&o));
    // a huge value is written as the user wrote it, with the plausibility warning
    fields[2] = "0.5".into();
    fields[3] = "1e308".into();
    fs::write(stand.join("species.csv"), format!("{header}\n{}\n", fields.join(","))).unwrap();
    let o = threepg(&["run", s(&stand), "-o", "/dev/null"]);
    assert!(stderr(&o).contains("stems_n 1e308 trees/ha is greater than 1e6"), "{}", stderr(&o));
    fs::write(stand.join("species.csv"), &species).unwrap();
    let params = fs::read_to_string(stand.join("parameters.csv")).unwrap();
    let changed: String = params
        .lines()
        .map(|l| if l.starts_with("alphaCx,") { "alphaCx,1e308".to_string() } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(stand.join("parameters.csv"), changed + "\n").unwrap();
    let o = threepg(&["run", s(&stand), "-o", "/dev/null"]);
    assert!(stderr(&o).contains("alphaCx = 1e308 is implausibly large"), "{}", stderr(&o));
    fs::write(stand.join("parameters.csv"), &params).unwrap();
    // a tab-separated table gets the separator hint
    let tabbed = site.replace(',', "\t");
    fs::write(stand.join("site.csv"), tabbed).unwrap();
    assert_input_error(&threepg(&["run", s(&stand)]), &["separated by tabs"]);
    fs::write(stand.join("site.csv"), &site).unwrap();
    // an event number out of range names the species
    let o = threepg(&[
        "gradient",
        "--example",
        "--wrt",
        "thinning:Picea abies:9:stems_n",
        "--objective",
        "variable:dbh@last",
    ]);
    assert_input_error(&o, &["Picea abies has 2 thinning events"]);
    assert_input_error(&threepg(&["run", "--example", "--variables", ""]), &["--variables is empty"]);
}

#[test]
fn gradients_are_a_tidy_table_and_nan_objectives_have_nan_derivatives() {
    let o = threepg(&[
        "gradient",
        "--example",
        "--wrt",
        "alphaCx,site:asw_i,initial:biom_stem",
        "--objective",
        "variable:biom_stem@last",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0], ["input", "species", "value"]);
    assert_eq!(&rows[1][..2], ["objective", ""]);
    assert_eq!(&rows[2][..2], ["alphaCx", "Picea abies"]);
    assert_eq!(&rows[3][..2], ["site:asw_i", ""]);
    assert_eq!(&rows[4][..2], ["initial:biom_stem", "Picea abies"]);
    assert!(rows[1][2].parse::<f64>().unwrap() > 0.0 && rows[2][2].parse::<f64>().unwrap() > 0.0);
    let o = threepg(&["gradient", "--example", "--wrt", "alphaCx", "--objective", "variable:Dweibullscale@last"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "input,species,value\nobjective,,NaN\nalphaCx,Picea abies,NaN\n");
    assert!(stderr(&o).contains("correct_bias = 1"), "{}", stderr(&o));
}

/// `--correct`: a name that is not a correction, or an entry without one, is a usage error that
/// names the option and lists the valid names, before any output is made; with corrections
/// on, standard error and the Parquet metadata say which, and the values are not r3PG's.
#[test]
fn corrections_are_checked_and_reported() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.csv");
    let o = threepg(&["run", "--example", "--correct", "D1,D99", "-o", s(&out)]);
    assert_input_error(&o, &["--correct: `D99` is not a correction", "all, none, D1, D3, D4, D7, D8, D10"]);
    assert!(!out.exists());
    let wrt = ["--wrt", "alphaCx", "--objective", "variable:biom_stem@last"];
    let o = threepg(&[&["gradient", "--example", "--correct", "D14"][..], &wrt].concat());
    assert_input_error(&o, &["--correct: D14 has no correction"]);
    let factors = tmp.path().join("factors.csv");
    fs::write(&factors, "param_name,default,min,max\nalphaCx,0.05,0.03,0.07\n").unwrap();
    let o = threepg(&["sensitivity", "morris", "--example", "--factors", s(&factors), "--correct", "x"]);
    assert_input_error(&o, &["--correct: `x` is not a correction"]);

    let args = ["run", "--example", "--variables", "volume_change", "--every", "year"];
    let plain = threepg(&args);
    assert!(plain.status.success() && !stderr(&plain).contains("corrections"), "{}", stderr(&plain));
    let corrected = threepg(&[&args[..], &["--correct", "d8"]].concat());
    assert!(corrected.status.success(), "{}", stderr(&corrected));
    assert!(stderr(&corrected).contains("note: corrections of r3PG's behaviours on: D8"), "{}", stderr(&corrected));
    assert_eq!(stdout(&plain).lines().count(), stdout(&corrected).lines().count());
    assert_ne!(stdout(&plain), stdout(&corrected));

    let metadata = |args: &[&str]| {
        let pq = tmp.path().join("out.parquet");
        let o = threepg(&[args, &["-o", s(&pq)]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let reader = SerializedFileReader::new(fs::File::open(&pq).unwrap()).unwrap();
        let kv = reader.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default();
        kv.into_iter().find(|k| k.key == "threepg_corrections").and_then(|k| k.value)
    };
    assert_eq!(metadata(&args), None);
    assert_eq!(
        metadata(&[&args[..], &["--correct", "all"]].concat()).as_deref(),
        Some("D1,D3,D4,D7,D8,D10,D11,D12,D13,D15,D16")
    );
    let sets = tmp.path().join("sets.csv");
    fs::write(&sets, "run,alphaCx\na,0.3\nb,0.4\n").unwrap();
    let batch = ["run", "--example", "--parameter-sets", s(&sets), "--variables", "biom_stem", "--correct", "D7,D1"];
    assert_eq!(metadata(&batch).as_deref(), Some("D1,D7"));
}
