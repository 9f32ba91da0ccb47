"""1D verification of the SPH solver against analytic references, with observed orders.

* elastic wave speed in a periodic bar: the period equals the discrete SPH dispersion
  relation (a NumPy twin of the lattice sums) and tends to L / c_L;
* elastic bar hitting a rigid wall: contact time 2L/c, stress rho c v0, rebound at v0,
  convergence at three resolutions;
* transient heat conduction against the Fourier series, observed order ~2;
* Sod shock tube: p* 0.30313, u* 0.92745, shock 0.8504, contact 0.6855 at t = 0.2.
"""
import math

import numpy as np
import pytest

import sph_ext as sx
from sph_ext import kernels
from sph_ext import materials as M


pytestmark = pytest.mark.usefixtures("sph_serial")


# ----------------------------------------------------------------------------- wave speed
def _wave_period(nx, kernel="wendland", hdx=1.3, kc=False, cfl=0.3):
    L, rho, c0 = 1.0, 1000.0, 100.0
    G = 0.75 * rho * c0**2
    cL = math.sqrt(c0**2 + 4 * G / (3 * rho))
    dx = L / nx
    sim = sx.Simulation(1, kernel=kernel, periodic=[True], box_lo=[0.0], box_hi=[L], av_alpha=0.0, av_beta=0.0,
                        kernel_correction=kc, cfl=cfl)
    m = sim.add_material(M.material(M.linear_eos(rho, c0), M.elastic(G)))
    x = (np.arange(nx) + 0.5) * dx
    k = 2 * math.pi / L
    A = 1e-4 * cL
    sim.add_block(x[:, None], m, dx, velocity=(A * np.sin(k * x))[:, None], h_over_dx=hdx)
    s = sim.build()
    T = L / cL
    ts, am = [], []
    while s.time < 1.3 * T:
        s.step()
        ts.append(s.time)
        am.append(2.0 / nx * np.sum(s.v[:, 0] * np.sin(k * s.x[:, 0])))
    ts, am = np.array(ts), np.array(am)
    z = np.nonzero(np.diff(np.sign(am)))[0]
    tz = ts[z] - am[z] * (ts[z + 1] - ts[z]) / (am[z + 1] - am[z])
    period = tz[2] - tz[0]  # zero crossings at T/4, 3T/4, 5T/4
    # NumPy twin of the discrete dispersion: omega = c k G(k), G = -(1/k) sum_j dx sin(k|y_j|) W'(|y_j|)
    j = np.arange(1, 10)
    y = j * dx
    Ghat = -2.0 / k * np.sum(dx * np.sin(k * y) * kernels.dwdr(y, hdx * dx, 1, kernel))
    return period, T, T / Ghat


@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
def test_elastic_wave_speed_matches_discrete_dispersion(kernel):
    for nx in (25, 50, 100):
        period, T, T_disc = _wave_period(nx, kernel, cfl=0.1)
        print(f"{kernel} nx={nx}: period/T = {period / T:.5f}, discrete prediction {T_disc / T:.5f}")
        assert period == pytest.approx(T_disc, rel=1.5e-3)  # remaining: time-step phase error
        tol = 0.012 if kernel == "wendland" else 0.025  # lattice-moment bias at h/dx = 1.3
        assert abs(period / T - 1) < tol


def test_time_integrator_second_order():
    """Phase error of the kick-drift-kick integrator against the discrete dispersion: ~dt^2."""
    errs = []
    for cfl in (0.4, 0.2, 0.1):
        period, T, T_disc = _wave_period(50, "wendland", cfl=cfl)
        errs.append(abs(period / T_disc - 1))
    orders = [math.log2(errs[0] / errs[1]), math.log2(errs[1] / errs[2])]
    print("phase errors", errs, "observed temporal orders", orders)
    assert 1.6 < orders[0] < 2.6 and 1.6 < orders[1] < 2.6


def test_elastic_wave_speed_kernel_correction_helps():
    p0, T, _ = _wave_period(100, "cubic", kc=False)
    p1, _, _ = _wave_period(100, "cubic", kc=True)
    assert abs(p1 / T - 1) < abs(p0 / T - 1)


# ----------------------------------------------------------------------------- bar on a wall
BAR = dict(L=0.02, rho=1000.0, c0=800.0, G=2.7e8, v0=50.0)


