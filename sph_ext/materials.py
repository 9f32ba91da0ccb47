"""Material constructors and the parameter sets of SPEC.md (SI units).

Each physical law is a compiled evaluator (``sph/eos.hpp``, ``sph/strength.hpp``) driven by a
parameter struct; these helpers fill the structs with named, unit-bearing arguments.

SPEC parameter sets (as given; see ENGINES.md: the JH-2 constants belong to an AD-85-like
alumina, not dense alumina or zirconia, no published zirconia JH-2 set is known):

* alumina (§4): rho 3420, G 108 GPa, nu 0.22, Mie-Grueneisen C 9003, S1 -3.06, S2 2.350,
  S3 -0.383, gamma0 1 (unusual signs: the denominator grows with compression, p saturates).
* JH-2 (§4): A 0.93, B 0.31, C 0, M 0.6, N 0.6, HEL 2.79 GPa, P_HEL 1.46 GPa, T 0.2 GPa,
  D1 0.005, D2 1, K1 130.95 GPa, K2 = K3 = 0.
* zirconia (§5, §6): rho 5850, G 95.31 GPa, nu 0.22, tensile strength 0.2 GPa,
  k 2.0 W/(m K), cp 278 J/(kg K), plastic work to heat fraction 1.0.
* water (§5): rho 1000, mu 1e-3 Pa s, Mie-Grueneisen C 1480, S1 2.56, S2 -1.986,
  S3 0.2286, gamma0 0.4934.
"""
from __future__ import annotations

import math

from . import _core

ALUMINA_MG = dict(rho0=3420.0, C=9003.0, S1=-3.06, S2=2.350, S3=-0.383, gamma0=1.0, a=0.0)
WATER_MG = dict(rho0=1000.0, C=1480.0, S1=2.56, S2=-1.986, S3=0.2286, gamma0=0.4934, a=0.0)
JH2_SPEC = dict(A=0.93, B=0.31, C=0.0, M=0.6, N=0.6, HEL=2.79e9, P_HEL=1.46e9, T=0.2e9, D1=0.005, D2=1.0)
JH2_K1 = 130.95e9
#: floor of the JH-2 fracture strain (the default of :func:`jh2`)
JH2_EFMIN = 1e-8


# ------------------------------------------------------------------------------------ EOS
def linear_eos(rho0: float, c0: float, p0: float = 0.0) -> _core.EOSParams:
    """p = p0 + c0^2 (rho - rho0)."""
    q = _core.EOSParams()
    q.kind, q.rho0, q.c0, q.p0 = _core.EOSKind.linear, rho0, c0, p0
    return q


def tait_eos(rho0: float, c0: float, gamma: float = 7.0, p0: float = 0.0) -> _core.EOSParams:
    """p = p0 + rho0 c0^2/gamma ((rho/rho0)^gamma - 1)  (Monaghan 1994)."""
    q = _core.EOSParams()
    q.kind, q.rho0, q.c0, q.gamma, q.p0 = _core.EOSKind.tait, rho0, c0, gamma, p0
    return q


def mie_gruneisen_eos(rho0: float, C: float, S1: float, S2: float = 0.0, S3: float = 0.0,
                      gamma0: float = 0.0, a: float = 0.0) -> _core.EOSParams:
    """LS-DYNA *EOS_GRUNEISEN (compression and tension branches), E = rho0 e."""
    q = _core.EOSParams()
    q.kind = _core.EOSKind.mie_gruneisen
    q.rho0, q.C, q.S1, q.S2, q.S3, q.gamma0, q.a = rho0, C, S1, S2, S3, gamma0, a
    return q


def polynomial_eos(rho0: float, K1: float, K2: float = 0.0, K3: float = 0.0) -> _core.EOSParams:
    """JH-2 polynomial p = K1 mu + K2 mu^2 + K3 mu^3 (compression), K1 mu (tension)."""
    q = _core.EOSParams()
    q.kind, q.rho0, q.K1, q.K2, q.K3 = _core.EOSKind.polynomial, rho0, K1, K2, K3
    return q


def ideal_gas_eos(gamma: float = 1.4, rho0: float = 1.0) -> _core.EOSParams:
    """p = (gamma - 1) rho e."""
    q = _core.EOSParams()
    q.kind, q.gamma, q.rho0 = _core.EOSKind.ideal_gas, gamma, rho0
    return q


# ------------------------------------------------------------------------------- strength
def fluid() -> _core.StrengthParams:
    return _core.StrengthParams()


def newtonian(mu_Pa_s: float) -> _core.StrengthParams:
    q = _core.StrengthParams()
    q.kind, q.mu = _core.StrengthKind.newtonian, mu_Pa_s
    return q


def elastic(G: float) -> _core.StrengthParams:
    q = _core.StrengthParams()
    q.kind, q.G = _core.StrengthKind.elastic, G
    return q


def j2(G: float, Y0: float, H: float = 0.0) -> _core.StrengthParams:
    """von Mises plasticity, sigma_y = Y0 + H eps_p."""
    q = _core.StrengthParams()
    q.kind, q.G, q.Y0, q.H = _core.StrengthKind.j2, G, Y0, H
    return q


