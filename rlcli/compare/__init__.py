"""`rlcli compare`: many runs of many solvers over many seeds, and their statistics."""
