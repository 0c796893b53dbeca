name: frozen-lake-q-lambda
description: >-
  Watkins's Q(λ) on Gymnasium's FrozenLake-v1 4x4 (slippery): Q-learning whose traces are cut
  after every exploratory input, with the default λ = 0.7 and replacing traces; the result
  gives the exact value of the learned greedy policy against V*.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: q_lambda
  episodes: 20000
  max_steps: 100
  seeds: 4
  trace_decay: 0.7
  traces: replacing
