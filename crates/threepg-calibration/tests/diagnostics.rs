//! The convergence diagnostics and `arviz.summary`:
//!
//! 1. Against ArviZ on the same draws: the draw sets below (AR(1) chains of several
//!    autocorrelations, negative included; chains with shifted means or different scales, so
//!    that R-hat > 1; heavy tails; 4 chains of 50 draws; odd chain lengths; ties; constant and
//!    nearly constant draws; one chain; too few draws; NaN and infinite draws) are written as
//!    CSV, `arviz_reference.py` computes `az.rhat`, `az.ess`, `az.mcse`, `az.hdi`,
//!    `az.autocorr`, `az.summary` and `scipy.stats.norm.ppf` on them, and the values here must
//!    agree to [`TOLERANCE`]. The interpreter is the one named by `THREEPG_PYTHON` (with arviz
//!    installed); without it the comparison says so and passes, unless
//!    `THREEPG_REQUIRE_PYTHON=1`, when it fails.
//! 2. Known answers, without Python: R-hat near 1 for mixed chains and well above 1.01 for
//!    shifted or rescaled ones, the ESS of independent and AR(1) draws, HDIs of known
//!    distributions, NaN (and no panic) on degenerate input.

use rand::RngExt;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use threepg_calibration::diagnostics::{
    autocorrelation, autocovariance, ess_bulk, ess_mean, ess_quantile, ess_tail, hdi, mcse_mean, mcse_sd,
    normal_quantile, rhat,
};
use threepg_calibration::summary::{Summary, SummaryRow};
use threepg_calibration::{Chain, Draws};
use threepg_testkit::rng::{rng, ChaCha8Rng};

/// Relative agreement with ArviZ. The computations are ArviZ's step for step, with numpy's
/// pairwise sums, so that most values agree to a few ulps; what differs is the FFT of the
/// autocovariances (a radix-2 transform here, numpy's pocketfft there: ~1e-16 of the variance at
/// every lag, summed over up to a few hundred lags into τ̂) and the normal quantile function
/// (AS 241 here, Cephes' `ndtri` in scipy: ~1e-16 relative). Measured: at most 2e-15 for every
/// diagnostic and 8e-14 for the smallest autocorrelations (the test prints the largest
/// difference per statistic). 1e-12 leaves room for other platforms' libm while any difference
/// of method (the truncation of the autocorrelation sums, the quantile definition, where the
/// tails are folded) shows as 1e-5 or more.
const TOLERANCE: f64 = 1e-12;

