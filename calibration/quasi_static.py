"""The statistical quasi-static check of a virtual test (issue #23, decision 2).

A test is quasi-static when halving its loading rate does not change its result
beyond what the packings scatter.  The peak of one small specimen moves by several
per cent with any change of its loading history (``calibration/README.md`` §4), so
a per-specimen threshold cannot be resolved; the check is made on the mean over
independent packings instead, by the issue's rule::

    d̄     = mean(peak_i(half rate)) − mean(peak_i(full rate))
    SE_m   = sd(peak_i(full rate)) / sqrt(n)           the standard error of the mean peak
    pass   ⇔  |d̄| < 2 SE_m                               (n ≥ 5 packings)

so a test passes when its rate effect is smaller than the ensemble resolves the peak
itself: the calibrated property is then the same at either rate, to its own
uncertainty.  Beside the verdict the rate effect is measured, paired by packing (the
same packing at both rates, so the packings' scatter cancels)::

    d_i = peak_i(half) − peak_i(full),   SE_d = sd(d_i) / sqrt(n)
    resolved ⇔ |d̄| ≥ 2 SE_d

A test can pass and still have a resolved effect (measured 2026-12-24: the 60 µm bend,
−0.64 ± 0.21 % at half rate, z = −3.1, while the mean peak's own SE is 16 %): the
report gives both, and the effect's size says whether it matters.

For two sets of different packings (``paired=False``) SE_d is Welch's, SE =
sqrt(s_full²/n_full + s_half²/n_half).  Two standard errors is the two-sided 95 %
normal bound.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: fewest packings the check accepts (issue #23)
MIN_PACKINGS = 5


@dataclass(frozen=True)
class QuasiStaticCheck:
    """Outcome of :func:`quasi_static_check` (peaks in the unit they were given in)."""

    n: int                   #: packings (pairs when paired)
    mean_full: float         #: mean peak at the full loading rate
    mean_half: float         #: mean peak at half the loading rate
    mean_difference: float   #: d̄ = mean(half) − mean(full)
    se_difference: float     #: standard error of d̄ (paired, or Welch's)
    se_mean_full: float      #: standard error of the mean peak at the full rate, sd/sqrt(n)
    paired: bool
    passed: bool             #: |d̄| < 2 SE_m (the issue's rule)

    @property
    def resolved(self) -> bool:
        """The rate effect is measurable: |d̄| >= 2 SE_d (paired by packing by default)."""
        return self.mean_difference != 0.0 and not abs(self.mean_difference) < 2.0 * self.se_difference

    @property
    def z_mean(self) -> float:
        """d̄ / SE_m (|z_mean| < 2 passes)."""
        if self.se_mean_full > 0:
            return self.mean_difference / self.se_mean_full
        return 0.0 if self.mean_difference == 0 else math.copysign(math.inf, self.mean_difference)

    @property
    def relative_change(self) -> float:
        """d̄ / mean(full) [-]."""
        return self.mean_difference / self.mean_full if self.mean_full else math.nan

    @property
    def z(self) -> float:
        """d̄ / SE_d (|z| >= 2: the rate effect is resolved)."""
        if self.se_difference > 0:
            return self.mean_difference / self.se_difference
        return 0.0 if self.mean_difference == 0 else math.copysign(math.inf, self.mean_difference)

    def text(self, unit_scale: float = 1.0, unit: str = "") -> str:
        u = f" {unit}" if unit else ""
        return (f"mean {self.mean_full * unit_scale:.4g}{u} -> {self.mean_half * unit_scale:.4g}{u} "
                f"at half rate ({self.relative_change:+.2%}), difference "
                f"{self.mean_difference * unit_scale:+.3g} against the mean peak's SE "
                f"{self.se_mean_full * unit_scale:.3g}{u} (n = {self.n}): "
                + ("quasi-static" if self.passed else "NOT quasi-static (|d| >= 2 SE of the mean)")
                + f"; rate effect {self.mean_difference * unit_scale:+.3g} ± "
                f"{self.se_difference * unit_scale:.3g}{u} (1 SE{', paired' if self.paired else ''}"
                f"): {'resolved' if self.resolved else 'not resolved'}")


def quasi_static_check(peaks_full, peaks_half, paired: bool = True,
                       min_packings: int = MIN_PACKINGS) -> QuasiStaticCheck:
    """Does halving the loading rate change the mean peak by less than 2 standard errors
    of that mean?  (And is the rate effect, paired by packing, resolved?)

    ``peaks_full``, ``peaks_half``: the peak (stress in Pa, load in N, …) of each
    packing at the full and at half the loading rate; with ``paired`` (default) the
    same packings in the same order.  Raises ValueError for fewer than
    ``min_packings`` packings, unequal paired lengths or non-finite peaks.
    """
    a = np.asarray(peaks_full, dtype=float).ravel()
    b = np.asarray(peaks_half, dtype=float).ravel()
    for name, v in (("peaks_full", a), ("peaks_half", b)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be finite; got {v.tolist()}")
        if v.size < min_packings:
            raise ValueError(f"{name}: {v.size} packing(s); the quasi-static check needs at "
                             f"least {min_packings}")
    if paired:
        if a.size != b.size:
            raise ValueError(f"paired check: peaks_full has {a.size} packings, peaks_half "
                             f"{b.size}; give the same packings at both rates")
        d = b - a
        mean_d = float(d.mean())
        se = float(d.std(ddof=1) / math.sqrt(d.size))
        n = int(d.size)
    else:
        mean_d = float(b.mean() - a.mean())
        se = float(math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size))
        n = int(min(a.size, b.size))
    se_mean = float(a.std(ddof=1) / math.sqrt(a.size))
    passed = mean_d == 0.0 or abs(mean_d) < 2.0 * se_mean
    return QuasiStaticCheck(n=n, mean_full=float(a.mean()), mean_half=float(b.mean()),
                            mean_difference=mean_d, se_difference=se, se_mean_full=se_mean,
                            paired=paired, passed=bool(passed))
