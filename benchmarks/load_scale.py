"""Loading big tabular specs (not a test): Jack's car rental written out in full.

Sutton & Barto (2018) Example 4.2 at ``--cars`` cars per location (20: 441 states, 11 actions,
every one of the 441 × 11 × 441 = 2,139,291 transition probabilities written out), generated in
a temporary directory as

  - ``inline.yaml``: the ``transitions`` form, state -> action -> {next: probability}, with
    r(x, u) as ``rewards`` (65 MB of YAML at 20 cars);
  - ``files.yaml``: the same model with ``transition_matrices: {file: P.npy}`` and
    ``rewards: {file: R.npy}`` beside it;

and a dense random model of ``--dense-states`` states and one action (10^6 entries at 1000)
given as ``P.npy`` and ``R.csv``.

It runs ``rlcli validate`` (read, check and build the model) of each in a fresh process — the
inline spec with libyaml's C composer and with the pure-Python one (``RLCLI_PURE_YAML=1``) —
and ``rlcli solve --quiet`` of the file forms, and prints the wall time, the CPU time and the
peak memory (maximum resident set size) of each: a Markdown table.

    PYTHONPATH=. python benchmarks/load_scale.py [--cars 20] [--dense-states 1000]
        [--repeats 1] [--keep DIR] [--skip-pure] [--generate-only]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

RENT, MOVE_COST = 10.0, 2.0
REQUESTS, RETURNS = (3.0, 4.0), (3.0, 2.0)
MAX_MOVE = 5


def poisson(lam: float, k: int) -> np.ndarray:
    """P(N = 0..k-1) and, last, P(N ≥ k): a distribution over 0..k."""
    pmf = np.array([math.exp(-lam) * lam**i / math.factorial(i) for i in range(k)])
    return np.append(pmf, max(0.0, 1.0 - pmf.sum()))


def location(
    cars: int, available: int, requests: float, returns: float
) -> tuple[np.ndarray, float]:
    """Distribution of a location's cars at the end of the day, and the expected rentals."""
    dist = np.zeros(cars + 1)
    rented = 0.0
    for req, p_req in enumerate(poisson(requests, available)):
        rented += p_req * req  # requests beyond the cars on hand are lumped at `available`
        left = available - req
        ret = poisson(returns, cars - left)  # returns beyond the capacity are lumped at `cars`
        dist[left : cars + 1] += p_req * ret
    return dist, rented


def jack(cars: int) -> tuple[list[str], list[str], np.ndarray, np.ndarray]:
    """States ``s{n1}_{n2}``, actions ``move{a:+d}`` (cars moved from location 1 to 2 overnight,
    clipped to the cars there), P of shape (|U|, |X|, |X|) and r of shape (|X|, |U|)."""
    side = cars + 1
    states = [f"s{a}_{b}" for a in range(side) for b in range(side)]
    moves = list(range(-MAX_MOVE, MAX_MOVE + 1))
    actions = [f"move{a:+d}" for a in moves]
    P = np.zeros((len(moves), side * side, side * side))
    R = np.zeros((side * side, len(moves)))
    cache: dict[tuple[int, int], tuple[np.ndarray, float]] = {}
    for j, a in enumerate(moves):
        for n1 in range(side):
            for n2 in range(side):
                moved = min(a, n1) if a >= 0 else -min(-a, n2)
                c1, c2 = min(n1 - moved, cars), min(n2 + moved, cars)
                for loc, c in ((0, c1), (1, c2)):
                    if (loc, c) not in cache:
                        cache[loc, c] = location(cars, c, REQUESTS[loc], RETURNS[loc])
                (d1, r1), (d2, r2) = cache[0, c1], cache[1, c2]
                x = n1 * side + n2
                P[j, x] = np.outer(d1, d2).ravel()
                R[x, j] = RENT * (r1 + r2) - MOVE_COST * abs(moved)
    P /= P.sum(axis=2, keepdims=True)  # exact to rounding: the sums are checked to 1e-9
    return states, actions, P, R


def header(states: list[str], actions: list[str]) -> str:
    return (
        "name: jacks-car-rental\n"
        "problem:\n"
        "  kind: tabular\n"
        f"  states: [{', '.join(states)}]\n"
        f"  actions: [{', '.join(actions)}]\n"
        "  discount: 0.9\n"
    )


def write_inline(
    path: Path, states: list[str], actions: list[str], P: np.ndarray, R: np.ndarray
) -> int:
    """The ``transitions`` form with every probability written out; returns the entry count."""
    count = 0
    with path.open("w", encoding="utf-8") as f:
        f.write(header(states, actions))
        f.write("  transitions:\n")
        for x, s in enumerate(states):
            f.write(f"    {s}:\n")
            for u, a in enumerate(actions):
                row = P[u, x]
                cols = np.flatnonzero(row)
                count += len(cols)
                f.write(f"      {a}: {{")
                f.write(
                    ", ".join(
                        f"{states[y]}: {p!r}"
                        for y, p in zip(cols.tolist(), row[cols].tolist(), strict=True)
                    )
                )
                f.write("}\n")
        f.write("  rewards:\n")
        for x, s in enumerate(states):
            f.write(
                f"    {s}: {{{', '.join(f'{a}: {r!r}' for a, r in zip(actions, R[x].tolist(), strict=True))}}}\n"
            )
        f.write("solver: {algorithm: policy_iteration}\n")
    return count


