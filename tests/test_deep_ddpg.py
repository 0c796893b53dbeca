"""DDPG (rlcli/solvers/deep/ddpg.py, the kernel of deterministic.py with one critic, no delay
and no smoothing; its pieces are tested in test_deep_td3.py): a smoke-level learning test on
the pendulum — it clearly improves on its untrained policy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jax")

import rlcli
from rlcli.continuous import rollout
from rlcli.networks import NetworkPolicy, init_mlp
from rlcli.problems.pendulum import PendulumProblem, build
from rlcli.solvers.deep.deterministic import ACTOR_GAIN

SPECS = Path(__file__).resolve().parent.parent / "specs"


def untrained_return() -> float:
    """The mean undiscounted return of an actor as DDPG initializes it ([64, 64] ReLU, output
    gain ACTOR_GAIN: torques near 0), over 100 random starts."""
    model = build(PendulumProblem(kind="pendulum"))
    layers = init_mlp(np.random.default_rng(0), [3, 64, 64, 1], ACTOR_GAIN)
    policy = NetworkPolicy("tanh", layers, "relu", (True, False), model.input_low,
                           model.input_high)
    return float(rollout(model, policy, 100, np.random.default_rng(0)).summary()
                 ["mean_undiscounted_return"])


def test_ddpg_improves_clearly_on_its_untrained_policy_on_the_pendulum() -> None:
    """specs/pendulum_ddpg.yaml: DDPG, the Zoo's Pendulum-v1 settings (γ 0.98, lr 1e-3, noise 0.1) with [64, 64]
    networks, learning_starts 1,000 and 6,000 steps, one seed. The untrained actor scores about
    −1,200 (it barely pushes); a policy that swings up from most starts scores above −600. In
    development DDPG reached −158 here (and −147 on a second seed) (a smoke test: the gate is loose on purpose, DDPG
    is known to be brittle across seeds — Fujimoto et al. 2018 §6)."""
    r = rlcli.solve(SPECS / "pendulum_ddpg.yaml")
    trained = r.solution.extras["evaluation"]["mean_undiscounted_return"]
    before = untrained_return()
    assert before < -1000
    assert trained > -600 and trained > before + 500, (trained, before)
