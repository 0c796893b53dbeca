"""Tabular Q-learning throughput, side by side with the Gymnasium loop in one run (not a test).

Frozen Lake 8×8 (slippery), Q-learning with ε = 0.1, α = 0.1, γ = 0.99 and Gymnasium's time limit
of 200 steps, measured in Q-learning updates (environment steps) per second:
  - the loop a user writes against Gymnasium: ``gymnasium.make("FrozenLake-v1",
    map_name="8x8")``, ``env.step`` and a numpy update per step;
  - rlcli's ``q_learning`` (the compiled kernel of ``rlcli.solvers.tabular.kernels``, through
    ``rlcli.solve`` end to end: model, learning, exact comparison) with 1 seed, and with 32
    seeds in one call (aggregate rate), in threads over the cores and on one thread;
  - the options considered for rlcli's inner loop: the same kernel run by the Python
    interpreter (what rlcli falls back to without numba), and plain numpy vectorized over
    seeds (one array operation per step for all seeds, through rlcli's ``Sampler``).
The one-time cost of a learner — importing numba and loading its cached machine code in a
fresh process — is reported apart (the first run on a machine also compiles, once).

Every rate is the median of several runs. Needs the ``bench`` extra (gymnasium):
    pip install -e ".[bench]"; python benchmarks/tabular_throughput.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

ALPHA, GAMMA, EPSILON, TIME_LIMIT = 0.1, 0.99, 0.1, 200


def median_rate(fn, steps: int, repeats: int) -> float:
    """Median of ``steps / seconds`` over ``repeats`` runs of ``fn()``."""
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates)


def gymnasium_loop(steps: int, seed: int = 0) -> None:
    """What a user writes: ε-greedy Q-learning over ``env.step``, updates in numpy."""
    import gymnasium as gym

    # slippery; FrozenLake-v1 keeps its 4×4 limit of 100 steps unless told (FrozenLake8x8-v1: 200)
    env = gym.make("FrozenLake-v1", map_name="8x8", max_episode_steps=TIME_LIMIT)
    rng = np.random.default_rng(seed)
    Q = np.zeros((env.observation_space.n, env.action_space.n))
    x, _ = env.reset(seed=seed)
    for _ in range(steps):
        u = int(rng.integers(4)) if rng.random() < EPSILON else int(np.argmax(Q[x]))
        y, r, terminated, truncated, _ = env.step(u)
        target = r if terminated else r + GAMMA * Q[y].max()
        Q[x, u] += ALPHA * (target - Q[x, u])
        x = y
        if terminated or truncated:
            x, _ = env.reset()
    env.close()


def rlcli_spec(steps: int, seeds: int) -> dict:
    return {"problem": {"kind": "gridworld", "preset": "frozen_lake_8x8", "discount": GAMMA},
            "solver": {"algorithm": "q_learning", "steps": steps, "seeds": seeds,
                       "max_steps": TIME_LIMIT, "alpha": ALPHA,
                       "exploration": {"kind": "epsilon_greedy", "epsilon": EPSILON}}}


def rlcli_solve(steps: int, seeds: int, threads: bool = True) -> None:
    """``rlcli.solve`` end to end; ``threads=False`` runs the seeds one after another."""
    import rlcli
    from rlcli.solvers.tabular import driver

    cores = driver.cores
    if not threads:
        driver.cores = lambda: 1  # type: ignore[assignment]
    try:
        rlcli.solve(rlcli_spec(steps, seeds))
    finally:
        driver.cores = cores  # type: ignore[assignment]


def without_numba(steps: int) -> float:
    """Updates per second of rlcli's kernel run by the Python interpreter: the fallback when
    numba cannot be imported (a fresh process with numba blocked; timed inside it)."""
    code = ("import sys, time; sys.modules['numba'] = None; import rlcli; "
            f"spec = {rlcli_spec(steps, 1)!r}; t = time.perf_counter(); rlcli.solve(spec); "
            f"print({steps} / (time.perf_counter() - t))")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(out.stdout)


def numpy_vectorized(steps: int, seeds: int) -> None:
    """Q-learning for ``seeds`` learners at once, one array operation per step for all of them."""
    from rlcli.api import build_model, load
    from rlcli.sampler import Sampler, sample_initial

    model = build_model(load(rlcli_spec(steps, seeds)))
    sampler = Sampler(model)
    rng = np.random.default_rng(0)
    n, m = model.n_states, model.n_actions
    Q = np.zeros((seeds, n, m))
    k = np.arange(seeds)
    x = sample_initial(model, seeds, rng)
    t = np.zeros(seeds, np.int64)
    for _ in range(steps):
        q = Q[k, x]
        ties = q == q.max(axis=1, keepdims=True)
        greedy = np.argmax(ties * rng.random((seeds, m)), axis=1)  # random tie-breaking
        u = np.where(rng.random(seeds) < EPSILON, rng.integers(m, size=seeds), greedy)
        y, r, terminated = sampler.step(x, u, rng)
        target = r + np.where(terminated, 0.0, GAMMA * Q[k, y].max(axis=1))
        Q[k, x, u] += ALPHA * (target - Q[k, x, u])
        t += 1
        end = terminated | (t >= TIME_LIMIT)
        x = np.where(end, sample_initial(model, seeds, rng), y)
        t[end] = 0


def one_time_cost(repeats: int) -> tuple[float, float]:
    """Fresh-process wall time of a tiny exact solve and of a tiny q_learning solve."""
    def run(algorithm: str) -> float:
        code = ("import rlcli; rlcli.solve({'problem': {'kind': 'gridworld', 'preset': "
                f"'frozen_lake_8x8'}}, 'solver': {{'algorithm': '{algorithm}'"
                + (", 'steps': 100" if algorithm == "q_learning" else "") + "}})")
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], check=True)
            times.append(time.perf_counter() - start)
        return statistics.median(times)

    run("q_learning")  # compiles on a machine that has not run a learner yet
    return run("modified_policy_iteration"), run("q_learning")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    reps = args.repeats

    gym_steps, one_steps, many_steps, seeds = 100_000, 4_000_000, 1_000_000, 32
    rlcli_solve(1000, 1)  # load (or compile) the kernel before timing
    rows = [("Gymnasium loop (`env.step` + numpy update), 1 seed",
             median_rate(lambda: gymnasium_loop(gym_steps), gym_steps, reps))]
    rows.append(("rlcli `q_learning`, 1 seed",
                 median_rate(lambda: rlcli_solve(one_steps, 1), one_steps, reps)))
    rows.append((f"rlcli `q_learning`, {seeds} seeds in one call (aggregate)",
                 median_rate(lambda: rlcli_solve(many_steps, seeds), many_steps * seeds, reps)))
    rows.append((f"rlcli `q_learning`, {seeds} seeds in one call, one thread (aggregate)",
                 median_rate(lambda: rlcli_solve(many_steps, seeds, threads=False),
                             many_steps * seeds, reps)))
    rows.append(("option: the same kernel without numba (plain Python), 1 seed",
                 statistics.median(without_numba(20_000) for _ in range(max(1, reps // 2)))))
    rows.append((f"option: numpy vectorized over {seeds} seeds (aggregate)",
                 median_rate(lambda: numpy_vectorized(20_000, seeds), 20_000 * seeds, reps)))
    rows.append(("option: numpy vectorized, 1 seed",
                 median_rate(lambda: numpy_vectorized(20_000, 1), 20_000, reps)))
    base = rows[0][1]
    print("| Q-learning on Frozen Lake 8×8 | updates / s | vs Gymnasium loop |")
    print("|---|---:|---:|")
    for name, rate in rows:
        print(f"| {name} | {rate:,.0f} | {rate / base:.1f}× |", flush=True)
    print(f"\n{seeds} seeds in threads vs 1 seed: {rows[2][1] / rows[1][1]:.2f}×; "
          f"vs {seeds} seeds on one thread: {rows[2][1] / rows[3][1]:.2f}×")
    exact, learner = one_time_cost(max(3, reps))
    print()
    print("| fresh process, tiny problem | wall time |\n|---|---:|")
    print(f"| exact solve (`modified_policy_iteration`) | {exact:.2f} s |")
    print(f"| `q_learning`, 100 steps (numba import + cached kernel load) | {learner:.2f} s |")


if __name__ == "__main__":
    main()
