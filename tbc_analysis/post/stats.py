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
