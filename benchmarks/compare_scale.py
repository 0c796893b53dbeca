"""`rlcli compare` on its three executors: the same study sequentially, on the process pool and
on a local Ray instance (not a test).

The study: the seven tabular learners (monte_carlo, sarsa, expected_sarsa, q_learning,
double_q_learning, sarsa_lambda, q_lambda) × N seeds (default 16: 112 trials) on
specs/learn_frozen_lake_q_learning.yaml (Frozen Lake 4×4, slippery) with
``solver.episodes=60000``, which makes each trial ~0.3 s on a 2-core machine (0.27–0.31 s,
measured one by one in a warm process). Each is timed by the comparison's own ``wall_time_s``:
from its trials to their outcomes, without the statistics, which cost the same on any backend.

  - sequential: ``compare(plan, backend="process", jobs=1)``, in this (warm) process;
  - process pool: ``backend="process", jobs=2``, workers forked from this warm process;
  - Ray: in a fresh process each repeat, as ``--backend ray`` starts it (``num_cpus=2``, quiet):
    the start-up (``ray.init``) alone, then the study on the new instance ("cold": Ray starts
    its workers, which import rlcli and load the learners' compiled kernels), the same study
    again on the same instance ("warm"), and ``ray.shutdown``.

Reported: the medians over ``--repeats``; the speed-ups over sequential; the mean solve time of
a trial on each executor (its result's own ``wall_time_s``) and the time its slots spent beyond
the solves, per trial ((slots × wall − Σ solve times) / trials: writing the result's JSON, moving
it to the parent, dispatch, start-up, slots idle at the end; the sequential row is rlcli's own
share, the rest the executor's); Ray's overhead per trial, (Ray wall − pool wall) / trials, warm
and cold; and `--backend ray` end to end (start-up + cold study + shutdown). On a small noisy
machine a difference of two walls can even come out negative; the slot time is steadier.

Each result carries its per-episode learning curve, ~4 MB of JSON at 60000 episodes, which both
the pool and Ray move back to the parent: most of Ray's overhead per trial here (at 300 episodes,
~25 kB a result, a warm Ray spends ~5 ms a trial beyond the solves, as the pool does).

Before timing, this process runs every learner once, so the sequential and pool runs do not pay
the kernels' loading (~1 s) and the first run on a machine does not pay their compilation.
Needs the ``ray`` extra:
    pip install -e ".[ray]"; python benchmarks/compare_scale.py [--seeds 16] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "specs" / "learn_frozen_lake_q_learning.yaml"
LEARNERS = ["monte_carlo", "sarsa", "expected_sarsa", "q_learning", "double_q_learning",
            "sarsa_lambda", "q_lambda"]
EPISODES = 60_000


def plan_of(seeds: int, episodes: int):
    from rlcli.compare.study import from_arguments

    return from_arguments([SPEC], LEARNERS, [], [f"solver.episodes={episodes}"], seeds)


def timed_compare(plan, backend: str, jobs: int) -> tuple[float, float]:
    """The comparison's run time (its ``wall_time_s``) and the sum of its trials' own solve
    times (each result's ``wall_time_s``); every trial must have succeeded."""
    from rlcli.compare.session import compare

    result = compare(plan, backend=backend, jobs=jobs)
    bad = [o for o in result.outcomes if o.status != "ok"]
    if bad:
        raise SystemExit(f"{backend} (jobs={jobs}): {len(bad)} trial(s) did not succeed: "
                         f"{bad[0].status} {bad[0].error}")
    solves = sum(json.loads(o.result)["wall_time_s"] for o in result.outcomes if o.result)
    return result.wall_time_s, solves


def ray_child(seeds: int, episodes: int, jobs: int) -> None:
    """One Ray measurement in this fresh process; prints its times as JSON."""
    import ray

    from rlcli.compare import ray_backend

    plan = plan_of(seeds, episodes)
    start = time.perf_counter()
    ray_backend._start(ray, jobs, None)  # exactly what --backend ray does
    init = time.perf_counter() - start
    cold, cold_solves = timed_compare(plan, "ray", jobs)  # reuses the instance just started
    warm, warm_solves = timed_compare(plan, "ray", jobs)
    start = time.perf_counter()
    ray.shutdown()
    shutdown = time.perf_counter() - start
    print(json.dumps({"init_s": init, "cold_s": cold, "warm_s": warm, "shutdown_s": shutdown,
                      "cold_solves_s": cold_solves, "warm_solves_s": warm_solves}))


def measure_ray(seeds: int, episodes: int, jobs: int) -> dict[str, float]:
    out = subprocess.run([sys.executable, __file__, "--ray-child", "--seeds", str(seeds),
                          "--episodes", str(episodes), "--jobs", str(jobs)],
                         check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def warm_up(episodes: int) -> None:
    """Every learner once in this process: its kernels compiled (first run on a machine) and
    loaded, before anything is timed."""
    from rlcli.compare.runner import execute

    for trial in plan_of(1, min(episodes, 1000)).trials:
        execute(trial)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=16, help="seeds per learner (default 16)")
    parser.add_argument("--episodes", type=int, default=EPISODES,
                        help=f"solver.episodes per trial (default {EPISODES}: ~0.3 s a trial)")
    parser.add_argument("--jobs", type=int, default=2, help="pool workers and Ray CPUs")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--output", type=Path, help="write the measurements here as JSON")
    parser.add_argument("--ray-child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.ray_child:
        ray_child(args.seeds, args.episodes, args.jobs)
        return

    ray_version = metadata.version("ray")  # not imported here: the pool forks this process

    plan = plan_of(args.seeds, args.episodes)
    trials = len(plan.trials)
    warm_up(args.episodes)
    print(f"{len(LEARNERS)} learners × {args.seeds} seeds = {trials} trials, "
          f"solver.episodes={args.episodes}, jobs={args.jobs}, Ray {ray_version}; "
          f"medians of {args.repeats}", flush=True)
    names = ("sequential", "pool", "ray_init", "ray_cold", "ray_warm", "ray_shutdown",
             "sequential_solves", "pool_solves", "ray_cold_solves", "ray_warm_solves")
    runs: dict[str, list[float]] = {f"{name}_s": [] for name in names}
    for r in range(args.repeats):
        for name, jobs in (("sequential", 1), ("pool", args.jobs)):
            wall, solves = timed_compare(plan, "process", jobs)
            runs[f"{name}_s"].append(wall)
            runs[f"{name}_solves_s"].append(solves)
        on_ray = measure_ray(args.seeds, args.episodes, args.jobs)
        for key, value in on_ray.items():
            runs[f"ray_{key}"].append(value)
        print(f"  repeat {r + 1}: " + ", ".join(f"{k} {v[-1]:.2f}" for k, v in runs.items()),
              flush=True)

    m = {k: statistics.median(v) for k, v in runs.items()}
    seq, pool = m["sequential_s"], m["pool_s"]
    end_to_end = m["ray_init_s"] + m["ray_cold_s"] + m["ray_shutdown_s"]
    print()
    # Per trial, what an executor's slots spent beyond the solves themselves: (slots × wall −
    # Σ solve times) / trials. Robust to the machine's speed of the moment, unlike a difference
    # of two walls; it includes any slot left idle at the end.
    def idle(wall: float, solves: float, slots: int) -> str:
        return f"{(slots * wall - solves) / trials * 1e3:.1f} ms"

    print("| executor | wall time | speed-up over sequential | mean solve | "
          "slot time beyond the solves, per trial |")
    print("|---|---:|---:|---:|---:|")
    rows = [("sequential (jobs=1)", seq, m["sequential_solves_s"], 1),
            (f"process pool (jobs={args.jobs})", pool, m["pool_solves_s"], args.jobs),
            (f"Ray local, warm instance (num_cpus={args.jobs})", m["ray_warm_s"],
             m["ray_warm_solves_s"], args.jobs),
            ("Ray local, first study on a new instance", m["ray_cold_s"],
             m["ray_cold_solves_s"], args.jobs)]
    for label, wall, solves, slots in rows:
        print(f"| {label} | {wall:.2f} s | {seq / wall:.2f}× | {solves / trials * 1e3:.0f} ms | "
              f"{idle(wall, solves, slots)} |")
    print(f"| `--backend ray` end to end (start-up + first study + shutdown) | "
          f"{end_to_end:.2f} s | {seq / end_to_end:.2f}× | | |")
    overhead_warm = (m["ray_warm_s"] - pool) / trials
    overhead_cold = (m["ray_cold_s"] - pool) / trials
    print()
    print(f"Ray start-up (ray.init, num_cpus={args.jobs}): {m['ray_init_s']:.2f} s; "
          f"ray.shutdown: {m['ray_shutdown_s']:.2f} s")
    print(f"Ray's overhead per trial over the pool, (Ray wall − pool wall) / trials: "
          f"{overhead_warm * 1e3:+.1f} ms warm, {overhead_cold * 1e3:+.1f} ms on a new instance "
          f"(its workers' start-up spread over {trials} trials)")
    if args.output:
        report = {"trials": trials, "seeds": args.seeds, "episodes": args.episodes,
                  "learners": LEARNERS, "jobs": args.jobs, "repeats": args.repeats,
                  "ray_version": ray_version, "runs": runs, "medians": m,
                  "speedup_pool": seq / pool, "speedup_ray_warm": seq / m["ray_warm_s"],
                  "speedup_ray_end_to_end": seq / end_to_end,
                  "ray_end_to_end_s": end_to_end,
                  "ray_overhead_per_task_warm_s": overhead_warm,
                  "ray_overhead_per_task_cold_s": overhead_cold,
                  "slot_time_beyond_solves_per_task_s": {
                      name: (slots * wall - solves) / trials
                      for name, (_, wall, solves, slots) in zip(
                          ("sequential", "pool", "ray_warm", "ray_cold"), rows, strict=True)}}
        args.output.write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
