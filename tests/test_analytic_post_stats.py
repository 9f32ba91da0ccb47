"""batch_means_se against the exact variance of the mean of an AR(1) series."""
import math

import numpy as np
import pytest

from tbc_analysis.post import batch_means_se


def _ar1(rng, n, phi, sigma=1.0):
    e = rng.normal(0.0, sigma, n)
    x = np.empty(n)
    x[0] = e[0] / math.sqrt(1.0 - phi ** 2)       # stationary start
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


def test_batch_means_se_matches_the_ar1_variance_of_the_mean():
    # x_t = phi x_{t-1} + e_t: the variance of the mean of n samples tends to sigma^2 / ((1 - phi)^2 n);
    # the naive sd / sqrt(n) misses the factor (1 + phi) / (1 - phi) = 9 in variance at phi = 0.8
    rng = np.random.default_rng(7)
    n, phi, reps = 4000, 0.8, 300
    exact = 1.0 / ((1.0 - phi) ** 2 * n)
    se2 = [batch_means_se(_ar1(rng, n, phi), n_batches=8) ** 2 for _ in range(reps)]
    # E[SE^2] = exact up to the finite-n bias O(1/(n_batch (1 - phi))) and the sampling of 300 reps (8 %)
    assert np.mean(se2) == pytest.approx(exact, rel=0.15)
    x = _ar1(rng, n, phi)
    assert batch_means_se(x) > 2.0 * x.std() / math.sqrt(n)


def test_batch_means_se_white_noise_and_bad_input():
    rng = np.random.default_rng(3)
    se2 = [batch_means_se(rng.normal(5.0, 2.0, 1600), 16) ** 2 for _ in range(400)]
    assert np.mean(se2) == pytest.approx(4.0 / 1600, rel=0.12)    # sampling of 400 reps: 3.7 % (1 sd)
    x = rng.normal(5.0, 2.0, 1600)
    with pytest.raises(ValueError, match="too few"):
        batch_means_se([1.0, 2.0, 3.0], 8)
    with pytest.raises(ValueError, match="NaN"):
        batch_means_se([1.0, float("nan")] * 20)
    with pytest.raises(ValueError, match="n_batches"):
        batch_means_se(x, 1)
