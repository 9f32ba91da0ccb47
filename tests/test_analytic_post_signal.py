"""dominant_period on synthetic sine + noise (the DEM force-fluctuation period helper)."""

import numpy as np
import pytest

from tbc_analysis.post import dominant_period

PERIOD = 25e-6  # column width 50 um / 2 m/s (SPEC section 2)


def _signal(seed=0, n=2000, dt=0.5e-6, noise=0.8):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    y = (3.0 + 40.0 * t / t[-1]  # mean force with a drift
         + np.sin(2 * np.pi * t / PERIOD + 0.3) + 0.3 * np.sin(2 * np.pi * t / (PERIOD / 3))
         + noise * rng.standard_normal(n))
    return t, y


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_spectrum_recovers_period(seed):
    t, y = _signal(seed)
    assert dominant_period(t, y) == pytest.approx(PERIOD, rel=0.01)


def test_autocorrelation_recovers_period():
    t, y = _signal(3, noise=0.5)
    assert dominant_period(t, y, method="autocorrelation") == pytest.approx(PERIOD, rel=0.03)


def test_off_bin_period_refined():
    # 40.37 cycles in the record: parabolic refinement should beat the raw bin spacing
    t = np.arange(4000) * 1e-6
    per = t[-1] / 40.37
    assert dominant_period(t, np.sin(2 * np.pi * t / per), pad_factor=1) == pytest.approx(per, rel=2e-3)


def test_validation():
    t = np.arange(100) * 1e-6
    with pytest.raises(ValueError, match="uniformly"):
        dominant_period(t ** 1.5, np.sin(t))
    with pytest.raises(ValueError, match="no variation"):
        dominant_period(t, np.ones_like(t))
    with pytest.raises(ValueError, match="equal length"):
        dominant_period(t, t[:-1])
    with pytest.raises(ValueError, match="method"):
        dominant_period(t, np.sin(t * 1e5), method="wavelet")


def test_mean_sd_matches_numpy_and_keeps_or_drops_failed_members():
    import math

    import numpy as np

    from tbc_analysis.post import mean_sd

    x = [0.3, 1.7, 2.2, 5.0, 4.1]
    m, sd, n = mean_sd(x)
    assert (m, n) == (pytest.approx(np.mean(x)), 5) and sd == pytest.approx(np.std(x, ddof=1))
    assert mean_sd([7.0]) == (7.0, 0.0, 1)
    assert mean_sd([None, math.nan])[2] == 0
    kept = mean_sd([1.0, math.nan, None], drop_nonfinite=False)
    assert kept[2] == 3 and math.isnan(kept[0]) and math.isnan(kept[1])
