"""TD3 and DDPG (rlcli/solvers/deep/deterministic.py, td3.py, ddpg.py): the target — min of
the twin target critics at a smoothed, clipped target action — against hand computations, the
policy delay, and statistical tests on the pendulum."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jax")

from learning import passing, required, seed_runs

from rlcli.problems.pendulum import PendulumProblem, build
from rlcli.solvers.deep import ddpg, runtime, td3
from rlcli.solvers.deep.deterministic import (
    DeterministicVariant,
    make_agent,
    smoothed_target,
    target_action,
)
from rlcli.solvers.deep.environment import Environment
from rlcli.solvers.deep.replay import Replay

SPECS = Path(__file__).resolve().parent.parent / "specs"
JAX_MODULES = runtime.modules("td3")
JAX, JNP, _ = JAX_MODULES
TD3 = DeterministicVariant(critics=2, policy_delay=2, target_noise=0.2, target_noise_clip=0.5)


def test_target_policy_smoothing_clips_the_noise_then_the_action() -> None:
    """ã' = clip(μ' + clip(0.2 ξ, −0.5, 0.5), −1, 1), by hand: ξ = 1 → +0.2; ξ = 5 → 1.0
    clipped to 0.5; ξ = −4 → −0.8 clipped to −0.5; and μ' + noise past ±1 clipped to ±1."""
    mu = JNP.asarray([[0.1], [0.3], [-0.2], [0.9], [-0.8]], JNP.float32)
    xi = JNP.asarray([[1.0], [5.0], [-4.0], [1.0], [-4.0]], JNP.float32)
    got = np.asarray(target_action(JNP, mu, xi, TD3), float)[:, 0]
    np.testing.assert_allclose(got, [0.3, 0.8, -0.7, 1.0, -1.0], atol=1e-6)
    none = DeterministicVariant(critics=1, policy_delay=1, target_noise=0.0, target_noise_clip=0.0)
    np.testing.assert_allclose(np.asarray(target_action(JNP, mu, xi, none)), np.asarray(mu))


def test_td3_target_is_the_min_of_the_twin_target_critics() -> None:
    """y = r + γ(1 − terminal) min(Q'1, Q'2), by hand with γ = 0.9: (1, 2.0 | 3.0) → 1 + 1.8;
    (0, 5.0 | 4.0) → 3.6; (−1, 7 | 8, terminal) → −1; one critic (DDPG) bootstraps from it."""
    r = JNP.asarray([1.0, 0.0, -1.0], JNP.float32)
    terminal = JNP.asarray([False, False, True])
    q1 = JNP.asarray([2.0, 5.0, 7.0], JNP.float32)
    q2 = JNP.asarray([3.0, 4.0, 8.0], JNP.float32)
    y = np.asarray(smoothed_target(JNP, r, terminal, [q1, q2], 0.9), float)
    np.testing.assert_allclose(y, [2.8, 3.6, -1.0], atol=1e-6)
    y1 = np.asarray(smoothed_target(JNP, r, terminal, [q2], 0.9), float)
    np.testing.assert_allclose(y1, [3.7, 3.6, -1.0], atol=1e-6)


def agent_and_batch(variant: DeterministicVariant, config: td3.Config | ddpg.Config):
    env = Environment(build(PendulumProblem(kind="pendulum")), JNP)
    agent = make_agent(env, config, np.random.default_rng(0), JAX_MODULES, variant)
    rng = np.random.default_rng(1)
    b = 32
    obs = JNP.asarray(rng.standard_normal((b, 3)), JNP.float32)
    batch = Replay(obs, JNP.asarray(rng.uniform(-1, 1, (b, 1)), JNP.float32),
                   JNP.asarray(rng.standard_normal(b), JNP.float32),
                   JNP.asarray(rng.standard_normal((b, 3)), JNP.float32),
                   JNP.zeros(b, bool), JNP.int32(b), JNP.int32(0))
    return agent, batch


def changed(a: object, b: object) -> bool:
    return any(not np.array_equal(np.asarray(x), np.asarray(y))
               for x, y in zip(JAX.tree_util.tree_leaves(a), JAX.tree_util.tree_leaves(b),
                               strict=True))


def test_td3_delays_the_actor_and_targets_and_ddpg_does_not() -> None:
    """With policy_delay 2 the first update moves only the critics; the second also the actor
    and every target network. DDPG's (delay 1, one critic) moves all at each update."""
    config = td3.Config(algorithm="td3", network={"hidden": [8], "activation": "relu"})
    agent, batch = agent_and_batch(TD3, config)
    update = JAX.jit(agent.update)
    s0 = agent.state
    s1, l1 = update(s0, batch, JAX.random.PRNGKey(0))
    assert changed(s0["critics"], s1["critics"])
    assert not changed(s0["actor"], s1["actor"])
    assert not changed(s0["critic_targets"], s1["critic_targets"])
    assert not changed(s0["actor_target"], s1["actor_target"])
    assert np.isnan(float(l1["actor_loss"])) and np.isfinite(float(l1["q_loss"]))
    s2, l2 = update(s1, batch, JAX.random.PRNGKey(1))
    assert changed(s1["actor"], s2["actor"]) and changed(s1["actor_target"], s2["actor_target"])
    assert changed(s1["critic_targets"], s2["critic_targets"])
    assert np.isfinite(float(l2["actor_loss"]))

    config_d = ddpg.Config(algorithm="ddpg", network={"hidden": [8], "activation": "relu"})
    agent, batch = agent_and_batch(ddpg.VARIANT, config_d)
    assert len(agent.state["critics"]) == 1
    s1, _ = JAX.jit(agent.update)(agent.state, batch, JAX.random.PRNGKey(0))
    assert changed(agent.state["actor"], s1["actor"])
    assert changed(agent.state["critic_targets"], s1["critic_targets"])


def test_ddpg_tuned_table_is_the_zoo_td3_entries() -> None:
    """rl-baselines3-zoo's ddpg.yml and td3.yml give Pendulum-v1 the same keys and values."""
    assert ddpg.TUNED == td3.TUNED
    assert td3.TUNED["pendulum"]["discount"] == 0.98
    assert td3.TUNED["pendulum"]["learning_starts"] == 10_000


@pytest.mark.learning
def test_td3_swings_the_pendulum_up_within_the_zoo_budget(tmp_path: Path) -> None:
    """specs/pendulum_td3.yaml: TD3 with the Zoo's Pendulum-v1 settings (γ 0.98, lr 1e-3,
    noise 0.1) but [64, 64] networks, learning_starts 1,000 and 10,000 steps: seeds whose
    deterministic policy scores a mean undiscounted return ≥ −200 over the 100 evaluation
    episodes (an untrained policy: about −1,200). benchmarks/robustness.py: 14 of 16 seeds
    (median −147; the worst −401, a policy that misses the swing-up from some starts;
    the same networks under AVX-512 and AVX2), so 2 failures in 16. At 15,000 steps
    12 of 16 passed: more steps do not make TD3 here more reliable."""
    runs = seed_runs(SPECS / "pendulum_td3.yaml", tmp_path, 16)
    passed, returns = passing(runs, "undiscounted_return", -200)
    assert passed >= required(16, failures=2, measured=16), returns
