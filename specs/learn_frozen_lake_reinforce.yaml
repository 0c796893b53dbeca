name: frozen-lake-reinforce
description: >-
  REINFORCE (3.148) with a learned state-value baseline (3.153) and a softmax policy (3.108) on
  Gymnasium's FrozenLake-v1 4x4 (slippery), from sampled episodes only. Because the model is
  known, every update is scored against the exact J(θ) and ∇J(θ), and the learned policy against V*.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: reinforce           # or actor_critic, off_policy_pg, ppo (--solver)
  baseline: value                # none | mean | value
  episodes: 40000                # per seed
  batch: 512                      # episodes per update
  max_steps: 100                 # Gymnasium's time limit
  learning_rate: 0.2
  optimizer: adam
