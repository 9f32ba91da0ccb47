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
    assert r.passed and not r.resolved and r.n == 5
    assert r.relative_change == pytest.approx(1.0 / 509.4, rel=1e-9)
    # the same SE as scipy's paired t statistic: t = d / SE
    assert r.z == pytest.approx(stats.ttest_rel(half, FULL).statistic, rel=1e-12)


def test_the_verdict_is_against_the_standard_error_of_the_mean_peak():
    # FULL: sd = sqrt(325.2/4) = 9.017 MPa, SE of the mean = 4.032 MPa, 2 SE = 8.065 MPa
    se_m = np.std(FULL, ddof=1) / math.sqrt(5)
    assert quasi_static_check(FULL, FULL).se_mean_full == pytest.approx(se_m, rel=1e-12)
    assert se_m == pytest.approx(math.sqrt(325.2 / 4 / 5) * 1e6, rel=1e-9)
    # every packing +6 MPa +- 1: a resolved effect (SE_d = 0.354 MPa, z = 17) that is
    # smaller than the mean peak is known to (6 < 8.07 MPa): quasi-static by the rule
    half = FULL + np.array([5.0, 7.0, 6.0, 6.5, 5.5]) * 1e6
    r = quasi_static_check(FULL, half)
    assert r.mean_difference == pytest.approx(6.0e6, rel=1e-12)
    assert r.se_difference == pytest.approx(np.std([5, 7, 6, 6.5, 5.5], ddof=1) / math.sqrt(5)
                                            * 1e6, rel=1e-12)
    assert r.passed and r.resolved and r.z > 2
    assert r.z_mean == pytest.approx(6.0e6 / se_m, rel=1e-12)
    assert "quasi-static; rate effect" in r.text(1e-6, "MPa") and "resolved" in r.text()
    # +9 MPa: beyond 2 SE of the mean peak, not quasi-static
    r = quasi_static_check(FULL, FULL + np.array([8.0, 10.0, 9.0, 9.5, 8.5]) * 1e6)
    assert not r.passed and r.resolved
    assert "NOT quasi-static" in r.text(1e-6, "MPa")
    # a scatter of the paired changes larger than the shift: passes, effect not resolved
    r = quasi_static_check(FULL, FULL + np.array([3.0, -4.0, 2.0, -1.0, 5.0]) * 1e6)
    assert r.passed and not r.resolved


def test_the_two_standard_error_boundary():
    """A change of the mean just over 2 SE of the mean peak fails, just under it passes."""
    noise = np.array([1.0, -1.0, 0.5, -0.5, 0.0]) * 1e6
    se_m = np.std(FULL, ddof=1) / math.sqrt(5)
    assert not quasi_static_check(FULL, FULL + noise + 2.001 * se_m).passed
    assert quasi_static_check(FULL, FULL + noise + 1.999 * se_m).passed
    # the paired effect is resolved beyond 2 SE of the paired differences
    se_d = np.std(noise, ddof=1) / math.sqrt(5)
    assert quasi_static_check(FULL, FULL + noise + 2.001 * se_d).resolved
    assert not quasi_static_check(FULL, FULL + noise + 1.999 * se_d).resolved
    # identical peaks: no change and nothing resolved; a constant shift (SE_d = 0) is resolved
    assert quasi_static_check(FULL, FULL).passed and not quasi_static_check(FULL, FULL).resolved
    assert quasi_static_check(FULL, FULL + 1.0).resolved


def test_unpaired_uses_welch_standard_error():
    half = np.array([530.0, 512.0, 541.0, 520.0, 526.0, 533.0]) * 1e6
    r = quasi_static_check(FULL, half, paired=False)
    se = math.sqrt(FULL.var(ddof=1) / 5 + half.var(ddof=1) / 6)
    assert r.se_difference == pytest.approx(se, rel=1e-12)
    assert r.z == pytest.approx(stats.ttest_ind(half, FULL, equal_var=False).statistic, rel=1e-12)
    assert r.resolved == (abs(half.mean() - FULL.mean()) >= 2 * se)
    assert r.resolved  # +17.4 MPa against SE 6.1 MPa
    assert not r.passed  # and beyond 2 SE of the mean peak (8.07 MPa)


@pytest.mark.parametrize("full, half, kw, match", [
    (FULL[:4], FULL[:4], {}, "needs at least 5"),
    (FULL, FULL[:5].tolist() + [1e6], {}, "same packings at both rates"),
    (FULL, np.r_[FULL[:4], np.nan], {}, "must be finite"),
])
def test_bad_inputs_refused(full, half, kw, match):
    with pytest.raises(ValueError, match=match):
        quasi_static_check(full, half, **kw)


def test_false_alarm_rates_of_a_rate_independent_test():
    """With no rate effect at all (paired noise of sd 5 MPa), a resolved effect (|d| >= 2 SE_d,
    a t statistic of 4 dof beyond 2) happens with probability 2 (1 - F_t4(2)) = 11.6 %; a
    failed verdict needs |d| >= 2 SE_m = 8.07 MPa of a mean of sd 5/sqrt(5) MPa: 2 Phi(-3.61)
    = 0.03 %.  The simulated rates match both."""
    rng = np.random.default_rng(5)
    checks = [quasi_static_check(FULL, FULL + rng.normal(0, 5e6, 5)) for _ in range(20000)]
    resolved = sum(c.resolved for c in checks) / 20000
    failed = sum(not c.passed for c in checks) / 20000
    assert resolved == pytest.approx(2 * stats.t.sf(2.0, 4), abs=0.01)
    se_m = np.std(FULL, ddof=1) / math.sqrt(5)
    assert failed == pytest.approx(2 * stats.norm.sf(2 * se_m / (5e6 / math.sqrt(5))), abs=0.001)
