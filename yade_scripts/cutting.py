"""Orthogonal cutting of a columnar EB-PVD coating by a rigid wedge (YADE), SPEC §2.

Scene
-----
* Coating: ``nx`` x ``ny`` square columns (SPEC: 8 x 6 of 50 x 50 x 150 µm) from
  :func:`geometry.dem_columns.columnar_layer`, bonded with the bonded-particle
  material of :mod:`yade_scripts.bonded_material` (JCFpm), parameters read from
  ``calibration/params/<params>.json`` (``params=""`` uses the SPEC starting
  values, flagged as uncalibrated).
* Interface between columns (a modelling choice, ``interface``):
  ``"none"`` – no bonds across column faces (EB-PVD columns are separated by
  intercolumnar gaps; touching columns still carry compression and friction);
  ``"weak"`` – bonds across faces with strengths scaled by ``interface_factor``;
  ``"full"`` – bonded as the column interiors (a monolithic block).
* Sides across y (the reduced models of ``studies/ch6_fidelity.py``): free (the SPEC
  block), ``side_walls`` (frictionless walls: mirror planes, no bond across them) or
  ``periodic_y`` (YADE's periodic cell with the period ``ny`` x column width: the row's
  y faces are bonded to their images by interface bonds, as rows of the full model are
  to each other; the tool is then a band of strips, :func:`tool_strips`).
* Bottom fixed: particles whose centre lies below ``fixed_layer_m``.
* Tool: the wedge of :mod:`geometry.tool` (rake, clearance, edge radius), written
  as STL and imported with ``ymport.stl``, moving along -x at ``speed_m_per_s``
  with its lowest point ``depth_m`` below the coating top.  Tool material: JCFpm
  without cohesion, contact modulus ``tool_young_factor`` x the coating's, Coulomb
  friction ``tool_friction``.  Tool contacts are created after the bonding step,
  so they are never cohesive.

Outputs (:func:`run`): time series of tool force F_x, F_z and broken bonds
(tensile, shear); the chips at the end (connected clusters of still-bonded
particles not connected to the fixed base); ParaView files (particles with
column id, broken bonds, first principal and von Mises stress, chip id; the
tool) every ``vtk_every_m`` of travel.

Stability: the time step is ``dt_safety`` x the stable step of the bonded
stiffnesses; NaN, particles leaving the domain or a step above the limit stop
the run with :class:`~yade_scripts.bonded_material.UnstableRun`.

Open in a session: ``bin/yade yade_scripts/cutting.py`` (quick-sized scene).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from tbcrun.config import Config, ConfigError, param
from yade_scripts._columnar import ColumnarScene

INTERFACES = ("none", "weak", "full")

# Stability of the explicit step, measured on this scene (benchmarks/dem_time_step.py, the
# calibrated CohFrict material with bond moments, the tool in contact, 2 m/s, 25 µm): the
# largest multiple of the estimate sqrt(m/Σk) of bonded_material.stable_time_step (over
# the particles, tool contacts included) at which the cut ran stable; the next factor of
# the sweep failed by energy growth.  benchmarks/results/dem_time_step-*.json.
# Measured 2026-12-18 (Intel Xeon VM, dem_time_step-20261218T143543Z.json), tool x1 and x10
# alike: stable up to 2.4, energy growth at 2.8 within 281 steps, before the tool touches
# (the bonded material itself: the bond moments' rotational stiffness is not in the
# estimate).  At 2.4 the run already breaks 35 % more bonds than at 0.3-2.0 (1600 against
# 1200 +- 50): the edge of stability.  The margin of 2 puts the step where peak F_x and the
# broken bonds match those at 0.3 within the sweep's scatter.  The tool's contacts never
# lower the estimate (the particle with the smallest step is never one the tool touches).
DT_FACTOR_LIMIT = 2.4
DT_MARGIN = 2.0             # safety margin below the measured limit
DT_SAFETY_MAX = DT_FACTOR_LIMIT / DT_MARGIN   # the largest dt_safety a run accepts
ENERGY_GROWTH_LIMIT = 1.5   # kinetic energy above this x the tool's work: a blow-up


@dataclass(frozen=True)
class CuttingConfig(ColumnarScene, Config):
    # coating
    nx: int = param(8, doc="columns along the cutting direction x", ge=1, le=50)
    ny: int = param(6, doc="columns across (y)", ge=1, le=50)
    column_width_m: float = param(50e-6, unit="m", doc="column width", gt=0.0)
    height_m: float = param(150e-6, unit="m", doc="coating thickness", gt=0.0)
    radius_m: float = param(5e-6, unit="m", doc="mean particle radius", gt=0.0)
    packing_seed: int = param(0, doc="seed of the packing", ge=0)
    solid_fraction: float = param(0.55, doc="target solid fraction of each column", gt=0.1,
                                  lt=0.64)
    params: str = param("tbc", doc="calibration/params/<name>.json; empty: SPEC start values")
    interface: str = param("none", doc="bonds across column faces", choices=INTERFACES)
    interface_factor: float = param(0.1, doc="strength factor of 'weak' interface bonds",
                                    gt=0.0, le=1.0)
    damping: float = param(0.05, doc="YADE local damping during cutting", ge=0.0, lt=1.0)
    mass_scale: float = param(1.0, doc="density scaling (dt grows as its square root)",
                              ge=1.0, le=1e4)
    fixed_layer_m: float = param(5e-6, unit="m", doc="particles with centre below are fixed",
                                 ge=0.0)
    # tool and cut
    rake_deg: float = param(0.0, unit="deg", doc="rake angle", gt=-60.0, lt=60.0)
    clearance_deg: float = param(10.0, unit="deg", doc="clearance angle", ge=0.0, lt=60.0)
    edge_radius_m: float = param(0.0, unit="m", doc="cutting-edge radius", ge=0.0)
    depth_m: float = param(25e-6, unit="m", doc="depth of cut", gt=0.0)
    speed_m_per_s: float = param(2.0, unit="m/s", doc="cutting speed along -x", gt=0.0,
                                 le=100.0)
    travel_m: float = param(200e-6, unit="m", doc="tool travel after first contact", gt=0.0)
    tool_young_factor: float = param(10.0, doc="tool contact modulus / coating's", gt=0.0)
    tool_friction: float = param(0.2, doc="tool-coating Coulomb friction", ge=0.0, le=2.0)
    # numerics and output
    # 1.2 = DT_SAFETY_MAX: over 3 packings it gave peak F_x 0.202 +- 0.047 N and 1072 +- 149
    # broken bonds against 0.213 +- 0.042 N and 1053 +- 226 at the old 0.3, in a quarter of
    # the steps (benchmarks/results/dem_time_step-20261218T150028Z.json)
    dt_safety: float = param(1.2, doc="time step / stiffness estimate sqrt(m/Σk); runs refuse "
                             "more than DT_SAFETY_MAX (measured)", gt=0.0, le=3.0)
    samples_per_m: float = param(2e6, unit="1/m", doc="force samples per metre of travel",
                                 gt=0.0)
    vtk_every_m: float = param(50e-6, unit="m", doc="ParaView frame every this travel; 0: none",
                               ge=0.0)
    fine_chip_max_particles: int = param(5, doc="chips up to this size are 'fine'", ge=1)
    side_walls: bool = param(False, doc="frictionless walls on the y faces: a mirror plane each "
                             "side, so a row of ny columns stands for the inside of a wide "
                             "cut (the reduced model's slab)", record_default=False)
    periodic_y: bool = param(False, doc="periodic across y with the period ny x column width: "
                             "the row's y faces are bonded to their own images (interface "
                             "bonds, as between rows of the full model), so a row of ny columns "
                             "is a slice of an infinitely wide cut that keeps the traction "
                             "between rows; the tool is a band of strips without ends",
                             record_default=False)
    end_wall: bool = param(False, doc="a frictionless wall on the leading x face (the end the "
                           "tool moves towards): the coating goes on beyond the modelled length, "
                           "so the layer ahead is supported instead of free", record_default=False)
    # the engine: YADE (this module) or the LAMMPS bpm/rotational deck of
    # lammps_inputs/bpm_cutting.py, the bonded cross-check and the way past one machine
    engine: str = param("yade", doc="the engine that runs the cut (ch6's execute dispatches)",
                        choices=("yade", "lammps"), record_default=False)
    lammps_ranks: int = param(1, doc="MPI ranks of a LAMMPS run (mpiexec -n)", ge=1, le=4096,
                              record_default=False)

    def inputs(self) -> dict:
        """The calibrated material this scene reads (part of the run's identity)."""
        from yade_scripts.params_file import params_input

        return params_input(self.params)

    def validate(self) -> None:
        if self.periodic_y and self.side_walls:
            raise ConfigError("CuttingConfig: periodic_y and side_walls exclude each other (a "
                              "periodic row has no y faces to put walls on); choose one")
        if self.depth_m >= self.height_m - self.fixed_layer_m:
            raise ConfigError(f"CuttingConfig.depth_m = {self.depth_m}: must be < height_m - "
                              f"fixed_layer_m = {self.height_m - self.fixed_layer_m} (the tool "
                              "would cut the fixed base)")

    # -- derived ----------------------------------------------------------------
    def material(self):
        """The bonded material: calibrated file, or the SPEC starting values."""
        from yade_scripts.bonded_material import MaterialConfig
        from tbcrun.config import replace

        if self.params:
            from yade_scripts.params_file import load_params

            mat = load_params(self.params).material
        else:
            mat = MaterialConfig(law="jcfpm", radius_m=self.radius_m, bonding_range=1.5,
                                 stiffness_ratio=1.0 / 3.0, block_rotations=False)
        # the material's dt_safety only sets the step of the bonding pass; build() sets the
        # scene's step from self.dt_safety (which the stability sweep takes past 0.8)
        return replace(mat, damping=self.damping,
                       density_kg_m3=mat.density_kg_m3 * self.mass_scale,
                       dt_safety=min(self.dt_safety, 0.8))

    def tool_spec(self):
        h = max(1.5 * self.depth_m + 4 * self.radius_m, 40e-6)
        # periodic across y the tool spans exactly the period; otherwise 3 radii each side
        margin = 0.0 if self.periodic_y else 3 * self.radius_m
        return self.wedge(height_m=h, length_m=0.8 * h, width_margin_m=margin,
                          edge_radius_m=self.edge_radius_m)

    @property
    def column_period_s(self) -> float:
        """Column width / speed: the period a column-by-column fracture would show."""
        return self.column_width_m / self.speed_m_per_s


def quick_config(**over) -> CuttingConfig:
    """A small scene (3 x 1 columns, 60 µm tall) for tests, demo and the YADE session."""
    base = dict(nx=3, ny=1, height_m=60e-6, depth_m=15e-6, travel_m=60e-6, params="",
                solid_fraction=0.52,
                vtk_every_m=30e-6)
    base.update(over)
    return CuttingConfig(**base)


# ------------------------------------------------------------------------ chips
def find_chips(n: int, bonds: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Chip id per particle (-1: still part of the coating) from the intact bonds.

    The coating is every particle connected through intact bonds to the fixed
    base; each other connected cluster is one chip (a single detached particle
    is a chip of size 1).  ``bonds``: (M, 2) particle indices, ``fixed``: bool (n,).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if bonds.size:
        g = coo_matrix((np.ones(len(bonds)), (bonds[:, 0], bonds[:, 1])), shape=(n, n))
    else:
        g = coo_matrix((n, n))
    _, label = connected_components(g, directed=False)
    base_labels = np.unique(label[fixed])
    chip = np.full(n, -1, dtype=int)
    free = ~np.isin(label, base_labels)
    _, chip[free] = np.unique(label[free], return_inverse=True)
    return chip


def chip_statistics(chip: np.ndarray, mass_kg: np.ndarray, fine_max: int) -> dict[str, object]:
    """Sizes (particles and mass) of the chips, and the fine/chunk split of removed mass."""
    ids = chip[chip >= 0]
    if ids.size == 0:
        return {"n_chips": 0, "removed_mass_kg": 0.0, "fine_mass_share": 0.0,
                "chunk_mass_share": 0.0, "sizes_particles": [], "sizes_mass_kg": []}
    sizes = np.bincount(ids)
    masses = np.bincount(ids, weights=mass_kg[chip >= 0])
    fine = sizes <= fine_max
    total = float(masses.sum())
    return {"n_chips": int(sizes.size), "removed_mass_kg": total,
            "fine_mass_share": float(masses[fine].sum() / total),
            "chunk_mass_share": float(masses[~fine].sum() / total),
            "largest_chip_particles": int(sizes.max()),
            "sizes_particles": sizes.tolist(), "sizes_mass_kg": masses.tolist()}


def failure_mode(chunk_mass_share: float, tensile_share: float) -> str:
    """Failure mode by a documented rule on the removed mass and the crack type.

    brittle: chunk chips (> ``fine_chip_max_particles`` bonded particles) carry more
    than 60 % of the removed mass; ductile: less than 20 % and most broken bonds
    failed in shear (tensile share < 0.5), i.e. material flows off the rake face
    as fine debris; mixed otherwise.  Thresholds are inputs to the fracture map's
    mixed band, not fitted values.
    """
    if chunk_mass_share > 0.6:
        return "brittle"
    if chunk_mass_share < 0.2 and tensile_share < 0.5:
        return "ductile"
    return "mixed"


# ------------------------------------------------------------------------ scene
def weaken_bond(phys, law: str, factor: float) -> None:
    """Scale a bond's strengths by ``factor`` (JCFpm: force limits; CohFrict: adhesions)."""
    if law == "jcfpm":
        phys.FnMax *= factor
        phys.FsMax *= factor
    else:
        phys.normalAdhesion *= factor
        phys.shearAdhesion *= factor


def tool_material(mat_cfg, young_factor: float, friction: float):
    """A rigid tool's material for the bonded law: stiffer, cohesionless, Coulomb friction."""
    from yade.wrapper import CohFrictMat, JCFpmMat

    common = dict(young=mat_cfg.young_Pa * young_factor, poisson=mat_cfg.stiffness_ratio,
                  frictionAngle=math.atan(friction), density=mat_cfg.density_kg_m3, label="tool")
    if mat_cfg.law == "jcfpm":
        return JCFpmMat(tensileStrength=0.0, cohesion=0.0, **common)
    return CohFrictMat(isCohesive=False, momentRotationLaw=False, normalCohesion=0.0,
                       shearCohesion=0.0, **common)


def side_walls(cfg: CuttingConfig, layer, mat_cfg) -> list[int]:
    """Fixed frictionless walls (two facets each) on the layer's y faces (``side_walls``) and
    on its leading x face (``end_wall``); returns their ids.

    A frictionless wall is the boundary condition of a mirror plane (no normal
    displacement, no shear traction): a row of columns between two of them is a slice of
    a cut that is wide against the row, but one whose rows slide past each other freely: no
    bond crosses a wall.  ``periodic_y`` (:func:`periodic_cell`) keeps those bonds instead.
    The walls' contact modulus is ``tool_young_factor`` x the coating's: a
    sphere against its mirror image has the normal stiffness 2 E R, and the facet contact
    of CohFrict gives 4 f E R / (2 f + 1) (1.90 E R for f = 10).  They reach from the
    fixed base to twice the layer's height, so that chips stay between them while they
    form; debris thrown higher leaves the slice, as it leaves a real cut.
    """
    from yade import O, utils

    lo, hi = layer.box_min_m, layer.box_max_m
    pad = 4.0 * cfg.column_width_m
    x0, x1, z0, z1 = lo[0] - pad, hi[0] + pad, lo[2], lo[2] + 2.0 * (hi[2] - lo[2])
    # at the outermost particle surfaces, so that no wall starts in contact with overlap
    y_lo = float(np.min(layer.positions_m[:, 1] - layer.radii_m))
    y_hi = float(np.max(layer.positions_m[:, 1] + layer.radii_m))
    wall_mat = O.materials.append(tool_material(mat_cfg, cfg.tool_young_factor, 0.0))
    quads = []
    if cfg.side_walls:
        quads += [((x0, y, z0), (x1, y, z0), (x1, y, z1), (x0, y, z1)) for y in (y_lo, y_hi)]
    if cfg.end_wall:
        # the leading face: the tool moves along -x, so the coating ahead ends at its smallest x
        x = float(np.min(layer.positions_m[:, 0] - layer.radii_m))
        ya, yb = y_lo - pad, y_hi + pad
        quads.append(((x, ya, z0), (x, yb, z0), (x, yb, z1), (x, ya, z1)))
    ids = []
    for a, b, c, d in quads:
        for tri in ((a, b, c), (a, c, d)):
            ids.append(O.bodies.append(utils.facet(tri, material=wall_mat, fixed=True)))
    return ids


# The periodic cell's extent along x and z, where the scene is not periodic: far beyond
# anything the run reaches (fragments leave the tool at up to 370 m/s, 37 mm in the 100 µs of
# a 200 µm stroke at 2 m/s), so that nothing meets its own image across x or z.
PERIODIC_FAR_M = 1.0


def tool_strips(cfg: CuttingConfig) -> int:
    """Strips of the periodic tool band: 4 per column width (12.5 µm at 50 µm), so that each
    facet spans a quarter of a column and less than half the period, as YADE's periodic
    collider demands.  A sphere over a seam between two coplanar facets touches the second
    one's edge only within sqrt(2 R δ) of the seam (δ its overlap with the face; 0.2 µm for
    δ = 1e-3 R at R = 5 µm), where the edge contact's overlap is smaller than the face's."""
    return 4 * cfg.ny


def periodic_cell(cfg: CuttingConfig, layer) -> None:
    """Make YADE's scene periodic across y with the row's width ``ny`` x column width.

    The columns of :mod:`geometry.dem_columns` are packed in boxes that tile [0, ny W] in y,
    so a particle at the row's +y face and one at its -y face are as far apart across the
    period boundary as two neighbouring columns' particles are across their gap.  Along x
    and z the cell reaches ``PERIODIC_FAR_M``: the scene is not periodic there in effect.
    """
    from yade import O

    period = period_y_of(cfg, layer)
    O.periodic = True
    O.cell.setBox(PERIODIC_FAR_M, period, PERIODIC_FAR_M)


def period_y_of(cfg: CuttingConfig, layer) -> float:
    """The period across y of a row periodic across y, ``ny`` x column width [m], checked
    against ``layer``: its column boxes must tile [0, period] in y (YADE's cell and LAMMPS's
    box, :mod:`lammps_inputs.bpm_cutting`, are that interval)."""
    period = cfg.ny * cfg.column_width_m
    lo, hi = layer.box_min_m, layer.box_max_m
    if abs(lo[1]) > 1e-12 or abs(hi[1] - period) > 1e-12 * max(period, 1.0):
        raise ConfigError(f"periodic_y: the layer spans y {lo[1]:.3e}..{hi[1]:.3e} m, not the "
                          f"period 0..{period:.3e} m")
    return period


def build(cfg: CuttingConfig, workdir: str | Path) -> dict[str, object]:
    """Create the scene in YADE's ``O``; returns ids and bookkeeping."""
    from yade import O, ymport
    from yade.wrapper import (Bo1_Facet_Aabb, Ig2_Facet_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom6D,
                              PyRunner)

    from geometry.mesh import write_mesh
    from geometry.tool import tool_band_mesh, tool_mesh
    from yade_scripts import bonded_material as bm

    mat_cfg = cfg.material()
    if mat_cfg.law not in ("jcfpm", "cohfrict"):
        raise ConfigError(f"cutting supports the jcfpm and cohfrict laws (tensile/shear crack "
                          f"split), got {mat_cfg.law!r}")
    O.reset()
    layer = cfg.layer()
    if cfg.periodic_y:
        periodic_cell(cfg, layer)
    mat = bm.make_material(mat_cfg)
    spheres = np.column_stack([layer.positions_m, layer.radii_m])
    ids = bm.add_spheres(spheres, mat, block_rotations=mat_cfg.block_rotations)
    fixed = layer.positions_m[:, 2] < cfg.fixed_layer_m
    for i, f in zip(ids, fixed):
        if f:
            O.bodies[i].state.blockedDOFs = "xyzXYZ"
    O.engines = bm.engines(mat_cfg)
    bond_stats = bm.create_bonds(mat_cfg)
    column = {i: int(c) for i, c in zip(ids, layer.column_id)}
    cross, changed = 0, 0
    # periodic across y: a bond to a particle's image in the next period crosses the row's y
    # face (the same column's, when ny = 1), an interface bond like those between rows
    wrapped: set[tuple[int, int]] = set()
    for it in list(O.interactions):
        if not it.isReal:
            continue
        if cfg.periodic_y and tuple(it.cellDist) != (0, 0, 0):
            wrapped.add((it.id1, it.id2))
        elif column[it.id1] == column[it.id2]:
            continue
        cross += 1
        if cfg.interface == "none":
            O.interactions.erase(it.id1, it.id2)
            changed += 1
        elif cfg.interface == "weak":
            weaken_bond(it.phys, mat_cfg.law, cfg.interface_factor)
            changed += 1
    if mat_cfg.law == "cohfrict":
        # CohFrict has no crack counter: restart bonded_material's tracker from the bonds
        # as they are after the interface choice, so that erased interface bonds are not
        # counted as broken
        bm._TRACKER = bm.BondTracker()
    # the tool, added after bonding so its contacts are never cohesive
    spec = cfg.tool_spec()
    mesh = tool_band_mesh(spec, tool_strips(cfg)) if cfg.periodic_y else tool_mesh(spec)
    stl = write_mesh(mesh, Path(workdir) / "tool.stl")
    tool_mat = O.materials.append(tool_material(mat_cfg, cfg.tool_young_factor,
                                                cfg.tool_friction))
    tool_ids = O.bodies.append(ymport.stl(str(stl), material=tool_mat))
    for i in tool_ids:
        O.bodies[i].state.vel = (-cfg.speed_m_per_s, 0, 0)
    wall_ids = side_walls(cfg, layer, mat_cfg) if cfg.side_walls or cfg.end_wall else []
    O.engines = O.engines + [PyRunner(iterPeriod=1, command=TOOL_WORK_COMMAND, label="tool_work")]
    collider = next(e for e in O.engines if "Collider" in type(e).__name__)
    loop = next(e for e in O.engines if type(e).__name__ == "InteractionLoop")
    collider.boundDispatcher.functors = list(collider.boundDispatcher.functors) + [Bo1_Facet_Aabb()]
    facet_ig2 = Ig2_Facet_Sphere_ScGeom6D() if mat_cfg.law == "cohfrict" else Ig2_Facet_Sphere_ScGeom()
    loop.geomDispatcher.functors = list(loop.geomDispatcher.functors) + [facet_ig2]
    dt_limit = bm.stable_time_step(ids)
    O.dt = cfg.dt_safety * dt_limit
    bond_stats = dict(bond_stats, bonds_after_interface=len(bm.bond_pairs()))
    return {"ids": ids, "tool_ids": list(tool_ids), "fixed": fixed, "layer": layer,
            "wall_ids": wall_ids, "wrapped_pairs": wrapped,
            "tool_spec": spec, "bond_stats": bond_stats, "cross_column_pairs": cross,
            "interface_changed": changed, "dt_limit_s": dt_limit, "material": mat_cfg}


def _stresses(ids: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """First principal (most tensile) and von Mises stress per particle [Pa].

    ``bodyStressTensors`` (Love–Weber, exact at equilibrium) uses a negative sign for
    compression in YADE; the most tensile principal stress is the largest eigenvalue.
    """
    from yade.utils import bodyStressTensors

    tens = bodyStressTensors()
    s = np.array([[[tens[i][a, b] for b in range(3)] for a in range(3)] for i in ids]).reshape(-1, 3, 3)
    s1 = np.linalg.eigvalsh(0.5 * (s + np.swapaxes(s, 1, 2)))[:, -1] if len(s) else np.zeros(0)
    dev = s - (np.trace(s, axis1=1, axis2=2) / 3.0)[:, None, None] * np.eye(3)
    vm = np.sqrt(1.5 * np.sum(dev * dev, axis=(1, 2)))
    return s1, vm


def write_frame(path_prefix: Path, ids: list[int], column_id: np.ndarray, chip: np.ndarray | None,
                tool_points_m: np.ndarray, tool_triangles: np.ndarray) -> None:
    """ParaView files: particles (VTU point cloud with fields) and the tool (VTU mesh)."""
    import meshio
    from yade import O

    from yade_scripts import bonded_material as bm

    pos = np.array([O.bodies[i].state.pos for i in ids])
    rad = np.array([O.bodies[i].shape.radius for i in ids])
    broken = bm.broken_bonds_per_body(ids)
    s1, vm = _stresses(ids)
    data = {"radius_m": rad, "column_id": column_id.astype(float), "broken_bonds": broken["broken"],
            "sigma_1_Pa": s1, "von_mises_Pa": vm}
    data.update({f"broken_{m}": broken[m] for m in ("tensile", "shear") if m in broken})
    if chip is not None:
        data["chip_id"] = chip.astype(float)
    meshio.write(f"{path_prefix}_particles.vtu",
                 meshio.Mesh(pos, [("vertex", np.arange(len(ids))[:, None])], point_data=data))
    meshio.write(f"{path_prefix}_tool.vtu",
                 meshio.Mesh(tool_points_m, [("triangle", tool_triangles)]))


SITES = ("column", "x_face", "y_face")


def broken_by_site(initial: Iterable[tuple[int, int]], broken: dict[tuple[int, int], str],
                   column_of: dict[int, int], nx: int,
                   wrapped: Iterable[tuple[int, int]] = ()) -> dict[str, dict[str, int]]:
    """Bonds and broken bonds (tensile, shear) by where they sit: inside a ``column``, across
    an ``x_face`` (two columns of one row along x) or a ``y_face`` (two rows).

    ``initial``: the bonded pairs of body ids at the start; ``broken``: pair -> "tensile" |
    "shear" (the :class:`~yade_scripts.bonded_material.BondTracker`'s record);
    ``column_of``: body id -> column id = iy nx + ix (:mod:`geometry.dem_columns`).  The sites
    differ in kind: the faces are the intercolumnar gaps (the weak lateral bonds of
    ``interface="weak"``), the columns the coating itself; and a reduced model between side
    walls has fewer y faces per width than the full model (none in one row), so the sites are
    compared one by one (``studies/ch6_fidelity.py``).  ``wrapped``: pairs bonded across the
    period of a scene periodic across y (``periodic_y``), which sit on a y face whatever their
    columns (one row's column faces its own image when ny = 1)."""
    wrapped = {tuple(sorted(p)) for p in wrapped}

    def site(a: int, b: int) -> str:
        if (min(a, b), max(a, b)) in wrapped:
            return "y_face"
        ca, cb = column_of[a], column_of[b]
        if ca == cb:
            return "column"
        return "x_face" if ca // nx == cb // nx else "y_face"

    return _tally(initial, broken, site, {k: _counts() for k in SITES})


def broken_by_row(initial: Iterable[tuple[int, int]], broken: dict[tuple[int, int], str],
                  column_of: dict[int, int], nx: int, ny: int,
                  wrapped: Iterable[tuple[int, int]] = ()) -> list[dict[str, int]]:
    """Per row of columns (iy = 0 .. ny-1, the columns with ids iy nx .. iy nx + nx - 1): the
    bonds and broken bonds (tensile, shear) inside it, in its columns and on its x faces; the
    y faces between rows (and, periodic across y, those to an image) belong to no row.

    So that the rows along a free side face (iy = 0 and ny - 1 of a model with free sides)
    can be told from the inner rows, which stand for the inside of a wide cut."""
    wrapped = {tuple(sorted(p)) for p in wrapped}

    def row(a: int, b: int) -> int | None:
        ra, rb = column_of[a] // nx, column_of[b] // nx
        return ra if ra == rb and (min(a, b), max(a, b)) not in wrapped else None

    return _tally(initial, broken, row, [_counts() for _ in range(ny)])


def _counts() -> dict[str, int]:
    return {"bonds": 0, "tensile": 0, "shear": 0}


def _tally(initial, broken, key_of, out):
    """Count the bonds of ``initial`` and the breaks of ``broken`` (pair -> mode) into
    ``out[key_of(a, b)]``; a pair whose key is None is counted nowhere."""
    for a, b in initial:
        k = key_of(a, b)
        if k is not None:
            out[k]["bonds"] += 1
    for (a, b), mode in broken.items():
        k = key_of(a, b)
        if k is not None:
            out[k][mode] += 1
    return out


def particle_motion(ids: list[int]) -> tuple[float, float]:
    """Translational plus rotational kinetic energy [J] and the largest speed [m/s] of the
    bodies ``ids``, in one pass (YADE's ``State.inertia`` is the diagonal of the inertia
    tensor in the principal frame, isotropic for a sphere, so the sum does not depend on
    the frame)."""
    from yade import O

    e, v2_max = 0.0, 0.0
    for i in ids:
        st = O.bodies[i].state
        v, w, inertia = st.vel, st.angVel, st.inertia
        v2 = v.dot(v)
        v2_max = max(v2_max, v2)
        e += 0.5 * st.mass * v2 + 0.5 * (inertia[0] * w[0] ** 2 + inertia[1] * w[1] ** 2
                                         + inertia[2] * w[2] ** 2)
    return e, math.sqrt(v2_max)


# The tool's work summed every step (:func:`_add_tool_work`, a PyRunner of the scene): the samples
# of F_x every ``every`` steps miss a contact that begins and ends between two of them (a
# particle struck at 8 m/s leaves the tool within tens of steps), and the energy check must not
# read the kinetic energy it gave as energy created.
_TOOL_WORK = {"J": 0.0, "ids": (), "speed": 0.0}
TOOL_WORK_COMMAND = "from yade_scripts.cutting import _add_tool_work; _add_tool_work()"


def _add_tool_work() -> None:
    """W += v F_x dt: the tool moves at the constant speed v along -x, and F_x (on the tool,
    +x against the motion) is the force it overcomes; runs after NewtonIntegrator, whose
    force sync the sums read."""
    from yade import O

    fx = 0.0
    for i in _TOOL_WORK["ids"]:
        fx += O.forces.f(i)[0]
    _TOOL_WORK["J"] += _TOOL_WORK["speed"] * fx * O.dt


def check_energy(kinetic_J: float, work_in_J: float, floor_J: float, step: int,
                 v_max_m_per_s: float | None = None) -> None:
    """Energy balance of the cut: the tool's work on the coating ``work_in_J`` (∫F_x dx)
    is stored as elastic and kinetic energy or dissipated, so the kinetic energy can never
    exceed it; ``ENERGY_GROWTH_LIMIT`` times the work (plus ``floor_J`` for the start of
    the stroke) is the threshold of a run that creates energy, i.e. an unstable step.
    ``v_max_m_per_s``, the largest particle speed, is named in the message."""
    if kinetic_J > ENERGY_GROWTH_LIMIT * max(work_in_J, 0.0) + floor_J:
        from yade_scripts import bonded_material as bm

        raise bm.UnstableRun(
            f"energy growth at step {step}: kinetic energy {kinetic_J:.3e} J exceeds "
            f"{ENERGY_GROWTH_LIMIT:g} x the tool's work on the coating ({work_in_J:.3e} J), "
            "which no stable step can give"
            + (f" (fastest particle {v_max_m_per_s:.3g} m/s)" if v_max_m_per_s is not None else "")
            + ": lower dt_safety (or tool_young_factor)")


def check_time_step(dt_s: float, estimate_s: float, step: int) -> None:
    """Refuse a step above the measured limit ``DT_FACTOR_LIMIT`` x sqrt(m/Σk) (``estimate_s``:
    :func:`~yade_scripts.bonded_material.stable_time_step` over the particles, tool contacts
    included)."""
    if dt_s > DT_FACTOR_LIMIT * estimate_s:
        from yade_scripts import bonded_material as bm

        raise bm.UnstableRun(
            f"time step {dt_s:.3e} s at step {step} is {dt_s / estimate_s:.3f} x the stiffness "
            f"estimate sqrt(m/Σk) = {estimate_s:.3e} s, above the measured stable limit "
            f"{DT_FACTOR_LIMIT:g} x (benchmarks/dem_time_step.py): lower dt_safety to at most "
            f"{DT_SAFETY_MAX:g}")


def run(cfg: CuttingConfig, workdir: str | Path,
        progress: Callable[[float, str], None] | None = None, *,
        checkpoint_every_s: float = 0.0, resume_from: tuple | list = (),
        check_dt_limit: bool = True, log: Callable[[str], None] | None = None
        ) -> dict[str, object]:
    """Cut; returns the time series, chip statistics and bookkeeping (see module doc).

    ``checkpoint_every_s`` > 0 saves the scene and the loop's state to
    ``workdir/checkpoint`` every that many seconds of wall time (:mod:`yade_scripts.checkpoint`);
    ``resume_from`` are folders (newest first) to resume from a checkpoint found there, which
    must belong to ``cfg`` (another configuration's is refused).  ``check_dt_limit=False``
    switches off the time-step limit (for the stability sweep, which looks for the
    physical failure); the NaN, speed and energy checks stay on.
    """
    from yade import O

    from geometry.tool import tool_band_mesh, tool_mesh
    from yade_scripts import bonded_material as bm
    from yade_scripts import checkpoint as ck

    if cfg.engine != "yade":
        raise ConfigError(f"CuttingConfig.engine = {cfg.engine!r}: yade_scripts.cutting.run is the "
                          "YADE engine; the LAMMPS cut is lammps_inputs.bpm_cutting.cut")
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    say = log or (lambda msg: None)
    t_wall = time.perf_counter()
    if check_dt_limit and cfg.dt_safety > DT_SAFETY_MAX:
        raise bm.UnstableRun(
            f"CuttingConfig.dt_safety = {cfg.dt_safety:g} is above the largest safe factor "
            f"{DT_SAFETY_MAX:g} (measured stable limit {DT_FACTOR_LIMIT:g} x sqrt(m/Σk) with the "
            f"tool in contact, margin {DT_MARGIN:g}; benchmarks/dem_time_step.py): lower it")
    scene = build(cfg, workdir)
    ids, tool_ids, fixed = scene["ids"], scene["tool_ids"], scene["fixed"]
    layer = scene["layer"]
    mesh = (tool_band_mesh(scene["tool_spec"], tool_strips(cfg)) if cfg.periodic_y
            else tool_mesh(scene["tool_spec"]))
    gap = 1.5 * cfg.radius_m
    total_travel = gap + cfg.travel_m
    n_steps = int(math.ceil(total_travel / cfg.speed_m_per_s / O.dt))
    n_samples = max(10, int(cfg.samples_per_m * total_travel))
    every = max(1, n_steps // n_samples)
    vtk_every = (max(1, int(round(cfg.vtk_every_m / cfg.speed_m_per_s / O.dt)))
                 if cfg.vtk_every_m > 0 else 0)
    # YADE has no domain: debris thrown off by the tool flies freely.  A blow-up shows
    # as NaN or as kinetic energy the tool never put in (check_energy).  A fast particle is
    # not one by itself: with the leading face supported (end_wall) a fragment crushed under
    # the tool's flank leaves at 200-370 m/s, 100-185 x the tool speed, at the same
    # physical time whether dt is 1.2 or 0.6 sqrt(m/Σk) (measured 2026-12-18), i.e. a
    # physical event, not a numerical one.  A particle too fast to be physical holds more
    # kinetic energy than the tool has put in, which check_energy already refuses, so the
    # largest speed only goes into its message.
    box_min, box_max = layer.box_min_m - 1.0, layer.box_max_m + 1.0
    mass_total = float(sum(O.bodies[i].state.mass for i in ids))
    energy_floor_J = 0.5 * mass_total * (0.01 * cfg.speed_m_per_s) ** 2
    st = {"rec": {k: [] for k in ("t_s", "travel_m", "force_x_N", "force_z_N", "tensile",
                                  "shear")},
          "frames": 0, "step": 0, "work_in_J": 0.0, "kinetic_max_J": 0.0,
          "dt_ratio_max": O.dt / scene["dt_limit_s"], "n_steps": n_steps, "every": every}
    ckp = ck.LoopCheckpoints(cfg, workdir, checkpoint_every_s, say, t_start=t_wall)
    loaded = ckp.resume(resume_from, step_key="step")   # refuses another configuration's
    if loaded is not None:
        if (loaded["n_steps"], loaded["every"]) != (n_steps, every):
            raise ck.CheckpointMismatch(f"checkpoint: {loaded['n_steps']} steps sampled every "
                                        f"{loaded['every']}, this run {n_steps} / {every}")
        st = loaded
    rec = st["rec"]
    # the work summed every step, where the scene has its runner (a checkpoint written before
    # it was added has not: the sampled work alone then)
    per_step = any(getattr(e, "label", "") == "tool_work" for e in O.engines)
    st.setdefault("work_step_J", 0.0)
    _TOOL_WORK.update(J=st["work_step_J"], ids=tuple(tool_ids), speed=cfg.speed_m_per_s)

    def work_J() -> float:
        return max(st["work_in_J"], st["work_step_J"] if per_step else 0.0)

    while st["step"] < n_steps:
        k = min(every, n_steps - st["step"])
        O.run(k, True)
        st["step"] += k
        f = np.zeros(3)
        for i in tool_ids:
            f += np.array(O.forces.f(i))
        counts = bm.bond_counts(cheap=True)
        if rec["force_x_N"]:   # the tool's work on the coating, ∫F_x dx (trapezoid)
            st["work_in_J"] += 0.5 * (rec["force_x_N"][-1] + f[0]) * (
                cfg.speed_m_per_s * O.time - rec["travel_m"][-1])
        st["work_step_J"] = _TOOL_WORK["J"]
        rec["t_s"].append(O.time)
        rec["travel_m"].append(cfg.speed_m_per_s * O.time)
        rec["force_x_N"].append(f[0])
        rec["force_z_N"].append(f[2])
        rec["tensile"].append(counts["tensile"])
        rec["shear"].append(counts["shear"])
        if not np.isfinite(f).all():
            raise bm.UnstableRun(f"NaN tool force at step {O.iter}: lower dt_safety "
                                 f"(dt = {O.dt:.3e} s)")
        if len(rec["t_s"]) % 20 == 0:
            bm.check_stable(ids, box_min, box_max, 0.0)
            kinetic, v_max = particle_motion(ids)
            st["kinetic_max_J"] = max(st["kinetic_max_J"], kinetic)
            check_energy(kinetic, work_J(), energy_floor_J, O.iter, v_max)
            estimate = bm.stable_time_step(ids)
            st["dt_ratio_max"] = max(st["dt_ratio_max"], O.dt / estimate)
            if check_dt_limit:
                check_time_step(O.dt, estimate, O.iter)
            if progress:
                progress(st["step"] / n_steps, f"travel {rec['travel_m'][-1] * 1e6:.0f} µm")
        if vtk_every and (st["step"] // vtk_every) > st["frames"]:
            st["frames"] += 1
            shift = np.array([-cfg.speed_m_per_s * O.time, 0.0, 0.0])
            write_frame(workdir / f"frame_{st['frames']:03d}", ids, layer.column_id, None,
                        mesh.points_m + shift, mesh.triangles)
        if st["step"] < n_steps:
            ckp.maybe_save(st, st["step"])
    bm.check_stable(ids, box_min, box_max, 0.0)
    kinetic, v_max = particle_motion(ids)
    check_energy(kinetic, work_J(), energy_floor_J, O.iter, v_max)
    # chips: clusters of still-bonded particles not connected to the fixed base
    index = {b: k for k, b in enumerate(ids)}
    intact = bm.bond_pairs()
    pairs = np.array([(index[a], index[b]) for a, b in intact
                      if a in index and b in index], dtype=int).reshape(-1, 2)
    chip = find_chips(len(ids), pairs, fixed)
    mass = np.array([O.bodies[i].state.mass for i in ids]) / cfg.mass_scale
    chips = chip_statistics(chip, mass, cfg.fine_chip_max_particles)
    shift = np.array([-cfg.speed_m_per_s * O.time, 0.0, 0.0])
    write_frame(workdir / "final", ids, layer.column_id, chip, mesh.points_m + shift,
                mesh.triangles)
    out = {k: np.asarray(v) for k, v in rec.items()}
    out.update({
        "chips": chips, "n_particles": len(ids), "n_fixed": int(fixed.sum()),
        "bonds": scene["bond_stats"]["bonds_after_interface"],
        "bonds_created": scene["bond_stats"]["bonds"], "bonds_intact_end": len(intact),
        "bonds_per_particle": scene["bond_stats"]["bonds_per_particle"],
        "cross_column_pairs": scene["cross_column_pairs"], "dt_s": O.dt, "steps": O.iter,
        "dt_limit_s": scene["dt_limit_s"], "dt_ratio_max": st["dt_ratio_max"],
        "work_in_J": st["work_in_J"], "kinetic_end_J": kinetic,
        "work_step_J": st["work_step_J"] if per_step else float("nan"),
        "kinetic_max_J": max(st["kinetic_max_J"], kinetic),
        "first_contact_travel_m": gap,
        "engine_wall_s": ckp.wall_s(), "resumed_from_step": ckp.resumed_from_step,
        "checkpoints": ckp.count,
        "material": scene["material"],
    })
    if bm._TRACKER is not None:   # CohFrict: the tracker knows every broken pair
        column_of = {b: int(c) for b, c in zip(ids, layer.column_id)}
        out["broken_by_site"] = broken_by_site(bm._TRACKER.initial, bm._TRACKER.broken,
                                               column_of, cfg.nx, scene["wrapped_pairs"])
        out["broken_by_row"] = broken_by_row(bm._TRACKER.initial, bm._TRACKER.broken,
                                             column_of, cfg.nx, cfg.ny, scene["wrapped_pairs"])
    return out


if __name__ == "__main__":  # in a YADE session: the quick-sized scene, ready to O.run()
    import tempfile

    info = build(quick_config(), tempfile.mkdtemp(prefix="cutting_"))
    print(f"cutting: {len(info['ids'])} particles, {info['bond_stats']['bonds']} bonds; "
          "O.run() moves the tool along -x")
