"""SPEC §6 verification case: an elastic bar 8 x 8 x 20 mm, density 1000, hits a rigid wall
at 50 m/s (E = 1 GPa, nu = 0.3 assumed; SPEC gives no modulus).  Bar theory: contact time
2L/c with c = sqrt(E/rho), stress rho c v0, rebound at v0.  The source used 2,500 / 20,000 /
160,000 particles; the two lower densities run here (slow)."""
import math

import numpy as np
import pytest

import sph_ext as sx
from sph_ext import materials as M


def _bar3d(nxy, E=1e9, nu=0.3, rho=1000.0, v0=50.0):
    W, L = 8e-3, 20e-3
    dx = W / nxy
    K, G = E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))
    cb = math.sqrt(E / rho)
    sim = sx.Simulation(3, av_alpha=1.0, av_beta=2.0, energy_tol=0.05)
    m = sim.add_material(M.material(M.linear_eos(rho, math.sqrt(K / rho)), M.elastic(G)))
    x = sx.lattice([0, 0, 0.5 * dx], [W, W, 0.5 * dx + L], dx)
    sim.add_block(x, m, dx, velocity=(0, 0, -v0))
    sim.add_plane([0, 0, 0], [0, 0, 1], contact_distance=0.5 * dx)
    s = sim.build()
    ts, F = [], []
    while s.time < 3.0 * L / cb:
        s.run_steps(2)
        ts.append(s.time)
        F.append(-s.rigid_body(0).force[2])
    ts, F = np.array(ts), np.array(F)
    on = np.nonzero(F > 0)[0]
    t0 = ts[on[0]]
    plateau = np.median(F[(ts - t0 > 0.3 * L / cb) & (ts - t0 < 1.5 * L / cb)]) / (W * W) / (rho * cb * v0)
    return dict(n=s.n, contact=(ts[on[-1]] - t0) / (2 * L / cb), rebound=np.mean(s.v[:, 2]) / v0,
                stress=plateau, drift=s.energy_drift)


@pytest.mark.slow
def test_bar_on_rigid_wall_3d_two_resolutions():
    with sx.num_threads(2):
        r = [_bar3d(10), _bar3d(20)]   # 2,500 and 20,000 particles
    print(r)
    e = [abs(x["contact"] - 1) for x in r]
    order = math.log2(e[0] / e[1])
    print("contact-time errors", e, "observed order", order)
    assert e[1] < e[0] and e[1] < 0.12 and order > 0.3
    assert abs(r[1]["stress"] - 1) < 0.08 and abs(r[1]["stress"] - 1) < abs(r[0]["stress"] - 1)
    assert all(x["rebound"] > 0.8 for x in r)      # lateral vibrations of the short bar keep ~12 %
    assert all(x["drift"] < 2e-3 for x in r)
