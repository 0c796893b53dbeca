name: frozen-lake-ppo
description: >-
  PPO-clip (Algorithm 5) with GAE(λ) on Gymnasium's FrozenLake-v1 4x4 (slippery), softmax
  policy and state-value table; the trace reports the approximate KL divergence, the clip
  fraction and the cosine between each gradient estimate and the exact gradient.
seed: 0
problem:
  kind: gridworld
  preset: frozen_lake_4x4
  discount: 0.99
solver:
  algorithm: ppo
  episodes: 40000
  batch: 512
  max_steps: 100
  learning_rate: 0.1
  gae_lambda: 0.95
  clip: 0.2
  epochs: 5
  minibatch: 100000              # one minibatch per epoch
