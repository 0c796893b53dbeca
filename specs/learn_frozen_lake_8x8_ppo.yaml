name: frozen-lake-8x8-ppo
description: >-
  PPO-clip (Algorithm 5) with GAE(λ) on Gymnasium's FrozenLake8x8-v1 (slippery, 200-step time
  limit) for 5·10^5 environment steps: a softmax policy and a state-value table, scored exactly
  against V* — the rlcli side of benchmarks/pg_scale.py (Stable-Baselines3's PPO on the same MDP).
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_8x8
  discount: 0.99
solver:
  algorithm: ppo
  steps: 500000                  # per seed
  batch: 32                      # episodes per update
  max_steps: 200                 # FrozenLake8x8-v1's time limit
  learning_rate: 0.01
  epochs: 4
  minibatch: 256
  gae_lambda: 0.95
  clip: 0.2
