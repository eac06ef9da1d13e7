"""BENCHMARKS.md, the Python package: what Python adds to a run and to a batch, on Solling (the
r3PG vignette's stand, 564 months, 14 thinnings), measured side by side in one process.

    THREEPG_SHARED=../shared THREEPG_BIN=target/release/threepg python python/bench_run.py

- one run: the Rust side alone (`threepg._threepg.run_stand` on tables already converted: the
  input checks and preparation, the run, and r3PG's array or the long table's columns) and the
  long DataFrame made from those columns (the table building), against `threepg.run`
  returning r3PG's array, its long DataFrame and an xarray Dataset (medians of interleaved
  repetitions); the issue's ratio is `threepg.run()` over the Rust side plus the table
  building;
- a batch: `threepg.run_batch` of N parameter sets against the command line's
  `threepg run --parameter-sets` on the same table (N = 100,000 by default, or BENCH_RUNS),
  BENCH_ROUNDS rounds (3) side by side, medians.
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
long_columns = _threepg.run_stand(glue_stand, long=True)
catalogue = threepg._catalogue()
calls = {
    "Rust: prepare, run, array": lambda: _threepg.run_stand(glue_stand),
    "Rust: prepare, run, long columns": lambda: _threepg.run_stand(glue_stand, long=True),
    "table building (DataFrame of them)": lambda: threepg._long(long_columns, catalogue),
    "threepg.run(output='array')": lambda: threepg.run(**stand, output="array"),
    "threepg.run() (long DataFrame)": lambda: threepg.run(**stand),
    "threepg.run(output='xarray')": lambda: threepg.run(**stand, output="xarray"),
}
times = {k: [] for k in calls}
for _ in range(int(os.environ.get("BENCH_REPS", "300"))):
    for k, f in calls.items():
        t = time.perf_counter()
        f()
        times[k].append(time.perf_counter() - t)
med = {k: statistics.median(v) for k, v in times.items()}
print(f"{'one Solling run':<36} {'median ms':>10} {'min ms':>8}")
for k, v in times.items():
    print(f"{k:<36} {1e3 * med[k]:10.3f} {1e3 * min(v):8.3f}")
rust = med["Rust: prepare, run, long columns"] + med["table building (DataFrame of them)"]
print(f"threepg.run() / (Rust side + table building) = {med['threepg.run() (long DataFrame)'] / rust:.2f}")
array = med["threepg.run(output='array')"] / med["Rust: prepare, run, array"]
print(f"threepg.run(output='array') / Rust side = {array:.2f}")

n = int(os.environ.get("BENCH_RUNS", "100000"))
rounds = int(os.environ.get("BENCH_ROUNDS", "3"))
alpha = stand["parameters"].set_index("parameter").loc["alphaCx"].iloc[0]
rng = np.random.default_rng(1)
sets = pd.DataFrame({"alphaCx": alpha * rng.uniform(0.9, 1.1, n), "pFS20": rng.uniform(0.1, 0.2, n)})
exe = os.environ.get("THREEPG_BIN")
print(f"\n{n} runs, last-month biom_stem and dbh, all cores, {rounds} rounds side by side (medians)")
with tempfile.TemporaryDirectory() as tmp:
    f = os.path.join(tmp, "sets.csv")
    sets.to_csv(f, index=False, float_format="%.17g")
    out = os.path.join(tmp, "out.csv")
    for math in ("fast", "exact"):
        py, cli = [], []
        for _ in range(rounds):
            t = time.perf_counter()
            threepg.run_batch(stand, sets, variables=["biom_stem", "dbh"], math=math)
            py.append(time.perf_counter() - t)
            if exe:
                t = time.perf_counter()
                subprocess.run([exe, "run", case, "--parameter-sets", f, "--variables", "biom_stem,dbh", "--math", math,
                                "--output", out], check=True, capture_output=True)
                cli.append(time.perf_counter() - t)
        t_py = statistics.median(py)
        line = f"  --math {math:<5}  threepg.run_batch {t_py:6.2f} s ({n / t_py:8.0f} runs/s)"
        if cli:
            t_cli = statistics.median(cli)
            line += f"   threepg run --parameter-sets {t_cli:6.2f} s ({n / t_cli:8.0f} runs/s)   CLI/Python {t_cli / t_py:.2f}"
        print(line)
        sys.stdout.flush()
