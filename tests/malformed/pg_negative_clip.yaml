# expect: 6:9: solver.clip: greater than 0
problem: {kind: gridworld, preset: frozen_lake_4x4, discount: 0.99}
solver:
  algorithm: ppo
  episodes: 100
  clip: -0.2
