"""The statistics of `rlcli compare` (rlcli/compare/stats.py): against rliable's own numbers, against
scipy, on data where the answer is known by hand, and by the coverage of their intervals on
simulated data.

The method is Agarwal et al., "Deep Reinforcement Learning at the Edge of the Statistical
Precipice", NeurIPS 2021, whose authors' library is rliable. Every random draw has a fixed
seed, so every test is deterministic; each tolerance says how far a *different* seed could
plausibly land, from a binomial standard error or from a spread measured during development.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
import scipy.integrate
import scipy.stats

from rlcli.compare import stats
from rlcli.compare.stats import (
    bootstrap_interval,
    improvement_interval,
    iqm,
    mean_interval,
    performance_profile,
    probability_of_improvement,
    ranks,
)

ROOT = Path(__file__).resolve().parent.parent


def batch_mean(batch: np.ndarray) -> np.ndarray:
    """rliable's `aggregate_mean` of each matrix of a (reps, runs, tasks) batch: with the same
    runs on every task, the mean of the task means is the mean of all the scores."""
    return batch.mean(axis=(1, 2))


# --- 1. Against rliable's own numbers ----------------------------------------------------------

# Printed by `python benchmarks/rliable_reference.py` with rliable 1.2.0 (arch 7.2.0, numpy 2.4.6,
# scipy 1.17.1, pandas 2.3.3) in a throwaway venv; rliable is not a dependency of rlcli. Two
# runs printed the same numbers. Intervals: percentile method, 95%, stratified bootstrap,
# reps = 50,000 (the profile band: 2,000, rliable's default for create_performance_profile).
RLIABLE: dict[str, Any] = {
    "checksums": {"single": [42.5, 207.82999999999998], "x": [242.5, 1815.25],
                  "y": [208.5, 1384.25]},
    "thresholds": [0.5, 1.0, 2.0, 4.0, 8.0],
    "iqm": {"single": 1.9875, "x": 4.211538461538462, "y": 3.5576923076923075},
    "iqm_interval": {"single": [0.8875, 4.15],
                     "x": [3.5576923076923075, 4.865384615384615],
                     "y": [3.25, 3.8846153846153846]},
    "mean": {"single": 2.65625, "x": 4.85, "y": 4.17},
    "mean_interval": {"single": [1.525, 3.8937500000000003],
                      "x": [4.41, 5.3100000000000005],
                      "y": [3.9299999999999997, 4.41]},
    "poi": {"x,y": 0.5820000000000001, "y,x": 0.418, "single,x[:, :1]": 0.621875},
    "poi_interval": {"x,y": [0.469, 0.6910000000000001]},
    "profile": {"x": [0.96, 0.82, 0.64, 0.48, 0.22], "y": [0.88, 0.84, 0.7, 0.36, 0.2]},
    "profile_band": {"x": [[0.9, 0.74, 0.56, 0.4, 0.16], [1.0, 0.9, 0.72, 0.5604999999999973, 0.28]],
                     "y": [[0.82, 0.76, 0.62, 0.3, 0.2], [0.94, 0.92, 0.78, 0.4, 0.2]]},
}
REPS, PROFILE_REPS = 50_000, 2_000


def reference_script() -> ModuleType:
    """benchmarks/rliable_reference.py, for its `synthetic_scores` (numpy only; the script
    imports rliable inside main())."""
    spec = importlib.util.spec_from_file_location(
        "rliable_reference", ROOT / "benchmarks" / "rliable_reference.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def scores() -> dict[str, np.ndarray]:
    data: dict[str, np.ndarray] = reference_script().synthetic_scores()
    # The same matrices rliable saw (numpy does not promise Generator streams across versions:
    # if this fails, the data changed, not the statistics).
    for name, (total, squares) in RLIABLE["checksums"].items():
        assert data[name].sum() == pytest.approx(total, rel=1e-12)
        assert (data[name] ** 2).sum() == pytest.approx(squares, rel=1e-12)
    return data


def test_point_estimates_equal_rliables(scores: dict[str, np.ndarray]) -> None:
    """rliable 1.2.0's metrics.aggregate_iqm, aggregate_mean, probability_of_improvement and
    the run-score distribution of library.create_performance_profile, to 1e-12. The data tie
    (within a task and between x and y), the IQM of x and y trims int(12.5) = 12 of 50, and
    'single' (16 runs) against x's first task (10 runs) has unequal run counts."""
    for name, matrix in scores.items():
        assert iqm(matrix) == pytest.approx(RLIABLE["iqm"][name], abs=1e-12)
        assert mean_interval(matrix.ravel())[0] == pytest.approx(RLIABLE["mean"][name], abs=1e-12)
    x, y, single = scores["x"], scores["y"], scores["single"]
    poi = RLIABLE["poi"]
    assert probability_of_improvement(x, y) == pytest.approx(poi["x,y"], abs=1e-12)
    assert probability_of_improvement(y, x) == pytest.approx(poi["y,x"], abs=1e-12)
    assert probability_of_improvement(single, x[:, :1]) == pytest.approx(
        poi["single,x[:, :1]"], abs=1e-12)
    for name in ("x", "y"):
        fraction, _, _ = performance_profile(scores[name], RLIABLE["thresholds"],
                                             np.random.default_rng(0), reps=10)
        np.testing.assert_allclose(fraction, RLIABLE["profile"][name], rtol=0, atol=1e-12)


