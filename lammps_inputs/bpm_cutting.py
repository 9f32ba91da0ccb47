"""The cutting scene of SPEC §2 on LAMMPS bpm/rotational: the bonded cross-check of the YADE
cut (issue #26, item 4).

:func:`write_cutting` writes the deck of a :class:`yade_scripts.cutting.CuttingConfig` into a
run folder (data file, bond coefficients, ``cutting.in``, ``bpm.json``), never by hand;
:func:`run_cutting` runs it through :func:`lammps_inputs.runner.run_deck` (``ranks`` MPI
ranks) and :func:`read_cutting` reads it back into the quantities of
:func:`yade_scripts.cutting.run`: F_x, F_z and the broken bonds (tensile, shear) against
time, the tool's work, the chips.  The deck runs on its own: ``lmp -in cutting.in`` or
``mpiexec -n N lmp -in cutting.in`` in its folder.  Nothing here imports YADE or ``lammps``.

The same scene as YADE's, item by item:

* the coating: the seeded columnar layer of ``cfg.layer()`` (the same spheres), bonded by the
  CohFrict -> bpm/rotational mapping of :mod:`lammps_inputs.bpm` with the same bonding range;
  bonds across column faces follow ``cfg.interface`` (``"none"`` left out, ``"weak"`` both
  strengths x ``interface_factor`` as :func:`yade_scripts.cutting.weaken_bond`, ``"full"``
  kept);
* the fixed base: particles whose centre lies below ``fixed_layer_m`` (atom type 2) are not
  integrated, so they stay where they are, as YADE's blocked bodies;
* local damping ``cfg.damping`` (fix damping/cundall, YADE's law) on the free particles;
* the step: ``cfg.dt_safety`` x min sqrt(m / sum(Kr + Ks)), the YADE scene's rule;
* the stroke: the tool starts 1.5 radii clear of the layer and moves ``travel_m`` past
  first contact at ``speed_m_per_s`` along -x; forces sampled as YADE samples them.

What differs, said plainly: LAMMPS has no rigid facet body that a moving wedge can be made of
in the BPM setting, so the tool is a rigid set of spheres (atom type 3, radius half the
coating's, one every radius along each face of the wedge's section and across its width,
their centres one radius inside the faces so that their envelope is the wedge's surface)
moved by ``fix move``.  The envelope has ridges of 0.13 x that radius and rounds the tool's
corners (the sharp edge) to that radius, and a coating particle may touch two to four of
them at once, so the tool's contact is that many times stiffer than YADE's facet contact
(kn = 4 f E R / (2 f + 1), f = ``tool_young_factor``, used per sphere contact here).  The
YADE sweep of ``tool_young_factor`` (x1 against x10) changed no force beyond the packings'
scatter (``benchmarks/dem_time_step.py``).  The tool's force is the sum of the contact forces
on its spheres.  Side and end walls (``side_walls``, ``end_wall``) are frictionless
``fix wall/gran`` planes (:func:`_wall_lines`).  Periodic across y (``periodic_y``, the
production fidelity of ch6), the box is periodic in y with the period ``ny`` x column width,
the pairs bonded to an image one period away (:func:`lammps_inputs.bpm.bonded_pairs_across_y`,
YADE's periodic rule) are interface bonds as in YADE, and the tool's spheres tile the period
(:func:`tool_spheres` with ``periodic``).  There is no checkpoint (LAMMPS's restart files
would be the way).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lammps_inputs.bpm import (BONDS_DUMP, COEFFS, DATA, META, _bond_types, _local_dump,
                               _model_lines, _write_coeffs, _write_data, bond_coefficients,
                               bonded_pairs, bonded_pairs_across_y, broken_bonds, read_thermo,
                               record_commands, stable_time_step)
from tbcrun.config import ConfigError

CUT_DECK, CUT_LOG, FINAL_DUMP = "cutting.in", "cutting.log", "final.dump"
TOOL_RADIUS_FRACTION = 0.5   # tool sphere radius / coating particle radius


def tool_spheres(spec, radius_m: float, periodic: bool = False) -> np.ndarray:
    """Spheres (rows x, y, z, r) lining the wedge ``spec`` (:class:`geometry.tool.ToolSpec`):
    along the outline of its section (x, z), inset by ``radius_m`` so that their envelope is
    the wedge's surface, one every ``radius_m``, and across its width the same.  ``periodic``:
    the width is a period, which the spheres tile evenly (no inset at its ends, which the
    periodicity joins), so the tool has no ends."""
    from geometry.tool import section_outline

    poly = section_outline(spec)                       # counter-clockwise in (x, z)
    k = len(poly)
    # inset polygon: each edge moved inward (left of a counter-clockwise edge) by radius_m
    lines = []
    for i in range(k):
        a, b = poly[i], poly[(i + 1) % k]
        t = (b - a) / np.linalg.norm(b - a)
        n_in = np.array([-t[1], t[0]])
        lines.append((a + radius_m * n_in, t))
    inset = []
    for i in range(k):
        (p1, t1), (p2, t2) = lines[i - 1], lines[i]
        den = t1[0] * t2[1] - t1[1] * t2[0]
        if abs(den) < 1e-12:                           # collinear edges: keep the point
            inset.append(p2)
            continue
        s = ((p2[0] - p1[0]) * t2[1] - (p2[1] - p1[1]) * t2[0]) / den
        inset.append(p1 + s * t1)
    inset = np.asarray(inset)
    area = 0.5 * np.sum(inset[:, 0] * np.roll(inset[:, 1], -1) - np.roll(inset[:, 0], -1) * inset[:, 1])
    if area <= 0.0:
        raise ConfigError(f"tool too small for spheres of radius {radius_m:.3g} m: the inset "
                          "section vanishes")
    pts = []
    for i in range(k):
        a, b = inset[i], inset[(i + 1) % k]
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / radius_m)))
        pts += [a + (b - a) * j / n for j in range(n)]
    pts = np.asarray(pts)
    if periodic:
        ny = max(1, int(math.ceil(spec.width_m / radius_m)))
        ys = spec.y_center_m - 0.5 * spec.width_m + spec.width_m * (np.arange(ny) + 0.5) / ny
    else:
        ny = max(1, int(math.ceil((spec.width_m - 2 * radius_m) / radius_m)))
        ys = (spec.y_center_m - 0.5 * spec.width_m + radius_m
              + (spec.width_m - 2 * radius_m) * np.arange(ny + 1) / ny)
    xz = np.repeat(pts, len(ys), axis=0)
    y = np.tile(ys, len(pts))
    return np.column_stack([xz[:, 0], y, xz[:, 1], np.full(len(y), radius_m)])


def write_cutting(cfg, folder: str | Path, *,
                  tool_radius_fraction: float = TOOL_RADIUS_FRACTION) -> dict:
    """Write the cut of ``cfg`` (:class:`yade_scripts.cutting.CuttingConfig`) into ``folder``;
    returns the scene's facts (particles, bonds, tool spheres, dt, steps, sampling).
    ``tool_radius_fraction``: the tool's sphere radius over the coating's particle radius (the
    spheres' spacing, and so the envelope's ridges, scale with it)."""
    if not 0.05 <= tool_radius_fraction <= 1.0:
        raise ConfigError(f"tool_radius_fraction = {tool_radius_fraction}: between 0.05 and 1 "
                          "of the particle radius")
    m = cfg.material()
    if m.law != "cohfrict":
        raise ConfigError(f"CuttingConfig.params: the LAMMPS cut needs the calibrated CohFrict "
                          f"material (law {m.law!r} has no bpm mapping)")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    layer = cfg.layer()
    sph = np.column_stack([layer.positions_m, layer.radii_m])
    cid = np.asarray(layer.column_id)
    pairs = bonded_pairs(sph, m.bonding_range)
    cross = cid[pairs[:, 0]] != cid[pairs[:, 1]]
    period = _period(cfg, layer) if cfg.periodic_y else None
    if period is not None:
        # bonds to an image across the period sit on a y face: interface bonds (YADE's rule)
        wrapped = bonded_pairs_across_y(sph, m.bonding_range, period)
        pairs = np.vstack([pairs, wrapped])
        cross = np.concatenate([cross, np.ones(len(wrapped), bool)])
    if cfg.interface == "none":
        pairs, cross = pairs[~cross], cross[~cross]
    co = bond_coefficients(m, sph[pairs[:, 0], 3], sph[pairs[:, 1], 3])
    if cfg.interface == "weak":
        co.Fcr[cross] *= cfg.interface_factor
        co.Fcs[cross] *= cfg.interface_factor
    btype, type_table = _bond_types(co.table())
    dt = cfg.dt_safety * stable_time_step(sph, pairs, co, m.density_kg_m3)
    fixed = sph[:, 2] < cfg.fixed_layer_m
    spec = cfg.tool_spec()
    a = tool_radius_fraction * cfg.radius_m
    tool = tool_spheres(spec, a, periodic=period is not None)
    gap = 1.5 * cfg.radius_m
    total = gap + cfg.travel_m
    n_steps = int(math.ceil(total / cfg.speed_m_per_s / dt))
    n_samples = max(10, int(cfg.samples_per_m * total))
    every = max(1, n_steps // n_samples)
    bond_every = 4 * every
    # the run ends on a bond record, so that the last record holds the intact bonds
    n_steps = -(-n_steps // bond_every) * bond_every
    f = cfg.tool_young_factor
    kn_tool = 4.0 * f * m.young_Pa * cfg.radius_m / (2.0 * f + 1.0)
    sep = sph[pairs[:, 0], :3] - sph[pairs[:, 1], :3]
    if period is not None:            # the nearest image, as LAMMPS takes it
        sep[:, 1] -= period * np.round(sep[:, 1] / period)
    r0_max = float(np.max(np.linalg.norm(sep, axis=1)))
    facts = {"particles": int(len(sph)), "fixed": int(fixed.sum()), "tool_spheres": int(len(tool)),
             "tool_sphere_radius_m": a, "bonds": int(len(pairs)), "cross_column_bonds": int(cross.sum()),
             "bond_types": int(len(type_table)), "dt_s": dt, "steps": n_steps, "every": every,
             "bond_record_every": bond_every, "first_contact_travel_m": gap,
             "speed_m_per_s": cfg.speed_m_per_s, "tool_kn_N_per_m": kn_tool,
             "mass_scale": cfg.mass_scale, "density_kg_m3": m.density_kg_m3, "mode": "cutting",
             "period_y_m": period, "wrapped_bonds": int(len(wrapped)) if period else 0}
    allsph = np.vstack([sph, tool])
    atype = np.concatenate([1 + fixed.astype(int), np.full(len(tool), 3)])
    mol = np.concatenate([cid + 1, np.zeros(len(tool), int)])
    _write_data(folder / DATA, allsph, pairs, btype, len(type_table), m, atype, mol,
                box=_cut_box(allsph, spec, total, period))
    _write_coeffs(folder / COEFFS, type_table)
    mu_tool = cfg.tool_friction
    walls = _wall_lines(cfg, sph, kn_tool)
    deck = f"""# Orthogonal cutting of the columnar coating (SPEC §2) on LAMMPS bpm/rotational.
