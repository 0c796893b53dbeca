name: pendulum-ddpg
description: >-
  DDPG (Lillicrap et al. 2016) learns to swing up and balance Gymnasium's Pendulum-v1: the
  deterministic policy gradient with one critic and target networks, in one compiled JAX loop.
# The Zoo's Pendulum-v1 entry (hyperparams/ddpg.yml, the same as td3.yml's) is what
# `solver: {algorithm: ddpg}` alone runs; this example uses [64, 64] networks, 1,000 random
# steps and 6,000 steps, about 3 s of training per seed. Over 16 seeds
# (benchmarks/robustness.py) 14 scored an undiscounted return >= -200 (median -147; the worst
# -413): DDPG is brittle across seeds (Fujimoto et al. 2018).
seed: 0
problem:
  kind: pendulum
solver:
  algorithm: ddpg
  steps: 6000
  learning_starts: 1000
  network:
    hidden: [64, 64]
    activation: relu