# rliable's endpoints and ours come from different random draws, so they differ by Monte Carlo
# error. The check is made where that error has a closed form, on the probability scale: a
# percentile q̂ of B replicates of the bootstrap distribution G has G(q̂) = p ± √(p(1−p)/B) (an
# order statistic), and our B replicates estimate G at any point with the same binomial error,
# so Ĝ_ours(q̂_rliable) − p has standard error √(2p(1−p)/B): 0.00099 at B = 50,000, 0.0049 at
# 2,000. The statistics here take few values (the scores are on a grid), G jumps at each of
# them, and the check is that p lies in [Ĝ(v−), Ĝ(v)], the jump at rliable's endpoint v, within
# Z standard errors. Z = 5: the spread of Ĝ measured over 40 seeds at such an endpoint was up to
# 1.3× the binomial value, so this is about 4 measured standard errors. (In development the
# largest of the 34 checks below was 1.9 standard errors; on the value scale the same check
# would need a tolerance per endpoint — our endpoints' spread over 100 seeds ranged from 0, a
# percentile inside a jump, to 0.015 — which is why it is made on the probability scale.)
Z = 5.0
# The same value computed in another order (rliable's 5.3100000000000005 is our 5.31).
ROUNDING = 1e-9


def assert_is_percentile(replicates: np.ndarray, value: float, p: float, reps: int) -> None:
    tolerance = Z * math.sqrt(2 * p * (1 - p) / reps)
    below = float(np.mean(replicates < value - ROUNDING))
    at_or_below = float(np.mean(replicates <= value + ROUNDING))
    assert below - tolerance <= p <= at_or_below + tolerance, (value, p, below, at_or_below)


def assert_same_interval(replicates: np.ndarray, ours: tuple[float, float],
                         theirs: list[float], reps: int) -> None:
    assert len(replicates) == reps
    # These replicates are the very ones the public function took its percentiles of.
    assert tuple(np.quantile(replicates, [0.025, 0.975])) == ours
    for value, p in zip(theirs, (0.025, 0.975), strict=True):
        assert_is_percentile(replicates, value, p, reps)


def test_bootstrap_intervals_agree_with_rliables(scores: dict[str, np.ndarray]) -> None:
    """rliable 1.2.0's library.get_interval_estimates (StratifiedBootstrap, percentile, 95%,
    50,000 reps) of the IQM and of the mean, on each matrix; and of the probability of
    improvement of x over y (StratifiedIndependentBootstrap), as in rliable's README."""
    for name, matrix in scores.items():
        for statistic, key in ((iqm, "iqm_interval"), (batch_mean, "mean_interval")):
            seen: list[np.ndarray] = []

            def recorded(batch: np.ndarray, statistic=statistic, seen=seen) -> np.ndarray:
                values = np.asarray(statistic(batch))
                seen.append(values)
                return values

            ours = bootstrap_interval(matrix, recorded, np.random.default_rng(1), reps=REPS)
            assert_same_interval(np.concatenate(seen), ours, RLIABLE[key][name], REPS)

    x, y = scores["x"], scores["y"]
    ours = improvement_interval(x, y, np.random.default_rng(1), reps=REPS)
    replicates = stats._improvement_replicates(x, y, np.random.default_rng(1), REPS)
    assert_same_interval(replicates, ours, RLIABLE["poi_interval"]["x,y"], REPS)


