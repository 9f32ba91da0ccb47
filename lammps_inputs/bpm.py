"""The bonded material of SPEC §1 on LAMMPS: ``bond_style bpm/rotational`` (issue #26, item 2).

A LAMMPS deck and data file for a bonded specimen are written into a run folder from the same
configuration objects as the YADE scenes (:class:`yade_scripts.uniaxial_tension.TensionConfig`
with its :class:`yade_scripts.bonded_material.MaterialConfig`, e.g. ``load_params("tbc")``),
never by hand; the deck runs on its own (``lmp -in tension.in`` or ``mpiexec -n 2 lmp -in
tension.in`` in that folder) or through :func:`lammps_inputs.runner.run_deck`, and
:func:`read_tension` reads its output back. Nothing here imports YADE or ``lammps``:
the packing comes from :mod:`geometry` (FIRE packer, :func:`geometry.columnar_layer` with one
column) or from ``cubic_lattice`` (NumPy), the time step and bonds from NumPy/SciPy.

LAMMPS model (LAMMPS 22 Jul 2025, BPM and GRANULAR packages)
-----------------------------------------------------------
``atom_style bpm/sphere``, ``fix nve/bpm/sphere``, ``bond_style bpm/rotational smooth no``
(forces of a bond, from its reference state stored at the first step, so a packing starts
stress-free, r vector between the centres, r0 its reference length)::

    Fr = Kr (r - r0)                    normal force, > 0 in tension
    Fs = Ks r gamma (+ the part from the particles' rotations)   gamma: rotation of the bond
                                        direction seen from the particles' frame (Wang 2009)
    Tb = Kb theta,   Tt = Kt psi        bending and twisting torques of the relative rotation
    B  = max(0, Fr/Fcr + |Fs|/Fcs + |Tb|/Tcb + |Tt|/Tct),   the bond breaks once B >= 1

(bond damping gnorm, gslide, groll, gtwist adds forces from relative velocities; B uses the
elastic terms only). LAMMPS takes the shear angle as gamma = acos(r0.r / (|r0| |r|)), which
resolves no angle below sqrt(2e-16) ~ 1.5e-8 rad: round-off becomes a force noise of about
Ks r 1.5e-8 (1e-8 N for tbc.json) per bond, seen as a 2.5e-6 relative difference of the
stress between 1 and 2 MPI ranks. A broken bond is gone; the pair then meets only through the contact
pair style. ``smooth no``: a bond snaps at B = 1, as the YADE bond does (``smooth yes`` would
scale every force by 1 - B^4 on the way).

Mapping (what each parameter becomes; R1, R2 radii of the pair, A = pi min(R1, R2)^2)
------------------------------------------------------------------------------------
The production material is the calibrated CohFrict bond of
:mod:`yade_scripts.bonded_material` (``calibration/params/tbc.json``); :func:`bond_coefficients`
maps it, one bond type per distinct set of coefficients (pairs of other radii get other
stiffnesses and strengths, as in YADE)::

    CohFrict (MaterialConfig)              bpm/rotational / LAMMPS
    kn = 2 E R1 R2 / (R1 + R2)   young_Pa  Kr = kn                       exact (same law)
    ks = stiffness_ratio kn                Ks = ks                       same stiffness; the
                                           shear displacement of a rotation-free deformation
                                           is the same (r gamma), its rotational part is
                                           measured at the bond's middle, not at YADE's
                                           contact point
    kr = ktw = moment_stiffness_ratio ks R1 R2                          Kb = Kt = kr (N m/rad)
    sigma_t A  tensile_strength_Pa         Fcr = tensile_strength_Pa A   exact in pure tension
    c A + Fn tan(phi)   cohesion_Pa        Fcs = cohesion_Pa A
    (moments never break a CohFrict bond)  Tcb = Tct = UNBREAKABLE_TORQUE_Nm (no moment term)
    friction_deg (contacts, shear cap)     pair granular tangential mu = tan(friction_deg)
    unbonded contact kn, ks                pair granular hooke kn = young_Pa radius_m,
                                           kt = stiffness_ratio kn (one value for all pairs)
    bonding_range f: d < f (R1 + R2)       the same pairs are bonded (data file Bonds section)
    damping (local, non-viscous, Cundall)  fix damping/cundall damping damping (same law:
                                           -gamma |F_k| sign(F_k v_k) per component)
    density_kg_m3                          atom density (mass 4/3 pi R^3 rho)
    dt_safety                              dt = dt_safety min_i sqrt(m_i / sum_j (kn + ks))

What has no counterpart, said plainly:

* the shear criterion: YADE breaks on |Fs| > c A + Fn tan(phi) (compression Fn > 0), apart
  from the tensile one; bpm/rotational adds the terms, Fr/Fcr + |Fs|/Fcs >= 1. Under
  compression (Fr < 0) that is a Mohr-Coulomb line |Fs| = Fcs + (Fcs/Fcr)|Fr|, i.e. a friction
  coefficient c/sigma_t (6.27 for tbc.json, phi = 81 deg) in place of tan(friction_deg); in
  tension the two strengths interact linearly (YADE: each on its own). friction_deg acts on
  the contacts of broken bonds only;
* ``rolling_strength`` (CohFrict caps the bond moments at eta R |Fn|, plastic): bpm moments
  are elastic up to breaking; no cap;
* YADE's broken bond in overlap keeps kn, ks and friction; here the granular contact (hooke,
  one kn for every pair) takes over once the particles touch;
* ``radius_spread`` shapes the packing only; ``block_rotations`` is not supported (refused).

The parallel bond of SPEC §1 (Potyondy & Cundall 2004: bond modulus Ebar, kn/ks, sigma_c,
tau_c, radius Rbar = lambda min(R1, R2), area A = pi Rbar^2, I = pi Rbar^4 / 4, J = 2 I) maps
term by term, see :func:`parallel_bond_coefficients`::

    Kr = Ebar A / (R1 + R2)    Ks = Kr / (kn/ks)    Kb = Ebar I / (R1 + R2)   Kt = Ks J / A
    Fcr = sigma_c A            Fcs = tau_c A        Tcb = sigma_c I / Rbar    Tct = tau_c J / Rbar

so that Fr/Fcr + |Tb|/Tcb is the parallel bond's tensile stress over sigma_c and
|Fs|/Fcs + |Tt|/Tct its shear stress over tau_c; PFC breaks when either reaches 1, LAMMPS when
their sum does (weaker under mixed loading). The bonding gap 2e-7 m becomes the range
d < R1 + R2 + gap (:func:`bonded_pairs` with ``bonding_range`` 1 and ``gap_m``); the parallel
bond's own contact springs are the granular pair. The production decks use the CohFrict mapping (the calibrated material).

Broken bonds, tensile or shear (the rule)
-----------------------------------------
LAMMPS records each broken bond (atom ids, the step it broke) with the bond style's
``store/local`` keyword into ``broken.dump``; the deck also writes the state of every intact
bond every ``bond_record_every`` steps (``bonds.dump.gz``: length r, reference length r0 and
the total bond force F from ``compute bond/local``, so Fr = Kr (r - r0) and
|Fs| = sqrt(|F|^2 - Fr^2), the shear force being normal to the bond). A broken bond is **tensile** when, at its
last record before it broke, its normal term of B, Fr/Fcr, is at least its shear term
|Fs|/Fcs, and **shear** otherwise (Fr < 0 makes the normal term negative: a bond broken
under compression is shear). The moment terms are zero here (Tcb = Tct unbreakable), so the
two terms are the whole criterion. Like YADE's ``BondTracker`` the split is an estimate
between records; the total is exact. Under MPI a bond straddling two ranks is computed on
both (newton bond off) and recorded twice: records are made unique by atom pair.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from tbcrun.config import ConfigError
from yade_scripts.bonded_material import MaterialConfig, cubic_lattice
from yade_scripts.uniaxial_driver import UniaxialConfig, affine_strain, elastic_constants

#: torque limit that no bond reaches (N m): moments never break a CohFrict bond
UNBREAKABLE_TORQUE_Nm = 1e30
#: solid fraction of the random specimen packed by geometry/ (its default; the FIRE packer
#: jams at about 0.56 in a box a few diameters wide)
SOLID_FRACTION = 0.55
DECK, DATA, LOG, COEFFS = "tension.in", "specimen.data", "tension.log", "bond_coeffs.in"
GAUGE_DUMP, BONDS_DUMP, BROKEN_DUMP, META = ("gauge.dump.gz", "bonds.dump.gz", "broken.dump",
                                             "bpm.json")


# ----------------------------------------------------------------------------- mapping
@dataclass(frozen=True)
class BondCoefficients:
    """bpm/rotational coefficients of each bond (arrays of one length), SI units."""

    Kr: np.ndarray
    Ks: np.ndarray
    Kt: np.ndarray
    Kb: np.ndarray
    Fcr: np.ndarray
    Fcs: np.ndarray
    Tct: np.ndarray
    Tcb: np.ndarray

    NAMES = ("Kr", "Ks", "Kt", "Kb", "Fcr", "Fcs", "Tct", "Tcb")

    def table(self) -> np.ndarray:
        return np.column_stack([getattr(self, n) for n in self.NAMES])


def bond_coefficients(m: MaterialConfig, r1, r2) -> BondCoefficients:
    """The CohFrict bond of ``m`` between radii ``r1``, ``r2`` as bpm/rotational coefficients
    (module docstring): Kr = 2 E R1 R2/(R1+R2), Ks = ratio Kr, Kb = Kt = beta Ks R1 R2,
    Fcr = sigma_t pi min(R)^2, Fcs = c pi min(R)^2, torques unbreakable."""
    if m.law != "cohfrict":
        raise ConfigError(f"MaterialConfig.law = {m.law!r}: the LAMMPS mapping exists for "
                          "'cohfrict' (the calibrated production law) only")
    if m.block_rotations:
        raise ConfigError("MaterialConfig.block_rotations = True: not supported on LAMMPS "
                          "(bpm/rotational needs free particle rotations)")
    r1, r2 = np.asarray(r1, float), np.asarray(r2, float)
    kn = 2.0 * m.young_Pa * r1 * r2 / (r1 + r2)
    ks = m.stiffness_ratio * kn
    kr = m.moment_stiffness_ratio * ks * r1 * r2
    area = math.pi * np.minimum(r1, r2) ** 2
    big = np.full_like(kn, UNBREAKABLE_TORQUE_Nm)
    return BondCoefficients(Kr=kn, Ks=ks, Kt=kr, Kb=kr.copy(), Fcr=m.tensile_strength_Pa * area,
                            Fcs=m.cohesion_Pa * area, Tct=big, Tcb=big.copy())


def parallel_bond_coefficients(young_Pa: float, kn_over_ks: float, tensile_Pa: float,
                               shear_Pa: float, r1, r2, radius_multiplier: float = 1.0
                               ) -> BondCoefficients:
    """A Potyondy-Cundall parallel bond (SPEC §1 parameters) as bpm/rotational coefficients,
    term by term (module docstring); ``radius_multiplier`` lambda: Rbar = lambda min(R)."""
    r1, r2 = np.asarray(r1, float), np.asarray(r2, float)
    rb = radius_multiplier * np.minimum(r1, r2)
    area, inertia = math.pi * rb**2, math.pi * rb**4 / 4.0
    polar = 2.0 * inertia
    kr = young_Pa * area / (r1 + r2)
    ks = kr / kn_over_ks
    return BondCoefficients(Kr=kr, Ks=ks, Kt=ks * polar / area, Kb=young_Pa * inertia / (r1 + r2),
                            Fcr=tensile_Pa * area, Fcs=shear_Pa * area,
                            Tct=shear_Pa * polar / rb, Tcb=tensile_Pa * inertia / rb)


# ----------------------------------------------------------------------------- specimen
def specimen_spheres(cfg: UniaxialConfig) -> np.ndarray:
    """Spheres (rows x, y, z, r) of the W x W x H specimen of ``cfg``.

    ``packing = "cubic"``: the simple cubic lattice of YADE's ``build_uniaxial``;
    ``"random"``: one column of :func:`geometry.columnar_layer` (FIRE packer, seed
    ``packing_seed``, radius spread ``radius_spread``, solid fraction :data:`SOLID_FRACTION`)."""
    m = cfg.material
    W, H = cfg.width_m, cfg.height_m
    if cfg.packing == "cubic":
        n = (max(1, round(W / (2 * m.radius_m))),) * 2 + (max(2, round(H / (2 * m.radius_m))),)
        return cubic_lattice(n, m.radius_m)
    from geometry import columnar_layer

    layer = columnar_layer(nx=1, ny=1, column_width_m=W, height_m=H, radius_m=m.radius_m,
                           radius_dispersion=m.radius_spread, packing="random",
                           target_solid_fraction=SOLID_FRACTION, seed=cfg.packing_seed)
    return np.column_stack([layer.positions_m, layer.radii_m])


def bonded_pairs(spheres: np.ndarray, bonding_range: float, gap_m: float = 0.0) -> np.ndarray:
    """Pairs (i < j) with centre distance d < f (R1 + R2) + gap: YADE's bonding rule
    (``create_bonds``, f = ``bonding_range``), or the parallel bond's gap with f = 1."""
    x, r = spheres[:, :3], spheres[:, 3]
    tree = cKDTree(x)
    p = tree.query_pairs(bonding_range * 2.0 * float(r.max()) + gap_m, output_type="ndarray")
    if p.size == 0:
        return np.empty((0, 2), dtype=int)
    d = np.linalg.norm(x[p[:, 0]] - x[p[:, 1]], axis=1)
    keep = d < bonding_range * (r[p[:, 0]] + r[p[:, 1]]) + gap_m
    p = np.sort(p[keep], axis=1)
    return p[np.lexsort((p[:, 1], p[:, 0]))]