# Written by lammps_inputs/bpm_cutting.py from a {type(cfg).__name__} (do not edit; regenerate instead).
# {len(sph)} spheres ({int(fixed.sum())} fixed), {len(pairs)} bonds in {len(type_table)} bond types,
# tool: {len(tool)} spheres of radius {a:.4g} m, depth {cfg.depth_m:.4g} m, speed {cfg.speed_m_per_s:g} m/s,
# dt {dt:.6g} s, {n_steps} steps.
# Run on its own in this folder:  lmp -in {CUT_DECK}   or   mpiexec -n 2 lmp -in {CUT_DECK}

# ---- MPI: split the box along x and y only (its height is mostly room for chips)
processors      * * 1
{_model_lines(m, r0_max, bond_every, 'coating (atom type 1 free, 2 fixed base, 3 tool; molecule = column + 1, 0 the tool)', 'm p m' if period else 'm m m')}# ---- the tool's contacts: linear spring kn = 4 f E R/(2 f + 1) (YADE's facet contact, f =
#      {f:g}), Coulomb friction {mu_tool:g}; the tool's own spheres and the base's meet nothing of their own
pair_coeff      1*2 3 hooke {kn_tool:.9g} 0.0 tangential linear_history {m.stiffness_ratio * kn_tool:.9g} 0.0 {mu_tool:.9g} damping mass_velocity
neigh_modify    exclude type 3 3 exclude type 2 2
group           free type 1
group           base type 2
group           coat type 1 2
group           tool type 3

