//! The `threepg` binary as a user runs it: every reference case from its r3PG input tables
//! (`inputs/`, through threepg's own input preparation) compared with r3PG's output (and the
//! first-call output with `--first-call`) to 1e-10 relative; bad input
//! gives exit code 2, a message naming the place, and no output file.

use std::collections::HashMap;
use threepg_testkit::shared;

use std::process::Command;
use threepg_testkit::shared::settings_arg;

fn threepg() -> Command {
    Command::new(env!("CARGO_BIN_EXE_threepg"))
}

#[test]
fn run_reproduces_r3pg_from_its_input_tables() {
    let Some(shared) = shared::dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for (case, file) in shared::cases(&shared)
        .into_iter()
        .flat_map(|c| [(c.clone(), "output.csv"), (c, "output_first_call.csv")])
        .filter(|(c, f)| c.join(f).exists())
    {
        let name = format!("{}/{file}", case.file_name().unwrap().to_string_lossy());
        let out = tmp.path().join("out.csv");
        let mut cmd = threepg();
        cmd.args(["run", case.join("inputs").to_str().unwrap(), "--settings", &settings_arg(&case), "--output"])
            .arg(&out);
        if file == "output_first_call.csv" {
            cmd.arg("--first-call");
        }
        let status = cmd.stderr(std::process::Stdio::null()).status().unwrap();
        assert!(status.success(), "{name}: threepg run failed");
        // ours: (YYYY-MM, species, variable) -> value
        let ours: HashMap<(String, String, String), String> = std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                ((f[0][..7].to_string(), f[1].to_string(), f[3].to_string()), f[4].to_string())
            })
            .collect();
        let reference = std::fs::read_to_string(case.join(file)).unwrap();
        let mut compared = 0;
        for line in reference.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let (date, species, var, value) = (f[1], f[2], f[5], f[6]);
            let key = (date.to_string(), species.to_string(), var.to_string());
            match (value.is_empty(), ours.get(&key)) {
                (true, None) => {}
                (true, Some(v)) => panic!("{name}: {key:?} masked in r3PG, ours {v}"),
                (false, None) => panic!("{name}: {key:?} missing from our output"),
                (false, Some(v)) => {
                    let (e, o): (f64, f64) =
                        (value.parse().unwrap(), if v == "Inf" { f64::INFINITY } else { v.parse().unwrap() });
                    let ok =
                        (e.is_nan() && o.is_nan()) || e == o || (e - o).abs() <= 1e-10 * e.abs().max(o.abs()) + 1e-12;
                    assert!(ok, "{name}: {key:?}: r3PG {e}, ours {o}");
                    compared += 1;
                }
            }
        }
        assert!(compared > 10_000, "{name}: only {compared} values compared");
        println!("{name:<50} {compared} values match r3PG");
    }
}

#[test]
fn bad_settings_and_bad_tables_exit_with_2_and_write_nothing() {
    let Some(shared) = shared::dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.csv");
    let inputs = shared.join("reference/vba_evergreen_pjs/inputs");
    let r = threepg()
        .args(["run", inputs.to_str().unwrap(), "--settings", "light_model=3", "--output"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("light_model"));
    assert!(!out.exists());
    let r = threepg().args(["run", inputs.to_str().unwrap(), "--settings", "lightmodel=1"]).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    // a site table with a bad number
    let broken = tmp.path().join("broken");
    std::fs::create_dir(&broken).unwrap();
    for f in ["species.csv", "climate.csv", "parameters.csv"] {
        std::fs::copy(inputs.join(f), broken.join(f)).unwrap();
    }
    std::fs::write(
        broken.join("site.csv"),
        "latitude,altitude,soil_class,asw_i,asw_min,asw_max,from,to\n47.5,100,3,100,0,abc,2001-01,2010-12\n",
    )
    .unwrap();
    let r = threepg().args(["run", broken.to_str().unwrap(), "--output"]).arg(&out).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&r.stderr);
    assert!(msg.contains("site.csv") && msg.contains("asw_max"), "{msg}");
    assert!(!out.exists());
    // a missing folder
    let r = threepg().args(["run", "/nonexistent/stand"]).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
}
