# expect: 10:12: problem.initial: every initial state is terminal
problem:
  kind: tabular
  states: [start, end]
  actions: [go]
  discount: 0.9
  transitions:
    start: {go: {end: 1}}
  terminal_states: [end]
  initial: {end: 1}
solver:
  algorithm: q_learning
  episodes: 10
