//! Inputs from an Excel workbook and outputs as Parquet give exactly what the CSV forms give;
//! the plot is a valid picture with something drawn in every panel; bad workbooks and tables
//! fail with exit code 2, a message naming the place, and no output file.

use threepg_testkit::shared;

use std::path::Path;
use std::process::{Command, Output};
use threepg_testkit::shared::settings_arg;

fn threepg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_threepg")).args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Writes the CSV tables of `dir` as the sheets of a workbook (numbers as numbers).
fn workbook_from_csv(dir: &Path, book: &Path, skip: &[&str]) {
    let mut wb = rust_xlsxwriter::Workbook::new();
    for (file, sheet) in [
        ("site.csv", "site"),
        ("species.csv", "species"),
        ("climate.csv", "climate"),
        ("thinning.csv", "thinning"),
        ("parameters.csv", "parameters"),
        ("size_dist.csv", "sizeDist"),
        ("settings.csv", "settings"),
    ] {
        let path = dir.join(file);
        if !path.exists() || skip.contains(&sheet) {
            continue;
        }
        let ws = wb.add_worksheet().set_name(sheet).unwrap();
        let mut rdr = csv::ReaderBuilder::new().has_headers(false).from_path(&path).unwrap();
        for (r, rec) in rdr.records().enumerate() {
            for (c, field) in rec.unwrap().iter().enumerate() {
                match field.parse::<f64>() {
                    Ok(x) if r > 0 => ws.write_number(r as u32, c as u16, x).map(|_| ()),
                    _ if field.is_empty() => Ok(()),
                    _ => ws.write_string(r as u32, c as u16, field).map(|_| ()),
                }
                .unwrap();
            }
        }
    }
    wb.save(book).unwrap();
}

#[test]
fn workbook_inputs_give_the_same_output_as_csv_folders() {
    let Some(shared) = shared::dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for name in ["vba_mixture_mix", "solling_vignette_s1", "evergreen_pjs_climate12"] {
        let case = shared.join("reference").join(name);
        let book = tmp.path().join(format!("{name}.xlsx"));
        workbook_from_csv(&case.join("inputs"), &book, &[]);
        let (a, b) = (tmp.path().join("a.csv"), tmp.path().join("b.csv"));
        let set = settings_arg(&case);
        assert!(threepg(&["run", s(&case.join("inputs")), "--settings", &set, "-o", s(&a)]).status.success());
        let r = threepg(&["run", s(&book), "--settings", &set, "-o", s(&b)]);
        assert!(r.status.success(), "{name}: {}", String::from_utf8_lossy(&r.stderr));
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "{name}: xlsx and csv outputs differ");
    }
}

#[test]
fn parquet_output_holds_the_long_table() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let tmp = tempfile::tempdir().unwrap();
    let (csv_path, pq) = (tmp.path().join("out.csv"), tmp.path().join("out.parquet"));
    assert!(threepg(&["run", "--example", "--groups", "stocks,stand", "-o", s(&csv_path)]).status.success());
    assert!(threepg(&["run", "--example", "--groups", "stocks,stand", "-o", s(&pq)]).status.success());
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let expected: Vec<Vec<String>> = text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect();
    let reader = SerializedFileReader::new(std::fs::File::open(&pq).unwrap()).unwrap();
    let mut n = 0;
    for (row, want) in reader.get_row_iter(None).unwrap().zip(&expected) {
        let row = row.unwrap();
        let fields: Vec<String> =
            row.get_column_iter().map(|(_, f)| f.to_string().trim_matches('"').to_string()).collect();
        assert_eq!(&fields[..4], &want[..4]);
        let v: f64 = fields[4].parse().unwrap();
        let w: f64 = want[4].parse().unwrap();
        assert!(v == w || (v.is_nan() && w.is_nan()), "{want:?}");
        n += 1;
    }
    assert_eq!(n, expected.len());
    assert!(n > 1000);
}

