"""Sample statistics of an ensemble (packings, repetitions)."""
from __future__ import annotations

import math
from typing import Sequence


def mean_sd(values: Sequence[float], *, drop_nonfinite: bool = True) -> tuple[float, float, int]:
    """Mean, sample standard deviation (ddof 1; 0 for one value) and count of ``values``.

    ``drop_nonfinite``: None and NaN/inf values are left out of all three (no finite value
    gives (nan, nan, 0)); with False they are kept, so that one failed member makes the mean
    NaN instead of vanishing from the ensemble."""
    v = [math.nan if x is None else float(x) for x in values]
    if drop_nonfinite:
        v = [x for x in v if math.isfinite(x)]
    if not v:
        return math.nan, math.nan, 0
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
    return m, sd, len(v)


def batch_means_se(values: Sequence[float], n_batches: int = 8) -> float:
    """Standard error of the mean of a correlated series (a force over a time window, equally
    spaced samples) by non-overlapping batch means: the series cut into ``n_batches`` contiguous
    batches of equal length (the last ``len % n_batches`` samples dropped), SE = sd of the batch
    means / sqrt(n_batches).  Valid where a batch is longer than the correlation time; with too
    few samples (fewer than two per batch) it refuses rather than guesses."""
    if n_batches < 2:
        raise ValueError(f"batch_means_se: n_batches = {n_batches} must be >= 2")
    v = [float(x) for x in values]
    if any(not math.isfinite(x) for x in v):
        raise ValueError("batch_means_se: the series holds a NaN or inf")
    k = len(v) // n_batches
    if k < 2:
        raise ValueError(f"batch_means_se: {len(v)} samples are too few for {n_batches} batches of >= 2")
    means = [sum(v[i * k:(i + 1) * k]) / k for i in range(n_batches)]
    _, sd, _ = mean_sd(means)
    return sd / math.sqrt(n_batches)