def test_profile_band_agrees_with_rliables(scores: dict[str, np.ndarray]) -> None:
    """rliable 1.2.0's library.create_performance_profile band (2,000 reps) at τ on the scores'
    grid, where ties with τ do not count as above it; for y at τ = 8 every resample gives 0.2
    (one task always above, the others never), a band of width 0."""
    tau = np.array(RLIABLE["thresholds"])
    for name in ("x", "y"):
        _, low, high = performance_profile(scores[name], tau, np.random.default_rng(1))
        replicates = stats._profile_replicates(scores[name], tau, np.random.default_rng(1),
                                               PROFILE_REPS)
        np.testing.assert_array_equal(np.quantile(replicates, [0.025, 0.975], axis=0),
                                      [low, high])
        band = RLIABLE["profile_band"][name]
        for j in range(len(tau)):
            assert_is_percentile(replicates[:, j], band[0][j], 0.025, PROFILE_REPS)
            assert_is_percentile(replicates[:, j], band[1][j], 0.975, PROFILE_REPS)


# --- 2. The IQM is scipy's 25% trimmed mean -----------------------------------------------------


def test_iqm_is_scipys_trimmed_mean() -> None:
    """scipy.stats.trim_mean(x, 0.25, axis=None), which rliable's aggregate_iqm calls: it drops
    int(0.25·n) scores from each end, also when n is not a multiple of 4 (n = 1, 2, 3, 5, ...)."""
    rng = np.random.default_rng(2)
    shapes = [(1,), (2,), (3,), (5,), (7,), (16,), (1, 1), (3, 2), (5, 3), (7, 1), (10, 5),
              (13, 7), (16, 3), (101, 1), (9, 11)]
    for shape in shapes:
        for draw in (rng.normal(size=shape), rng.exponential(size=shape),
                     np.round(rng.normal(size=shape)),  # many ties
                     ):
            assert iqm(draw) == pytest.approx(
                scipy.stats.trim_mean(draw, 0.25, axis=None), rel=1e-13, abs=1e-13)


def test_batched_iqm_is_the_iqm_of_each_replicate() -> None:
    """The (reps, runs, tasks) form the bootstrap uses gives, per replicate, what the 2-D call
    gives."""
    rng = np.random.default_rng(3)
    for shape in [(1, 1, 1), (4, 3, 1), (50, 5, 3), (20, 10, 5), (7, 13, 2)]:
        batch = rng.exponential(size=shape)
        expected = np.array([iqm(matrix) for matrix in batch], dtype=float)
        got = iqm(batch)
        assert isinstance(got, np.ndarray) and got.shape == (shape[0],)
        np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-14)


# --- 3. Probability of improvement where it is known ------------------------------------------


def test_probability_of_improvement_on_known_cases() -> None:
    """The definition (Agarwal et al. 2021, section 4): P(X > Y) + ½P(X = Y) over all pairs of
    runs of a task, averaged over tasks."""
    low, high = np.array([0.0, 1.0, 2.0]), np.array([5.0, 6.0, 7.0, 8.0])
    assert probability_of_improvement(high, low) == 1.0  # disjoint: every pair
    assert probability_of_improvement(low, high) == 0.0
    same = np.array([1.0, 2.0, 2.0, 3.0])
    assert probability_of_improvement(same, same) == 0.5  # identical samples
    # x = [1, 2, 3] against y = [2, 2, 4], by hand over the 9 pairs: 1 beats nothing; 2 ties
    # with both 2s (½ + ½) and loses to 4; 3 beats both 2s and loses to 4: (0 + 1 + 2)/9.
    x, y = np.array([1.0, 2.0, 3.0]), np.array([2.0, 2.0, 4.0])
    assert probability_of_improvement(x, y) == pytest.approx(3 / 9, abs=1e-15)
    assert probability_of_improvement(y, x) == pytest.approx(6 / 9, abs=1e-15)
    # Two tasks: that one (1/3) and a disjoint one (1): the average, 2/3.
    x2 = np.column_stack([x, [10.0, 11.0, 12.0]])
    y2 = np.column_stack([y, [0.0, 1.0, 2.0]])
    assert probability_of_improvement(x2, y2) == pytest.approx(2 / 3, abs=1e-15)


def test_probability_of_improvement_is_mann_whitney_and_symmetric() -> None:
    """P(X > Y) + P(Y > X) = 1 (ties count ½ to each), and per task the value is scipy's
    Mann–Whitney U over n_x·n_y, as rliable computes it; unequal run counts, ties."""
    rng = np.random.default_rng(4)
    for runs_x, runs_y, tasks in [(3, 5, 1), (10, 10, 4), (7, 2, 3), (16, 9, 2)]:
        x = np.round(rng.normal(0.3, 1.0, (runs_x, tasks)), 1)
        y = np.round(rng.normal(0.0, 1.0, (runs_y, tasks)), 1)
        forward, backward = probability_of_improvement(x, y), probability_of_improvement(y, x)
        assert forward + backward == pytest.approx(1.0, abs=1e-14)
        u = [scipy.stats.mannwhitneyu(x[:, t], y[:, t], alternative="greater").statistic
             for t in range(tasks)]
        assert forward == pytest.approx(np.mean(u) / (runs_x * runs_y), abs=1e-14)


