"""Reference designs, outputs and point estimates from Python SALib (>= 1.6), for tests/salib.rs.

Usage: python salib_reference.py OUT_DIR

With fixed seeds, builds SALib's Morris and Saltelli/Sobol designs on the Ishigami and Sobol-G
functions, evaluates them (two objectives per design: the test function and a second smooth
function, so that the Rust side analyses several output columns at once), analyses them with
SALib, and writes to OUT_DIR:

- cases.csv: case, method (morris|sobol), second_order (0|1)
- CASE_X.csv, CASE_Y.csv: design and outputs, no header, full precision (%.17g)
- CASE_morris.csv: objective, factor, mu, mu_star, sigma
- CASE_sobol.csv: objective, factor, S1, ST
- CASE_s2.csv: objective, i, j, S2 (i < j; second-order cases only)

If OUT_DIR already holds threepg_cases.csv (case, method, second_order, levels) with CASE_X.csv
and CASE_Y.csv written by threepg, SALib analyses those designs too (the other direction of the
exchange: threepg's designs in SALib's analysers) and they are listed in cases.csv as well.

Only point estimates are compared: the bootstrap intervals depend on NumPy's random numbers.
"""

import os
import sys

from importlib.metadata import version

import numpy as np
from SALib.analyze import morris as morris_analyze
from SALib.analyze import sobol as sobol_analyze
from SALib.sample import morris as morris_sample
from SALib.sample import sobol as sobol_sample
from SALib.test_functions import Ishigami, Sobol_G

SOBOL_G_A = np.array([0.0, 1.0, 4.5, 9.0, 99.0, 99.0, 99.0, 99.0])


def ishigami_problem():
    return {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}


def sobol_g_problem():
    return {"num_vars": 8, "names": [f"x{i + 1}" for i in range(8)], "bounds": [[0.0, 1.0]] * 8}


def ishigami_outputs(x):
    second = x[:, 0] * x[:, 1] ** 2 + np.exp(x[:, 2] / 4.0)
    return np.column_stack([Ishigami.evaluate(x), second])


def sobol_g_outputs(x):
    second = np.sum(np.arange(1, 9) * x, axis=1) + x[:, 0] * x[:, 1]
    return np.column_stack([Sobol_G.evaluate(x, a=SOBOL_G_A), second])


def write_matrix(path, m):
    np.savetxt(path, m, fmt="%.17g", delimiter=",")


def morris_case(out, cases, name, problem, outputs, n, levels, seed, optimal=None):
    x = morris_sample.sample(
        problem, n, num_levels=levels, optimal_trajectories=optimal, local_optimization=True, seed=seed
    )
    y = outputs(x)
    write_matrix(os.path.join(out, f"{name}_X.csv"), x)
    write_matrix(os.path.join(out, f"{name}_Y.csv"), y)
    morris_results(out, cases, name, problem, x, y, levels, seed)


def morris_results(out, cases, name, problem, x, y, levels, seed):
    with open(os.path.join(out, f"{name}_morris.csv"), "w") as f:
        f.write("objective,factor,mu,mu_star,sigma\n")
        for o in range(y.shape[1]):
            si = morris_analyze.analyze(problem, x, y[:, o].copy(), num_levels=levels, seed=seed)
            for j in range(problem["num_vars"]):
                f.write(f"{o},{j},{float(si['mu'][j])!r},{float(si['mu_star'][j])!r},{float(si['sigma'][j])!r}\n")
    cases.append((name, "morris", 0))


def sobol_case(out, cases, name, problem, outputs, n, second_order, seed):
    x = sobol_sample.sample(problem, n, calc_second_order=second_order, seed=seed)
    y = outputs(x)
    write_matrix(os.path.join(out, f"{name}_X.csv"), x)
    write_matrix(os.path.join(out, f"{name}_Y.csv"), y)
    sobol_results(out, cases, name, problem, y, second_order, seed)


def sobol_results(out, cases, name, problem, y, second_order, seed):
    first = open(os.path.join(out, f"{name}_sobol.csv"), "w")
    first.write("objective,factor,S1,ST\n")
    second = open(os.path.join(out, f"{name}_s2.csv"), "w") if second_order else None
    if second:
        second.write("objective,i,j,S2\n")
    for o in range(y.shape[1]):
        si = sobol_analyze.analyze(problem, y[:, o].copy(), calc_second_order=second_order, seed=seed)
        d = problem["num_vars"]
        for j in range(d):
            first.write(f"{o},{j},{float(si['S1'][j])!r},{float(si['ST'][j])!r}\n")
        if second:
            for i in range(d):
                for j in range(i + 1, d):
                    second.write(f"{o},{i},{j},{float(si['S2'][i, j])!r}\n")
    first.close()
    if second:
        second.close()
    cases.append((name, "sobol", int(second_order)))


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    found = version("SALib")
    if tuple(int(v) for v in found.split(".")[:2]) < (1, 6):
        sys.exit(f"SALib >= 1.6 needed, found {found}")
    cases = []
    morris_case(out, cases, "morris_ishigami", ishigami_problem(), ishigami_outputs, 100, 20, 11)
    morris_case(out, cases, "morris_ishigami_optimal", ishigami_problem(), ishigami_outputs, 60, 8, 3, optimal=12)
    morris_case(out, cases, "morris_sobol_g", sobol_g_problem(), sobol_g_outputs, 200, 4, 5)
    sobol_case(out, cases, "sobol_ishigami", ishigami_problem(), ishigami_outputs, 1024, True, 7)
    sobol_case(out, cases, "sobol_sobol_g", sobol_g_problem(), sobol_g_outputs, 512, False, 9)
    sobol_case(out, cases, "sobol_sobol_g_s2", sobol_g_problem(), sobol_g_outputs, 256, True, 13)
    threepg = os.path.join(out, "threepg_cases.csv")
    if os.path.exists(threepg):
        for line in open(threepg).read().split("\n")[1:]:
            if not line:
                continue
            name, method, second_order, levels = line.split(",")
            problem = ishigami_problem() if "ishigami" in name else sobol_g_problem()
            x = np.loadtxt(os.path.join(out, f"{name}_X.csv"), delimiter=",", ndmin=2)
            y = np.loadtxt(os.path.join(out, f"{name}_Y.csv"), delimiter=",", ndmin=2)
            if method == "morris":
                morris_results(out, cases, name, problem, x, y, int(levels), 1)
            else:
                sobol_results(out, cases, name, problem, y, second_order == "1", 1)
    with open(os.path.join(out, "cases.csv"), "w") as f:
        f.write("case,method,second_order\n")
        for c in cases:
            f.write(f"{c[0]},{c[1]},{c[2]}\n")


if __name__ == "__main__":
    main()
