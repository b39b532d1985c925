"""Statistics over seeds, after Agarwal et al., "Deep RL at the edge of the statistical precipice" (2021).

The interquartile mean (IQM: the mean of the middle 50 % of the runs, `scipy.stats.trim_mean` with 25 %
cut at each end, as rliable computes it), percentile bootstrap confidence intervals over runs, and the
probability of improvement P(X > Y) (ties count a half). The intervals come from `scipy.stats.bootstrap`
(percentile method, as rliable's default): rliable itself needs `arch < 8`, which does not import with the
pandas this project uses. With one task per row, rliable's stratified bootstrap is the plain bootstrap
over seeds used here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

IQM_CUT = 0.25  # trimmed from each end


@dataclass(frozen=True)
class Estimate:
    """A point estimate and its confidence interval (low == high == point for a single run)."""

    point: float
    low: float
    high: float


def iqm(values: np.ndarray, axis: int = -1) -> np.ndarray | float:
    """The interquartile mean along ``axis``: `trim_mean` with 25 % cut from each end (for 3 runs the mean of
    all three, for 4 the middle two, for 5 the middle three)."""
    return stats.trim_mean(np.asarray(values, dtype=np.float64), IQM_CUT, axis=axis)


def _bootstrap(data: tuple[np.ndarray, ...], statistic, confidence: float, resamples: int, seed: int):
    return stats.bootstrap(data, statistic, confidence_level=confidence, n_resamples=resamples,
                           method="percentile", vectorized=True, rng=np.random.default_rng(seed), axis=-1)


def _interval(point: float, ci) -> Estimate:
    low, high = float(ci.confidence_interval.low), float(ci.confidence_interval.high)
    # a degenerate sample (every run equal) has no spread: its interval is the point
    return Estimate(point, point if np.isnan(low) else low, point if np.isnan(high) else high)


def iqm_interval(values: np.ndarray, confidence: float = 0.95, resamples: int = 10000, seed: int = 0) -> Estimate:
    """The IQM of the runs ``values`` [n] with its percentile bootstrap interval over runs."""
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1 or len(x) == 0:
        raise ValueError(f"need a non-empty 1-D array of per-run scores, got shape {x.shape}")
    point = float(iqm(x))
    if len(x) == 1 or np.all(x == x[0]):
        return Estimate(point, point, point)
    return _interval(point, _bootstrap((x,), lambda a, axis=-1: iqm(a, axis=axis), confidence, resamples, seed))


def nested_iqm_interval(groups: list[np.ndarray], confidence: float = 0.95, resamples: int = 10000,
                        seed: int = 0) -> Estimate:
    """The IQM of every run of ``groups`` (one array of learner runs per encoder) with a two-level percentile
    bootstrap interval: each resample draws the encoders with replacement, then, within each encoder drawn, as
    many of its learner runs with replacement as it has, and takes the IQM of all the runs drawn. So an
    encoder's runs move together, and the interval holds both the encoders' and the learners' variance."""
    runs = [np.asarray(g, dtype=np.float64) for g in groups]
    if not runs or any(g.ndim != 1 or len(g) == 0 for g in runs):
        raise ValueError("need one non-empty 1-D array of learner-run scores per encoder")
    pooled = np.concatenate(runs)
    point = float(iqm(pooled))
    if len(pooled) == 1 or np.all(pooled == pooled[0]):
        return Estimate(point, point, point)
    rng = np.random.default_rng(seed)
    sizes = np.array([len(g) for g in runs])
    table = np.full((len(runs), sizes.max()), np.inf)  # padded: a shorter encoder's empty places sort last
    for e, g in enumerate(runs):
        table[e, :len(g)] = g
    encoders = rng.integers(0, len(runs), (resamples, len(runs)))
    n_within = sizes[encoders]  # [B, E]: each drawn encoder's own number of learner runs
    within = (rng.random((resamples, len(runs), table.shape[1])) * n_within[..., None]).astype(np.int64)
    draws = np.sort(table[encoders[..., None], within].reshape(resamples, -1), axis=1)
    drawn = np.where(np.arange(table.shape[1]) < n_within[..., None], 1, 0).reshape(resamples, -1).sum(axis=1)
    values = _trimmed_means(draws, drawn)
    tail = (1 - confidence) / 2 * 100
    low, high = np.percentile(values, [tail, 100 - tail])
    return Estimate(point, float(low), float(high))


def _trimmed_means(ordered: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per row of ``ordered`` (sorted, its first ``counts`` entries the values): the IQM as ``iqm`` cuts it,
    int(0.25 n) from each end."""
    cut = (IQM_CUT * counts).astype(np.int64)
    finite = np.where(np.arange(ordered.shape[1]) < counts[:, None], ordered, 0.0)
    sums = np.concatenate([np.zeros((len(ordered), 1)), np.cumsum(finite, axis=1)], axis=1)
    rows = np.arange(len(ordered))
    return (sums[rows, counts - cut] - sums[rows, cut]) / (counts - 2 * cut)


def improvement(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray | float:
    """P(X > Y): the share of run pairs (one of x, one of y) in which x scores more, ties counting a half."""
    a = np.moveaxis(np.asarray(x, dtype=np.float64), axis, -1)[..., :, None]
    b = np.moveaxis(np.asarray(y, dtype=np.float64), axis, -1)[..., None, :]
    return ((a > b) + 0.5 * (a == b)).mean(axis=(-2, -1))


def improvement_interval(x: np.ndarray, y: np.ndarray, confidence: float = 0.95, resamples: int = 10000,
                         seed: int = 0) -> Estimate:
    """P(X > Y) over runs with its percentile bootstrap interval (x and y resampled independently)."""
    a, b = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if a.ndim != 1 or b.ndim != 1 or not len(a) or not len(b):
        raise ValueError(f"need two non-empty 1-D arrays of per-run scores, got {a.shape} and {b.shape}")
    point = float(improvement(a, b))
    if (len(a) == 1 and len(b) == 1) or (np.all(a == a[0]) and np.all(b == b[0])):
        return Estimate(point, point, point)
    if len(a) == 1:  # a single run has nothing to resample: only the other side varies
        return _interval(point, _bootstrap((b,), lambda y, axis=-1: improvement(a, y, axis), confidence, resamples,
                                           seed))
    if len(b) == 1:
        return _interval(point, _bootstrap((a,), lambda x, axis=-1: improvement(x, b, axis), confidence, resamples,
                                           seed))
    return _interval(point, _bootstrap((a, b), improvement, confidence, resamples, seed))


def mean_band(curves: np.ndarray, confidence: float = 0.95, resamples: int = 2000,
              seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For curves [runs, steps]: the mean over runs at each step and its percentile bootstrap interval
    (low, high), resampling whole runs. One run gives a band of zero width."""
    c = np.asarray(curves, dtype=np.float64)
    if c.ndim != 2 or not c.size:
        raise ValueError(f"need curves as [runs, steps], got shape {c.shape}")
    mean = c.mean(axis=0)
    if len(c) == 1:
        return mean, mean.copy(), mean.copy()
    ci = _bootstrap((c.T,), lambda a, axis=-1: a.mean(axis=axis), confidence, resamples, seed)
    low = np.where(np.isnan(ci.confidence_interval.low), mean, ci.confidence_interval.low)
    high = np.where(np.isnan(ci.confidence_interval.high), mean, ci.confidence_interval.high)
    return mean, low, high
