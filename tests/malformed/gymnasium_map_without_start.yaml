# expect: 6:11: problem.kwargs: no start tile S
# Without an S, FrozenLake's p(x0) is 0/0.
problem:
  kind: gymnasium
  id: FrozenLake-v1
  kwargs: {desc: [FFF, FHF, FFG]}
