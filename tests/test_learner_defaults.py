"""The learners' defaults learn: a spec that names only an algorithm and a budget gets a policy
near the optimum on a standard benchmark (issue 7).

The benchmark is the spec a user would write, slippery Frozen Lake 4×4 with γ = 0.99:

    problem: {kind: gridworld, preset: frozen_lake_4x4, discount: 0.99}
    solver: {algorithm: <alg>, episodes: 20000, seeds: 16}

and the measure is each seed's greedy policy's exact value at the start, as a share of
V*(start) = 0.542. For every control learner the median over the 16 seeds must be at least 0.95
and no seed may be below 0.5.

The seed is fixed (the spec's seed 0; seed i of the 16 is generator i of its ``spawn``), so the
test is deterministic; the margins say how far other seeds land. With these defaults, medians and
minima of the 16 seeds for spec seeds 0 / 1 / 2 were, in development:

    learner             medians               minima
    monte_carlo         0.982 0.982 0.982     0.980 0.980 0.980
    sarsa               1.000 1.000 0.991     0.982 0.982 0.982
    expected_sarsa      1.000 1.000 1.000     0.982 0.982 0.982
    q_learning          1.000 1.000 1.000     1.000 1.000 1.000
    double_q_learning   0.982 0.982 0.982     0.711 0.980 0.980
    sarsa_lambda        1.000 1.000 1.000     0.982 0.980 0.980
    q_lambda            1.000 1.000 1.000     1.000 1.000 0.889

(0.982 is the greedy policy that is optimal everywhere except in one rarely visited state, 0.711
one that also goes right from the start.) Over 256 further seeds (spec seed 7) per learner, no
run was below 0.5; the lowest were 0.711 (double Q-learning, 4 of the 256 runs below 0.95) and
0.947 (Monte Carlo, 1 run below 0.95); every other learner's runs were all ≥ 0.98. The medians
are thus 0.03 or more above the bar, and a median below 0.95 would need 8 of 16 seeds below
it where at most 2% are (6 of 304 runs, double Q-learning); the minima are 0.21 or more above 0.5, where 0 of 304 runs per
learner fell. The old defaults (ε = 0.1, α = 0.1, λ = 0.9 accumulating, every-visit 1/N Monte
Carlo) fail the same test: their medians were 0.25 (SARSA(λ)), 0.70 (Q(λ)) and 0.71 (Monte
Carlo), and Q-learning had a seed at 0.

Run time: about 1–2 s per learner on a 2-core machine once numba's cache is warm.
"""

from __future__ import annotations

import numpy as np
import pytest

import rlcli

LEARNERS = ["monte_carlo", "sarsa", "expected_sarsa", "q_learning", "double_q_learning",
            "sarsa_lambda", "q_lambda"]
FROZEN_LAKE = {"kind": "gridworld", "preset": "frozen_lake_4x4", "discount": 0.99}


def shares_of_optimum(algorithm: str) -> np.ndarray:
    """Each seed's greedy-policy value at the start over V*(start), for the budget-only spec."""
    r = rlcli.solve({"seed": 0, "problem": FROZEN_LAKE,
                     "solver": {"algorithm": algorithm, "episodes": 20000, "seeds": 16}})
    e = r.solution.extras
    assert e["optimal_value"] == pytest.approx(0.5420259, abs=1e-6)
    values = [run["policy_value"] for run in e["seeds"]["runs"]]
    assert len(values) == 16 and None not in values  # γ < 1: every policy has a value
    return np.array(values, float) / e["optimal_value"]


@pytest.mark.parametrize("algorithm", LEARNERS)
def test_budget_only_defaults_learn_frozen_lake(algorithm: str) -> None:
    share = shares_of_optimum(algorithm)
    assert np.median(share) >= 0.95, np.round(share, 3)
    assert share.min() >= 0.5, np.round(share, 3)
