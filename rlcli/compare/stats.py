"""The statistics of `rlcli compare`: means with Student-t intervals, interquartile means with
stratified-bootstrap intervals, probabilities of improvement and run-score distributions.

The aggregate measures and their intervals follow Agarwal, Schwarzer, Castro, Courville and
Bellemare, "Deep Reinforcement Learning at the Edge of the Statistical Precipice", NeurIPS 2021
(the method of the `rliable` library): few runs per task, so point estimates come with
*stratified* bootstrap intervals (runs resampled within each task, the tasks kept), the IQM
rather than the mean or median as the aggregate, and P(X > Y) rather than a difference of means
to say whether one algorithm beats another.

Scores are matrices of shape (runs, tasks); a 1-D array is one task. Every random draw comes
from the `numpy.random.Generator` passed in, so the same seed gives the same numbers. Scores
must be finite: a run that failed has no score and is dropped by the caller.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import scipy.stats
from numpy.typing import ArrayLike

CONFIDENCE = 0.95
BOOTSTRAP_REPS = 10_000  # default replications
PROFILE_REPS = 2_000  # the paper's (and rliable's) default for performance profiles

# The fraction of scores the IQM drops from each end (Agarwal et al. 2021, section 4).
_TRIM = 0.25
# Largest number of elements a chunk of bootstrap replicates may hold (the resampled scores,
# or the pairwise comparisons of the probability of improvement): ~4·10^6 float64 is ~34 MB,
# so the replicates' temporaries stay around a hundred megabytes however many reps are asked.
_CHUNK_ELEMENTS = 1 << 22


def mean_interval(values: ArrayLike, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """(mean, low, high): the Student-t interval of the mean of 1-D values.

    With one value the spread, hence the interval, is undefined: (v, nan, nan). With no spread
    (all values equal) the interval is the point: (v, v, v), exactly, not up to rounding.
    """
    x = _finite(values, "values")
    if x.ndim != 1:
        raise ValueError(f"values must be 1-D, not of shape {x.shape}")
    _check_confidence(confidence)
    n = x.size
    if np.all(x == x[0]):
        # Also covers n == 1's point; the t formula would leave rounding noise around it.
        v = float(x[0])
        return (v, v, v) if n > 1 else (v, float("nan"), float("nan"))
    mean = float(np.mean(x))
    half = float(scipy.stats.t.ppf((1 + confidence) / 2, n - 1) * np.std(x, ddof=1) / np.sqrt(n))
    return mean, mean - half, mean + half


def iqm(scores: ArrayLike) -> float | np.ndarray:
    """Interquartile mean (Agarwal et al. 2021): the mean of the middle 50% of all the scores,
    runs × tasks pooled, as `scipy.stats.trim_mean(scores, 0.25, axis=None)` computes it —
    int(0.25·n) scores are dropped from each end.

    A 1-D or 2-D array gives a float. A 3-D array (reps, runs, tasks) is a batch of matrices, as
    the bootstrap makes them, and gives the (reps,) IQMs of its matrices.
    """
    # Checked here too, although the bootstrap's batches are finite: sorting puts NaN last, where
    # it would be trimmed away without a word.
    a = _finite(scores, "scores")
    if a.ndim > 3:
        raise ValueError(f"scores must have at most 3 axes (reps, runs, tasks), not {a.shape}")
    batch = a.reshape(a.shape[0], -1) if a.ndim == 3 else a.reshape(1, -1)
    n = batch.shape[1]
    cut = int(_TRIM * n)
    if cut > 0:
        # A full sort rather than np.partition at the two cut points: numpy's (SIMD) sort was
        # 2-5x faster than a two-point partition for rows of 16 to 10^5 scores.
        batch = np.sort(batch, axis=1)
    middle = batch[:, cut : n - cut].mean(axis=1)
    return middle if a.ndim == 3 else float(middle[0])


def bootstrap_interval(
    scores: ArrayLike,
    statistic: Callable[[np.ndarray], ArrayLike],
    rng: np.random.Generator,
    *,
    reps: int = BOOTSTRAP_REPS,
    confidence: float = CONFIDENCE,
) -> tuple[float, float]:
    """Stratified-bootstrap percentile interval of a statistic of scores (runs, tasks).

    Each replicate resamples the runs with replacement independently within each task (the
    paper's stratified bootstrap, rliable's `StratifiedBootstrap`), so every replicate keeps
    all the tasks; `statistic` maps a (reps, runs, tasks) batch to its (reps,) values (`iqm` is
    one). Returns the (1 − c)/2 and (1 + c)/2 percentiles of the replicates.
    """
    x = _matrix(scores, "scores")
    _check_confidence(confidence)
    _check_reps(reps)
    return _percentiles(_bootstrap_replicates(x, statistic, rng, reps), confidence)


def probability_of_improvement(x: ArrayLike, y: ArrayLike) -> float:
    """P(X > Y) + ½P(X = Y) per task, averaged over the tasks (Agarwal et al. 2021, section 4):
    the chance that a run of X on a task beats a run of Y on the same task.

    Per task this is the Mann–Whitney U statistic over n_x·n_y, counting every pair of runs.
    x is (runs_x, tasks) and y (runs_y, tasks), with the same tasks; 1-D arrays are one task.
    """
    a, b = _pair(x, y)
    return float(_improvement(a[None], b[None])[0])


def improvement_interval(
    x: ArrayLike,
    y: ArrayLike,
    rng: np.random.Generator,
    *,
    reps: int = BOOTSTRAP_REPS,
    confidence: float = CONFIDENCE,
) -> tuple[float, float]:
    """Stratified-bootstrap percentile interval of `probability_of_improvement(x, y)`.

    X's and Y's runs are resampled independently of each other, within each task (rliable's
    `StratifiedIndependentBootstrap`): the two algorithms' runs are separate samples, not pairs.
    """
    a, b = _pair(x, y)
    _check_confidence(confidence)
    _check_reps(reps)
    return _percentiles(_improvement_replicates(a, b, rng, reps), confidence)


def performance_profile(
    scores: ArrayLike,
    thresholds: ArrayLike,
    rng: np.random.Generator,
    *,
    reps: int = PROFILE_REPS,
    confidence: float = CONFIDENCE,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run-score distribution (Agarwal et al. 2021, section 4): for each threshold τ, the
    fraction of runs with a score above τ, over all runs of all tasks, each task weighted
    equally; with its stratified-bootstrap percentile band.

    Returns (fraction, low, high), each of len(thresholds).
    """
    x = _matrix(scores, "scores")
    tau = np.asarray(thresholds, dtype=float)
    if tau.ndim != 1 or np.isnan(tau).any():
        raise ValueError("thresholds must be a 1-D array of numbers")
    _check_confidence(confidence)
    _check_reps(reps)
    replicates = _profile_replicates(x, tau, rng, reps)
    low, high = np.quantile(replicates, [(1 - confidence) / 2, (1 + confidence) / 2], axis=0)
    return _profile(x[None], tau)[0], low, high


