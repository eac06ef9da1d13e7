"""BENCHMARKS.md, the Python package: what Python adds to a run and to a batch, on Solling (the
r3PG vignette's stand, 564 months, 14 thinnings), measured side by side in one process.

    THREEPG_SHARED=../shared THREEPG_BIN=target/release/threepg python python/bench_run.py

- one run: the glue alone (`threepg._threepg.run_stand`: the input checks and preparation, the
  run and r3PG's array, no pandas) against `threepg.run` returning r3PG's array, its long
  DataFrame and an xarray Dataset (medians of interleaved repetitions);
- a batch: `threepg.run_batch` of N parameter sets against the command line's
  `threepg run --parameter-sets` on the same table (N = 20,000 by default, or BENCH_RUNS).
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import pandas as pd

# the installed package, not the source folder beside this script (which has no extension)
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]
import threepg  # noqa: E402
from threepg import _threepg  # noqa: E402

shared = os.environ.get("THREEPG_SHARED", "../shared")
case = os.path.join(shared, "reference", "solling_vignette_s1", "inputs")
stand = {n: threepg.read_table(os.path.join(case, f"{n}.csv")) for n in ("site", "species", "climate", "thinning", "parameters")}
warnings.simplefilter("ignore")

glue_stand = threepg._stand(stand)
calls = {
    "glue alone (prepare, run, array)": lambda: _threepg.run_stand(glue_stand),
    "threepg.run(output='array')": lambda: threepg.run(**stand, output="array"),
    "threepg.run() (long DataFrame)": lambda: threepg.run(**stand),
    "threepg.run(output='xarray')": lambda: threepg.run(**stand, output="xarray"),
}
times = {k: [] for k in calls}
for _ in range(int(os.environ.get("BENCH_REPS", "200"))):
    for k, f in calls.items():
        t = time.perf_counter()
        f()
        times[k].append(time.perf_counter() - t)
base = statistics.median(times["glue alone (prepare, run, array)"])
print(f"{'one Solling run':<36} {'median ms':>10} {'min ms':>8} {'x glue':>7}")
for k, v in times.items():
    print(f"{k:<36} {1e3 * statistics.median(v):10.3f} {1e3 * min(v):8.3f} {statistics.median(v) / base:7.2f}")

n = int(os.environ.get("BENCH_RUNS", "20000"))
alpha = stand["parameters"].set_index("parameter").loc["alphaCx"].iloc[0]
rng = np.random.default_rng(1)
sets = pd.DataFrame({"alphaCx": alpha * rng.uniform(0.9, 1.1, n), "pFS20": rng.uniform(0.1, 0.2, n)})
exe = os.environ.get("THREEPG_BIN")
print(f"\n{n} runs, last-month biom_stem and dbh, all cores")
for math in ("fast", "exact"):
    t = time.perf_counter()
    py = threepg.run_batch(stand, sets, variables=["biom_stem", "dbh"], math=math)
    t_py = time.perf_counter() - t
    line = f"  --math {math:<5}  threepg.run_batch {t_py:6.2f} s ({n / t_py:8.0f} runs/s)"
    if exe:
        with tempfile.TemporaryDirectory() as tmp:
            f = os.path.join(tmp, "sets.csv")
            sets.to_csv(f, index=False, float_format="%.17g")
            out = os.path.join(tmp, "out.csv")
            t = time.perf_counter()
            subprocess.run([exe, "run", case, "--parameter-sets", f, "--variables", "biom_stem,dbh", "--math", math,
                            "--output", out], check=True, capture_output=True)
            t_cli = time.perf_counter() - t
        line += f"   threepg run --parameter-sets {t_cli:6.2f} s ({n / t_cli:8.0f} runs/s)   CLI/Python {t_cli / t_py:.2f}"
    print(line)
    sys.stdout.flush()