def _bar_on_wall(nx, kappa=1.0):
    L, rho, c0, G, v0 = (BAR[k] for k in ("L", "rho", "c0", "G", "v0"))
    cL = math.sqrt(c0**2 + 4 * G / (3 * rho))
    dx = L / nx
    sim = sx.Simulation(1, kernel="wendland", av_alpha=1.0, av_beta=2.0, energy_tol=0.01)
    m = sim.add_material(M.material(M.linear_eos(rho, c0), M.elastic(G)))
    x = 0.5 * dx + (np.arange(nx) + 0.5) * dx
    sim.add_block(x[:, None], m, dx, velocity=(-v0,), h_over_dx=1.3)
    sim.add_plane([0.0], [1.0], stiffness=kappa, contact_distance=0.5 * dx)
    s = sim.build()
    mid = nx // 2
    ts, F, sig = [], [], []
    while s.time < 2.6 * L / cL:
        s.step()
        ts.append(s.time)
        F.append(-s.rigid_body(0).force[0])  # reaction on the wall is -x; force on the bar +x
        sig.append(s.S[mid, 0, 0] - s.p[mid])
    ts, F, sig = np.array(ts), np.array(F), np.array(sig)
    on = np.nonzero(F > 0)[0]
    t0, t1 = ts[on[0]], ts[on[-1]]
    tau = (ts - t0) * cL / L
    plateau = np.median(sig[(tau > 0.7) & (tau < 1.3)])
    return dict(contact=(t1 - t0) / (2 * L / cL), stress=plateau / (-rho * cL * v0),
                rebound=np.mean(s.v[:, 0]) / v0, drift=s.energy_drift,
                impulse=np.trapz(F, ts) / (2 * rho * L * v0))


def test_elastic_bar_on_rigid_wall_convergence():
    res = {nx: _bar_on_wall(nx) for nx in (40, 80, 160)}
    for nx, r in res.items():
        print(f"nx={nx}: contact/(2L/c)={r['contact']:.4f} stress/(rho c v0)={r['stress']:.4f} "
              f"rebound/v0={r['rebound']:.4f} impulse/(2 m v0)={r['impulse']:.4f} drift={r['drift']:.1e}")
        assert abs(r["contact"] - 1) < 0.04
        assert abs(r["stress"] - 1) < 0.03
        assert r["drift"] < 1e-3
    err = [1 - res[nx]["rebound"] for nx in (40, 80, 160)]
    orders = [math.log2(err[0] / err[1]), math.log2(err[1] / err[2])]
    print("rebound errors", err, "observed orders", orders)
    assert err[0] > err[1] > err[2] > 0
    assert min(orders) > 0.25  # artificial-viscosity dissipation at the impact front ~ dx^0.4
    assert err[2] < 0.05


def test_bar_impulse_equals_momentum_change():
    r = _bar_on_wall(80)
    # contact impulse = m (v0 + v_rebound)
    assert r["impulse"] == pytest.approx(0.5 * (1 + r["rebound"]), rel=5e-3)


# ----------------------------------------------------------------------------- heat conduction
def _fourier(x, t, L, alpha, nterms=400):
    n = np.arange(1, 2 * nterms, 2)[:, None]
    return np.sum(32 / (n * np.pi) ** 3 * np.sin(n * np.pi * x / L) * np.exp(-((n * np.pi / L) ** 2) * alpha * t), axis=0)


def heat_rod(n, kernel, hdx, T0):
    """Periodic rod [-L, L] of zirconia (SPEC §6), L = 100 µm, 2n particles, initial T = T0(x) [K]
    (x in m), heat conduction only, run to t = 0.05 L^2 / alpha; returns (state, x [m], L [m],
    alpha [m^2/s]).  Also used by tests/test_analytic_post_convergence.py."""
    L, rho, k, cp = 1e-4, 5850.0, 2.0, 278.0  # zirconia, SPEC §6
    alpha = k / (rho * cp)
    dx = L / n
    sim = sx.Simulation(1, kernel=kernel, mechanics=False, heat=True, periodic=[True], box_lo=[-L], box_hi=[L])
    m = sim.add_material(M.material(M.linear_eos(rho, 1000.0), None, k=k, cp=cp))
    x = -L + (np.arange(2 * n) + 0.5) * dx
    sim.add_block(x[:, None], m, dx, h_over_dx=hdx, T=0.0)
    s = sim.build()
    s.T[:] = T0(x)
    s.initialize()
    s.run_until(0.05 * L**2 / alpha)
    return s, x, L, alpha


def _heat(n, kernel, hdx):
    """Rod [0, L], T = 0 at both ends, T0 = 4x(L-x)/L^2, as the odd periodic extension on [-L, L]."""
    L = 1e-4
    s, x, L, alpha = heat_rod(n, kernel, hdx, lambda x: np.sign(x) * 4 * np.abs(x) * (L - np.abs(x)) / L**2)
    Te = np.sign(x) * _fourier(np.abs(x), s.time, L, alpha)
    return np.sqrt(np.mean((s.T - Te) ** 2)) / np.abs(Te).max()


