# expect: 9:3: problem.Qn: unknown key 'Qn'; did you mean 'QN'?
# A name that differs only in case is the suggestion ('Q' is closer by difflib's ratio).
problem:
  kind: lqr
  A: [[1.0]]
  B: [[1.0]]
  Q: [[1.0]]
  R: [[1.0]]
  Qn: [[2.0]]
  x0: [1.0]
  horizon: 5
