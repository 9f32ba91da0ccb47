"""2D/3D solver checks: zero-copy state, signed-distance shapes vs NumPy twins, conservation,
rigid contact force/torque, friction with heat, plastic heat and JH-2 damage bookkeeping."""
import math

import numpy as np
import pytest

import sph_ext as sx
from sph_ext import _core
from sph_ext import materials as M


pytestmark = pytest.mark.usefixtures("sph_serial")


def _elastic(c0=100.0, G=2e6, rho=1000.0):
    return M.material(M.linear_eos(rho, c0), M.elastic(G))


def test_state_views_are_zero_copy():
    sim = sx.Simulation(2)
    m = sim.add_material(_elastic())
    sim.add_block(sx.lattice([0, 0], [5e-3, 5e-3], 1e-3), m, 1e-3, velocity=(1.0, 0.0))
    s = sim.build()
    x, S, dmg = s.x, s.S, s.damage
    assert x.shape == (25, 2) and S.shape == (25, 2, 2) and not x.flags.owndata
    x0 = x.copy()
    s.run_steps(3)
    assert not np.array_equal(x, x0)          # the old view sees the new positions
    np.testing.assert_array_equal(x, s.x)
    dmg[4] = 0.25                              # writes reach the C++ state
    assert s.damage[4] == 0.25
    del s, sim
    assert np.isfinite(x).all()                # the view keeps the solver alive


@pytest.mark.parametrize("dim", (2, 3))
def test_signed_distance_shapes_against_twins(dim):
    rng = np.random.default_rng(dim)
    x = rng.uniform(-2, 2, size=(500, dim))
    RB = {2: _core.RigidBody2D, 3: _core.RigidBody3D}[dim]
    c = np.array([0.3, -0.2, 0.1][:dim])
    # plane
    b = RB(); b.kind = _core.ShapeKind.plane; b.center = list(c); nrm = np.array([1.0, 2.0, -1.0][:dim]); b.normal = list(nrm)
    nrm = nrm / np.linalg.norm(nrm)
    phi, n = b.sdf(x)
    np.testing.assert_allclose(phi, (x - c) @ nrm, atol=1e-14)
    # sphere
    b = RB(); b.kind = _core.ShapeKind.sphere; b.center = list(c); b.radius = 0.7
    phi, n = b.sdf(x)
    r = np.linalg.norm(x - c, axis=1)
    np.testing.assert_allclose(phi, r - 0.7, atol=1e-14)
    np.testing.assert_allclose(n, (x - c) / r[:, None], atol=1e-14)
    # box: exact Euclidean distance
    half = np.array([0.5, 0.8, 0.3][:dim])
    b = RB(); b.kind = _core.ShapeKind.box; b.center = list(c); b.half = list(half)
    phi, n = b.sdf(x)
    q = np.abs(x - c) - half
    ref = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    np.testing.assert_allclose(phi, ref, atol=1e-14)
    # polytope (cube written as 2*dim faces) equals the box inside
    b = RB(); b.kind = _core.ShapeKind.polytope; b.center = list(c)
    normals = [list(s * np.eye(dim)[k]) for k in range(dim) for s in (1, -1)]
    b.set_faces(normals, [float(half[k]) for k in range(dim) for _ in (1, -1)])
    phi_p, _ = b.sdf(x)
    inside = ref < 0
    np.testing.assert_allclose(phi_p[inside], ref[inside], atol=1e-14)
    assert np.all(phi_p[~inside] <= ref[~inside] + 1e-14)


def _free_body(dim, cfl):
    dx = 1e-3
    sim = sx.Simulation(dim, kernel="wendland", art_stress_eps=0.3, av_alpha=1.0, av_beta=2.0, energy_tol=1e-2, cfl=cfl)
    m = sim.add_material(_elastic())
    n = 8 if dim == 3 else 14
    x = sx.lattice([0] * dim, [n * dx] * dim, dx)
    rng = np.random.default_rng(0)
    x += rng.uniform(-0.1, 0.1, x.shape) * dx
    v = rng.normal(size=x.shape) * 2.0
    sim.add_block(x, m, dx, velocity=v)
    s = sim.build()
    P0 = (s.mass[:, None] * s.v).sum(axis=0)
    s.run_until(60 * 0.3 * 1.3e-3 / 110.0)
    return s, P0


