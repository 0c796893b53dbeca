# expect: 9:13: problem.discount: the first two hold, but from state 'a' (2 such states) no policy reaches a terminal state with probability 1
# All rewards are ≤ 0 and every loop costs something (a negative model), but the goal cannot be
# reached from a or b: the condition that fails is the third, and the message must say so.
problem:
  kind: tabular
  states: [a, b, c, goal]
  actions: [go, back]
  terminal_states: [goal]
  discount: 1.0
  transitions:
    a: {go: {b: 1}, back: {a: 1}}
    b: {go: {a: 1}, back: {b: 1}}
    c: {go: {goal: 1}, back: {a: 1}}
  rewards:
    a: {go: -1, back: -1}
    b: {go: -1, back: -2}
    c: {go: -1, back: -1}
solver: {algorithm: value_iteration}
