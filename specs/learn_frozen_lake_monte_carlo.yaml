name: frozen-lake-monte-carlo
description: >-
  Monte Carlo control (3.111)–(3.113) on Gymnasium's FrozenLake-v1 4x4 (slippery): complete
  episodes, first-visit returns averaged with α = 1/N(x, u)^0.6 (the defaults), ε-greedy with ε
  falling from 0.2 to 0.02 over the budget.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: monte_carlo
  episodes: 20000
  max_steps: 100
  seeds: 4
  first_visit: true
  alpha: {kind: visits, power: 0.6}
