"""DQN (rlcli/solvers/deep/dqn.py): the double and plain targets, the Huber and squared losses
and the minibatch loss of (3.126) against hand computations on a tiny batch, the ε schedule,
the Polyak target update, the step-size schedules, the tuned defaults, and the issue's targets
as counts over seeds (tests/learning.py): it balances the cart-pole and solves Frozen Lake 4×4."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rlcli.schedules import LinearSchedule

pytest.importorskip("jax")

from learning import passing, required, seed_runs

import rlcli
from rlcli.errors import SpecError
from rlcli.solvers.deep import compiled, dqn, replay, runtime
from rlcli.solvers.deep.settings import tuned

jax, jnp, _ = runtime.modules("test")
SPECS = Path(__file__).resolve().parent.parent / "specs"


def test_double_and_plain_targets_by_hand() -> None:
    online_next = np.array([[2.0, 1.0], [0.0, 1.0]])   # the online net picks u* = 0, 1
    target_next = np.array([[1.0, 2.0], [1.0, 0.0]])   # the target's max is at 1, 0
    reward, terminated = np.array([0.5, 1.0]), np.array([False, False])
    # double: y = r + γ Q⁻(x', argmax Q(x', ·)) = [0.5 + 0.9·1, 1 + 0.9·0]
    y = dqn.td_target(np, online_next, target_next, reward, terminated, 0.9, True)
    np.testing.assert_allclose(y, [1.4, 1.0])
    # plain: y = r + γ max Q⁻(x', ·) = [0.5 + 0.9·2, 1 + 0.9·1]
    y = dqn.td_target(np, online_next, target_next, reward, terminated, 0.9, False)
    np.testing.assert_allclose(y, [2.3, 1.9])
    # a termination bootstraps from 0
    y = dqn.td_target(np, online_next, target_next, reward, np.array([True, False]), 0.9, False)
    np.testing.assert_allclose(y, [0.5, 1.9])


def test_losses_by_hand() -> None:
    q, y = np.array([1.0, 0.0, 3.0]), np.array([1.5, -2.0, 3.0])  # d = y − q = 0.5, −2, 0
    # Huber (δ = 1): 0.5·0.25 = 0.125, |−2| − 0.5 = 1.5, 0 → mean 1.625 / 3
    np.testing.assert_allclose(dqn.regression_loss(np, q, y, "huber"), 1.625 / 3)
    # squared (3.126): 0.25 + 4 + 0 → mean 4.25 / 3
    np.testing.assert_allclose(dqn.regression_loss(np, q, y, "squared"), 4.25 / 3)


def tiny_batch() -> tuple[Any, Any, replay.Replay]:
    """One linear layer per network: Q(x) = x (identity), Q⁻(x) = (x₂, x₁) (swapped)."""
    online = [(jnp.eye(2), jnp.zeros(2))]
    target = [(jnp.array([[0.0, 1.0], [1.0, 0.0]]), jnp.zeros(2))]
    batch = replay.Replay(jnp.array([[1.0, 2.0], [3.0, 1.0]]), jnp.array([1, 0]),
                          jnp.array([0.5, 1.0]), jnp.array([[2.0, 1.0], [0.0, 1.0]]),
                          jnp.array([False, False]), jnp.int32(2), jnp.int32(0))
    return online, target, batch


@pytest.mark.parametrize(("double", "kind", "expected"), [
    # Q(x, u) taken = [x₁[1], x₂[0]] = [2, 3]. Q(x') = [[2, 1], [0, 1]] picks u* = [0, 1];
    # Q⁻(x') = [[1, 2], [1, 0]]. Double: y = [0.5 + 0.9·1, 1 + 0.9·0] = [1.4, 1.0],
    # d = [−0.6, −2]: Huber [0.18, 1.5], squared [0.36, 4]. Plain: y = [0.5 + 0.9·2,
    # 1 + 0.9·1] = [2.3, 1.9], d = [0.3, −1.1]: Huber [0.045, 0.6], squared [0.09, 1.21].
    (True, "huber", (0.18 + 1.5) / 2), (True, "squared", (0.36 + 4.0) / 2),
    (False, "huber", (0.045 + 0.6) / 2), (False, "squared", (0.09 + 1.21) / 2)])
def test_minibatch_loss_by_hand(double: bool, kind: str, expected: float) -> None:
    online, target, batch = tiny_batch()
    loss = dqn.dqn_loss(jnp, online, target, batch, 0.9, double, kind, "relu")
    np.testing.assert_allclose(float(loss), expected, rtol=1e-6)  # float32


def test_epsilon_schedule() -> None:
    def eps(t: float, fraction: float = 0.1) -> float:
        return float(dqn.epsilon(np, t, 1000, fraction, 1.0, 0.05))

    assert eps(0) == 1.0
    np.testing.assert_allclose(eps(50), 0.525)   # halfway through the first 10 % of 1000
    np.testing.assert_allclose(eps(100), 0.05)
    np.testing.assert_allclose(eps(900), 0.05)   # constant after the fall
    np.testing.assert_allclose(eps(0, fraction=0.0), 0.05)
    assert float(jax.jit(lambda t: dqn.epsilon(jnp, t, 1000, 0.1, 1.0, 0.05))(25.0)) == \
        pytest.approx(0.7625)


def test_polyak_update() -> None:
    online = [(jnp.ones((2, 2)), jnp.full(2, 4.0))]
    target = [(jnp.zeros((2, 2)), jnp.zeros(2))]
    soft = compiled.polyak(jax, 0.25, online, target)
    np.testing.assert_allclose(np.asarray(soft[0][0]), 0.25)
    np.testing.assert_allclose(np.asarray(soft[0][1]), 1.0)
    copied = compiled.polyak(jax, 1.0, online, target)[0]
    np.testing.assert_array_equal(copied[0], online[0][0])
    np.testing.assert_array_equal(copied[1], online[0][1])


def test_tuned_defaults_fill_only_what_the_spec_leaves_out() -> None:
    config = dqn.Config(algorithm="dqn", batch_size=32)
    filled = tuned(config, dqn.TUNED, "cartpole")
    assert filled.batch_size == 32  # given: kept
    # the cart-pole default: CleanRL's dqn_jax.py arguments, the step size annealed to 0
    assert (filled.steps, filled.train_frequency, filled.gradient_steps,
            filled.target_update_interval, filled.learning_starts, filled.buffer_size) == \
        (500_000, 10, 1, 500, 10_000, 10_000)
    assert (filled.double, filled.loss, filled.max_grad_norm) == (False, "squared", None)
    assert filled.network.hidden == [120, 84] and filled.network.activation == "relu"
    # validated as the spec's own settings are (before, the table's dict went in unchecked)
    lr = filled.learning_rate
    assert (lr.kind, lr.start, lr.end) == ("linear", 2.5e-4, 0.0)
    # the Zoo's acrobot entry
    acrobot = tuned(config, dqn.TUNED, "acrobot")
    assert (acrobot.learning_rate.value, acrobot.train_frequency, acrobot.gradient_steps) == \
        (6.3e-4, 4, 4)
    assert acrobot.network.hidden == [256, 256]
    # the Zoo's cart-pole entry stays on record (not a default)
    assert (dqn.ZOO_CARTPOLE["learning_rate"], dqn.ZOO_CARTPOLE["train_frequency"]) == \
        (2.3e-3, 256)
    assert tuned(config, dqn.TUNED, "pendulum") == config  # no entry: SB3's defaults


def test_learning_rate_schedules() -> None:
    # linear to 0 over 4 updates: α_j = α₀(1 − j/4)
    np.testing.assert_allclose(
        compiled.step_sizes(LinearSchedule(kind="linear", start=1.0, end=0.0), 4),
        [1.0, 0.75, 0.5, 0.25])
    np.testing.assert_allclose(compiled.step_sizes(0.5, 3), [0.5, 0.5, 0.5])
    config = dqn.Config(algorithm="dqn", learning_rate=2e-3)  # a number: a constant schedule
    np.testing.assert_allclose(compiled.step_sizes(config.learning_rate, 2), [2e-3, 2e-3])
    with pytest.raises(ValueError, match="learning_rate"):
        dqn.Config(algorithm="dqn", learning_rate=0.0)
    with pytest.raises(ValueError, match="learning_rate"):
        dqn.Config(algorithm="dqn", learning_rate={"kind": "linear", "start": 1e-3, "end": -1})
    # rounds that end with updates: 5 rounds of 50 with learning_starts 100 → rounds 3, 4, 5
    assert dqn.learning_rounds(5, 50, 100) == 3
    assert dqn.learning_rounds(5, 50, 0) == 5


def test_a_step_size_schedule_reaches_the_compiled_loop() -> None:
    """An annealed α trains a different network from the constant one, and is seeded."""
    base = {"seed": 3, "problem": {"kind": "cartpole"},
            "solver": {"algorithm": "dqn", "steps": 600, "learning_starts": 100,
                       "train_frequency": 50, "gradient_steps": 5, "batch_size": 16,
                       "network": {"hidden": [8], "activation": "relu"},
                       "evaluation_episodes": 5}}
    annealed = {**base, "solver": {**base["solver"], "learning_rate":
                                   {"kind": "linear", "start": 1e-3, "end": 0.0}}}
    a, b = rlcli.solve(annealed), rlcli.solve(annealed)
    assert a.solution.extras["network"] == b.solution.extras["network"]
    constant = rlcli.solve({**base, "solver": {**base["solver"], "learning_rate": 1e-3}})
    assert a.solution.extras["network"] != constant.solution.extras["network"]


def test_rejects_an_input_box() -> None:
    with pytest.raises(SpecError, match="discrete actions"):
        rlcli.solve({"problem": {"kind": "pendulum"}, "solver": {"algorithm": "dqn"}})


def test_training_is_seeded() -> None:
    spec = {"seed": 3, "problem": {"kind": "cartpole"},
            "solver": {"algorithm": "dqn", "steps": 600, "learning_starts": 100,
                       "train_frequency": 50, "gradient_steps": 5, "batch_size": 16,
                       "network": {"hidden": [8], "activation": "relu"},
                       "evaluation_episodes": 5}}
    a, b = rlcli.solve(spec), rlcli.solve(spec)
    assert a.solution.extras["network"] == b.solution.extras["network"]
    assert a.solution.extras["steps"] == 600  # 12 rounds of 50
    assert a.solution.extras["updates"] == 50  # the rounds after 100 steps: 10 × 5
    assert a.solution.extras["network"]["head"] == "q"


@pytest.mark.learning
def test_balances_the_cartpole(tmp_path: Path) -> None:
    """specs/cartpole_dqn.yaml at rlcli's tuned cart-pole default: CleanRL's dqn_jax.py
    CartPole-v1 settings (5·10⁵ steps) with the step size annealed linearly from 2.5e-4 to 0
    (TUNED in rlcli/solvers/deep/dqn.py); seeds whose greedy policy scores ≥ 475 of 500 (95 %
    of the time limit). 8 seeds (≈ 35 s of training each). benchmarks/robustness.py: 15 of
    16 seeds (the other 470; the same networks under AVX-512 and AVX2), so 1 failure in 16. (In development the Zoo's CartPole-v1 entry, 5·10⁴ steps, gave 500 and 127
    on two seeds; CleanRL's with a constant step size 485 and 500.)"""
    runs = seed_runs(SPECS / "cartpole_dqn.yaml", tmp_path, 8)
    passed, returns = passing(runs, "undiscounted_return", 475)
    assert passed >= required(8, failures=1, measured=16), returns


@pytest.mark.learning
def test_solves_frozen_lake(tmp_path: Path) -> None:
    """Frozen Lake 4×4 (slippery, γ = 0.99, one-hot states, episodes cut at 100 steps) at
    rlcli's own gridworld default (TUNED: 5·10⁴ steps, α linear from 10⁻³ to 0, batch 128, a
    target copy every 500 steps, ε from 1 to 0.05 over half the budget, one [64] ReLU layer):
    seeds whose greedy policy is worth ≥ 0.9·V* at the start, exactly. (SB3's defaults reach
    0.03 and 0 at 2·10⁴ steps in development.) benchmarks/robustness.py: 14 of 16 seeds (the
    median optimal, the worst 0.889; the same networks under AVX-512 and AVX2), so 2 failures
    in 16."""
    runs = seed_runs({"problem": {"kind": "gridworld", "preset": "frozen_lake_4x4",
                                  "discount": 0.99},
                      "solver": {"algorithm": "dqn", "max_steps": 100}}, tmp_path, 16)
    passed, ratios = passing(runs, "optimality_ratio", 0.9)
    assert passed >= required(16, failures=2, measured=16), ratios
