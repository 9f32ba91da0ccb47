"""One abrasive grain of the SPEC §5 jet hitting the dry ZrO2 coating (the grain-impact reduction).

Why: in the jet scene (:mod:`sph_scenes.awj`) the grains add no erosion. The water-only runs
erode 89–110 % of what the 1 wt % runs erode, and at the end of the window the grains sit
1.5–8.7 particle spacings above the coating: at 30–60° they ride the wall jet with 66–89 % of
their kinetic energy, at 90° they stop on a cushion of water particles 3.2 spacings thick
(dx 5 µm). SPH bodies interact over the kernel range, and the water between grain and coating
cannot be squeezed thinner than a few spacings, so the squeeze film under a grain is not
resolved. The jet runs therefore measure the water's erosion only. This scene gives the
abrasive's share: one grain at the jet speed and angle on the dry coating, the water film under
it neglected (an upper bound of the grain's effect: a real film slows it a little).

Model: 2D plane strain (the grain is a cylinder of the grain diameter per metre of depth) or,
with ``dim = 3``, a sphere on a square target (width × width × depth; the 2D/3D check: per unit
grain mass the sphere erodes 0.54–0.75 of what the cylinder erodes, see ``studies/ch4_awj.py``), SPEC
alumina grain (Mie–Grüneisen + elastic, body 1), SPEC ZrO2 target (JH-2 polynomial EOS + JH-2
strength, body 0), width × depth, bottom and sides fixed (two particle rows), top free; with
``absorbing_layer_m`` = L > 0 the block grows by L at the sides and the bottom and that band damps
the outgoing stress wave (:mod:`sph_ext.absorbing`, ``absorbing_strength`` = ζ_max L / c) instead
of letting the fixed faces send it back into the crater (see ``studies/ch4_awj.py`` for what that
changes). Only compressive pressure and artificial viscosity act across the grain–coating
interface (frictionless, no adhesion), or with ``interbody = "contact"`` a frictionless penalty
where the particles' surfaces overlap. ``av_switch = "balsara"`` and ``damage_radius_m`` (a
nonlocal JH-2 damage) are the other two switches of the grid-convergence work (issue #24, as in
:mod:`sph_scenes.impact`); all three are off by default. The window is ``t_window_s`` after first
contact.

Eroded (SPEC §5, the same rule as the jet scene): coating particles whose density fell below the
initial one by ``eroded_density_drop`` or that moved above the original surface by more than dx.
Also reported: the detached mass alone (lifted more than dx above the original surface: a lower
bound of what the impact removes, where the eroded mass, which counts the cracked and dilated
material, is an upper one), the fully damaged mass (JH-2 D > 0.99), the crater (permanent
downward displacement of the original surface particles: depth, width, cross-section area) and
the grain's rebound. Two measures without a threshold, beside the counts (issue #24: a count
of particles past a threshold moves with dx): the mass-weighted damage sum m D
(``ER_damage_integral``) and the volume the target gained by dilation, sum m (1/rho - 1/rho0)
where rho < rho0 (the opened crack volume; ``ER_dilated`` = rho0 times it per grain mass).
``ER_crater`` = rho0 times the crater's volume below the original surface per grain mass (near 0
where the grain rebounds and the damaged surface swells instead of sinking).

The erosion ratio of one grain ER = eroded mass / grain mass (kg/kg; both per metre of depth in
2D, both in kg in 3D, where the mass metrics end in ``_kg`` instead of ``_kg_per_m``) is what
the study scales by the SPEC abrasive flow: R_abr = ER ṁ.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sph_ext.absorbing import DEFAULT_STRENGTH
from sph_scenes import av_switch_param, damage_radius_param, run_recorded
from sph_scenes.awj import RHO_ABR, RHO_ZRO2, add_target, detached_mask, eroded_mask, pit_profile
from tbcrun import Config, param


@dataclass(frozen=True)
class GrainImpactConfig(Config):
    dx_m: float = param(1.25e-6, unit="m", doc="particle spacing (20 across the default grain)", gt=0.0)
    grain_diameter_m: float = param(25e-6, unit="m", doc="abrasive grain diameter (the jet scene's default)", gt=0.0)
    speed_m_per_s: float = param(300.0, unit="m/s", doc="grain speed (the SPEC jet speed)", gt=0.0)
    angle_deg: float = param(90.0, unit="deg", doc="impact angle from the surface plane", gt=0.0, le=90.0)
    target_width_m: float = param(300e-6, unit="m", doc="target width (x)", gt=0.0)
    target_depth_m: float = param(150e-6, unit="m", doc="target depth (z)", gt=0.0)
    t_window_s: float = param(600e-9, unit="s", doc="simulated time after first contact (the eroded mass "
                              "levels off by ~600 ns)", gt=0.0)
    eroded_density_drop: float = param(0.02, doc="relative density drop that counts as eroded", gt=0.0, lt=1.0)
    frames: int = param(4, doc="VTU frames", ge=0)
    record_every: int = param(10, doc="steps between history rows", ge=1)
    av_alpha: float = param(1.0, doc="artificial viscosity alpha", ge=0.0)
    av_beta: float = param(2.0, doc="artificial viscosity beta", ge=0.0)
    dim: int = param(2, doc="2 = plane strain (a cylinder), 3 = a sphere on a square target", choices=(2, 3),
                     record_default=False)
    absorbing_layer_m: float = param(0.0, unit="m", doc="absorbing layer added outside the target's sides and "
                                     "bottom (0: the SPEC fixed faces reflect; see sph_ext.absorbing)", ge=0.0,
                                     record_default=False)
    absorbing_strength: float = param(DEFAULT_STRENGTH, doc="zeta_max L / c of the absorbing layer", gt=0.0,
                                      record_default=False)
    av_switch: str = av_switch_param()
    interbody: str = param("pressure", doc="how the grain and the coating meet: 'pressure' (compressive pressure and "
                           "AV across the interface at the kernel's reach) or 'contact' (a frictionless penalty where "
                           "the particles' surfaces overlap; SolverParams.interbody_contact, issue #24)",
                           choices=("pressure", "contact"), record_default=False)
    damage_radius_m: float = damage_radius_param("the target")


def grain_mass_kg_per_m(cfg: GrainImpactConfig) -> float:
    """Exact mass of the grain: the cylinder per metre of depth [kg/m] in 2D, the sphere [kg] in 3D."""
    R = 0.5 * cfg.grain_diameter_m
    return RHO_ABR * (math.pi * R ** 2 if cfg.dim == 2 else 4.0 / 3.0 * math.pi * R ** 3)


def build(cfg: GrainImpactConfig):
    import sph_ext as sx
    from sph_ext import materials as M

    from geometry.spheres import sph_disc, sph_sphere

    dx = cfg.dx_m
    if cfg.grain_diameter_m < 4 * dx:
        raise ValueError(f"grain_diameter_m = {cfg.grain_diameter_m:g} m is under 4 particle spacings "
                         f"(dx = {dx:g} m): the grain is not resolved; lower dx_m")
    if cfg.target_width_m < 4 * cfg.grain_diameter_m or cfg.target_depth_m < 2 * cfg.grain_diameter_m:
        raise ValueError("target_width_m must be at least 4 and target_depth_m at least 2 grain diameters "
                         "(the fixed faces would touch the crater)")
    sim = sx.Simulation(cfg.dim, av_alpha=cfg.av_alpha, av_beta=cfg.av_beta, av_switch=cfg.av_switch,
                        interbody_contact=cfg.interbody == "contact")
    xt = add_target(sim, cfg.target_width_m, cfg.target_depth_m, dx, cfg.absorbing_layer_m, cfg.absorbing_strength,
                    damage_radius_m=cfg.damage_radius_m)
    abr = sim.add_material(M.alumina("elastic"))
    a = math.radians(cfg.angle_deg)
    R = 0.5 * cfg.grain_diameter_m
    z_surface = float(xt[:, -1].max()) + 0.5 * dx
    # the grain's surface one dx above the coating, placed so that its straight path reaches the
    # surface at x = 0 (3D: in the plane y = 0)
    across = [0.0] * (cfg.dim - 2)
    centre = np.array([-(R + dx) / math.tan(a) if a < 0.5 * math.pi - 1e-9 else 0.0] + across + [z_surface + R + dx])
    xg = np.asarray((sph_disc if cfg.dim == 2 else sph_sphere)(R, dx, centre).positions_m)
    vel = cfg.speed_m_per_s * np.array([math.cos(a)] + across + [-math.sin(a)])
    sim.add_block(xg, abr, dx, body=1, velocity=vel)
    info = dict(n_target=len(xt), x0=xt, n_grain=len(xg), z_surface=z_surface, centre=centre,
                grain_mass_lattice_kg=len(xg) * dx ** cfg.dim * RHO_ABR)
    return sim, info


def run(cfg: GrainImpactConfig, outdir, progress=None) -> dict:
    from sph_scenes.impact import crater, displacements_at_depths

    outdir = Path(outdir)
    sim, info = build(cfg)
    s = sim.build()
    nt, x0, dx = info["n_target"], info["x0"], cfg.dx_m
    a = math.radians(cfg.angle_deg)
    vn = cfg.speed_m_per_s * math.sin(a)
    t_contact = dx / vn           # the grain's lowest particle reaches the surface level
    t_end = t_contact + cfg.t_window_s
    mass = np.array(s.mass[:nt])
    ever = np.zeros(nt, bool)

    def record():
        nonlocal ever
        x = np.array(s.x[:nt])
        er = eroded_mask(x0, x, np.array(s.rho[:nt]), dx, cfg.eroded_density_drop)
        ever |= er
        en = s.energies()
        vg = np.array(s.v[nt:])
        return dict(time_s=s.time, step=s.steps, eroded_mass_kg=float(mass[er].sum()),
                    eroded_mass_cumulative_kg=float(mass[ever].sum()),
                    damaged_mass_kg=float(mass[np.array(s.damage[:nt]) > 0.99].sum()),
                    kinetic_grain_J=float(en["kinetic"][1]), internal_grain_J=float(en["internal"][1]),
                    kinetic_coating_J=float(en["kinetic"][0]), internal_coating_J=float(en["internal"][0]),
                    grain_vz_m_per_s=float(vg[:, -1].mean()), grain_vx_m_per_s=float(vg[:, 0].mean()))

    hist, wall, n_frames = run_recorded(sim, s, t_end, cfg.record_every, cfg.frames, outdir, record, progress)
    H = {k: np.array([r[k] for r in hist]) for k in hist[0]}
    x1 = np.array(s.x)
    D = np.array(s.damage[:nt])
    rho1 = np.array(s.rho[:nt])
    er = eroded_mask(x0, x1[:nt], rho1, dx, cfg.eroded_density_drop)
    m_er, m_det = float(mass[er].sum()), float(mass[detached_mask(x0, x1[:nt], dx)].sum())
    m_dmg = float(mass[D > 0.99].sum())
    # two integrals over the target with no threshold (issue #24: a count of particles past a
    # threshold moves with dx): the mass-weighted damage and the volume the target gained by
    # dilation (cracks opened: sum of m (1/rho - 1/rho0) where rho < rho0)
    m_dmg_int = float(np.sum(mass * D))
    dil = float(np.sum(mass * np.clip(1.0 / rho1 - 1.0 / RHO_ZRO2, 0.0, None)))
    in_layer = np.array(s.damp[:nt]) > 0.0     # target particles of the absorbing layer
    cr = crater(x0, x1[:nt], info["z_surface"], dx, cfg.dim, 0.5 * cfg.grain_diameter_m)
    # the pit profile in the impact plane (3D: the two lattice rows next to y = 0)
    band = np.ones(nt, bool) if cfg.dim == 2 else np.abs(x0[:, 1]) < dx
    pit = pit_profile(x1[:nt][band][:, [0, -1]], er[band], dx, cfg.target_width_m, z_surface=info["z_surface"])
    mg = grain_mass_kg_per_m(cfg)
    dz = info["z_surface"] - x0[D > 0.99, -1]
    ke0 = 0.5 * float(np.sum(s.mass[nt:])) * cfg.speed_m_per_s ** 2
    fixed = displacements_at_depths(x0, x1[:nt], info["z_surface"], dx, cfg.dim)
    np.savez_compressed(outdir / "fields.npz", final_x_m=x1, initial_x_m=x0, n_target=nt, eroded=er, ever_eroded=ever,
                        final_damage=np.array(s.damage), body=np.array(s.body),
                        profile_x_m=pit["profile_x_m"], profile_depth_m=pit["profile_depth_m"],
                        **{f"h_{k}": v for k, v in H.items()})
    en = s.energies()
    kg = "kg_per_m" if cfg.dim == 2 else "kg"        # 2D: per metre of depth
    J = "J_per_m" if cfg.dim == 2 else "J"
    metrics = dict(
        dim=cfg.dim, dx_m=dx, n_particles=int(s.n), steps=int(s.steps), engine_wall_s=wall,
        particle_steps_per_s=s.n * s.steps / max(wall, 1e-9), t_end_s=float(s.time),
        angle_deg=cfg.angle_deg, speed_m_per_s=cfg.speed_m_per_s, grain_diameter_m=cfg.grain_diameter_m,
        **{f"grain_mass_{kg}": mg, f"grain_mass_lattice_{kg}": info["grain_mass_lattice_kg"],
           f"grain_kinetic_energy_{J}": 0.5 * mg * cfg.speed_m_per_s ** 2,
           f"eroded_mass_{kg}": m_er, f"eroded_mass_cumulative_{kg}": float(mass[ever].sum()),
           f"damaged_mass_{kg}": m_dmg, f"detached_mass_{kg}": m_det},
        ER_eroded=m_er / mg, ER_damaged=m_dmg / mg, ER_detached=m_det / mg,
        **{f"damage_integral_{kg}": m_dmg_int, f"dilated_volume_{'m2' if cfg.dim == 2 else 'm3'}": dil},
        ER_damage_integral=m_dmg_int / mg, ER_dilated=RHO_ZRO2 * dil / mg,
        damaged_depth_m=float(dz.max()) if dz.size else 0.0,
        crater_depth_m=cr["depth_m"], crater_width_m=cr["width_m"], crater_area_m2=cr["area_m2"],
        crater_depth_smoothed_m=cr["depth_smoothed_m"], crater_area_fixed_m2=cr["area_fixed_m2"],
        crater_volume_m3=cr["volume_m3"], **fixed,
        ER_crater=RHO_ZRO2 * cr["volume_m3"] / mg,
        pit_depth_m=pit["pit_depth_m"], pit_width_m=pit["pit_width_m"],
        rebound_vz_m_per_s=float(H["grain_vz_m_per_s"][-1]), rebound_vx_m_per_s=float(H["grain_vx_m_per_s"][-1]),
        grain_energy_kept=float(H["kinetic_grain_J"][-1]) / ke0,
        energy_drift=float(s.energy_drift), vtu_frames=n_frames,
        energy_balance_rel=(float(np.sum(en["kinetic"]) + np.sum(en["internal"])) - float(np.sum(en["constraint_work"]))
                            - float(np.sum(en["damping_work"])) - ke0) / ke0,
        absorbing_layer_m=cfg.absorbing_layer_m, absorbing_strength=cfg.absorbing_strength,
        absorbed_energy_share=-float(np.sum(en["damping_work"])) / ke0,
        eroded_in_layer_share=float(mass[er & in_layer].sum()) / max(m_er, 1e-300),
    )
    (outdir / "scene_metrics.json").write_text(json.dumps(metrics, indent=1, default=float))
    return metrics
