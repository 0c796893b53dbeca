name: cartpole-dqn
description: DQN (experience replay, a target network, ε-greedy) on Gymnasium's CartPole-v1 with CleanRL's settings and an annealed step size — balance the pole for all 500 steps.
# The solver's settings left out here are rlcli's cart-pole defaults (rlcli/solvers/deep/dqn.py,
# TUNED): CleanRL's dqn_jax.py CartPole-v1 arguments — 5·10⁵ steps, buffer 10⁴, batch 128,
# learning_starts 10⁴, one update every 10 steps, a target copy every 500, ε from 1 to 0.05 over
# half the budget, γ = 0.99, a [120, 84] ReLU network, the plain max target and the squared
# loss — with the step size annealed linearly from 2.5e-4 to 0 (CleanRL keeps it constant).
# RL Baselines3 Zoo's CartPole-v1 entry (5·10⁴ steps) balanced only 1 seed of 2 here.
# The trained greedy policy is scored on the evaluation episodes that `rlcli simulate` runs.
seed: 0
problem:
  kind: cartpole
solver:
  algorithm: dqn
  steps: 500000
