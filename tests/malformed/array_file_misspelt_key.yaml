# expect: 7:25: problem.transition_matrices.fiel: unknown key 'fiel'; did you mean 'file'?
problem:
  kind: tabular
  states: [young, old]
  actions: [wait]
  discount: 0.9
  transition_matrices: {fiel: P.npy}
