"""The deep learners' environments (rlcli.solvers.deep.environment) beyond the continuous systems:
a finite MDP sampled inside the compiled loop, a Gymnasium simulator stepped on the host, an
input box cut into levels — and the learners on them, scored as every learner is."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

jax = pytest.importorskip("jax")

import rlcli  # noqa: E402
from rlcli import api  # noqa: E402
from rlcli.solvers.deep.driver import environment  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def model_of(tmp_path: Path, problem: dict[str, Any], solver: dict[str, Any]) -> Any:
    spec = tmp_path / "spec.yaml"
    spec.write_text(json.dumps({"problem": problem, "solver": solver}))
    return api.prepare(api.load(str(spec))).model


def test_the_finite_sampler_draws_the_rows_of_p(tmp_path: Path) -> None:
    """Next states sampled by the compiled inverse CDF, 10^5 draws from each (state, input)
    of a random MDP with 4 successors a row: every empirical frequency within 5 standard
    errors √(p(1 − p)/n) of p (a miss somewhere among the 80 cells has probability < 10⁻⁴)."""
    model = model_of(tmp_path, {"kind": "random", "states": 10, "actions": 2,
                                "successors": 4, "discount": 0.9},
                     {"algorithm": "dqn", "steps": 10})
    jnp = jax.numpy
    env = environment(model, jax, None)
    n, draws = model.n_states, 100_000
    P = np.zeros((model.n_actions * n, n))
    rows = np.repeat(np.arange(P.shape[0]), np.diff(model.P.indptr))
    np.add.at(P, (rows, model.P.indices), model.P.data)  # a row may repeat a successor
    rng = np.random.default_rng(0)
    for u in range(model.n_actions):
        x = np.repeat(np.arange(n, dtype=float), draws)[:, None]
        state = env.reset(x)
        noise = jnp.asarray(rng.random((len(x), 1)), jnp.float32)
        action = jnp.full(len(x), u, jnp.int32)
        step = jax.jit(lambda s, a, w: env.step(s, a, s.x, w)[1].next_obs)
        nxt = np.asarray(step(state, action, noise)).argmax(axis=1).reshape(n, draws)
        for s in range(n):
            freq = np.bincount(nxt[s], minlength=n) / draws
            p = P[u * n + s]
            assert np.all(np.abs(freq - p) <= 5 * np.sqrt(p * (1 - p) / draws) + 1e-12)


def test_a_box_cut_into_levels_offers_the_grid_of_inputs(tmp_path: Path) -> None:
    model = model_of(tmp_path, {"kind": "pendulum"},
                     {"algorithm": "dqn", "steps": 10, "input_levels": 5})
    env = environment(model, jax, type("Settings", (), {"input_levels": 5})())
    np.testing.assert_allclose(env.choices[:, 0], [-2.0, -1.0, 0.0, 1.0, 2.0])
    assert env.n_actions == 5


def test_ppo_learns_frozen_lake_with_a_network(tmp_path: Path) -> None:
    """ppo with `network:` on a finite MDP trains a network on one-hot states; its greedy
    policy, valued exactly, is worth ≥ 0.9 V*(p(x0)) for each seed (measured 0.98 and 0.99
    of V* = 0.542 at 10^5 steps, about 10 s a seed)."""
    spec = tmp_path / "spec.yaml"
    spec.write_text(json.dumps({
        "problem": {"kind": "gridworld", "preset": "frozen_lake_4x4", "discount": 0.99},
        "solver": {"algorithm": "ppo", "network": {"hidden": [64, 64]}, "steps": 100_000,
                   "max_steps": 100, "seeds": 2}}))
    result = json.loads(rlcli.solve(str(spec)).to_json())
    ratios = [r["optimality_ratio"] for r in result["seeds"]["runs"]]
    assert all(r >= 0.9 for r in ratios), ratios
    assert result["problem"] == "gridworld" and len(result["policy"]) == 16


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_ppo_trains_on_a_gymnasium_simulator(tmp_path: Path) -> None:
    """A Gymnasium environment without a model runs through the same compiled loop, stepped on
    the host; the result's network then runs in `rlcli simulate` on that environment. (A
    smoke-sized budget: learning is what the built-in cart-pole tests.)"""
    pytest.importorskip("gymnasium")
    spec = tmp_path / "spec.yaml"
    spec.write_text(json.dumps({"problem": {"kind": "gymnasium", "id": "CartPole-v1"},
                                "solver": {"algorithm": "ppo", "steps": 2048}}))
    result = rlcli.solve(str(spec))
    data = json.loads(result.to_json())
    assert data["steps"] == 2048 and data["network"]["head"] == "logits"
    assert data["evaluation"]["episodes"] == 100
    out = tmp_path / "result.json"
    result.write(out)
    simulated = api.simulate(str(spec), policy=str(out), episodes=100)
    assert json.loads(simulated.to_json())["mean_return"] == data["evaluation"]["mean_return"]