timestep        {dt:.9g}
fix             integ free nve/bpm/sphere
fix             damp free damping/cundall {m.damping:.9g} {m.damping:.9g}
fix             drive tool move linear {-cfg.speed_m_per_s:.9g} 0.0 0.0
{walls}
# ---- tool force (the contact forces on its spheres, + x resists the cut), intact bonds
compute         ftool tool reduce sum fx fz
compute         nb coat nbond/atom
compute         nbsum coat reduce sum c_nb
variable        intact equal c_nbsum/2
thermo_style    custom step time c_ftool[1] c_ftool[2] v_intact ke
thermo_modify   norm no format float %.15g lost error
thermo          {every}
{record_commands(bond_every)}

run             {n_steps}
write_dump      coat custom {FINAL_DUMP} id type mol x y z radius vx vy vz modify sort id format float %.15g
"""
    (folder / CUT_DECK).write_text(deck)
    (folder / META).write_text(json.dumps({"facts": facts,
                                           "type_Kr_Fcr_Fcs": type_table[:, [0, 4, 5]].tolist()},
                                          indent=1) + "\n")
    return facts


def _wall_lines(cfg, sph: np.ndarray, kn: float) -> str:
    """Deck lines of the boundary walls of :func:`yade_scripts.cutting.side_walls`: frictionless
    planes at the outermost particle surfaces of the y faces (``side_walls``) and of the leading
    x face (``end_wall``), with the tool's contact stiffness.  YADE's walls reach from the base
    to twice the layer's height; these planes are unbounded, so debris thrown higher stays
    between them (it no longer touches the tool there)."""
    model = (f"granular hooke {kn:.9g} 0.0 tangential linear_nohistory 0.0 0.0 "
             "damping mass_velocity")
    lines = []
    if cfg.side_walls:
        y_lo = float(np.min(sph[:, 1] - sph[:, 3]))
        y_hi = float(np.max(sph[:, 1] + sph[:, 3]))
        lines.append(f"fix             sidewalls free wall/gran {model} yplane {y_lo:.15g} {y_hi:.15g}")
    if cfg.end_wall:
        x_lo = float(np.min(sph[:, 0] - sph[:, 3]))
        lines.append(f"fix             endwall free wall/gran {model} xplane {x_lo:.15g} NULL")
    if not lines:
        return ""
    return ("# ---- frictionless boundary walls (the mirror planes of the reduced model)\n"
            + "\n".join(lines) + "\n")


def _cut_box(sph, spec, travel_m: float,
             period_y_m: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The box of the cut: the layer, the tool over its whole stroke and room above for chips
    (LAMMPS loses atoms that leave a fixed box, and the deck says ``lost error``); periodic
    across y, the period [0, ``period_y_m``) in y."""
    r = sph[:, 3].max()
    lo = sph[:, :3].min(0) - 2 * r
    hi = sph[:, :3].max(0) + 2 * r
    lo[0] -= travel_m + 4 * spec.height_m
    hi[0] += 4 * spec.height_m
    lo[1] -= 4 * spec.height_m
    hi[1] += 4 * spec.height_m
    hi[2] += 20 * spec.height_m
    if period_y_m is not None:
        lo[1], hi[1] = 0.0, period_y_m
    return lo, hi


