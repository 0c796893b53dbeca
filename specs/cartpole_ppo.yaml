name: cartpole-ppo
description: >-
  Gymnasium's CartPole-v1 learned by PPO with a 64×64 tanh network, RL Baselines3 Zoo's tuned
  settings and budget (10^5 environment steps; 8 environments × 32 steps an update, 20 epochs,
  GAE λ 0.8, γ 0.98, learning rate 10⁻³ annealed to 0), in one compiled JAX loop. The trained
  policy is scored on 100 episodes beside the LQR reference.
problem:
  kind: cartpole
solver:
  algorithm: ppo
  steps: 100000
expect:
  success_fraction: {at_least: 0.95}   # balanced for the full 500 steps