def test_heat_conduction_fourier_series_order():
    err = [_heat(n, "cubic", 2.0) for n in (20, 40, 80)]
    orders = [math.log2(err[0] / err[1]), math.log2(err[1] / err[2])]
    print("heat rms errors", err, "observed orders", orders)
    assert 1.7 < orders[0] < 2.4 and 1.7 < orders[1] < 2.4
    assert err[2] < 5e-4


def test_heat_conduction_wendland_bounded_bias():
    e = _heat(40, "wendland", 1.3)
    print("wendland h/dx=1.3 rms error", e)
    assert e < 5e-3


# ----------------------------------------------------------------------------- Sod
def _sod(nl=400, kernel="cubic", hdx=1.5):
    g = 1.4
    dxl = 0.5 / nl
    dxr = 8 * dxl
    sim = sx.Simulation(1, kernel=kernel, adapt_h=True, av_alpha=1.0, av_beta=2.0, cfl=0.3, energy_tol=1e-3)
    m = sim.add_material(M.material(M.ideal_gas_eos(g)))
    xl = 0.5 - (np.arange(int(0.8 / dxl)) + 0.5) * dxl
    xr = 0.5 + (np.arange(int(0.8 / dxr)) + 0.5) * dxr
    sim.add_block(xl[:, None], m, dxl, rho=1.0, e=1.0 / (0.4 * 1.0), h_over_dx=hdx)
    sim.add_block(xr[:, None], m, dxr, rho=0.125, e=0.1 / (0.4 * 0.125), h_over_dx=hdx, volume=dxl / 0.125)
    s = sim.build()
    s.run_until(0.2)
    x = s.x[:, 0]
    o = np.argsort(x)
    x, p, u, r = x[o], s.p[o], s.v[o, 0], s.rho[o]
    pst = np.median(p[(x > 0.72) & (x < 0.82)])
    ust = np.median(u[(x > 0.6) & (x < 0.82)])
    half = 0.5 * (0.30313 + 0.1)
    i = np.nonzero((p[:-1] > half) & (p[1:] <= half) & (x[:-1] > 0.75))[0][0]
    xs = x[i] + (half - p[i]) * (x[i + 1] - x[i]) / (p[i + 1] - p[i])
    rh = 0.5 * (0.42632 + 0.26557)
    i = np.nonzero((r[:-1] > rh) & (r[1:] <= rh) & (x[:-1] > 0.55) & (x[:-1] < 0.8))[0][0]
    xc = x[i] + (rh - r[i]) * (x[i + 1] - x[i]) / (r[i + 1] - r[i])
    return pst, ust, xs, xc, s


def test_sod_shock_tube():
    pst, ust, xs, xc, s = _sod()
    print(f"Sod t={s.time:.4f}: p*={pst:.5f} u*={ust:.5f} shock={xs:.4f} contact={xc:.4f} drift={s.energy_drift:.1e}")
    assert pst == pytest.approx(0.30313, rel=0.015)
    assert ust == pytest.approx(0.92745, rel=0.015)
    assert abs(xs - 0.8504) < 0.01
    assert abs(xc - 0.6855) < 0.015
    assert s.energy_drift < 1e-4  # total energy conserved by the pair sums


# ----------------------------------------------------------------------------- body-body contact
def _two_bars(nx=80, rho2=1000.0, c2=800.0, G2=2.7e8, **opts):
    L, v0 = 0.02, 20.0
    rho1, c1, G1 = 1000.0, 800.0, 2.7e8
    cL1 = math.sqrt(c1**2 + 4 * G1 / (3 * rho1))
    cL2 = math.sqrt(c2**2 + 4 * G2 / (3 * rho2))
    Z1, Z2 = rho1 * cL1, rho2 * cL2
    dx = L / nx
    sim = sx.Simulation(1, av_alpha=1.0, av_beta=2.0, energy_tol=0.01, **opts)
    m1 = sim.add_material(M.material(M.linear_eos(rho1, c1), M.elastic(G1)))
    m2 = sim.add_material(M.material(M.linear_eos(rho2, c2), M.elastic(G2)))
    x1 = -(np.arange(nx) + 0.5) * dx - 0.5 * dx
    x2 = (np.arange(nx) + 0.5) * dx + 0.5 * dx
    sim.add_block(x1[:, None], m1, dx, velocity=(v0,), body=0)
    sim.add_block(x2[:, None], m2, dx, velocity=(0.0,), body=1)
    s = sim.build()
    P0 = np.sum(s.mass * s.v[:, 0])
    i1 = nx // 2
    ts, s1, p2 = [], [], []
    while s.time < 3.0 * L / min(cL1, cL2) + dx / v0:
        s.step()
        ts.append(s.time)
        s1.append(s.S[i1, 0, 0] - s.p[i1])
        p2.append(np.sum(s.mass[nx:] * s.v[nx:, 0]))
    ts, s1 = np.array(ts), np.array(s1)
    # first contact: the step after which the target has gained momentum
    t0 = ts[np.nonzero(np.abs(p2) > 1e-9 * abs(P0))[0][0]]
    tau = (ts - t0) * cL1 / L   # time since first contact over the striker's transit time
    stress = np.median(s1[(tau > 0.8) & (tau < 1.2)]) / (-Z1 * Z2 * v0 / (Z1 + Z2))
    v1, v2 = np.mean(s.v[:nx, 0]) / v0, np.mean(s.v[nx:, 0]) / v0
    gap = (s.x[nx:, 0].min() - s.x[:nx, 0].max()) / dx
    t_first = t0 * v0 / dx   # in units of the time the striker needs to close the one-dx gap between the surfaces
    return dict(stress=stress, v1=v1, v2=v2, gap=gap, dP=np.sum(s.mass * s.v[:, 0]) - P0, P0=P0, drift=s.energy_drift,
                t_first=t_first, dt=float(s.dt) * v0 / dx)