def _period(cfg, layer) -> float:
    """The period across y (:func:`yade_scripts.cutting.period_y_of`, the check YADE's cell
    makes), and every centre inside [0, period), as LAMMPS's box needs."""
    from yade_scripts.cutting import period_y_of

    period = period_y_of(cfg, layer)
    y = layer.positions_m[:, 1]
    if y.min() < 0.0 or y.max() >= period:
        raise ConfigError(f"periodic_y: particle centres span y {y.min():.3e}..{y.max():.3e} m, "
                          f"not inside the period [0, {period:.3e}) m of LAMMPS's box")
    return period


def read_cutting(folder: str | Path) -> dict[str, object]:
    """A finished cut read back: ``t_s``, ``travel_m``, ``force_x_N``, ``force_z_N``, the
    intact bonds and the kinetic energy per sample, the broken bonds split tensile / shear
    (:func:`bpm.broken_bonds`: totals, and per sample with the unclassed ones, broken before
    the first bond record, counted as shear), the tool's work ∫F_x dx, and the chips
    (clusters of bonded particles not connected to the fixed base,
    :func:`yade_scripts.cutting.find_chips`) with their statistics."""
    from yade_scripts.cutting import chip_statistics, find_chips

    folder = Path(folder)
    meta = json.loads((folder / META).read_text())
    facts = meta["facts"]
    th = read_thermo(folder / CUT_LOG)
    t = th["Time"]
    fx, fz = th["c_ftool[1]"], th["c_ftool[2]"]
    travel = facts["speed_m_per_s"] * t
    work = float(np.sum(0.5 * (fx[1:] + fx[:-1]) * np.diff(travel)))
    split = broken_bonds(folder)
    tensile = split["normal_term"] >= split["shear_term"]   # NaN (unclassed): False, shear
    per_sample = {k: np.searchsorted(np.sort(split["step"][sel]), th["Step"], side="right")
                  for k, sel in (("tensile_per_sample", tensile), ("shear_per_sample", ~tensile))}
    steps, rec = _local_dump(folder / BONDS_DUMP)
    last = rec[steps == steps.max()] if rec.size else np.empty((0, 2))
    n = facts["particles"]
    intact = np.sort(last[:, :2].astype(int) - 1, axis=1) if len(last) else np.empty((0, 2), int)
    intact = np.unique(intact, axis=0)                  # a bond straddling two ranks: once
    final = np.loadtxt(folder / FINAL_DUMP, skiprows=9, ndmin=2)
    final = final[np.argsort(final[:, 0])]
    fixed = final[:, 1].astype(int) == 2
    # the physical mass (the data file's density carries the density scaling)
    mass = facts["density_kg_m3"] / facts["mass_scale"] * 4.0 / 3.0 * math.pi * final[:, 6] ** 3
    chip = find_chips(n, intact, fixed)
    chips = chip_statistics(chip, mass, 5)
    return {"t_s": t, "travel_m": travel, "force_x_N": fx, "force_z_N": fz,
            "intact": th["v_intact"], "kinetic_J": th["KinEng"], **per_sample,
            "tensile": split["tensile"], "shear": split["shear"],
            "unrecorded": split["unrecorded"], "broken": int(facts["bonds"] - len(intact)),
            "bonds": facts["bonds"], "bonds_intact_end": int(len(intact)),
            "work_in_J": work, "chips": chips, "facts": facts}


