# expect: 4:14: solver.algorithm: dpg does not solve 'forest' problems
problem: {kind: forest, discount: 0.9}
solver:
  algorithm: dpg