@pytest.mark.parametrize("dim", (2, 3))
def test_momentum_and_energy_conservation_free_body(dim):
    """Isolated elastic body with random velocities, artificial stress and viscosity:
    linear momentum conserved to round-off; the energy-balance drift is a time-step error
    (it falls when dt falls)."""
    s, P0 = _free_body(dim, 0.3)
    P1 = (s.mass[:, None] * s.v).sum(axis=0)
    pscale = (s.mass[:, None] * np.abs(s.v)).sum()
    assert np.abs(P1 - P0).max() < 1e-12 * pscale
    assert s.energies()["dissipation"][0] > 0
    assert s.energy_drift < 5e-3
    s2, _ = _free_body(dim, 0.075)
    print(f"{dim}D energy drift cfl 0.3: {s.energy_drift:.2e}, cfl 0.075: {s2.energy_drift:.2e}")
    assert s2.energy_drift < 0.3 * s.energy_drift


def test_rigid_sphere_contact_force_and_torque_2d():
    """A disc pushed into a block: the reaction force equals minus the rate of change of the
    particles' momentum (impulse balance) and, without friction, the torque about the centre vanishes."""
    dx = 1e-3
    sim = sx.Simulation(2, av_alpha=1.0, av_beta=2.0)
    m = sim.add_material(_elastic(c0=100.0, G=2e6))
    x = sx.lattice([0, 0], [30 * dx, 10 * dx], dx)
    sim.add_block(x, m, dx)
    R = 8 * dx
    k = sim.add_sphere(center=[15.3 * dx, 10 * dx + R + 0.2 * dx], radius=R, velocity=[0.0, -2.0], contact_distance=0.5 * dx)
    s = sim.build()
    P0 = (s.mass[:, None] * s.v).sum(axis=0)
    imp = np.zeros(2)
    F_prev = np.array(s.rigid_body(k).force)
    maxF, maxT = 0.0, 0.0
    for _ in range(400):
        s.step()
        F = np.array(s.rigid_body(k).force)
        imp += 0.5 * s.dt * (F + F_prev)
        F_prev = F
        maxF = max(maxF, np.linalg.norm(F))
        maxT = max(maxT, abs(s.rigid_body(k).torque[2]))
    P1 = (s.mass[:, None] * s.v).sum(axis=0)
    assert maxF > 0
    # particle momentum change = -(impulse on the rigid body)
    assert np.abs((P1 - P0) + imp).max() < 2e-3 * np.abs(imp).max()
    assert F_prev[1] > 0                         # the block pushes the disc up
    assert maxT < 1e-9 * maxF * R                # radial forces: no torque about the centre
    assert s.rigid_body(k).work > 0               # the disc pushes the block down: positive work on it
    assert np.all(np.abs(s.x[:, 0] - 15.5 * dx) < 40 * dx)


def test_coulomb_friction_deceleration_and_heat():
    """Block sliding on a rigid floor under (strong) gravity: deceleration mu g, and the
    friction power |F_t| |v_t| ends up as heat: sum m cp dT = friction heat of the floor."""
    dx = 1e-3
    g, mu, v0, cp = 1e4, 0.2, 10.0, 500.0
    sim = sx.Simulation(2, heat=True, gravity=[0.0, -g], av_alpha=1.0, av_beta=2.0)
    m = sim.add_material(M.material(M.linear_eos(1000.0, 100.0), M.elastic(2e6), k=0.0, cp=cp))
    x = sx.lattice([0, 0], [12 * dx, 4 * dx], dx) + [0.0, 0.5 * dx]
    sim.add_block(x, m, dx, velocity=(0.0, 0.0), T=300.0)
    floor = sim.add_plane([0.0, 0.0], [0.0, 1.0], friction=mu, damping=0.5, contact_distance=0.5 * dx)
    s = sim.build()
    s.run_until(2e-3)           # settle on the floor
    s.v[:, 0] += v0
    s.initialize()
    t0, vx0 = s.time, s.v[:, 0].mean()
    h0 = s.rigid_body(floor).friction_heat
    T0 = (s.mass * cp * s.T).sum()
    s.run_until(t0 + 2e-3)
    decel = (vx0 - s.v[:, 0].mean()) / (s.time - t0)
    print("deceleration / (mu g) =", decel / (mu * g))
    assert decel == pytest.approx(mu * g, rel=0.05)
    heat = s.rigid_body(floor).friction_heat - h0
    assert heat > 0
    assert (s.mass * cp * s.T).sum() - T0 == pytest.approx(heat, rel=1e-6)


