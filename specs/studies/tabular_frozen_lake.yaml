name: tabular-learners-frozen-lake
description: >-
  The seven tabular control learners on Gymnasium's FrozenLake-v1 4x4 (slippery), 16 seeds
  each, all with the budget, step sizes and exploration of learn_frozen_lake_q_learning.yaml:
  the exact value of each learned greedy policy against V*, with the mean and the
  interquartile mean over the seeds and their 95% intervals, and the probability that one
  learner's policy is better than another's. `rlcli compare specs/studies/tabular_frozen_lake.yaml`
seeds: 16
runs:
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: monte_carlo}
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: sarsa}
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: expected_sarsa}
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: q_learning}
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: double_q_learning}
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: sarsa_lambda}
  - {spec: ../learn_frozen_lake_q_learning.yaml, solver: q_lambda}
metrics: [optimality_ratio, optimal_fraction, q_error, final_return, wall_time_s]
expect:
  optimality_ratio: {at_least: 0.8}     # every learner's greedy policy within 20% of V*, on average
