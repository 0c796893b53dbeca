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

from learning import passing, required, seed_runs  # noqa: E402

import rlcli  # noqa: E402
import rlcli.errors  # noqa: E402
from rlcli import api  # noqa: E402
from rlcli.solvers.deep.driver import environment  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def model_of(tmp_path: Path, problem: dict[str, Any], solver: dict[str, Any]) -> Any:
    spec = tmp_path / "spec.yaml"
    spec.write_text(json.dumps({"problem": problem, "solver": solver}))
    return api.prepare(api.load(str(spec))).model


def dense(model: Any) -> np.ndarray:
    """P as a dense (|U|·|X|, |X|) array (a CSR row may repeat a successor: summed)."""
    P = np.zeros((model.n_actions * model.n_states, model.n_states))
    rows = np.repeat(np.arange(P.shape[0]), np.diff(model.P.indptr))
    np.add.at(P, (rows, model.P.indices), model.P.data)
    return P


def test_the_padded_table_is_the_samplers_own_rows() -> None:
    """Sampler.padded on ragged rows (3, 1 and 0 outcomes, the first not summing to 1): each
    row's outcomes in order, padded with its last one, cumulative probabilities normalized and
    ending at exactly 1, so a draw just below 1 lands on the row's last outcome."""
    from types import SimpleNamespace

    from rlcli.models import CSR
    from rlcli.sampler import Sampler

    P = CSR((3, 3), np.array([0, 3, 4, 4]), np.array([0, 1, 2, 2], np.int32),
            np.array([0.2, 0.3, 0.4999, 1.0]))
    model = SimpleNamespace(n_states=3, outcomes=None, P=P, R=np.zeros((1, 3)),
                            terminal=np.array([False, False, True]))
    successors, cdf = Sampler(model).padded()  # type: ignore[arg-type]
    np.testing.assert_array_equal(successors, [[0, 1, 2], [2, 2, 2], [0, 0, 0]])
    np.testing.assert_allclose(cdf[0], np.array([0.2, 0.5, 1.0]) / np.array([0.9999, 0.9999,
                                                                              1.0]), rtol=1e-6)
    assert cdf[0, -1] == 1.0 and (cdf[1] == 1.0).all() and (cdf[2] == 1.0).all()
    edge = np.nextafter(np.float32(1), np.float32(0))
    assert (cdf[0] <= edge).sum() == 2  # the third outcome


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
    P = dense(model)
    rng = np.random.default_rng(0)
    for u in range(model.n_actions):
        x = np.repeat(np.arange(n, dtype=float), draws)[:, None]
        state = env.begin(x)
        noise = jnp.asarray(rng.random((len(x), 1)), jnp.float32)
        action = jnp.full(len(x), u, jnp.int32)
        step = jax.jit(lambda s, a, w: env.advance(s, a, s.x, w)[1].next_obs)
        nxt = np.asarray(step(state, action, noise)).argmax(axis=1).reshape(n, draws)
        for s in range(n):
            freq = np.bincount(nxt[s], minlength=n) / draws
            p = P[u * n + s]
            assert np.all(np.abs(freq - p) <= 5 * np.sqrt(p * (1 - p) / draws) + 1e-12)


def test_the_finite_sampler_on_frozen_lake_pads_rows_and_ends_at_terminals(
        tmp_path: Path) -> None:
    """Frozen Lake's live rows have 3 outcomes each, its terminal states none (padded): from
    each live (state, input), 2·10^5 draws — including the largest float32 uniform below 1 — land
    on P's successors with its frequencies (5 standard errors), a transition into a hole or
    the goal terminates, and a start in a terminal state ends at once with reward 0."""
    model = model_of(tmp_path, {"kind": "gridworld", "preset": "frozen_lake_4x4"},
                     {"algorithm": "dqn", "steps": 10})
    jnp = jax.numpy
    env = environment(model, jax, None)
    n, draws = model.n_states, 200_000
    P = dense(model)
    live = np.flatnonzero(~model.terminal)
    rng = np.random.default_rng(1)
    step = jax.jit(lambda s, a, w: env.advance(s, a, s.x, w)[1])
    for u in range(model.n_actions):
        x = np.repeat(live.astype(float), draws)[:, None]
        w = rng.random((len(x), 1), dtype=np.float32)
        w[::draws] = np.nextafter(np.float32(1), np.float32(0))  # the edge draw
        t = step(env.begin(x), jnp.full(len(x), u, jnp.int32), jnp.asarray(w))
        nxt = np.asarray(t.next_obs).argmax(axis=1).reshape(len(live), draws)
        ended = np.asarray(t.terminated).reshape(len(live), draws)
        np.testing.assert_array_equal(ended, model.terminal[nxt])
        for i, s in enumerate(live):
            freq = np.bincount(nxt[i], minlength=n) / draws
            p = P[u * n + s]
            assert np.all(np.abs(freq - p) <= 5 * np.sqrt(p * (1 - p) / draws) + 1e-12)
    hole = float(np.flatnonzero(model.terminal)[0])
    t = step(env.begin(np.array([[hole]])), jnp.zeros(1, jnp.int32),
             jnp.asarray([[0.5]], jnp.float32))
    assert bool(t.terminated[0]) and float(t.reward[0]) == 0.0


