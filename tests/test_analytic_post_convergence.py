"""Grid convergence (tbc_analysis.post.convergence) on sequences with known answers.

* manufactured f(h) = f0 + C h^p for several p and r: p and f0 exactly, the GCI from its
  closed form, the asymptotic ratio GCI_23 / (r^p GCI_12) = f1 / f2;
* oscillating, divergent and equal sequences are classified, never NaN;
* Celik et al. (2008, J. Fluids Eng. 130, 078001) Table 1, first column (the reattachment
  length on 18,000 / 8,000 / 4,500 cells, 2D): p = 1.53, phi_ext = 6.1685, e_a = 1.5 %,
  e_ext = 1.71 %, GCI_fine = 2.17 %;
* the least-squares fit over four or five grids;
* a real solver case with a known order: SPH heat conduction (cubic spline, h/dx = 2) of one
  Fourier mode of a periodic rod, whose decay rate tends to k^2 alpha at second order.
"""
import json
import math

import numpy as np
import pytest

from tbc_analysis.post import grid_convergence, least_squares_convergence


@pytest.mark.parametrize("p", [0.5, 1.0, 2.0, 3.7])
@pytest.mark.parametrize("r", [1.3, 2.0, 3.0])
@pytest.mark.parametrize("C", [4.2, -0.7])
def test_manufactured_sequence_recovers_order_and_limit(p, r, C):
    f0, h1 = 12.5, 0.1   # C h1^p well above round-off of f0 for every p
    h = [h1, r * h1, r * r * h1]
    f = [f0 + C * hh**p for hh in h]
    g = grid_convergence(h, f)
    assert g.kind == "monotonic" and g.converged
    assert g.p == pytest.approx(p, rel=1e-9)
    assert g.f_extrapolated == pytest.approx(f0, rel=1e-11)
    # closed forms: e_a = |C h1^p (r^p - 1) / f1|, GCI = 1.25 e_a / (r^p - 1) = 1.25 |C h1^p / f1|
    f1 = f0 + C * h1**p
    assert g.e_a == pytest.approx(abs(C * h1**p * (r**p - 1) / f1), rel=1e-9)
    assert g.gci_fine == pytest.approx(1.25 * abs(C * h1**p / f1), rel=1e-9)
    assert g.gci_coarse == pytest.approx(r**p * g.gci_fine, rel=1e-12)
    assert g.e_ext == pytest.approx(abs(C * h1**p / f0), rel=1e-9)
    assert g.asymptotic_ratio == pytest.approx(f[0] / f[1], rel=1e-9)
    assert g.uncertainty == pytest.approx(1.25 * abs(C) * h1**p, rel=1e-9)


def test_unequal_ratios_recover_order():
    f0, C, p = 3.0, 2.0, 1.6
    h = [0.1, 0.13, 0.21]
    g = grid_convergence(h, [f0 + C * hh**p for hh in h])
    assert g.p == pytest.approx(p, rel=1e-9)
    assert g.f_extrapolated == pytest.approx(f0, rel=1e-10)


def test_oscillating_sequence_is_flagged():
    g = grid_convergence([1.0, 2.0, 4.0], [5.58, 4.92, 6.11][::-1])    # ch4 series G's pattern, finest first
    assert g.kind == "oscillatory" and not g.converged
    assert g.p is None and g.f_extrapolated is None and g.gci_fine is None
    assert g.uncertainty == pytest.approx(0.5 * (6.11 - 4.92), rel=1e-12)
    assert "oscillatory" in g.note
    json.dumps(g.as_dict(), allow_nan=False)    # nothing NaN or infinite in the record


def test_divergent_and_degenerate_sequences_are_flagged():
    g = grid_convergence([1.0, 2.0, 4.0], [1.0, 1.1, 1.15])    # the change doubles on each refinement
    assert g.kind == "divergent" and g.p == pytest.approx(-1.0, rel=1e-12)
    assert g.f_extrapolated is None and g.gci_fine is None
    assert grid_convergence([1.0, 2.0, 4.0], [1.0, 1.1, 1.1]).kind == "divergent"
    assert grid_convergence([1.0, 2.0, 4.0], [1.1, 1.1, 1.0]).kind == "indeterminate"
    e = grid_convergence([1.0, 2.0, 4.0], [2.0, 2.0, 2.0])
    assert e.kind == "grid-independent" and e.gci_fine == 0.0 and e.f_extrapolated == 2.0
    for bad in (([1.0, 2.0], [1.0, 2.0]), ([2.0, 1.0, 4.0], [1.0, 2.0, 3.0]), ([1.0, 2.0, 4.0], [1.0, math.nan, 3.0])):
        with pytest.raises(ValueError):
            grid_convergence(*bad)


