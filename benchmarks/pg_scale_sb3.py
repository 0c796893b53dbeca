"""The Stable-Baselines3 side of the policy-gradient benchmark: SB3's PPO on Frozen Lake 8×8.

SB3 PPO (``MlpPolicy``, all of SB3's defaults: n_steps 2048, batch 64, 10 epochs, γ 0.99,
GAE λ 0.95, clip 0.2, lr 3e-4) learns Gymnasium's ``FrozenLake-v1`` 8×8 slippery with a time
limit of 200 steps (that of ``FrozenLake8x8-v1``; note that ``gymnasium.make("FrozenLake-v1",
map_name="8x8")`` alone keeps the 4×4 registration's limit of 100), the integer state given to
the network as a one-hot vector of length 64. Only ``model.learn`` is timed (the construction
apart), on one torch thread.

The final policy π(u | x) is read off the network for each of the 64 states and scored exactly
on rlcli's own model of the same MDP (``specs/frozen_lake_8x8.yaml``, preset
``frozen_lake_8x8``, γ = 0.99): V^π(x0) by rlcli's policy evaluation, beside V*(x0) by value
iteration. ``check_mapping`` verifies that rlcli's states and actions line up with Gymnasium's
(state = row·8 + col; actions left, down, right, up) transition for transition.

Needs gymnasium, torch (CPU) and stable-baselines3:
    pip install torch==2.13.0 stable-baselines3      # torch 2.13.0+cpu from this machine's disk
    python benchmarks/pg_scale_sb3.py [--steps 200000] [--seeds 0 1 2] [--threads 1] [--curve]
"""

from __future__ import annotations

import argparse
import functools
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

SPEC = Path(__file__).resolve().parent.parent / "specs" / "frozen_lake_8x8.yaml"
GAMMA = 0.99
TIME_LIMIT = 200  # FrozenLake8x8-v1's max_episode_steps
N_STATES, N_ACTIONS = 64, 4
GYM_ACTIONS = ("left", "down", "right", "up")  # FrozenLake-v1's action order


def make_env(max_episode_steps: int = TIME_LIMIT) -> Any:
    """``FrozenLake-v1`` 8×8 slippery with a 200-step time limit, one-hot float32 observations."""
    import gymnasium as gym

    class OneHot(gym.ObservationWrapper):
        """The integer state as a float32 one-hot vector of length ``n``."""

        def __init__(self, env: Any):
            super().__init__(env)
            self.n = int(env.observation_space.n)
            self.observation_space = gym.spaces.Box(0.0, 1.0, (self.n,), np.float32)

        def observation(self, observation: Any) -> np.ndarray:
            out = np.zeros(self.n, np.float32)
            out[int(observation)] = 1.0
            return out

    env = gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True,
                   max_episode_steps=max_episode_steps)
    return OneHot(env)


def policy_probabilities(model: Any) -> np.ndarray:
    """π(u | x) of an SB3 policy for each of the 64 states, (64, 4) in Gymnasium's order."""
    import torch

    obs = torch.eye(N_STATES, dtype=torch.float32, device=model.policy.device)
    with torch.no_grad():
        probs = model.policy.get_distribution(obs).distribution.probs
    return probs.cpu().numpy().astype(np.float64)


@functools.cache
def rlcli_model() -> Any:
    """rlcli's FiniteMDP of ``specs/frozen_lake_8x8.yaml`` with γ = 0.99."""
    from rlcli import api  # rlcli exports only solve; load and build_model live in rlcli.api

    return api.build_model(api.load(SPEC, overrides=[f"problem.discount={GAMMA}"]))


@functools.cache
def _index_maps() -> tuple[np.ndarray, np.ndarray]:
    """(gym state of each rlcli state, gym action of each rlcli action)."""
    model = rlcli_model()
    states = np.array([int(name) for name in model.states])  # rlcli names cells "row·8+col"
    actions = np.array([GYM_ACTIONS.index(name) for name in model.actions])
    return states, actions


