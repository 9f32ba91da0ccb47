"""Nonlocal JH-2 damage (sph/nonlocal.hpp): the average against a brute-force twin, its exact
properties (a constant driver is reproduced everywhere, free surfaces included; in the interior
the damage volume sum V D is conserved), and the solver's wiring (a radius below the spacing is
the local law; one step's damage is the average of the local law's increments)."""
import numpy as np
import pytest

import sph_ext as sx
from sph_ext import _core
from sph_ext import materials as M


def brute_force(x, vol, drive, R):
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    w = np.clip(1.0 - d2 / R**2, 0.0, None) ** 2 * vol[None, :]
    avg = (w @ drive) / w.sum(1)
    reach = (w * (drive[None, :] > 0)).sum(1) > 0
    return np.where(reach, avg, 0.0)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_average_matches_the_brute_force_twin(dim):
    rng = np.random.default_rng(7 + dim)
    n = {1: 60, 2: 400, 3: 700}[dim]
    x = rng.uniform(0.0, 1e-5, (n, dim))
    vol = rng.uniform(0.5, 1.5, n) * 1e-18
    drive = np.where(rng.uniform(size=n) < 0.1, rng.uniform(0.0, 0.3, n), 0.0)
    R = {1: 1.5e-6, 2: 2e-6, 3: 2.5e-6}[dim]
    got = _core.nonlocal_average(x, vol, drive, R)
    want = brute_force(x, vol, drive, R)
    assert np.count_nonzero(want) > n // 10
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-16)


def test_fully_damaged_particles_take_no_average_and_still_drive_the_others():
    """The solver passes the damage: a particle at D = 1 is no target (D is capped at 1, so its
    average would change nothing), but its driver still enters its neighbours' averages."""
    rng = np.random.default_rng(11)
    n = 400
    x = rng.uniform(0.0, 1e-5, (n, 2))
    vol = rng.uniform(0.5, 1.5, n) * 1e-18
    drive = np.where(rng.uniform(size=n) < 0.2, rng.uniform(0.0, 0.3, n), 0.0)
    damage = np.where(rng.uniform(size=n) < 0.5, 1.0, rng.uniform(0.0, 0.99, n))
    R = 2e-6
    got = _core.nonlocal_average(x, vol, drive, R, damage)
    want = brute_force(x, vol, drive, R)
    done = damage >= 1.0
    assert np.count_nonzero(want[done]) > 20 and np.count_nonzero(want[~done]) > 20
    np.testing.assert_array_equal(got[done], 0.0)
    np.testing.assert_allclose(got[~done], want[~done], rtol=1e-12, atol=1e-16)
    with pytest.raises(ValueError, match="damage needs one entry per particle"):
        _core.nonlocal_average(x, vol, drive, R, damage[:-1])


def square_lattice(nx, dx):
    g = (np.arange(nx) + 0.5) * dx
    return np.array(np.meshgrid(g, g, indexing="ij")).reshape(2, -1).T.copy()


def test_constant_driver_is_reproduced_at_the_surface_too():
    dx = 1e-6
    x = square_lattice(20, dx)
    vol = np.full(len(x), dx**2)
    got = _core.nonlocal_average(x, vol, np.full(len(x), 0.037), 3.2 * dx)
    np.testing.assert_allclose(got, 0.037, rtol=1e-14)


def test_one_interior_source_spreads_by_the_bell_and_conserves_the_damage_volume():
    dx, R = 1e-6, 3.5e-6
    x = square_lattice(31, dx)
    vol = np.full(len(x), dx**2)
    src = 15 * 31 + 15  # the centre, 15 dx (> 2R) from every edge
    drive = np.zeros(len(x))
    drive[src] = 0.2
    got = _core.nonlocal_average(x, vol, drive, R)
    r2 = ((x - x[src]) ** 2).sum(1)
    w = np.clip(1.0 - r2 / R**2, 0.0, None) ** 2
    assert np.count_nonzero(got) == np.count_nonzero(w) == 37   # the lattice sites within 3.5 dx
    np.testing.assert_allclose(got, 0.2 * w / w.sum(), rtol=1e-13, atol=1e-18)
    assert abs((vol * got).sum() - vol[src] * 0.2) < 1e-14 * vol[src] * 0.2


