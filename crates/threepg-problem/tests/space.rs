//! Parameter spaces: tables, errors with file/row/column, transforms, log-Jacobians and priors
//! (against finite differences and numerical integration).

use threepg_problem::{Factor, ParameterSpace, Prior, SpaceError};
use threepg_testkit::analytic::finite_differences;

const TABLE: &str = "param_name,default,min,max,mean,sd
alphaCx,0.05,0.02,0.09,,
pFS20,0.2,0.05,0.8,0.3,0.1
leafgrow,0,,
SWconst,,,
err_dbh,3,0,15,,
";

#[test]
fn table_rows_become_factors_and_fixed_values() {
    let s = ParameterSpace::from_csv(TABLE, "t.csv").unwrap();
    assert_eq!(s.dim(), 3);
    let names: Vec<&str> = s.factors().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["alphaCx", "pFS20", "err_dbh"]);
    assert_eq!(s.defaults(), [0.05, 0.2, 3.0]);
    assert_eq!(s.factors()[1].prior, Prior::TruncatedNormal { mean: 0.3, sd: 0.1 });
    assert_eq!(s.factors()[0].prior, Prior::Uniform);
    assert_eq!(s.factors()[1].origin.as_ref().unwrap().row, 3);
    let fixed: Vec<(&str, Option<f64>)> = s.fixed().iter().map(|f| (f.name.as_str(), f.value)).collect();
    assert_eq!(fixed, [("leafgrow", Some(0.0)), ("SWconst", None)]);
    // without the prior columns (the vignette's tables)
    let s = ParameterSpace::from_csv("param_name,default,min,max\nnWS,2.4,2,2.8\n", "p.csv").unwrap();
    assert_eq!(
        s.factors()[0],
        Factor { origin: s.factors()[0].origin.clone(), ..Factor::uniform("nWS", 2.4, 2.0, 2.8) }
    );
}

fn err(text: &str) -> String {
    ParameterSpace::from_csv(text, "bad.csv").unwrap_err().to_string()
}

#[test]
fn bad_tables_name_file_row_and_column() {
    let h = "param_name,default,min,max,mean,sd\n";
    assert_eq!(err(&format!("{h}a,1,0,2\nb,1,3,2\n")), "bad.csv, row 3, column \"max\": `b` has min 3 >= max 2");
    assert_eq!(err(&format!("{h}a,1,1,1\n")), "bad.csv, row 2, column \"max\": `a` has min 1 >= max 1");
    assert_eq!(
        err(&format!("{h}SLA0,3.37,10,30\n")),
        "bad.csv, row 2, column \"default\": `SLA0` = 3.37 lies outside its range [10, 30]"
    );
    assert_eq!(err(&format!("{h}a,x,0,1\n")), "bad.csv, row 2, column \"default\": `x` is not a number");
    assert_eq!(err(&format!("{h}a,0.5,0,\n")), "bad.csv, row 2, column \"max\": `a` needs both bounds (max is empty)");
    assert_eq!(
        err(&format!("{h}a,0.5,0,1,0.5,\n")),
        "bad.csv, row 2, column \"sd\": `a` needs an sd with its prior mean"
    );
    assert_eq!(
        err(&format!("{h}a,0.5,0,1,0.5,-1\n")),
        "bad.csv, row 2, column \"sd\": `a` has prior sd -1; it must be positive"
    );
    assert_eq!(
        err(&format!("{h}a,0.5,0,1\n\na,1,,\n")),
        "bad.csv, row 4, column \"param_name\": `a` is defined again (first at bad.csv, row 2)"
    );
    assert_eq!(
        err("name,default,min,max\n"),
        "bad.csv: no `param_name` column (the columns are param_name,default,min,max[,mean,sd])"
    );
    let joined = ParameterSpace::from_csv(TABLE, "p.csv")
        .unwrap()
        .join(ParameterSpace::from_csv("param_name,default,min,max\nerr_dbh,1,0,2\n", "e.csv").unwrap());
    assert!(matches!(joined, Err(SpaceError::Duplicate { .. })));
    let missing = ParameterSpace::read(std::path::Path::new("/nonexistent/p.csv")).unwrap_err().to_string();
    assert!(missing.starts_with("/nonexistent/p.csv: "), "{missing}");
}