#[test]
fn example_plot_is_a_png_with_ink_in_every_panel() {
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("example.png");
    let r = threepg(&[
        "plot",
        "--example",
        "--variables",
        "biom_stem,dbh,height,stems_n",
        "--size",
        "1000x700",
        "-o",
        s(&png),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1000, 700));
    // 2 × 2 panels: each must have coloured (line) pixels, not just white and grey
    for (px, py) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let coloured = (px * 500..(px + 1) * 500)
            .flat_map(|x| (py * 350..(py + 1) * 350).map(move |y| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y).0;
                let (max, min) = (p.iter().max().unwrap(), p.iter().min().unwrap());
                max - min > 60 // saturated colour: a series line
            })
            .count();
        assert!(coloured > 200, "panel ({px}, {py}) has only {coloured} coloured pixels");
    }
    let svg = tmp.path().join("example.svg");
    assert!(threepg(&["run", "--example", "-o", s(&tmp.path().join("o.csv")), "--plot", s(&svg)]).status.success());
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

/// Runs a failing command and checks exit code 2, a message with every `words`, and no output.
fn fails(args: &[&str], out: &Path, words: &[&str]) {
    let r = threepg(args);
    let msg = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{args:?}: {msg}");
    for w in words {
        assert!(msg.contains(w), "{args:?}: message lacks `{w}`: {msg}");
    }
    assert!(!out.exists(), "{args:?} left {}", out.display());
}

#[test]
fn bad_inputs_exit_2_name_the_place_and_write_nothing() {
    let Some(shared) = shared::dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.csv");
    let o = s(&out);
    let inputs = shared.join("reference/vba_mixture_mix/inputs");
    // missing sheet
    let book = tmp.path().join("nosite.xlsx");
    workbook_from_csv(&inputs, &book, &["site"]);
    fails(&["run", s(&book), "-o", o], &out, &["nosite.xlsx", "site"]);
    // wrong column name in a CSV table
    let dir = tmp.path().join("badcol");
    std::fs::create_dir(&dir).unwrap();
    for f in ["site.csv", "climate.csv", "parameters.csv"] {
        std::fs::copy(inputs.join(f), dir.join(f)).unwrap();
    }
    std::fs::write(
        dir.join("species.csv"),
        "species,planted,fertility,stem_n,biom_stem,biom_root,biom_foliage\nFagus sylvatica,1958-01,0.5,800,90,10,1\n",
    )
    .unwrap();
    fails(&["run", s(&dir), "-o", o], &out, &["species.csv", "stem_n"]);
    // text in a number column
    std::fs::write(
        dir.join("species.csv"),
        "species,planted,fertility,stems_n,biom_stem,biom_root,biom_foliage\nFagus sylvatica,1958-01,0.5,eight hundred,90,10,1\n",
    )
    .unwrap();
    fails(&["run", s(&dir), "-o", o], &out, &["species.csv", "row 2", "stems_n"]);
    // unknown settings key, on the command line and in a settings table
    fails(&["run", s(&inputs), "--settings", "light=2", "-o", o], &out, &["light", "unknown setting"]);
    std::fs::copy(inputs.join("species.csv"), dir.join("species.csv")).unwrap();
    std::fs::write(dir.join("settings.csv"), "setting,value\nlightmodel,2\n").unwrap();
    fails(&["run", s(&dir), "-o", o], &out, &["settings.csv", "row 2", "lightmodel"]);
    // an unreadable file
    let junk = tmp.path().join("junk.xlsx");
    std::fs::write(&junk, b"not a workbook").unwrap();
    fails(&["run", s(&junk), "-o", o], &out, &["junk.xlsx"]);
    // unknown output variable and bad observation file
    fails(&["run", "--example", "--variables", "biomstem", "-o", o], &out, &["biomstem"]);
    let obs = tmp.path().join("obs.csv");
    std::fs::write(&obs, "date,biom_stem\n2001-01,abc\n").unwrap();
    let png = tmp.path().join("p.png");
    fails(&["plot", "--example", "--observations", s(&obs), "-o", s(&png)], &png, &["obs.csv", "row 2", "biom_stem"]);
}

