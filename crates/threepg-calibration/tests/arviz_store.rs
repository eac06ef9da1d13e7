//! The InferenceData store opened by ArviZ (through `THREEPG_PYTHON`): groups, dims, values,
//! observed data, and `az.summary` on it.

use threepg_calibration::arviz::{write_zarr, Observed};
use threepg_calibration::{Chain, Draws};

fn draws() -> Draws {
    let chain = |c: usize| {
        let n = 50;
        let values = (0..n).flat_map(|d| [c as f64 + d as f64 * 0.01, -(d as f64).sqrt(), 1e-300 * d as f64]).collect();
        Chain {
            values,
            log_density: (0..n).map(|d| -0.5 * d as f64).collect(),
            stats: vec![("diverging".into(), (0..n).map(|d| f64::from(u8::from(d % 7 == 0))).collect())],
        }
    };
    Draws { names: vec!["alphaCx".into(), "sigma:dbh".into(), "tiny".into()], chains: (0..3).map(chain).collect() }
}

#[test]
fn arviz_opens_the_store() {
    let dir = std::env::temp_dir().join(format!("threepg-arviz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let store = dir.join("posterior.zarr");
    let observed = Observed {
        variables: vec![(
            "biom_stem".into(),
            vec![("2010-12 Picea abies".into(), 101.5), ("2011-12 Picea abies".into(), 108.25)],
        )],
    };
    let d = draws();
    write_zarr(&store, &d, Some(&observed), &[("inference_library", "threepg".into()), ("method", "test".into())])
        .unwrap();
    // written twice: the second replaces the first, and no staging folder is left
    write_zarr(&store, &d, Some(&observed), &[]).unwrap();
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("posterior.zarr")]);
    std::fs::write(dir.join("draws.csv"), d.to_csv()).unwrap();
    let Some(python) =
        threepg_testkit::python::interpreter("opening the draws with ArviZ (a Python with arviz, xarray, zarr)")
    else {
        return;
    };
    let script = r#"
import sys, arviz as az, xarray as xr, numpy as np, pandas as pd
store = sys.argv[1]
idata = az.InferenceData.from_datatree(xr.open_datatree(store, engine="zarr"))
assert set(idata.groups()) >= {"posterior", "sample_stats", "observed_data"}, idata.groups()
post = idata.posterior
assert post["alphaCx"].dims == ("chain", "draw"), post["alphaCx"].dims
assert post.sizes["chain"] == 3 and post.sizes["draw"] == 50
csv = pd.read_csv(sys.argv[2])
for name in ["alphaCx", "sigma:dbh", "tiny"]:
    want = csv[name].to_numpy().reshape(3, 50)
    assert np.array_equal(post[name].values, want), name
assert np.array_equal(idata.sample_stats["lp"].values[1], -0.5 * np.arange(50))
assert idata.sample_stats["diverging"].values.sum() == 3 * 8
obs = idata.observed_data
assert list(obs["biom_stem"].values) == [101.5, 108.25]
assert list(obs["biom_stem_obs"].values) == ["2010-12 Picea abies", "2011-12 Picea abies"]
s = az.summary(idata, var_names=["alphaCx"])
assert abs(s.loc["alphaCx", "mean"] - (1 + 0.245)) < 1e-3, s
print("ok")
"#;
    let out = std::process::Command::new(python)
        .args(["-c", script, store.to_str().unwrap(), dir.join("draws.csv").to_str().unwrap()])
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(out.status.success(), "{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
}
