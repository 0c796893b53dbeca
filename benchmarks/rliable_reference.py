"""The reference numbers of tests/test_compare_stats.py, made by rliable itself (not a test).

rlcli's statistics (rlcli/compare/stats.py) implement the method of Agarwal et al., "Deep
Reinforcement Learning at the Edge of the Statistical Precipice" (NeurIPS 2021), whose authors'
library is rliable. rliable is not a dependency of rlcli: this script runs only where it is
installed, in a throwaway environment, e.g.

    python -m venv /tmp/venv-rliable
    /tmp/venv-rliable/bin/pip install rliable==1.2.0 "pandas<3"   # arch 7.2 breaks on pandas 3
    /tmp/venv-rliable/bin/python benchmarks/rliable_reference.py

It prints, for fixed synthetic score matrices (`synthetic_scores`, numpy only, which the test
imports to rebuild the same data), rliable's point estimates (`metrics.aggregate_iqm`,
`aggregate_mean`, `probability_of_improvement`, the run-score distribution of
`library.create_performance_profile`) and its stratified-bootstrap percentile intervals
(`library.get_interval_estimates`, `StratifiedIndependentBootstrap` for the pair), as a Python
literal that is pasted into the test. The output is deterministic: rliable's bootstraps draw
from numpy's global RandomState (`np.random.choice`), whatever `random_state` says, so the
global state is seeded before each one.
"""

from __future__ import annotations

import pprint
import time

import numpy as np

SEED = 20211206  # the NeurIPS 2021 opening day: any fixed number
REPS = 50_000  # rliable's default for get_interval_estimates
PROFILE_REPS = 2_000  # rliable's default for create_performance_profile
THRESHOLDS = (0.5, 1.0, 2.0, 4.0, 8.0)  # on the scores' 0.5 grid: ties with τ count as not above


def synthetic_scores() -> dict[str, np.ndarray]:
    """The score matrices (runs, tasks) the reference numbers are computed on.

    "single": 16 runs of one task, a skewed mixture (three quarters exponential, a quarter far
    out near 6), rounded to 0.1 so that some runs tie; the IQM drops 4 runs from each end.
    "x" and "y": 10 runs × 5 tasks of two algorithms, tasks of increasing scale; x exponential
    (skewed), y normal; rounded to 0.5, so runs tie within an algorithm and across the two (the
    ½ of the probability of improvement), and 50 scores, not a multiple of 4: the IQM drops
    int(12.5) = 12 from each end.
    """
    rng = np.random.default_rng(0)
    far = rng.random((16, 1)) < 0.25
    single = np.round(np.where(far, rng.normal(6.0, 1.0, (16, 1)), rng.exponential(1.0, (16, 1))), 1)
    task = np.array([0.0, 1.0, 2.0, 4.0, 8.0])
    x = np.round(2 * (task + rng.exponential(1.5, (10, 5)))) / 2
    y = np.round(2 * (task + rng.normal(1.2, 1.0, (10, 5)))) / 2 + 0.0  # + 0.0: no -0.0
    return {"single": single, "x": x, "y": y}


def main() -> None:
    import rliable
    from rliable import library, metrics

    scores = synthetic_scores()
    started = time.perf_counter()
    out: dict[str, object] = {
        "rliable": getattr(rliable, "__version__", "1.2.0"),
        "checksums": {k: [float(v.sum()), float((v**2).sum())] for k, v in scores.items()},
        "reps": REPS,
        "profile_reps": PROFILE_REPS,
        "thresholds": list(THRESHOLDS),
    }

    def one(value: np.ndarray) -> float:
        return float(np.asarray(value).reshape(-1)[0])

    aggregates = {"iqm": metrics.aggregate_iqm, "mean": metrics.aggregate_mean}
    for name, aggregate in aggregates.items():
        np.random.seed(SEED)
        point, interval = library.get_interval_estimates(
            scores, lambda s, f=aggregate: np.array([f(s)]), reps=REPS,
            random_state=np.random.RandomState(SEED))
        out[name] = {k: one(point[k]) for k in scores}
        out[f"{name}_interval"] = {k: [float(v) for v in np.ravel(interval[k])] for k in scores}

    # As rliable's README computes it: a dict of (x, y) pairs, which get_interval_estimates
    # resamples with StratifiedIndependentBootstrap (each algorithm's runs on their own).
    np.random.seed(SEED)
    point, interval = library.get_interval_estimates(
        {"x,y": (scores["x"], scores["y"])}, metrics.probability_of_improvement, reps=REPS,
        random_state=np.random.RandomState(SEED))
    out["poi"] = {"x,y": one(point["x,y"]),
                  "y,x": float(metrics.probability_of_improvement(scores["y"], scores["x"])),
                  "single,x[:, :1]": float(metrics.probability_of_improvement(
                      scores["single"], scores["x"][:, :1]))}
    out["poi_interval"] = {"x,y": [float(v) for v in np.ravel(interval["x,y"])]}

    np.random.seed(SEED)
    profiles, bands = library.create_performance_profile(
        {"x": scores["x"], "y": scores["y"]}, np.array(THRESHOLDS), reps=PROFILE_REPS)
    out["profile"] = {k: [float(v) for v in profiles[k]] for k in ("x", "y")}
    out["profile_band"] = {k: [[float(v) for v in row] for row in np.asarray(bands[k])]
                           for k in ("x", "y")}
    out["seconds"] = round(time.perf_counter() - started, 1)
    pprint.pprint(out, width=100, sort_dicts=False)


if __name__ == "__main__":
    main()