def jh2(G: float, A: float, B: float, C: float, M: float, N: float, HEL: float, P_HEL: float, T: float,
        D1: float, D2: float, eps0: float = 1.0, SFMAX: float = 1e300, EFMIN: float = JH2_EFMIN,
        damage_radius: float = 0.0) -> _core.StrengthParams:
    """Johnson-Holmquist 2 (1994); strengths normalised by sigma_HEL = 1.5 (HEL - P_HEL).

    ``damage_radius`` [m] > 0 makes the damage nonlocal: each particle's damage increment is the
    average of the local increments (d eps_p / eps_f) within that radius, weighted by
    (1 - r^2/R^2)^2 V (sph/nonlocal.hpp), so that the damage zone's width is a material length
    and not the particle spacing; 0 is the local JH-2 law."""
    if not (damage_radius >= 0.0 and math.isfinite(damage_radius)):
        raise ValueError(f"jh2: damage_radius = {damage_radius!r} m must be finite and >= 0 (0: local damage)")
    q = _core.StrengthParams()
    q.kind = _core.StrengthKind.jh2
    q.G, q.A, q.B, q.C, q.M, q.N = G, A, B, C, M, N
    q.HEL, q.P_HEL, q.T, q.D1, q.D2, q.eps0, q.SFMAX, q.EFMIN = HEL, P_HEL, T, D1, D2, eps0, SFMAX, EFMIN
    q.damage_radius = damage_radius
    return q


def material(eos: _core.EOSParams, strength: _core.StrengthParams | None = None, k: float = 0.0, cp: float = 0.0,
             plastic_heat: float = 1.0, p_min: float = -math.inf) -> _core.Material:
    m = _core.Material()
    m.eos = eos
    m.strength = strength if strength is not None else fluid()
    t = _core.ThermalParams()
    t.k, t.cp, t.plastic_heat = k, cp, plastic_heat
    m.thermal = t
    m.p_min = p_min
    return m


def bulk_modulus(G: float, nu: float) -> float:
    return 2.0 * G * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu))


# --------------------------------------------------------------------------- SPEC materials
def crack_band_scale(dx_m: float, reference_dx_m: float) -> float:
    """Factor on the JH-2 fracture strain that keeps the damage energy per unit crack area the
    same at every particle spacing (the crack band of Bazant & Oh 1983).

    JH-2 damage (D += d eps_p / eps_f) has no length scale: it localises into a band a few
    smoothing lengths wide, so the energy a band dissipates, ~ sigma eps_f h per unit area,
    falls with h and the response of a damaging target keeps changing as dx is refined.
    Scaling eps_f by reference_dx / dx holds that energy at its value at ``reference_dx_m``,
    where the SPEC constants are used unchanged (factor 1).  Both lengths in metres, > 0."""
    if not (dx_m > 0.0 and reference_dx_m > 0.0 and math.isfinite(dx_m) and math.isfinite(reference_dx_m)):
        raise ValueError(f"crack_band_scale: dx = {dx_m!r} m and reference dx = {reference_dx_m!r} m must be "
                         "finite and positive")
    return reference_dx_m / dx_m


def alumina(strength: str = "elastic", fracture_strain_scale: float = 1.0,
            damage_radius_m: float = 0.0) -> _core.Material:
    """SPEC §4 alumina: Mie-Grueneisen EOS, G 108 GPa; strength 'elastic' or 'jh2'.

    ``fracture_strain_scale`` multiplies the JH-2 fracture strain (D1 and its floor EFMIN), see
    :func:`crack_band_scale`; 1 is the SPEC set.  ``damage_radius_m`` > 0: nonlocal JH-2 damage
    over that radius (:func:`jh2`)."""
    if not (fracture_strain_scale > 0.0 and math.isfinite(fracture_strain_scale)):
        raise ValueError(f"alumina: fracture_strain_scale = {fracture_strain_scale!r} must be finite and positive")
    G = 108e9
    if strength == "elastic":
        s = elastic(G)
    else:
        q = dict(JH2_SPEC, D1=JH2_SPEC["D1"] * fracture_strain_scale)
        s = jh2(G, **q, EFMIN=JH2_EFMIN * fracture_strain_scale, damage_radius=damage_radius_m)
    return material(mie_gruneisen_eos(**ALUMINA_MG), s)


def alumina_coating() -> _core.Material:
    """SPEC §4 coating layer: Mie-Grueneisen EOS + JH-2 strength and damage."""
    return alumina("jh2")


def zirconia(eos: str = "polynomial", damage_radius_m: float = 0.0) -> _core.Material:
    """SPEC §5/§6 zirconia: rho 5850, G 95.31 GPa, JH-2, k 2.0, cp 278, plastic heat 1.0.
    EOS: JH-2 polynomial with K1 130.95 GPa (SPEC gives no zirconia Mie-Grueneisen set).
    ``damage_radius_m`` > 0: nonlocal JH-2 damage over that radius [m] (see :func:`jh2`)."""
    G = 95.31e9
    return material(polynomial_eos(5850.0, JH2_K1), jh2(G, **JH2_SPEC, damage_radius=damage_radius_m), k=2.0,
                    cp=278.0, plastic_heat=1.0)


def water() -> _core.Material:
    """SPEC §5 water: Mie-Grueneisen EOS, Newtonian viscosity 1e-3 Pa s."""
    return material(mie_gruneisen_eos(**WATER_MG), newtonian(1e-3))
