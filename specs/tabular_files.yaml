name: forest-management
description: The forest MDP with its arrays in files beside the spec (P as .npz, r as .csv).
problem:
  kind: tabular
  states: [young, middle, old]
  actions: [wait, cut]
  discount: 0.96
  # One |X|×|X| array per action, named by the action (numpy.savez), next to this file.
  transition_matrices: {file: tabular_files_P.npz}
  # r(x, u): one row per state, one column per action.
  rewards: {file: tabular_files_R.csv}
solver:
  algorithm: policy_iteration
