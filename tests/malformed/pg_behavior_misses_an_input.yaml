# expect: 8:5: solver.behavior: gives probability 0 to input
problem:
  kind: forest
  discount: 0.9
solver:
  algorithm: off_policy_pg
  behavior:
    kind: deterministic
    actions: {'0': wait, '1': wait, '2': cut}
