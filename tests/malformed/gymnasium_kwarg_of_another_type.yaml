# expect: 6:25: problem.kwargs.is_slippery: FrozenLake-v1's 'is_slippery' is true or false
# A quoted "no" is a truthy string: FrozenLake would slip.
problem:
  kind: gymnasium
  id: FrozenLake-v1
  kwargs: {is_slippery: "no"}
