name: frozen-lake-off-policy-pg
description: >-
  Off-policy policy gradient (3.165) on Gymnasium's FrozenLake-v1 4x4 (slippery): episodes from
  the ε-softened current policy, corrected by per-decision importance ratios; every update
  reports the effective sample size of its batch.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: off_policy_pg
  behavior: {kind: epsilon_soft, epsilon: 0.05}  # or any policy: kind (uniform, stochastic, ...)
  max_ratio: 10.0
  baseline: value
  critic_rate: 1.0
  episodes: 40000
  batch: 512
  max_steps: 100
  learning_rate: 0.2