def check_mapping() -> None:
    """Raise ``AssertionError`` unless rlcli's model is Gymnasium's FrozenLake 8×8 slippery under
    the index maps: p(· | x, u), r(x, u), terminal states and p(x0), for every state and action."""
    env = make_env().unwrapped
    model = rlcli_model()
    gs, ga = _index_maps()
    assert sorted(gs.tolist()) == list(range(N_STATES)), "states are not a permutation"
    assert sorted(ga.tolist()) == list(range(N_ACTIONS)), "actions are not a permutation"
    inverse = np.empty(N_STATES, np.int64)
    inverse[gs] = np.arange(N_STATES)  # rlcli index of each gym state
    P = model.P.dense()  # (|U|·|X|, |X|), row u·|X| + x
    tiles = env.desc.ravel()
    for i in range(model.n_states):
        s = gs[i]
        gym_terminal = tiles[s] in (b"H", b"G")
        assert bool(model.terminal[i]) == gym_terminal, f"terminal differs at state {s}"
        for j in range(model.n_actions):
            row = P[j * model.n_states + i]
            expected = np.zeros(N_STATES)
            reward = 0.0
            if not gym_terminal:  # gym's terminal rows self-loop; rlcli's are empty (value 0)
                for prob, nxt, r, _ in env.P[s][ga[j]]:
                    expected[inverse[nxt]] += prob
                    reward += prob * r
            if not np.allclose(row, expected, atol=1e-12, rtol=0):
                raise AssertionError(f"p(. | {s}, {GYM_ACTIONS[ga[j]]}) differs: "
                                     f"rlcli {row.nonzero()} gym {expected.nonzero()}")
            if abs(model.R[j, i] - reward) > 1e-12:
                raise AssertionError(f"r({s}, {GYM_ACTIONS[ga[j]]}) differs: "
                                     f"{model.R[j, i]} vs {reward}")
    initial = np.zeros(N_STATES)
    initial[inverse] = env.initial_state_distrib
    assert np.allclose(model.initial, initial), "p(x0) differs"
    assert model.discount == GAMMA and model.horizon is None


def to_rlcli(probabilities_gym_order: np.ndarray) -> np.ndarray:
    """(64, 4) π in Gymnasium's order → rlcli's (|X|, |U|), rows of terminal states zero."""
    model = rlcli_model()
    gs, ga = _index_maps()
    p = np.asarray(probabilities_gym_order, np.float64)
    assert p.shape == (N_STATES, N_ACTIONS)
    pi = p[np.ix_(gs, ga)]
    pi = pi / pi.sum(axis=1, keepdims=True)  # float32 softmax rows sum to 1 ± 1e-7
    pi[model.terminal] = 0.0
    return pi


def exact_value(probabilities_gym_order: np.ndarray) -> float:
    """V^π(x0) = p(x0)·V^π of π (Gymnasium's order, (64, 4)), exactly, on rlcli's model."""
    from rlcli.solvers.evaluation import policy_values, start_value

    model = rlcli_model()
    value = start_value(model, policy_values(model, to_rlcli(probabilities_gym_order)))
    assert value is not None
    return value


def greedy_probabilities(greedy: np.ndarray) -> np.ndarray:
    """The one-hot (64, 4) policy of one action per state (Gymnasium's order)."""
    return np.eye(N_ACTIONS)[np.asarray(greedy, np.int64)]


def exact_greedy_value(greedy: np.ndarray) -> float:
    """V^μ(x0) of the deterministic policy μ (Gymnasium action per Gymnasium state)."""
    return exact_value(greedy_probabilities(greedy))


@functools.cache
def optimal_value() -> float:
    """V*(x0) at γ = 0.99 by rlcli's value iteration on the spec."""
    import rlcli

    result = rlcli.solve(SPEC, solver="value_iteration", overrides=[f"problem.discount={GAMMA}"])
    return float(result.finite.initial @ np.asarray(result.solution.values))


