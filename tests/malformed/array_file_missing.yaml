# expect: 8:25: problem.transition_matrices.file: P_missing.npy: no such file
# expect: 9:13: problem.rewards.file: R.txt: unknown file type '.txt'
problem:
  kind: tabular
  states: [young, old]
  actions: [wait]
  discount: 0.9
  transition_matrices: {file: P_missing.npy}
  rewards: {file: R.txt}
