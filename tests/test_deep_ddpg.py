"""DDPG (rlcli/solvers/deep/ddpg.py, the kernel of deterministic.py with one critic, no delay
and no smoothing; its pieces are tested in test_deep_td3.py): it swings the pendulum up on most
seeds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jax")

from learning import passing, required, seed_runs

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


@pytest.mark.learning
def test_ddpg_swings_the_pendulum_up_on_most_seeds(tmp_path: Path) -> None:
    """specs/pendulum_ddpg.yaml: DDPG, the Zoo's Pendulum-v1 settings (γ 0.98, lr 1e-3, noise
    0.1) with [64, 64] networks, learning_starts 1,000 and 6,000 steps. The untrained actor
    scores about −1,200 (it barely pushes). benchmarks/robustness.py: 14 of 16 seeds ≥ −200
    (median −147, the worst −413; the same networks under AVX-512 and AVX2), so 2 failures in
    16: DDPG is known to be brittle across seeds (Fujimoto et al. 2018 §6)."""
    before = untrained_return()
    assert before < -1000
    runs = seed_runs(SPECS / "pendulum_ddpg.yaml", tmp_path, 16)
    passed, returns = passing(runs, "undiscounted_return", -200)
    assert passed >= required(16, failures=2, measured=16), returns
