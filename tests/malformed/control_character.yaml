# expect: 3:8: -: invalid YAML: unacceptable character U+001A
# A control character YAML allows nowhere (SUB, 0x1a, after the "a"), refused by the reader.
name: ab
problem: {kind: forest}
