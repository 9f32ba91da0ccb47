"""Bažant's size-effect law fit and the RILEM work of fracture (tbc_analysis.analytic.size_effect)."""

import math

import numpy as np
import pytest
from scipy import stats

from tbc_analysis.analytic import (fit_size_effect, senb_geometry_factor, senb_nominal_strength,
                                   senb_size_effect_g, senb_toughness, size_effect_strength,
                                   work_of_fracture)

D = np.array([60e-6, 120e-6, 240e-6, 480e-6])
BFT, D0, E = 30e6, 100e-6, 40e9


def test_g_of_half_notch_hand_value():
    # f(0.5) = 2.6625 (ASTM E399), k = 2/3 f = 1.775, g = k^2 = 3.150625
    assert senb_size_effect_g(0.5) == pytest.approx(3.150625, rel=1e-12)


def test_nominal_strength_and_g_reproduce_the_senb_formula():
    """K = sigma_N sqrt(D) sqrt(g) must equal ASTM E399's P S/(B W^1.5) f(a/W)."""
    P, W, b = 2e-3, 120e-6, 20e-6
    sN = senb_nominal_strength(P, 4 * W, b, W)
    assert sN == pytest.approx(1.5 * 2e-3 * 480e-6 / (20e-6 * 120e-6 ** 2), rel=1e-12)
    K = senb_toughness(P, 4 * W, b, W, 0.5 * W)
    assert sN * math.sqrt(W * senb_size_effect_g(0.5)) == pytest.approx(K, rel=1e-12)


def test_exact_law_data_recovers_its_parameters():
    s = size_effect_strength(D, BFT, D0)
    assert s[0] == pytest.approx(BFT / math.sqrt(1.6), rel=1e-12)  # D/D0 = 0.6
    fit = fit_size_effect(D, s, g=3.150625, young_Pa=E)
    assert fit.resolved and fit.n == 4
    assert fit.bft_Pa == pytest.approx(BFT, rel=1e-9)
    assert fit.d0_m == pytest.approx(D0, rel=1e-9)
    assert fit.residual_rel_max < 1e-9 and fit.residual_rel_sd < 1e-9
    # G_f = g (B f_t)^2 D0 / E = 3.150625 * 9e14 * 1e-4 / 4e10 = 7.0889 J/m^2
    assert fit.fracture_energy_J_m2 == pytest.approx(3.150625 * 9e14 * 1e-4 / 4e10, rel=1e-9)
    # K_inf = sqrt(E G_f) = sqrt(g) B f_t sqrt(D0) = 1.775 * 30e6 * 0.01 = 0.5325 MPa m^0.5
    assert fit.k_inf_Pa_sqrt_m == pytest.approx(0.5325e6, rel=1e-9)
    assert fit.k_inf_Pa_sqrt_m == pytest.approx(math.sqrt(E * fit.fracture_energy_J_m2), rel=1e-12)
    # the toughness form K(D) = K_inf sqrt(D/(D + D0)) tends to K_inf
    assert fit.toughness_Pa_sqrt_m(1.0) == pytest.approx(0.5325e6 * math.sqrt(1 / (1 + 1e-4)),
                                                        rel=1e-9)


def test_regression_and_standard_errors_match_scipy_linregress():
    rng = np.random.default_rng(7)
    DD = np.repeat(D[:3], 3)
    s = size_effect_strength(DD, BFT, D0) * (1 + 0.05 * rng.standard_normal(DD.size))
    fit = fit_size_effect(DD, s, g=3.150625, young_Pa=E, weighting="none")
    ref = stats.linregress(DD, 1 / s ** 2)
    assert fit.slope == pytest.approx(ref.slope, rel=1e-9)
    assert fit.intercept == pytest.approx(ref.intercept, rel=1e-9)
    assert fit.slope_se == pytest.approx(ref.stderr, rel=1e-9)
    assert fit.intercept_se == pytest.approx(ref.intercept_stderr, rel=1e-9)
    # cov(A, C) = -mean(D) var(A) for ordinary least squares
    assert fit.covariance == pytest.approx(-DD.mean() * ref.stderr ** 2, rel=1e-9)
    # propagated: K_inf = sqrt(g/A) -> relative se half that of A; G_f = g/(E A)
    assert fit.k_inf_se_Pa_sqrt_m / fit.k_inf_Pa_sqrt_m == pytest.approx(
        0.5 * ref.stderr / ref.slope, rel=1e-9)
    assert fit.fracture_energy_J_m2 == pytest.approx(3.150625 / (E * ref.slope), rel=1e-9)


def test_relative_weighting_is_the_weighted_fit_of_numpy_polyfit():
    """With weights 1/Y_fit (polyfit's w multiplies the residual) and cov scaled by
    chi2/(n - 2), np.polyfit is the same weighted regression."""
    rng = np.random.default_rng(3)
    DD = np.repeat(D[:3], 3)
    s = size_effect_strength(DD, BFT, D0) * (1 + 0.05 * rng.standard_normal(DD.size))
    fit = fit_size_effect(DD, s, g=3.150625, young_Pa=E)
    yfit = fit.slope * DD + fit.intercept
    coef, cov = np.polyfit(DD, 1 / s ** 2, 1, w=1 / yfit, cov=True)
    assert fit.slope == pytest.approx(coef[0], rel=1e-8)
    assert fit.intercept == pytest.approx(coef[1], rel=1e-8)
    assert fit.slope_se == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-6)
    assert fit.intercept_se == pytest.approx(math.sqrt(cov[1, 1]), rel=1e-6)
    assert fit.covariance == pytest.approx(cov[0, 1], rel=1e-6)
    with pytest.raises(ValueError, match="weighting must be"):
        fit_size_effect(DD, s, 3.15, E, weighting="chi2")