def test_plastic_work_heats_and_j2_yields_3d():
    """Compressed J2 block: plastic strain appears, von Mises stays on the yield surface
    and sum m cp dT = plastic heat fraction x plastic work."""
    dx = 1e-3
    G, Y0, cp, chi = 2e7, 1e5, 400.0, 0.9
    sim = sx.Simulation(3, heat=True)
    m = sim.add_material(M.material(M.linear_eos(1000.0, 200.0), M.j2(G, Y0, H=1e5), k=0.0, cp=cp, plastic_heat=chi))
    x = sx.lattice([0, 0, 0], [6 * dx] * 3, dx)
    v = np.zeros_like(x)
    v[:, 2] = -2.0 * x[:, 2] / (6 * dx)
    v[:, 0] = 1.0 * (x[:, 0] - 3 * dx) / (6 * dx)
    v[:, 1] = 1.0 * (x[:, 1] - 3 * dx) / (6 * dx)
    sim.add_block(x, m, dx, velocity=v, T=300.0)
    s = sim.build()
    s.run_steps(150)
    en = s.energies()
    Wp = en["plastic_work"][0]
    assert Wp > 0 and s.eps_p.max() > 0
    vm = _core.von_mises(np.array(s.S))
    assert np.all(vm <= Y0 + 1e5 * s.eps_p + 1e-6 * Y0)
    assert (s.mass * cp * (s.T - 300.0)).sum() == pytest.approx(chi * Wp, rel=1e-9)


def test_jh2_impact_damage_monotone_3d():
    """Two zirconia JH-2 blocks colliding at 200 m/s: damage grows, never heals, stays in [0, 1];
    the tensile limit -T(1 - D) holds for every particle; interfaces carry compression only."""
    dx = 2e-6
    sim = sx.Simulation(3, av_alpha=1.0, av_beta=2.0)
    m = sim.add_material(M.zirconia())
    a = sx.lattice([0, 0, 0], [6 * dx, 6 * dx, 4 * dx], dx)
    b = a + [0.0, 0.0, 4 * dx + 0.3 * dx]
    sim.add_block(a, m, dx, body=0)
    sim.add_block(b, m, dx, velocity=(0.0, 0.0, -200.0), body=1)
    s = sim.build()
    P0 = (s.mass[:, None] * s.v).sum(axis=0)
    prev = np.array(s.damage)
    for _ in range(40):
        s.run_steps(5)
        d = np.array(s.damage)
        assert np.all(d >= prev - 1e-15) and np.all((d >= 0) & (d <= 1))
        prev = d
        assert np.all(s.p >= -0.2e9 * (1 - d) - 1e-3)
    assert prev.max() > 0.1
    P1 = (s.mass[:, None] * s.v).sum(axis=0)
    assert np.abs(P1 - P0).max() < 1e-10 * np.abs(P0).max()
    en = s.energies()
    assert en["plastic_work"].sum() > 0 and s.nbody == 2


@pytest.mark.parametrize("dim", (2, 3))
def test_mesh_sdf_equals_box(dim):
    """A closed triangle mesh (3D) / counter-clockwise polyline (2D) of a box has exactly the box SDF."""
    from sph_ext import mesh
    rng = np.random.default_rng(11)
    half = np.array([0.5, 0.8, 0.3][:dim])
    c = np.array([0.3, -0.2, 0.1][:dim])
    if dim == 3:
        v, f = mesh.box_mesh(-half, half)
    else:
        v = np.array([[-half[0], -half[1]], [half[0], -half[1]], [half[0], half[1]], [-half[0], half[1]]])
        f = np.array([[0, 1], [1, 2], [2, 3], [3, 0]], dtype=np.int32)
    RB = {2: _core.RigidBody2D, 3: _core.RigidBody3D}[dim]
    b = RB()
    b.center = list(c)
    b.set_mesh(v, f)
    x = rng.uniform(-2, 2, size=(3000, dim))
    phi, n = b.sdf(x)
    q = np.abs(x - c) - half
    ref = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    np.testing.assert_allclose(phi, ref, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)


def test_mesh_tool_same_forces_as_box_tool():
    from sph_ext import mesh
    dx = 1e-3
    forces = []
    for kind in ("box", "mesh"):
        sim = sx.Simulation(3)
        m = sim.add_material(_elastic())
        sim.add_block(sx.lattice([0, 0, 0], [8 * dx, 8 * dx, 4 * dx], dx), m, dx)
        c, half = [4 * dx, 4 * dx, 4 * dx + 2 * dx + 0.2 * dx], [2 * dx, 2 * dx, 2 * dx]
        if kind == "box":
            k = sim.add_box(c, half, velocity=[0, 0, -2.0], friction=0.3, contact_distance=0.5 * dx)
        else:
            v, f = mesh.box_mesh(np.array(c) - half, np.array(c) + half)
            k = sim.add_mesh(v, f, center=c, velocity=[0, 0, -2.0], friction=0.3, contact_distance=0.5 * dx)
        s = sim.build()
        s.run_steps(80)
        forces.append(np.array(s.rigid_body(k).force))
    assert forces[0][2] > 0
    np.testing.assert_allclose(forces[1], forces[0], rtol=1e-9, atol=1e-12 * abs(forces[0][2]))


