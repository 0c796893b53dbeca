"""Deep deterministic policy gradient (Lillicrap et al. 2016, "Continuous control with deep
reinforcement learning", ICLR): the deterministic policy gradient (3.162) with one critic and
target networks — the kernel of ``deterministic.py`` with one critic, no delay and no target
smoothing (Stable-Baselines3's DDPG is TD3 configured so, as this is).

Defaults: Stable-Baselines3's DDPG (lr 1e-3, buffer 10⁶, batch 256, τ 0.005, learning_starts
100, train_freq 1, gradient_steps 1, net [400, 300] ReLU) with Gaussian exploration σ = 0.1
half-widths. Zoo (rl-baselines3-zoo hyperparams/ddpg.yml, commit 22e3ff2): ``Pendulum-v1``:
n_timesteps 20000, gamma 0.98, buffer_size 200000, learning_starts 10000, noise_type normal,
noise_std 0.1, gradient_steps 1, train_freq 1, learning_rate 1e-3, net [400, 300];
``MountainCarContinuous-v0``: n_timesteps 300000, noise ornstein-uhlenbeck σ 0.5,
gradient_steps 1, train_freq 1, learning_rate 1e-3, batch_size 256, net [400, 300] — rlcli
explores with Gaussian noise of σ 0.5 there instead.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from . import compiled
from .deterministic import DeterministicConfig, DeterministicVariant
from .deterministic import train as train_deterministic
from .driver import DeepAlgorithm, Trained, deep_learner
from .environment import AnyEnvironment
from .td3 import TUNED as TD3_TUNED

VARIANT = DeterministicVariant(critics=1, policy_delay=1, target_noise=0.0, target_noise_clip=0.0)


class Config(DeterministicConfig):
    """DDPG: one critic, the actor and the targets updated at every step."""

    algorithm: Literal["ddpg"]


# rl-baselines3-zoo hyperparams/ddpg.yml: the entries Pendulum-v1 and MountainCarContinuous-v0
# are those of td3.yml, key for key (checked at commit 22e3ff2)
TUNED: dict[str, dict[str, Any]] = {kind: dict(values) for kind, values in TD3_TUNED.items()}


def train(env: AnyEnvironment, config: Config, rng: np.random.Generator,
          rt: compiled.Runtime) -> Trained:
    return train_deterministic(env, config, rng, rt, VARIANT)


ENTRY = deep_learner(
    "ddpg", Config, DeepAlgorithm(train, frozenset({"box"}), TUNED),
    "DDPG (Lillicrap et al. 2016): deterministic policy gradient (3.162), one critic, target "
    "networks; replay, JAX")
