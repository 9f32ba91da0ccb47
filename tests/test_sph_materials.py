"""Material evaluators (EOS, strength, damage) against NumPy twins over grids of inputs,
and the behaviour of the SPEC parameter sets over the range the studies reach."""
import math

import numpy as np
import pytest

from sph_ext import _core
from sph_ext import materials as M


# ----------------------------------------------------------------------------- NumPy twins
def np_mg(q, rho, e):
    mu = rho / q["rho0"] - 1.0
    E = q["rho0"] * e
    g0, a = q["gamma0"], q.get("a", 0.0)
    rc2 = q["rho0"] * q["C"] ** 2
    num = rc2 * mu * (1 + (1 - g0 / 2) * mu - a / 2 * mu**2)
    den = 1 - (q["S1"] - 1) * mu - q["S2"] * mu**2 / (mu + 1) - q["S3"] * mu**3 / (mu + 1) ** 2
    return np.where(mu > 0, num / den**2 + (g0 + a * mu) * E, rc2 * mu + (g0 + a * mu) * E)


def np_jh2(q, p, D, rate):
    Ps, Ts = p / q["P_HEL"], q["T"] / q["P_HEL"]
    fr = 1 + q["C"] * np.log(np.maximum(rate, 1.0))
    si = np.where(Ps + Ts > 0, q["A"] * np.clip(Ps + Ts, 0, None) ** q["N"] * fr, 0.0)
    sf = np.where(Ps > 0, q["B"] * np.clip(Ps, 0, None) ** q["M"] * fr, 0.0)
    return np.maximum(si - D * (si - sf), 0.0) * 1.5 * (q["HEL"] - q["P_HEL"])


def np_j2(S):
    d = S.shape[1]
    tr = np.einsum("nii->n", S)
    extra = tr**2 / (3 - d) if d < 3 else 0.0
    return 0.5 * (np.einsum("nij,nij->n", S, S) + extra)


def rand_dev(n, d, scale, rng):
    A = rng.normal(size=(n, d, d)) * scale
    S = 0.5 * (A + A.transpose(0, 2, 1))
    if d == 3:
        S -= np.einsum("n,ij->nij", np.einsum("nii->n", S) / 3, np.eye(3))
    return S


