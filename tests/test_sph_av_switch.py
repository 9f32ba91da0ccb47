"""The Balsara (1995) switch of the Monaghan artificial viscosity (``av_switch="balsara"``, issue #24).

With the switch the AV of a pair is Pi_ij (f_i + f_j)/2, f_i = |div v| / (|div v| + |curl v| +
eps c_i/h_i) (eps = ``av_switch_eps`` = 1e-4) from the velocity gradient L_i that the stress rate
uses (kernel-corrected where ``kernel_correction`` is on; sph/pair_terms.hpp: balsara_factor).
Checked here against independent references:

* the factor on lattice blocks with linear velocity fields, where L is the field's constant
  gradient A (exactly with the kernel correction, times the lattice moment ~1 inside without):
  rigid rotation f = 0, uniform compression v = -a x f = D a m / (D a m + eps c/h) ~ 1, and
  compression plus rotation f = D a m / (D a m + 2 |omega| m + eps c/h), in 2D and 3D, with m = 1
  (kernel correction) or the lattice moment m of the kernel (computed here in NumPy) inside;
* ``av_switch="none"`` is the run without the option, bit for bit;
* the cluster pass gives the scalar pass's rates and factors with the switch on;
* a shock keeps its viscosity: the Sod tube and the elastic bar on a wall of
  test_sph_verification_1d pass their stated tolerances with the switch, and so does a 2D bar
  (plane strain, periodic across), which keeps 98 % of the AV dissipation of the run without;
* a shear flow (the periodic Kolmogorov flow v_x = U sin(2 pi y / L) of an inviscid Tait fluid,
  a steady solution of the Euler equations: the exact kinetic energy is constant) loses 40 % (2D)
  and 83 % (3D) of its kinetic energy to the AV in 100 steps without the switch, 3.3e-5 and
  6.8e-3 with it.
"""
import math

import numpy as np
import pytest

import sph_ext as sx
import test_sph_cluster_pass as tcp
import test_sph_verification_1d as v1
from sph_ext import _core
from sph_ext import materials as M

DX = 2e-6
EPS = 1e-4   # the default av_switch_eps


# ----------------------------------------------------------------------------- the factor
def _block(dim, n, velocity, **opts):
    """n^dim zirconia lattice block, h = 1.3 dx, velocity(c) of the offsets c from its centre; the
    first rate evaluation (build) sets the factors.  Returns the solver, the offsets and a mask
    of the particles more than a kernel support from the faces."""
    sim = sx.Simulation(dim, av_switch="balsara", **opts)
    m = sim.add_material(M.zirconia())
    x = sx.lattice([0.0] * dim, [n * DX] * dim, DX)
    c = x - 0.5 * n * DX
    sim.add_block(x, m, DX, velocity=velocity(c), h_over_dx=1.3)
    s = sim.build()
    inner = np.all(np.abs(c) < 0.5 * n * DX - 2.0 * 1.3 * DX, axis=1)
    assert inner.sum() >= 36
    return s, c, inner


def _c_over_h(dim, n):
    """c/h of the block at rest (the same for every velocity field: c depends on rho and e)."""
    s, _, _ = _block(dim, n, lambda c: np.zeros_like(c))
    return s.cs[0] / s.h[0]


def _lattice_moment(dim, hdx=1.3):
    """m of sum_j V_j (x_j - x_i) (x) grad_i W_ij = m I at a particle inside a lattice of spacing dx
    (Wendland C2, NumPy: f = (1 - q/2)^4 (2 q + 1), sigma 7/(4 pi), 21/(16 pi)); the uncorrected
    gradient of a linear field A x is m A there."""
    k = np.arange(-3, 4)
    off = np.stack(np.meshgrid(*[k] * dim, indexing="ij"), -1).reshape(-1, dim).astype(float)
    r = np.linalg.norm(off, axis=1) / hdx                  # q, in units of h (dx = 1)
    sig = {2: 7 / (4 * np.pi), 3: 21 / (16 * np.pi)}[dim]
    dfq = np.where(r < 2, -5 * r * (1 - r / 2) ** 3, 0.0)   # f'(q)
    dwdr_over_r = sig / hdx**dim * dfq / hdx / np.where(r > 0, r * hdx, 1.0)
    return float(-np.sum(off[:, 0] ** 2 * dwdr_over_r))


def _rotation(omega):
    """v = omega x c (2D: omega about z)."""
    w = np.asarray(omega, float)
    if w.size == 1:
        return lambda c: w[0] * np.stack([-c[:, 1], c[:, 0]], axis=1)
    return lambda c: np.cross(w, c)


