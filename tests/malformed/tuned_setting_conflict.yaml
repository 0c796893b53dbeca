# expect: 5:3: solver: with the tuned settings for 'mountain_car'
# The Zoo's mountain-car entry fixes ent_coef; ent_coef_init starts a tuned one.
problem: {kind: mountain_car}
solver:
  algorithm: sac
  ent_coef_init: 0.5
