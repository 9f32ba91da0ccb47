"""Bonded-particle material on YADE 2023.02a: material, packing, bonds, crack counts.

YADE 2023.02a has no Potyondy-Cundall (2004) parallel bond.  This module builds
the bonded material of SPEC §1 on a built-in law and gives every YADE scene the
same four things: the material (:func:`make_material`), the engines
(:func:`engines`), bond creation within a range (:func:`create_bonds`) and a
count of broken bonds split into tensile and shear (:func:`bond_counts`); and,
where a scene asks for it, pore collapse of crushable discs (:func:`crush_discs`).

Chosen law, by measurement (``calibration/README.md``): **CohFrict with bond
moments** (``CohFrictMat``, ``Ip2_CohFrictMat_CohFrictMat_CohFrictPhys``,
``Law2_ScGeom6D_CohFrictPhys_CohesionMoment``, ``ScGeom6D``), bonds created
within a range f > 1 (Scholtès & Donzé 2013) at zero force.  On the same small
specimen (≈270 particles, σ_t = 30 MPa, c/σ_t = 10, f = 1.6) it gave UCS/T = 36
where JCFpm (no moments) saturated at UCS/T ≈ 10.5 whatever the range
(f = 1.5 … 3.0) and CPM gave 5.3.  JCFpm reaches similar ratios only with the
particle rotations blocked, which puts an external moment on every particle: a
notched beam then carried ten times its ligament limit, so that variant is
refused.

CohFrict as used here (source ``pkg/dem/CohesiveFrictionalContactLaw.cpp``),
for spheres of radii R1, R2, contact modulus E_c, α = ks/kn, β = alphaKr::

    kn = 2 E_c R1 E_c R2 / (E_c R1 + E_c R2)    [N/m]   (= E_c R for equal radii)
    ks = α kn,   kr = ktw = β ks R1 R2          [N m/rad] (bond bending, twisting)
    Fn = kn (u_n − u_n0)      u_n0 = gap at bond creation (stored in ``unp``: zero force)
    tensile break:  −Fn > σ_t π min(R)²          (bond erased)
    shear break:    |Fs| > c π min(R)² + Fn tan φ (bond lost; the pair keeps friction φ)
    moments M_b = kr θ_b, M_t = ktw θ_t while the bond is intact, none after

CohFrict has no zero-force gap for a distant bond (``unp`` is its plastic
normal displacement): :func:`create_bonds` bonds with unbreakable adhesion for
one step, then sets ``unp`` to the initial u_n and the adhesions σ_t π min(R)²
and c π min(R)² of each bond.  It has no crack counter: :class:`BondTracker`
splits broken bonds into tensile (erased) and shear (``cohesionBroken``).

Mapping of the SPEC §1 parallel-bond parameters (what each becomes):

===========================  =================================================
parallel bond (PFC)          CohFrict here
===========================  =================================================
bond Young's modulus Ē       ``young_Pa`` = E_c with kn = E_c R: a contact
                             modulus (force per length), not a bond-area
                             modulus.  Macro E scales linearly with it (exact
                             for a lattice: simple cubic gives E = E_c/2).
shear/normal stiffness 3.0   ``stiffness_ratio`` = ks/kn.  SPEC's "3.0" reads as
                             the PFC ratio kn/ks = 3 (ks/kn = 0.33); ks/kn = 3
                             would give a negative Poisson's ratio.  Tuned to ν.
bond tensile strength σ̄_c    ``tensile_strength_Pa`` σ_t on A = π min(R)²
bond shear strength τ̄_c      ``cohesion_Pa`` c on A, plus friction Fn tan φ
                             (Mohr–Coulomb; the PFC bond has no friction term)
bond moment (PFC: Ē I, k̄s J)  ``moment_stiffness_ratio`` β: kr = β ks R1 R2
bonding gap 2e-7 m           ``bonding_range`` f: pairs with centre distance
                             d < f (R1 + R2) are bonded (interaction detection
                             factor).  A gap of 2e-7 m = 0.04 R bonds too few
                             pairs in a random dense packing (1.5 bonds per
                             particle, ENGINES.md).  Equivalent gap of the mean
                             pair: (f − 1) 2 R (:attr:`equivalent_gap_m`).
particle radius 5 µm         ``radius_m`` (mean; uniform spread ``radius_spread``)
===========================  =================================================

What CohFrict cannot do, compared with a parallel bond:

* the bond moments never enter the failure criterion (PFC: σ = F/A + |M| R/I);
  a bond fails on its normal or shear force only, and carries any moment until then;
* the stiffness is per contact (kn = E_c R), not per bond area, so the macroscopic
  modulus depends on the coordination number (bonding range) as well as on E_c;
* a broken bond carries compression and friction only, no moment, no cohesion;
* no built-in crack counter (:class:`BondTracker` does it from Python);
* strengths are equal for all bonds (no seeded scatter in YADE 2023.02a).

JCFpm (``law="jcfpm"``) and CPM (``law="cpm"``) stay available for comparison.

Sources: D. O. Potyondy, P. A. Cundall, Int. J. Rock Mech. Min. Sci. 41 (2004)
1329-1364; L. Scholtès, F.-V. Donzé, J. Mech. Phys. Solids 61 (2013) 352-369;
L. Scholtès, F.-V. Donzé, Int. J. Rock Mech. Min. Sci. 52 (2012) 18-30.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tbcrun.config import Config, ConfigError, param

LAWS = ("jcfpm", "cohfrict", "cpm")
REPO_ROOT = Path(__file__).resolve().parents[1]
PACKING_CACHE = REPO_ROOT / "results" / "packings"


@dataclass(frozen=True)
class MaterialConfig(Config):
    """Bond parameters of the bonded-particle material (see the module docstring)."""

    law: str = param("cohfrict", doc="YADE bonded law", choices=LAWS)
    young_Pa: float = param(20e9, unit="Pa", doc="contact modulus E (kn = E R)",
                            gt=0.0, le=1e13)
    stiffness_ratio: float = param(1.0 / 3.0, doc="shear/normal contact stiffness ks/kn",
                                   gt=0.0, le=10.0)
    tensile_strength_Pa: float = param(150e6, unit="Pa", doc="bond tensile strength on pi R^2",
                                       gt=0.0, le=1e11)
    cohesion_Pa: float = param(75e6, unit="Pa", doc="bond shear strength (cohesion) on pi R^2",
                               gt=0.0, le=1e12)
    friction_deg: float = param(30.0, unit="deg", doc="contact friction angle", ge=0.0, lt=90.0)
    bonding_range: float = param(1.0, doc="bond pairs with d < f (R1+R2) at creation",
                                 ge=1.0, le=3.0)
    radius_m: float = param(5e-6, unit="m", doc="mean particle radius", gt=0.0, le=1.0)
    radius_spread: float = param(0.3, doc="relative half-width of the uniform radius spread",
                                 ge=0.0, lt=1.0)
    density_kg_m3: float = param(5850.0, unit="kg/m^3", doc="particle density (zirconia)",
                                 gt=0.0)
    moment_stiffness_ratio: float = param(2.0, doc="CohFrict rolling/twisting stiffness "
                                          "kr = alpha ks R1 R2 (alphaKr = alphaKtw)", ge=0.0,
                                          le=100.0)
    rolling_strength: float = param(-1.0, doc="CohFrict etaRoll = etaTwist: bond moments "
                                    "capped at eta R |Fn| (plastic); < 0: elastic, unlimited",
                                    ge=-1.0, le=100.0)
    block_rotations: bool = param(False, doc="particles do not rotate (infinite rolling "
                                  "resistance, the moment lever JCFpm lacks)")
    damping: float = param(0.2, doc="YADE local (non-viscous) damping", ge=0.0, lt=1.0)
    dt_safety: float = param(0.3, doc="time step / stable limit sqrt(m / sum k)",
                             gt=0.0, le=0.8)

    @property
    def equivalent_gap_m(self) -> float:
        """Bonding gap of equal mean spheres that the range f amounts to: (f - 1) 2 R."""
        return (self.bonding_range - 1.0) * 2.0 * self.radius_m


def session_material(fallback: MaterialConfig) -> MaterialConfig:
    """The committed calibrated material (``calibration/params/tbc.json``) for a script run
    in a YADE session, else ``fallback`` with a printed reason (a checkout without it)."""
    try:
        from yade_scripts.params_file import load_params

        return load_params("tbc").material
    except Exception as exc:  # noqa: BLE001 - a session without a parameter file
        print(f"no calibrated parameters ({exc}); using MaterialConfig() defaults")
        return fallback


class UnstableRun(RuntimeError):
    """A DEM run that went unstable (NaN, lost particles, time step above the limit)."""


# --------------------------------------------------------------------- packing
def dense_packing(box_m: tuple[float, float, float], radius_m: float, radius_spread: float,
                  seed: int, cache: bool = True) -> np.ndarray:
    """Seeded random dense packing of spheres filling ``box_m``; rows (x, y, z, r).

    ``yade.pack.randomDensePack`` (periodic compaction, then cut by the box
    predicate), always with an explicit seed (its default, -1, is unseeded).
    Cached under ``results/packings/`` by its arguments and YADE's thread count (the
    packing depends on it; a single thread is reproducible).
    """
    if seed < 0:
        raise ConfigError(f"packing seed = {seed}: must be >= 0 (a negative seed is unseeded)")
    from yade import O

    # randomDensePack's result depends on YADE's thread count (63 spheres with one
    # thread, 61 with two, same seed and box: measured), so the count is part of the key
    threads = int(O.numThreads)
    key = hashlib.sha256(json.dumps([list(map(float, box_m)), float(radius_m),
                                     float(radius_spread), int(seed), threads]
                                    ).encode()).hexdigest()[:16]
    path = PACKING_CACHE / f"{key}.npy"
    if cache and path.is_file():
        return np.load(path)
    from yade import pack

    # randomDensePack keeps the aspect ratio of the box for its periodic cell: a thin
    # box (a slab of a few diameters) cannot be compacted.  Pack a box at least
    # 0.3 times its length in every direction, then keep the spheres whose centre
    # lies inside the thin dimension(s) (their surface particles protrude by < R).
    min_dim = 0.3 * max(box_m)
    gen_box = tuple(max(d, min_dim) for d in box_m)
    thin = [k for k in range(3) if box_m[k] < min_dim]
    if thin:
        big = dense_packing(gen_box, radius_m, radius_spread, seed, cache=cache)
        keep = np.ones(len(big), bool)
        for k in thin:
            keep &= (big[:, k] >= 0.0) & (big[:, k] <= box_m[k])
        return big[keep]
    pred = pack.inAlignedBox((0.0, 0.0, 0.0), tuple(box_m))
    # enough spheres in the periodic cell for the randomness, never more than the box
    n_box = 0.62 * box_m[0] * box_m[1] * box_m[2] / (4.0 / 3.0 * math.pi * radius_m**3)
    sp = pack.randomDensePack(pred, radius=radius_m, rRelFuzz=radius_spread,
                              spheresInCell=int(min(max(n_box, 300), 2000)),
                              returnSpherePack=True, seed=int(seed))
    arr = np.array([[c[0], c[1], c[2], r] for c, r in sp], dtype=float)
    if cache:
        PACKING_CACHE.mkdir(parents=True, exist_ok=True)
        np.save(path, arr)
    return arr


def cubic_lattice(n: tuple[int, int, int], radius_m: float) -> np.ndarray:
    """Simple cubic lattice of touching spheres, spacing 2 R; rows (x, y, z, r)."""
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), -1).reshape(-1, 3)
    xyz = (idx + 0.5) * 2.0 * radius_m
    return np.column_stack([xyz, np.full(len(xyz), radius_m)])


# --------------------------------------------------------------------- YADE parts
def make_material(cfg: MaterialConfig) -> int:
    """Append the material of ``cfg`` to ``O.materials``; returns its id."""
    from yade import O
    from yade.wrapper import CohFrictMat, CpmMat, JCFpmMat

    phi = math.radians(cfg.friction_deg)
    if cfg.law == "jcfpm":
        mat = JCFpmMat(young=cfg.young_Pa, poisson=cfg.stiffness_ratio, frictionAngle=phi,
                       density=cfg.density_kg_m3, tensileStrength=cfg.tensile_strength_Pa,
                       cohesion=cfg.cohesion_Pa, label="bonded")
    elif cfg.law == "cohfrict":
        # CohFrict adhesion is strength * min(R)^2 (no pi): scale to the same force
        mat = CohFrictMat(young=cfg.young_Pa, poisson=cfg.stiffness_ratio, frictionAngle=phi,
                          density=cfg.density_kg_m3, isCohesive=True, momentRotationLaw=True,
                          normalCohesion=math.pi * cfg.tensile_strength_Pa,
                          shearCohesion=math.pi * cfg.cohesion_Pa,
                          alphaKr=cfg.moment_stiffness_ratio,
                          alphaKtw=cfg.moment_stiffness_ratio, etaRoll=cfg.rolling_strength,
                          etaTwist=cfg.rolling_strength, label="bonded")
    else:  # cpm: sigmaT is the tensile strength, cohesion/friction have no direct twin
        mat = CpmMat(young=cfg.young_Pa, poisson=cfg.stiffness_ratio, frictionAngle=phi,
                     density=cfg.density_kg_m3, sigmaT=cfg.tensile_strength_Pa,
                     epsCrackOnset=cfg.tensile_strength_Pa / cfg.young_Pa,
                     relDuctility=max(1.0, cfg.cohesion_Pa / cfg.tensile_strength_Pa),
                     label="bonded")
    return O.materials.append(mat)


def add_spheres(spheres: np.ndarray, material: int, block_rotations: bool = False) -> list[int]:
    """Append spheres (rows x, y, z, r) to ``O.bodies``; returns their ids.

    ``block_rotations`` fixes the particle rotations (blockedDOFs ``XYZ``).
    """
    from yade import O, utils

    ids = O.bodies.append([utils.sphere((float(x), float(y), float(z)), float(r),
                                        material=material) for x, y, z, r in spheres])
    if block_rotations:
        for i in ids:
            O.bodies[i].state.blockedDOFs = "XYZ"
    return ids


def engines(cfg: MaterialConfig, extra: list | None = None) -> list:
    """The engine list of a bonded scene; ``extra`` engines run after the integrator.

    The collider and the geometry functor carry labels ``bonded_aabb`` and
    ``bonded_ig2`` so that :func:`create_bonds` can widen the detection range.
    """
    from yade.wrapper import (
        Bo1_Sphere_Aabb, ForceResetter, Ig2_Sphere_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom6D,
        InsertionSortCollider, InteractionLoop, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
        Ip2_CpmMat_CpmMat_CpmPhys, Ip2_JCFpmMat_JCFpmMat_JCFpmPhys,
        Law2_ScGeom6D_CohFrictPhys_CohesionMoment, Law2_ScGeom_CpmPhys_Cpm,
        Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM, NewtonIntegrator,
    )

    if cfg.law == "jcfpm":
        ig2 = Ig2_Sphere_Sphere_ScGeom(label="bonded_ig2")
        ip2 = Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1, label="bonded_ip2")
        law = Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(label="bonded_law")
    elif cfg.law == "cohfrict":
        ig2 = Ig2_Sphere_Sphere_ScGeom6D(label="bonded_ig2")
        ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True,
                                                       setCohesionOnNewContacts=False,
                                                       label="bonded_ip2")
        law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment(
            always_use_moment_law=False, useIncrementalForm=cfg.rolling_strength >= 0,
            label="bonded_law")
    else:
        ig2 = Ig2_Sphere_Sphere_ScGeom(label="bonded_ig2")
        ip2 = Ip2_CpmMat_CpmMat_CpmPhys(cohesiveThresholdIter=1, label="bonded_ip2")
        law = Law2_ScGeom_CpmPhys_Cpm(label="bonded_law")
    return [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(label="bonded_aabb")], label="bonded_collider"),
        InteractionLoop([ig2], [ip2], [law]),
        NewtonIntegrator(damping=cfg.damping, gravity=(0, 0, 0), label="newton"),
    ] + list(extra or [])


def _is_bond(phys, law: str) -> bool:
    if law == "jcfpm":
        return bool(phys.isCohesive)
    if law == "cohfrict":
        return not phys.cohesionBroken
    return True  # CPM: every interaction created at bonding is a (damageable) bond


def bond_pairs() -> set[tuple[int, int]]:
    """Id pairs of the bonds intact now."""
    from yade import O

    law = _law_of_scene()
    return {(i.id1, i.id2) for i in O.interactions if i.isReal and _is_bond(i.phys, law)}


def _law_of_scene() -> str:
    from yade import O

    name = type(_labelled("bonded_law")).__name__
    return "jcfpm" if "JCFpm" in name else ("cohfrict" if "CohFrict" in name else "cpm")


def create_bonds(cfg: MaterialConfig) -> dict[str, float]:
    """Bond every pair with d < f (R1 + R2), f = ``cfg.bonding_range``, then reset f to 1.

    One step with the widened Aabb and detection factor creates the interactions
    (JCFpm makes those of iteration 0 cohesive, with zero force at their initial
    distance); the factors are then put back to 1 so that later contacts are
    only frictional.  Sets the time step from the bonded stiffnesses
    (:func:`stable_time_step`).  Returns bond statistics.
    """
    from yade import O

    f = cfg.bonding_range
    aabb, ig2 = _labelled("bonded_aabb"), _labelled("bonded_ig2")
    aabb.aabbEnlargeFactor = f
    ig2.interactionDetectionFactor = f
    if cfg.law == "cohfrict":
        # CohFrict has no zero-force gap at creation: bond with unbreakable adhesion for
        # the bonding step, then set the equilibrium offset unp = u_n0 and the real
        # adhesions per bond (normalCohesion min(R)^2 with normalCohesion = pi sigma_t)
        mats = {b.material for b in O.bodies}
        saved = [(m, m.normalCohesion, m.shearCohesion) for m in mats]
        for m in mats:
            m.normalCohesion = m.shearCohesion = 1e300
    O.dt = 1e-30  # the bonding step must not move anything
    O.step()
    aabb.aabbEnlargeFactor = 1.0
    ig2.interactionDetectionFactor = 1.0
    if cfg.law == "cohfrict":
        for m, nc, sc in saved:
            m.normalCohesion, m.shearCohesion = nc, sc
        for i in O.interactions:
            if not i.isReal:
                continue
            rmin = min(O.bodies[i.id1].shape.radius, O.bodies[i.id2].shape.radius)
            i.phys.unp = i.geom.penetrationDepth
            i.phys.normalAdhesion = math.pi * cfg.tensile_strength_Pa * rmin**2
            i.phys.shearAdhesion = math.pi * cfg.cohesion_Pa * rmin**2
            i.phys.normalForce = (0, 0, 0)
            i.phys.shearForce = (0, 0, 0)
    n_bonds = len(bond_pairs())
    global _TRACKER
    _TRACKER = BondTracker() if cfg.law != "jcfpm" else None
    n_sph = sum(1 for b in O.bodies if type(b.shape).__name__ == "Sphere")
    O.dt = cfg.dt_safety * stable_time_step()
    return {"bonds": n_bonds, "bonds_per_particle": 2.0 * n_bonds / max(n_sph, 1),
            "dt_s": O.dt}


def _labelled(name: str):
    """The engine parts made by :func:`engines`, found in ``O.engines`` by position."""
    from yade import O

    loop = next(e for e in O.engines if type(e).__name__ == "InteractionLoop")
    collider = next(e for e in O.engines if "Collider" in type(e).__name__)
    return {"bonded_aabb": collider.boundDispatcher.functors[0],
            "bonded_ig2": loop.geomDispatcher.functors[0],
            "bonded_ip2": loop.physDispatcher.functors[0],
            "bonded_law": loop.lawDispatcher.functors[0]}[name]


def stable_time_step(bodies=None) -> float:
    """Stable explicit time step min_i sqrt(m_i / Σ_j (kn_ij + ks_ij)) over the bodies.

    The single-body estimate of YADE's ``GlobalStiffnessTimeStepper``: the
    critical step of a mass on parallel springs is 2 sqrt(m/k); using
    sqrt(m/Σk) keeps a factor 2 for coupled modes.  Every real interaction of a
    body counts, contacts with a tool's facets included (their stiffness adds to
    the sphere's sum).  ``bodies``: the ids to take the minimum over (the
    particles; a facet has no mass of its own); all bodies with mass when None.
    Falls back to ``utils.PWaveTimeStep()`` when there are no interactions yet.
    The rotational stiffness of bond moments is not in this estimate: the factor
    that multiplies it is measured per scene (``yade_scripts/cutting.py``,
    ``DT_FACTOR_LIMIT``).
    """
    from yade import O, utils

    keep = None if bodies is None else set(bodies)
    k = {}
    for i in O.interactions:
        if not i.isReal:
            continue
        kk = float(getattr(i.phys, "kn", 0.0)) + float(getattr(i.phys, "ks", 0.0))
        if kk == 0.0 and hasattr(i.phys, "E"):  # CPM stores E and crossSection
            kk = float(i.phys.E) * float(i.phys.crossSection) / float(i.phys.refLength)
        for b in (i.id1, i.id2):
            if keep is None or b in keep:
                k[b] = k.get(b, 0.0) + kk
    steps = [math.sqrt(O.bodies[b].state.mass / kk) for b, kk in k.items()
             if kk > 0 and O.bodies[b].state.mass > 0]
    if not steps:
        return float(utils.PWaveTimeStep())
    return float(min(steps))


# ------------------------------------------------------------------ pore collapse
def crushed_radius_m(radius_m, porosity: float):
    """Radius of a disc whose pore share ``porosity`` of its area has collapsed: r sqrt(1 - φ) [m]."""
    if not 0.0 <= porosity < 1.0:
        raise ValueError(f"crushed_radius_m: porosity {porosity!r} must lie in [0, 1)")
    return np.asarray(radius_m, float) * math.sqrt(1.0 - porosity)


def in_plane_pressure_Pa(stress_xx_Pa, stress_zz_Pa):
    """Mean compressive stress in the x–z plane, p = -(σ_xx + σ_zz) / 2 [Pa], from YADE's
    per-particle (Love–Weber) stress, negative in compression: p > 0 compresses the disc.
    The sheet is one particle thick and free in y, so σ_yy carries nothing and is left out."""
    return -0.5 * (np.asarray(stress_xx_Pa, float) + np.asarray(stress_zz_Pa, float))


def crush_discs(ids, radius0_m: np.ndarray, crushed: np.ndarray, stress_Pa: float,
                porosity: float) -> int:
    """Pore collapse (crushable discs): every disc of ``ids`` not yet ``crushed`` whose in-plane mean
    compressive stress exceeds ``stress_Pa`` shrinks once to :func:`crushed_radius_m` of
    its initial radius, keeping its mass (its density rises by 1 / (1 - φ)); its inertia
    follows the new radius.  The bonds of a crushed disc are left to the contact law: the
    smaller radius unloads them and they break when pulled beyond their strength, so the
    crushed material turns loose and the load pushes the neighbours into the space freed.
    ``crushed`` (bool per entry of ``ids``) is updated in place; returns the number crushed now.
    """
    from yade import O
    from yade.utils import bodyStressTensors

    todo = np.nonzero(~crushed)[0]
    if not len(todo):
        return 0
    tens = bodyStressTensors()
    sxx = np.array([tens[ids[k]][0, 0] for k in todo])
    szz = np.array([tens[ids[k]][2, 2] for k in todo])
    hit = todo[in_plane_pressure_Pa(sxx, szz) > stress_Pa]
    for k in hit:
        b = O.bodies[ids[k]]
        r = float(crushed_radius_m(radius0_m[k], porosity))
        b.shape.radius = r
        b.state.inertia = (0.4 * b.state.mass * r * r,) * 3
    crushed[hit] = True
    return len(hit)


class BondTracker:
    """Tensile/shear split of broken bonds for CohFrict (which has no crack counter).

    CohFrict erases a bond that fails in tension, and also one that fails in shear
    while its particles do not overlap (most bonds made with f > 1): the kind of
    failure cannot be read off afterwards.  Each :meth:`update` therefore records,
    for every intact bond, its utilisation in tension u_t = −Fn / (σ_t A) and in
    shear u_s = |Fs| / (c A + max(Fn, 0) tan φ) (Fn > 0 in compression); a bond
    that disappears, or is found ``cohesionBroken``, is counted as broken in the
    mode whose utilisation was higher at its last record.  Records are ~1/400 of
    the time to the peak apart, so the split is an estimate near mixed-mode
    failures; the total (initial − intact) is exact.
    """

    def __init__(self) -> None:
        self.initial = bond_pairs()
        self.last: dict[tuple[int, int], str] = {k: "tensile" for k in self.initial}
        self.broken: dict[tuple[int, int], str] = {}

    def update(self) -> dict[str, int]:
        from yade import O

        seen = set()
        for i in O.interactions:
            if not i.isReal:
                continue
            key = (i.id1, i.id2)
            if key not in self.initial or key in self.broken:
                continue
            ph = i.phys
            if ph.cohesionBroken:  # broke while the particles overlap: kept as friction
                self.broken[key] = self.last[key]
                continue
            seen.add(key)
            fn = float(ph.normalForce.dot(i.geom.normal))
            fn = fn if fn == fn else 0.0
            ut = -fn / ph.normalAdhesion if ph.normalAdhesion > 0 else 0.0
            cap = ph.shearAdhesion + max(fn, 0.0) * ph.tangensOfFrictionAngle
            us = ph.shearForce.norm() / cap if cap > 0 else 0.0
            self.last[key] = "shear" if us > ut else "tensile"
        for key in self.initial:
            if key not in seen and key not in self.broken:
                self.broken[key] = self.last[key]
        shear = sum(1 for v in self.broken.values() if v == "shear")
        return {"intact": len(seen), "tensile": len(self.broken) - shear, "shear": shear}


_TRACKER: BondTracker | None = None


def broken_bonds_per_body(ids) -> dict[str, np.ndarray]:
    """Broken bonds each body of ``ids`` took part in: ``broken`` and, where the law gives the
    split, ``tensile`` and ``shear`` (float arrays, for ParaView).

    JCFpm keeps the count on the body (``JCFpmState.nbBrokenBonds``, no split per body);
    CohFrict has none, so its counts come from the :class:`BondTracker`'s broken pairs as of
    its last :meth:`~BondTracker.update`; CPM has neither (NaN)."""
    from yade import O

    ids = list(ids)
    law = _law_of_scene()
    if law == "cohfrict" and _TRACKER is not None:
        index = {b: k for k, b in enumerate(ids)}
        out = {m: np.zeros(len(ids)) for m in ("tensile", "shear")}
        for (a, b), mode in _TRACKER.broken.items():
            for body in (a, b):
                if body in index:
                    out[mode][index[body]] += 1.0
        return {"broken": out["tensile"] + out["shear"], **out}
    if law == "jcfpm":
        return {"broken": np.array([float(O.bodies[i].state.nbBrokenBonds) for i in ids])}
    return {"broken": np.full(len(ids), np.nan)}


def bond_counts(initial_bonds: int | None = None, cheap: bool = False) -> dict[str, int]:
    """Intact bonds and broken bonds split into tensile and shear.

    JCFpm counts them itself (``nbTensCracks``, ``nbShearCracks`` of its Law2);
    ``cheap`` then skips counting the intact bonds (a loop over all interactions).
    CohFrict: the :class:`BondTracker` made by :func:`create_bonds`.  CPM has no
    split: broken = initial - intact, tensile/shear = -1 (unknown).
    """
    law = _law_of_scene()
    if law == "jcfpm":
        lw = _labelled("bonded_law")
        intact = -1 if cheap else len(bond_pairs())
        return {"intact": intact, "tensile": int(lw.nbTensCracks), "shear": int(lw.nbShearCracks)}
    if law == "cohfrict" and _TRACKER is not None:
        return _TRACKER.update()
    intact = len(bond_pairs())
    broken = -1 if initial_bonds is None else initial_bonds - intact
    return {"intact": intact, "tensile": -1, "shear": -1, "broken": broken}


def check_stable(ids: list[int], box_min: np.ndarray, box_max: np.ndarray, margin_m: float,
                 dt_limit_s: float | None = None) -> None:
    """Raise :class:`UnstableRun` naming the cause: NaN, lost particles or too big a step."""
    from yade import O

    pos = np.array([O.bodies[i].state.pos for i in ids])
    if not np.all(np.isfinite(pos)):
        raise UnstableRun(f"NaN/inf particle position at step {O.iter}: time step too large "
                          f"(dt = {O.dt:.3e} s) or a contact exploded")
    out = np.any((pos < box_min - margin_m) | (pos > box_max + margin_m), axis=1)
    if out.any():
        raise UnstableRun(f"{int(out.sum())} particle(s) lost (left the specimen box by more "
                          f"than {margin_m:.3g} m) at step {O.iter}: run unstable")
    if dt_limit_s is not None and O.dt > dt_limit_s:
        raise UnstableRun(f"time step {O.dt:.3e} s above the stable limit {dt_limit_s:.3e} s")


if __name__ == "__main__":  # in a YADE session: a small bonded block to look at
    from yade import O

    cfg = MaterialConfig(bonding_range=1.5)
    O.reset()
    mat = make_material(cfg)
    sph = dense_packing((60e-6, 60e-6, 60e-6), cfg.radius_m, cfg.radius_spread, seed=1)
    add_spheres(sph, mat)
    O.engines = engines(cfg)
    print("bonded_material:", create_bonds(cfg))