def write_files(
    path: Path, states: list[str], actions: list[str], P: np.ndarray, R: np.ndarray
) -> None:
    """The same model with its arrays beside the spec, as .npy files."""
    np.save(path.parent / "P.npy", P)
    np.save(path.parent / "R.npy", R)
    path.write_text(
        header(states, actions)
        + "  transition_matrices: {file: P.npy}\n"
        + "  rewards: {file: R.npy}\n"
        + "solver: {algorithm: policy_iteration}\n",
        encoding="utf-8",
    )


def dense(states: int, actions: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A random MDP with every transition possible: P (|U|, |X|, |X|) and r (|X|, |U|)."""
    rng = np.random.default_rng(seed)
    P = rng.random((actions, states, states))
    P /= P.sum(axis=2, keepdims=True)
    return P, rng.uniform(-1.0, 1.0, (states, actions))


_MEASURE = """
import json, resource, subprocess, sys, time
start = time.perf_counter()
done = subprocess.run(sys.argv[1:], capture_output=True, text=True)
wall = time.perf_counter() - start
use = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"rc": done.returncode, "wall": wall, "cpu": use.ru_utime + use.ru_stime,
                  "peak": use.ru_maxrss / 1024, "stderr": done.stderr[-2000:]}))
"""


def measure(command: list[str], env: dict[str, str], repeats: int) -> tuple[float, float, float]:
    """Median wall time (s), median CPU time (s) and the largest peak resident memory (MiB) of
    ``command``, each run in a fresh process of its own."""
    walls, cpus, peaks = [], [], []
    for _ in range(repeats):
        out = subprocess.run(
            [sys.executable, "-c", _MEASURE, *command], env=env, capture_output=True, text=True
        )
        run = json.loads(out.stdout)
        if run["rc"] not in (0, 3):
            sys.exit(f"{' '.join(command)} failed ({run['rc']}):\n{run['stderr']}")
        walls.append(run["wall"])
        cpus.append(run["cpu"])
        peaks.append(run["peak"])
    return statistics.median(walls), statistics.median(cpus), max(peaks)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cars", type=int, default=20, help="cars per location (default 20)")
    parser.add_argument(
        "--dense-states",
        type=int,
        default=1000,
        help="states of the dense random model given as files (default 1000)",
    )
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--keep", type=Path, help="write the specs here and keep them")
    parser.add_argument("--skip-pure", action="store_true", help="skip the pure-Python composer")
    parser.add_argument("--generate-only", action="store_true")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        where = args.keep or Path(tmp)
        where.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        states, actions, P, R = jack(args.cars)
        inline, files = where / "inline.yaml", where / "files.yaml"
        entries = write_inline(inline, states, actions, P, R)
        write_files(files, states, actions, P, R)
        n = args.dense_states
        big = where / "dense" / "dense.yaml"
        big.parent.mkdir(exist_ok=True)
        P1, R1 = dense(n, 1)
        np.save(big.parent / "P.npy", P1)
        np.savetxt(big.parent / "R.csv", R1, delimiter=",")
        big.write_text(
            f"name: dense-{n}\nproblem:\n  kind: tabular\n  states: {n}\n  actions: 1\n"
            "  discount: 0.9\n  transition_matrices: {file: P.npy}\n  rewards: {file: R.csv}\n"
            "solver: {algorithm: value_iteration}\n",
            encoding="utf-8",
        )
        print(
            f"Jack's car rental, {args.cars} cars: {len(states)} states, {len(actions)} actions, "
            f"{entries:,} transition entries; inline.yaml {inline.stat().st_size / 2**20:.1f} MiB, "
            f"P.npy {(where / 'P.npy').stat().st_size / 2**20:.1f} MiB. Dense random model: "
            f"{n} states, 1 action, {n * n:,} entries in P.npy "
            f"(generated in {time.perf_counter() - start:.1f} s)"
        )
        if args.generate_only:
            return
        rlcli = [sys.executable, "-m", "rlcli.cli"]
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
        env.pop("RLCLI_PURE_YAML", None)
        pure = {**env, "RLCLI_PURE_YAML": "1"}
        jack_name = f"Jack's car rental ({entries / 1e6:.1f}M entries)"
        cases = [(f"{jack_name}, inline YAML, libyaml composer", "validate", inline, env)]
        if not args.skip_pure:
            cases.append(
                (f"{jack_name}, inline YAML, pure-Python composer", "validate", inline, pure)
            )
        cases += [
            (f"{jack_name}, `{{file: P.npy}}` + `{{file: R.npy}}`", "validate", files, env),
            (f"{jack_name}, `{{file: P.npy}}` + `{{file: R.npy}}`", "solve", files, env),
            (f"dense {n}×{n} ({n * n / 1e6:g}M entries), `P.npy` + `R.csv`", "validate", big, env),
            (f"dense {n}×{n} ({n * n / 1e6:g}M entries), `P.npy` + `R.csv`", "solve", big, env),
        ]
        print(f"\nmedians of {args.repeats} run(s), each in a fresh process\n")
        print("| spec | command | wall time | CPU time | peak memory |\n|---|---|---:|---:|---:|")
        for label, command, spec, case_env in cases:
            extra = ["--quiet"] if command == "solve" else []
            wall, cpu, peak = measure([*rlcli, command, *extra, str(spec)], case_env, args.repeats)
            print(
                f"| {label} | `rlcli {command}` | {wall:.1f} s | {cpu:.1f} s | {peak:,.0f} MiB |",
                flush=True,
            )


if __name__ == "__main__":
    main()
