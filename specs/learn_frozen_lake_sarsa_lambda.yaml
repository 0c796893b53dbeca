name: frozen-lake-sarsa-lambda
description: >-
  SARSA(λ) with eligibility traces on Gymnasium's FrozenLake-v1 4x4 (slippery), with nothing
  but the algorithm, a budget and Gymnasium's time limit: the defaults (λ = 0.7, replacing
  traces, ε and α decaying over the budget) learn a policy near the optimum, scored exactly
  against V*.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: sarsa_lambda        # or q_lambda (Watkins's Q(λ)): --solver q_lambda
  episodes: 20000
  max_steps: 100
  seeds: 4