def ranks(values: Sequence[float | None], *, higher_is_better: bool) -> list[float | None]:
    """Rank 1 is the best; ties share the average of the ranks they span (1, 2.5, 2.5, 4).
    None and NaN values have no rank (None) and take no rank from the others."""
    kept = [i for i, v in enumerate(values) if v is not None and not np.isnan(v)]
    result: list[float | None] = [None] * len(values)
    if not kept:
        return result
    chosen = np.array([values[i] for i in kept], dtype=float)
    # rankdata gives rank 1 to the smallest value: negate so that it goes to the best one.
    order = scipy.stats.rankdata(-chosen if higher_is_better else chosen, method="average")
    for i, r in zip(kept, order, strict=True):
        result[i] = float(r)
    return result


# --- helpers ----------------------------------------------------------------------------------


def _finite(values: ArrayLike, name: str) -> np.ndarray:
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError(f"{name} is empty")
    if not np.isfinite(x).all():
        raise ValueError(f"{name} must be finite (drop the runs that have no score)")
    return x


def _matrix(scores: ArrayLike, name: str) -> np.ndarray:
    """Scores as a (runs, tasks) matrix; a 1-D array is one task."""
    x = _finite(scores, name)
    if x.ndim == 1:
        return x[:, None]
    if x.ndim != 2:
        raise ValueError(f"{name} must be (runs, tasks) or 1-D, not of shape {x.shape}")
    return x