CASES = [(2, 20, [3e6]), (3, 12, [1e6, -2e6, 2.5e6])]


@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n,omega", CASES)
@pytest.mark.parametrize("cluster", [True, False])
def test_factor_vanishes_in_rigid_rotation(dim, n, omega, cluster):
    s, _, inner = _block(dim, n, _rotation(omega), cluster_pass=cluster)
    f = np.array(s.av_factor)
    print(f"{dim}D {s.pair_pass_used}: rotation f max inside {f[inner].max():.1e}, everywhere {f.max():.1e}")
    assert f.shape == (s.n,)
    assert f[inner].max() < 1e-3     # measured ~3e-17 (div v = 0 to rounding; also at the faces)


@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n,omega", CASES)
@pytest.mark.parametrize("cluster", [True, False])
def test_factor_is_one_in_uniform_compression(dim, n, omega, cluster):
    a = 0.1 * _c_over_h(dim, n)   # |div v| = 0.1 D c/h against the floor eps c/h
    s, _, inner = _block(dim, n, lambda c: -a * c, cluster_pass=cluster)
    f = np.array(s.av_factor)
    m = _lattice_moment(dim)
    ref = dim * a * m / (dim * a * m + EPS * s.cs[0] / s.h[0])
    print(f"{dim}D {s.pair_pass_used}: compression f min inside {f[inner].min():.9f} (reference {ref:.9f})")
    assert f[inner].min() > 0.99
    np.testing.assert_allclose(f[inner], ref, rtol=1e-9)


@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n,omega", CASES)
def test_factor_of_compression_with_rotation_uses_the_corrected_gradient(dim, n, omega):
    """v = -a c + omega x c: div v = -D a, |curl v| = 2 |omega|.  With the kernel correction L is
    the exact gradient at every particle, faces included, so f is the formula's value everywhere;
    without it, inside, up to the lattice moment (which div and curl share)."""
    w = np.asarray(omega, float)
    wabs = float(np.linalg.norm(w))
    rot = _rotation(omega)
    ch = _c_over_h(dim, n)
    a = 2.0 * wabs / dim        # div = curl: f ~ 1/2
    ref = dim * a / (dim * a + 2.0 * wabs + EPS * ch)
    s, _, _ = _block(dim, n, lambda c: -a * c + rot(c), kernel_correction=True)
    f = np.array(s.av_factor)
    print(f"{dim}D corrected: f {f.min():.9f}..{f.max():.9f} (reference {ref:.9f})")
    np.testing.assert_allclose(f, ref, rtol=1e-9)
    m = _lattice_moment(dim)
    ref_m = dim * a * m / (dim * a * m + 2.0 * wabs * m + EPS * ch)
    s, _, inner = _block(dim, n, lambda c: -a * c + rot(c), kernel_correction=False)
    print(f"{dim}D uncorrected: f inside {np.array(s.av_factor)[inner].mean():.9f} (lattice moment {m:.6f}: {ref_m:.9f})")
    np.testing.assert_allclose(np.array(s.av_factor)[inner], ref_m, rtol=1e-9)


def test_unknown_switch_is_rejected():
    with pytest.raises(ValueError, match="av_switch"):
        sx.Simulation(2, av_switch="balsra")
    p = _core.SolverParams()
    with pytest.raises(ValueError, match="unknown av_switch 'morris'"):
        p.av_switch = "morris"
    assert p.av_switch == "none" and p.av_switch_eps == EPS
    assert sx.Simulation(2).describe()["params"]["av_switch"] == "none"


# ----------------------------------------------------------------------------- off = as before
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n_side,cluster", [(2, 16, True), (2, 16, False), (3, 7, True), (1, 40, False)])
def test_switch_none_is_the_run_without_the_option(dim, n_side, cluster):
    res = []
    for opts in ({}, dict(av_switch="none")):
        sim = tcp._sim(dim, n_side, cluster=cluster, art=0.3 if dim > 1 else 0.0, **opts)
        s = sim.solver
        s.run_steps(10)
        assert s.params.av_switch == "none" and len(s.av_factor) == 0
        res.append([np.array(a) for a in (s.x, s.v, s.rho, s.e, s.S, s.acceleration)]
                   + [s.energies()["dissipation"]])
    for a, b in zip(*res):
        assert np.array_equal(a, b)