def test_stl_reader_roundtrip(tmp_path):
    from sph_ext import mesh
    v, f = mesh.box_mesh([0, 0, 0], [1, 2, 3])
    p = tmp_path / "box.stl"
    with open(p, "w") as fh:
        fh.write("solid box\n")
        for t in f:
            fh.write(" facet normal 0 0 0\n  outer loop\n")
            for k in t:
                fh.write("   vertex %.9g %.9g %.9g\n" % tuple(v[k]))
            fh.write("  endloop\n endfacet\n")
        fh.write("endsolid box\n")
    vv, ff = mesh.read_stl(str(p))
    assert len(vv) == 8 and len(ff) == 12
    np.testing.assert_allclose(np.sort(vv[ff].reshape(-1, 3), axis=0), np.sort(v[f].reshape(-1, 3), axis=0))


def test_prescribed_rotation_of_a_tool():
    """A rotating rigid box: the solver's orientation after time t is the rotation by omega t,
    and the SDF follows it (90 degrees swaps the half extents)."""
    dx = 1e-3
    sim = sx.Simulation(2)
    m = sim.add_material(_elastic())
    sim.add_block(sx.lattice([0, 0], [3 * dx, 3 * dx], dx), m, dx)
    k = sim.add_box([0.5, 0.5], [0.2, 0.05])
    sim.set_rotation(k, 50.0)
    s = sim.build()
    s.run_until(1e-3)
    b = s.rigid_body(k)
    a = 50.0 * s.time
    np.testing.assert_allclose(b.rotation, [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]], atol=1e-12)
    b.rotation = np.array([[0.0, -1.0], [1.0, 0.0]])
    x = np.random.default_rng(1).uniform(0, 1, (500, 2))
    phi, _ = b.sdf(x)
    q = np.abs(x - 0.5) - [0.05, 0.2]
    np.testing.assert_allclose(phi, np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0), atol=1e-12)
    np.testing.assert_allclose(b.point_velocity([0.5, 0.6]), [-50.0 * 0.1, 0.0], atol=1e-12)


def test_spinning_disc_friction_torque_and_heat():
    """A disc spinning clockwise and pressed onto a block drags the surface along -x;
    the friction torque on the disc resists the spin and the friction power heats the block."""
    dx = 1e-3
    cp = 500.0
    sim = sx.Simulation(2, heat=True, av_alpha=1.0, av_beta=2.0)
    m = sim.add_material(M.material(M.linear_eos(1000.0, 100.0), M.elastic(2e6), k=0.0, cp=cp))
    x = sx.lattice([0, 0], [30 * dx, 8 * dx], dx)
    fixed = (x[:, 1] < 2 * dx).astype(np.int8)
    sim.add_block(x, m, dx, fixed=fixed, T=300.0)
    R = 6 * dx
    k = sim.add_sphere([15 * dx, 8 * dx + R + 0.1 * dx], R, velocity=[0.0, -1.0], friction=0.4, contact_distance=0.5 * dx)
    sim.set_rotation(k, -200.0)
    s = sim.build()
    s.run_until(1.5e-3)
    b = s.rigid_body(k)
    print("force", b.force, "torque", b.torque, "friction heat", b.friction_heat)
    assert b.force[1] > 0 and b.force[0] > 0
    assert b.torque[2] * (-200.0) < 0
    assert b.friction_heat > 0
    assert (s.mass * cp * (s.T - 300.0)).sum() == pytest.approx(b.friction_heat, rel=1e-6)
    top = x[:, 1] > 6 * dx
    assert np.mean(s.v[top & (np.abs(x[:, 0] - 15 * dx) < 3 * dx), 0]) < 0


