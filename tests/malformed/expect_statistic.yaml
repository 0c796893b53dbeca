# expect: 4:40: expect.wall_time_s.statistic: 'average' is not allowed (one of: mean, iqm, medi
problem: {kind: forest}
expect:
  wall_time_s: {at_most: 1, statistic: average}
