name: pendulum-sac
description: >-
  Soft actor-critic (Haarnoja et al. 2018) learns to swing up and balance Gymnasium's
  Pendulum-v1 from its random starts: twin soft Q critics, a tanh-squashed Gaussian actor and a
  learned temperature, trained in one compiled JAX loop; the trained policy is its mean action.
# The Zoo's Pendulum-v1 entry (hyperparams/sac.yml: 20,000 steps, learning rate 1e-3; the rest
# Stable-Baselines3's defaults, [256, 256] networks) is what `solver: {algorithm: sac}` alone
# runs (about 5 minutes on 2 cores); this example keeps the Zoo's settings but uses [64, 64]
# networks and 10,000 steps, about 20 s of training per seed. Over 16 seeds
# (benchmarks/robustness.py) 15 scored an undiscounted return >= -200 (median -148; the other
# -302: it misses the swing-up from some starts); at 5,000 steps 13 of 16 did.
seed: 0
problem:
  kind: pendulum
solver:
  algorithm: sac
  steps: 10000
  seeds: 2
  network:
    hidden: [64, 64]
    activation: relu
