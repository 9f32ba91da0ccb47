"""Tensile instability and bending: colliding rubber rings with and without the artificial
stress of Gray, Monaghan & Swift (2001); oscillating plate (slow, convergence study)."""
import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

import sph_ext as sx
from sph_ext import materials as M


pytestmark = pytest.mark.usefixtures("sph_serial")


def _ring(center, dx):
    x = sx.lattice([-0.04, -0.04], [0.04, 0.04], dx)
    r = np.linalg.norm(x, axis=1)
    return x[(r > 0.03) & (r < 0.04)] + center


def _rings(ase, dx=2e-3, hdx=1.3):
    """Two rubber rings (inner radius 3 cm, outer 4 cm, E 10 MPa, nu 0.4, rho 1200), each at
    0.059 c0 towards the other, run for 4 ring radii of travel."""
    rho, E, nu = 1200.0, 1e7, 0.4
    K, G = E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))
    c0 = math.sqrt(K / rho)
    v = 0.059 * c0
    sim = sx.Simulation(2, art_stress_eps=ase, art_stress_dp_over_h=1 / hdx, av_alpha=1.0, av_beta=1.0, energy_tol=0.05)
    m = sim.add_material(M.material(M.linear_eos(rho, c0), M.elastic(G)))
    a = _ring([-0.04 - 1.5 * dx, 0.0], dx)
    b = _ring([0.04 + 1.5 * dx, 0.0], dx)
    sim.add_block(a, m, dx, velocity=(v, 0.0), body=0, h_over_dx=hdx)
    sim.add_block(b, m, dx, velocity=(-v, 0.0), body=1, h_over_dx=hdx)
    s = sim.build()
    s.run_until(4 * 0.04 / v)
    na = len(a)
    xa = np.array(s.x[:na])
    t = cKDTree(xa)
    p = t.query_pairs(1.6 * dx, output_type="ndarray")
    ncomp = connected_components(coo_matrix((np.ones(len(p)), (p[:, 0], p[:, 1])), shape=(na, na)), directed=False)[0]
    dmin = t.query(xa, k=2)[0][:, 1].min() / dx
    return dict(rebound=np.mean(s.v[:na, 0]) / v, dmin=dmin, ncomp=ncomp, drift=s.energy_drift,
                P=np.sum(s.mass[:, None] * s.v, axis=0))


def test_rubber_rings_artificial_stress_prevents_clumping():
    with_as = _rings(0.3)
    without = _rings(0.0)
    print("with artificial stress:", with_as)
    print("without:", without)
    # with artificial stress the rings bounce back intact, particles stay ~dx apart
    assert with_as["ncomp"] == 1
    assert with_as["dmin"] > 0.7
    assert with_as["rebound"] < -0.5
    # without it the tensile instability clumps particles and the rebound is lost
    assert without["dmin"] < 0.4
    assert without["rebound"] > -0.4
    for r in (with_as, without):
        assert r["drift"] < 1e-3
        assert np.abs(r["P"]).max() < 1e-10


def _plate_period(ny, kc=True, Vf=0.005):
    """Cantilever plate (Gray et al. 2001): L 0.2, H 0.02, E 2 MPa, nu 0.3975, rho 1000, clamped
    over 4 particle layers at x < 0, first bending mode kL = 1.875; thin-plate (plane strain)
    theory: omega = 24.73 rad/s, period 0.2541 s."""
    Lp, H, E, nu, rho = 0.2, 0.02, 2e6, 0.3975, 1000.0
    G, K = E / (2 * (1 + nu)), E / (3 * (1 - 2 * nu))
    c0 = math.sqrt(K / rho)
    dx = H / ny
    sim = sx.Simulation(2, art_stress_eps=0.3, art_stress_dp_over_h=1 / 1.3, av_alpha=1.0, av_beta=2.0,
                        kernel_correction=kc)
    m = sim.add_material(M.material(M.linear_eos(rho, c0), M.elastic(G)))
    x = sx.lattice([-4 * dx, -H / 2], [Lp, H / 2], dx)
    k, kL = 1.875 / Lp, 1.875

    def f(s):
        return ((math.cos(kL) + math.cosh(kL)) * (np.cosh(k * s) - np.cos(k * s))
                + (math.sin(kL) - math.sinh(kL)) * (np.sinh(k * s) - np.sin(k * s)))

    plate = x[:, 0] > 0
    v = np.zeros_like(x)
    v[plate, 1] = Vf * c0 * f(x[plate, 0]) / f(Lp)
    sim.add_block(x, m, dx, velocity=v, fixed=(~plate).astype(np.int8))
    s = sim.build()
    tip = np.nonzero(plate & (x[:, 0] > Lp - dx))[0]
    T = 2 * math.pi / 24.73
    ts, vy = [], []
    while s.time < 1.05 * T * 1.3:
        s.run_steps(10)
        ts.append(s.time)
        vy.append(s.v[tip, 1].mean())
        if len(ts) > 2 and np.count_nonzero(np.diff(np.sign(vy))) >= 2:
            break
    ts, vy = np.array(ts), np.array(vy)
    z = np.nonzero(np.diff(np.sign(vy)))[0]
    tz = ts[z] - vy[z] * (ts[z + 1] - ts[z]) / (vy[z + 1] - vy[z])
    return 2 * (tz[1] - tz[0])


@pytest.mark.slow
def test_oscillating_plate_period_convergence():
    T_ref = 0.2541
    nys = (6, 8, 10)
    per = [_plate_period(ny) for ny in nys]
    err = [p / T_ref - 1 for p in per]
    order = math.log(err[1] / err[2]) / math.log(nys[2] / nys[1])
    # Richardson extrapolation with the observed order
    r = nys[2] / nys[1]
    T_ext = per[2] + (per[2] - per[1]) / (r**order - 1)
    print("plate periods", per, "errors", err, "observed order", order, "extrapolated", T_ext)
    assert err[0] > err[1] > err[2] > 0       # too soft at coarse resolution, converging
    assert 0.5 < order < 2.5
    assert abs(T_ext / T_ref - 1) < 0.05
