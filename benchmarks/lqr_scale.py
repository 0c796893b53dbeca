"""LQR at scale, side by side with scipy in one run (not a test).

  - Infinite horizon, n = 200 states, m = 100 inputs (random A with spectral radius 1.05, so
    some modes are unstable; random B; Q = I, R = I): scipy.linalg.solve_discrete_are alone,
    against rlcli's ``riccati`` solver on the built model (the same DARE, plus the gain, the
    residual check, the closed-loop eigenvalues, the forward pass and the JSON-ready report),
    and against ``rlcli.solve`` end to end (spec validation with the Q/R definiteness checks and
    the PBH stabilizability and detectability tests, build, solve).
  - Finite horizon, N = 10^4 stages of a 4-state, 2-input system: the backward Riccati recursion
    (3.101)–(3.102) alone, rlcli's ``riccati`` solver (recursion, forward pass, report, and the
    stationary gain with ‖K_k − K‖ per stage), and ``rlcli.solve`` end to end.

BLAS is pinned to one thread, as the CLI does. Every time is the median of several runs, the
methods of a table interleaved within each round so that a drifting machine load affects them
alike.
    python benchmarks/lqr_scale.py [--repeats 5]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

import rlcli  # noqa: E402
from rlcli.api import build_model, load  # noqa: E402
from rlcli.solvers import lq_kernels as lq  # noqa: E402
from rlcli.solvers import riccati  # noqa: E402
from rlcli.solvers.base import Task  # noqa: E402


def median_times(fns: dict[str, Callable[[], Any]], repeats: int) -> dict[str, float]:
    """Median wall time of each function, running them in turn within each of ``repeats`` rounds."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(t) for name, t in times.items()}


def infinite_spec(n: int, m: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 1.05 / np.abs(np.linalg.eigvals(A)).max()
    B = rng.standard_normal((n, m))
    return {
        "problem": {
            "kind": "lqr",
            "A": A.tolist(),
            "B": B.tolist(),
            "Q": np.eye(n).tolist(),
            "R": np.eye(m).tolist(),
            "x0": np.ones(n).tolist(),
        }
    }


def finite_spec(N: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    n, m = 4, 2
    A = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    return {
        "problem": {
            "kind": "lqr",
            "A": A.tolist(),
            "B": B.tolist(),
            "Q": np.eye(n).tolist(),
            "R": np.eye(m).tolist(),
            "x0": np.ones(n).tolist(),
            "horizon": N,
        }
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    from scipy.linalg import solve_discrete_are

    n, m = 200, 100
    spec = infinite_spec(n, m)
    model = build_model(load(spec))
    config = riccati.Config(algorithm="riccati")
    rng = np.random.default_rng(0)
    t = median_times(
        {
            "scipy": lambda: solve_discrete_are(model.A, model.B, model.Q, model.R),
            "solver": lambda: riccati.solve(model, config, Task(rng)),
            "e2e": lambda: rlcli.solve(spec),
        },
        args.repeats,
    )
    scipy_s, solver_s, e2e_s = t["scipy"], t["solver"], t["e2e"]
    P_scipy = solve_discrete_are(model.A, model.B, model.Q, model.R)
    P = riccati.solve(model, config, Task(rng)).values
    agree = float(np.abs(P - P_scipy).max() / np.abs(P_scipy).max())

    N = 10_000
    fspec = finite_spec(N)
    fmodel = build_model(load(fspec))
    t = median_times(
        {
            "recursion": lambda: lq.riccati_recursion(fmodel),
            "solver": lambda: riccati.solve(fmodel, config, Task(rng)),
            "e2e": lambda: rlcli.solve(fspec),
        },
        args.repeats,
    )
    recursion_s, fsolver_s, fe2e_s = t["recursion"], t["solver"], t["e2e"]

    print(f"Medians of {args.repeats} interleaved runs, one BLAS thread.\n")
    print("| infinite horizon, n = 200, m = 100 | time | ratio to scipy |")
    print("|---|---:|---:|")
    print(f"| `scipy.linalg.solve_discrete_are` alone | {scipy_s:.3f} s | 1.00 |")
    print(
        f"| rlcli `riccati` solver (DARE + K + checks + report) | {solver_s:.3f} s | "
        f"{solver_s / scipy_s:.2f} |"
    )
    print(
        f"| `rlcli.solve` end to end (validate, PBH tests, build, solve) | {e2e_s:.3f} s | "
        f"{e2e_s / scipy_s:.2f} |"
    )
    print(f"\nrlcli's P agrees with scipy's to {agree:.1e} (relative, max-norm).\n")
    print("| finite horizon, N = 10^4, n = 4, m = 2 | time |")
    print("|---|---:|")
    print(f"| backward Riccati recursion (3.101)–(3.102) | {recursion_s:.3f} s |")
    print(
        f"| rlcli `riccati` solver (recursion, forward pass, stationary K, report) | "
        f"{fsolver_s:.3f} s |"
    )
    print(f"| `rlcli.solve` end to end | {fe2e_s:.3f} s |")


if __name__ == "__main__":
    main()