def stable_time_step(spheres: np.ndarray, pairs: np.ndarray, coeffs: BondCoefficients,
                     density: float) -> float:
    """min_i sqrt(m_i / sum_j (Kr + Ks)) over the bonded particles: the estimate of
    :func:`yade_scripts.bonded_material.stable_time_step` on the same bonds."""
    mass = density * 4.0 / 3.0 * math.pi * spheres[:, 3] ** 3
    k = np.zeros(len(spheres))
    np.add.at(k, pairs[:, 0], coeffs.Kr + coeffs.Ks)
    np.add.at(k, pairs[:, 1], coeffs.Kr + coeffs.Ks)
    has = k > 0
    return float(np.min(np.sqrt(mass[has] / k[has])))


def _bond_types(table: np.ndarray, digits: int = 9) -> tuple[np.ndarray, np.ndarray]:
    """One bond type per distinct row of coefficients (rounded to ``digits`` significant
    digits): (type of each bond, 1-based; the coefficients of each type)."""
    rounded = np.array([[float(f"{v:.{digits}g}") for v in row] for row in table])
    uniq, inverse = np.unique(rounded, axis=0, return_inverse=True)
    return inverse.reshape(-1) + 1, uniq


# ----------------------------------------------------------------------------- the deck
def write_tension(cfg: UniaxialConfig, folder: str | Path, *, spheres: np.ndarray | None = None,
                  run_steps: int | None = None, bond_record_every: int = 0) -> dict:
    """Write the uniaxial tension test of ``cfg`` (its ``mode`` must be tension) into
    ``folder``: data file, deck and ``bpm.json`` (what :func:`read_tension` needs).

    Loading as YADE's ``uniaxial_driver``: the particles of the end layers (``platen_layer``
    mean diameters) are driven apart along z at +-v (ramped up linearly over
    ``ramp_fraction`` of ``steps_to_peak``), free laterally and in rotation; the run stops
    when sigma < ``stop_drop`` peak after the peak with bonds broken, or at ``max_strain``.
    ``spheres``: the packing (rows x, y, z, r; default :func:`specimen_spheres`);
    ``run_steps``: stop after this many steps instead (a short elastic run);
    ``bond_record_every``: steps between bond records (default 4 x the record interval).
    Returns the specimen facts (particles, bonds, dt, rate, steps)."""
    if cfg.mode != "tension":
        raise ConfigError(f"{type(cfg).__name__}.mode = {cfg.mode!r}: only tension is written "
                          "for LAMMPS so far")
    m = cfg.material
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sph = specimen_spheres(cfg) if spheres is None else np.asarray(spheres, float)
    pairs = bonded_pairs(sph, m.bonding_range)
    if len(pairs) == 0:
        raise ConfigError("no bonded pairs in the specimen: bonding_range too small")
    co = bond_coefficients(m, sph[pairs[:, 0], 3], sph[pairs[:, 1], 3])
    btype, type_table = _bond_types(co.table())
    dt = m.dt_safety * stable_time_step(sph, pairs, co, m.density_kg_m3)
    W, H = cfg.width_m, cfg.height_m
    z, r = sph[:, 2], sph[:, 3]
    layer = cfg.platen_layer * 2.0 * m.radius_m
    zmin, zmax = (z - r).min(), (z + r).max()
    bot = z - r < zmin + 0.999 * layer
    top = z + r > zmax - 0.999 * layer
    if np.any(bot & top):
        raise ConfigError("platen layers overlap: specimen too short for the platen_layer")
    zc = 0.5 * (zmin + zmax)
    gauge = (np.abs(z - zc) < H / 4) & ~bot & ~top
    rate = cfg.strain_rate_1_per_s or cfg.peak_strain_guess / (cfg.steps_to_peak * dt)
    v_end = 0.5 * rate * H
    every = cfg.record_every or max(5, int(cfg.peak_strain_guess / (rate * dt)) // 400)
    max_steps = int(cfg.max_strain / (rate * dt)) + every
    n_ramp = int(round(cfg.ramp_fraction * cfg.peak_strain_guess / (rate * dt)))
    bond_every = bond_record_every or 4 * every
    # the run ends on a bond-record step (the halt test runs there too), so that the broken
    # bonds of its last interval are written: fix store/local hands them over every interval
    steps = int(run_steps) if run_steps else max_steps
    steps = -(-steps // bond_every) * bond_every
    r0_max = float(np.max(np.linalg.norm(sph[pairs[:, 0], :3] - sph[pairs[:, 1], :3], axis=1)))
    kn_contact = m.young_Pa * m.radius_m
    facts = {"particles": int(len(sph)), "bonds": int(len(pairs)),
             "bond_types": int(len(type_table)), "bonds_per_particle": 2.0 * len(pairs) / len(sph),
             "dt_s": dt, "strain_rate_1_per_s": rate, "v_end_m_per_s": v_end,
             "record_every": every, "bond_record_every": bond_every, "steps": steps,
             "ramp_steps": n_ramp, "width_m": W, "height_m": H,
             "platen_bottom": int(bot.sum()), "platen_top": int(top.sum()),
             "gauge": int(gauge.sum()), "fit_lo": cfg.fit_lo, "fit_hi": cfg.fit_hi,
             "damage_limit": cfg.damage_limit, "stop_drop": cfg.stop_drop}
    _write_data(folder / DATA, sph, pairs, btype, len(type_table), m,
                1 + bot + 2 * top, 1 + gauge)
    _write_coeffs(folder / COEFFS, type_table)
    (folder / DECK).write_text(_tension_deck(cfg, facts, bot, top, gauge, dt, rate, v_end, every,
                                             steps, n_ramp, bond_every, r0_max, kn_contact))
    (folder / META).write_text(json.dumps({"facts": facts,
                                           "type_Kr_Fcr_Fcs": type_table[:, [0, 4, 5]].tolist()},
                                          indent=1) + "\n")
    return facts


def _write_data(path: Path, sph, pairs, btype, n_types: int, m: MaterialConfig, atype, mol
                ) -> None:
    """LAMMPS data file: atoms (bpm/sphere: id molecule type diameter density x y z) and
    bonds (id type atom1 atom2); the coefficients of each type are in :data:`COEFFS`."""
    lo = sph[:, :3].min(0) - sph[:, 3].max()
    hi = sph[:, :3].max(0) + sph[:, 3].max()
    out = [f"LAMMPS data file: bonded specimen, {len(sph)} spheres, {len(pairs)} bpm/rotational "
           "bonds (written by lammps_inputs/bpm.py, do not edit)", "",
           f"{len(sph)} atoms", f"{len(pairs)} bonds", "3 atom types",
           f"{n_types} bond types", ""]
    out += [f"{a:.12g} {b:.12g} {c}lo {c}hi" for a, b, c in zip(lo, hi, "xyz")]
    out += ["", "Atoms # bpm/sphere", ""]
    out += [f"{i + 1} {g} {t} {2 * s[3]:.15g} {m.density_kg_m3:.9g} {s[0]:.15g} {s[1]:.15g} "
            f"{s[2]:.15g}" for i, (s, t, g) in enumerate(zip(sph, atype, mol))]
    out += ["", "Bonds", ""]
    out += [f"{k + 1} {t} {i + 1} {j + 1}" for k, ((i, j), t) in enumerate(zip(pairs, btype))]
    path.write_text("\n".join(out) + "\n")


def _write_coeffs(path: Path, type_table: np.ndarray) -> None:
    """``bond_coeff`` of each bond type (bond damping zero: fix damping/cundall damps the
    particles, as YADE's local damping does); the deck includes this file."""
    out = ["# bpm/rotational coefficients of each bond type (SI), written by lammps_inputs/bpm.py",
           "# bond_coeff type Kr Ks Kt Kb Fcr Fcs Tct Tcb gnorm gslide groll gtwist"]
    out += [f"bond_coeff {k + 1} " + " ".join(f"{v:.9g}" for v in row) + " 0 0 0 0"
            for k, row in enumerate(type_table)]
    path.write_text("\n".join(out) + "\n")


def _tension_deck(cfg, facts, bot, top, gauge, dt, rate, v_end, every, steps, n_ramp,
                  bond_every, r0_max, kn_contact) -> str:
    m = cfg.material
    W = cfg.width_m
    skin = 0.2 * m.radius_m
    mu = math.tan(math.radians(m.friction_deg))
    acc = v_end / (n_ramp * dt) if n_ramp > 0 else 0.0
    vel_now = "" if n_ramp > 0 else (f"velocity top set NULL NULL {v_end:.9g} units box\n"
                                     f"velocity bot set NULL NULL {-v_end:.9g} units box\n")
    return f"""# Uniaxial tension of a bonded specimen (SPEC §1 b) on LAMMPS bpm/rotational.
# Written by lammps_inputs/bpm.py from a TensionConfig (do not edit; regenerate instead).
# {facts['particles']} spheres, {facts['bonds']} bonds in {facts['bond_types']} bond types,
# specimen {W:.6g} x {W:.6g} x {cfg.height_m:.6g} m, strain rate {rate:.6g} 1/s, dt {dt:.6g} s.
# Run on its own in this folder:  lmp -in {DECK}   or   mpiexec -n 2 lmp -in {DECK}
# Output: the log (thermo: stress, platen positions, intact bonds), {GAUGE_DUMP} (gauge
# particles, for the strain), {BONDS_DUMP} (bond states), {BROKEN_DUMP} (broken bonds).

# ---- units, particles with orientation, bonds that can break (newton off for bonds)
units           si
dimension       3
boundary        m m m
atom_style      bpm/sphere
newton          on off
comm_modify     vel yes cutoff {1.05 * r0_max + 2 * skin:.9g}
neighbor        {skin:.9g} bin
neigh_modify    every 1 delay 0 check yes

# ---- the specimen (atom type 1 body, 2 bottom end layer, 3 top end layer; molecule 2 =
#      gauge) and its bonds; bonded material: bpm/rotational, the coefficients of each bond
#      type in {COEFFS}; broken bonds go to fix 'brk' (atom ids and the step of the break)
special_bonds   lj 0 1 1 coul 1 1 1
read_data       {DATA}
bond_style      bpm/rotational smooth no store/local brk {bond_every} id1 id2 time
include         {COEFFS}

# ---- contacts of unbonded (and broken) pairs: linear spring, Coulomb friction
#      (kn = E R, kt = ks/kn kn, mu = tan {m.friction_deg:g} deg); bonded pairs excluded
pair_style      granular
pair_coeff      * * hooke {kn_contact:.9g} 0.0 tangential linear_history {m.stiffness_ratio * kn_contact:.9g} 0.0 {mu:.9g} damping mass_velocity

# ---- groups: end layers (platens), gauge (middle half, for the strain)
group           bot type 2
group           top type 3
group           gauge molecule 2

# ---- integration, damping and loading. Order matters: store/force keeps the contact and
#      bond forces before damping; damping/cundall is YADE's local damping; setforce then
#      drives the platens along z (mass x ramp acceleration, then zero: constant speed)
timestep        {dt:.9g}
fix             integ all nve/bpm/sphere
fix             fcon all store/force
fix             damp all damping/cundall {m.damping:.9g} {m.damping:.9g}
variable        ramp equal step<{n_ramp}
variable        aztop atom mass*{acc:.9g}*v_ramp
variable        azbot atom -mass*{acc:.9g}*v_ramp
fix             drivetop top setforce NULL NULL v_aztop
fix             drivebot bot setforce NULL NULL v_azbot
{vel_now}
# ---- measurements: platen reactions (bond and contact forces on the end layers), axial
#      stress sigma = (F_bot - F_top) / (2 W^2), > 0 in tension; intact bonds
compute         ftop top reduce sum f_fcon[3]
compute         fbot bot reduce sum f_fcon[3]
compute         nb all nbond/atom
compute         nbsum all reduce sum c_nb
variable        sig equal (c_fbot-c_ftop)/(2*{W * W:.12g})
variable        ztop equal xcm(top,z)
variable        zbot equal xcm(bot,z)
variable        intact equal c_nbsum/2
variable        broken equal {facts['bonds']}-v_intact

# ---- stop: stress below {cfg.stop_drop:g} x its peak after bonds broke, or {steps} steps
fix             hist all vector {every} v_sig
variable        peak equal max(f_hist)
variable        done equal (v_peak>0)*(v_broken>0)*(v_sig<{cfg.stop_drop:.9g}*v_peak)
fix             stop all halt {bond_every} v_done > 0.5 error continue message yes

# ---- output into this folder
thermo_style    custom step time v_sig c_ftop c_fbot v_ztop v_zbot v_intact ke
thermo_modify   norm no format float %.15g lost error
thermo          {every}
dump            gauge gauge custom/gz {every} {GAUGE_DUMP} id x y z
dump_modify     gauge sort id format float %.15g
{record_commands(bond_every)}

run             {steps}
"""


def record_commands(every: int, fix_id: str = "brk") -> str:
    """Deck lines that write the bond records of the tension/shear split every ``every``
    steps: the state of each intact bond (atom ids, type, length, reference length r0 and
    the total bond force on the first atom, ``compute bond/local`` b1 and b5-b7 of
    bpm/rotational) and the broken bonds handed over by the bond style's ``store/local`` fix
    ``fix_id`` (its interval must be ``every``). LAMMPS's own ``force`` column of bond/local
    is r times the bpm force (its ``single()`` returns the force, bond/local expects F/r),
    so the normal force is taken as Kr (r - r0) instead."""
    return f"""compute         bl all bond/local dist b1 b5 b6 b7
compute         bp all property/local batom1 batom2 btype
dump            bonds all local/gz {every} {BONDS_DUMP} c_bp[1] c_bp[2] c_bp[3] c_bl[1] c_bl[2] c_bl[3] c_bl[4] c_bl[5]
dump_modify     bonds format float %.10g
dump            broken all local {every} {BROKEN_DUMP} f_{fix_id}[1] f_{fix_id}[2] f_{fix_id}[3]"""


def run_tension(cfg: UniaxialConfig, folder: str | Path, *, ranks: int = 1,
                timeout_s: float = 600.0, **write_kw) -> dict[str, object]:
    """Write the tension deck of ``cfg`` into ``folder`` (:func:`write_tension`), run it with
    :func:`lammps_inputs.runner.run_deck` on ``ranks`` MPI ranks (log :data:`LOG` in the
    folder) and read it back (:func:`read_tension`), with the run's wall time."""
    from lammps_inputs.runner import run_deck

    folder = Path(folder)
    write_tension(cfg, folder, **write_kw)
    run = run_deck(folder / DECK, ranks=ranks, log=folder / LOG, timeout_s=timeout_s)
    return {**read_tension(folder), "wall_s": run.wall_s, "ranks": ranks}


# ----------------------------------------------------------------------------- parsers
def read_thermo(log: str | Path) -> dict[str, np.ndarray]:
    """The thermo columns of a LAMMPS log as arrays, the tables of successive runs joined
    (a step printed twice, at the end of one run and the start of the next, kept once)."""
    from lammps_inputs.runner import thermo_tables

    tables = thermo_tables(Path(log).read_text(errors="replace"))
    if not tables:
        return {}
    cols = {k: [] for k in tables[0]}
    last = -math.inf
    for t in tables:
        for i, step in enumerate(t.get("Step", [])):
            if step <= last:
                continue
            last = step
            for k in cols:
                cols[k].append(t[k][i])
    return {k: np.asarray(v, float) for k, v in cols.items()}


def _text(path: Path) -> str:
    """A dump file's text (``.gz``: LAMMPS's ``*/gz`` dump styles)."""
    if path.suffix == ".gz":
        import gzip

        with gzip.open(path, "rt") as fh:
            return fh.read()
    return path.read_text()


def _local_dump(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """A ``dump local`` file as (step of each row, rows as a 2D array)."""
    steps, rows = [], []
    if not path.is_file():
        return np.empty(0), np.empty((0, 0))
    lines = _text(path).splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            j = i + 4
            while not lines[j].startswith("ITEM: ENTRIES"):
                j += 1
            for line in lines[j + 1: j + 1 + n]:
                steps.append(step)
                rows.append([float(v) for v in line.split()])
            i = j + 1 + n
        else:
            i += 1
    return np.asarray(steps, int), np.asarray(rows, float)


def broken_bonds(folder: str | Path) -> dict[str, object]:
    """Broken bonds of a run split into tensile and shear by the rule of the module docstring.

    Returns counts (``tensile``, ``shear``, ``unrecorded``: broken before the first bond
    record) and the per-bond arrays (``pairs``, ``step``, ``normal_term`` Fr/Fcr,
    ``shear_term`` |Fs|/Fcs at the last record)."""
    folder = Path(folder)
    meta = json.loads((folder / META).read_text())
    kr, fcr, fcs = np.asarray(meta["type_Kr_Fcr_Fcs"], float).T
    bsteps, brk = _local_dump(folder / BROKEN_DUMP)
    if brk.size == 0:
        return {"tensile": 0, "shear": 0, "unrecorded": 0, "pairs": np.empty((0, 2), int),
                "step": np.empty(0, int), "normal_term": np.empty(0), "shear_term": np.empty(0)}
    ids = np.sort(brk[:, :2].astype(np.int64), axis=1)
    key = ids[:, 0] * 10**9 + ids[:, 1]
    key, first = np.unique(key, return_index=True)  # a straddling bond is recorded by 2 ranks
    ids, when = ids[first], brk[first, 2].astype(np.int64)
    rsteps, rec = _local_dump(folder / BONDS_DUMP)
    normal = np.full(len(key), np.nan)
    shear = np.full(len(key), np.nan)
    if rec.size:
        rid = np.sort(rec[:, :2].astype(np.int64), axis=1)
        rkey = rid[:, 0] * 10**9 + rid[:, 1]
        order = np.lexsort((rsteps, rkey))
        rkey, rs, rec = rkey[order], rsteps[order], rec[order]
        t = rec[:, 2].astype(int) - 1
        fn = kr[t] * (rec[:, 3] - rec[:, 4])          # Fr = Kr (r - r0), > 0 in tension
        ftot2 = np.sum(rec[:, 5:8] ** 2, axis=1)      # |F|^2 = Fr^2 + |Fs|^2 (Fs normal to r)
        term_n = fn / fcr[t]
        term_s = np.sqrt(np.maximum(ftot2 - fn**2, 0.0)) / fcs[t]
        for k, (kk, w) in enumerate(zip(key, when)):
            lo, hi = np.searchsorted(rkey, kk, "left"), np.searchsorted(rkey, kk, "right")
            if hi == lo:
                continue
            before = lo + np.searchsorted(rs[lo:hi], w, "left") - 1  # last record at step < w
            if before >= lo:
                normal[k], shear[k] = term_n[before], term_s[before]
    recorded = np.isfinite(normal)
    tensile = int(np.sum(recorded & (normal >= shear)))
    return {"tensile": tensile, "shear": int(np.sum(recorded)) - tensile,
            "unrecorded": int(np.sum(~recorded)), "pairs": ids, "step": when,
            "normal_term": normal, "shear_term": shear}


def read_tension(folder: str | Path) -> dict[str, object]:
    """Read a finished tension run back: history (thermo and gauge strain), E and nu from the
    linear part (:func:`yade_scripts.uniaxial_driver.elastic_constants`, the YADE rule),
    the tensile strength (peak stress) and the broken bonds (tensile, shear)."""
    folder = Path(folder)
    meta = json.loads((folder / META).read_text())
    facts = meta["facts"]
    # the runner's log, or LAMMPS's default one of a deck run by hand in the folder
    log = folder / LOG if (folder / LOG).is_file() else folder / "log.lammps"
    th = read_thermo(log)
    gauge = _gauge_strains(folder / GAUGE_DUMP)
    steps = th["Step"].astype(int)
    gsteps = np.array(sorted(gauge))
    keep = np.isin(steps, gsteps)
    eps = np.array([gauge[s] for s in steps[keep]])
    zt, zb = th["v_ztop"][keep], th["v_zbot"][keep]
    L0 = th["v_ztop"][0] - th["v_zbot"][0]
    stress = th["v_sig"][keep]
    broken = facts["bonds"] - th["v_intact"][keep]
    hist = {"step": steps[keep], "t_s": th["Time"][keep], "strain_platen": (zt - zb - L0) / L0,
            "strain_axial": eps[:, 2, 2], "strain_lateral": 0.5 * (eps[:, 0, 0] + eps[:, 1, 1]),
            "stress_Pa": stress, "broken": broken, "f_top_N": th["c_ftop"][keep],
            "f_bot_N": th["c_fbot"][keep]}
    E, nu = elastic_constants(stress, hist["strain_axial"], hist["strain_lateral"],
                              facts["fit_lo"], facts["fit_hi"], broken, facts["bonds"],
                              facts["damage_limit"])
    ipk = int(np.argmax(stress))
    bb = broken_bonds(folder)
    return {"history": hist, "peak_stress_Pa": float(stress[ipk]),
            "peak_strain_platen": float(hist["strain_platen"][ipk]), "young_Pa": E,
            "poisson": nu, "bonds_initial": facts["bonds"],
            "bonds_intact": int(th["v_intact"][-1]), "broken_tensile": bb["tensile"],
            "broken_shear": bb["shear"], "broken_unrecorded": bb["unrecorded"],
            "broken_recorded": int(len(bb["pairs"])), "steps": int(steps[-1]), **{
                k: facts[k] for k in ("particles", "bonds_per_particle", "dt_s",
                                      "strain_rate_1_per_s")}}


def _gauge_strains(path: Path) -> dict[int, np.ndarray]:
    """Affine strain of the gauge particles (least squares, as YADE's uniaxial driver) at each
    step of the gauge dump, against the first frame."""
    frames: dict[int, np.ndarray] = {}
    lines = _text(path).splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step, n = int(lines[i + 1]), int(lines[i + 3])
            j = i + 4
            while not lines[j].startswith("ITEM: ATOMS"):
                j += 1
            a = np.array([[float(v) for v in ln.split()] for ln in lines[j + 1: j + 1 + n]])
            frames[step] = a[np.argsort(a[:, 0]), 1:4]
            i = j + 1 + n
        else:
            i += 1
    if not frames:
        return {}
    x0 = frames[min(frames)]
    return {s: affine_strain(x0, x) for s, x in frames.items()}