# ----------------------------------------------------------------------------- the two passes
@tcp.needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n_side", tcp.CASES)
@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
@pytest.mark.parametrize("art,bodies", [(0.0, 1), (0.3, 2)])
def test_cluster_pass_gives_the_scalar_rates_with_the_switch(dim, n_side, kernel, art, bodies):
    out = []
    for cluster in (True, False):
        sim = tcp._sim(dim, n_side, cluster=cluster, art=art, bodies=bodies, kernel=kernel, av_switch="balsara")
        s = sim.solver
        s.run_steps(3)
        s.compute_rates()
        r = tcp._rates(s)
        r["av_factor"] = np.array(s.av_factor)
        out.append((s.pair_pass_used, r))
    assert out[0][0].startswith("cluster (AVX") and out[1][0] == "scalar"
    f = out[1][1]["av_factor"]
    assert 0.05 < f.mean() < 0.95          # random velocities: the switch is neither on nor off
    tcp._assert_same(out[0][1], out[1][1], 1e-11)


@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n_side", tcp.CASES)
def test_switched_forces_cancel(dim, n_side):
    """(f_i + f_j)/2 is symmetric in i, j: the switched AV forces still cancel in the momentum."""
    sim = tcp._sim(dim, n_side, cluster=True, av_switch="balsara")
    s = sim.solver
    s.run_steps(2)
    s.compute_rates()
    ma = np.array(s.mass)[:, None] * np.array(s.acceleration)
    assert np.max(np.abs(ma.sum(axis=0))) < 1e-12 * np.abs(ma).sum(axis=0).max()


# ----------------------------------------------------------------------------- shocks keep their AV
@pytest.fixture
def balsara_everywhere(monkeypatch):
    """Every Simulation made during the test takes av_switch='balsara' (for the 1D verification
    scenes, which build their own)."""
    base = sx.Simulation

    class Switched(base):
        def __init__(self, dim, kernel="wendland", **options):
            super().__init__(dim, kernel, av_switch="balsara", **options)

    monkeypatch.setattr(sx, "Simulation", Switched)


@pytest.mark.usefixtures("sph_serial", "balsara_everywhere")
def test_sod_shock_tube_with_the_switch():
    """The tolerances of test_sph_verification_1d.test_sod_shock_tube (exact Riemann solution).
    Measured: p* 0.30284, u* 0.92125, shock 0.8484, contact 0.6882 (0.30285, 0.92115, 0.8484,
    0.6882 without the switch)."""
    pst, ust, xs, xc, s = v1._sod()
    print(f"Sod with the switch: p*={pst:.5f} u*={ust:.5f} shock={xs:.4f} contact={xc:.4f}")
    assert s.params.av_switch == "balsara"
    assert pst == pytest.approx(0.30313, rel=0.015)
    assert ust == pytest.approx(0.92745, rel=0.015)
    assert abs(xs - 0.8504) < 0.01
    assert abs(xc - 0.6855) < 0.015
    assert s.energy_drift < 1e-4


@pytest.mark.usefixtures("sph_serial", "balsara_everywhere")
def test_bar_on_wall_1d_with_the_switch():
    """The tolerances of test_elastic_bar_on_rigid_wall_convergence (contact 2L/c, stress rho c v0)
    at 80 particles.  Measured: contact 1.0035, stress 1.0137, rebound 0.9447 (0.9438 without)."""
    r = v1._bar_on_wall(80)
    print("1D bar with the switch:", {k: round(float(x), 5) for k, x in r.items()})
    assert abs(r["contact"] - 1) < 0.04
    assert abs(r["stress"] - 1) < 0.03
    assert r["drift"] < 1e-3
    assert 0.9 < r["rebound"] < 0.96


