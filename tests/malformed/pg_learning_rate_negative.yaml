# expect: 5:18: solver.learning_rate: learning_rate must lie in (0, ∞)
problem: {kind: forest, discount: 0.9}
solver:
  algorithm: reinforce
  learning_rate: -0.1
