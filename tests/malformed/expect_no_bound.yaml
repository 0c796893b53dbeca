# expect: 4:16: expect.wall_time_s: give at_least, at_most or both
problem: {kind: forest}
expect:
  wall_time_s: {statistic: iqm}
