"""The absorbing (sponge) layer of sph_ext.absorbing: its profile, its energy bookkeeping and
how much of a stress wave it sends back, on a 1D elastic bar with fixed ends.

Reference: with fixed ends and no layer the wave energy stays in the bar (only the artificial
viscosity takes some); an ideal absorber leaves none. The set-up: a Gaussian velocity pulse
(half-width w = 20 um) in the middle of a 400 um bar, which splits into two waves that travel
to the ends; after six transit times the mechanical energy left in the bar (kinetic + elastic
sigma^2 / 2M) is measured with and without layers of L = 4 w at both ends.
"""
import numpy as np
import pytest

import sph_ext as sx
from sph_ext import absorbing
from sph_ext import materials as M

RHO, G, K = 5850.0, 95.31e9, 130.95e9
C = absorbing.longitudinal_wave_speed(RHO, K, G)


def test_layer_rates_profile_and_refusals():
    x = np.array([[-5.0], [0.0], [0.5], [1.0], [1.5], [2.0], [3.0], [4.0]])
    z = absorbing.layer_rates(x, [0.0], [1.0], thickness_m=2.0, wave_speed_m_s=4.0, strength=3.0)
    zmax = 3.0 * 4.0 / 2.0
    assert z == pytest.approx(zmax * np.array([1.0, 0.0, 0.0, 0.0, 0.0625, 0.25, 1.0, 1.0]))
    # 2D: the distance to the box, not the sum of the per-axis distances
    z2 = absorbing.layer_rates(np.array([[1.6, 1.8]]), [0.0, 0.0], [1.0, 1.0], 2.0, 4.0, 3.0)
    assert z2[0] == pytest.approx(zmax * (1.0 / 2.0) ** 2)
    with pytest.raises(ValueError, match="thickness_m"):
        absorbing.layer_rates(x, [0.0], [1.0], 0.0, 4.0)
    with pytest.raises(ValueError, match="inner_lo"):
        absorbing.layer_rates(x, [1.0], [0.0], 1.0, 4.0)
    with pytest.raises(ValueError, match="damping"):
        sim = sx.Simulation(1)
        m = sim.add_material(M.material(M.linear_eos(RHO, 1000.0)))
        sim.add_block(x, m, 1.0, damping=-1.0)
    assert absorbing.longitudinal_wave_speed(RHO, K, G) == pytest.approx(np.sqrt((K + 4 * G / 3) / RHO))


def _bar(layer_m: float, strength: float, dx=1e-6, inner=400e-6, width=20e-6, transits=6.0):
    sim = sx.Simulation(1, kernel="wendland", av_alpha=1.0, av_beta=2.0)
    m = sim.add_material(M.material(M.linear_eos(RHO, np.sqrt(K / RHO)), M.elastic(G)))
    x = (np.arange(int(round((inner + 2 * layer_m) / dx))) + 0.5)[:, None] * dx - layer_m
    v = 10.0 * np.exp(-((x[:, 0] - 0.5 * inner) / width) ** 2)
    fixed = (x[:, 0] < -layer_m + 2 * dx) | (x[:, 0] > inner + layer_m - 2 * dx)
    zeta = absorbing.layer_rates(x, [0.0], [inner], layer_m, C, strength) if layer_m > 0 else None
    sim.add_block(x, m, dx, velocity=v[:, None], fixed=fixed.astype(np.int8), h_over_dx=1.3, damping=zeta)
    s = sim.build()
    mod = K + 4 * G / 3

    def mech():
        X = np.array(s.x)[:, 0]
        inside = (X > 0) & (X < inner)
        sig = np.array(s.S)[:, 0, 0] - np.array(s.p)
        vol = np.array(s.mass) / np.array(s.rho)
        return float(np.sum((0.5 * np.array(s.mass) * np.array(s.v)[:, 0] ** 2 + vol * sig ** 2 / (2 * mod))[inside]))

    def balance():
        en = s.energies()
        return float(sum(en["kinetic"]) + sum(en["internal"]) - sum(en["constraint_work"]) - sum(en["damping_work"]))

    e0, b0 = mech(), balance()
    sim.run(transits * (inner + 2 * layer_m) / C, record_every=100)
    return mech() / e0, (balance() - b0) / e0, -float(sum(s.energies()["damping_work"])) / e0, s


def test_absorbing_layer_takes_the_wave_and_books_its_work():
    kept_fixed, drift_fixed, _, _ = _bar(0.0, 0.0)
    kept, drift, absorbed, _ = _bar(80e-6, absorbing.DEFAULT_STRENGTH)
    steep, _, _, _ = _bar(80e-6, 10 * absorbing.DEFAULT_STRENGTH)
    # fixed ends keep the wave (what the artificial viscosity leaves: measured 0.48)
    assert kept_fixed > 0.4
    # the layer leaves under 2 % of that (measured 0.0034, 0.7 %)
    assert kept < 0.02 * kept_fixed
    # a ten times steeper profile reflects at its gradient: more comes back (measured 0.0126)
    assert steep > 2 * kept
    # the energy the layer takes is booked: the balance holds to the integrator's accuracy
    assert abs(drift) < 1e-3 and abs(drift_fixed) < 1e-3
    assert absorbed > 0.5


def test_damping_limits_the_time_step():
    *_, s = _bar(80e-6, 1e6, transits=0.01)
    assert "absorbing-layer damping" in s.dt_limiter
    zmax = 1e6 * C / 80e-6
    assert s.dt == pytest.approx(0.5 / zmax, rel=1e-9)
