name: double-integrator-dpg
description: >-
  Deterministic policy gradient (3.162) on the double integrator, infinite horizon: the critic
  Q(x, u) is an exact quadratic form fit by LSTD-Q on each batch of exploring episodes; the
  learned gain against the Riccati gain.
seed: 0
problem:
  kind: lqr
  A: [[1.0, 0.1], [0.0, 1.0]]
  B: [[0.005], [0.1]]
  Q: [[1.0, 0.0], [0.0, 1.0]]
  R: [[0.1]]
  x0: [1.0, 0.0]
  horizon: infinite
solver:
  algorithm: dpg
  episodes: 4000
  batch: 16
  max_steps: 100
  optimizer: adam
  learning_rate: 0.1
  actor: {kind: linear, initial_gain: [[1.0, 1.0]], exploration_std: 0.3}   # Q^μ needs a stabilizing K
