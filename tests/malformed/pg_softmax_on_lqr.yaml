# expect: 12:11: solver.actor.kind: a softmax actor does not fit reinforce on lqr; use gaussian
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
    kind: softmax