def _bar_2d(switch, nx=80, ny=8):
    """The 1D bar of test_sph_verification_1d (BAR) as a plane-strain strip, periodic across (ny
    rows), on a rigid wall: uniaxial strain, so the same contact time 2L/c_L and stress rho c_L v0;
    returns those ratios, the rebound and the AV dissipation over the initial kinetic energy."""
    L, rho, c0, G, v0 = (v1.BAR[k] for k in ("L", "rho", "c0", "G", "v0"))
    cL = math.sqrt(c0**2 + 4 * G / (3 * rho))
    dx = L / nx
    sim = sx.Simulation(2, av_alpha=1.0, av_beta=2.0, energy_tol=0.01, av_switch=switch,
                        periodic=[False, True], box_lo=[0.0, 0.0], box_hi=[0.0, ny * dx])
    m = sim.add_material(M.material(M.linear_eos(rho, c0), M.elastic(G)))
    x = sx.lattice([0.5 * dx, 0.0], [0.5 * dx + L, ny * dx], dx)
    sim.add_block(x, m, dx, velocity=(-v0, 0.0), h_over_dx=1.3)
    sim.add_plane([0.0, 0.0], [1.0, 0.0], contact_distance=0.5 * dx)
    s = sim.build()
    mid = np.abs(x[:, 0] - 0.5 * dx - 0.5 * L) < 0.6 * dx
    ts, F, sig = [], [], []
    while s.time < 2.6 * L / cL:
        s.step()
        ts.append(s.time)
        F.append(-s.rigid_body(0).force[0])
        sig.append(np.mean(s.S[mid, 0, 0] - s.p[mid]))
    ts, F, sig = np.array(ts), np.array(F), np.array(sig)
    on = np.nonzero(F > 0)[0]
    tau = (ts - ts[on[0]]) * cL / L
    return dict(contact=(ts[on[-1]] - ts[on[0]]) / (2 * L / cL),
                stress=np.median(sig[(tau > 0.7) & (tau < 1.3)]) / (-rho * cL * v0),
                rebound=np.mean(s.v[:, 0]) / v0, drift=s.energy_drift,
                dissipation=s.energies()["dissipation"].sum() / (0.5 * rho * L * ny * dx * v0**2))


@pytest.mark.usefixtures("sph_serial")
def test_bar_on_wall_2d_keeps_its_shock_viscosity():
    """Measured (nx 80): contact 1.0211 / 1.0212, stress 1.0166 / 1.0165, rebound 0.9481 / 0.9473,
    AV dissipation 8.28 % / 8.42 % of the kinetic energy, with / without the switch."""
    on, off = _bar_2d("balsara"), _bar_2d("none")
    print("2D bar with / without the switch:", {k: (round(float(on[k]), 5), round(float(off[k]), 5)) for k in on})
    assert abs(on["contact"] - 1) < 0.04
    assert abs(on["stress"] - 1) < 0.03
    assert on["drift"] < 1e-3
    assert on["dissipation"] > 0.9 * off["dissipation"] > 0.05


# ----------------------------------------------------------------------------- shear loses its AV
def _kolmogorov(switch, dim, n, steps=100, U=10.0):
    """v_x = U sin(2 pi y / L) in a periodic box of n^dim particles of an inviscid Tait fluid
    (c 1500 m/s); returns the kinetic energy lost, the AV dissipation and the change of kinetic +
    internal energy, each over the initial kinetic energy, after `steps` steps."""
    L = n * DX
    sim = sx.Simulation(dim, av_switch=switch, periodic=[True] * dim, box_lo=[0.0] * dim, box_hi=[L] * dim)
    m = sim.add_material(M.material(M.tait_eos(1000.0, 1500.0)))
    x = sx.lattice([0.0] * dim, [L] * dim, DX)
    v = np.zeros_like(x)
    v[:, 0] = U * np.sin(2 * np.pi * x[:, 1] / L)
    sim.add_block(x, m, DX, velocity=v, h_over_dx=1.3)
    s = sim.build()
    e0 = s.energies()
    k0 = e0["kinetic"].sum()
    s.run_steps(steps)
    e = s.energies()
    total = (e["kinetic"] + e["internal"] - e0["kinetic"] - e0["internal"]).sum()
    return (k0 - e["kinetic"].sum()) / k0, e["dissipation"].sum() / k0, total / k0


@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n,bound", [(2, 20, 1e-3), (3, 10, 2e-2)])
def test_shear_flow_keeps_its_kinetic_energy_with_the_switch(dim, n, bound):
    """Exact: no loss (steady inviscid flow).  Measured over 100 steps (5.2e-8 s): 2D 0.401 without
    the switch, 3.3e-5 with it; 3D 0.826 and 6.8e-3; without the switch the loss is the AV's
    dissipation (to 1e-3 of it)."""
    loss0, diss0, tot0 = _kolmogorov("none", dim, n)
    loss1, diss1, tot1 = _kolmogorov("balsara", dim, n)
    print(f"{dim}D Kolmogorov flow: kinetic energy lost {loss0:.4f} without, {loss1:.2e} with the switch; "
          f"AV dissipation {diss0:.4f} / {diss1:.2e}; energy balance {tot0:.1e} / {tot1:.1e}")
    assert loss0 > 0.3
    assert diss0 == pytest.approx(loss0, rel=1e-3)
    assert loss1 < bound
    assert loss1 < 0.02 * loss0
    assert abs(tot0) < 1e-3 and abs(tot1) < 1e-3
