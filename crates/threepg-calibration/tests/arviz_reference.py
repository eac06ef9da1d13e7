"""ArviZ's diagnostics of the draw sets that `tests/diagnostics.rs` writes, for it to compare with.

Usage: python arviz_reference.py DIR

DIR/cases.csv lists the cases (column `case`); DIR/<case>.csv holds the draws as
`threepg_calibration::Draws::to_csv` writes them (`chain,draw,<quantities...>,lp,<stats...>`).
Written for each case:

- <case>_arviz.csv (`quantity,statistic,value`): az.rhat, az.ess (bulk, tail, mean, quantile
  0.25), az.mcse (mean, sd), az.hdi of the pooled draws (0.94 and 0.8) and az.autocorr of the
  first chain at a few lags, every value as Python's repr;
- <case>_summary.csv: az.summary(round_to="none").to_csv(), and for the case `mixing` also with
  hdi_prob 0.8 and 0.999 (<case>_summary_80.csv, <case>_summary_999.csv);

and DIR/ppf.csv (`p,z`): scipy.stats.norm.ppf on a grid of probabilities. DIR/versions.csv
records the versions of arviz, numpy and scipy.
"""

import csv
import logging
import sys
import warnings
from pathlib import Path

import numpy as np
import scipy
from scipy import stats

warnings.filterwarnings("ignore")
import arviz as az  # noqa: E402  (after the filter: ArviZ warns on import about its refactor)

az._log.setLevel(logging.ERROR)  # its warnings on NaN draws and too few draws are expected here

LAGS = (1, 2, 5, 10)


def read_draws(path):
    """The quantities of a draws CSV as {name: array (chain, draw)}, in the file's order."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    names = header[2 : header.index("lp")]
    chains = {}
    for row in rows[1:]:
        chains.setdefault(int(row[0]), []).append([float(v) for v in row[2 : 2 + len(names)]])
    arrays = np.array([chains[c] for c in sorted(chains)], dtype=float)  # (chain, draw, quantity)
    return {name: np.ascontiguousarray(arrays[:, :, q]) for q, name in enumerate(names)}


def statistics(ary):
    """The diagnostics of one quantity (chain, draw), as (statistic, value) pairs."""
    out = [
        ("rhat", az.rhat(ary)),
        ("ess_bulk", az.ess(ary, method="bulk")),
        ("ess_tail", az.ess(ary, method="tail")),
        ("ess_mean", az.ess(ary, method="mean")),
        ("ess_q25", az.ess(ary, method="quantile", prob=0.25)),
        ("mcse_mean", az.mcse(ary, method="mean")),
        ("mcse_sd", az.mcse(ary, method="sd")),
    ]
    for prob, label in ((0.94, "hdi94"), (0.8, "hdi80")):
        lower, upper = az.hdi(ary.ravel(), hdi_prob=prob)
        out += [(f"{label}_lower", lower), (f"{label}_upper", upper)]
    acf = az.autocorr(ary[0])
    out += [(f"acf_{lag}", acf[lag]) for lag in LAGS if lag < len(acf)]
    return [(s, float(v)) for s, v in out]


def main(out):
    with open(out / "cases.csv", newline="") as f:
        cases = [row["case"] for row in csv.DictReader(f)]
    for case in cases:
        quantities = read_draws(out / f"{case}.csv")
        with open(out / f"{case}_arviz.csv", "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["quantity", "statistic", "value"])
            for name, ary in quantities.items():
                for stat, value in statistics(ary):
                    w.writerow([name, stat, repr(value)])
        dataset = az.convert_to_dataset(quantities)
        az.summary(dataset, round_to="none").to_csv(out / f"{case}_summary.csv")
        if case == "mixing":
            for prob, suffix in ((0.8, "80"), (0.999, "999")):
                az.summary(dataset, round_to="none", hdi_prob=prob).to_csv(out / f"{case}_summary_{suffix}.csv")
    p = np.concatenate(
        [
            [0.0, 1e-300, 1e-100, 1e-20, 1e-10, 1e-5, 0.001, 0.02425, 0.05, 0.075, 0.0749, 0.0751],
            np.linspace(0.01, 0.99, 99),
            [0.5, 0.925, 0.9249, 0.9251, 0.975, 0.999, 1 - 1e-10, 1 - 1e-15, 1.0],
        ]
    )
    with open(out / "ppf.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["p", "z"])
        for v in p:
            w.writerow([repr(float(v)), repr(float(stats.norm.ppf(v)))])
    with open(out / "versions.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["package", "version"])
        for package, version in (("arviz", az.__version__), ("numpy", np.__version__), ("scipy", scipy.__version__)):
            w.writerow([package, version])


if __name__ == "__main__":
    main(Path(sys.argv[1]))