/// A standard normal draw (Box–Muller).
fn normal(r: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - r.random::<f64>();
    let u2 = r.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// A stationary AR(1) chain `x_{t+1} = ρ x_t + √(1 − ρ²) ε` with standard normal margins.
fn ar1(r: &mut ChaCha8Rng, n: usize, rho: f64) -> Vec<f64> {
    let mut x = normal(r);
    let s = (1.0 - rho * rho).sqrt();
    (0..n)
        .map(|_| {
            let v = x;
            x = rho * x + s * normal(r);
            v
        })
        .collect()
}

/// `chains` chains of `n` draws each from `f(rng, chain)`, one random stream per chain.
fn chains_of(seed: u64, chains: usize, f: impl Fn(&mut ChaCha8Rng, usize) -> Vec<f64>) -> Vec<Vec<f64>> {
    (0..chains).map(|c| f(&mut rng(seed, c as u64), c)).collect()
}

/// Quantities given as chains (`[q][chain][draw]`) laid out as a sampler's draws.
fn to_draws(quantities: Vec<(&str, Vec<Vec<f64>>)>) -> Draws {
    let n_chains = quantities[0].1.len();
    let n = quantities[0].1[0].len();
    let chains = (0..n_chains)
        .map(|c| Chain {
            values: (0..n).flat_map(|d| quantities.iter().map(move |(_, q)| q[c][d])).collect(),
            ..Default::default()
        })
        .collect();
    Draws { names: quantities.iter().map(|(name, _)| name.to_string()).collect(), chains }
}

/// The draw sets compared with ArviZ.
fn cases() -> Vec<(&'static str, Draws)> {
    let ar = |seed, chains, n, rho| chains_of(seed, chains, move |r, _| ar1(r, n, rho));
    let scaled = |q: Vec<Vec<f64>>, f: &dyn Fn(f64) -> f64| -> Vec<Vec<f64>> {
        q.into_iter().map(|c| c.into_iter().map(f).collect()).collect()
    };
    let [mut nan, mut inf, mut neg_inf] = [ar(60, 4, 100, 0.2), ar(61, 4, 100, 0.2), ar(62, 4, 100, 0.2)];
    nan[1][3] = f64::NAN;
    inf[2][7] = f64::INFINITY;
    neg_inf[0][50] = f64::NEG_INFINITY;
    let mut one_outlier = vec![vec![1.0; 100]; 4];
    one_outlier[2][40] = 2.0;
    vec![
        (
            "mixing",
            to_draws(vec![
                ("iid", ar(1, 4, 1000, 0.0)),
                ("ar05", ar(2, 4, 1000, 0.5)),
                ("ar09", ar(3, 4, 1000, 0.9)),
                ("ar099", ar(4, 4, 1000, 0.99)),
                ("anti", ar(5, 4, 1000, -0.5)),
                ("offset", scaled(ar(6, 4, 1000, 0.5), &|v| 1e6 + 1e3 * v)),
                ("tiny", scaled(ar(7, 4, 1000, 0.3), &|v| 1e-17 * v)),
            ]),
        ),
        (
            "shifted",
            to_draws(vec![
                ("shift", chains_of(10, 4, |r, c| ar1(r, 500, 0.3).into_iter().map(|v| v + 0.5 * c as f64).collect())),
                ("scale", chains_of(11, 4, |r, c| ar1(r, 500, 0.3).into_iter().map(|v| v * (1 + c) as f64).collect())),
                (
                    "one_off",
                    chains_of(12, 4, |r, c| (0..500).map(|_| normal(r) + if c == 3 { 3.0 } else { 0.0 }).collect()),
                ),
            ]),
        ),
        (
            "heavy",
            to_draws(vec![
                (
                    "cauchy",
                    chains_of(20, 4, |r, _| (0..1000).map(|_| (PI * (r.random::<f64>() - 0.5)).tan()).collect()),
                ),
                (
                    "t3",
                    chains_of(21, 4, |r, _| {
                        (0..1000)
                            .map(|_| {
                                let chi2: f64 = (0..3).map(|_| normal(r).powi(2)).sum();
                                normal(r) / (chi2 / 3.0).sqrt()
                            })
                            .collect()
                    }),
                ),
                ("lognormal", scaled(ar(22, 4, 1000, 0.6), &|v| (2.0 * v).exp())),
            ]),
        ),
        ("small", to_draws(vec![("iid", ar(30, 4, 50, 0.0)), ("ar07", ar(31, 4, 50, 0.7))])),
        (
            "odd",
            to_draws(vec![
                ("ar05", ar(40, 3, 201, 0.5)),
                ("shift", chains_of(41, 3, |r, c| ar1(r, 201, 0.5).into_iter().map(|v| v + c as f64).collect())),
                // R-hat from the tails: az.rhat and az.summary fold these differently
                (
                    "wide",
                    chains_of(42, 3, |r, c| ar1(r, 201, 0.2).into_iter().map(|v| v * (1.0 + 0.5 * c as f64)).collect()),
                ),
            ]),
        ),
        (
            "ties",
            to_draws(vec![
                ("rounded", scaled(ar(50, 4, 300, 0.5), &|v| (v * 10.0).round() / 10.0)),
                ("coarse", chains_of(51, 4, |r, _| (0..300).map(|_| (r.random::<f64>() * 4.0).floor()).collect())),
                (
                    "mostly_zero",
                    chains_of(52, 4, |r, _| {
                        (0..300).map(|_| if r.random::<f64>() < 0.9 { 0.0 } else { normal(r) }).collect()
                    }),
                ),
            ]),
        ),
        ("constant", to_draws(vec![("c", vec![vec![2.5; 100]; 4]), ("one_outlier", one_outlier)])),
        ("one_chain", to_draws(vec![("ar05", ar(70, 1, 400, 0.5))])),
        ("few", to_draws(vec![("iid", ar(80, 4, 3, 0.0))])),
        ("nonfinite", to_draws(vec![("nan", nan), ("inf", inf), ("neg_inf", neg_inf)])),
        ("long", to_draws(vec![("ar099", ar(90, 4, 5000, 0.99)), ("ar03", ar(91, 4, 5000, 0.3))])),
    ]
}

/// A cell as a number: Python's repr (`nan`, `inf`) or pandas' empty cell for NaN.
fn num(s: &str) -> f64 {
    if s.is_empty() {
        f64::NAN
    } else {
        s.parse().unwrap_or_else(|e| panic!("not a number: {s:?}: {e}"))
    }
}

/// The lines of a CSV file (no quoted fields in these), split at commas.
fn read_csv(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines().filter(|l| !l.is_empty()).map(|l| l.split(',').map(str::to_owned).collect()).collect()
}

/// The relative difference, 0 where both are NaN or equal (infinities included), infinite where
/// only one is NaN.
fn relative_difference(ours: f64, theirs: f64) -> f64 {
    if ours.is_nan() && theirs.is_nan() || ours == theirs {
        0.0
    } else if ours.is_nan() || theirs.is_nan() {
        f64::INFINITY
    } else {
        (ours - theirs).abs() / ours.abs().max(theirs.abs())
    }
}

/// The largest relative difference per statistic, and the number of values compared.
#[derive(Default)]
struct Agreement {
    worst: BTreeMap<String, f64>,
    compared: usize,
}

impl Agreement {
    fn check(&mut self, statistic: &str, what: &str, ours: f64, arviz: f64) {
        let rel = relative_difference(ours, arviz);
        assert!(rel <= TOLERANCE, "{what} {statistic}: threepg {ours:e}, ArviZ {arviz:e}, relative difference {rel:e}");
        let worst = self.worst.entry(statistic.to_owned()).or_insert(0.0);
        *worst = worst.max(rel);
        self.compared += 1;
    }
}

/// Writes the cases, runs the reference script and returns its folder.
fn reference_data(python: &str, cases: &[(&str, Draws)]) -> PathBuf {
    let out = std::env::temp_dir().join(format!("threepg-arviz-reference-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let mut list = String::from("case\n");
    for (name, draws) in cases {
        std::fs::write(out.join(format!("{name}.csv")), draws.to_csv()).unwrap();
        list += &format!("{name}\n");
    }
    std::fs::write(out.join("cases.csv"), list).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/arviz_reference.py");
    let status = Command::new(python).arg(&script).arg(&out).status().expect("could not start THREEPG_PYTHON");
    assert!(status.success(), "{python} {} failed: {status}", script.display());
    out
}

/// Compares a summary with ArviZ's CSV of it: the same header, row names and values.
fn check_summary(agreement: &mut Agreement, case: &str, ours: &Summary, path: &Path) {
    let theirs = read_csv(path);
    let our_csv = ours.to_csv();
    let header = our_csv.lines().next().unwrap();
    assert_eq!(header, theirs[0].join(","), "{case}: summary header");
    assert_eq!(theirs.len() - 1, ours.rows.len(), "{case}: summary rows");
    // the values as our CSV writes them (so the writer is checked too)
    for (line, row) in our_csv.lines().skip(1).zip(&theirs[1..]) {
        let ours: Vec<&str> = line.split(',').collect();
        assert_eq!(ours[0], row[0], "{case}: summary row name");
        let nan_draws = has_nan_draws(case, &row[0]);
        for (j, column) in theirs[0].iter().enumerate().skip(1) {
            // where a draw is NaN, ArviZ's HDI is an artefact of NumPy's sort; ours is NaN
            if nan_draws && column.starts_with("hdi_") {
                assert!(num(ours[j]).is_nan(), "{case} {}: {column} should be NaN", row[0]);
                continue;
            }
            let stat = if column.starts_with("hdi_") { "summary hdi".to_owned() } else { format!("summary {column}") };
            agreement.check(&stat, &format!("{case} {}", row[0]), num(ours[j]), num(&row[j]));
        }
    }
}

/// Whether the quantity's draws hold a NaN.
fn has_nan_draws(case: &str, quantity: &str) -> bool {
    case == "nonfinite" && quantity == "nan"
}

#[test]
fn agrees_with_arviz() {
    let Some(python) = threepg_testkit::python::interpreter(
        "the comparison with ArviZ (a Python with arviz >= 0.23: python3 -m venv /tmp/venv && \
         /tmp/venv/bin/pip install arviz)",
    ) else {
        return;
    };
    let cases = cases();
    let dir = reference_data(&python, &cases);
    let mut agreement = Agreement::default();
    for (case, draws) in &cases {
        let mut values: BTreeMap<(String, String), f64> = BTreeMap::new();
        for row in read_csv(&dir.join(format!("{case}_arviz.csv"))).into_iter().skip(1) {
            values.insert((row[0].clone(), row[1].clone()), num(&row[2]));
        }
        for (q, name) in draws.names.iter().enumerate() {
            let chains = draws.quantity(q);
            let pooled = chains.concat();
            let what = format!("{case} {name}");
            let arviz = |stat: &str| -> f64 {
                *values.get(&(name.clone(), stat.to_owned())).unwrap_or_else(|| panic!("{what}: no {stat} from ArviZ"))
            };
            let mut check = |stat: &str, ours: f64| agreement.check(stat, &what, ours, arviz(stat));
            check("rhat", rhat(&chains));
            check("ess_bulk", ess_bulk(&chains));
            check("ess_tail", ess_tail(&chains));
            check("ess_mean", ess_mean(&chains));
            check("ess_q25", ess_quantile(&chains, 0.25));
            check("mcse_mean", mcse_mean(&chains));
            check("mcse_sd", mcse_sd(&chains));
            for (prob, label) in [(0.94, "hdi94"), (0.8, "hdi80")] {
                let (lower, upper) = hdi(&pooled, prob);
                if has_nan_draws(case, name) {
                    assert!(lower.is_nan() && upper.is_nan(), "{what}: the HDI of draws with a NaN should be NaN");
                } else {
                    check(&format!("{label}_lower"), lower);
                    check(&format!("{label}_upper"), upper);
                }
            }
            let acf = autocorrelation(&chains[0]);
            for lag in [1, 2, 5, 10].into_iter().filter(|&l| l < acf.len()) {
                check(&format!("acf_{lag}"), acf[lag]);
            }
        }
        let summary = Summary::new(draws);
        check_summary(&mut agreement, case, &summary, &dir.join(format!("{case}_summary.csv")));
        if *case == "odd" {
            // both folds are compared above; make sure the case tells them apart
            let wide = draws.names.iter().position(|n| n == "wide").unwrap();
            let r_hat = summary.row("wide").unwrap().r_hat;
            assert!(rel(r_hat, rhat(&draws.quantity(wide))) > 1e-6, "odd: summary R-hat {r_hat}");
        }
        if *case == "mixing" {
            for (prob, suffix) in [(0.8, "80"), (0.999, "999")] {
                let path = dir.join(format!("{case}_summary_{suffix}.csv"));
                check_summary(&mut agreement, case, &Summary::with_hdi_prob(draws, prob), &path);
            }
        }
    }
    for row in read_csv(&dir.join("ppf.csv")).into_iter().skip(1) {
        let (p, z) = (num(&row[0]), num(&row[1]));
        agreement.check("norm.ppf", &format!("p = {p:e}"), normal_quantile(p), z);
    }
    let versions: Vec<String> = read_csv(&dir.join("versions.csv")).into_iter().skip(1).map(|r| r.join(" ")).collect();
    eprintln!(
        "agreement with {} ({} values), largest relative difference per statistic:",
        versions.join(", "),
        agreement.compared
    );
    for (stat, worst) in &agreement.worst {
        eprintln!("  {stat:<20} {worst:.2e}");
    }
    assert!(agreement.compared > 900, "only {} values compared", agreement.compared);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The relative error of an estimate.
fn rel(estimate: f64, truth: f64) -> f64 {
    (estimate - truth).abs() / truth.abs()
}

#[test]
fn rhat_is_near_one_for_mixed_chains_and_well_above_for_shifted_or_rescaled_ones() {
    let iid = chains_of(100, 4, |r, _| (0..1000).map(|_| normal(r)).collect());
    let r = rhat(&iid);
    assert!((r - 1.0).abs() < 0.01, "R-hat of independent normal chains {r}");
    // one chain of four centred one standard deviation away
    let shifted = chains_of(101, 4, |r, c| (0..1000).map(|_| normal(r) + if c == 3 { 1.0 } else { 0.0 }).collect());
    let r = rhat(&shifted);
    assert!(r > 1.05, "R-hat of shifted chains {r}");
    // the same centre, one chain three times as wide: only the folded (tail) R-hat sees it
    let wide = chains_of(102, 4, |r, c| (0..1000).map(|_| normal(r) * if c == 3 { 3.0 } else { 1.0 }).collect());
    let r = rhat(&wide);
    assert!(r > 1.05, "R-hat of chains of different scales {r}");
    // a trend within each chain: the split halves disagree
    let trend = chains_of(103, 4, |r, _| (0..1000).map(|d| normal(r) + d as f64 / 500.0).collect());
    assert!(rhat(&trend) > 1.05, "R-hat of trending chains {}", rhat(&trend));
}

#[test]
fn ess_of_independent_and_ar1_draws_is_the_theoretical_one() {
    // 100 000 independent draws: the ESS estimate's relative standard deviation is about
    // √(2(2M + 1)/N) ≈ 1 % for a truncation lag M of a few, so 5 % is a wide margin
    let iid = chains_of(110, 4, |r, _| (0..25_000).map(|_| normal(r)).collect());
    let n = 100_000.0;
    for (what, ess) in [("bulk", ess_bulk(&iid)), ("mean", ess_mean(&iid)), ("tail", ess_tail(&iid))] {
        assert!(rel(ess, n) < 0.05, "{what} ESS of {n} independent draws: {ess}");
    }
    // AR(1): τ = (1 + ρ)/(1 − ρ), ESS = N(1 − ρ)/(1 + ρ) (ESS > N for ρ < 0); with 200 000 draws
    // the estimate's relative standard deviation is at most ≈ 4 % (ρ = 0.9, M ≈ 60): 12 %
    for (seed, rho) in [(111, 0.5), (112, 0.9), (113, -0.5)] {
        let chains = chains_of(seed, 4, |r, _| ar1(r, 50_000, rho));
        let theory = 200_000.0 * (1.0 - rho) / (1.0 + rho);
        for (what, ess) in [("bulk", ess_bulk(&chains)), ("mean", ess_mean(&chains))] {
            assert!(rel(ess, theory) < 0.12, "{what} ESS of AR(1), rho {rho}: {ess}, theory {theory}");
        }
        // the autocorrelation at lag 1 is ρ
        let acf = autocorrelation(&chains[0]);
        assert!((acf[1] - rho).abs() < 0.03, "lag-1 autocorrelation {} of AR(1) with rho {rho}", acf[1]);
    }
    // MCSE of the mean of independent draws: sd/√N
    let m = mcse_mean(&iid);
    assert!(rel(m, 1.0 / n.sqrt()) < 0.05, "MCSE of the mean {m}");
    // MCSE of the sd of independent normal draws: sd/√(2N)
    let s = mcse_sd(&iid);
    assert!(rel(s, 1.0 / (2.0 * n).sqrt()) < 0.05, "MCSE of the sd {s}");
}

#[test]
fn autocovariance_is_the_direct_sum() {
    let chain = ar1(&mut rng(120, 0), 37, 0.6);
    let n = chain.len();
    let mean = chain.iter().sum::<f64>() / n as f64;
    let acov = autocovariance(&chain);
    assert_eq!(acov.len(), n);
    for (t, &a) in acov.iter().enumerate() {
        let direct = (0..n - t).map(|d| (chain[d] - mean) * (chain[d + t] - mean)).sum::<f64>() / n as f64;
        assert!((a - direct).abs() < 1e-14, "lag {t}: FFT {a}, direct {direct}");
    }
    assert!(autocovariance(&[]).is_empty());
    assert!(autocorrelation(&[1.0; 5]).iter().all(|v| v.is_nan()), "a constant chain has no autocorrelation");
}

#[test]
fn hdi_known_answers() {
    // the shortest interval holding 8 of 10 values (any order)
    let values = [5.0, 100.0, 0.0, 7.0, 1.0, 3.0, 8.0, 2.0, 6.0, 4.0];
    assert_eq!(hdi(&values, 0.8), (0.0, 8.0));
    // Exp(1): the 94 % HDI is [0, −ln 0.06]
    let mut r = rng(130, 0);
    let exp: Vec<f64> = (0..100_000).map(|_| -(1.0 - r.random::<f64>()).ln()).collect();
    let (lower, upper) = hdi(&exp, 0.94);
    assert!(lower < 0.005 && (upper - -(0.06f64).ln()).abs() < 0.05, "HDI of Exp(1): ({lower}, {upper})");
    // uniform: any interval of width 0.94 inside [0, 1]
    let uniform: Vec<f64> = (0..100_000).map(|_| r.random::<f64>()).collect();
    let (lower, upper) = hdi(&uniform, 0.94);
    assert!(
        lower >= 0.0 && upper <= 1.0 && ((upper - lower) - 0.94).abs() < 0.005,
        "HDI of U(0,1): ({lower}, {upper})"
    );
    // normal: ±Φ⁻¹(0.97) = ±1.8808
    let gauss: Vec<f64> = (0..100_000).map(|_| normal(&mut r)).collect();
    let (lower, upper) = hdi(&gauss, 0.94);
    let z = normal_quantile(0.97);
    assert!((lower + z).abs() < 0.03 && (upper - z).abs() < 0.03, "HDI of N(0,1): ({lower}, {upper}), ±{z}");
    // where ArviZ raises: no interval
    for (values, prob) in [(&values[..], 1.0), (&values[..], 0.0), (&values[..], 1.5), (&[][..], 0.5)] {
        let (lower, upper) = hdi(values, prob);
        assert!(lower.is_nan() && upper.is_nan(), "HDI of {} values at {prob}: ({lower}, {upper})", values.len());
    }
}

#[test]
fn normal_quantile_known_values() {
    for (p, z) in [
        (0.5, 0.0),
        (0.975, 1.959963984540054),
        (0.025, -1.959963984540054),
        (0.999, 3.090232306167813),
        (1e-10, -6.361340902404056),
        (0.8413447460685429, 1.0),
    ] {
        let ours = normal_quantile(p);
        assert!((ours - z).abs() <= 2e-15 * z.abs().max(1.0), "Φ⁻¹({p}) = {ours}, not {z}");
    }
    assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
    assert_eq!(normal_quantile(1.0), f64::INFINITY);
    assert!(normal_quantile(-0.1).is_nan() && normal_quantile(1.1).is_nan() && normal_quantile(f64::NAN).is_nan());
}

#[test]
fn degenerate_input_gives_nan_without_panicking() {
    let all = |chains: &[Vec<f64>]| {
        [rhat(chains), ess_bulk(chains), ess_tail(chains), ess_mean(chains), mcse_mean(chains), mcse_sd(chains)]
    };
    let iid = chains_of(140, 4, |r, _| (0..100).map(|_| normal(r)).collect());
    let mut with_nan = iid.clone();
    with_nan[2][17] = f64::NAN;
    let mut unequal = iid.clone();
    unequal[1].pop();
    let few: Vec<Vec<f64>> = iid.iter().map(|c| c[..3].to_vec()).collect();
    for (what, chains) in [
        ("no chains", vec![]),
        ("empty chains", vec![vec![]; 4]),
        ("3 draws", few),
        ("a NaN", with_nan),
        ("unequal lengths", unequal),
    ] {
        assert!(all(&chains).iter().all(|v| v.is_nan()), "{what}: {:?}", all(&chains));
    }
    // constant chains, as ArviZ: R-hat 0/0, every draw an effective one, no error of the mean
    let constant = vec![vec![2.5; 100]; 4];
    let [r, bulk, tail, mean, m_mean, m_sd] = all(&constant);
    assert!(r.is_nan() && m_sd.is_nan(), "constant: R-hat {r}, mcse_sd {m_sd}");
    assert_eq!((bulk, tail, mean, m_mean), (400.0, 400.0, 400.0, 0.0));
    assert_eq!(hdi(&constant.concat(), 0.94), (2.5, 2.5));
    // one chain: no R-hat, the rest as usual
    let one = &iid[..1];
    assert!(rhat(one).is_nan());
    assert!(ess_bulk(one) > 50.0 && ess_tail(one) > 20.0 && mcse_mean(one) > 0.0 && mcse_sd(one) > 0.0);
}

#[test]
fn summary_rows_and_csv() {
    let draws = to_draws(vec![
        ("a", chains_of(150, 4, |r, _| ar1(r, 200, 0.5))),
        ("b, c", chains_of(151, 4, |r, _| (0..200).map(|_| 3.0 + 2.0 * normal(r)).collect())),
    ]);
    let summary = Summary::new(&draws);
    assert_eq!(
        summary.columns(),
        ["mean", "sd", "hdi_3%", "hdi_97%", "mcse_mean", "mcse_sd", "ess_bulk", "ess_tail", "r_hat"].map(String::from)
    );
    for (prob, lower, upper) in
        [(0.8, "hdi_10%", "hdi_90%"), (0.5, "hdi_25%", "hdi_75%"), (0.999, "hdi_0.05%", "hdi_99.95%")]
    {
        let columns = Summary::with_hdi_prob(&draws, prob).columns();
        assert_eq!((columns[2].as_str(), columns[3].as_str()), (lower, upper));
    }
    let chains = draws.quantity(1);
    let row = summary.row("b, c").unwrap();
    let pooled = chains.concat();
    let mean = pooled.iter().sum::<f64>() / 800.0;
    let sd = (pooled.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 799.0).sqrt();
    assert!(rel(row.mean, mean) < 1e-14 && rel(row.sd, sd) < 1e-14, "mean {} sd {}", row.mean, row.sd);
    assert!(rel(row.mean, 3.0) < 0.05 && rel(row.sd, 2.0) < 0.1);
    assert_eq!((row.hdi_lower, row.hdi_upper), hdi(&pooled, 0.94));
    assert_eq!(
        [row.mcse_mean, row.mcse_sd, row.ess_bulk, row.ess_tail, row.r_hat],
        [mcse_mean(&chains), mcse_sd(&chains), ess_bulk(&chains), ess_tail(&chains), rhat(&chains)]
    );
    // the CSV as pandas writes it: Python's repr of each number, NaN empty, names quoted
    let by_hand = Summary {
        hdi_prob: 0.94,
        rows: vec![SummaryRow {
            name: "x\"y".into(),
            mean: 1e-5,
            sd: 200.0,
            hdi_lower: -0.1,
            hdi_upper: 1e16,
            mcse_mean: 0.00012,
            mcse_sd: f64::NAN,
            ess_bulk: f64::INFINITY,
            ess_tail: 123456.789,
            r_hat: 1.0000000000000002,
        }],
    };
    assert_eq!(
        by_hand.to_csv(),
        ",mean,sd,hdi_3%,hdi_97%,mcse_mean,mcse_sd,ess_bulk,ess_tail,r_hat\n\
         \"x\"\"y\",1e-05,200.0,-0.1,1e+16,0.00012,,inf,123456.789,1.0000000000000002\n"
    );
    assert_eq!(summary.to_csv().lines().count(), 3);
    assert!(summary.to_csv().contains("\n\"b, c\","));
}