def np_penalty_contact(center, normal, Vb, kappa, zeta, mu, rc, x, v, m, c, h, dt):
    """NumPy twin of the penalty contact law against a plane (contact.hpp)."""
    n = normal / np.linalg.norm(normal)
    phi = (x - center) @ n
    delta = rc - phi
    k = kappa * m * (c / h) ** 2
    vrel = v - Vb
    vn = vrel @ n
    fn = np.where(delta > 0, np.maximum(0.0, k * delta - 2 * zeta * np.sqrt(k * m) * vn), 0.0)
    vt = vrel - vn[:, None] * n            # vector tangential slip (not per component)
    st = np.linalg.norm(vt, axis=1)
    ft = np.where((fn > 0) & (st > 0), np.minimum(mu * fn, m * st / dt), 0.0)
    F = fn[:, None] * n - np.where(st[:, None] > 0, vt * (ft / np.where(st > 0, st, 1))[:, None], 0.0)
    return F, fn, ft


@pytest.mark.parametrize("dim", (2, 3))
def test_penalty_contact_against_twin(dim):
    rng = np.random.default_rng(5)
    N = 2000
    RB = {2: _core.RigidBody2D, 3: _core.RigidBody3D}[dim]
    b = RB()
    b.kind = _core.ShapeKind.plane
    center = np.zeros(dim)
    normal = np.array([0.3, 1.0, -0.2][:dim])
    Vb = np.array([1.5, -0.3, 0.7][:dim])
    b.center, b.normal, b.velocity = list(center), list(normal), list(Vb)
    b.stiffness, b.damping, b.friction, b.contact_distance = 2.0, 0.3, 0.25, 1e-3
    x = rng.uniform(-3e-3, 3e-3, (N, dim))
    v = rng.normal(size=(N, dim)) * 2.0
    m = rng.uniform(0.5, 2.0, N) * 1e-6
    c = rng.uniform(50, 150, N)
    h = rng.uniform(0.8, 1.5, N) * 1.3e-3
    dt = 1e-6
    F, fn, ft, slip = b.contact_force(x, v, m, c, h, dt)
    Fr, fnr, ftr = np_penalty_contact(center, normal, Vb, 2.0, 0.3, 0.25, 1e-3, x, v, m, c, h, dt)
    np.testing.assert_allclose(fn, fnr, rtol=1e-12, atol=1e-12 * fnr.max())
    np.testing.assert_allclose(ft, ftr, rtol=1e-12, atol=1e-12 * fnr.max())
    np.testing.assert_allclose(F, Fr, rtol=1e-10, atol=1e-15 * np.abs(Fr).max())
    active = fn > 0
    assert active.sum() > 100 and (ft[active] > 0).sum() > 100
    assert np.all(ft <= 0.25 * fn + 1e-18)
    # friction acts against the tangential slip only: F_t . n = 0
    nrm = normal / np.linalg.norm(normal)
    Ft = F - (F @ nrm)[:, None] * nrm
    np.testing.assert_allclose(np.linalg.norm(Ft, axis=1), ft, rtol=1e-9, atol=1e-15 * np.abs(Fr).max())


def test_jaumann_rate_rotates_stress_with_rigid_spin():
    """Kinematic rigid rotation of a 2D block carrying a uniform deviator S0 = diag(s, -s):
    with the kernel-gradient correction the strain rate of a rigid motion vanishes and the
    Jaumann terms W S - S W turn S into R S0 R^T (S_xx = s cos 2t, S_xy = s sin 2t)."""
    dx = 1e-3
    sim = sx.Simulation(2, kernel_correction=True, av_alpha=0.0, av_beta=0.0, cfl=0.1)
    m = sim.add_material(_elastic(c0=100.0, G=2e6))
    x = sx.lattice([-5 * dx, -5 * dx], [5 * dx, 5 * dx], dx)
    om = 200.0
    v = om * np.stack([-x[:, 1], x[:, 0]], axis=1)
    sim.add_block(x, m, dx, velocity=v, fixed=1)
    s = sim.build()
    s0 = 1e5
    s.S[:, 0, 0], s.S[:, 1, 1] = s0, -s0
    s.initialize()
    theta_end = math.pi / 4
    while om * s.time < theta_end:
        s.step()
        xx = np.array(s.x)
        s.v[:] = om * np.stack([-xx[:, 1], xx[:, 0]], axis=1)   # keep the motion a rigid rotation
    th = om * s.time
    np.testing.assert_allclose(s.S[:, 0, 0], s0 * math.cos(2 * th), atol=5e-3 * s0)
    np.testing.assert_allclose(s.S[:, 0, 1], s0 * math.sin(2 * th), atol=5e-3 * s0)
    np.testing.assert_allclose(s.S[:, 0, 1], s.S[:, 1, 0], atol=1e-9 * s0)
    np.testing.assert_allclose(np.array(s.rho), 1000.0, rtol=2e-3)
