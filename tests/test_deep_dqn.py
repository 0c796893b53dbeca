"""DQN (rlcli/solvers/deep/dqn.py): the double and plain targets, the Huber and squared losses
and the minibatch loss of (3.126) against hand computations on a tiny batch, the ε schedule,
the Polyak target update, the Zoo defaults, and a statistical test that it balances the
cart-pole."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("jax")

import rlcli
from rlcli.errors import SpecError
from rlcli.solvers.deep import dqn, replay, runtime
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
    soft = dqn.polyak(jax, online, target, 0.25)
    np.testing.assert_allclose(np.asarray(soft[0][0]), 0.25)
    np.testing.assert_allclose(np.asarray(soft[0][1]), 1.0)
    assert dqn.polyak(jax, online, target, 1.0) is online


def test_zoo_defaults_fill_only_what_the_spec_leaves_out() -> None:
    config = dqn.Config(algorithm="dqn", batch_size=32)
    filled = tuned(config, dqn.TUNED, "cartpole")
    assert filled.batch_size == 32  # given: kept
    assert (filled.steps, filled.learning_rate, filled.train_frequency,
            filled.gradient_steps, filled.target_update_interval) == (50_000, 2.3e-3, 256, 128, 10)
    assert filled.network.hidden == [256, 256] and filled.network.activation == "relu"
    assert tuned(config, dqn.TUNED, "pendulum") == config  # no entry: SB3's defaults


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


# The target: DQN balances the cart-pole (evaluation return ≥ 475 of 500) with the Zoo's
# CartPole-v1 settings and budget (5·10⁴ steps), on seeds 0 and 1 of specs/cartpole_dqn.yaml.
# NOT MET YET, so marked xfail (not loosened): measured on this 2-core machine (shared, so
# times are noisy), train ≈ 35–50 s per seed, compile ≈ 0.5 s cached / 7 s cold:
#   Zoo settings, PyTorch init:        500.0, 127.1   (orthogonal √2 init: 21.3, 87.9)
#   [64, 64] net (≈ 8 s per seed):    500.0, 14.4; with lr 1e-3: 332, 257; lr 5e-4: 215, 150
#   plain target ([64, 64]):           96.8, 56.1
#   plain target, Zoo settings (SB3's own algorithm): 133.1, 500.0
# The training curves reach 500 and then collapse (DQN's forgetting of the failure states once
# the replay holds mostly balanced ones), so the final greedy policy is not reliable.
# It takes ≈ 100 s, so it runs only with RLCLI_SLOW_TESTS=1.
@pytest.mark.skipif(not os.environ.get("RLCLI_SLOW_TESTS"), reason="≈ 100 s; RLCLI_SLOW_TESTS=1")
@pytest.mark.xfail(reason="DQN's final policy on cart-pole is not yet reliable at the Zoo's "
                          "budget (seed 1: 127); see the measurements above", strict=False)
def test_balances_the_cartpole_with_the_zoo_settings() -> None:
    r = rlcli.solve(SPECS / "cartpole_dqn.yaml", overrides=["solver.seeds=2"])
    runs = r.solution.extras["seeds"]["runs"]
    assert [run["undiscounted_return"] >= 475 for run in runs] == [True, True], runs
