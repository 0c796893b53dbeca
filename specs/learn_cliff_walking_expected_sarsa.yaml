name: cliff-walking-expected-sarsa
description: >-
  Expected SARSA (Sutton & Barto (6.9)) on Cliff Walking (Example 6.6): the target averages
  Q(x', ·) under the ε-greedy policy instead of sampling u', so with ε = 0.1 kept constant it
  learns, like SARSA, the value of exploring — a path away from the cliff edge (compare
  learn_cliff_walking_sarsa and learn_cliff_walking_q_learning).
seed: 0
problem:
  kind: gridworld
  preset: cliff_walking
  discount: 1.0
solver:
  algorithm: expected_sarsa
  episodes: 500
  seeds: 8
  alpha: 0.5
  exploration: {kind: epsilon_greedy, epsilon: 0.1}
