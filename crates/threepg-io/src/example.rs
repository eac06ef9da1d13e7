//! The built-in example stand (threepg-core's `example`) as r3PG input tables, for a user to
//! edit and run again: the command line writes them as files, the R package as data frames.

use crate::error::Num;
use std::fmt::Write as _;
use threepg_core::example;
use threepg_core::PARAMETERS;

fn number(x: f64) -> String {
    Num(x).to_string()
}

/// The example's tables as (file name, CSV text).
pub fn example_tables() -> Vec<(&'static str, String)> {
    let site = example::site();
    let sp = example::species();
    let mut out = Vec::new();
    out.push((
        "site.csv",
        format!(
            "latitude,altitude,soil_class,asw_i,asw_min,asw_max,from,to\n{},{},{},{},{},{},{},{}\n",
            number(site.latitude),
            number(site.altitude),
            site.soil_class,
            number(site.asw_i),
            number(site.asw_min),
            number(site.asw_max),
            example::FROM,
            example::TO
        ),
    ));
    out.push((
        "species.csv",
        format!(
            "species,planted,fertility,stems_n,biom_stem,biom_root,biom_foliage\n{},{},{},{},{},{},{}\n",
            sp.name,
            sp.planted,
            number(sp.fertility),
            number(sp.stems_n),
            number(sp.biom_stem),
            number(sp.biom_root),
            number(sp.biom_foliage)
        ),
    ));
    let mut climate = String::from("month,tmp_min,tmp_max,tmp_ave,prcp,srad,frost_days,vpd_day\n");
    for m in 0..12 {
        let _ = write!(climate, "{}", m + 1);
        for col in &example::CLIMATE_NORMAL {
            let _ = write!(climate, ",{}", number(col[m]));
        }
        climate.push('\n');
    }
    out.push(("climate.csv", climate));
    let mut thinning = String::from("species,age,stems_n,stem,root,foliage\n");
    for t in &sp.thinning {
        let _ = writeln!(
            thinning,
            "{},{},{},{},{},{}",
            sp.name,
            number(t.age),
            number(t.stems_n),
            number(t.stem),
            number(t.root),
            number(t.foliage)
        );
    }
    out.push(("thinning.csv", thinning));
    let mut parameters = format!("parameter,{}\n", sp.name);
    let values = sp.parameters.to_vec();
    for (info, v) in PARAMETERS.iter().zip(values) {
        let _ = writeln!(parameters, "{},{}", info.name, number(v));
    }
    out.push(("parameters.csv", parameters));
    out.push(("settings.csv", "setting,value\nlight_model,1\ntransp_model,1\nphys_model,1\nheight_model,1\ncorrect_bias,0\ncalculate_d13c,0\n".into()));
    out
}