#[test]
fn example_tables_rerun_to_the_built_in_example() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("spruce");
    assert!(threepg(&["example", s(&dir)]).status.success());
    let (a, b) = (tmp.path().join("a.csv"), tmp.path().join("b.csv"));
    assert!(threepg(&["run", s(&dir), "-o", s(&a)]).status.success());
    assert!(threepg(&["run", "--example", "-o", s(&b)]).status.success());
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // the tables are not overwritten
    let r = threepg(&["example", s(&dir)]);
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn gradient_command_matches_finite_differences_in_both_modes() {
    use threepg_core::{run, FullOutput, RunOptions, Var};
    let grad = |mode: &str| -> Vec<f64> {
        let r = threepg(&[
            "gradient",
            "--example",
            "--wrt",
            "alphaCx,pFS20,initial:biom_stem",
            "--objective",
            "variable:biom_stem@last",
            "--mode",
            mode,
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8(r.stdout)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect()
    };
    let (fwd, rev) = (grad("forward"), grad("reverse"));
    for (a, b) in fwd.iter().zip(&rev) {
        assert!((a - b).abs() <= 1e-10 * a.abs().max(b.abs()), "{fwd:?} vs {rev:?}");
    }
    let stem = |alpha: f64| {
        let mut inputs = threepg_core::example::inputs();
        inputs.species[0].parameters.alphaCx = alpha;
        let mut out = FullOutput::new();
        run(&inputs, &RunOptions::default(), &mut out);
        out.get(out.n_months() - 1, 0, Var::biom_stem).unwrap()
    };
    let a = threepg_core::example::parameters().alphaCx;
    let h = 1e-6 * a;
    assert_eq!(fwd[0], stem(a));
    let fd = (stem(a + h) - stem(a - h)) / (2.0 * h);
    assert!((fd - fwd[1]).abs() <= 1e-6 * fd.abs(), "finite difference {fd} vs {}", fwd[1]);
    // bad names are input errors
    let r = threepg(&["gradient", "--example", "--wrt", "alphaCxx", "--objective", "variable:biom_stem@last"]);
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn parameter_sets_give_one_row_per_run_species_and_variable() {
    use threepg_core::{run, FullOutput, RunOptions, Var};
    let tmp = tempfile::tempdir().unwrap();
    let sets = tmp.path().join("sets.csv");
    let mut text = String::from("run,alphaCx,nWS\n");
    for i in 0..11 {
        text += &format!("set{i},{},{}\n", 0.06 + 0.002 * i as f64, 2.3 + 0.01 * i as f64);
    }
    std::fs::write(&sets, text).unwrap();
    let out = tmp.path().join("out.csv");
    let r = threepg(&[
        "run",
        "--example",
        "--parameter-sets",
        s(&sets),
        "--variables",
        "biom_stem,dbh",
        "--at",
        "last,2010-06",
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let body = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = body.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 11 * 2 * 2);
    // run set7 is bitwise a direct run (`--math exact`, the default), and within 1e-12 of it
    // with `--math fast`
    let fast = tmp.path().join("fast.csv");
    let r = threepg(&[
        "run",
        "--example",
        "--parameter-sets",
        s(&sets),
        "--variables",
        "biom_stem,dbh",
        "--at",
        "last,2010-06",
        "--math",
        "fast",
        "-o",
        s(&fast),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let fast_body = std::fs::read_to_string(&fast).unwrap();
    let value_of = |body: &str| -> f64 {
        body.lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|r| r[0] == "set7" && r[2] == "biom_stem" && r[3] == "2029-12-31")
            .unwrap()[4]
            .parse()
            .unwrap()
    };
    let mut inputs = threepg_core::example::inputs();
    inputs.species[0].parameters.alphaCx = 0.06 + 0.002 * 7.0;
    inputs.species[0].parameters.nWS = 2.3 + 0.01 * 7.0;
    let mut full = FullOutput::new();
    run(&inputs, &RunOptions::default(), &mut full);
    let last = full.n_months() - 1;
    let want = full.get(last, 0, Var::biom_stem).unwrap();
    assert_eq!(value_of(&body).to_bits(), want.to_bits());
    let got = value_of(&fast_body);
    assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
    assert_eq!(fast_body.lines().count(), body.lines().count());
    // an output folder that does not exist is an input error before any run
    let missing = tmp.path().join("no-such-folder").join("runs.csv");
    fails(
        &["run", "--example", "--parameter-sets", s(&sets), "--variables", "biom_stem", "-o", s(&missing)],
        &missing,
        &["no-such-folder", "does not exist"],
    );
    // a bad parameter name is an input error naming the column
    std::fs::write(&sets, "run,alphaCxx\n1,0.05\n").unwrap();
    fails(
        &[
            "run",
            "--example",
            "--parameter-sets",
            s(&sets),
            "--variables",
            "biom_stem",
            "-o",
            s(&out.with_extension("x")),
        ],
        &out.with_extension("x"),
        &["alphaCxx"],
    );
}

#[test]
fn parameter_sets_on_the_generated_kernel_are_the_batch_engines_and_a_missing_gpu_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let sets = tmp.path().join("sets.csv");
    let mut text = String::from("run,alphaCx,pFS20\n");
    for i in 0..9 {
        text += &format!("set{i},{},{}\n", 0.05 + 0.002 * i as f64, 0.5 + 0.02 * i as f64);
    }
    std::fs::write(&sets, text).unwrap();
    let (cpu, kernel) = (tmp.path().join("cpu.csv"), tmp.path().join("kernel.csv"));
    let args = |out: &Path, device: &str| -> Vec<String> {
        [
            "run",
            "--example",
            "--parameter-sets",
            s(&sets),
            "--variables",
            "biom_stem,lai,stems_n",
            "--at",
            "last,2005-03",
        ]
        .iter()
        .map(|a| a.to_string())
        .chain(["--device".into(), device.into(), "-o".into(), s(out).into()])
        .collect()
    };
    for (out, device) in [(&cpu, "cpu"), (&kernel, "cpu-kernel")] {
        let a = args(out, device);
        let r = threepg(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(r.status.success(), "{device}: {}", String::from_utf8_lossy(&r.stderr));
    }
    let body = std::fs::read_to_string(&cpu).unwrap();
    assert_eq!(body.lines().count(), 1 + 9 * 3 * 2);
    assert_eq!(std::fs::read_to_string(&kernel).unwrap(), body, "the generated kernel's table is the batch engine's");
    // --precision single: float32 lanes on the CPU engine, a float kernel on cpu-kernel; the
    // same rows, every value within 1e-4 of double's and not all of them double's
    for device in ["cpu", "cpu-kernel"] {
        let single = tmp.path().join(format!("single-{device}.csv"));
        let mut a = args(&single, device);
        a.extend(["--precision".into(), "single".into()]);
        let r = threepg(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(r.status.success(), "{device}: {}", String::from_utf8_lossy(&r.stderr));
        let text = std::fs::read_to_string(&single).unwrap();
        assert_eq!(text.lines().count(), body.lines().count(), "{device}");
        let mut differ = 0;
        for (a, b) in text.lines().zip(body.lines()).skip(1) {
            let (ka, va) = a.rsplit_once(',').unwrap();
            let (kb, vb) = b.rsplit_once(',').unwrap();
            assert_eq!(ka, kb, "{device}");
            let (x, y): (f64, f64) = (va.parse().unwrap(), vb.parse().unwrap());
            assert!((x - y).abs() <= 1e-4 * y.abs(), "{device}: {a} against double's {b}");
            differ += usize::from(x != y);
        }
        assert!(differ > 0, "{device}: --precision single gave double's values");
    }
    // --math fast is the batch engine's
    let fast = tmp.path().join("fast.csv");
    let mut a = args(&fast, "cpu-kernel");
    a.extend(["--math".into(), "fast".into()]);
    fails(&a.iter().map(String::as_str).collect::<Vec<_>>(), &fast, &["--math fast", "--device"]);
    // without a GPU, --device cuda says so (exit code 1) and writes nothing
    if threepg_gpu::cuda::libraries().is_err() {
        let gpu = tmp.path().join("gpu.csv");
        let a = args(&gpu, "cuda");
        let r = threepg(&a.iter().map(String::as_str).collect::<Vec<_>>());
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{err}");
        assert!(err.contains("--device cuda: no CUDA GPU: no "), "{err}");
        assert!(!gpu.exists());
    }
}