# ----------------------------------------------------------------------------- EOS
def test_linear_and_tait_against_twin():
    rho = np.linspace(900, 1100, 41)
    e = np.zeros_like(rho)
    q = M.linear_eos(1000.0, 50.0, p0=1e3)
    np.testing.assert_allclose(_core.eos_pressure(q, rho, e), 1e3 + 2500.0 * (rho - 1000), rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(_core.eos_sound_speed(q, rho, e), 50.0)
    q = M.tait_eos(1000.0, 50.0, gamma=7.0)
    B = 1000 * 2500 / 7
    np.testing.assert_allclose(_core.eos_pressure(q, rho, e), B * ((rho / 1000) ** 7 - 1), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(_core.eos_sound_speed(q, rho, e), 50.0 * (rho / 1000) ** 3, rtol=1e-12)


def test_ideal_gas_and_polynomial_against_twin():
    R, E = np.meshgrid(np.linspace(0.1, 2, 20), np.linspace(0.1, 3, 15))
    q = M.ideal_gas_eos(1.4)
    np.testing.assert_allclose(_core.eos_pressure(q, R.ravel(), E.ravel()), 0.4 * R.ravel() * E.ravel(), rtol=1e-14)
    np.testing.assert_allclose(_core.eos_sound_speed(q, R.ravel(), E.ravel()), np.sqrt(1.4 * 0.4 * E.ravel()), rtol=1e-14)
    q = M.polynomial_eos(5850.0, 130.95e9, 2e11, -3e11)
    mu = np.linspace(-0.2, 0.4, 61)
    rho = 5850 * (1 + mu)
    ref = np.where(mu > 0, 130.95e9 * mu + 2e11 * mu**2 - 3e11 * mu**3, 130.95e9 * mu)
    np.testing.assert_allclose(_core.eos_pressure(q, rho, 0 * rho), ref, rtol=1e-10, atol=1e-3)


@pytest.mark.parametrize("name", ["alumina", "water"])
def test_mie_gruneisen_against_twin(name):
    q = dict(M.ALUMINA_MG if name == "alumina" else M.WATER_MG)
    eos = M.mie_gruneisen_eos(**q)
    mu = np.linspace(-0.3, 1.0, 131)
    e = np.array([0.0, 1e4, 1e5, 1e6])
    MU, EE = np.meshgrid(mu, e)
    rho = q["rho0"] * (1 + MU.ravel())
    got = _core.eos_pressure(eos, rho, EE.ravel())
    np.testing.assert_allclose(got, np_mg(q, rho, EE.ravel()), rtol=1e-11, atol=1e-3)
    # with a != 0 as well (the Grueneisen coefficient g0 + a mu)
    q2 = dict(q, a=0.3)
    np.testing.assert_allclose(_core.eos_pressure(M.mie_gruneisen_eos(**q2), rho, EE.ravel()),
                               np_mg(q2, rho, EE.ravel()), rtol=1e-11, atol=1e-3)


@pytest.mark.parametrize("name", ["alumina", "water"])
def test_mie_gruneisen_behaviour_over_study_range(name):
    """Continuity at mu = 0, slope rho0 C^2, monotone compression branch, positive
    denominator, thermal term with a plus sign (heating raises the pressure)."""
    q = dict(M.ALUMINA_MG if name == "alumina" else M.WATER_MG)
    eos = M.mie_gruneisen_eos(**q)
    r0, C = q["rho0"], q["C"]
    mu = np.linspace(-0.2, 1.0, 2401)  # the impact reaches mu ~ 0.1-0.5; water jet mu < 0.5
    rho = r0 * (1 + mu)
    p = _core.eos_pressure(eos, rho, 0 * rho)
    assert np.all(np.diff(p) > 0), "pressure must increase with compression"
    eps = 1e-7
    pp = _core.eos_pressure(eos, r0 * np.array([1 - eps, 1 + eps]), np.zeros(2))
    assert abs(pp[1] - pp[0]) / (2 * eps) == pytest.approx(r0 * C**2, rel=1e-5)
    den = 1 - (q["S1"] - 1) * mu - q["S2"] * mu**2 / (mu + 1) - q["S3"] * mu**3 / (mu + 1) ** 2
    assert np.all(den[mu > 0] > 0)
    hot = _core.eos_pressure(eos, rho, np.full_like(rho, 1e5))
    np.testing.assert_allclose(hot - p, q["gamma0"] * r0 * 1e5, rtol=1e-9)
    c = _core.eos_sound_speed(eos, rho, 0 * rho)
    assert np.all(np.isfinite(c)) and np.all(c > 0)


def test_alumina_mie_gruneisen_saturates_below_hertz_pressure():
    """SPEC alumina (S1 = -3.06, S3 = -0.383): the denominator grows with compression, so the
    Hugoniot pressure saturates near 26 GPa and the tangent sound speed falls from 9003 m/s to
    about 2500 m/s at mu = 0.4.  The 30-47 GPa Hertz pressure of ENGINES.md cannot be reached
    by compression alone: documented here so that a change of the set is noticed."""
    q = M.ALUMINA_MG
    eos = M.mie_gruneisen_eos(**q)
    mu = np.array([0.1, 0.4, 1.0, 3.0])
    p = _core.eos_pressure(eos, q["rho0"] * (1 + mu), np.zeros(4))
    np.testing.assert_allclose(p, np_mg(q, q["rho0"] * (1 + mu), np.zeros(4)), rtol=1e-12)
    assert 15e9 < p[0] < 16e9
    assert p[2] < 30e9 and p[3] < 30e9
    c = _core.eos_sound_speed(eos, q["rho0"] * (1 + mu[:2]), np.zeros(2))
    assert c[1] < 0.35 * q["C"]


# ----------------------------------------------------------------------------- strength
def test_von_mises_invariant_against_twin():
    rng = np.random.default_rng(0)
    for d in (1, 2, 3):
        S = rand_dev(200, d, 1e8, rng)
        np.testing.assert_allclose(_core.von_mises(S), np.sqrt(3 * np_j2(S)), rtol=1e-12)
    # uniaxial: 1D S_xx = s means S = diag(s, -s/2, -s/2): von Mises = 1.5 |s|
    np.testing.assert_allclose(_core.von_mises(np.array([[[2.0]]])), [3.0])


def test_jh2_strength_against_twin_spec_set():
    q = M.JH2_SPEC
    sp = M.jh2(108e9, **q)
    assert sp.sigma_hel == pytest.approx(1.5 * (2.79e9 - 1.46e9))
    P, D = np.meshgrid(np.linspace(-0.3e9, 20e9, 80), np.linspace(0, 1, 11))
    rate = np.full(P.size, 1e5)
    got = _core.jh2_strength(sp, P.ravel(), D.ravel(), rate)
    np.testing.assert_allclose(got, np_jh2(q, P.ravel(), D.ravel(), rate), rtol=1e-12, atol=1e-3)
    # at the HEL pressure the intact strength is A (1 + T*)^N sigma_HEL
    s_hel = _core.jh2_strength(sp, np.array([1.46e9]), np.zeros(1), np.ones(1))[0]
    assert s_hel == pytest.approx(0.93 * (1 + 0.2 / 1.46) ** 0.6 * sp.sigma_hel, rel=1e-12)
    # no strength below the tensile limit, fractured material none in tension
    assert _core.jh2_strength(sp, np.array([-0.25e9]), np.zeros(1), np.ones(1))[0] == 0.0
    assert _core.jh2_strength(sp, np.array([-0.1e9]), np.ones(1), np.ones(1))[0] == 0.0


def test_jh2_strain_rate_term_against_twin():
    q = dict(M.JH2_SPEC, C=0.02)
    sp = M.jh2(95.31e9, **q)
    p = np.full(50, 2e9)
    rate = np.logspace(-2, 6, 50)
    np.testing.assert_allclose(_core.jh2_strength(sp, p, np.zeros(50), rate), np_jh2(q, p, 0 * p, rate), rtol=1e-12)


def test_j2_radial_return_against_twin():
    rng = np.random.default_rng(2)
    G, Y0, H = 80e9, 300e6, 2e9
    sp = M.j2(G, Y0, H)
    for d in (1, 2, 3):
        S = rand_dev(300, d, 400e6, rng)
        ep = rng.uniform(0, 0.1, 300)
        So, dep, dD, wp = _core.apply_strength(sp, S, np.zeros(300), ep, np.zeros(300), np.zeros(300))
        seq = np.sqrt(3 * np_j2(S))
        sy = Y0 + H * ep
        yielding = seq > sy
        dep_ref = np.where(yielding, (seq - sy) / (3 * G + H), 0.0)
        np.testing.assert_allclose(dep, dep_ref, rtol=1e-12, atol=1e-18)
        scale = np.where(yielding, (sy + H * dep_ref) / seq, 1.0)
        np.testing.assert_allclose(So, S * scale[:, None, None], rtol=1e-12, atol=1e-6)
        np.testing.assert_allclose(np.sqrt(3 * np_j2(So))[yielding], (sy + H * dep_ref)[yielding], rtol=1e-12)
        assert np.all(dD == 0)
        assert yielding.any() and (~yielding).any()


def test_jh2_return_damage_and_never_heals():
    q = M.JH2_SPEC
    G = 95.31e9
    sp = M.jh2(G, **q)
    rng = np.random.default_rng(4)
    n = 400
    S = rand_dev(n, 3, 2e9, rng)
    p = rng.uniform(-0.1e9, 5e9, n)
    D0 = rng.uniform(0, 1, n)
    So, dep, dD, wp = _core.apply_strength(sp, S, p, np.zeros(n), D0, np.ones(n))
    seq = np.sqrt(3 * np_j2(S))
    sy = np_jh2(q, p, D0, np.ones(n))
    yielding = seq > sy
    np.testing.assert_allclose(dep, np.where(yielding, (seq - sy) / (3 * G), 0), rtol=1e-12, atol=1e-18)
    ef = np.maximum(q["D1"] * np.clip((p + q["T"]) / q["P_HEL"], 0, None) ** q["D2"], 1e-8)
    np.testing.assert_allclose(dD, np.minimum(dep / ef, 1 - D0), rtol=1e-10, atol=1e-15)
    assert np.all(dD >= 0) and np.all(D0 + dD <= 1 + 1e-15)
    np.testing.assert_allclose(wp, sy * dep, rtol=1e-12, atol=1e-6)


@pytest.mark.parametrize("dx, ref", [(0.625e-6, 2.5e-6), (5e-6, 2.5e-6), (2.5e-6, 2.5e-6)])
def test_crack_band_scales_the_fracture_strain_and_the_damage_rate(dx, ref):
    """Crack band (issue #24): eps_f(dx) = eps_f,SPEC ref / dx, so a band ~dx wide that reaches
    D = 1 takes the same plastic strain times width at every dx; damage from the same plastic
    increment is dx / ref of the SPEC's, and the SPEC set is unchanged at dx = ref."""
    s = M.crack_band_scale(dx, ref)
    assert s == pytest.approx(ref / dx, rel=1e-15)
    q = M.JH2_SPEC
    base, scaled = M.alumina("jh2").strength, M.alumina("jh2", fracture_strain_scale=s).strength
    p = np.linspace(-0.15e9, 6e9, 200)
    ef = q["D1"] * np.clip((p + q["T"]) / q["P_HEL"], 0, None) ** q["D2"]
    np.testing.assert_allclose(_core.jh2_fracture_strain(scaled, p), np.maximum(s * ef, s * 1e-8), rtol=1e-13)
    np.testing.assert_allclose(_core.jh2_fracture_strain(scaled, p), s * _core.jh2_fracture_strain(base, p),
                               rtol=1e-13)
    # the same trial state: the same plastic strain and strength, damage 1/s of the SPEC's (below the cap)
    rng = np.random.default_rng(7)
    n = 300
    S = rand_dev(n, 2, 1.5e9, rng)
    pp = rng.uniform(0.0, 3e9, n)
    D0 = np.zeros(n)
    _, dep0, dD0, _ = _core.apply_strength(base, S, pp, np.zeros(n), D0, np.ones(n))
    _, dep1, dD1, _ = _core.apply_strength(scaled, S, pp, np.zeros(n), D0, np.ones(n))
    np.testing.assert_array_equal(dep0, dep1)
    uncapped = (dD0 < 1.0) & (dD0 * max(1.0, 1.0 / s) < 1.0)
    assert uncapped.sum() > 50
    np.testing.assert_allclose(dD1[uncapped], dD0[uncapped] / s, rtol=1e-12, atol=1e-300)


def test_crack_band_refuses_bad_lengths():
    for dx, ref in [(0.0, 2.5e-6), (2.5e-6, -1.0), (math.nan, 2.5e-6), (2.5e-6, math.inf)]:
        with pytest.raises(ValueError, match="crack_band_scale"):
            M.crack_band_scale(dx, ref)
    with pytest.raises(ValueError, match="fracture_strain_scale"):
        M.alumina("jh2", fracture_strain_scale=0.0)


def test_impact_scene_applies_the_crack_band_to_its_jh2_layer_only():
    from sph_scenes.impact import ImpactConfig, build
    from tbcrun.config import to_record
    base = dict(dx_m=10e-6, width_m=100e-6, depth_m=40e-6, jh2_layer_m=20e-6, sphere_diameter_m=30e-6)
    sim, _ = build(ImpactConfig(**base, damage_reference_dx_m=2.5e-6))
    top, sup, ball = sim._materials
    assert top.strength.D1 == pytest.approx(M.JH2_SPEC["D1"] * 0.25, rel=1e-15)
    assert top.strength.EFMIN == pytest.approx(0.25e-8, rel=1e-15)
    assert sup.strength.kind == ball.strength.kind == _core.StrengthKind.elastic
    sim, _ = build(ImpactConfig(**base))
    assert sim._materials[0].strength.D1 == M.JH2_SPEC["D1"]
    # a run without the crack band keeps its identity (the field is recorded only when set)
    assert "damage_reference_dx_m" not in to_record(ImpactConfig(**base))
    assert to_record(ImpactConfig(**base, damage_reference_dx_m=2.5e-6))["damage_reference_dx_m"] == 2.5e-6


def test_material_signal_speed_includes_shear():
    m = M.material(M.linear_eos(1000, 100.0), M.elastic(7.5e6))
    assert m.signal_speed(1000.0, 0.0) == pytest.approx(math.sqrt(100.0**2 + 4 * 7.5e6 / 3000), rel=1e-12)
    f = M.material(M.linear_eos(1000, 100.0), M.newtonian(1e-3))
    assert f.signal_speed(1000.0, 0.0) == pytest.approx(100.0)


def test_spec_material_sets():
    z = M.zirconia()
    assert z.eos.rho0 == 5850 and z.strength.G == 95.31e9 and z.strength.T == 0.2e9
    assert z.thermal.k == 2.0 and z.thermal.cp == 278.0 and z.thermal.plastic_heat == 1.0
    a = M.alumina_coating()
    assert a.eos.S1 == -3.06 and a.eos.S3 == -0.383 and a.strength.kind == _core.StrengthKind.jh2
    w = M.water()
    assert w.eos.gamma0 == 0.4934 and w.strength.mu == 1e-3
    assert M.bulk_modulus(108e9, 0.22) == pytest.approx(2 * 108e9 * 1.22 / (3 * 0.56))
