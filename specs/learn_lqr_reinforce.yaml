name: double-integrator-reinforce
description: >-
  REINFORCE with a Gaussian policy u ~ N(−Kx, σ²) (3.135)–(3.136) on the double integrator,
  infinite horizon, from K = 0: the exact objective of its 50-step episodes and its exact
  gradient per update, and the learned gain against the Riccati gain.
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
  algorithm: reinforce           # or ppo, actor_critic, off_policy_pg
  baseline: value                # a quadratic form xᵀPx + c
  episodes: 30000
  batch: 256
  max_steps: 50                  # episodes: 5 s of the system
  optimizer: sgd                 # Adam, being diagonal, crawls along the cost's flat direction
  learning_rate: 0.3
  max_grad_norm: 10.0
  actor: {kind: gaussian, std: 0.5, learn_std: false}