def run_cutting(cfg, folder: str | Path, *, ranks: int = 1, timeout_s: float = 3600.0,
                tool_radius_fraction: float = TOOL_RADIUS_FRACTION) -> dict:
    """Write, run (``ranks`` MPI ranks) and read back the cut of ``cfg``, with its wall time."""
    from lammps_inputs.runner import run_deck

    folder = Path(folder)
    write_cutting(cfg, folder, tool_radius_fraction=tool_radius_fraction)
    run = run_deck(folder / CUT_DECK, ranks=ranks, log=folder / CUT_LOG, timeout_s=timeout_s)
    return {**read_cutting(folder), "wall_s": run.wall_s, "ranks": ranks}


def cut(cfg, folder: str | Path, log=None, timeout_s: float = 12 * 3600.0) -> dict[str, object]:
    """The cut of ``cfg`` on LAMMPS with ``cfg.lammps_ranks`` MPI ranks, returned in the form of
    :func:`yade_scripts.cutting.run` (the time series with the tensile and shear breaks per
    sample, chips, bookkeeping), so that a study takes either engine's run.  Breaks that
    happened before the first bond record cannot be classed: they are counted as shear and
    their number is ``unclassed_breaks``."""
    say = log or (lambda msg: None)
    out = run_cutting(cfg, folder, ranks=cfg.lammps_ranks, timeout_s=timeout_s)
    facts = out["facts"]
    say(f"LAMMPS cut: {facts['steps']} steps on {cfg.lammps_ranks} rank(s) in {out['wall_s']:.0f} s")
    return {
        "t_s": out["t_s"], "travel_m": out["travel_m"], "force_x_N": out["force_x_N"],
        "force_z_N": out["force_z_N"],
        "tensile": out["tensile_per_sample"], "shear": out["shear_per_sample"],
        "unclassed_breaks": int(out["unrecorded"]),
        "chips": out["chips"], "n_particles": facts["particles"], "n_fixed": facts["fixed"],
        "bonds": facts["bonds"], "bonds_created": facts["bonds"],
        "bonds_intact_end": out["bonds_intact_end"],
        "bonds_per_particle": 2.0 * facts["bonds"] / facts["particles"],
        "cross_column_pairs": facts["cross_column_bonds"], "dt_s": facts["dt_s"],
        "steps": facts["steps"], "dt_limit_s": facts["dt_s"] / cfg.dt_safety,
        "dt_ratio_max": cfg.dt_safety, "work_in_J": out["work_in_J"],
        "kinetic_end_J": float(out["kinetic_J"][-1]), "kinetic_max_J": float(out["kinetic_J"].max()),
        "first_contact_travel_m": facts["first_contact_travel_m"],
        "engine_wall_s": out["wall_s"], "resumed_from_step": None, "checkpoints": 0,
        "material": cfg.material(), "engine": "lammps", "ranks": cfg.lammps_ranks,
    }
