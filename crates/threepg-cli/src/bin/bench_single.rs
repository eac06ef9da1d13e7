//! `bench`: times single runs of the scalar (`f64`) model on r3PG reference cases, side by side
//! in one process.
//!
//! ```text
//! cargo run --release -p threepg-cli --bin bench_single [-- SHARED_DIR]
//! ```

use std::path::PathBuf;
use std::time::Instant;
use threepg_core::{run, FullOutput, MonthView, Observer, RunOptions, Settings, Var};

/// Keeps only the stem biomass of the last month (what a calibration objective needs).
struct LastStem(f64);
impl Observer<f64> for LastStem {
    fn month(&mut self, v: &MonthView<'_, f64>) {
        self.0 = v.value(0, Var::biom_stem);
    }
}

fn settings_of(case: &std::path::Path) -> Settings {
    let mut s = Settings::default();
    let text = std::fs::read_to_string(case.join("resolved/settings.csv")).expect("settings.csv");
    for line in text.lines().skip(1) {
        let (k, v) = line.split_once(',').expect("setting,value");
        s.set(k, v.parse().expect("integer")).expect("valid setting");
    }
    s
}

/// Median time per call of `f` over repeated batches, in seconds.
fn time(mut f: impl FnMut()) -> f64 {
    let mut samples = Vec::new();
    for _ in 0..15 {
        let start = Instant::now();
        let mut n = 0;
        while start.elapsed().as_secs_f64() < 0.05 {
            f();
            n += 1;
        }
        samples.push(start.elapsed().as_secs_f64() / n as f64);
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn main() {
    let shared = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::var_os("THREEPG_SHARED").map(PathBuf::from).unwrap_or_else(|| "../shared".into()));
    println!("{:<24} {:>7} {:>16} {:>16} {:>12}", "case", "months", "reduced (ms)", "full out (ms)", "runs/s");
    for name in ["solling_vignette_s1", "vba_mixture_mix", "vba_evergreen_pjs"] {
        let case = shared.join("reference").join(name);
        let inputs = match threepg_io::load_dir(&case.join("inputs"), settings_of(&case)) {
            Ok(p) => p.inputs,
            Err(e) => panic!("{name}: {e}"),
        };
        let reduced = time(|| {
            let mut o = LastStem(0.0);
            run(&inputs, &RunOptions::default(), &mut o);
            std::hint::black_box(o.0);
        });
        let full = time(|| {
            let mut o = FullOutput::with_capacity(inputs.n_months(), inputs.species.len());
            run(&inputs, &RunOptions::default(), &mut o);
            std::hint::black_box(o.n_months());
        });
        println!(
            "{name:<24} {:>7} {:>16.4} {:>16.4} {:>12.0}",
            inputs.n_months(),
            reduced * 1e3,
            full * 1e3,
            1.0 / reduced
        );
    }
}
