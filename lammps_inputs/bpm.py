"""The bonded material of SPEC §1 on LAMMPS: ``bond_style bpm/rotational`` (issue #26, items 2, 3).

LAMMPS decks and data files for the virtual tests of the calibration are written into a run
folder from the same configuration objects as the YADE scenes, never by hand:

* uniaxial tension and compression (SPEC §1 b, a) from a
  :class:`yade_scripts.uniaxial_tension.TensionConfig` / ``CompressionConfig``
  (:func:`write_uniaxial`, :func:`run_uniaxial`, :func:`read_uniaxial`; decks
  ``tension.in`` / ``compression.in``): end layers as platens, the loading, stop rule and
  E, nu fit of ``yade_scripts/uniaxial_driver.py``;
* the notched three-point bend (SPEC §1 c) from a
  :class:`yade_scripts.three_point_bend.BendConfig` (:func:`write_bend`, :func:`run_bend`,
  :func:`read_bend`; deck ``bend.in``): the same notch, supports, loader, running-mean load,
  stop rule and SENB K as ``yade_scripts/three_point_bend.py``;

each with its :class:`yade_scripts.bonded_material.MaterialConfig` (e.g. ``load_params("tbc")``).
A deck runs on its own (``lmp -in compression.in`` or ``mpiexec -n 2 lmp -in ...`` in that
folder) or through :func:`lammps_inputs.runner.run_deck`. Nothing here imports YADE or
``lammps``. Packings: :func:`shared_spheres` gives YADE's own specimen packing, the file
``results/packings/<hash>.npy`` that ``yade_scripts.bonded_material.dense_packing`` wrote
(read through that function in a child process with one YADE thread, and generated there if
missing), so that both engines load the same spheres; :func:`specimen_spheres` gives a
:mod:`geometry` packing (FIRE packer, one column of :func:`geometry.columnar_layer`) or the
``cubic_lattice`` (NumPy). Time step and bonds come from NumPy/SciPy.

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

import hashlib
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
COMP_DECK, COMP_LOG = "compression.in", "compression.log"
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


#: the packings YADE's specimens are cut from are written once, by YADE's own code
#: (:func:`yade_scripts.bonded_material.dense_packing`: ``randomDensePack`` with an explicit
#: seed, cached as ``results/packings/<hash>.npy``, the hash of box, radius, spread, seed and
#: YADE's thread count); this script reads them through that same function in a child
#: process of the project's interpreter with one YADE thread, the count the calibration's
#: workers use (two workers on two cores), so that a missing file is generated, and cached
#: for both engines, exactly as a YADE run would. LAMMPS never imports YADE: the child only
#: hands the arrays over (a temporary .npz).
_PACKING_CHILD = """
import json, sys
import numpy as np
from yade import O
from yade_scripts.bonded_material import dense_packing
assert int(O.numThreads) == 1, O.numThreads
req = json.loads(sys.argv[1])
np.savez(sys.argv[2], *[dense_packing(tuple(r[0]), r[1], r[2], int(r[3])) for r in req])
"""
_PACKINGS: dict[tuple, np.ndarray] = {}


def yade_packings(requests: list[tuple[tuple[float, float, float], float, float, int]]
                  ) -> list[np.ndarray]:
    """The cached YADE packings (rows x, y, z, r) of ``requests`` = [(box_m, radius_m,
    radius_spread, seed)], exactly the spheres a YADE specimen of that box is made of
    (``dense_packing`` of the same arguments, one thread); generated and cached by YADE's
    code where missing (one child process for all missing ones)."""
    import os
    import subprocess
    import sys
    import tempfile

    keys = [(tuple(float(v) for v in box), float(r), float(sp), int(seed))
            for box, r, sp, seed in requests]
    todo = sorted({k for k in keys if k not in _PACKINGS})
    if todo:
        root = Path(__file__).resolve().parents[1]
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        env["PYTHONPATH"] = os.pathsep.join([str(root)] + [p for p in env.get(
            "PYTHONPATH", "").split(os.pathsep) if p])
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "packings.npz"
            proc = subprocess.run([sys.executable, "-c", _PACKING_CHILD, json.dumps(todo),
                                   str(out)], cwd=root, env=env, capture_output=True, text=True)
            if proc.returncode != 0:
                raise RuntimeError("the YADE packing child failed: "
                                   + (proc.stderr.strip() or proc.stdout.strip())[-800:])
            with np.load(out) as z:
                for i, k in enumerate(todo):
                    _PACKINGS[k] = z[f"arr_{i}"]
    return [_PACKINGS[k].copy() for k in keys]


def packing_box(cfg) -> tuple[float, float, float]:
    """The box YADE packs the specimen of ``cfg`` in: W x W x H for a uniaxial test
    (``build_uniaxial``), L x B x W for the notched beam (``three_point_bend.build``)."""
    if isinstance(cfg, UniaxialConfig):
        return (cfg.width_m, cfg.width_m, cfg.height_m)
    return (cfg.length_m, cfg.thickness_m, cfg.height_m)


def shared_spheres(cfg) -> np.ndarray:
    """The spheres of the YADE specimen of ``cfg`` (a uniaxial or bend configuration): the
    cached YADE packing of its box and seed (:func:`yade_packings`), or the simple cubic
    lattice of ``packing = "cubic"`` (uniaxial verification)."""
    if getattr(cfg, "packing", "random") == "cubic":
        return specimen_spheres(cfg)
    m = cfg.material
    return yade_packings([(packing_box(cfg), m.radius_m, m.radius_spread, cfg.packing_seed)])[0]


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


def bonded_pairs_across_y(spheres: np.ndarray, bonding_range: float,
                          period_y_m: float) -> np.ndarray:
    """Pairs (i < j) bonded across a period ``period_y_m`` in y: d < f (R1 + R2) from one
    sphere to the other's image one period away (YADE's periodic bonding rule).  A pair bonded
    directly cannot also be bonded across while the bonding reach is below half the period,
    which is checked."""
    x, r = spheres[:, :3], spheres[:, 3]
    reach = bonding_range * 2.0 * float(r.max())
    if reach >= 0.5 * period_y_m:
        raise ValueError(f"bonding reach {reach:.3g} m is not below half the period "
                         f"{period_y_m:.3g} m: a pair could bond directly and across")
    shifted = cKDTree(x + np.array([0.0, period_y_m, 0.0]))
    found = cKDTree(x).query_ball_tree(shifted, reach)
    p = np.array([(i, j) for i, js in enumerate(found) for j in js], dtype=int).reshape(-1, 2)
    if p.size == 0:
        return np.empty((0, 2), dtype=int)
    d = np.linalg.norm(x[p[:, 0]] - x[p[:, 1]] - np.array([0.0, period_y_m, 0.0]), axis=1)
    p = np.sort(p[d < bonding_range * (r[p[:, 0]] + r[p[:, 1]])], axis=1)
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
def write_tension(cfg: UniaxialConfig, folder: str | Path, **kw) -> dict:
    """:func:`write_uniaxial` for a test whose ``mode`` must be tension (deck :data:`DECK`)."""
    if cfg.mode != "tension":
        raise ConfigError(f"{type(cfg).__name__}.mode = {cfg.mode!r}: write_tension writes "
                          "tension; use write_uniaxial for compression")
    return write_uniaxial(cfg, folder, **kw)


def deck_names(mode: str) -> tuple[str, str]:
    """(deck, log) file names of a uniaxial test in ``mode``."""
    return (DECK, LOG) if mode == "tension" else (COMP_DECK, COMP_LOG)


def write_uniaxial(cfg: UniaxialConfig, folder: str | Path, *, spheres: np.ndarray | None = None,
                   run_steps: int | None = None, bond_record_every: int = 0) -> dict:
    """Write the uniaxial test of ``cfg`` (tension, SPEC §1 b, or compression, SPEC §1 a,
    from ``cfg.mode``) into ``folder``: data file, deck (:func:`deck_names`) and ``bpm.json``
    (what :func:`read_uniaxial` needs).

    Loading as YADE's ``uniaxial_driver``: the particles of the end layers (``platen_layer``
    mean diameters) are the platens, driven along z at +-v (apart in tension, together in
    compression; ramped up linearly over ``ramp_fraction`` of ``steps_to_peak``), free
    laterally and in rotation (frictionless platens); the run stops when the stress in the
    loading direction falls below ``stop_drop`` of its peak after the peak with bonds
    broken, or at ``max_strain``.
    ``spheres``: the packing (rows x, y, z, r; default :func:`specimen_spheres`);
    ``run_steps``: stop after this many steps instead (a short elastic run);
    ``bond_record_every``: steps between bond records (default 4 x the record interval).
    Returns the specimen facts (particles, bonds, dt, rate, steps)."""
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
    facts = {"particles": int(len(sph)), "bonds": int(len(pairs)),
             "bond_types": int(len(type_table)), "bonds_per_particle": 2.0 * len(pairs) / len(sph),
             "dt_s": dt, "strain_rate_1_per_s": rate, "v_end_m_per_s": v_end,
             "record_every": every, "bond_record_every": bond_every, "steps": steps,
             "ramp_steps": n_ramp, "width_m": W, "height_m": H,
             "platen_bottom": int(bot.sum()), "platen_top": int(top.sum()),
             "gauge": int(gauge.sum()), "fit_lo": cfg.fit_lo, "fit_hi": cfg.fit_hi,
             "damage_limit": cfg.damage_limit, "stop_drop": cfg.stop_drop, "mode": cfg.mode,
             "sign": 1.0 if cfg.mode == "tension" else -1.0,
             "packing_sha256": hashlib.sha256(np.ascontiguousarray(sph).tobytes()).hexdigest()}
    _write_data(folder / DATA, sph, pairs, btype, len(type_table), m,
                1 + bot + 2 * top, 1 + gauge)
    _write_coeffs(folder / COEFFS, type_table)
    (folder / deck_names(cfg.mode)[0]).write_text(
        _uniaxial_deck(cfg, facts, dt, rate, v_end, every, steps, n_ramp, bond_every, r0_max))
    (folder / META).write_text(json.dumps({"facts": facts,
                                           "type_Kr_Fcr_Fcs": type_table[:, [0, 4, 5]].tolist()},
                                          indent=1) + "\n")
    return facts


def _write_data(path: Path, sph, pairs, btype, n_types: int, m: MaterialConfig, atype, mol,
                n_atom_types: int = 3, box: tuple | None = None) -> None:
    """LAMMPS data file: atoms (bpm/sphere: id molecule type diameter density x y z) and
    bonds (id type atom1 atom2); the coefficients of each type are in :data:`COEFFS`.
    ``box``: (lo, hi) corners of the box (default: the spheres' bounds plus a radius)."""
    if box is None:
        lo = sph[:, :3].min(0) - sph[:, 3].max()
        hi = sph[:, :3].max(0) + sph[:, 3].max()
    else:
        lo, hi = box
    out = [f"LAMMPS data file: bonded specimen, {len(sph)} spheres, {len(pairs)} bpm/rotational "
           "bonds (written by lammps_inputs/bpm.py, do not edit)", "",
           f"{len(sph)} atoms", f"{len(pairs)} bonds", f"{n_atom_types} atom types",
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


def _model_lines(m: MaterialConfig, r0_max: float, bond_every: int, what: str,
                 boundary: str = "m m m") -> str:
    """The deck lines every bonded test shares: units, atom style, neighbours, the data file,
    bpm/rotational with its coefficients file and the granular contacts of unbonded pairs.
    ``boundary``: LAMMPS's boundary styles of x, y, z (shrink-wrapped by default)."""
    skin = 0.2 * m.radius_m
    mu = math.tan(math.radians(m.friction_deg))
    kn = m.young_Pa * m.radius_m
    return f"""# ---- units, particles with orientation, bonds that can break (newton off for bonds)
units           si
dimension       3
boundary        {boundary}
atom_style      bpm/sphere
newton          on off
comm_modify     vel yes cutoff {1.05 * r0_max + 2 * skin:.9g}
neighbor        {skin:.9g} bin
neigh_modify    every 1 delay 0 check yes

# ---- the {what} and its bonds; bonded material: bpm/rotational, the coefficients of each bond
#      type in {COEFFS}; broken bonds go to fix 'brk' (atom ids and the step of the break)
special_bonds   lj 0 1 1 coul 1 1 1
read_data       {DATA}
bond_style      bpm/rotational smooth no store/local brk {bond_every} id1 id2 time
include         {COEFFS}

# ---- contacts of unbonded (and broken) pairs: linear spring, Coulomb friction
#      (kn = E R, kt = ks/kn kn, mu = tan {m.friction_deg:g} deg); bonded pairs excluded
pair_style      granular
pair_coeff      * * hooke {kn:.9g} 0.0 tangential linear_history {m.stiffness_ratio * kn:.9g} 0.0 {mu:.9g} damping mass_velocity

"""


def _uniaxial_deck(cfg, facts, dt, rate, v_end, every, steps, n_ramp, bond_every, r0_max
                   ) -> str:
    m = cfg.material
    W = cfg.width_m
    sign = facts["sign"]  # +1 tension (platens apart), -1 compression (platens together)
    acc = sign * v_end / (n_ramp * dt) if n_ramp > 0 else 0.0
    vel_now = "" if n_ramp > 0 else (f"velocity top set NULL NULL {sign * v_end:.9g} units box\n"
                                     f"velocity bot set NULL NULL {-sign * v_end:.9g} units box\n")
    deck = deck_names(cfg.mode)[0]
    title, spec, apart = (("tension", "b", "apart") if sign > 0
                          else ("compression", "a", "together"))
    return f"""# Uniaxial {title} of a bonded specimen (SPEC §1 {spec}) on LAMMPS bpm/rotational.
# Written by lammps_inputs/bpm.py from a {type(cfg).__name__} (do not edit; regenerate instead).
# {facts['particles']} spheres, {facts['bonds']} bonds in {facts['bond_types']} bond types,
# specimen {W:.6g} x {W:.6g} x {cfg.height_m:.6g} m, strain rate {rate:.6g} 1/s, dt {dt:.6g} s.
# Run on its own in this folder:  lmp -in {deck}   or   mpiexec -n 2 lmp -in {deck}
# Output: the log (thermo: stress, platen positions, intact bonds), {GAUGE_DUMP} (gauge
# particles, for the strain), {BONDS_DUMP} (bond states), {BROKEN_DUMP} (broken bonds).

{_model_lines(m, r0_max, bond_every, 'specimen (atom type 1 body, 2 bottom end layer, 3 top end layer; molecule 2 = gauge)')}# ---- groups: end layers (platens), gauge (middle half, for the strain)
group           bot type 2
group           top type 3
group           gauge molecule 2

# ---- integration, damping and loading. Order matters: store/force keeps the contact and
#      bond forces before damping; damping/cundall is YADE's local damping; setforce then
#      drives the platens {apart} along z (mass x ramp acceleration, then zero: constant
#      speed)
timestep        {dt:.9g}
fix             integ all nve/bpm/sphere
fix             fcon all store/force
fix             damp all damping/cundall {m.damping:.9g} {m.damping:.9g}
variable        ramp equal step<{n_ramp}
variable        aztop atom mass*({acc:.9g})*v_ramp
variable        azbot atom -mass*({acc:.9g})*v_ramp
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
variable        sload equal {sign:g}*v_sig

# ---- stop: stress in the loading direction (sload = {sign:g} sigma) below {cfg.stop_drop:g} x its
#      peak after bonds broke, or {steps} steps
fix             hist all vector {every} v_sload
variable        peak equal max(f_hist)
variable        done equal (v_peak>0)*(v_broken>0)*(v_sload<{cfg.stop_drop:.9g}*v_peak)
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


def run_uniaxial(cfg: UniaxialConfig, folder: str | Path, *, ranks: int = 1,
                 timeout_s: float = 600.0, **write_kw) -> dict[str, object]:
    """Write the uniaxial deck of ``cfg`` (tension or compression) into ``folder``
    (:func:`write_uniaxial`), run it with :func:`lammps_inputs.runner.run_deck` on ``ranks``
    MPI ranks (log :func:`deck_names` in the folder) and read it back
    (:func:`read_uniaxial`), with the run's wall time."""
    from lammps_inputs.runner import run_deck

    folder = Path(folder)
    write_uniaxial(cfg, folder, **write_kw)
    deck, log = deck_names(cfg.mode)
    run = run_deck(folder / deck, ranks=ranks, log=folder / log, timeout_s=timeout_s)
    return {**read_uniaxial(folder), "wall_s": run.wall_s, "ranks": ranks}


def run_tension(cfg: UniaxialConfig, folder: str | Path, **kw) -> dict[str, object]:
    """:func:`run_uniaxial` of a tension test (``cfg.mode`` must be tension)."""
    if cfg.mode != "tension":
        raise ConfigError(f"{type(cfg).__name__}.mode = {cfg.mode!r}: run_tension runs "
                          "tension; use run_uniaxial for compression")
    return run_uniaxial(cfg, folder, **kw)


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


def read_uniaxial(folder: str | Path) -> dict[str, object]:
    """Read a finished uniaxial run (tension or compression) back: history (thermo and
    gauge strain; stress and strains > 0 in tension, as YADE's history), E and nu from the
    linear part of the loading branch (:func:`yade_scripts.uniaxial_driver.elastic_constants`
    on sign x stress and strains, the YADE rule), the strength (peak stress in the loading
    direction: T or UCS) and the broken bonds (tensile, shear)."""
    folder = Path(folder)
    meta = json.loads((folder / META).read_text())
    facts = meta["facts"]
    sign = float(facts.get("sign", 1.0))
    # the runner's log, or LAMMPS's default one of a deck run by hand in the folder
    log_name = deck_names(facts.get("mode", "tension"))[1]
    log = folder / log_name if (folder / log_name).is_file() else folder / "log.lammps"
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
    E, nu = elastic_constants(sign * stress, sign * hist["strain_axial"],
                              sign * hist["strain_lateral"], facts["fit_lo"], facts["fit_hi"],
                              broken, facts["bonds"], facts["damage_limit"])
    ipk = int(np.argmax(sign * stress))
    bb = broken_bonds(folder)
    return {"history": hist, "peak_stress_Pa": float(sign * stress[ipk]),
            "peak_strain_platen": float(sign * hist["strain_platen"][ipk]), "young_Pa": E,
            "poisson": nu, "bonds_initial": facts["bonds"], "n_particles": facts["particles"],
            "mode": facts.get("mode", "tension"),
            "bonds_intact": int(th["v_intact"][-1]), "broken_tensile": bb["tensile"],
            "broken_shear": bb["shear"], "broken_unrecorded": bb["unrecorded"],
            "broken_recorded": int(len(bb["pairs"])), "steps": int(steps[-1]), **{
                k: facts[k] for k in ("particles", "bonds_per_particle", "dt_s",
                                      "strain_rate_1_per_s")}}


#: the tension reader of item 2 (a tension folder is a uniaxial folder)
read_tension = read_uniaxial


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


# ----------------------------------------------------------------------------- notched bend
BEND_DECK, BEND_LOG = "bend.in", "bend.log"


def notch_cut(sph: np.ndarray, pairs: np.ndarray, x_mid: float, z_top: float) -> np.ndarray:
    """Bonds of the notch (YADE's ``three_point_bend.build``): those whose centres lie on
    both sides of x = ``x_mid`` with their midpoint below z = ``z_top``; a boolean mask."""
    x1, x2 = sph[pairs[:, 0], 0], sph[pairs[:, 1], 0]
    zm = 0.5 * (sph[pairs[:, 0], 2] + sph[pairs[:, 1], 2])
    return ((x1 - x_mid) * (x2 - x_mid) < 0) & (zm < z_top)


def _nearest(x: np.ndarray, layer: np.ndarray, x_line: float, d: float) -> np.ndarray:
    """YADE's support/loader rule: the particles of ``layer`` within half a diameter of the
    line, or within a quarter diameter of the nearest one (a mask)."""
    cand = np.flatnonzero(layer)
    out = np.zeros(len(x), bool)
    if len(cand) == 0:
        return out
    dist = np.abs(x[cand] - x_line)
    out[cand[dist <= max(0.5 * d, dist.min() + 0.25 * d)]] = True
    return out


def write_bend(cfg, folder: str | Path, *, spheres: np.ndarray | None = None,
               max_steps: int | None = None, bond_record_every: int = 0) -> dict:
    """Write the notched three-point bend (SENB, SPEC §1 c) of a
    :class:`yade_scripts.three_point_bend.BendConfig` into ``folder`` (deck :data:`BEND_DECK`,
    data, coefficients, ``bpm.json``), as YADE's ``three_point_bend``: beam L x B x W, notch
    a = ``notch_ratio`` W by the bonds left out across mid-span below a (:func:`notch_cut`),
    supports = the bottom-layer particles nearest x = L/2 -+ S/2 (z fixed, the left one also
    x), loader = the top-layer particles nearest mid-span (z velocity -v ramped over
    ``ramp_fraction``, x and y free), rotations free, Cundall damping ``cfg.damping``; load
    P = (sum Fz loader - sum Fz supports)/2 as a running mean over ``smooth`` records; the run
    stops on YADE's rule (P < stop_drop P_max beyond 1.5 x the peak deflection, or, unless
    ``whole_tail``, P < 0.8 P_max beyond 2.5 x it; or at ``max_deflection_ratio`` W), checked
    every record by a loop of one-record runs. ``spheres``: the packing (default
    :func:`shared_spheres`); ``max_steps``: a shorter run."""
    m = cfg.material
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sph = shared_spheres(cfg) if spheres is None else np.asarray(spheres, float)
    pairs = bonded_pairs(sph, m.bonding_range)
    L, B, W = cfg.length_m, cfg.thickness_m, cfg.height_m
    x, z, r = sph[:, 0], sph[:, 2], sph[:, 3]
    zmin, zmax = (z - r).min(), (z + r).max()
    xm = 0.5 * L
    cut = notch_cut(sph, pairs, xm, zmin + cfg.notch_m)
    pairs = pairs[~cut]
    co = bond_coefficients(m, sph[pairs[:, 0], 3], sph[pairs[:, 1], 3])
    btype, type_table = _bond_types(co.table())
    dt = m.dt_safety * stable_time_step(sph, pairs, co, m.density_kg_m3)
    d = 2.0 * m.radius_m
    bottom, top = (z - r) < zmin + d, (z + r) > zmax - d
    sup_l = _nearest(x, bottom, xm - 0.5 * cfg.span_m, d)
    sup_r = _nearest(x, bottom, xm + 0.5 * cfg.span_m, d)
    loader = _nearest(x, top, xm, d)
    if not (sup_l.any() and sup_r.any() and loader.any()):
        raise ConfigError("beam too small: no particles found for a support or the loader")
    atype = np.ones(len(sph), int)
    atype[sup_l], atype[sup_r], atype[loader] = 2, 3, 4
    guess = cfg.peak_deflection_guess_m
    speed = cfg.speed_m_per_s or guess / (cfg.steps_to_peak * dt)
    every = cfg.record_every or max(5, int(guess / (speed * dt)) // 400)
    n_max = int(cfg.max_deflection_ratio * W / (speed * dt)) + every
    if max_steps:
        n_max = int(max_steps)
    chunks = -(-n_max // every)
    n_ramp = int(round(cfg.ramp_fraction * guess / (speed * dt)))
    bond_every = bond_record_every or 4 * every
    mass = m.density_kg_m3 * 4.0 / 3.0 * math.pi * r**3
    z0 = float(np.sum(mass[loader] * z[loader]) / np.sum(mass[loader]))
    r0_max = float(np.max(np.linalg.norm(sph[pairs[:, 0], :3] - sph[pairs[:, 1], :3], axis=1)))
    facts = {"particles": int(len(sph)), "bonds": int(len(pairs)), "notch_bonds_cut": int(cut.sum()),
             "bond_types": int(len(type_table)), "bonds_per_particle": 2.0 * len(pairs) / len(sph),
             "dt_s": dt, "speed_m_per_s": speed, "record_every": every,
             "bond_record_every": bond_every, "max_steps": chunks * every, "ramp_steps": n_ramp,
             "span_m": cfg.span_m, "thickness_m": B, "height_m": W, "notch_m": cfg.notch_m,
             "supports": int(sup_l.sum() + sup_r.sum()), "loader": int(loader.sum()),
             "smooth": cfg.smooth, "stop_drop": cfg.stop_drop, "whole_tail": cfg.whole_tail,
             "mode": "bend",
             "packing_sha256": hashlib.sha256(np.ascontiguousarray(sph).tobytes()).hexdigest()}
    _write_data(folder / DATA, sph, pairs, btype, len(type_table), m, atype,
                np.ones(len(sph), int), n_atom_types=4)
    _write_coeffs(folder / COEFFS, type_table)
    acc = speed / (n_ramp * dt) if n_ramp > 0 else 0.0
    vel_now = "" if n_ramp > 0 else f"velocity loader set NULL NULL {-speed:.9g} units box\n"
    tail = "0" if cfg.whole_tail else "1"
    deck = f"""# Notched three-point bend (SENB, SPEC §1 c) of a bonded beam on LAMMPS bpm/rotational.
# Written by lammps_inputs/bpm.py from a {type(cfg).__name__} (do not edit; regenerate instead).
# {facts['particles']} spheres, {facts['bonds']} bonds ({facts['notch_bonds_cut']} cut by the notch),
# beam {L:.6g} x {B:.6g} x {W:.6g} m, span {cfg.span_m:.6g} m, notch {cfg.notch_m:.6g} m,
# loader speed {speed:.6g} m/s, dt {dt:.6g} s.
# Run on its own in this folder:  lmp -in {BEND_DECK}   or   mpiexec -n 2 lmp -in {BEND_DECK}

{_model_lines(m, r0_max, bond_every, 'beam (atom type 1 body, 2 left support, 3 right support, 4 loader; the notch: the bonds left out of the data file)')}group           supl type 2
group           supr type 3
group           sup type 2 3
group           loader type 4

# ---- supports fixed in z (left one also in x), loader driven down (z only), Cundall
#      damping {cfg.damping:g} (the bend's quasi-static damping), forces kept before damping
timestep        {dt:.9g}
fix             integ all nve/bpm/sphere
fix             fcon all store/force
fix             damp all damping/cundall {cfg.damping:.9g} {cfg.damping:.9g}
variable        ramp equal step<{n_ramp}
variable        az atom -mass*({acc:.9g})*v_ramp
fix             fixl supl setforce 0.0 NULL 0.0
fix             fixr supr setforce NULL NULL 0.0
fix             drive loader setforce NULL NULL v_az
{vel_now}
# ---- load P = (sum Fz loader - sum Fz supports)/2, its running mean over {cfg.smooth} records,
#      loader deflection, intact bonds
compute         fload loader reduce sum f_fcon[3]
compute         fsup sup reduce sum f_fcon[3]
compute         nb all nbond/atom
compute         nbsum all reduce sum c_nb
variable        raw equal 0.5*(c_fload-c_fsup)
fix             pavg all ave/time {every} 1 {every} v_raw ave window {cfg.smooth}
variable        load equal f_pavg
variable        defl equal {z0:.15g}-xcm(loader,z)
variable        intact equal c_nbsum/2
variable        broken equal {facts['bonds']}-v_intact

thermo_style    custom step time v_raw f_pavg v_defl v_intact ke
thermo_modify   norm no format float %.15g lost error
thermo          {every}
{record_commands(bond_every)}

# ---- one record per run; YADE's stop rule checked after each
variable        pk equal 0
variable        dpk equal 0
variable        newpk equal v_load>v_pk
variable        stop equal (v_pk>0)*(v_broken>0)*((v_load<{cfg.stop_drop:.9g}*v_pk)*(v_defl>1.5*v_dpk)+{tail}*(v_load<0.8*v_pk)*(v_defl>2.5*v_dpk))
variable        n loop {chunks}
label           chunk
run             {every} pre no post no
if              "${{newpk}} > 0" then "variable pk equal $(v_load:%.15g)" "variable dpk equal $(v_defl:%.15g)"
if              "${{stop}} > 0" then "jump SELF finish"
next            n
jump            SELF chunk
label           finish
# ---- on to the next bond record, so that the broken bonds of the last interval are written
variable        nxt equal ceil(step/{bond_every})*{bond_every}
run             ${{nxt}} upto post no
"""
    (folder / BEND_DECK).write_text(deck)
    (folder / META).write_text(json.dumps({"facts": facts,
                                           "type_Kr_Fcr_Fcs": type_table[:, [0, 4, 5]].tolist()},
                                          indent=1) + "\n")
    return facts


def read_bend(folder: str | Path) -> dict[str, object]:
    """Read a finished bend run back: load-deflection history up to the record where YADE's
    rule stops (the deck checks the same rule; the records after it, up to the next bond
    record, are dropped), P_max, K_Ic = P_max S/(B W^1.5) f(a/W)
    (:func:`tbc_analysis.analytic.toughness.senb_toughness`) and the broken bonds."""
    import warnings

    from tbc_analysis.analytic.toughness import senb_toughness

    folder = Path(folder)
    facts = json.loads((folder / META).read_text())["facts"]
    log = folder / BEND_LOG if (folder / BEND_LOG).is_file() else folder / "log.lammps"
    th = _loop_thermo(log)
    every = facts["record_every"]
    steps = th["Step"].astype(int)
    keep = (steps % every == 0) & (steps > 0)
    load, defl = th["f_pavg"][keep], th["v_defl"][keep]
    broken = facts["bonds"] - th["v_intact"][keep]
    # YADE's rule, record by record (the deck ran it too; this drops the extra records)
    pk, ipk, end = 0.0, 0, len(load)
    for i, (p, dd, b) in enumerate(zip(load, defl, broken)):
        if p > pk:
            pk, ipk = p, i
        if (pk > 0 and i > ipk and b > 0
                and ((p < facts["stop_drop"] * pk and dd > 1.5 * defl[ipk])
                     or (not facts["whole_tail"] and p < 0.8 * pk and dd > 2.5 * defl[ipk]))):
            end = i + 1
            break
    sl = slice(0, end)
    hist = {"step": steps[keep][sl], "t_s": th["Time"][keep][sl], "deflection_m": defl[sl],
            "load_N": load[sl], "load_raw_N": th["v_raw"][keep][sl], "broken": broken[sl]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K = float(senb_toughness(pk, facts["span_m"], facts["thickness_m"], facts["height_m"],
                                 facts["notch_m"]))
    bb = broken_bonds(folder)
    return {"history": hist, "peak_load_N": float(pk),
            "deflection_at_peak_m": float(defl[ipk]) if len(defl) else 0.0,
            "toughness_Pa_sqrt_m": K, "n_particles": facts["particles"],
            "bonds_initial": facts["bonds"], "notch_bonds_cut": facts["notch_bonds_cut"],
            "bonds_intact": int(th["v_intact"][-1]), "broken_tensile": bb["tensile"],
            "broken_shear": bb["shear"], "broken_unrecorded": bb["unrecorded"],
            "broken_recorded": int(len(bb["pairs"])), "steps": int(steps[-1]),
            "post_peak_reached": bool(end < len(load)), "dt_s": facts["dt_s"],
            "speed_m_per_s": facts["speed_m_per_s"], "mode": "bend"}


def _loop_thermo(log: Path) -> dict[str, np.ndarray]:
    """The thermo rows of a deck that loops over short ``run ... pre no`` commands (no
    ``Per MPI rank memory`` line before their tables, so :func:`read_thermo` sees only the
    first): every row under a header line equal to the first table's, one per step."""
    lines = log.read_text(errors="replace").splitlines()
    head = next((ln.split() for ln in lines if ln.split()[:1] == ["Step"]), None)
    if head is None:
        return {}
    rows, seen, inside = [], set(), False
    for ln in lines:
        parts = ln.split()
        if parts == head:
            inside = True
            continue
        if ln.startswith("Loop time") or ln.startswith("WARNING"):
            inside = False
            continue
        if inside and len(parts) == len(head):
            try:
                vals = [float(v) for v in parts]
            except ValueError:
                inside = False
                continue
            if vals[0] not in seen:
                seen.add(vals[0])
                rows.append(vals)
    a = np.asarray(rows, float).reshape(-1, len(head))
    return {name: a[:, k] for k, name in enumerate(head)}


def run_bend(cfg, folder: str | Path, *, ranks: int = 1, timeout_s: float = 600.0,
             **write_kw) -> dict[str, object]:
    """Write (:func:`write_bend`), run (:func:`lammps_inputs.runner.run_deck`) and read back
    (:func:`read_bend`) the notched bend of ``cfg``, with the run's wall time."""
    from lammps_inputs.runner import run_deck

    folder = Path(folder)
    write_bend(cfg, folder, **write_kw)
    run = run_deck(folder / BEND_DECK, ranks=ranks, log=folder / BEND_LOG, timeout_s=timeout_s)
    return {**read_bend(folder), "wall_s": run.wall_s, "ranks": ranks}
