# expect: 3:4: a[1]: recursive alias
problem: {kind: forest}
a: &a [1, *a]