def _pair(x: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    a, b = _matrix(x, "x"), _matrix(y, "y")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"x has {a.shape[1]} tasks and y {b.shape[1]}: they must be the same")
    return a, b


def _check_confidence(confidence: float) -> None:
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), not {confidence}")


def _check_reps(reps: int) -> None:
    if reps < 1:
        raise ValueError(f"reps must be at least 1, not {reps}")


def _chunks(reps: int, per_rep: int) -> list[int]:
    """Replicates per chunk, so that a chunk holds at most ~_CHUNK_ELEMENTS elements."""
    size = max(1, _CHUNK_ELEMENTS // max(per_rep, 1))
    return [min(size, reps - start) for start in range(0, reps, size)]


def _resample(x: np.ndarray, size: int, rng: np.random.Generator) -> np.ndarray:
    """`size` stratified resamples of x (runs, tasks): (size, runs, tasks), where column t of
    each resample is drawn with replacement from x's column t alone (the stratum)."""
    runs, tasks = x.shape
    index = rng.integers(0, runs, size=(size, runs, tasks))
    return x[index, np.arange(tasks)]


def _bootstrap_replicates(x: np.ndarray, statistic: Callable[[np.ndarray], ArrayLike],
                          rng: np.random.Generator, reps: int) -> np.ndarray:
    """The (reps,) values of statistic on stratified resamples of x (runs, tasks)."""
    return np.concatenate([
        np.asarray(statistic(_resample(x, size, rng)), dtype=float).reshape(size)
        for size in _chunks(reps, x.size)
    ])


def _improvement_replicates(a: np.ndarray, b: np.ndarray, rng: np.random.Generator,
                            reps: int) -> np.ndarray:
    """The (reps,) probabilities of improvement of independent stratified resamples of a and b."""
    # One replicate compares every run of X with every run of Y on every task.
    per_rep = a.shape[0] * b.shape[0] * a.shape[1]
    return np.concatenate([
        _improvement(_resample(a, size, rng), _resample(b, size, rng))
        for size in _chunks(reps, per_rep)
    ])


def _profile_replicates(x: np.ndarray, tau: np.ndarray, rng: np.random.Generator,
                        reps: int) -> np.ndarray:
    """The (reps, len(tau)) run-score distributions of stratified resamples of x."""
    return np.concatenate([
        _profile(_resample(x, size, rng), tau) for size in _chunks(reps, x.size * tau.size)
    ])


def _improvement(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Probability of improvement of each of a batch of pairs: a (reps, runs_x, tasks) and
    b (reps, runs_y, tasks) give (reps,)."""
    left, right = a[:, :, None, :], b[:, None, :, :]
    # Counting, over all pairs of runs, wins as 1 and ties as ½ is U / (n_x n_y) per task.
    per_task = (left > right).mean(axis=(1, 2)) + 0.5 * (left == right).mean(axis=(1, 2))
    return per_task.mean(axis=1)


def _profile(batch: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Fraction of scores above each τ of each matrix of a (reps, runs, tasks) batch: (reps,
    len(tau)). Each task has the same number of runs, so the pooled fraction over runs × tasks
    is the average over tasks of each task's fraction."""
    return (batch[..., None] > tau).mean(axis=(1, 2))


def _percentiles(replicates: np.ndarray, confidence: float) -> tuple[float, float]:
    # Linear interpolation between order statistics: numpy's default, which is what rliable's
    # intervals (arch's `conf_int(method="percentile")`, np.percentile) use.
    low, high = np.quantile(replicates, [(1 - confidence) / 2, (1 + confidence) / 2])
    return float(low), float(high)
