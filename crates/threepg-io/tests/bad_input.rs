//! Every input check, one small test each: a valid table set, changed in one place, must be
//! rejected with an error that names the table, the row (the header is row 1) and the column (or
//! the parameter and species). Checks marked "r3PG" are r3PG 0.1.7's; the others are ours, where
//! r3PG lets nonsense through silently.

use threepg_core::Settings;
use threepg_io::{prepare, read_dir, InputError, Prepared, Table, Tables};

const SITE: &str = "\
latitude,altitude,soil_class,asw_i,asw_min,asw_max,from,to
47.5,100,3,100,0,160,2001-01,2001-04
";

const SPECIES: &str = "\
species,planted,fertility,stems_n,biom_stem,biom_root,biom_foliage
Fagus,1958-01,0.5,800,90,10,1
Pinus,1958-01,0.5,800,90,15,3
";

const CLIMATE: &str = "\
year,month,tmp_min,tmp_max,prcp,srad,frost_days
2000,12,-2,3,80,4,25
2001,1,-1,4,100,8,20
2001,2,0,7,30,12,14
2001,3,3,11,190,15,10
2001,4,2,12,140,17,6
2001,5,7,18,90,20,0
";

const THINNING: &str = "\
species,age,stems_n,stem,root,foliage
Fagus,48,500,1,1,1
Pinus,50,400,1,1,1
Pinus,47,600,1,1,1
";

const PARAMETERS: &str = "\
parameter,Fagus,Pinus
aH,1.5,2
Tmin,5,4
";

const SIZE_DIST: &str = "\
parameter,Fagus,Pinus
Dscale0,0.1,0.2
";

/// [`CLIMATE`] with co2 and d13catm columns.
fn climate_with_co2() -> String {
    CLIMATE
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 0 { format!("{l},co2,d13catm\n") } else { format!("{l},360,-7\n") })
        .collect()
}

