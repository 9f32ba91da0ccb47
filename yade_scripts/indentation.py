"""Ball indentation and impact of an image-based 2D EB-PVD microstructure (YADE), SPEC §3.

Scene (plane x–z, particles confined to it: blocked y translation and x, z
rotations; spheres keep their 3D mass and inertia):

* a cross-section image (a PNG/TIFF with its pixel size, or the seeded
  synthetic EB-PVD image of :mod:`geometry.microstructure`) becomes a binary
  matrix and a labelled disc layout: COLUMN, INTERCOLUMNAR, SUBSTRATE;
* columns are bonded with the bonded-particle material (calibrated file, or
  SPEC starting values); the intercolumnar gaps are left **empty** (their
  particles are removed: EB-PVD gaps are open porosity);
* the substrate has its own stiffness and strength (factors on the coating's);
  bonds across the coating/substrate interface form their own class with their
  own strength factor, and their failures measure delamination;
* the bottom of the substrate is fixed; a rigid ball indenter either moves
  down at constant speed to a given depth (``mode="quasistatic"``) or hits the
  surface at a given speed (``mode="impact"``).

Pore collapse (``crush_stress_Pa`` > 0, off by default).  Rigid discs cannot
compact: a bonded packing opens cracks as it breaks and dilates as it shears.
A crushable disc stands for porous column material (EB-PVD columns hold 10-25 %
intra-column porosity): once its in-plane mean compressive stress, from YADE's
per-particle stress and checked at every force sample, exceeds
``crush_stress_Pa``, its pores collapse, once: its radius shrinks to keep
1 - ``crush_porosity`` of its area and its mass is kept
(:func:`yade_scripts.bonded_material.crush_discs`).  The shrinking unloads its
bonds, which break when the contact law pulls them beyond their strength (they
are counted as cracks), and the load pushes the neighbours into the space
freed: the compaction measure then sees the material's area fall.

Impactor mass (``indenter_mass``).  The model is one particle thick: each sphere
of radius r stands for a disc of the same mass, i.e. of thickness 4r/3, and the
sheet for a plane-strain slab of thickness t = sum r^3 / sum r^2 * 4/3 (mass per
unit area of the sheet / density).  A plane-strain impactor is a cylinder, whose
share of that slab has mass rho pi R^2 t.  ``"plane_strain"`` (default) gives the
ball that mass (its density is scaled by t / (4R/3) = r_3 / R, r_3 = sum r^3 /
sum r^2), so that momentum and kinetic energy per unit thickness are those of a
cylinder of the given density.  ``"sphere"`` keeps the mass of a 3D ball of
radius R: against a sheet one particle thick that is R / r_3 times too heavy
(x5 for R = 25 µm, x40 for R = 200 µm on 5 µm particles) and every impact
becomes foreign-object damage.  The contact geometry (a circle of radius R in
the plane) is the same either way; quasi-static indentation is unaffected.

Outputs (:func:`run`): force against depth, broken bonds with their position
and type (tensile, shear; coating or interface), first principal stress per
particle at the deepest point, local area fraction before, at the deepest point
and at the end of the run (densification maps on a grid fixed in space), the
compaction of the material under the contact (its Lagrangian area loss, from a
triangulation of the disc centres, :func:`material_area_change_m2`: what is lost
after an impact's rebound is compaction; a grid fixed in space would read the dent
of the surface as its top cells emptying), interface damage (broken interface
bonds, their fraction times the width as ``delaminated_length_m``, the longest
contiguous debond), the damage mode (rule in :func:`damage_mode`) and ParaView
files (:func:`write_paraview`).

Open in a session: ``bin/yade yade_scripts/indentation.py`` (quick-sized scene).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from tbcrun.config import Config, ConfigError, param

MODES = ("quasistatic", "impact")
INDENTER_MASSES = ("plane_strain", "sphere")
COATING, INTERFACE, SUBSTRATE_BOND = 0, 1, 2


@dataclass(frozen=True)
class IndentationConfig(Config):
    # microstructure
    image: str = param("", doc="PNG/TIFF cross-section; empty: seeded synthetic EB-PVD image")
    pixel_size_m: float = param(0.0, unit="m", doc="pixel size of `image` (required with it)",
                                ge=0.0)
    image_seed: int = param(0, doc="seed of the synthetic image", ge=0)
    column_fraction: float = param(0.8, doc="column fraction of the synthetic image", gt=0.3,
                                   lt=1.0)
    width_m: float = param(1028e-6, unit="m", doc="model width", gt=0.0)
    top_coat_thickness_m: float = param(200e-6, unit="m", doc="top coat thickness", gt=0.0)
    substrate_thickness_m: float = param(800e-6, unit="m", doc="substrate thickness", gt=0.0)
    radius_m: float = param(2.5e-6, unit="m", doc="particle radius", gt=0.0)
    packing_seed: int = param(0, doc="seed of the disc packing", ge=0)
    column_porosity: float = param(
        0.0, doc="fraction of the column discs removed at random (seeded by packing_seed): the "
        "intra-column porosity of EB-PVD columns, which lets them compact; 0: dense columns",
        ge=0.0, le=0.4)
    # materials
    params: str = param("tbc", doc="calibration/params/<name>.json; empty: SPEC start values")
    substrate_stiffness_factor: float = param(5.0, doc="substrate bond stiffness / coating's",
                                              gt=0.0)
    substrate_strength_factor: float = param(100.0, doc="substrate bond strength / coating's",
                                             gt=0.0)
    column_strength_factor: float = param(
        1.0, doc="bond strength inside the columns / the calibrated coating's (1: the calibrated "
        "value, which is that of the whole coating with its gaps)", gt=0.0)
    interface_strength_factor: float = param(0.5, doc="interface bond strength / coating's",
                                             gt=0.0)
    damping: float = param(0.1, doc="YADE local damping", ge=0.0, lt=1.0)
    mass_scale: float = param(1.0, doc="density scaling (dt grows as its square root); "
                              "quasi-static only (refused for impacts)",
                              ge=1.0, le=1e6)
    # indenter
    mode: str = param("quasistatic", doc="constant-speed indentation or free impact",
                      choices=MODES)
    indenter_radius_m: float = param(200e-6, unit="m", doc="ball radius", gt=0.0)
    speed_m_per_s: float = param(1.0, unit="m/s", doc="indentation or impact speed", gt=0.0,
                                 le=2000.0)
    max_depth_m: float = param(20e-6, unit="m", doc="quasistatic: depth to reach", gt=0.0)
    indenter_density_kg_m3: float = param(3420.0, unit="kg/m^3", doc="impact: ball density",
                                          gt=0.0)
    indenter_young_factor: float = param(10.0, doc="ball contact modulus / coating's", gt=0.0)
    impact_duration_s: float = param(2e-6, unit="s", doc="impact: simulated time", gt=0.0)
    indenter_mass: str = param("plane_strain", doc="impact: mass of the ball, 'plane_strain' "
                               "(a cylinder's share of the sheet, see module doc) or 'sphere' "
                               "(a 3D ball's)", choices=INDENTER_MASSES)
    # numerics
    dt_safety: float = param(0.3, doc="time step / stable limit", gt=0.0, le=0.8)
    samples: int = param(300, doc="force samples over the run", ge=20, le=100000)
    densified_threshold: float = param(0.05, doc="area-fraction rise that counts as densified",
                                       gt=0.0, lt=1.0)
    # pore collapse (crushable discs, bonded_material.crush_discs); 0: off
    crush_stress_Pa: float = param(
        0.0, unit="Pa", doc="in-plane mean compressive stress at which a coating disc's pores "
        "collapse: its radius shrinks to keep (1 - crush_porosity) of its area, its mass is kept; "
        "checked at every force sample, so `samples` sets how soon a disc crushes; "
        "0: rigid discs that never crush", ge=0.0)
    crush_porosity: float = param(0.2, doc="area share of a coating disc that is pore space and "
                                  "collapses when it crushes", gt=0.0, lt=0.9)

    def inputs(self) -> dict:
        """The calibrated material and the image this scene reads (part of the run's identity)."""
        import hashlib

        from yade_scripts.params_file import params_input

        out = params_input(self.params)
        if self.image:
            try:
                out[f"image:{self.image}"] = hashlib.sha256(Path(self.image).read_bytes()).hexdigest()
            except OSError as exc:
                raise ConfigError(f"IndentationConfig.image = {self.image!r}: cannot read it "
                                  f"({exc.strerror})") from None
        return out

    def validate(self) -> None:
        if self.image and self.pixel_size_m <= 0.0:
            raise ConfigError(f"IndentationConfig.pixel_size_m = {self.pixel_size_m}: an image "
                              "needs its pixel size (m per pixel, > 0)")
        if self.max_depth_m >= self.top_coat_thickness_m + self.substrate_thickness_m:
            raise ConfigError("IndentationConfig.max_depth_m: must be less than the model height")
        if self.mode == "impact" and self.mass_scale != 1.0:
            raise ConfigError(
                f"IndentationConfig.mass_scale = {self.mass_scale:g} with mode='impact': density "
                "scaling multiplies the wave impedance sqrt(E rho), and with it the impact "
                f"stresses, by sqrt(mass_scale) = {math.sqrt(self.mass_scale):.2f}; it is "
                "legitimate for quasi-static indentation only. Use mass_scale=1 for impacts")

    def microstructure(self):
        from geometry.microstructure import binarize, load_microstructure, synthetic_ebpvd_image

        if self.image:
            return load_microstructure(self.image, pixel_size_m=self.pixel_size_m)
        px = 1e-6  # 1 µm pixels, as a micrograph of this field of view would have
        syn = synthetic_ebpvd_image(
            width_px=int(math.ceil(self.width_m / px)),
            height_px=int(math.ceil(self.top_coat_thickness_m / px)),
            pixel_size_m=px, column_fraction=self.column_fraction, seed=self.image_seed)
        return binarize(syn.grey, pixel_size_m=px)

    def layout(self):
        from geometry.microstructure import particle_layout_2d

        return particle_layout_2d(self.microstructure(), radius_m=self.radius_m,
                                  width_m=self.width_m,
                                  top_coat_thickness_m=self.top_coat_thickness_m,
                                  substrate_thickness_m=self.substrate_thickness_m,
                                  packing="random", seed=self.packing_seed)


def quick_config(**over) -> IndentationConfig:
    """A 300 x 150 µm model with 5 µm particles for tests, demo and the YADE session."""
    base = dict(width_m=300e-6, top_coat_thickness_m=100e-6, substrate_thickness_m=50e-6,
                radius_m=5e-6, params="", indenter_radius_m=50e-6, max_depth_m=10e-6,
                mass_scale=100.0, samples=100)
    base.update(over)
    return IndentationConfig(**base)


def column_pores(label: np.ndarray, porosity: float, seed: int) -> np.ndarray:
    """Mask of the column discs left out as pores: ``round(porosity * n_column)`` of them,
    drawn without replacement from a generator seeded by ``seed``.

    A dense disc packing has no room to compact without breaking apart; EB-PVD columns
    hold 10-25 % feathery intra-column porosity, which is what collapses under a
    contact (mode II).  One-disc pores are the finest the packing resolves.  Measured
    (``studies/ch7_indentation.py``): with 20 % pores the bonded discs still dilate
    when they crush, so the pores alone do not give mode II.
    """
    from geometry.microstructure import COLUMN

    mask = np.zeros(label.shape, bool)
    cols = np.flatnonzero(label == COLUMN)
    n = int(round(porosity * cols.size))
    if n:
        mask[np.random.default_rng([seed, 0x504F]).choice(cols, n, replace=False)] = True
    return mask


# ------------------------------------------------------------------------- analysis
def _disc_samples(n: int = 8) -> np.ndarray:
    """Points of an n x n square lattice inside the unit disc (cell centres), as (k, 2)."""
    g = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    return np.array([(a, b) for a in g for b in g if a * a + b * b < 1.0])


def area_fraction_grid(xz_m: np.ndarray, r_m: np.ndarray, x_edges: np.ndarray,
                       z_edges: np.ndarray, samples: int = 8) -> np.ndarray:
    """Disc area fraction per grid cell, each disc's area split over the cells it covers.

    Every disc carries pi r^2 over the points of a ``samples`` x ``samples`` lattice
    inside it (about 0.8 samples^2 points), so the fraction changes continuously as a
    disc moves.  Counting each disc whole in the cell of its centre (as before) made a
    5 µm disc that crossed a 20 µm cell border move 0.2 of area fraction at once: a
    micrometre of rearrangement read as densification.
    """
    xz = np.asarray(xz_m, float).reshape(-1, 2)
    r = np.asarray(r_m, float)
    unit = _disc_samples(samples)
    pts = xz[:, None, :] + r[:, None, None] * unit[None, :, :]
    w = np.repeat(math.pi * r ** 2 / len(unit), len(unit))
    h, _, _ = np.histogram2d(pts[..., 0].ravel(), pts[..., 1].ravel(), bins=[x_edges, z_edges],
                             weights=w)
    return h / (np.diff(x_edges)[:, None] * np.diff(z_edges)[None, :])


def longest_debond_m(bond_x_m: np.ndarray, broken: np.ndarray) -> float:
    """Longest contiguous debond along the interface [m].

    ``bond_x_m``: x of every interface bond (initial midpoints), ``broken``: which are
    broken.  The bonds are ordered by x; the longest run of consecutive broken bonds
    spans from its first to its last bond plus one mean bond spacing (so one broken bond
    counts one spacing).  Scattered single failures far apart stay short, unlike the
    broken fraction times the width (``delaminated_length_m``).
    """
    x = np.asarray(bond_x_m, float)
    b = np.asarray(broken, bool)
    if len(x) == 0 or not b.any():
        return 0.0
    order = np.argsort(x)
    x, b = x[order], b[order]
    spacing = (x[-1] - x[0]) / max(len(x) - 1, 1)
    best, start = 0.0, None
    for k in range(len(x) + 1):
        if k < len(x) and b[k]:
            start = k if start is None else start
        elif start is not None:
            best = max(best, x[k - 1] - x[start] + spacing)
            start = None
    return float(best)


def sheet_thickness_m(radii_m: np.ndarray) -> float:
    """Thickness of the plane-strain slab a one-particle-thick sheet stands for [m].

    A sphere of radius r has the mass of a disc of radius r and thickness 4r/3, so
    the sheet's mass per unit area equals that of a slab of the material's density
    and thickness 4/3 sum r^3 / sum r^2.
    """
    r = np.asarray(radii_m, float)
    return float(4.0 / 3.0 * np.sum(r ** 3) / np.sum(r ** 2))


def indenter_mass_factor(radii_m: np.ndarray, indenter_radius_m: float) -> float:
    """Mass of a cylinder's share of the sheet / mass of a 3D ball, both of radius R.

    rho pi R^2 t / (rho 4/3 pi R^3) with t = :func:`sheet_thickness_m`.
    """
    return sheet_thickness_m(radii_m) * 3.0 / (4.0 * indenter_radius_m)


def crack_depth_quantile_m(crack_z_m: np.ndarray, top_m: float, q: float = 0.9) -> float:
    """Depth below the initial top surface above which a fraction ``q`` of the cracks lie [m].

    0 when there is no crack.  Unlike the deepest crack, a few bonds broken far from
    the contact by the stress wave of an impact do not move it.
    """
    z = np.asarray(crack_z_m, float)
    return float(np.quantile(top_m - z, q)) if len(z) else 0.0


def contact_zone(x_edges: np.ndarray, z_edges: np.ndarray, x_ball_m: float, top_m: float,
                 ball_radius_m: float, depth_m: float) -> np.ndarray:
    """Cells under the contact, where mode II's compaction belongs: a mask (nx, nz).

    The cells whose centre lies within L of the first contact point (x_ball, top),
    L = max(3 a, 2 cells), a = sqrt(2 R d) the contact half-width of a ball of
    radius R pressed d deep (d >= 0).
    """
    xc = 0.5 * (x_edges[:-1] + x_edges[1:])
    zc = 0.5 * (z_edges[:-1] + z_edges[1:])
    L = contact_zone_radius_m(ball_radius_m, depth_m, float(x_edges[1] - x_edges[0]))
    return np.hypot(xc[:, None] - x_ball_m, zc[None, :] - top_m) <= L


def contact_zone_radius_m(ball_radius_m: float, depth_m: float, cell_m: float) -> float:
    """L = max(3 a, 2 cells), a = sqrt(2 R d): the radius of :func:`contact_zone` [m]."""
    return max(3.0 * math.sqrt(2.0 * ball_radius_m * max(depth_m, 0.0)), 2.0 * cell_m)


def material_area_change_m2(xz0_m: np.ndarray, xz_m: np.ndarray, centre_m: tuple[float, float],
                            radius_m: float, max_edge_m: float) -> dict[str, float]:
    """Lagrangian area change of the material under the contact, m² of the x–z plane.

    The initial disc centres ``xz0_m`` are triangulated (Delaunay; triangles with an
    edge longer than ``max_edge_m`` are dropped, so none spans the free surface or a
    wide gap) and each triangle keeps its three discs, so its area at ``xz_m`` is that
    of the same material: a dent of the free surface, which moves the material without
    changing its area, does not count, unlike a density on a grid fixed in space, where
    a dent reads as the top cells emptying.  The zone is the triangles whose initial
    centroid lies within ``radius_m`` of ``centre_m``.

    Returns ``area0`` (the zone's initial area), ``change`` (its area at ``xz_m`` minus
    ``area0``; negative: the material has compacted, its pores and gaps closed) and
    ``noise`` = s sqrt(N), s the standard deviation of the area change of the triangles
    outside the zone and N the zone's triangle count (what the sum would scatter by with
    the scatter seen away from the contact alone, e.g. the ringing after an impact).
    """
    return zone_area_change_m2(xz0_m, *triangle_area_change(xz0_m, xz_m, max_edge_m), centre_m, radius_m)


def zone_area_change_m2(xz0_m: np.ndarray, tri: np.ndarray, a0: np.ndarray, d: np.ndarray,
                        centre_m: tuple[float, float], radius_m: float) -> dict[str, float]:
    """:func:`material_area_change_m2` from the triangles of :func:`triangle_area_change`."""
    cen = np.asarray(xz0_m, float)[tri].mean(axis=1)
    zone = np.hypot(cen[:, 0] - centre_m[0], cen[:, 1] - centre_m[1]) <= radius_m
    s = float(np.std(d[~zone])) if (~zone).sum() > 1 else 0.0
    return {"area0": float(np.sum(a0[zone])), "change": float(np.sum(d[zone])),
            "noise": s * math.sqrt(int(zone.sum()))}


def triangle_area_change(xz0_m: np.ndarray, xz_m: np.ndarray,
                         max_edge_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The material triangles of :func:`material_area_change_m2` and their areas [m²]:
    (vertex indices (k, 3), initial area, area at ``xz_m`` minus the initial one)."""
    from scipy.spatial import Delaunay

    p0 = np.asarray(xz0_m, float).reshape(-1, 2)
    p1 = np.asarray(xz_m, float).reshape(-1, 2)
    if p0.shape != p1.shape or len(p0) < 3:
        raise ValueError(f"material_area_change_m2: positions {p0.shape} and {p1.shape}: "
                         "need the same discs, at least three")
    tri = Delaunay(p0).simplices

    def signed(p):
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))

    a0 = signed(p0)
    sign = np.sign(a0)
    edge = np.max([np.hypot(*(p0[tri[:, i]] - p0[tri[:, (i + 1) % 3]]).T) for i in range(3)], axis=0)
    keep = (edge <= max_edge_m) & (sign != 0)
    return tri[keep], np.abs(a0[keep]), ((signed(p1) - a0) * sign)[keep]


COMPACTION_MIN_FRACTION = 0.01   # of the contact zone's area, see damage_mode


def material_edge_m(radius_m: float) -> float:
    """Longest edge of a material triangle (:func:`triangle_area_change`): 6 particle radii,
    which spans a one- or two-disc pore but not the free surface [m]."""
    return 6.0 * radius_m


def damage_mode(*, crack_depth_m: float, coat_m: float, coat_cracks: int, compaction_m2: float,
                compaction_noise_m2: float, zone_area_m2: float, debond_m: float,
                d_particle_m: float) -> str:
    """Damage mode of SPEC §3 by a documented rule.

    ``crack_depth_m`` is the depth above which 90 % of the coating's cracks lie
    (:func:`crack_depth_quantile_m`), ``coat_cracks`` their number, ``debond_m`` the
    longest contiguous debond of the interface (:func:`longest_debond_m`), so that
    isolated failures far from the contact (stress-wave cracks, single interface bonds)
    do not decide the mode.  ``compaction_m2`` is the area the coating's material under
    the contact has lost at the end of the run (:func:`material_area_change_m2`, after
    an impact's rebound; at the end of a quasi-static stroke, with the ball still
    pressed in, it includes the elastic part), ``compaction_noise_m2`` its noise level
    and ``zone_area_m2`` the initial area of that zone.

    Compacted: the loss exceeds three times its noise and 1 % of the zone's area
    (``COMPACTION_MIN_FRACTION``; the discs cover 64 % of the top coat's area with dense
    columns and 51 % with 20 % pores, so 1 % is 2-3 % of the void area closed).
    Dilation (a negative loss: crushed material that opens its cracks) is not.

    III (foreign-object damage): the interface debonds over more than two particle
    diameters in one piece, or cracks run deeper than 3/4 of the top coat;
    II (compaction under the contact): compacted, with the cracks in the upper half of
    the coat (bonds broken by the crushing that compacts are part of the mode);
    I (near-surface cracking): otherwise, when a bond broke;
    none: no coating crack, no debonded interface bond and not compacted.
    """
    compacted = (compaction_m2 > 3.0 * compaction_noise_m2
                 and compaction_m2 > COMPACTION_MIN_FRACTION * zone_area_m2)
    if coat_cracks == 0 and debond_m <= 0.0 and not compacted:
        return "none"
    if debond_m > 2 * d_particle_m or crack_depth_m > 0.75 * coat_m:
        return "III"
    if compacted and crack_depth_m < 0.5 * coat_m:
        return "II"
    return "I"


# ------------------------------------------------------------------------- scene
def build(cfg: IndentationConfig) -> dict[str, object]:
    """Create the 2D scene in YADE's ``O``; returns ids, bond classes and bookkeeping."""
    from yade import O, utils

    from geometry.microstructure import INTERCOLUMNAR, SUBSTRATE
    from yade_scripts.cutting import tool_material, weaken_bond
    from tbcrun.config import replace
    from yade_scripts import bonded_material as bm

    if cfg.params:
        from yade_scripts.params_file import load_params

        mat_cfg = load_params(cfg.params).material
    else:
        mat_cfg = bm.MaterialConfig(law="jcfpm", radius_m=cfg.radius_m, bonding_range=1.3,
                                    stiffness_ratio=1.0 / 3.0, block_rotations=False)
    mat_cfg = replace(mat_cfg, damping=cfg.damping, dt_safety=cfg.dt_safety,
                      density_kg_m3=mat_cfg.density_kg_m3 * cfg.mass_scale)
    if mat_cfg.law not in ("jcfpm", "cohfrict"):
        raise ConfigError(f"indentation supports the jcfpm and cohfrict laws (tensile/shear "
                          f"crack split), got {mat_cfg.law!r}")
    layout = cfg.layout()
    keep = (layout.label != INTERCOLUMNAR) & ~column_pores(layout.label, cfg.column_porosity,
                                                            cfg.packing_seed)  # empty gaps
    xz, r, label = layout.positions_m[keep], layout.radii_m[keep], layout.label[keep]
    O.reset()
    mat = bm.make_material(mat_cfg)
    spheres = np.column_stack([xz[:, 0], np.zeros(len(r)), xz[:, 1], r])
    ids = bm.add_spheres(spheres, mat)
    z_bottom = -cfg.substrate_thickness_m
    fixed = xz[:, 1] - r < z_bottom + 0.5 * cfg.radius_m
    for i, f in zip(ids, fixed):
        O.bodies[i].state.blockedDOFs = "xyzXYZ" if f else "yXZ"
    O.engines = bm.engines(mat_cfg)
    if mat_cfg.law == "jcfpm":
        law = bm._labelled("bonded_law")
        law.recordCracks, law.Key = True, "indentation"  # cracks_indentation.txt in the cwd
    stats = bm.create_bonds(mat_cfg)
    is_sub = {i: lab == SUBSTRATE for i, lab in zip(ids, label)}
    bond_class, pos0 = {}, {}
    for it in O.interactions:
        if not it.isReal or not bm._is_bond(it.phys, mat_cfg.law):
            continue
        a, b = is_sub[it.id1], is_sub[it.id2]
        if a and b:
            cls = SUBSTRATE_BOND
            it.phys.kn *= cfg.substrate_stiffness_factor
            it.phys.ks *= cfg.substrate_stiffness_factor
            weaken_bond(it.phys, mat_cfg.law, cfg.substrate_strength_factor)
        elif a or b:
            cls = INTERFACE
            weaken_bond(it.phys, mat_cfg.law, cfg.interface_strength_factor)
        else:
            cls = COATING
            if cfg.column_strength_factor != 1.0:
                weaken_bond(it.phys, mat_cfg.law, cfg.column_strength_factor)
        key = (it.id1, it.id2)
        bond_class[key] = cls
        p1, p2 = O.bodies[it.id1].state.pos, O.bodies[it.id2].state.pos
        pos0[key] = (0.5 * (p1[0] + p2[0]), 0.5 * (p1[2] + p2[2]))
    if mat_cfg.law == "cohfrict":
        bm._TRACKER = bm.BondTracker()  # tensile/shear split from the bonds as modified
    # the indenter, after bonding (its contacts are never cohesive)
    R = cfg.indenter_radius_m
    mass_factor = indenter_mass_factor(r, R) if cfg.indenter_mass == "plane_strain" else 1.0
    ind_mat = O.materials.append(tool_material(
        replace(mat_cfg, density_kg_m3=cfg.indenter_density_kg_m3 * cfg.mass_scale * mass_factor),
        cfg.indenter_young_factor, math.tan(math.radians(mat_cfg.friction_deg))))
    top = float(np.max(xz[:, 1] + r))
    ind = O.bodies.append(utils.sphere((cfg.width_m / 2, 0.0, top + R + 0.2 * cfg.radius_m), R,
                                       material=ind_mat))
    b = O.bodies[ind]
    if cfg.mode == "quasistatic":
        b.state.blockedDOFs = "xyzXYZ"
    else:
        b.state.blockedDOFs = "xyXYZ"
    b.state.vel = (0.0, 0.0, -cfg.speed_m_per_s)
    dt_limit = bm.stable_time_step()
    O.dt = cfg.dt_safety * dt_limit
    return {"ids": ids, "fixed": fixed, "label": label, "indenter": ind, "top_m": top,
            "bond_class": bond_class, "bond_pos0": pos0, "bond_stats": stats,
            "dt_limit_s": dt_limit, "material": mat_cfg, "layout": layout,
            "indenter_mass_kg": float(b.state.mass), "sheet_thickness_m": sheet_thickness_m(r),
            "column_fraction_image": float(layout.column_fraction_by_area())}


def read_cracks(path: Path, bond_pos0: dict, bond_class: dict) -> np.ndarray:
    """Cracks recorded by JCFpm (``recordCracks``): rows (x, z, bond class, type).

    Type 1 tensile, 2 shear, as JCFpm decides it (its Mohr–Coulomb check comes first:
    where c/tan φ < σ_t a bond pulled apart is labelled shear).  The bond class
    (coating, interface, substrate) is that of the bond whose initial midpoint is
    nearest to the crack position.
    """
    from scipy.spatial import cKDTree

    if not path.is_file():
        return np.zeros((0, 4))
    data = np.loadtxt(path, skiprows=1, ndmin=2)
    if data.size == 0:
        return np.zeros((0, 4))
    keys = list(bond_pos0)
    tree = cKDTree(np.array([bond_pos0[k] for k in keys]))
    _, nearest = tree.query(data[:, [2, 4]])
    cls = np.array([bond_class[keys[n]] for n in nearest], float)
    return np.column_stack([data[:, 2], data[:, 4], cls, data[:, 5]])


def tracked_cracks(tracker, bond_pos0: dict, bond_class: dict) -> np.ndarray:
    """Cracks of a CohFrict scene from bonded_material's tracker: rows (x, z, class, type).

    The tracker decides the type of each broken bond from its last recorded tensile
    and shear utilisation (:class:`yade_scripts.bonded_material.BondTracker`); the
    positions are the bonds' initial midpoints.
    """
    tracker.update()
    rows = [(*bond_pos0[k], bond_class[k], 1 if kind == "tensile" else 2)
            for k, kind in tracker.broken.items()]
    return np.array(rows, dtype=float).reshape(-1, 4)


def run(cfg: IndentationConfig, workdir: str | Path,
        progress: Callable[[float, str], None] | None = None) -> dict[str, object]:
    """Indent (or impact); returns the histories, crack list, stress and densification."""
    from yade import O

    from yade_scripts import bonded_material as bm
    from yade_scripts.cutting import _stresses

    import os

    workdir = Path(workdir).resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    cwd = os.getcwd()
    os.chdir(workdir)  # JCFpm writes its crack file into the working directory
    try:
        return _run(cfg, workdir, progress)
    finally:
        os.chdir(cwd)


def _xz(ids) -> np.ndarray:
    """Current (x, z) of the bodies ``ids``, m, as (n, 2)."""
    from yade import O

    return np.array([[O.bodies[i].state.pos[0], O.bodies[i].state.pos[2]] for i in ids])


def _run(cfg: IndentationConfig, workdir: Path,
         progress: Callable[[float, str], None] | None) -> dict[str, object]:
    from yade import O

    from yade_scripts import bonded_material as bm
    from yade_scripts.cutting import _stresses

    t_wall, t_cpu = time.perf_counter(), time.process_time()
    scene = build(cfg)
    ids, ind, top = scene["ids"], scene["indenter"], scene["top_m"]
    R = cfg.indenter_radius_m
    z0 = O.bodies[ind].state.pos[2]
    gap = z0 - R - top
    if cfg.mode == "quasistatic":
        duration = (gap + cfg.max_depth_m) / cfg.speed_m_per_s
    else:
        duration = cfg.impact_duration_s
    n_steps = int(math.ceil(duration / O.dt))
    every = max(1, n_steps // cfg.samples)
    xz0 = _xz(ids)
    rad = np.array([O.bodies[i].shape.radius for i in ids])
    from geometry.microstructure import SUBSTRATE

    coat = np.asarray(scene["label"]) != SUBSTRATE
    coat_ids = [i for i, c in zip(ids, coat) if c]
    coat_rad = rad[coat]
    crushed = np.zeros(len(coat_ids), bool)
    rec = {k: [] for k in ("t_s", "depth_m", "force_N")}
    deepest, snap = -np.inf, None
    step = 0
    while step < n_steps:
        k = min(every, n_steps - step)
        O.run(k, True)
        step += k
        if cfg.crush_stress_Pa > 0:
            bm.crush_discs(coat_ids, coat_rad, crushed, cfg.crush_stress_Pa, cfg.crush_porosity)
        depth = top - (O.bodies[ind].state.pos[2] - R)
        fz = O.forces.f(ind)[2]
        if not np.isfinite(fz):
            raise bm.UnstableRun(f"NaN indenter force at step {O.iter}: lower dt_safety")
        rec["t_s"].append(O.time)
        rec["depth_m"].append(depth)
        rec["force_N"].append(fz)
        if scene["material"].law == "cohfrict":
            bm.bond_counts(cheap=True)  # the tracker records utilisations as bonds load
        if depth > deepest:
            deepest = depth
            snap = step
            xz_deep = _xz(ids)
            z_ind_deep = O.bodies[ind].state.pos[2]
            if cfg.mode == "impact":  # the stress maps are of the deepest point, not the rebound
                s1, vm = _stresses(ids)
        if len(rec["t_s"]) % 20 == 0:
            bm.check_stable(ids, np.array([-1.0] * 3), np.array([1.0] * 3), 0.0,
                            dt_limit_s=scene["dt_limit_s"])
            if progress:
                progress(step / n_steps, f"depth {depth * 1e6:.1f} µm")
        if cfg.mode == "impact" and depth < -0.5 * cfg.radius_m and len(rec["t_s"]) > 10 \
                and max(rec["depth_m"]) > 0:
            break  # rebounded off the surface
    if cfg.mode == "quasistatic":  # the deepest point is the end of the stroke
        s1, vm = _stresses(ids)
    # after the rebound (impacts) or at the end of the stroke (quasi-static, where it is
    # the deepest point): what stays densified once the ball has left is compaction
    xz_end = _xz(ids)
    if scene["material"].law == "jcfpm":
        cracks = read_cracks(workdir / "cracks_indentation.txt", scene["bond_pos0"],
                             scene["bond_class"])
    else:
        cracks = tracked_cracks(bm._TRACKER, scene["bond_pos0"], scene["bond_class"])
    n_int = sum(1 for c in scene["bond_class"].values() if c == INTERFACE)
    broken_int = int(np.sum(cracks[:, 2] == INTERFACE)) if cracks.size else 0
    cell = 4 * cfg.radius_m
    xe = np.arange(0.0, cfg.width_m + cell, cell)
    ze = np.arange(0.0, cfg.top_coat_thickness_m + cell, cell)
    phi0 = area_fraction_grid(xz0, rad, xe, ze)
    phi1 = area_fraction_grid(xz_deep, rad, xe, ze)
    dens = (phi1 - phi0) > cfg.densified_threshold
    phi_end = area_fraction_grid(xz_end, rad, xe, ze)
    dens_end = (phi_end - phi0) > cfg.densified_threshold
    under = contact_zone(xe, ze, cfg.width_m / 2, top, R, deepest)
    # compaction, Lagrangian: the area lost by the coating's material under the contact
    zone = ((cfg.width_m / 2, top), contact_zone_radius_m(R, deepest, cell))
    edge = material_edge_m(cfg.radius_m)
    comp_deep = material_area_change_m2(xz0[coat], xz_deep[coat], *zone, edge)
    tri_end, a0_end, d_end = triangle_area_change(xz0[coat], xz_end[coat], edge)
    comp_end = zone_area_change_m2(xz0[coat], tri_end, a0_end, d_end, *zone)
    coat_cracks = cracks[cracks[:, 2] == COATING] if cracks.size else cracks
    max_crack_depth = float(top - coat_cracks[:, 1].min()) if len(coat_cracks) else 0.0
    cracked_cells = 0
    if len(coat_cracks):
        h, _, _ = np.histogram2d(coat_cracks[:, 0], coat_cracks[:, 1], bins=[xe, ze])
        cracked_cells = int((h > 0).sum())
    delaminated = broken_int * cfg.width_m / max(n_int, 1)
    itf_keys = [k for k, c in scene["bond_class"].items() if c == INTERFACE]
    itf_xz = np.array([scene["bond_pos0"][k] for k in itf_keys]).reshape(-1, 2)
    itf_broken = np.zeros(len(itf_keys), bool)
    if broken_int and len(itf_keys):
        from scipy.spatial import cKDTree

        _, hit = cKDTree(itf_xz).query(cracks[cracks[:, 2] == INTERFACE][:, :2])
        itf_broken[hit] = True
    debond = longest_debond_m(itf_xz[:, 0], itf_broken)
    out = {k: np.asarray(v) for k, v in rec.items()}
    out.update({
        "cracks": cracks, "xz0_m": xz0, "xz_deepest_m": xz_deep, "xz_end_m": xz_end, "radii_m": rad,
        "sigma_1_Pa": s1, "von_mises_Pa": vm, "phi0": phi0, "phi_deepest": phi1,
        "grid_x_m": xe, "grid_z_m": ze, "label": scene["label"],
        "n_particles": len(ids), "bonds": len(scene["bond_class"]),
        "interface_bonds": n_int, "broken_interface_bonds": broken_int,
        "delaminated_length_m": delaminated, "longest_debond_m": debond,
        "max_crack_depth_m": max_crack_depth,
        "crack_depth_90_m": crack_depth_quantile_m(coat_cracks[:, 1] if len(coat_cracks) else [], top),
        "densified_area_m2": float(dens.sum() * cell * cell),
        "densified_contact_area_m2": float((dens & under).sum() * cell * cell),
        "phi_end": phi_end,
        "residual_densified_area_m2": float(dens_end.sum() * cell * cell),
        "residual_densified_contact_area_m2": float((dens_end & under).sum() * cell * cell),
        "cracked_area_m2": float(cracked_cells * cell * cell),
        "compaction_zone_area_m2": comp_end["area0"],
        "compaction_deepest_m2": -comp_deep["change"], "compaction_end_m2": -comp_end["change"],
        "compaction_noise_m2": comp_end["noise"],
        "crushed_discs": int(crushed.sum()), "crushed_xz0_m": xz0[coat][crushed],  # where they started
        "max_depth_m": float(deepest), "max_force_N": float(np.max(out["force_N"])),
        "column_fraction_image": scene["column_fraction_image"],
        "dt_s": O.dt, "steps": O.iter, "engine_wall_s": time.perf_counter() - t_wall,
        # CPU time of this process: the cost of the run whatever else the machine ran
        "engine_cpu_s": time.process_time() - t_cpu,
        "bond_counts": bm.bond_counts(cheap=True), "material": scene["material"],
        # physical (unscaled) mass of the ball and, for impacts, its kinetic energy per unit
        # thickness of the plane-strain slab the sheet stands for
        "indenter_mass_kg": scene["indenter_mass_kg"] / cfg.mass_scale,
        "sheet_thickness_m": scene["sheet_thickness_m"],
        "impact_energy_J_per_m": (0.5 * scene["indenter_mass_kg"] / cfg.mass_scale
                                  * cfg.speed_m_per_s ** 2 / scene["sheet_thickness_m"]
                                  if cfg.mode == "impact" else 0.0),
    })
    write_paraview(workdir, xz0, xz_deep, rad, scene["label"], s1, vm, cracks,
                   (cfg.width_m / 2, z_ind_deep), R,
                   compaction_end=(xz_end[coat], tri_end, -d_end / a0_end))
    out["mode"] = damage_mode(crack_depth_m=out["crack_depth_90_m"], coat_m=cfg.top_coat_thickness_m,
                              coat_cracks=len(coat_cracks), compaction_m2=out["compaction_end_m2"],
                              compaction_noise_m2=out["compaction_noise_m2"],
                              zone_area_m2=out["compaction_zone_area_m2"], debond_m=debond,
                              d_particle_m=2 * cfg.radius_m)
    return out


def write_paraview(workdir: Path, xz0_m: np.ndarray, xz_deep_m: np.ndarray, radii_m: np.ndarray,
                   label: np.ndarray, sigma_1_Pa: np.ndarray, von_mises_Pa: np.ndarray,
                   cracks: np.ndarray, indenter_xz_m: tuple[float, float],
                   indenter_radius_m: float,
                   compaction_end: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> list[Path]:
    """ParaView files (VTU point clouds in the x–z plane, y = 0), for Glyph by radius_m.

    ``particles_initial.vtu`` and ``particles_deepest.vtu`` (label: 1 column,
    2 substrate; σ₁, von Mises and displacement at the deepest point),
    ``cracks.vtu`` (broken bonds where they were: type 1 tensile, 2 shear; class 0
    coating, 1 interface, 2 substrate), ``indenter.vtu`` (the ball at the deepest
    point) and, given ``compaction_end`` = (positions at the end, triangles, share of
    its area each has lost) of the top coat's material triangles
    (:func:`triangle_area_change`), ``compaction_end.vtu`` with that share as cell data
    (negative: dilated).
    """
    import meshio

    def cloud(name: str, xz: np.ndarray, data: dict[str, np.ndarray]) -> Path:
        pts = np.column_stack([xz[:, 0], np.zeros(len(xz)), xz[:, 1]]) if len(xz) else \
            np.zeros((0, 3))
        path = workdir / name
        meshio.write(path, meshio.Mesh(pts, [("vertex", np.arange(len(pts))[:, None])],
                                       point_data={k: np.asarray(v, float) for k, v in
                                                   data.items()}))
        return path

    lab = np.asarray(label, float)
    disp = np.column_stack([xz_deep_m[:, 0] - xz0_m[:, 0], np.zeros(len(xz0_m)),
                            xz_deep_m[:, 1] - xz0_m[:, 1]])
    cr = cracks if cracks.size else np.zeros((0, 4))
    out = []
    if compaction_end is not None:
        e, tri, lost = compaction_end
        path = workdir / "compaction_end.vtu"
        meshio.write(path, meshio.Mesh(np.column_stack([e[:, 0], np.zeros(len(e)), e[:, 1]]),
                                       [("triangle", tri)], cell_data={"area_lost_fraction": [lost]}))
        out.append(path)
    return out + [
        cloud("particles_initial.vtu", xz0_m, {"radius_m": radii_m, "label": lab}),
        cloud("particles_deepest.vtu", xz_deep_m, {"radius_m": radii_m, "label": lab,
                                                    "sigma_1_Pa": sigma_1_Pa,
                                                    "von_mises_Pa": von_mises_Pa,
                                                    "displacement_m": disp}),
        cloud("cracks.vtu", cr[:, :2], {"type": cr[:, 3], "bond_class": cr[:, 2]}),
        cloud("indenter.vtu", np.array([indenter_xz_m]), {"radius_m": [indenter_radius_m]}),
    ]


if __name__ == "__main__":  # in a YADE session: the quick-sized scene, ready to O.run()
    info = build(quick_config())
    print(f"indentation: {len(info['ids'])} particles, {len(info['bond_class'])} bonds; "
          "O.run() moves the ball down")
