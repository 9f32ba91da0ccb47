"""SPEC §4 in miniature: an alumina sphere (Mie-Grueneisen + elastic) hits an alumina coating
(Mie-Grueneisen + JH-2) at 200 m/s in 3D; bottom layer fixed.  Checks the whole pipeline on
the production materials: damage appears under the impact only, energies per body are
consistent, the crater forms, nothing blows up."""
import numpy as np
import pytest

import sph_ext as sx
from sph_ext import materials as M


def _scene(with_sphere):
    dx = 6e-6
    R = 30e-6  # 60 um sphere
    sim = sx.Simulation(3, av_alpha=1.0, av_beta=2.0, energy_tol=0.05)
    coat = sim.add_material(M.alumina_coating())
    ball = sim.add_material(M.alumina("elastic"))
    xb = sx.lattice([-60e-6, -60e-6, -42e-6], [60e-6, 60e-6, 0.0], dx)
    fixed = (xb[:, 2] < -42e-6 + 1.5 * dx).astype(np.int8)
    sim.add_block(xb, coat, dx, body=0, fixed=fixed)
    if with_sphere:
        xs = sx.lattice([-R, -R, -R], [R, R, R], dx)
        xs = xs[np.linalg.norm(xs, axis=1) < R] + [0.0, 0.0, R + 1.0 * dx]
        sim.add_block(xs, ball, dx, body=1, velocity=(0.0, 0.0, -200.0))
    return sim, xb, dx


def test_unloaded_coating_stays_intact():
    """No load, no damage: free surfaces and the fixed base alone must not fail the JH-2 block."""
    sim, xb, dx = _scene(False)
    s = sim.build()
    s.run_until(20e-9)
    assert np.max(s.damage) == 0.0 and np.max(s.eps_p) == 0.0
    assert np.abs(s.v).max() < 1e-6


def test_sphere_impact_on_jh2_coating_3d():
    with sx.num_threads(2):
        sim, xb, dx = _scene(True)
        s = sim.build()
        nb = len(xb)
        top0 = xb[:, 2].max()
        s.run_until(60e-9)
        en = s.energies()
        ke0 = 0.5 * s.mass[nb:].sum() * 200.0**2
        print({k: v.tolist() for k, v in en.items()}, "steps", s.steps, "dt", s.dt, s.dt_limiter)
        # the sphere has slowed down and given energy to the coating
        assert en["kinetic"][1] < 0.8 * ke0
        assert en["internal"][0] > 0.02 * ke0
        # damage concentrates under the impact (reflected tensile waves also damage the small block:
        # T = 0.2 GPa is far below the contact stresses)
        d = np.array(s.damage[:nb])
        rr = np.linalg.norm(xb[:, :2], axis=1)
        near = (rr < 15e-6) & (xb[:, 2] > top0 - 3 * dx)
        far = (rr > 40e-6) & (xb[:, 2] > top0 - 3 * dx)
        print("damaged fraction near", (d[near] > 0.5).mean(), "far", (d[far] > 0.5).mean(), "all", (d > 0.5).mean())
        assert (d[near] > 0.5).mean() > 0.8
        assert (d[far] > 0.5).mean() < (d[near] > 0.5).mean()
        # crater: the coating surface under the sphere went down
        under = (np.linalg.norm(np.array(s.x[:nb, :2]), axis=1) < 8e-6) & (xb[:, 2] > top0 - 0.5 * dx)
        assert s.x[:nb][under, 2].mean() < top0 - 0.2 * dx
        # energy balance of the whole system (constraint work of the fixed base included)
        assert s.energy_drift < 0.05
        assert np.all(np.isfinite(s.p)) and np.all(s.rho > 0)