def run_sb3(total_steps: int, seed: int, *, threads: int = 1,
            curve: bool = False) -> dict[str, Any]:
    """Train SB3 PPO for ``total_steps`` environment steps; time only ``model.learn``.

    Returns wall_time_s (``learn``), setup_s (environment and PPO construction), probabilities
    ((64, 4), Gymnasium's order), greedy ((64,) argmax), steps (asked) and steps_run (SB3 runs
    whole rollouts of 2048, so ``ceil(total_steps / 2048)·2048``). With ``curve``, also the
    exact V^π(x0) and greedy V^μ(x0) after each rollout's update, with the learn time spent
    by then (the time of these evaluations subtracted from every timing).
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    # One thread, like rlcli's one-process run (torch would otherwise use every core).
    torch.set_num_threads(threads)
    start = time.perf_counter()
    env = make_env()
    model = PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0)
    setup = time.perf_counter() - start

    class Curve(BaseCallback):
        """Exact values after each update: at the start of the next rollout and at the end."""

        def __init__(self) -> None:
            super().__init__()
            self.rows: list[dict[str, float]] = []
            self.spent = 0.0  # seconds of these evaluations, not SB3's
            self.t0 = 0.0

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def _record(self) -> None:
            t = time.perf_counter()
            if self.num_timesteps > 0:
                probs = policy_probabilities(self.model)
                self.rows.append({
                    "steps": int(self.num_timesteps),
                    "learn_s": t - self.t0 - self.spent,
                    "value": exact_value(probs),
                    "greedy_value": exact_greedy_value(probs.argmax(axis=1)),
                })
            self.spent += time.perf_counter() - t

        def _on_rollout_start(self) -> None:
            self._record()

        def _on_training_end(self) -> None:
            self._record()

        def _on_step(self) -> bool:
            return True

    callback = Curve() if curve else None
    start = time.perf_counter()
    model.learn(total_timesteps=total_steps, callback=callback)
    wall = time.perf_counter() - start - (callback.spent if callback else 0.0)
    probs = policy_probabilities(model)
    out: dict[str, Any] = {
        "wall_time_s": wall,
        "setup_s": setup,
        "probabilities": probs,
        "greedy": probs.argmax(axis=1).astype(np.int64),
        "steps": total_steps,
        "steps_run": int(model.num_timesteps),
    }
    if callback is not None:
        out["curve"] = callback.rows
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--curve", action="store_true",
                        help="exact values after every update (JSON lines to --out)")
    parser.add_argument("--out", type=Path, default=None, help="append one JSON line per run")
    args = parser.parse_args()

    import gymnasium
    import stable_baselines3
    import torch

    check_mapping()
    v_star = optimal_value()
    print(f"sb3 {stable_baselines3.__version__}, torch {torch.__version__}, gymnasium "
          f"{gymnasium.__version__}; mapping checked; V*(x0) = {v_star:.6f} (gamma {GAMMA})")
    for seed in args.seeds:
        r = run_sb3(args.steps, seed, threads=args.threads, curve=args.curve)
        v, g = exact_value(r["probabilities"]), exact_greedy_value(r["greedy"])
        print(f"seed {seed}: {r['steps_run']} steps, learn {r['wall_time_s']:.1f} s "
              f"({r['steps_run'] / r['wall_time_s']:.0f} steps/s), setup {r['setup_s']:.2f} s, "
              f"V^pi(x0) = {v:.4f} ({v / v_star:.3f} V*), greedy {g:.4f} ({g / v_star:.3f} V*)",
              flush=True)
        if args.out is not None:
            row = {"seed": seed, "threads": args.threads, "v_star": v_star, "value": v,
                   "greedy_value": g, **{k: r[k] for k in ("wall_time_s", "setup_s", "steps",
                                                           "steps_run")},
                   "greedy": r["greedy"].tolist(), "probabilities": r["probabilities"].tolist(),
                   "curve": r.get("curve")}
            with args.out.open("a") as f:
                f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
