# expect: 4:16: expect.wall_time_s: at_least 3 is above at_most 1
problem: {kind: forest}
expect:
  wall_time_s: {at_least: 3, at_most: 1}
