# expect: 6:17: solver.actor.kind: a gaussian actor does not fit a finite MDP
problem: {kind: gridworld, preset: frozen_lake_4x4, discount: 0.99}
solver:
  algorithm: reinforce
  episodes: 100
  actor: {kind: gaussian, std: 0.5}
