//! Every reference case of `shared/reference/`: preparing its `inputs/` must give, bit for bit,
//! what r3PG's preparation handed to the Fortran core (`resolved/`).

use threepg_testkit::shared;

use std::path::{Path, PathBuf};
use threepg_core::{Inputs, Settings, PARAMETERS, SIZE_DIST};
use threepg_io::{prepare, prepare_shared_climate, prepare_with_climate, read_csv, read_dir, Cell, Table};

/// A number cell of a resolved table (empty = NA = NaN).
fn number(cell: &Cell) -> f64 {
    match cell {
        Cell::Empty => f64::NAN,
        Cell::Number(x) => *x,
        Cell::Text(s) => panic!("`{s}` is not a number"),
    }
}

fn text(cell: &Cell) -> String {
    match cell {
        Cell::Text(s) => s.clone(),
        Cell::Number(x) => x.to_string(),
        Cell::Empty => String::new(),
    }
}

/// The cell of `column` in data row `row`.
fn get<'a>(table: &'a Table, row: usize, column: &str) -> &'a Cell {
    let c = table.column_index(column).unwrap_or_else(|| panic!("{}: no column {column}", table.source));
    &table.rows[row].cells[c]
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Compares one value, recording a difference.
fn check(diffs: &mut Vec<String>, what: String, ours: f64, resolved: f64) {
    if !same(ours, resolved) {
        diffs.push(format!("{what}: ours {ours:?}, r3PG {resolved:?}"));
    }
}

fn settings_of(case: &Path) -> Settings {
    let table = read_csv(&case.join("resolved/settings.csv")).unwrap();
    let mut settings = Settings::default();
    for row in 0..table.rows.len() {
        let name = text(get(&table, row, "setting"));
        settings.set(&name, number(get(&table, row, "value")) as i64).unwrap();
    }
    settings
}

/// Every difference between our prepared inputs and the case's resolved tables.
fn compare(case: &Path, inputs: &Inputs<f64>) -> Vec<String> {
    let resolved = |name: &str| read_csv(&case.join("resolved").join(name)).unwrap();
    let mut diffs = Vec::new();

    let site = resolved("site.csv");
    let s = &inputs.site;
    for (name, ours) in [
        ("latitude", s.latitude),
        ("altitude", s.altitude),
        ("soil_class", s.soil_class as f64),
        ("asw_i", s.asw_i),
        ("asw_min", s.asw_min),
        ("asw_max", s.asw_max),
        ("year_i", s.from.year as f64),
        ("month_i", s.from.month as f64),
    ] {
        check(&mut diffs, format!("site {name}"), ours, number(get(&site, 0, name)));
    }

    let species = resolved("species.csv");
    assert_eq!(species.rows.len(), inputs.species.len(), "number of species");
    for (i, sp) in inputs.species.iter().enumerate() {
        assert_eq!(text(get(&species, i, "species")), sp.name);
        for (name, ours) in [
            ("year_p", sp.planted.year as f64),
            ("month_p", sp.planted.month as f64),
            ("fertility", sp.fertility),
            ("stems_n", sp.stems_n),
            ("biom_stem", sp.biom_stem),
            ("biom_root", sp.biom_root),
            ("biom_foliage", sp.biom_foliage),
        ] {
            check(&mut diffs, format!("species {} {name}", sp.name), ours, number(get(&species, i, name)));
        }
    }

    let climate = resolved("climate.csv");
    let c = &inputs.climate;
    assert_eq!(climate.rows.len(), c.len(), "number of months");
    for k in 0..c.len() {
        assert_eq!(text(get(&climate, k, "date")), inputs.date(k).to_string());
        for (name, ours) in [
            ("tmp_min", &c.tmp_min),
            ("tmp_max", &c.tmp_max),
            ("tmp_ave", &c.tmp_ave),
            ("prcp", &c.prcp),
            ("srad", &c.srad),
            ("frost_days", &c.frost_days),
            ("vpd_day", &c.vpd_day),
            ("co2", &c.co2),
            ("d13catm", &c.d13catm),
        ] {
            check(&mut diffs, format!("climate month {} {name}", k + 1), ours[k], number(get(&climate, k, name)));
        }
    }

    for (file, catalogue, values) in [
        ("parameters.csv", PARAMETERS, inputs.species.iter().map(|s| s.parameters.to_vec()).collect::<Vec<_>>()),
        ("size_dist.csv", SIZE_DIST, inputs.species.iter().map(|s| s.size_dist.to_vec()).collect()),
    ] {
        let table = resolved(file);
        assert_eq!(table.rows.len(), catalogue.len(), "{file} rows");
        for (j, info) in catalogue.iter().enumerate() {
            assert_eq!(text(get(&table, j, "parameter")), info.name, "{file} row order");
            for (sp, v) in inputs.species.iter().zip(&values) {
                check(&mut diffs, format!("{file} {} {}", info.name, sp.name), v[j], number(get(&table, j, &sp.name)));
            }
        }
    }

    let thinning_file = case.join("resolved/thinning.csv");
    let mut events: Vec<Vec<[f64; 5]>> = vec![Vec::new(); inputs.species.len()];
    if thinning_file.is_file() {
        let table = read_csv(&thinning_file).unwrap();
        for row in 0..table.rows.len() {
            let age = number(get(&table, row, "age"));
            if age.is_nan() {
                continue; // padding of a species with fewer events
            }
            let name = text(get(&table, row, "species"));
            let s = inputs.species.iter().position(|s| s.name == name).unwrap();
            let values = ["age", "stems_n", "stem", "root", "foliage"].map(|c| number(get(&table, row, c)));
            events[s].push(values);
        }
    }
    for (sp, expected) in inputs.species.iter().zip(&events) {
        let ours: Vec<[f64; 5]> = sp.thinning.iter().map(|t| [t.age, t.stems_n, t.stem, t.root, t.foliage]).collect();
        if ours != *expected {
            diffs.push(format!("thinning of {}: ours {ours:?}, r3PG {expected:?}", sp.name));
        }
    }
    diffs
}