# --- 4. Coverage of the intervals on simulated data --------------------------------------------

DATASETS = 2_000


def binomial_band(p: float, trials: int, also: int = 0) -> float:
    """Half-width of the two-sided 99.9% normal band of a frequency out of `trials` around p;
    `also`: the trials of a development measurement p came from, whose error adds."""
    variance = p * (1 - p) / trials + (p * (1 - p) / also if also else 0.0)
    return float(scipy.stats.norm.ppf(0.9995) * math.sqrt(variance))


def test_t_interval_covers_the_mean_95_percent_of_the_time() -> None:
    """Student's t interval is exact for normal data: 2,000 datasets of 16 N(3, 2²) draws, the
    frequency with which it holds 3 is within the 99.9% binomial band of 0.95 (±0.016)."""
    rng = np.random.default_rng(5)
    hits = 0
    for _ in range(DATASETS):
        _, low, high = mean_interval(rng.normal(3.0, 2.0, 16))
        hits += low <= 3.0 <= high
    assert abs(hits / DATASETS - 0.95) <= binomial_band(0.95, DATASETS)


# Population IQM of Exp(1): 2∫ x e^{-x} dx from q25 = ln(4/3) to q75 = ln 4, with
# ∫ x e^{-x} dx = −(x + 1) e^{-x}: 1 + 1.5 ln(4/3) − 0.5 ln 4 = 0.73838.
EXPONENTIAL_IQM = 1 + 1.5 * math.log(4 / 3) - 0.5 * math.log(4)
SHIFTS = np.arange(5.0)


# The percentile bootstrap undercovers at small n. Why: its distribution is the plug-in one,
# whose spread within each stratum is about √((n−1)/n) of the estimator's, and its percentiles
# are normal-like where Student's t would be wider; for the mean of normal data that predicts
# P(|T₄₉| ≤ 1.96·√(49/50)) = 0.942 at n = 50 and P(|T₁₅| ≤ 1.96·√(15/16)) = 0.923 at n = 16.
# How much, for the IQM: measured in development over 20,000 datasets each (1,000 reps, ±0.0017):
# 50 normal draws 0.9445, 50 exponential draws 0.9436 (the target is the population IQM, not the
# mean), 16 runs × 5 tasks of normals centred on 0..4 0.9362 (strata of 16 runs are small);
# also 16 normal draws 0.942, 16 exponential draws 0.938, 10 runs × 5 tasks 0.927. Each test
# asserts its dataset's coverage within the 99.9% band around its measured value, counting the
# error of both measurements (±0.018 to ±0.019); this run gives 0.948, 0.9475 and 0.9425. What
# a wrong bootstrap would give: one that pooled the runs of all tasks instead of resampling
# within each covered the shifted-tasks IQM 99.98% of the time (4,000 datasets); a 90% interval
# in place of the 95% one covers 0.898 (2,000 datasets of 50 normal draws).
@pytest.mark.parametrize(("draw", "truth", "measured"), [
    pytest.param(lambda rng: rng.normal(3.0, 2.0, 50), 3.0, 0.9445, id="normal-50"),
    pytest.param(lambda rng: rng.exponential(1.0, 50), EXPONENTIAL_IQM, 0.9436,
                 id="exponential-50"),
    pytest.param(lambda rng: rng.normal(SHIFTS, 1.0, (16, 5)), 2.0, 0.9362,
                 id="normal-16x5-tasks"),
])
def test_bootstrap_interval_of_the_iqm_covers_the_population_iqm(
        draw: Callable[[np.random.Generator], np.ndarray], truth: float, measured: float) -> None:
    """Stratified-bootstrap percentile intervals of the IQM (1,000 reps) over 2,000 datasets,
    against the population IQM: the mean of a symmetric distribution (the centre 2 of the
    equal mixture of N(0..4, 1)), or the exponential's computed exactly above."""
    rng = np.random.default_rng(6)
    hits = 0
    for _ in range(DATASETS):
        low, high = bootstrap_interval(draw(rng), iqm, rng, reps=1_000)
        hits += low <= truth <= high
    assert abs(hits / DATASETS - measured) <= binomial_band(measured, DATASETS, also=20_000)


def test_exponential_iqm_is_what_the_coverage_test_says() -> None:
    """The population IQM used above, by quadrature of x·e^{-x} between the quartiles."""
    integral, _ = scipy.integrate.quad(lambda v: v * math.exp(-v), math.log(4 / 3), math.log(4))
    assert integral / 0.5 == pytest.approx(EXPONENTIAL_IQM, rel=1e-12)


