name: cartpole-dqn
description: DQN (double target, Huber loss, experience replay, a target network) on Gymnasium's CartPole-v1 with RL Baselines3 Zoo's tuned settings — balance the pole for all 500 steps.
# The solver's settings left out here are the Zoo's CartPole-v1 entry (hyperparams/dqn.yml):
# 5·10⁴ steps, lr 2.3e-3, batch 64, buffer 10⁵, learning_starts 1000, γ = 0.99, target
# update every 10 steps, 128 updates every 256 steps, ε from 1 to 0.04 over 16 % of the
# budget, a [256, 256] ReLU network. The trained greedy policy is scored on the evaluation
# episodes that `rlcli simulate` runs.
seed: 0
problem:
  kind: cartpole
solver:
  algorithm: dqn
  steps: 50000
