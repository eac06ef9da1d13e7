"""The dask grid against the Rust grid runner, side by side on one machine (issue 15's speed item):
the built-in demo grid (`threepg grid --example --write-grid`, 292 forest cells, 336 months) with
the example stand and N parameter draws, run by `threepg grid` and by
`threepg.xarray.run_grid` on a dask.distributed LocalCluster of 2 single-threaded workers.

    python -P python/bench_grid.py target/release/threepg [DRAWS] [ROUNDS] [ROWS PER CHUNK]

Needs a threepg built with `--features netcdf`, and xarray, h5netcdf, dask[distributed].
"""

import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd
import xarray as xr

import threepg.xarray as tx


def main():
    binary = sys.argv[1]
    n_draws = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    rows = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    tmp = pathlib.Path(tempfile.mkdtemp())
    subprocess.run([binary, "grid", "--example", "--write-grid", str(tmp / "demo.nc")], check=True, capture_output=True)
    subprocess.run([binary, "example", str(tmp / "stand")], check=True, capture_output=True)
    site_csv = tmp / "stand" / "site.csv"
    site_csv.write_text(site_csv.read_text().replace("2029-12", "2027-12"))
    (tmp / "stand" / "climate.csv").unlink()
    (tmp / "stand" / "thinning.csv").unlink()
    rng = np.random.default_rng(1)
    draws = pd.DataFrame({"alphaCx": rng.uniform(0.06, 0.08, n_draws), "pFS20": rng.uniform(0.12, 0.16, n_draws)})
    draws.to_csv(tmp / "draws.csv", index=False)

    ds = xr.open_dataset(tmp / "demo.nc", engine="h5netcdf")
    mask = ds["mask"] == 1
    site = ds[["latitude", "altitude", "soil_class", "asw_i", "asw_min", "asw_max", "fertility"]].where(mask)
    climate = ds[["tmp_min", "tmp_max", "prcp", "srad", "frost_days"]]
    cells = int(mask.sum())
    runs = cells * n_draws

    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster):
            print(f"{cells} cells x {n_draws} draws = {runs} runs of 336 months, fast math")
            print("round  threepg grid (runs/s)  run_grid on 2 dask workers (runs/s)  ratio")
            rates = []
            for r in range(rounds):
                t0 = time.perf_counter()
                subprocess.run(
                    [binary, "grid", str(tmp / "stand"), "--grid", str(tmp / "demo.nc"), "--draws", str(tmp / "draws.csv"),
                     "--math", "fast", "--threads", "2", "-o", str(tmp / "cli.csv")],
                    check=True, capture_output=True,
                )
                cli = runs / (time.perf_counter() - t0)
                t0 = time.perf_counter()
                out = tx.run_grid(
                    site.chunk({"y": rows}), climate.chunk({"y": rows, "time": -1}), str(tmp / "stand"),
                    draws=draws, math="fast", threads=1,
                ).compute()
                dask = runs / (time.perf_counter() - t0)
                print(f"{r + 1:5d}  {cli:21.0f}  {dask:37.0f}  {dask / cli:5.2f}")
                rates.append((cli, dask))
            cli_rates, dask_rates = [c for c, _ in rates], [d for _, d in rates]
            ratios = sorted(d / c for c, d in rates)
            print(f"median ratio {ratios[len(ratios) // 2]:.2f}; best rates {max(dask_rates):.0f} against "
                  f"{max(cli_rates):.0f}: {max(dask_rates) / max(cli_rates):.2f}")
    assert np.isfinite(out.biom_stem.values).any()


if __name__ == "__main__":
    main()