#[test]
fn transform_round_trips_and_its_log_jacobian_is_the_derivative() {
    let f = Factor::uniform("a", 1.0, -2.0, 5.0);
    for z in [-30.0, -3.0, -0.5, 0.0, 0.7, 4.0, 30.0] {
        let (x, dxdz) = f.from_unbounded(z);
        assert!((-2.0..=5.0).contains(&x));
        let h = 1e-6;
        let fd = (f.from_unbounded(z + h).0 - f.from_unbounded(z - h).0) / (2.0 * h);
        assert!((dxdz - fd).abs() <= 1e-7 * fd.abs() + 1e-9, "z {z}: {dxdz} vs {fd}");
        let (lj, dlj) = f.log_jacobian(z);
        if z.abs() < 20.0 {
            assert!((lj - dxdz.ln()).abs() < 1e-12, "z {z}: {lj} vs {}", dxdz.ln());
            assert!((f.to_unbounded(x) - z).abs() < 1e-9, "z {z}");
        }
        let fd = (f.log_jacobian(z + h).0 - f.log_jacobian(z - h).0) / (2.0 * h);
        assert!((dlj - fd).abs() < 1e-7, "z {z}: {dlj} vs {fd}");
    }
}

#[test]
fn priors_are_normalised_densities_with_their_derivatives() {
    for prior in
        [Prior::Uniform, Prior::TruncatedNormal { mean: 0.3, sd: 0.1 }, Prior::TruncatedNormal { mean: 2.0, sd: 0.5 }]
    {
        let f = Factor { prior, ..Factor::uniform("a", 0.5, 0.0, 1.0) };
        // midpoint rule over [0, 1]
        let n = 20000;
        let mass: f64 = (0..n).map(|i| f.log_prior((i as f64 + 0.5) / n as f64).0.exp() / n as f64).sum();
        assert!((mass - 1.0).abs() < 1e-8, "{prior:?}: mass {mass}");
        let mut lp = |x: &[f64]| f.log_prior(x[0]).0;
        let fd = finite_differences(&mut lp, &[0.37], 1e-6)[0];
        assert!((f.log_prior(0.37).1 - fd).abs() < 1e-6, "{prior:?}");
        assert_eq!(f.log_prior(1.5).0, f64::NEG_INFINITY);
    }
}

#[test]
fn unit_cube_and_bounds() {
    let s = ParameterSpace::from_csv(TABLE, "t.csv").unwrap();
    let x = s.from_unit(&[0.0, 0.5, 1.0]);
    assert_eq!(x, [0.02, 0.425, 15.0]);
    assert!(s.contains(&x));
    assert!(!s.contains(&[0.01, 0.4, 1.0]));
    assert!(!s.contains(&[0.05]));
}

/// The vignette's tables: the error table reads; the parameter table has defaults outside
/// their ranges (SLA0, k, ...), which are reported with their row.
#[test]
fn solling_tables() {
    let Some(shared) = threepg_testkit::shared::dir() else { return };
    let dir = shared.join("data/solling");
    let e = ParameterSpace::read(&dir.join("error_solling.csv")).unwrap();
    assert_eq!(e.dim(), 6);
    assert_eq!(e.factors()[1].name, "err_dbh");
    let p = ParameterSpace::read(&dir.join("param_solling.csv")).unwrap_err().to_string();
    assert!(
        p.contains(
            "param_solling.csv, row 37, column \"default\": `SLA0` = 3.367894793 lies outside its range [10, 30]"
        ),
        "{p}"
    );
}
