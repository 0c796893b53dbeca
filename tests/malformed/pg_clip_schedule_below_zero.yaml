# expect: 6:9: solver.clip: clip must lie in [0, ∞), got end = -0.1
problem: {kind: gridworld, preset: frozen_lake_4x4, discount: 0.99}
solver:
  algorithm: ppo
  episodes: 100
  clip: {kind: linear, start: 0.2, end: -0.1}
