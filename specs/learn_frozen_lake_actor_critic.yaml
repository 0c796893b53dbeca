name: frozen-lake-actor-critic
description: >-
  Actor-critic (Algorithm 4) with a one-step TD critic on Gymnasium's FrozenLake-v1 4x4
  (slippery): the advantage is the TD residual r + γV(x') − V(x) of a state-value table fit by
  regression; the learned softmax policy is valued exactly against V*.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: actor_critic
  critic: td                     # or monte_carlo (Algorithm 4 as printed)
  critic_rate: 1.0              # a TD critic needs the full fit (0.5 left one seed in 8 at 0.74·V*)
  episodes: 40000
  batch: 512
  max_steps: 100
  learning_rate: 0.2
