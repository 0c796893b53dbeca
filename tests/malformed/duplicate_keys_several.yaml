# expect: 8:3: problem.discount: duplicate key (first defined at line 6)
# expect: 11:5: problem.transitions.young: duplicate key (first defined at line 10)
# expect: 14:1: solver: duplicate key (first defined at line 13)
# Every duplicate key is reported, each at its own place — not only the first.
problem:
  discount: 0.9
  kind: tabular
  discount: 0.95
  transitions:
    young: {wait: {young: 1}}
    young: {wait: {young: 1}}
  states: [young]
solver: {algorithm: value_iteration}
solver: {algorithm: policy_iteration}