def test_a_box_cut_into_levels_offers_the_grid_of_inputs(tmp_path: Path) -> None:
    model = model_of(tmp_path, {"kind": "pendulum"},
                     {"algorithm": "dqn", "steps": 10, "input_levels": 5})
    env = environment(model, jax, type("Settings", (), {"input_levels": 5})())
    np.testing.assert_allclose(env.choices[:, 0], [-2.0, -1.0, 0.0, 1.0, 2.0])
    assert env.n_actions == 5


def test_two_inputs_cut_into_levels_make_their_product(tmp_path: Path) -> None:
    """K levels of each of m inputs: the K^m points of the grid, the first input slowest."""
    from dataclasses import replace

    pendulum = model_of(tmp_path, {"kind": "pendulum"}, {"algorithm": "sac", "steps": 10})
    two = replace(pendulum, inputs=("a", "b"), input_low=np.array([-1.0, 0.0]),
                  input_high=np.array([1.0, 2.0]))
    grid = environment(two, jax, type("Settings", (), {"input_levels": 3})())
    np.testing.assert_allclose(grid.choices, [[a, b] for a in (-1, 0, 1) for b in (0, 1, 2)])


@pytest.mark.parametrize("problem, solver, key, message", [
    ({"kind": "gridworld", "preset": "frozen_lake_4x4"}, {"algorithm": "dqn", "input_levels": 3},
     "input_levels", "applies to a continuous system"),
    ({"kind": "gridworld", "preset": "frozen_lake_4x4"},
     {"algorithm": "dqn", "evaluation_episodes": 10}, "evaluation_episodes",
     "scored exactly"),
    ({"kind": "gymnasium", "id": "Pendulum-v1"}, {"algorithm": "dqn", "input_levels": 3},
     "input_levels", "a Gymnasium environment's actions are its own"),
    ({"kind": "gymnasium", "id": "CartPole-v1"}, {"algorithm": "dqn", "max_steps": 10},
     "max_steps", "problem.max_steps"),
    ({"kind": "cartpole"}, {"algorithm": "ppo", "log_std_init": -1.0}, "log_std_init",
     "discrete"),
    ({"kind": "pendulum"}, {"algorithm": "sac", "ent_coef": 0.1, "ent_coef_init": 0.5},
     "", "ent_coef_init is the start of a tuned temperature"),
])
def test_a_key_that_would_be_ignored_is_refused(tmp_path: Path, problem: dict[str, Any],
                                                solver: dict[str, Any], key: str,
                                                message: str) -> None:
    pytest.importorskip("gymnasium")
    spec = tmp_path / "spec.yaml"
    spec.write_text(json.dumps({"problem": problem, "solver": solver}))
    with pytest.raises(rlcli.errors.SpecError) as error:
        api.prepare(api.load(str(spec)))
    text = str(error.value)
    assert (f"solver.{key}" if key else "solver:") in text and message in text, text


@pytest.mark.learning
def test_ppo_learns_frozen_lake_with_a_network(tmp_path: Path) -> None:
    """ppo with `network:` on a finite MDP trains a network on one-hot states (the grid
    worlds' entropy bonus 0.05, 10^5 steps): seeds whose greedy policy, valued exactly, is
    worth ≥ 0.9 V*(p(x0)). benchmarks/robustness.py --seeds 48: 38 of 48 seeds (median 0.982
    of V* = 0.542, the worst 0.31; the same networks under AVX-512 and AVX2), so 10 failures
    in 48."""
    runs = seed_runs({"problem": {"kind": "gridworld", "preset": "frozen_lake_4x4",
                                  "discount": 0.99},
                      "solver": {"algorithm": "ppo", "network": {"hidden": [64, 64]},
                                 "steps": 100_000, "max_steps": 100}}, tmp_path, 16)
    passed, ratios = passing(runs, "optimality_ratio", 0.9)
    assert passed >= required(16, failures=10, measured=48), ratios


def test_ppo_with_a_network_gives_a_finite_mdps_result(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(json.dumps({
        "problem": {"kind": "gridworld", "preset": "frozen_lake_4x4", "discount": 0.99},
        "solver": {"algorithm": "ppo", "network": {"hidden": [16]}, "steps": 2048,
                   "max_steps": 100}}))
    result = json.loads(rlcli.solve(str(spec)).to_json())
    assert result["problem"] == "gridworld" and len(result["policy"]) == 16
    assert 0 <= result["optimality_ratio"] <= 1 + 1e-12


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