#[test]
fn every_reference_case_prepares_to_its_resolved_inputs() {
    let Some(shared) = shared::dir() else { return };
    let mut cases: Vec<PathBuf> = std::fs::read_dir(shared.join("reference"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("case.json").is_file())
        .collect();
    cases.sort();
    assert!(!cases.is_empty(), "no reference cases");
    let mut failed = Vec::new();
    for case in &cases {
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        let settings = settings_of(case);
        let prepared = read_dir(&case.join("inputs")).and_then(|tables| prepare(&tables, settings));
        match prepared {
            Err(e) => {
                eprintln!("{name}: FAILED to prepare: {e}");
                failed.push(name);
            }
            Ok(p) => {
                // the climate prepared once and shared gives the same inputs and warnings, with
                // the stand's own climate table left out
                let mut tables = read_dir(&case.join("inputs")).unwrap();
                let shared = prepare_shared_climate(&tables.site, &tables.climate, settings).unwrap();
                tables.climate.rows.clear();
                let again = prepare_with_climate(&tables, &shared, settings, Default::default()).unwrap();
                assert_eq!(format!("{:?}", again.inputs), format!("{:?}", p.inputs), "{name}");
                assert_eq!(again.warnings, p.warnings, "{name}");
                let diffs = compare(case, &p.inputs);
                let c = &p.inputs.climate;
                eprintln!(
                    "{name}: {} months, {} species, {} values compared, {} differences, {} warnings",
                    c.len(),
                    p.inputs.species.len(),
                    8 + 7 * p.inputs.species.len() + 9 * c.len() + 112 * p.inputs.species.len(),
                    diffs.len(),
                    p.warnings.len()
                );
                for w in &p.warnings {
                    eprintln!("    warning: {w}");
                }
                for d in diffs.iter().take(10) {
                    eprintln!("    {d}");
                }
                if !diffs.is_empty() {
                    failed.push(name);
                }
            }
        }
    }
    assert!(failed.is_empty(), "cases that differ: {failed:?}");
}

#[test]
fn missing_parameter_rows_take_r3pgs_defaults() {
    let Some(shared) = shared::dir() else { return };
    let case = shared.join("reference/vba_evergreen_pjs");
    let mut tables = read_dir(&case.join("inputs")).unwrap();
    tables.parameters = None;
    tables.size_dist = None;
    let inputs = prepare(&tables, Settings::default()).unwrap().inputs;
    let sp = &inputs.species[0];
    for (file, catalogue, values) in
        [("i_parameters.csv", PARAMETERS, sp.parameters.to_vec()), ("i_sizeDist.csv", SIZE_DIST, sp.size_dist.to_vec())]
    {
        let table = read_csv(&shared.join("data/r3pg_tables").join(file)).unwrap();
        assert_eq!(table.rows.len(), catalogue.len(), "{file}");
        for (j, info) in catalogue.iter().enumerate() {
            assert_eq!(text(get(&table, j, "parameter")), info.name, "{file} row {}", j + 2);
            let default = number(get(&table, j, "default"));
            assert!(same(values[j], default), "{file} {}: ours {}, r3PG {default}", info.name, values[j]);
        }
    }
}
