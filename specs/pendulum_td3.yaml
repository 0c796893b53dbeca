name: pendulum-td3
description: >-
  TD3 (Fujimoto et al. 2018) learns to swing up and balance Gymnasium's Pendulum-v1 from its
  random starts: the deterministic policy gradient with twin critics (the min of their
  targets), delayed actor updates and target policy smoothing, in one compiled JAX loop.
# The Zoo's Pendulum-v1 entry (hyperparams/td3.yml: 20,000 steps, gamma 0.98, buffer 200,000,
# learning_starts 10,000, Gaussian noise 0.1, learning rate 1e-3, [400, 300] networks) is what
# `solver: {algorithm: td3}` alone runs; this example keeps its settings but uses [64, 64]
# networks, 1,000 random steps and 10,000 steps, about 8 s of training per seed. Over 16 seeds
# (benchmarks/robustness.py) 14 scored an undiscounted return >= -200 (median -147; the worst
# -401, a policy that misses the swing-up from some starts). 15,000 steps did no better (12).
seed: 0
problem:
  kind: pendulum
solver:
  algorithm: td3
  steps: 10000
  learning_starts: 1000
  seeds: 2
  network:
    hidden: [64, 64]
    activation: relu
