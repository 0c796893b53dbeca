# expect: 12:19: solver.actor.initial_gain: expected a matrix of shape 1×2
problem:
  kind: lqr
  A: [[1.0, 0.1], [0.0, 1.0]]
  B: [[0.005], [0.1]]
  Q: [[1.0, 0.0], [0.0, 1.0]]
  R: [[0.1]]
  x0: [1.0, 0.0]
solver:
  algorithm: reinforce
  actor:
    initial_gain: [[1.0, 2.0, 3.0]]
    kind: gaussian
