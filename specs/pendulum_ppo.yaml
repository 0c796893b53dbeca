name: pendulum-ppo
description: >-
  Gymnasium's Pendulum-v1 (swing up from any start) learned by PPO with a Gaussian policy
  (learned state-independent σ, samples clipped to ±2 N·m), RL Baselines3 Zoo's settings
  (4 environments × 1024 steps an update, γ 0.9 for training, learning rate 10⁻³) and
  budget, 10^5 steps. Scored with the problem's γ = 0.99 beside the LQR reference; rlcli
  compare puts it beside the discretized DP (specs/pendulum_discretized.yaml).
problem:
  kind: pendulum
solver:
  algorithm: ppo
  steps: 100000
expect:
  success_fraction: {at_least: 0.9}
