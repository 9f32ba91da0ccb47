"""The statistical quasi-static check (calibration.quasi_static), on synthetic peaks."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from calibration.quasi_static import quasi_static_check

FULL = np.array([504.0, 521.0, 498.0, 515.0, 509.0]) * 1e6  # Pa, five packings


def test_paired_hand_values_pass():
    # differences (MPa): +3, -4, +2, -1, +5 -> mean 1.0, deviations 2, -5, 1, -2, 4:
    # sd = sqrt(50/4) = 3.536, SE = sqrt(12.5/5) = 1.581
    half = FULL + np.array([3.0, -4.0, 2.0, -1.0, 5.0]) * 1e6
    r = quasi_static_check(FULL, half)
    assert r.mean_difference == pytest.approx(1.0e6, rel=1e-12)
    assert r.se_difference == pytest.approx(math.sqrt(12.5 / 5) * 1e6, rel=1e-12)
    assert r.passed and r.n == 5
    assert r.relative_change == pytest.approx(1.0 / 509.4, rel=1e-9)
    # the same SE as scipy's paired t statistic: t = d / SE
    assert r.z == pytest.approx(stats.ttest_rel(half, FULL).statistic, rel=1e-12)


def test_paired_systematic_shift_fails():
    # every packing +6 MPa +- 1: mean 6, SE = sd(5,7,6,6.5,5.5)/sqrt5 = 0.79/2.236 = 0.354
    half = FULL + np.array([5.0, 7.0, 6.0, 6.5, 5.5]) * 1e6
    r = quasi_static_check(FULL, half)
    assert r.mean_difference == pytest.approx(6.0e6, rel=1e-12)
    assert r.se_difference == pytest.approx(np.std([5, 7, 6, 6.5, 5.5], ddof=1) / math.sqrt(5)
                                            * 1e6, rel=1e-12)
    assert not r.passed and r.z > 2
    assert "NOT quasi-static" in r.text(1e-6, "MPa")


def test_the_two_standard_error_boundary():
    """A shift just over 2 SE fails, just under it passes."""
    noise = np.array([1.0, -1.0, 0.5, -0.5, 0.0]) * 1e6
    se = np.std(noise, ddof=1) / math.sqrt(5)
    assert not quasi_static_check(FULL, FULL + noise + 2.001 * se).passed
    assert quasi_static_check(FULL, FULL + noise + 1.999 * se).passed
    # identical peaks: no change at all passes; a constant non-zero shift (SE = 0) fails
    assert quasi_static_check(FULL, FULL).passed
    assert not quasi_static_check(FULL, FULL + 1.0).passed


def test_unpaired_uses_welch_standard_error():
    half = np.array([530.0, 512.0, 541.0, 520.0, 526.0, 533.0]) * 1e6
    r = quasi_static_check(FULL, half, paired=False)
    se = math.sqrt(FULL.var(ddof=1) / 5 + half.var(ddof=1) / 6)
    assert r.se_difference == pytest.approx(se, rel=1e-12)
    assert r.z == pytest.approx(stats.ttest_ind(half, FULL, equal_var=False).statistic, rel=1e-12)
    assert r.passed == (abs(half.mean() - FULL.mean()) < 2 * se)
    assert not r.passed  # +17.4 MPa against SE 6.1 MPa


@pytest.mark.parametrize("full, half, kw, match", [
    (FULL[:4], FULL[:4], {}, "needs at least 5"),
    (FULL, FULL[:5].tolist() + [1e6], {}, "same packings at both rates"),
    (FULL, np.r_[FULL[:4], np.nan], {}, "must be finite"),
])
def test_bad_inputs_refused(full, half, kw, match):
    with pytest.raises(ValueError, match=match):
        quasi_static_check(full, half, **kw)


def test_false_alarm_rate_of_a_rate_independent_test():
    """With no rate effect at all, |d| >= 2 SE (a t statistic of 4 dof beyond 2) happens
    with probability 2 (1 - F_t4(2)) = 11.6 %: the simulated rate matches it."""
    rng = np.random.default_rng(5)
    fails = sum(not quasi_static_check(FULL, FULL + rng.normal(0, 5e6, 5)).passed
                for _ in range(20000))
    assert fails / 20000 == pytest.approx(2 * stats.t.sf(2.0, 4), abs=0.01)