def test_refuses_a_bad_radius():
    x = square_lattice(4, 1e-6)
    with pytest.raises(ValueError, match="radius"):
        _core.nonlocal_average(x, np.ones(len(x)), np.ones(len(x)), 0.0)
    with pytest.raises(ValueError, match="damage_radius"):
        M.jh2(1e9, 0.9, 0.3, 0.0, 0.6, 0.6, 1e10, 5e9, 1e9, 0.005, 1.0, damage_radius=-1e-6)
    sim = sx.Simulation(2)
    mat = M.alumina("elastic")
    mat.strength.damage_radius = 1e-6   # only JH-2 has a damage to average
    sim.add_block(x, sim.add_material(mat), 1e-6)
    with pytest.raises(ValueError, match="damage_radius"):
        sim.build()


def overloaded_block(damage_radius_m):
    """A 2D JH-2 alumina block, compressed 1 % (its pressure raises the fracture strain), whose
    centre starts with a deviator above its strength: the first step's return mapping yields
    there and damages it (to D = 0.50 at most)."""
    dx = 1e-6
    x = square_lattice(24, dx)
    sim = sx.Simulation(2)
    mat = M.alumina("jh2", damage_radius_m=damage_radius_m)
    k = sim.add_material(mat)
    sim.add_block(x, k, dx, rho=1.01 * mat.eos.rho0)
    s = sim.build()
    c = x.mean(0)
    r = np.sqrt(((x - c) ** 2).sum(1))
    amp = np.clip(1.0 - r / (4 * dx), 0.0, None) * 3e9   # Pa: a deviator peaked at the centre
    S = np.zeros((len(x), 2, 2))
    S[:, 0, 0], S[:, 1, 1] = amp, -amp
    s.S[:] = S
    return sim, s, dx


def test_solver_radius_below_the_spacing_is_the_local_law():
    _, a, dx = overloaded_block(0.0)
    _, b, _ = overloaded_block(0.9 * dx)   # no neighbour within R: the average is the particle's own driver
    for _ in range(3):
        a.step(); b.step()
    assert np.count_nonzero(a.damage) > 10
    np.testing.assert_allclose(b.damage, a.damage, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(b.eps_p, a.eps_p, rtol=1e-13, atol=1e-16)


def test_solver_first_step_damage_is_the_average_of_the_local_increments():
    _, a, dx = overloaded_block(0.0)
    R = 2.6 * dx
    _, b, _ = overloaded_block(R)
    a.step(); b.step()   # the same state until the damage is taken (it softens from the next step on)
    local = np.array(a.damage)   # D = d eps_p / eps_f after one step from 0
    assert 0.0 < local.max() < 1.0
    np.testing.assert_allclose(b.eps_p, a.eps_p, rtol=1e-14, atol=0)
    vol = np.asarray(b.mass) / np.asarray(b.rho)
    want = _core.nonlocal_average(np.asarray(b.x), vol, local, R)
    np.testing.assert_allclose(b.damage, want, rtol=1e-12, atol=1e-18)
    assert np.count_nonzero(b.damage) > np.count_nonzero(local)   # the zone widens to R
    assert b.damage.max() < local.max()


def test_impact_scene_makes_only_its_jh2_layer_nonlocal_and_refuses_both_regularisations():
    from sph_scenes.impact import ImpactConfig, build
    from tbcrun import ConfigError
    from tbcrun.config import to_record
    base = dict(dx_m=10e-6, width_m=100e-6, depth_m=40e-6, jh2_layer_m=20e-6, sphere_diameter_m=30e-6)
    sim, _ = build(ImpactConfig(**base, damage_radius_m=5e-6))
    top, sup, ball = sim._materials
    assert top.strength.damage_radius == 5e-6
    assert sup.strength.damage_radius == ball.strength.damage_radius == 0.0
    assert top.strength.D1 == M.JH2_SPEC["D1"]   # no crack band beside it
    assert "damage_radius_m" not in to_record(ImpactConfig(**base))   # local runs keep their identity
    with pytest.raises(ConfigError, match="pick one regularisation"):
        ImpactConfig(**base, damage_radius_m=5e-6, damage_reference_dx_m=2.5e-6)
