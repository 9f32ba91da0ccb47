"""SPEC §5: abrasive water jet (water + alumina abrasive) on a ZrO2 layer, physical seconds.

Model (stated reductions and choices):

* 2D plane strain (x–z): the jet is a water slab of the nozzle diameter (200 µm) and length
  ``jet_length_m`` moving at 300 m/s at ``angle_deg`` from the surface; the abrasive grains
  are discs of diameter ``abrasive_diameter_m`` (SPEC gives no size; 25 µm by default) on
  the jet axis, evenly spaced, their number set by the abrasive mass fraction of the slab
  (rounded, at least one; the realised mass fraction is reported).
* Water: SPEC Mie–Grüneisen set + Newtonian viscosity 1e-3 Pa s, pressure cut off at 0
  (cavitation). Abrasive: SPEC alumina, Mie–Grüneisen + elastic. Target: SPEC ZrO2 (JH-2
  polynomial EOS K1 130.95 GPa + JH-2 strength), width × depth (SPEC 2000 × 500 µm; smaller by
  default), all faces fixed but the top (two particle rows/columns). Water, abrasive and
  coating are separate bodies: only compressive pressure and artificial viscosity act across.
  ``absorbing_layer_m`` = L > 0 (the ch4 boundary check) adds an absorbing layer of L outside
  the target's sides and bottom (:func:`add_target`); the pit is still taken over the inner target.
* Eroded (SPEC): coating particles that left the coating — density below the initial one
  (by more than ``eroded_density_drop``: cracked-open, fragmented material) or detached
  (moved above the original surface by more than dx/2). Reported as the instantaneous
  eroded mass and the cumulative one (ever eroded).
* Time scaling: the window delivers m_abr (kg per metre of depth, the discs' mass); the
  erosion ratio ER = eroded mass / abrasive mass (kg/kg) is steady in a stationary jet, so an
  exposure t delivers ṁ t of abrasive (SPEC ṁ 12.9 g/s) and erodes ER ṁ t; the erosion rate is
  ER ṁ (kg/s). The water-only run separates the water's share.

Outputs: pit profile (depth against x, maximum depth, width, position of the deepest point),
eroded mass against time, von Mises / damage fields (VTU).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sph_ext.absorbing import DEFAULT_STRENGTH
from sph_scenes import run_recorded
from tbcrun import Config, param

RHO_WATER = 1000.0
RHO_ABR = 3420.0
RHO_ZRO2 = 5850.0


@dataclass(frozen=True)
class AWJConfig(Config):
    dx_m: float = param(5e-6, unit="m", doc="particle spacing", gt=0.0)
    target_width_m: float = param(1000e-6, unit="m", doc="target width (x)", gt=0.0)
    target_depth_m: float = param(250e-6, unit="m", doc="target depth (z)", gt=0.0)
    nozzle_diameter_m: float = param(200e-6, unit="m", doc="jet width (nozzle diameter)", gt=0.0)
    jet_length_m: float = param(1400e-6, unit="m", doc="length of the simulated jet slab", gt=0.0)
    jet_speed_m_per_s: float = param(300.0, unit="m/s", doc="jet speed", gt=0.0)
    angle_deg: float = param(30.0, unit="deg", doc="jet angle from the surface plane", gt=0.0, le=90.0)
    abrasive_wt_percent: float = param(1.0, unit="%", doc="abrasive mass fraction of the jet", ge=0.0, lt=100.0)
    abrasive_diameter_m: float = param(25e-6, unit="m", doc="abrasive grain diameter", gt=0.0)
    standoff_m: float = param(0.0, unit="m", doc="gap jet front - surface, normal to it (0: 3 dx, beyond the kernel support 2.6 dx)", ge=0.0)
    t_after_s: float = param(0.3e-6, unit="s", doc="simulated time after the jet's tail reaches the surface", ge=0.0)
    eroded_density_drop: float = param(0.02, doc="relative density drop that counts as eroded", gt=0.0, lt=1.0)
    frames: int = param(6, doc="VTU frames", ge=0)
    record_every: int = param(20, doc="steps between history rows", ge=1)
    av_alpha: float = param(1.0, doc="artificial viscosity alpha", ge=0.0)
    av_beta: float = param(2.0, doc="artificial viscosity beta", ge=0.0)
    absorbing_layer_m: float = param(0.0, unit="m", doc="absorbing layer added outside the target's sides and "
                                     "bottom (0: the SPEC fixed faces reflect; see sph_ext.absorbing)", ge=0.0,
                                     record_default=False)
    absorbing_strength: float = param(DEFAULT_STRENGTH, doc="zeta_max L / c of the absorbing layer", gt=0.0,
                                      record_default=False)


def volume_fraction(wt_percent: float) -> float:
    w = wt_percent / 100.0
    return (w / RHO_ABR) / (w / RHO_ABR + (1.0 - w) / RHO_WATER)


def standoff_of(cfg: AWJConfig) -> float:
    return cfg.standoff_m if cfg.standoff_m > 0 else 3.0 * cfg.dx_m


def add_target(sim, width_m: float, depth_m: float, dx: float, absorbing_layer_m: float = 0.0,
               absorbing_strength: float | None = None, damage_radius_m: float = 0.0) -> np.ndarray:
    """The SPEC ZrO2 target (JH-2) as body 0: width × depth below z = 0 (3D: width × width ×
    depth, centred on x = y = 0), the bottom and the sides fixed (two particle rows), the top
    free. With ``absorbing_layer_m`` = L > 0 the block grows by L on each side and at the bottom
    and that band is an absorbing layer (:mod:`sph_ext.absorbing`, c the zirconia longitudinal
    wave speed): the width × depth region keeps its size, the waves leaving it are damped
    instead of reflected by the fixed faces. ``damage_radius_m`` > 0: the JH-2 damage is nonlocal
    over that radius [m] (:func:`sph_ext.materials.jh2`). Returns the particle positions (n, sim.dim)
    [m], z last."""
    import sph_ext as sx
    from sph_ext import absorbing
    from sph_ext import materials as M

    if absorbing_layer_m < 0:
        raise ValueError(f"absorbing_layer_m = {absorbing_layer_m:g} m must be >= 0")
    zmat = M.zirconia(damage_radius_m=damage_radius_m)
    zr = sim.add_material(zmat)
    L = float(absorbing_layer_m)
    hw = 0.5 * width_m + L
    dep = depth_m + L
    lateral = sim.dim - 1
    xt = sx.lattice([-hw] * lateral + [-dep], [hw] * lateral + [0.0], dx)
    fixed = ((xt[:, -1] < -dep + 2 * dx) | np.any(np.abs(xt[:, :-1]) > hw - 2 * dx, axis=1)).astype(np.int8)
    zeta = None
    if L > 0:
        c = absorbing.longitudinal_wave_speed(zmat.eos.rho0, zmat.eos.K1, zmat.strength.G)
        inner_lo = [-0.5 * width_m] * lateral + [-depth_m]
        inner_hi = [0.5 * width_m] * lateral + [np.inf]
        zeta = absorbing.layer_rates(xt, inner_lo, inner_hi, L, c,
                                     absorbing.DEFAULT_STRENGTH if absorbing_strength is None else absorbing_strength)
    sim.add_block(xt, zr, dx, body=0, fixed=fixed, damping=zeta)
    return xt


def build(cfg: AWJConfig):
    import sph_ext as sx
    from sph_ext import materials as M

    from geometry.spheres import sph_disc

    dx = cfg.dx_m
    sim = sx.Simulation(2, av_alpha=cfg.av_alpha, av_beta=cfg.av_beta)
    xt = add_target(sim, cfg.target_width_m, cfg.target_depth_m, dx, cfg.absorbing_layer_m, cfg.absorbing_strength)
    wat = sim.add_material(M.material(M.mie_gruneisen_eos(**M.WATER_MG), M.newtonian(1e-3), p_min=0.0))
    abr = sim.add_material(M.alumina("elastic"))
    a = math.radians(cfg.angle_deg)
    standoff = standoff_of(cfg)
    u = np.array([math.cos(a), -math.sin(a)])       # jet direction
    nrm = np.array([math.sin(a), math.cos(a)])      # across the jet
    # jet slab in its own frame: xi back from the front (0..L), eta across
    xi = np.arange(0.5 * dx, cfg.jet_length_m, dx)
    eta = np.arange(-0.5 * cfg.nozzle_diameter_m + 0.5 * dx, 0.5 * cfg.nozzle_diameter_m, dx)
    XI, ETA = np.meshgrid(xi, eta, indexing="ij")
    # the front's leading corner is the standoff above the surface (measured along the axis from the
    # lowest corner of the front)
    front_centre = np.array([0.0, 0.0]) - u * (standoff / max(math.sin(a), 1e-12)
                                               + 0.5 * cfg.nozzle_diameter_m * math.cos(a) / max(math.sin(a), 1e-12))
    pts = front_centre[None, :] - XI.reshape(-1, 1) * u[None, :] + ETA.reshape(-1, 1) * nrm[None, :]
    phi = volume_fraction(cfg.abrasive_wt_percent)
    R = 0.5 * cfg.abrasive_diameter_m
    n_abr = 0
    if cfg.abrasive_wt_percent > 0:
        n_abr = max(1, int(round(phi * cfg.nozzle_diameter_m * cfg.jet_length_m / (math.pi * R * R))))
    centres = [front_centre - ((k + 0.5) * cfg.jet_length_m / n_abr) * u for k in range(n_abr)]
    keep = np.ones(len(pts), bool)
    for c in centres:
        keep &= np.linalg.norm(pts - c, axis=1) > R + 0.5 * dx
    v = cfg.jet_speed_m_per_s * u
    sw = sim.add_block(pts[keep], wat, dx, body=1, velocity=v)
    sa = []
    xa = []
    for c in centres:
        d = np.asarray(sph_disc(R, dx, c).positions_m)
        sa.append(sim.add_block(d, abr, dx, body=2, velocity=v))
        xa.append(d)
    m_abr = sum(len(d) for d in xa) * dx * dx * RHO_ABR
    m_wat = int(keep.sum()) * dx * dx * RHO_WATER
    info = dict(n_target=len(xt), x0=xt, n_water=int(keep.sum()), n_abrasive_particles=sum(len(d) for d in xa),
                n_grains=n_abr, abrasive_mass_kg=m_abr, water_mass_kg=m_wat,
                realised_wt_percent=100.0 * m_abr / (m_abr + m_wat) if m_abr + m_wat > 0 else 0.0,
                u=u, centres=centres)
    return sim, info


def detached_mask(x0, x, dx):
    """Coating particles lifted more than dx above the original surface (the top of ``x0``)."""
    return x[:, -1] > x0[:, -1].max() + dx


def eroded_mask(x0, x, rho, dx, drop):
    """SPEC: coating particles that left the coating (density below initial, or detached)."""
    return (rho < (1.0 - drop) * RHO_ZRO2) | detached_mask(x0, x, dx)


def pit_profile(x, eroded, dx, width, z_surface=0.0, bin_dx=2.0):
    """Surface depth below the original surface ``z_surface`` per x bin of ``bin_dx`` particle
    spacings: the top of the non-eroded coating particles (+ dx/2) in the bin. Bins of one
    spacing alternate between neighbouring lattice columns once the surface is disturbed."""
    w = bin_dx * dx
    edges = np.arange(-0.5 * width, 0.5 * width + 0.5 * w, w)
    keep = ~eroded
    idx = np.clip(np.digitize(x[keep, 0], edges) - 1, 0, len(edges) - 2)
    top = np.full(len(edges) - 1, -np.inf)
    np.maximum.at(top, idx, x[keep, 1] + 0.5 * dx)
    xc = 0.5 * (edges[1:] + edges[:-1])
    depth = z_surface - top
    depth[~np.isfinite(depth)] = 0.0
    depth = np.clip(depth, 0.0, None)
    hit = depth > 0.5 * dx
    return dict(profile_x_m=xc, profile_depth_m=depth, pit_depth_m=float(depth.max()),
                pit_width_m=float(xc[hit].max() - xc[hit].min() + w) if hit.any() else 0.0,
                deepest_x_m=float(xc[np.argmax(depth)]) if hit.any() else 0.0)


def run(cfg: AWJConfig, outdir, progress=None) -> dict:

    outdir = Path(outdir)
    sim, info = build(cfg)
    s = sim.build()
    nt = info["n_target"]
    x0 = info["x0"]
    a = math.radians(cfg.angle_deg)
    v = cfg.jet_speed_m_per_s
    t_end = (standoff_of(cfg) / math.sin(a) + cfg.nozzle_diameter_m / math.tan(a) * (a < math.pi / 2 - 1e-9)
             + cfg.jet_length_m) / v + cfg.t_after_s
    ever = np.zeros(nt, bool)
    mass = np.array(s.mass[:nt])
    in_layer = np.array(s.damp[:nt]) > 0.0     # target particles of the absorbing layer (none without one)

    def record():
        nonlocal ever
        x = np.array(s.x[:nt])
        er = eroded_mask(x0, x, np.array(s.rho[:nt]), cfg.dx_m, cfg.eroded_density_drop)
        ever |= er
        en = s.energies()
        return dict(time_s=s.time, step=s.steps, eroded_mass_kg=float(mass[er].sum()),
                    eroded_mass_cumulative_kg=float(mass[ever].sum()),
                    damaged_mass_kg=float(mass[np.array(s.damage[:nt]) > 0.99].sum()),
                    kinetic_water_J=float(en["kinetic"][1]),
                    kinetic_abrasive_J=float(en["kinetic"][2]) if len(en["kinetic"]) > 2 else 0.0,
                    internal_coating_J=float(en["internal"][0]), kinetic_coating_J=float(en["kinetic"][0]))

    hist, wall, n_frames = run_recorded(sim, s, t_end, cfg.record_every, cfg.frames,
                                        outdir, record, progress)
    H = {k: np.array([r[k] for r in hist]) for k in hist[0]}
    x1 = np.array(s.x)
    er = eroded_mask(x0, x1[:nt], np.array(s.rho[:nt]), cfg.dx_m, cfg.eroded_density_drop)
    pit = pit_profile(x1[:nt], er, cfg.dx_m, cfg.target_width_m, z_surface=float(x0[:, 1].max()) + 0.5 * cfg.dx_m)
    np.savez_compressed(outdir / "fields.npz", final_x_m=x1, n_target=nt, eroded=er, ever_eroded=ever,
                        final_damage=np.array(s.damage), body=np.array(s.body),
                        profile_x_m=pit["profile_x_m"], profile_depth_m=pit["profile_depth_m"],
                        **{f"h_{k}": v for k, v in H.items()})
    m_abr = info["abrasive_mass_kg"]
    en = s.energies()
    total = float(np.sum(en["kinetic"]) + np.sum(en["internal"]))
    ke0 = 0.5 * float(np.sum(s.mass[nt:])) * v * v
    t_arrival = standoff_of(cfg) / (v * math.sin(a))
    # particles first interact when their centres come within the kernel support 2h = 2.6 dx;
    # the centres start standoff + dx apart (normal to the surface)
    t_interact = max(0.0, standoff_of(cfg) + cfg.dx_m - 2.6 * cfg.dx_m) / (v * math.sin(a))
    on = np.nonzero(H["eroded_mass_cumulative_kg"] > 0)[0]
    e_final = float(H["eroded_mass_kg"][-1])
    e_cum = float(H["eroded_mass_cumulative_kg"][-1])
    metrics = dict(
        dx_m=cfg.dx_m, n_particles=int(s.n), steps=int(s.steps), engine_wall_s=wall,
        particle_steps_per_s=s.n * s.steps / max(wall, 1e-9), t_end_s=float(s.time),
        angle_deg=cfg.angle_deg, abrasive_wt_percent=cfg.abrasive_wt_percent,
        realised_wt_percent=info["realised_wt_percent"], n_grains=info["n_grains"],
        abrasive_mass_kg_per_m=m_abr, water_mass_kg_per_m=info["water_mass_kg"],
        abrasive_kinetic_energy_J_per_m=0.5 * m_abr * v * v,
        water_kinetic_energy_J_per_m=0.5 * info["water_mass_kg"] * v * v,
        eroded_mass_kg_per_m=e_final, eroded_mass_cumulative_kg_per_m=e_cum,
        damaged_mass_kg_per_m=float(H["damaged_mass_kg"][-1]),
        pit_depth_m=pit["pit_depth_m"], pit_width_m=pit["pit_width_m"], deepest_x_m=pit["deepest_x_m"],
        energy_drift=float(s.energy_drift), vtu_frames=n_frames,
        kinetic_energy_0_J_per_m=ke0, energy_total_final_J_per_m=total,
        constraint_work_J_per_m=float(np.sum(en["constraint_work"])),
        energy_balance_rel=(total - float(np.sum(en["constraint_work"])) - float(np.sum(en["damping_work"])) - ke0) / ke0,
        jet_arrival_s=t_arrival, jet_first_interaction_s=t_interact, first_erosion_s=float(H["time_s"][on[0]]) if on.size else None,
        water_volume_fraction=volume_fraction(cfg.abrasive_wt_percent),
        absorbing_layer_m=cfg.absorbing_layer_m, absorbing_strength=cfg.absorbing_strength,
        absorbed_energy_J_per_m=max(0.0, -float(np.sum(en["damping_work"]))),
        eroded_in_layer_share=float(mass[er & in_layer].sum()) / max(float(mass[er].sum()), 1e-300),
    )
    (outdir / "scene_metrics.json").write_text(json.dumps(metrics, indent=1, default=float))
    return metrics
