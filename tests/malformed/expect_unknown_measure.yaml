# expect: 5:3: expect.wall_tme_s: unknown measure 'wall_tme_s'; did you mean 'wall_
problem: {kind: forest}
expect:
  optimality_ratio: {at_least: 0.9}
  wall_tme_s: {at_most: 3}