def test_propagated_errors_match_the_scatter_of_repeated_fits():
    """Monte Carlo: the sd of K_inf, D0 and B f_t over many noisy data sets equals the
    delta-method standard error of one fit (1 % noise: first order is accurate)."""
    rng = np.random.default_rng(11)
    DD = np.repeat(D[:3], 3)
    truth = size_effect_strength(DD, BFT, D0)
    fits = [fit_size_effect(DD, truth * (1 + 0.01 * rng.standard_normal(DD.size)), 3.150625, E)
            for _ in range(4000)]
    exact = fit_size_effect(DD, truth, 3.150625, E)
    se_mean = {k: np.mean([getattr(f, k + "_se" + u) for f in fits])
               for k, u in (("k_inf", "_Pa_sqrt_m"), ("d0", "_m"), ("bft", "_Pa"))}
    sd = {"k_inf": np.std([f.k_inf_Pa_sqrt_m for f in fits]),
          "d0": np.std([f.d0_m for f in fits]), "bft": np.std([f.bft_Pa for f in fits])}
    for k in sd:
        # the mean of s (not sigma) over dof = 7 is 0.96 sigma; 4000 samples: +-2 % on sd
        assert se_mean[k] == pytest.approx(sd[k], rel=0.1), k
    # the estimates are unbiased to first order
    assert np.mean([f.k_inf_Pa_sqrt_m for f in fits]) == pytest.approx(exact.k_inf_Pa_sqrt_m,
                                                                     rel=5e-3)


def test_no_size_effect_is_reported_unresolved():
    fit = fit_size_effect(D, [30e6, 31e6, 32e6, 33e6], 3.15, E)  # stronger when larger
    assert not fit.resolved
    assert math.isnan(fit.k_inf_Pa_sqrt_m) and math.isnan(fit.d0_m)
    assert fit.bft_Pa > 0


@pytest.mark.parametrize("sizes, strengths, match", [
    ([60e-6, 120e-6], [2e7, 1.5e7], ">= 3 points"),
    ([60e-6] * 3, [2e7, 2.1e7, 1.9e7], "at >= 2 sizes"),
    ([60e-6, 120e-6, -1.0], [2e7, 1.5e7, 1e7], "size_m must be in"),
    ([60e-6, 120e-6, 240e-6], [2e7, 0.0, 1e7], "strength_Pa must be in"),
])
def test_bad_fit_inputs_refused(sizes, strengths, match):
    with pytest.raises(ValueError, match=match):
        fit_size_effect(sizes, strengths, 3.15, E)


def test_triangle_curve_gives_its_exact_area():
    # rises to 2 mN at 1 um, falls to zero at 3 um: W_F = 0.5 * 2e-3 * 3e-6 = 3e-9 J
    d = np.concatenate([np.linspace(0, 1e-6, 7), np.linspace(1e-6, 3e-6, 12)[1:]])
    P = np.where(d <= 1e-6, 2e-3 * d / 1e-6, 2e-3 * (3e-6 - d) / 2e-6)
    w = work_of_fracture(d, P, thickness_m=20e-6, height_m=60e-6, notch_m=30e-6)
    assert w.work_J == pytest.approx(3e-9, rel=1e-12)
    assert w.ligament_area_m2 == pytest.approx(20e-6 * 30e-6, rel=1e-12)
    assert w.fracture_energy_J_m2 == pytest.approx(3e-9 / 6e-10, rel=1e-12)  # 5 J/m^2
    assert w.final_load_fraction == pytest.approx(0.0, abs=1e-12)


def test_work_is_taken_along_the_path():
    # load to 1 N at 2 mm, elastic unloading to zero at 1 mm: the enclosed triangle,
    # 0.5 * 1 * 2e-3 - 0.5 * 1 * 1e-3 = 5e-4 J
    d = np.array([0.0, 1e-3, 2e-3, 1.5e-3, 1e-3])
    P = np.array([0.0, 0.5, 1.0, 0.5, 0.0])
    assert work_of_fracture(d, P, 0.01, 0.02, 0.01).work_J == pytest.approx(5e-4, rel=1e-12)


def test_truncated_record_is_flagged_and_sine_area():
    d = np.linspace(0.0, 1e-6, 2001)
    P = 1e-3 * np.sin(math.pi * d / 1e-6)
    w = work_of_fracture(d, P, 20e-6, 60e-6, 30e-6)
    assert w.work_J == pytest.approx(2e-3 * 1e-6 / math.pi, rel=1e-6)
    half = work_of_fracture(d[:1501], P[:1501], 20e-6, 60e-6, 30e-6)
    assert half.final_load_fraction == pytest.approx(math.sin(0.75 * math.pi), rel=1e-9)
    # the area up to 3/4 of the base: (1 - cos(0.75 pi)) 1e-3 * 1e-6 / pi
    assert half.work_J == pytest.approx((1 - math.cos(0.75 * math.pi)) * 1e-9 / math.pi, rel=1e-6)


def test_work_of_fracture_refuses_notch_beyond_height():
    with pytest.raises(ValueError, match="notch_m must be in"):
        work_of_fracture([0, 1e-6], [0, 1e-3], 20e-6, 60e-6, 60e-6)
    assert senb_geometry_factor(0.5) == pytest.approx(2.6625)