def test_two_bodies_equal_bars_exchange_velocity():
    """Identical elastic bars (different bodies): interface stress rho c v0 / 2, the striker
    stops, the target leaves at v0, the compression-only interface lets them separate."""
    r = _two_bars()
    print("equal bars", r)
    assert abs(r["stress"] - 1) < 0.1
    assert abs(r["v1"]) < 0.06 and abs(r["v2"] - 1) < 0.06
    assert r["gap"] > 1.0
    assert abs(r["dP"]) < 1e-12 * abs(r["P0"])


def test_two_bodies_different_materials_interface_stress():
    """Bars of different impedance Z1, Z2: interface stress Z1 Z2 v0 / (Z1 + Z2)."""
    r = _two_bars(rho2=3000.0, c2=1500.0, G2=3e9)
    print("impedance mismatch", r)
    assert abs(r["stress"] - 1) < 0.05
    assert r["v1"] < 0  # the striker rebounds from the stiffer bar
    assert abs(r["dP"]) < 1e-12 * abs(r["P0"])


def test_two_bodies_surface_contact_touches_at_the_surfaces():
    """interbody_contact: the bars meet by a penalty acting where the particles' surfaces overlap.
    Centres 2 dx apart, surfaces 1 dx apart: the contact starts when the striker has closed that
    gap (t = dx / v0, to one step), where the interface rule acts at the kernel's reach (2h = 2.6 dx,
    from the first step). In 1D the penalty has the bar's own stiffness M / dx, so the bars then
    behave as one: interface stress Z v0 / 2, the striker stops, the target leaves at v0, energy and
    momentum conserved (its work is held in the internal energy and given back)."""
    r = _two_bars(interbody_contact=True)
    ref = _two_bars()
    print("surface contact", r, "| interface rule", ref)
    assert abs(r["t_first"] - 1.0) < r["dt"] + 1e-9
    assert ref["t_first"] < 2 * ref["dt"]
    assert abs(r["stress"] - 1) < 0.05
    assert abs(r["v1"]) < 0.04 and abs(r["v2"] - 1) < 0.04
    assert r["gap"] > 1.0
    assert abs(r["dP"]) < 1e-12 * abs(r["P0"])
    assert r["drift"] < 1e-3


def test_two_bodies_surface_contact_impedance_mismatch():
    """The contact between bars of different impedance: interface stress Z1 Z2 v0 / (Z1 + Z2)."""
    r = _two_bars(rho2=3000.0, c2=1500.0, G2=3e9, interbody_contact=True)
    print("surface contact, impedance mismatch", r)
    assert abs(r["stress"] - 1) < 0.05
    assert r["v1"] < 0
    assert abs(r["dP"]) < 1e-12 * abs(r["P0"])


def test_surface_contact_rejects_bad_options():
    for opts, msg in (({"interbody_contact": True, "interbody_coupling": True}, "exclude each other"),
                      ({"interbody_contact": True, "contact_stiffness": 0.0}, "contact_stiffness")):
        with pytest.raises(ValueError, match=msg):
            _two_bars(nx=8, **opts)


def test_surface_contact_stiffness_shortens_the_cfl_step():
    """contact_stiffness kappa > 1 raises the penalty's frequency by sqrt(kappa): the CFL step
    takes it as the rigid bodies' penalty does (sound speed times sqrt(kappa)); kappa = 1 keeps it."""
    dts = {}
    for kappa in (1.0, 4.0):
        r = _two_bars(nx=20, interbody_contact=True, contact_stiffness=kappa)
        dts[kappa] = r["dt"]
    ref = _two_bars(nx=20)["dt"]
    assert dts[1.0] == pytest.approx(ref, rel=0.02)
    assert dts[4.0] == pytest.approx(0.5 * dts[1.0], rel=0.02)