def test_celik_2008_table1_first_column():
    """Celik et al. 2008, Table 1, phi = dimensionless reattachment length, 2D, N = 18000/8000/4500."""
    N = np.array([18000.0, 8000.0, 4500.0])
    h = (1.0 / N) ** 0.5                         # h = (area / N)^(1/2), unit area
    g = grid_convergence(h, [6.063, 5.972, 5.863])
    assert g.r21 == pytest.approx(1.5, rel=1e-12) and g.r32 == pytest.approx(4.0 / 3.0, rel=1e-12)
    assert g.p == pytest.approx(1.53, abs=0.005)
    assert g.f_extrapolated == pytest.approx(6.1685, abs=5e-5)
    assert 100 * g.e_a == pytest.approx(1.5, abs=0.05)
    assert 100 * g.e_ext == pytest.approx(1.71, abs=0.005)
    assert 100 * g.gci_fine == pytest.approx(2.17, abs=0.005)


def test_least_squares_matches_three_grids_and_fits_more():
    h = [0.02, 0.04, 0.08]
    f = [1.0 + 0.3 * x**1.4 for x in h]
    g3, ls3 = grid_convergence(h, f), least_squares_convergence(h, f)
    assert ls3.p == pytest.approx(g3.p, rel=1e-7)
    assert ls3.f_extrapolated == pytest.approx(g3.f_extrapolated, rel=1e-10)
    # five grids with a small deterministic perturbation: the fit recovers p and f0 closely, sigma > 0
    h5 = 0.01 * 2.0 ** np.arange(5)
    noise = 1e-5 * np.array([1.0, -1.0, 0.5, -0.5, 0.2])
    ls = least_squares_convergence(h5, 7.0 - 2.0 * h5**2 + noise)
    assert ls.kind == "monotonic"
    assert ls.p == pytest.approx(2.0, abs=0.02)
    assert ls.f_extrapolated == pytest.approx(7.0, abs=2e-5)
    assert ls.sigma > 0
    assert ls.uncertainty >= abs(ls.f[0] - 7.0)          # the band holds the exact limit
    osc = least_squares_convergence([1.0, 2.0, 4.0, 8.0], [1.0, 1.2, 1.1, 1.3])
    assert osc.kind == "oscillatory" and osc.p is None
    assert osc.uncertainty == pytest.approx(0.15, rel=1e-12)
    div = least_squares_convergence([1.0, 2.0, 4.0, 8.0], [1.0, 1.5, 1.75, 1.875])   # steps halve towards coarse
    assert div.kind == "divergent" and div.p < 0


# ----------------------------------------------------------------------------- SPH heat conduction, order 2
def _mode_decay_rate(n, kernel="cubic", hdx=2.0):
    """The rod of test_sph_verification_1d.heat_rod with T = 10 K sin(pi x / L): the SPH decay rate
    of the mode divided by the exact one, k^2 alpha (dimensionless; 1 exactly).  The rate, not T
    at a time, so that the end time's last step (which differs between resolutions) does not enter."""
    from test_sph_verification_1d import heat_rod

    s, x, L, alpha = heat_rod(n, kernel, hdx, lambda x: 10.0 * np.sin(math.pi * x / 1e-4))
    w = np.sin(math.pi * x / L)
    amplitude = np.sum(s.T * w) / np.sum(w * w) / 10.0
    return -math.log(amplitude) / ((math.pi / L) ** 2 * alpha * s.time)


@pytest.mark.usefixtures("sph_serial")
def test_sph_heat_mode_observed_order_and_gci():
    ns = (20, 40, 80)
    f = [_mode_decay_rate(n) for n in ns[::-1]]           # finest first
    g = grid_convergence([1.0 / n for n in ns[::-1]], f)
    print("decay rate / exact", f, g)
    assert g.kind == "monotonic"
    assert g.p == pytest.approx(2.0, abs=0.05)             # the Laplacian's and the time step's order
    assert g.f_extrapolated == pytest.approx(1.0, abs=2e-5)
    assert abs(f[0] - 1.0) < 1e-3
    assert abs(f[0] - 1.0) <= g.uncertainty                 # the GCI band of the finest run holds the exact value
    assert g.asymptotic_ratio == pytest.approx(1.0, abs=2e-3)
