# expect: 8:20: problem.terminal_states: every initial state is terminal
problem:
  kind: tabular
  states: [start, end]
  actions: [go]
  discount: 0.9
  transitions: {}
  terminal_states: [start, end]
solver:
  algorithm: monte_carlo
  episodes: 10
