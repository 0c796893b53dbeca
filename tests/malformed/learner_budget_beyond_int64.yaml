# expect: 8:10: solver.steps: less than or equal to 1000000000000000
# 2^64 steps: the compiled loops count in int64, and numba refused the argument (exit 1).
problem:
  kind: gridworld
  preset: frozen_lake_4x4
solver:
  algorithm: q_learning
  steps: 18446744073709551616
