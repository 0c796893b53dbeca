"""Exact DP at scale, side by side with its peers in one run (not a test).

For random sparse MDPs (|U| = 4, 5 successors, rewards in [0, 1)) at 10^4, 10^5 and 10^6 states:
  - one Bellman sweep of rlcli (Q = R + γPV, max over actions) against a bare scipy.sparse CSR
    matvec P @ V of the same matrix (the floor any sweep has to pay);
  - rlcli's default solver (modified policy iteration, certified ‖V − V*‖∞ ≤ tol) against
    QuantEcon's DiscreteDP modified policy iteration (same k = 20 evaluation sweeps, same
    epsilon) on the same MDP, at γ = 0.95 and 0.99, tol = 1e-6; the answers are compared too;
and the end-to-end CLI start-up: `rlcli solve specs/frozen_lake_4x4.yaml` against
`python -c "import numpy, pydantic, rich, typer, yaml"`.

Every time is the median of several runs (the machine is small and noisy). Needs the `bench`
extra (quantecon):  pip install -e ".[bench]"; python benchmarks/dp_scale.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from rlcli.api import build_model, load
from rlcli.solvers import modified_policy_iteration as mpi
from rlcli.solvers.base import Task
from rlcli.solvers.kernels import Bellman

ROOT = Path(__file__).resolve().parent.parent


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def random_model(n: int, gamma: float):
    spec = {
        "problem": {
            "kind": "random",
            "states": n,
            "actions": 4,
            "successors": 5,
            "discount": gamma,
        },
        "solver": {"algorithm": "modified_policy_iteration"},
    }
    return build_model(load(spec))


def quantecon_ddp(model):
    """The same MDP in QuantEcon's state-action-pair form (rows sorted by state, then action)."""
    from quantecon.markov import DiscreteDP

    n, m = model.n_states, model.n_actions
    s_indices = np.repeat(np.arange(n), m)
    a_indices = np.tile(np.arange(m), n)
    rows = a_indices * n + s_indices  # our action-major row of each (x, u) pair
    Q = model.P.scipy()[rows]
    R = model.R[a_indices, s_indices]
    return DiscreteDP(R, Q, model.discount, s_indices, a_indices)


def sweep_row(n: int, repeats: int) -> dict:
    model = random_model(n, 0.95)
    B = Bellman(model)
    V = np.random.default_rng(1).random(n) * 10  # a realistic vector: zeros would be cache-friendly
    P = model.P.scipy()
    B.backup(V)
    return {
        "states": n,
        "matvec_s": median_time(lambda: P @ V, repeats),
        "sweep_s": median_time(lambda: B.backup(V), repeats),
    }


def solve_row(n: int, gamma: float, tol: float, repeats: int) -> dict:
    model = random_model(n, gamma)
    config = mpi.Config(algorithm="modified_policy_iteration", tolerance=tol)
    rng = np.random.default_rng(0)
    ours = mpi.solve(model, config, Task(rng))
    ddp = quantecon_ddp(model)
    theirs = ddp.solve(method="modified_policy_iteration", epsilon=tol, k=20)
    return {
        "states": n,
        "gamma": gamma,
        "rlcli_s": median_time(lambda: mpi.solve(model, config, Task(rng)), repeats),
        "quantecon_s": median_time(
            lambda: ddp.solve(method="modified_policy_iteration", epsilon=tol, k=20), repeats
        ),
        "rlcli_bound": ours.error_bound,
        "rlcli_iterations": ours.iterations,
        "quantecon_iterations": theirs.num_iter,
        "max_abs_difference": float(np.abs(ours.values - theirs.v).max()),
    }


def startup_row(repeats: int) -> dict:
    """Interleaved runs (the three commands in turn), with bytecode caching on as for a user."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    rlcli = str(Path(sys.executable).with_name("rlcli"))
    commands = {
        "imports_s": [sys.executable, "-c", "import numpy, pydantic, rich, typer, yaml"],
        "typer_floor_s": [sys.executable, str(ROOT / "benchmarks" / "typer_floor.py"), "solve",
                          "specs/frozen_lake_4x4.yaml"],
        "rlcli_solve_s": [rlcli, "solve", "specs/frozen_lake_4x4.yaml"],
    }
    times: dict[str, list[float]] = {k: [] for k in commands}
    for _ in range(repeats + 1):  # the first round writes the bytecode caches
        for key, cmd in commands.items():
            start = time.perf_counter()
            subprocess.run(cmd, check=True, cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
            times[key].append(time.perf_counter() - start)
    return {k: statistics.median(v[1:]) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="10^4 and 10^5 states only")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    sizes = [10_000, 100_000] if args.quick else [10_000, 100_000, 1_000_000]
    tol = 1e-6

    quantecon_ddp(random_model(100, 0.95)).solve(
        method="modified_policy_iteration", k=20
    )  # JIT warm-up

    print("| states | bare CSR matvec | rlcli Bellman sweep | ratio |")
    print("|---:|---:|---:|---:|")
    for n in sizes:
        r = sweep_row(n, args.repeats)
        print(
            f"| {n:,} | {r['matvec_s'] * 1e3:.2f} ms | {r['sweep_s'] * 1e3:.2f} ms | "
            f"{r['sweep_s'] / r['matvec_s']:.2f}× |",
            flush=True,
        )
    print()
    print(
        "| states | γ | QuantEcon MPI | rlcli default (MPI) | speed-up | rlcli certified bound | "
        "iterations (rlcli / QuantEcon) | max |ΔV| |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n in sizes:
        for gamma in (0.95, 0.99):
            r = solve_row(n, gamma, tol, max(1, args.repeats - 2) if n >= 10**6 else args.repeats)
            print(
                f"| {n:,} | {gamma} | {r['quantecon_s']:.3f} s | {r['rlcli_s']:.3f} s | "
                f"{r['quantecon_s'] / r['rlcli_s']:.2f}× | {r['rlcli_bound']:.1e} | "
                f"{r['rlcli_iterations']} / {r['quantecon_iterations']} | "
                f"{r['max_abs_difference']:.1e} |",
                flush=True,
            )
    print()
    r = startup_row(max(15, args.repeats))
    base = r["imports_s"]
    print("| command | median | vs imports |\n|---|---:|---:|")
    print(f'| `python -c "import numpy, pydantic, rich, typer, yaml"` | {base:.3f} s | 1.00× |')
    print(f"| an empty Typer app with `solve`'s options that imports numpy "
          f"(`benchmarks/typer_floor.py`) | {r['typer_floor_s']:.3f} s | "
          f"{r['typer_floor_s'] / base:.2f}× |")
    print(f"| `rlcli solve specs/frozen_lake_4x4.yaml` | {r['rlcli_solve_s']:.3f} s | "
          f"{r['rlcli_solve_s'] / base:.2f}× |")

if __name__ == "__main__":
    main()