# --- 5. Ranks, the t interval by hand, determinism, inputs --------------------------------------


def test_ranks() -> None:
    """Rank 1 is the best; ties share the average rank; None and NaN are not ranked."""
    values = [3.0, 1.0, None, 3.0, float("nan"), 2.0]
    assert ranks(values, higher_is_better=True) == [1.5, 4.0, None, 1.5, None, 3.0]
    assert ranks(values, higher_is_better=False) == [3.5, 1.0, None, 3.5, None, 2.0]
    assert ranks([5.0, 5.0, 5.0], higher_is_better=True) == [2.0, 2.0, 2.0]
    assert ranks([None, float("nan")], higher_is_better=True) == [None, None]
    assert ranks([], higher_is_better=False) == []


def test_mean_interval_by_hand() -> None:
    """[1, 2, 3, 4, 5]: mean 3, s = √2.5, t(0.975; 4) = 2.7764451051977987 (tables), so the
    half-width is 2.7764451051977987·√2.5/√5 = 1.9632...; and scipy.stats.t.interval."""
    mean, low, high = mean_interval([1, 2, 3, 4, 5])
    half = 2.7764451051977987 * math.sqrt(2.5) / math.sqrt(5)
    assert (mean, low, high) == pytest.approx((3.0, 3.0 - half, 3.0 + half), abs=1e-12)
    values = np.random.default_rng(7).exponential(size=12)
    expected = scipy.stats.t.interval(0.9, len(values) - 1, loc=values.mean(),
                                      scale=scipy.stats.sem(values))
    assert mean_interval(values, confidence=0.9)[1:] == pytest.approx(expected, abs=1e-12)


def test_mean_interval_of_one_value_and_of_no_spread() -> None:
    """One value: the spread, hence the interval, is undefined. Equal values: the point,
    exactly (np.mean([0.1] * 3) is 0.10000000000000002)."""
    mean, low, high = mean_interval([2.5])
    assert mean == 2.5 and math.isnan(low) and math.isnan(high)
    assert mean_interval([0.1, 0.1, 0.1]) == (0.1, 0.1, 0.1)


def test_same_seed_same_numbers() -> None:
    """Every draw comes from the Generator passed in: the same seed gives identical intervals,
    another seed other ones (continuous scores, so the replicates differ)."""
    rng = np.random.default_rng(8)
    x, y = rng.normal(size=(10, 3)), rng.normal(0.5, 1.0, (8, 3))

    def everything(seed: int) -> list[float]:
        gen = np.random.default_rng(seed)
        profile = performance_profile(x, [-1.0, 0.0, 1.0], gen, reps=500)
        return [*bootstrap_interval(x, iqm, gen, reps=2_000),
                *improvement_interval(x, y, gen, reps=2_000),
                *np.concatenate(profile)]

    assert everything(11) == everything(11)
    assert everything(11) != everything(12)


def test_replicates_are_drawn_in_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    """A chunk holds at most ~_CHUNK_ELEMENTS numbers, and the chunks add up to reps, including
    a last partial one and a replicate larger than the limit."""
    assert sum(stats._chunks(10_000, 50)) == 10_000
    assert max(stats._chunks(10_000, 50)) * 50 <= stats._CHUNK_ELEMENTS
    monkeypatch.setattr(stats, "_CHUNK_ELEMENTS", 1_000)
    sizes: list[int] = []

    def recorded(batch: np.ndarray) -> np.ndarray:
        sizes.append(batch.shape[0])
        return np.asarray(iqm(batch))

    x = np.random.default_rng(9).normal(size=(30, 3))
    bootstrap_interval(x, recorded, np.random.default_rng(0), reps=1_001)
    assert sum(sizes) == 1_001 and max(sizes) * x.size <= 1_000 and len(sizes) == 91
    assert len(stats._improvement_replicates(x, x, np.random.default_rng(0), 7)) == 7
    assert stats._chunks(3, 5_000) == [1, 1, 1]


def test_inputs_are_checked() -> None:
    with pytest.raises(ValueError, match="tasks"):
        probability_of_improvement(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        mean_interval([1.0, float("nan")])
    with pytest.raises(ValueError, match="confidence"):
        bootstrap_interval([1.0, 2.0], iqm, np.random.default_rng(0), confidence=95)
    with pytest.raises(ValueError, match="empty"):
        mean_interval([])
    with pytest.raises(ValueError, match="empty"):
        iqm(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="finite"):
        iqm([1.0, 2.0, 3.0, float("nan")])  # sorted last, NaN would be trimmed away unseen
