"""Twin delayed DDPG (Fujimoto, van Hoof & Meger 2018, "Addressing function approximation error
in actor-critic methods", ICML): the deterministic policy gradient (3.162) with clipped double
Q-learning (the min of twin target critics), delayed actor and target updates, and target policy
smoothing — the kernel and its pseudo-code are in ``deterministic.py``.

Defaults: Stable-Baselines3's TD3 (lr 1e-3, buffer 10⁶, batch 256, τ 0.005, learning_starts
100, train_freq 1, gradient_steps 1, policy_delay 2, target_policy_noise 0.2, target_noise_clip
0.5, net [400, 300] ReLU) with Gaussian exploration σ = 0.1 half-widths. Zoo (rl-baselines3-zoo
hyperparams/td3.yml, commit 22e3ff2): ``Pendulum-v1``: n_timesteps 20000, gamma 0.98,
buffer_size 200000, learning_starts 10000, noise_type normal, noise_std 0.1, gradient_steps 1,
train_freq 1, learning_rate 1e-3, net [400, 300]; ``MountainCarContinuous-v0``: n_timesteps
300000, noise ornstein-uhlenbeck σ 0.5, gradient_steps 1, train_freq 1, learning_rate 1e-3,
batch_size 256, net [400, 300] — rlcli explores with Gaussian noise of σ 0.5 there instead.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field

from . import compiled
from .deterministic import DeterministicConfig, DeterministicVariant, Noise
from .deterministic import train as train_deterministic
from .driver import DeepAlgorithm, Trained, deep_learner
from .environment import AnyEnvironment


class Config(DeterministicConfig):
    """TD3: twin critics, delayed actor updates, target policy smoothing."""

    algorithm: Literal["td3"]
    policy_delay: Annotated[int, Field(ge=1, le=1000, strict=True)] = Field(
        2, description="Critic updates per actor (and target) update.")
    target_policy_noise: Noise = Field(
        0.2, description="σ of the smoothing noise on the target action, in half-widths.")
    target_noise_clip: Noise = Field(
        0.5, description="The smoothing noise is clipped to ± this, in half-widths.")


TUNED: dict[str, dict[str, Any]] = {
    # rl-baselines3-zoo hyperparams/td3.yml, entry Pendulum-v1
    "pendulum": {"steps": 20_000, "discount": 0.98, "buffer_size": 200_000,
                 "learning_starts": 10_000, "exploration_noise": 0.1, "gradient_steps": 1,
                 "train_frequency": 1, "learning_rate": 1e-3,
                 "network": {"hidden": [400, 300], "activation": "relu"}},
    # hyperparams/td3.yml, entry MountainCarContinuous-v0 (Gaussian for its OU noise)
    "mountain_car": {"steps": 300_000, "exploration_noise": 0.5, "gradient_steps": 1,
                     "train_frequency": 1, "learning_rate": 1e-3, "batch_size": 256,
                     "network": {"hidden": [400, 300], "activation": "relu"}},
}


def train(env: AnyEnvironment, config: Config, rng: np.random.Generator,
          rt: compiled.Runtime) -> Trained:
    variant = DeterministicVariant(critics=2, policy_delay=config.policy_delay,
                      target_noise=float(config.target_policy_noise),
                      target_noise_clip=float(config.target_noise_clip))
    return train_deterministic(env, config, rng, rt, variant)


ENTRY = deep_learner(
    "td3", Config, DeepAlgorithm(train, frozenset({"box"}), TUNED),
    "TD3 (Fujimoto et al. 2018): deterministic policy gradient (3.162), twin critics, delayed "
    "actor, target smoothing; replay, JAX")
