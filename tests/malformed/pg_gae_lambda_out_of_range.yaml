# expect: 5:15: solver.gae_lambda: less than or equal to 1
problem: {kind: gridworld, preset: frozen_lake_4x4, discount: 0.99}
solver:
  algorithm: ppo
  gae_lambda: 1.5
