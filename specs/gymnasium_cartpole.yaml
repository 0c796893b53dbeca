name: gymnasium_cartpole
description: >
  Gymnasium's CartPole-v1 run as a simulator (it has no tabular model): 500 steps of a
  bang-bang LQR policy from Gymnasium's random starts. The observation is (x, x_dot, theta,
  theta_dot); action 1 pushes the cart right with 10 N, action 0 left. K is the discrete-time
  LQR gain (Q = I, R = 1, dt = 0.02 s) of Gymnasium's Euler step linearized at upright with
  the force as input (masscart 1 kg, masspole 0.1 kg, half-length 0.5 m, g = 9.8 m/s²); with
  u_ref = 0.5 the nearest action to u = 0.5 − K·x is "right" exactly where the LQR force
  −K·x is positive. It holds every episode for the full 500 steps (tests/test_gymnasium_kind.py).
  Run it with `rlcli simulate`; a deep learner named in a solver: section trains on it.
problem:
  kind: gymnasium
  id: CartPole-v1
  discount: 1.0
policy:
  kind: linear
  K: [[-0.910, -2.132, -30.59, -7.842]]
  u_ref: [0.5]
