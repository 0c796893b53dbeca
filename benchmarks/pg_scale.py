"""Policy-gradient speed against a peer, in one run (not a test).

1. PPO on Frozen Lake 8×8 (slippery, γ = 0.99, 200-step time limit): rlcli's ``ppo``
   (``specs/learn_frozen_lake_8x8_ppo.yaml``: softmax policy, state-value table, compiled by
   nothing — numpy on batches of 64 parallel episodes) against Stable-Baselines3's PPO on
   Gymnasium's ``FrozenLake-v1`` with a one-hot observation wrapper and its default MLP
   (``benchmarks/pg_scale_sb3.py``), for the same number of environment steps and seeds. For
   both: wall time of the learning (rlcli: ``rlcli.solve`` end to end, model and exact scoring
   included; SB3: ``model.learn``, one torch thread), and the exact value at x0 of each final
   policy and of its greedy version against V* — SB3's policy evaluated by rlcli on the same
   model (the state and action maps are checked transition by transition first).
2. ``ppo`` on the double-integrator LQR (``specs/learn_lqr_reinforce.yaml``'s system) with 64
   parallel rollouts of 100 steps: environment steps per second, the median of several runs.

Needs the ``bench`` extra and Stable-Baselines3 (CPU torch):
    pip install torch==2.13.0 -e ".[bench]"   # SB3 needs torch; a CPU wheel is enough
    python benchmarks/pg_scale.py [--steps 500000] [--seeds 0 1 2] [--no-sb3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
SPEC = HERE.parent / "specs" / "learn_frozen_lake_8x8_ppo.yaml"
LQ_SPEC = HERE.parent / "specs" / "learn_lqr_reinforce.yaml"


def run_rlcli(steps: int, seed: int) -> dict[str, float]:
    import rlcli

    start = time.perf_counter()
    d = rlcli.solve(SPEC, overrides=[f"solver.steps={steps}"], seed=seed).to_dict()
    wall = time.perf_counter() - start
    return {"wall_time_s": wall, "value": d["policy_value"], "greedy_value": d["greedy_value"],
            "v_star": d["optimal_value"], "steps": d["steps"]}


def lq_rate(repeats: int) -> tuple[float, int]:
    """Median environment steps per second of ``ppo`` on the double integrator, 64 rollouts."""
    import rlcli

    rates = []
    steps = 0
    for i in range(repeats):
        start = time.perf_counter()
        d = rlcli.solve(LQ_SPEC, solver="ppo", seed=i,
                        overrides=["solver.episodes=6400", "solver.batch=64",
                                   "solver.max_steps=100", "solver.minibatch=2048"]).to_dict()
        rates.append(d["steps"] / (time.perf_counter() - start))
        steps = d["steps"]
    return statistics.median(rates), steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=500_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-sb3", action="store_true", help="rlcli only")
    args = parser.parse_args()

    rows = []
    for seed in args.seeds:
        r = run_rlcli(args.steps, seed)
        line = {"seed": seed, "rlcli": r}
        print(f"rlcli ppo seed {seed}: {r['steps']} steps in {r['wall_time_s']:.2f} s, "
              f"π {r['value'] / r['v_star']:.3f} V*, greedy {r['greedy_value'] / r['v_star']:.3f} "
              "V*", flush=True)
        if not args.no_sb3:
            import pg_scale_sb3 as sb3

            sb3.check_mapping()
            s = sb3.run_sb3(args.steps, seed)
            v, g = sb3.exact_value(s["probabilities"]), sb3.exact_greedy_value(s["greedy"])
            line["sb3"] = {"wall_time_s": s["wall_time_s"], "value": v, "greedy_value": g,
                           "steps": s["steps_run"]}
            print(f"SB3 PPO seed {seed}: {s['steps_run']} steps in {s['wall_time_s']:.1f} s, "
                  f"π {v / r['v_star']:.3f} V*, greedy {g / r['v_star']:.3f} V*", flush=True)
        rows.append(line)

    v_star = rows[0]["rlcli"]["v_star"]
    print(f"\nFrozen Lake 8x8, {args.steps:,} steps, seeds {args.seeds}, V*(x0) = {v_star:.4f}")
    print("| | wall time (median) | π_θ / V* (median) | greedy / V* (median) |")
    print("|---|---|---|---|")
    for who in ("rlcli", "sb3"):
        if who not in rows[0]:
            continue
        wall = statistics.median(r[who]["wall_time_s"] for r in rows)
        val = statistics.median(r[who]["value"] / v_star for r in rows)
        greedy = statistics.median(r[who]["greedy_value"] / v_star for r in rows)
        name = "rlcli `ppo`" if who == "rlcli" else "Stable-Baselines3 PPO"
        print(f"| {name} | {wall:.2f} s | {val:.3f} | {greedy:.3f} |")
    if "sb3" in rows[0]:
        ratio = np.median([r["sb3"]["wall_time_s"] / r["rlcli"]["wall_time_s"] for r in rows])
        print(f"\nSB3 / rlcli wall time: {ratio:.0f}x (median over the seeds)")
    rate, steps = lq_rate(args.repeats)
    print(f"\nppo on the double-integrator LQR, 64 rollouts of 100 steps ({steps:,} steps): "
          f"{rate:,.0f} environment steps/s (median of {args.repeats})")


if __name__ == "__main__":
    main()