/// A table set as CSV text, with settings; valid unless changed.
struct Case {
    texts: [(&'static str, Option<String>); 6],
    settings: Settings,
}

impl Case {
    fn new() -> Self {
        Case {
            texts: [
                ("site.csv", Some(SITE.into())),
                ("species.csv", Some(SPECIES.into())),
                ("climate.csv", Some(CLIMATE.into())),
                ("thinning.csv", Some(THINNING.into())),
                ("parameters.csv", Some(PARAMETERS.into())),
                ("size_dist.csv", Some(SIZE_DIST.into())),
            ],
            settings: Settings::default(),
        }
    }

    fn text(&mut self, file: &str) -> &mut Option<String> {
        &mut self.texts.iter_mut().find(|(f, _)| *f == file).expect("a table file").1
    }

    /// Replaces `old` (which must occur) by `new` in table `file`.
    fn edit(mut self, file: &str, old: &str, new: &str) -> Self {
        let text = self.text(file).as_mut().expect("table present");
        assert!(text.contains(old), "{file} has no `{old}`");
        *text = text.replacen(old, new, 1);
        self
    }

    /// Replaces the whole table `file` (`None`: no table).
    fn table(mut self, file: &str, text: Option<&str>) -> Self {
        *self.text(file) = text.map(str::to_string);
        self
    }

    fn set(mut self, name: &str, value: i64) -> Self {
        self.settings.set(name, value).unwrap();
        self
    }

    fn tables(&self) -> Tables {
        let table = |i: usize| self.texts[i].1.as_ref().map(|t| Table::from_csv(self.texts[i].0, t).unwrap());
        Tables {
            site: table(0).unwrap(),
            species: table(1).unwrap(),
            climate: table(2).unwrap(),
            thinning: table(3),
            parameters: table(4),
            size_dist: table(5),
        }
    }

    fn prepare(&self) -> Result<Prepared, InputError> {
        prepare(&self.tables(), self.settings)
    }

    fn ok(&self) -> Prepared {
        self.prepare().unwrap_or_else(|e| panic!("expected valid input, got: {e}"))
    }

    /// Asserts that preparing fails at `table` / `row` / `column` (and `parameter`, if given),
    /// with a message containing each of `words`.
    fn fails(&self, table: &str, row: Option<usize>, column: Option<&str>, parameter: Option<&str>, words: &[&str]) {
        let e = match self.prepare() {
            Ok(_) => panic!("expected an error at {table} {row:?} {column:?}"),
            Err(e) => e,
        };
        let text = e.to_string();
        eprintln!("{text}");
        let l = e.location().unwrap_or_else(|| panic!("no location in: {text}"));
        assert_eq!(l.table, table, "table in: {text}");
        assert_eq!(l.row, row, "row in: {text}");
        assert_eq!(l.column.as_deref(), column, "column in: {text}");
        if parameter.is_some() {
            assert_eq!(l.parameter.as_deref(), parameter, "parameter in: {text}");
        }
        for w in words {
            assert!(text.contains(w), "`{w}` not in: {text}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Files and CSV

#[test]
fn missing_required_file() {
    let dir = std::env::temp_dir().join(format!("threepg-io-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("site.csv"), SITE).unwrap();
    std::fs::write(dir.join("climate.csv"), CLIMATE).unwrap();
    let e = read_dir(&dir).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(matches!(e, InputError::Read { .. }));
    assert!(e.to_string().contains("species.csv is missing"), "{e}");
}

#[test]
fn row_with_more_fields_than_the_header() {
    let e = Table::from_csv("species.csv", "species,planted\nFagus,1958-01,5\n").unwrap_err();
    assert_eq!(e.to_string(), "species.csv: row 2 has 3 fields, but the header has 2 columns");
}

#[test]
fn empty_file() {
    let e = Table::from_csv("site.csv", "").unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Site

#[test]
fn site_unknown_column() {
    Case::new().edit("site.csv", "latitude", "latitud").fails(
        "site.csv",
        None,
        Some("latitud"),
        None,
        &["unknown column", "did you mean `latitude`"],
    );
}

#[test]
fn site_missing_column() {
    let case = Case::new().table(
        "site.csv",
        Some("latitude,altitude,soil_class,asw_i,asw_max,from,to\n47,100,3,1,160,2001-01,2001-04\n"),
    );
    case.fails("site.csv", None, None, None, &["missing column asw_min"]);
}

#[test]
fn site_duplicate_column() {
    let case = Case::new().edit("site.csv", "to\n", "to,altitude\n").edit("site.csv", "2001-04\n", "2001-04,100\n");
    case.fails("site.csv", None, Some("altitude"), None, &["appears twice"]);
}

#[test]
fn site_not_exactly_one_row() {
    // r3PG
    Case::new().edit("site.csv", "2001-04\n", "2001-04\n47.5,100,3,100,0,160,2001-01,2001-04\n").fails(
        "site.csv",
        None,
        None,
        None,
        &["exactly one data row, not 2"],
    );
}

#[test]
fn site_na() {
    // r3PG (whose message names the climate table)
    Case::new().edit("site.csv", ",100,0,", ",NA,0,").fails("site.csv", Some(2), Some("asw_i"), None, &["empty (NA)"]);
}

#[test]
fn site_text_in_number_cell() {
    Case::new().edit("site.csv", "47.5", "47.5N").fails(
        "site.csv",
        Some(2),
        Some("latitude"),
        None,
        &["`47.5N` is not a number"],
    );
}

#[test]
fn site_polar_night() {
    // ours: transpiration divides by the day length, which is 0 in a polar night
    Case::new().edit("site.csv", "47.5", "80").fails("site.csv", Some(2), Some("latitude"), None, &["polar night"]);
}

#[test]
fn site_date_format() {
    // r3PG
    Case::new().edit("site.csv", "2001-01", "01/2001").fails("site.csv", Some(2), Some("from"), None, &["YYYY-MM"]);
}

#[test]
fn site_from_not_before_to() {
    // r3PG
    Case::new().edit("site.csv", "2001-04", "2001-01").fails(
        "site.csv",
        Some(2),
        Some("to"),
        None,
        &["must end after it starts"],
    );
}

#[test]
fn site_latitude_range() {
    // r3PG
    Case::new().edit("site.csv", "47.5", "95").fails("site.csv", Some(2), Some("latitude"), None, &["[-90, 90]"]);
}

#[test]
fn site_altitude_range() {
    // r3PG
    Case::new().edit("site.csv", ",100,3", ",4500,3").fails(
        "site.csv",
        Some(2),
        Some("altitude"),
        None,
        &["[0, 4000]"],
    );
}

#[test]
fn site_soil_class() {
    // r3PG
    Case::new().edit("site.csv", ",3,", ",2.5,").fails(
        "site.csv",
        Some(2),
        Some("soil_class"),
        None,
        &["2.5 is not one of -1"],
    );
}

#[test]
fn site_asw_negative() {
    // r3PG
    Case::new().edit("site.csv", ",100,0,", ",-1,0,").fails("site.csv", Some(2), Some("asw_i"), None, &[">= 0"]);
    Case::new().edit("site.csv", ",100,0,", ",100,-1,").fails("site.csv", Some(2), Some("asw_min"), None, &[">= 0"]);
}

#[test]
fn site_asw_max_zero() {
    Case::new().edit("site.csv", ",100,0,160,", ",0,0,0,").fails("site.csv", Some(2), Some("asw_max"), None, &["> 0"]);
}

#[test]
fn site_asw_min_above_max() {
    Case::new().edit("site.csv", ",100,0,160,", ",100,170,160,").fails(
        "site.csv",
        Some(2),
        Some("asw_min"),
        None,
        &["greater than asw_max"],
    );
}

#[test]
fn site_asw_i_outside_the_bounds_is_a_warning() {
    let p = Case::new().edit("site.csv", ",100,0,160,", ",999,0,160,").ok();
    assert_eq!(p.inputs.site.asw_i, 999.0, "kept as given; the model clamps it");
    assert!(p.warnings.iter().any(|w| w.contains("asw_i (999)") && w.contains("starts from 160")), "{:?}", p.warnings);
}

// ---------------------------------------------------------------------------------------------
// Species

#[test]
fn species_columns() {
    // r3PG
    Case::new().edit("species.csv", "biom_foliage", "biom_leaf").fails(
        "species.csv",
        None,
        Some("biom_leaf"),
        None,
        &["unknown column"],
    );
}

#[test]
fn species_no_rows() {
    Case::new()
        .table("species.csv", Some("species,planted,fertility,stems_n,biom_stem,biom_root,biom_foliage\n"))
        .fails("species.csv", None, None, None, &["no data row"]);
}

#[test]
fn species_na() {
    // r3PG
    Case::new().edit("species.csv", "Pinus,1958-01,0.5,800,90,15,3", "Pinus,1958-01,0.5,800,90,,3").fails(
        "species.csv",
        Some(3),
        Some("biom_root"),
        None,
        &["empty (NA)"],
    );
}

#[test]
fn species_duplicate_name() {
    Case::new().edit("species.csv", "Pinus,", "Fagus,").fails(
        "species.csv",
        Some(3),
        Some("species"),
        None,
        &["already named in row 2"],
    );
}

#[test]
fn species_planted_format() {
    Case::new().edit("species.csv", "Pinus,1958-01", "Pinus,1958").fails(
        "species.csv",
        Some(3),
        Some("planted"),
        None,
        &["`1958` is not a year-month"],
    );
}

#[test]
fn species_planted_after_the_end() {
    Case::new().edit("species.csv", "Pinus,1958-01", "Pinus,2001-05").fails(
        "species.csv",
        Some(3),
        Some("planted"),
        None,
        &["after the end of the simulation"],
    );
}

#[test]
fn species_fertility_range() {
    // r3PG
    Case::new().edit("species.csv", "Fagus,1958-01,0.5", "Fagus,1958-01,1.5").fails(
        "species.csv",
        Some(2),
        Some("fertility"),
        None,
        &["[0, 1]"],
    );
}

#[test]
fn species_stems_negative() {
    // r3PG
    Case::new().edit("species.csv", "0.5,800,90,10", "0.5,-800,90,10").fails(
        "species.csv",
        Some(2),
        Some("stems_n"),
        None,
        &[">= 0"],
    );
}

#[test]
fn species_stems_zero() {
    Case::new().edit("species.csv", "0.5,800,90,10", "0.5,0,90,10").fails(
        "species.csv",
        Some(2),
        Some("stems_n"),
        None,
        &["stems_n is 0"],
    );
}

#[test]
fn species_biomass_negative() {
    // r3PG
    Case::new().edit("species.csv", "800,90,15,3", "800,90,15,-3").fails(
        "species.csv",
        Some(3),
        Some("biom_foliage"),
        None,
        &[">= 0"],
    );
}

#[test]
fn species_huge_stem_biomass_is_a_warning() {
    // r3PG
    let p = Case::new().edit("species.csv", "800,90,10", "800,20000,10").ok();
    assert!(p.warnings.iter().any(|w| w.contains("biom_stem 20000")), "{:?}", p.warnings);
}

// ---------------------------------------------------------------------------------------------
// Settings

#[test]
fn d13c_needs_co2_and_d13catm() {
    // r3PG
    Case::new().set("calculate_d13c", 1).fails(
        "climate.csv",
        None,
        None,
        None,
        &["needs the columns co2 and d13catm, but co2 and d13catm are missing"],
    );
}

#[test]
fn correct_bias_needs_size_dist() {
    // r3PG
    Case::new().set("correct_bias", 1).table("size_dist.csv", None).fails(
        "settings",
        None,
        Some("correct_bias"),
        None,
        &["needs a size_dist table"],
    );
}

// ---------------------------------------------------------------------------------------------
// Climate

#[test]
fn climate_missing_required_column() {
    // r3PG
    Case::new().table("climate.csv", Some("year,month,tmp_min,tmp_max,prcp,srad\n2001,1,1,2,3,4\n")).fails(
        "climate.csv",
        None,
        None,
        None,
        &["missing column frost_days"],
    );
}

#[test]
fn climate_unknown_column() {
    Case::new().edit("climate.csv", "frost_days", "frost_day").fails(
        "climate.csv",
        None,
        Some("frost_day"),
        None,
        &["did you mean `frost_days`"],
    );
}

#[test]
fn climate_na() {
    // r3PG
    Case::new().edit("climate.csv", "2001,2,0,7,30,12,14", "2001,2,0,7,NA,12,14").fails(
        "climate.csv",
        Some(4),
        Some("prcp"),
        None,
        &["empty (NA)"],
    );
}

#[test]
fn climate_text() {
    Case::new().edit("climate.csv", "2001,2,0,7,30,12,14", "2001,2,0,7,30,twelve,14").fails(
        "climate.csv",
        Some(4),
        Some("srad"),
        None,
        &["`twelve` is not a number"],
    );
}

#[test]
fn climate_series_without_year_and_month() {
    // r3PG
    Case::new().table("climate.csv", Some("tmp_min,tmp_max,prcp,srad,frost_days\n1,2,3,4,0\n1,2,3,4,0\n")).fails(
        "climate.csv",
        None,
        None,
        None,
        &["needs year and month columns"],
    );
}

#[test]
fn climate_period_not_covered() {
    // r3PG
    Case::new().edit("site.csv", "2001-04", "2001-06").fails(
        "climate.csv",
        None,
        None,
        None,
        &["covers 2000-12 to 2001-05, but the simulation runs from 2001-01 to 2001-06"],
    );
}

#[test]
fn climate_duplicate_month() {
    Case::new().edit("climate.csv", "2001,3,", "2001,2,").fails(
        "climate.csv",
        Some(5),
        Some("month"),
        None,
        &["2001-02 appears twice, in rows 4 and 5"],
    );
}

#[test]
fn climate_month_repeated_after_the_period() {
    // the last row again, or a month of the period after its end: not an extra simulated month
    Case::new().edit("climate.csv", "2001,5,7,18,90,20,0\n", "2001,5,7,18,90,20,0\n2001,5,7,18,90,20,0\n").fails(
        "climate.csv",
        Some(8),
        Some("month"),
        None,
        &["month 2001-05 appears twice, in rows 7 and 8"],
    );
    Case::new().edit("climate.csv", "2001,5,7,18,90,20,0\n", "2001,5,7,18,90,20,0\n2001,4,2,12,140,17,6\n").fails(
        "climate.csv",
        Some(8),
        Some("month"),
        None,
        &["month 2001-04 appears twice, in rows 6 and 8"],
    );
}

#[test]
fn climate_nan_is_not_called_empty() {
    Case::new().edit("climate.csv", "2001,2,0,7,30,12,14", "2001,2,0,7,NaN,12,14").fails(
        "climate.csv",
        Some(4),
        Some("prcp"),
        None,
        &["NaN is not a finite number"],
    );
}

#[test]
fn tab_separated_tables_get_a_hint() {
    let e = Table::from_csv("site.csv", "latitude\taltitude\n47\t100\n").unwrap_err();
    assert!(e.to_string().contains("separated by tabs"), "{e}");
}

#[test]
fn climate_gap() {
    Case::new().edit("climate.csv", "2001,2,0,7,30,12,14\n", "").fails(
        "climate.csv",
        Some(4),
        Some("month"),
        None,
        &["month 2001-02 is missing"],
    );
}

#[test]
fn climate_gap_at_the_end_or_everywhere() {
    Case::new().edit("climate.csv", "2001,4,2,12,140,17,6\n", "").edit("climate.csv", "2001,5,", "2002,5,").fails(
        "climate.csv",
        None,
        None,
        None,
        &["month 2001-04 is missing (the simulated months up to row 5 are there)"],
    );
    let text = "year,month,tmp_min,tmp_max,prcp,srad,frost_days\n2000,12,1,2,3,4,0\n2001,6,1,2,3,4,0\n";
    Case::new().table("climate.csv", Some(text)).fails("climate.csv", None, None, None, &["month 2001-01 is missing"]);
}

#[test]
fn climate_out_of_order() {
    let case = Case::new().edit("climate.csv", "2001,2,", "2001,X,").edit("climate.csv", "2001,3,", "2001,2,").edit(
        "climate.csv",
        "2001,X,",
        "2001,3,",
    );
    case.fails("climate.csv", Some(4), Some("month"), None, &["out of order: 2001-03 comes before 2001-02 (row 5)"]);
}

#[test]
fn climate_month_out_of_range() {
    Case::new().edit("climate.csv", "2001,2,", "2001,13,").fails(
        "climate.csv",
        Some(4),
        Some("month"),
        None,
        &["not a month"],
    );
}

#[test]
fn climate_mean_year_months_must_read_1_to_12() {
    let mut text = String::from("month,tmp_min,tmp_max,prcp,srad,frost_days\n");
    for m in [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 11] {
        text += &format!("{m},1,2,3,4,0\n");
    }
    Case::new().table("climate.csv", Some(&text)).fails("climate.csv", Some(12), Some("month"), None, &["mean year"]);
}

#[test]
fn climate_temperature_order() {
    // r3PG
    let with_ave = |ave: &str| {
        let rows: String =
            (1..=4).map(|m| format!("2001,{m},1,5,{},3,4,0\n", if m == 2 { ave } else { "3" })).collect();
        Case::new()
            .table("climate.csv", Some(&format!("year,month,tmp_min,tmp_max,tmp_ave,prcp,srad,frost_days\n{rows}")))
    };
    with_ave("6").fails("climate.csv", Some(3), Some("tmp_max"), None, &["2001-02: tmp_max 5 is below tmp_ave 6"]);
    with_ave("0").fails("climate.csv", Some(3), Some("tmp_ave"), None, &["2001-02: tmp_ave 0 is below tmp_min 1"]);
}

#[test]
fn climate_tmp_min_above_tmp_max() {
    // r3PG (through the derived tmp_ave)
    Case::new().edit("climate.csv", "2001,3,3,11,", "2001,3,12,11,").fails(
        "climate.csv",
        Some(5),
        Some("tmp_max"),
        None,
        &["tmp_min is above tmp_max"],
    );
}

#[test]
fn climate_negative_values() {
    // r3PG
    let row = |new: &str| Case::new().edit("climate.csv", "2001,2,0,7,30,12,14", new);
    row("2001,2,0,7,-30,12,14").fails("climate.csv", Some(4), Some("prcp"), None, &["prcp is -30 mm; it must be >= 0"]);
    row("2001,2,0,7,30,-12,14").fails("climate.csv", Some(4), Some("srad"), None, &["srad is -12"]);
    row("2001,2,0,7,30,12,-14").fails("climate.csv", Some(4), Some("frost_days"), None, &["frost_days is -14"]);
}

#[test]
fn climate_negative_vpd() {
    // r3PG
    let text = "year,month,tmp_min,tmp_max,prcp,srad,frost_days,vpd_day\n2001,1,1,5,3,4,0,1\n2001,2,1,5,3,4,0,-1\n2001,3,1,5,3,4,0,1\n2001,4,1,5,3,4,0,1\n";
    Case::new().table("climate.csv", Some(text)).fails(
        "climate.csv",
        Some(3),
        Some("vpd_day"),
        None,
        &["vpd_day is -1"],
    );
}

#[test]
fn climate_zero_radiation_under_mix_light() {
    let case = Case::new().edit("climate.csv", "2001,2,0,7,30,12,14", "2001,2,0,7,30,0,14").set("light_model", 2);
    case.fails("climate.csv", Some(4), Some("srad"), None, &["srad is 0", "0/0"]);
}

#[test]
fn climate_warnings() {
    // r3PG's implausible-value warnings, and the frost-day cap (r3PG's, silent there)
    let p = Case::new()
        .table("climate.csv", Some("year,month,tmp_min,tmp_max,prcp,srad,frost_days,vpd_day\n2001,1,-60,5,20000,400,35,50\n2001,2,1,5,3,4,30,1\n2001,3,1,5,3,4,0,1\n2001,4,1,5,3,4,0,1\n"))
        .ok();
    for w in ["tmp_min -60", "prcp 20000", "srad 400", "vpd_day 50", "frost_days 35 exceeds the days of 2001-01"] {
        assert!(p.warnings.iter().any(|x| x.contains(w)), "no `{w}` in {:?}", p.warnings);
    }
    assert!(p.warnings.iter().any(|x| x.contains("(2 months in all)")), "{:?}", p.warnings);
    assert_eq!(p.inputs.climate.frost_days[..2], [31.0, 28.0]);
}

// ---------------------------------------------------------------------------------------------
// Thinning

#[test]
fn thinning_columns() {
    // r3PG
    Case::new().edit("thinning.csv", "stems_n", "stems").fails(
        "thinning.csv",
        None,
        Some("stems"),
        None,
        &["unknown column"],
    );
}

#[test]
fn thinning_unknown_species() {
    Case::new().edit("thinning.csv", "Pinus,50", "Pinsu,50").fails(
        "thinning.csv",
        Some(3),
        Some("species"),
        None,
        &["`Pinsu` is not in the species table", "did you mean `Pinus`"],
    );
}

#[test]
fn thinning_na() {
    Case::new().edit("thinning.csv", "Pinus,50,400", "Pinus,,400").fails(
        "thinning.csv",
        Some(3),
        Some("age"),
        None,
        &["empty (NA)"],
    );
}

#[test]
fn thinning_ratio_range() {
    // r3PG (whose message says [0, 10])
    Case::new().edit("thinning.csv", "Fagus,48,500,1,1,1", "Fagus,48,500,1,6,1").fails(
        "thinning.csv",
        Some(2),
        Some("root"),
        None,
        &["within [0, 5]"],
    );
}

#[test]
fn thinning_negative_stems() {
    Case::new().edit("thinning.csv", "Fagus,48,500", "Fagus,48,-5").fails(
        "thinning.csv",
        Some(2),
        Some("stems_n"),
        None,
        &[">= 0"],
    );
}

// ---------------------------------------------------------------------------------------------
// Parameters and size distributions (one reader for both tables)

#[test]
fn parameters_first_column() {
    // r3PG
    Case::new().edit("parameters.csv", "parameter,", "param_name,").fails(
        "parameters.csv",
        None,
        Some("param_name"),
        None,
        &["must be named `parameter`"],
    );
}

#[test]
fn parameters_unknown_name() {
    // r3PG (which lists every name)
    Case::new().edit("parameters.csv", "aH,", "aHH,").fails(
        "parameters.csv",
        Some(2),
        Some("parameter"),
        None,
        &["unknown parameter `aHH`", "did you mean `aH`"],
    );
    Case::new().edit("size_dist.csv", "Dscale0,", "nonsense,").fails(
        "size_dist.csv",
        Some(2),
        Some("parameter"),
        None,
        &["the names in a size_dist table are Dscale0, DscaleB"],
    );
}

#[test]
fn parameters_duplicate_row() {
    Case::new().edit("parameters.csv", "Tmin,", "aH,").fails(
        "parameters.csv",
        Some(3),
        Some("parameter"),
        None,
        &["already given in row 2"],
    );
}

#[test]
fn parameters_species_column_not_in_species_table() {
    Case::new().edit("parameters.csv", ",Pinus\n", ",Pinus sylvestris\n").fails(
        "parameters.csv",
        None,
        Some("Pinus sylvestris"),
        None,
        &["not in the species table"],
    );
}

#[test]
fn parameters_duplicate_species_column() {
    let case = Case::new().table("parameters.csv", Some("parameter,Fagus,Fagus\naH,1,2\n"));
    case.fails("parameters.csv", None, Some("Fagus"), None, &["two columns"]);
}

#[test]
fn parameters_text_value() {
    Case::new().edit("parameters.csv", "Tmin,5,4", "Tmin,5,four").fails(
        "parameters.csv",
        Some(3),
        Some("Pinus"),
        Some("Tmin"),
        &["`four` is not a number"],
    );
}

#[test]
fn parameters_na_used_in_every_run() {
    Case::new().edit("parameters.csv", "Tmin,5,4", "Tmin,5,").fails(
        "parameters.csv",
        Some(3),
        Some("Pinus"),
        Some("Tmin"),
        &["NA, but the model uses Tmin in every run"],
    );
}

#[test]
fn parameters_na_swconst_only_under_soil_class_minus_1() {
    let case = Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nSWconst,,0.7\n");
    let p = case.ok();
    assert!(p.inputs.species[0].parameters.SWconst.is_nan(), "NA replaces the default");
    assert!(p.warnings.iter().any(|w| w.contains("SWconst is NA")), "{:?}", p.warnings);
    case.edit("site.csv", ",3,", ",-1,").fails(
        "parameters.csv",
        Some(4),
        Some("Fagus"),
        Some("SWconst"),
        &["because soil_class is -1"],
    );
}

#[test]
fn parameters_na_mix_light_parameters() {
    let case = Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\ncVPD,5,\n");
    case.ok();
    case.set("light_model", 2).fails(
        "parameters.csv",
        Some(4),
        Some("Pinus"),
        Some("cVPD"),
        &["because light_model is 2"],
    );
}

#[test]
fn parameters_na_d13c_parameters() {
    let case = Case::new()
        .edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nbFracRubi,,27\n")
        .table("climate.csv", Some(&climate_with_co2()));
    case.ok();
    case.set("calculate_d13c", 1).fails(
        "parameters.csv",
        Some(4),
        Some("Fagus"),
        Some("bFracRubi"),
        &["because calculate_d13c is 1"],
    );
}

#[test]
fn parameters_na_crown_width_under_d13c() {
    let case = Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\naK,,1\n");
    case.ok();
    case.table("climate.csv", Some(&climate_with_co2())).set("calculate_d13c", 1).fails(
        "parameters.csv",
        Some(4),
        Some("Fagus"),
        Some("aK"),
        &["canopy cover"],
    );
}

#[test]
fn size_dist_na_only_with_correct_bias() {
    let case = Case::new().edit("size_dist.csv", "Dscale0,0.1,0.2", "Dscale0,0.1,");
    case.ok();
    case.set("correct_bias", 1).fails(
        "size_dist.csv",
        Some(2),
        Some("Pinus"),
        Some("Dscale0"),
        &["because correct_bias is 1"],
    );
}

#[test]
fn parameters_leafgrow_leaffall_pair() {
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nleafgrow,4,0\n").fails(
        "parameters (r3PG default)",
        None,
        Some("Fagus"),
        Some("leaffall"),
        &["both be 0 (evergreen) or both be months 1 to 12"],
    );
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nleafgrow,4,0\nleaffall,13,0\n").fails(
        "parameters.csv",
        Some(5),
        Some("Fagus"),
        Some("leaffall"),
        &["leaffall is 13"],
    );
}

#[test]
fn parameters_crownshape_under_mix_light() {
    let case = Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\ncrownshape,3,5\n");
    case.ok();
    case.set("light_model", 2).fails(
        "parameters.csv",
        Some(4),
        Some("Pinus"),
        Some("crownshape"),
        &["crownshape is 5"],
    );
}

#[test]
fn parameters_cardinal_temperatures() {
    Case::new().edit("parameters.csv", "Tmin,5,4", "Tmin,5,16").fails(
        "parameters (r3PG default)",
        None,
        Some("Pinus"),
        Some("Topt"),
        &["Topt (16) must be above Tmin (16)"],
    );
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nTmax,40,15\n").fails(
        "parameters.csv",
        Some(4),
        Some("Pinus"),
        Some("Tmax"),
        &["Tmax (15) must be above Topt (16)"],
    );
}

#[test]
fn parameters_positive_allometry() {
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\npFS20,0,0.1\n").fails(
        "parameters.csv",
        Some(4),
        Some("Fagus"),
        Some("pFS20"),
        &["pFS20 is 0; it must be > 0"],
    );
}

#[test]
fn parameters_gamma_f0() {
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\ngammaF0,0.001,0\n").fails(
        "parameters.csv",
        Some(4),
        Some("Pinus"),
        Some("gammaF0"),
        &["gammaF0 is 0"],
    );
}

#[test]
fn parameters_co2_singularities() {
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nfCalpha700,2,1.4\n").fails(
        "parameters.csv",
        Some(4),
        Some("Fagus"),
        Some("fCalpha700"),
        &["must not be 2"],
    );
    Case::new().edit("parameters.csv", "Tmin,5,4\n", "Tmin,5,4\nfCg700,0.7,0.5\n").fails(
        "parameters.csv",
        Some(4),
        Some("Pinus"),
        Some("fCg700"),
        &["must not be 0.5"],
    );
}

// ---------------------------------------------------------------------------------------------
// What valid input gives

#[test]
fn valid_input_is_prepared_as_r3pg_does() {
    let p = Case::new().ok();
    let i = &p.inputs;
    assert_eq!(i.climate.len(), 4, "2001-01 to 2001-04 cut from the series");
    assert_eq!(i.climate.prcp, [100.0, 30.0, 190.0, 140.0]);
    assert_eq!(i.climate.tmp_ave[0], 1.5);
    assert_eq!(i.climate.frost_days[0], 20.0);
    assert_eq!((i.climate.co2[0], i.climate.d13catm[0]), (350.0, -7.1));
    assert_eq!(i.species[0].parameters.aH, 1.5);
    assert_eq!(i.species[1].parameters.Tmin, 4.0);
    assert_eq!(i.species[1].parameters.Topt, 16.0, "default");
    assert_eq!(i.species[1].size_dist.Dscale0, 0.2);
    let ages: Vec<f64> = i.species[1].thinning.iter().map(|t| t.age).collect();
    assert_eq!(ages, [47.0, 50.0], "sorted by age");
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
}

#[test]
fn twelve_row_table_is_a_mean_year() {
    // r3PG: repeated over the years from..to and cut to those months
    let mut text = String::from("year,month,tmp_min,tmp_max,prcp,srad,frost_days\n");
    for m in 1..=12 {
        text += &format!("1990,{m},1,2,{m},4,0\n");
    }
    let p = Case::new().edit("site.csv", "2001-01,2001-04", "2001-11,2003-02").table("climate.csv", Some(&text)).ok();
    let prcp = &p.inputs.climate.prcp;
    assert_eq!(prcp.len(), 16);
    assert_eq!(prcp[..4], [11.0, 12.0, 1.0, 2.0]);
    assert_eq!(prcp[15], 2.0);
    assert!(p.warnings.iter().any(|w| w.contains("year column is ignored")), "{:?}", p.warnings);
}

#[test]
fn species_without_a_parameter_column_get_the_defaults() {
    let p = Case::new().table("parameters.csv", Some("parameter,Fagus\naH,1.5\n")).ok();
    assert_eq!(p.inputs.species[1].parameters.aH, 0.0);
    assert!(p.warnings.iter().any(|w| w.contains("no column for species `Pinus`")), "{:?}", p.warnings);
}

// ---------------------------------------------------------------------------------------------
// Thinning ages (the stand is 43 years old at the start, 2001-01) and settings

#[test]
fn thinning_before_planting_or_already_passed() {
    for (age, words) in [
        ("-5", "at or before the planting"),
        ("0", "at or before the planting"),
        ("43", "already passed"),
        ("10", "already passed"),
    ] {
        Case::new().edit("thinning.csv", "Fagus,48,", &format!("Fagus,{age},")).fails(
            "thinning.csv",
            Some(2),
            Some("age"),
            None,
            &[words],
        );
        // r3PG's replay stays available
        let case = Case::new().edit("thinning.csv", "Fagus,48,", &format!("Fagus,{age},"));
        let options = threepg_io::PrepareOptions { replay_past_thinnings: true };
        let p = threepg_io::prepare_with(&case.tables(), case.settings, options).unwrap();
        assert_eq!(p.inputs.species[0].thinning[0].age, age.parse::<f64>().unwrap());
    }
    // just after the start is fine
    assert_eq!(
        Case::new().edit("thinning.csv", "Fagus,48,", "Fagus,43.05,").ok().inputs.species[0].thinning[0].age,
        43.05
    );
}

#[test]
fn thinning_two_events_at_one_age() {
    Case::new().edit("thinning.csv", "Pinus,47,", "Pinus,50,").fails(
        "thinning.csv",
        Some(4),
        Some("age"),
        None,
        &["Pinus has two thinnings at age 50, in rows 3 and 4"],
    );
}

#[test]
fn settings_table_gives_a_setting_once() {
    let t = Table::from_csv("settings.csv", "setting,value\nlight_model,2\nphys_model,2\nlight_model,1\n").unwrap();
    let e = threepg_io::read_settings(&t).unwrap_err();
    assert!(e.to_string().contains("settings.csv, row 4"), "{e}");
    assert!(e.to_string().contains("light_model is given twice, in rows 2 and 4"), "{e}");
}

#[test]
fn implausible_stems_and_parameters_are_warned_about_as_written() {
    let p = Case::new().edit("species.csv", "Fagus,1958-01,0.5,800,", "Fagus,1958-01,0.5,1e308,").ok();
    assert!(p.warnings.iter().any(|w| w.contains("stems_n 1e308 trees/ha")), "{:?}", p.warnings);
    let p = Case::new().edit("parameters.csv", "aH,1.5,2", "aH,1e308,2").ok();
    assert!(p.warnings.iter().any(|w| w.contains("aH = 1e308 is implausibly large")), "{:?}", p.warnings);
}
