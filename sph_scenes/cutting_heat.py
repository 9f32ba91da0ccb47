"""SPEC §6: a rigid diamond wedge cuts a columnar zirconia coating, with heat (physical seconds).

Model (stated reductions and choices):

* Coating: ``geometry.sph_columnar_layer`` — 2D plane strain (the x–z section through the
  axes of a row of 10 µm columns, SPEC's "legitimate reduction") or 3D: a slab of
  ``n_columns_y`` columns, periodic across, so that both stand for a cut far wider than the
  chip (in 3D the cylinders leave intercolumnar gap material, one body). Each column is its
  own SPH body (``column_bodies``): across column boundaries only compressive pressure and
  artificial viscosity act (no tension, no shear), the intercolumnar weakness of EB-PVD.
  Zirconia: JH-2 polynomial EOS (K1 130.95 GPa) + JH-2 strength (SPEC constants; no published
  zirconia set, ENGINES.md), G 95.31 GPa, k 2.0 W/(m K), c_p 278 J/(kg K), plastic work →
  heat fraction 1.0, initial 20 °C; outer faces adiabatic (no heat leaves the particles);
  the bottom two particle rows and the two columns of particles at the far (left) end are
  fixed (the end face stands for the rest of the coating ahead of the tool).
* Tool: rigid diamond wedge from ``geometry.tool.ToolSpec`` (rake 26.6° or 11.6°, clearance
  18.4°, edge radius 0 or 10 µm) as the solver's mesh shape (2D: closed polyline of
  ``section_outline``; its signed distance agrees with ``geometry.tool.signed_distance_2d`` to
  12 nm with 24 fillet segments); penalty contact with Coulomb friction 0.2; the friction
  heat goes into the coating (``heat_fraction`` 1). The tool translates along −x at the
  cutting speed; it is rigid, so its E, ν and density do not enter.
* Mass scaling (``mass_scale`` s): the density is s × 5850 (EOS reference density too) and
  c_p is 278/s, so m c_p, the temperature rise per joule and the diffusivity k/(ρ c_p) are
  unchanged; the sound speed drops by √s and the time step grows by √s. At 5 m/s, the chip's
  inertial stress s ρ v² (1.5e7 Pa for s = 100) stays two orders below the JH-2 strength (GPa),
  which suggests a quasi-static cut — but the measurement says otherwise. Reference case
  (20 µm, 5 m/s, sharp, 26.6°, 2D, dx 5 µm, 60 µm travel): stable F_x 1093 / 54 / 2 N/m and
  peak F_x 8327 / 3109 / 1857 N/m at s = 100 / 10 / 1, max T 60 / 46 / 29 °C. Pushing and
  accelerating the fractured chip dominates the force once s > 1, so s = 1 (no scaling) is
  the full-fidelity default and s = 100 is the quick fidelity (pipeline, not forces).
  JH-2 with C = 0 is rate independent, so a run depends on s v² only (exact similarity,
  tested).

Outputs: F_x(t) and F_z(t) on the tool (the workpiece's reaction, N per metre of width in 2D),
stable-stage F_x (mean over the last half of the travel), maximum temperature against time,
the heat balance, von Mises / temperature / damage fields (VTU and a final snapshot), and the
chip form (particles above the original surface, their fragments).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sph_scenes import av_switch_param, damage_radius_param, run_recorded
from tbcrun import Config, ConfigError, param

RHO_ZRO2 = 5850.0
CP_ZRO2 = 278.0
K_ZRO2 = 2.0
G_ZRO2 = 95.31e9
T0_K = 293.15


@dataclass(frozen=True)
class CuttingConfig(Config):
    dim: int = param(2, doc="2 = plane strain, 3 = 3D slab periodic across (y)", choices=(2, 3))
    dx_m: float = param(2.5e-6, unit="m", doc="particle spacing (divides 10 µm)", gt=0.0)
    n_columns_x: int = param(20, doc="columns along the cut", ge=2)
    n_columns_y: int = param(2, doc="columns across, the period of the 3D slab (3D only)", ge=1)
    column_diameter_m: float = param(10e-6, unit="m", doc="column diameter", gt=0.0)
    height_m: float = param(150e-6, unit="m", doc="coating height", gt=0.0)
    column_bodies: bool = param(True, doc="each column its own body (no tension/shear across column boundaries)")
    depth_of_cut_m: float = param(20e-6, unit="m", doc="depth of cut", gt=0.0)
    speed_m_per_s: float = param(5.0, unit="m/s", doc="cutting speed", gt=0.0)
    rake_deg: float = param(26.6, unit="deg", doc="rake angle", gt=-90.0, lt=90.0)
    clearance_deg: float = param(18.4, unit="deg", doc="clearance angle", ge=0.0, lt=90.0)
    edge_radius_m: float = param(0.0, unit="m", doc="cutting-edge radius", ge=0.0)
    friction: float = param(0.2, doc="Coulomb friction tool-coating", ge=0.0)
    cut_length_m: float = param(100e-6, unit="m", doc="tool travel after first contact", gt=0.0)
    mass_scale: float = param(1.0, doc="density scaling s (c_p / s keeps m c_p); 1 = none", ge=1.0)
    heat: bool = param(True, doc="conduction + plastic and friction heat")
    frames: int = param(6, doc="VTU frames", ge=0)
    record_every: int = param(20, doc="steps between history rows", ge=1)
    av_alpha: float = param(1.0, doc="artificial viscosity alpha", ge=0.0)
    av_beta: float = param(2.0, doc="artificial viscosity beta", ge=0.0)
    av_switch: str = av_switch_param()
    damage_radius_m: float = damage_radius_param("the coating", "; 2D only, the solver has no nonlocal average across periodic axes")

    def validate(self) -> None:
        super().validate()
        if self.damage_radius_m > 0 and self.dim == 3:
            raise ConfigError(f"CuttingConfig: damage_radius_m = {self.damage_radius_m} m needs dim = 2: the 3D slab "
                              "is periodic across and the nonlocal damage average does not wrap periodic axes; "
                              "set damage_radius_m = 0 or dim = 2")


def zirconia_scaled(s: float, damage_radius_m: float = 0.0):
    """SPEC zirconia with the density scaled by s and c_p by 1/s (see the module docstring);
    ``damage_radius_m`` > 0: the JH-2 damage averaged over that radius [m] (nonlocal)."""
    from sph_ext import materials as M

    return M.material(M.polynomial_eos(RHO_ZRO2 * s, M.JH2_K1),
                      M.jh2(G_ZRO2, **M.JH2_SPEC, damage_radius=damage_radius_m),
                      k=K_ZRO2, cp=CP_ZRO2 / s, plastic_heat=1.0)


def intact_strength_at_zero_pressure() -> float:
    """JH-2 intact equivalent strength at p = 0, D = 0, unit strain rate [Pa]
    (SPEC constants: A sigma_HEL (T/P_HEL)^N = 0.56 GPa)."""
    import sph_ext._core as core
    from sph_ext import materials as M

    q = M.jh2(G_ZRO2, **M.JH2_SPEC)
    return float(core.jh2_strength(q, np.zeros(1), np.zeros(1), np.ones(1))[0])


def tool_spec(cfg: CuttingConfig):
    from geometry.tool import ToolSpec, place_tool

    H = max(2.5 * cfg.depth_of_cut_m, 50e-6)
    L = 1.2 * H
    width = cfg.n_columns_y * cfg.column_diameter_m + 4 * cfg.dx_m
    spec = ToolSpec(rake_angle_deg=cfg.rake_deg, clearance_angle_deg=cfg.clearance_deg,
                    edge_radius_m=cfg.edge_radius_m, height_m=H, length_m=L, width_m=width,
                    y_center_m=0.5 * cfg.n_columns_y * cfg.column_diameter_m)
    return place_tool(spec, lowest_z_m=cfg.height_m - cfg.depth_of_cut_m,
                      leading_x_m=cfg.n_columns_x * cfg.column_diameter_m + cfg.dx_m)


H_OVER_DX = 1.3      # smoothing length over spacing (Simulation.add_block's default)


def stable_window(travel_m: np.ndarray, cfg: CuttingConfig) -> np.ndarray:
    """The stable stage of a cut: the history rows of the last half of the travel after first
    contact (the tool starts one dx from the block), the same physical window at every dx."""
    return np.asarray(travel_m) >= cfg.dx_m + 0.5 * cfg.cut_length_m


def fx_stable_se(fx_window: np.ndarray, n_batches: int = 8) -> float | None:
    """Standard error of the stable-stage mean force [the force's unit] by batch means over the
    window (:func:`tbc_analysis.post.batch_means_se`): the fractured chip makes the force an
    intermittent, correlated signal, and this says how far its window mean is from the mean of
    a longer cut. None with too few rows."""
    from tbc_analysis.post import batch_means_se

    try:
        return batch_means_se(fx_window, n_batches)
    except ValueError:
        return None


def periodic_slab_box(cfg: CuttingConfig) -> dict:
    """Solver options of the 3D slab: periodic across (y), so the slab of ``n_columns_y``
    columns stands for an infinitely wide cut, the 3D counterpart of the plane-strain
    section. The x and z extents only size the cell grid (open axes; particles beyond them
    still find their neighbours). The neighbour cut-off must not exceed half the period."""
    import sph_ext._core as core
    from sph_ext.kernels import SUPPORT

    period = cfg.n_columns_y * cfg.column_diameter_m
    cutoff = SUPPORT * H_OVER_DX * cfg.dx_m * (1.0 + core.SolverParams().neighbor_skin)
    if cutoff > 0.5 * period:
        need = math.ceil(2.0 * cutoff / cfg.column_diameter_m)
        raise ValueError(f"CuttingConfig: the periodic 3D slab of n_columns_y = {cfg.n_columns_y} columns "
                         f"({period * 1e6:g} um) is shorter than twice the neighbour cut-off "
                         f"({cutoff * 1e6:.3g} um at dx {cfg.dx_m * 1e6:g} um); use n_columns_y >= {need} "
                         "or a smaller dx")
    length = cfg.n_columns_x * cfg.column_diameter_m
    margin = cfg.cut_length_m + 2.0 * cfg.height_m
    return dict(periodic=[False, True, False], box_lo=[-margin, 0.0, -4.0 * cfg.dx_m],
                box_hi=[length + margin, period, cfg.height_m + margin])


def build(cfg: CuttingConfig):
    import sph_ext as sx

    from geometry.sph_columns import sph_columnar_layer
    from geometry.tool import section_outline, tool_mesh

    layer = sph_columnar_layer(dx_m=cfg.dx_m, dim=cfg.dim, nx=cfg.n_columns_x, ny=cfg.n_columns_y,
                               column_diameter_m=cfg.column_diameter_m, height_m=cfg.height_m)
    opts = {}
    if cfg.dim == 3:
        opts = periodic_slab_box(cfg)
    sim = sx.Simulation(cfg.dim, heat=cfg.heat, av_alpha=cfg.av_alpha, av_beta=cfg.av_beta,
                        av_switch=cfg.av_switch, **opts)
    zr = sim.add_material(zirconia_scaled(cfg.mass_scale, cfg.damage_radius_m))
    x = np.asarray(layer.positions_m)
    cid = np.asarray(layer.column_id)
    fixed = ((x[:, -1] < 2.0 * cfg.dx_m) | (x[:, 0] < 2.0 * cfg.dx_m)).astype(np.int8)
    bodies = np.where(cid >= 0, cid, cid.max() + 1) if cfg.column_bodies else np.zeros(len(x), int)
    order = np.argsort(bodies, kind="stable")
    x, bodies, fixed = x[order], bodies[order], fixed[order]
    for b in np.unique(bodies):
        sel = bodies == b
        sim.add_block(x[sel], zr, cfg.dx_m, rho=RHO_ZRO2 * cfg.mass_scale, body=int(b), fixed=fixed[sel], T=T0_K,
                      h_over_dx=H_OVER_DX)
    spec = tool_spec(cfg)
    vel = [-cfg.speed_m_per_s] + [0.0] * (cfg.dim - 1)
    if cfg.dim == 2:
        out = section_outline(spec)
        faces = np.array([[i, (i + 1) % len(out)] for i in range(len(out))])
        k = sim.add_mesh(out, faces, velocity=vel, friction=cfg.friction, contact_distance=0.5 * cfg.dx_m,
                         heat_fraction=1.0)
    else:
        mesh = tool_mesh(spec)
        k = sim.add_mesh(np.asarray(mesh.points_m), np.asarray(mesh.triangles), velocity=vel, friction=cfg.friction,
                         contact_distance=0.5 * cfg.dx_m, heat_fraction=1.0)
    width = 1.0 if cfg.dim == 2 else cfg.n_columns_y * cfg.column_diameter_m
    return sim, dict(x0=x, tool=k, spec=spec, width_m=width, column_id=bodies)


def chip_form(x1, surface_z, dx, period_y_m=None):
    """Particles displaced above the original surface by more than dx/2 (the chip) and their
    fragments (connected at distance < 1.6 dx; across the periodic y boundary of the 3D slab
    when ``period_y_m`` is given)."""
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    chip = x1[:, -1] > surface_z + 0.5 * dx
    n = int(chip.sum())
    if n == 0:
        return dict(chip_particles=0, chip_fragments=0, largest_fragment_fraction=0.0, chip_height_m=0.0)
    xc = x1[chip]
    box = None
    if period_y_m is not None:   # cKDTree's torus needs every axis in [0, L): open axes get L = 3 x their span
        xc = xc - xc.min(axis=0)
        xc[:, 1] = np.mod(x1[chip, 1], period_y_m)
        box = 3.0 * (xc.max(axis=0) + dx)
        box[1] = period_y_m
    tree = cKDTree(xc, boxsize=box)
    g = tree.sparse_distance_matrix(tree, 1.6 * dx, output_type="coo_matrix")
    nc, lab = connected_components(g, directed=False)
    big = np.bincount(lab).max()
    return dict(chip_particles=n, chip_fragments=int(nc), largest_fragment_fraction=float(big / n),
                chip_height_m=float(x1[chip, -1].max() - surface_z))


def run(cfg: CuttingConfig, outdir, progress=None) -> dict:

    from tbc_analysis.analytic.cutting import williams_cutting_force_per_width

    outdir = Path(outdir)
    sim, info = build(cfg)
    s = sim.build()
    k = info["tool"]
    cp = CP_ZRO2 / cfg.mass_scale
    travel = cfg.cut_length_m + cfg.dx_m
    t_end = travel / cfg.speed_m_per_s
    heat0 = float(np.sum(s.mass * cp * s.T))

    def record():
        rb = s.rigid_body(k)
        en = s.energies()
        T = np.array(s.T)
        return dict(time_s=s.time, step=s.steps, dt_s=s.dt,
                    travel_m=s.time * cfg.speed_m_per_s,
                    force_x_N=rb.force[0] / info["width_m"],          # N/m (2D: already per metre)
                    force_z_N=rb.force[cfg.dim - 1] / info["width_m"],
                    T_max_K=float(T.max()), T_mean_K=float(T.mean()),
                    plastic_work_J=float(np.sum(en["plastic_work"])),
                    friction_heat_J=float(rb.friction_heat), tool_work_J=float(rb.work),
                    heat_J=float(np.sum(s.mass * cp * T)) - heat0,
                    damaged=int(np.sum(np.array(s.damage) > 0.99)))

    hist, wall, n_frames = run_recorded(sim, s, t_end, cfg.record_every, cfg.frames,
                                        outdir, record, progress)
    H = {kk: np.array([r[kk] for r in hist]) for kk in hist[0]}
    stable = stable_window(H["travel_m"], cfg)
    fx_stable = float(H["force_x_N"][stable].mean())
    fx_std = float(H["force_x_N"][stable].std())
    fx_se = fx_stable_se(H["force_x_N"][stable])
    # the history holds F per metre of width (2D: the solver's force per metre of depth)
    fx_per_width = fx_stable
    x1 = np.array(s.x)
    period = cfg.n_columns_y * cfg.column_diameter_m if cfg.dim == 3 else None
    chip = chip_form(x1, cfg.height_m, cfg.dx_m, period_y_m=period)
    wil = float(williams_cutting_force_per_width(mu=cfg.friction, rake_deg=cfg.rake_deg, depth_m=cfg.depth_of_cut_m))
    sy0 = intact_strength_at_zero_pressure()
    wil0 = float(williams_cutting_force_per_width(mu=cfg.friction, rake_deg=cfg.rake_deg, depth_m=cfg.depth_of_cut_m,
                                                  sigma_y_Pa=sy0))
    from sph_ext.io import particle_fields

    pf = particle_fields(sim)
    np.savez_compressed(outdir / "fields.npz", final_x_m=x1, final_T_K=np.array(s.T), final_damage=np.array(s.damage),
                        final_von_mises_Pa=pf["von_mises"], x0_m=info["x0"],
                        tool_outline_m=_outline_now(info["spec"], s.time * cfg.speed_m_per_s),
                        **{f"h_{kk}": v for kk, v in H.items()})
    M_tot = float(np.sum(s.mass))
    heat = float(np.sum(s.mass * cp * np.array(s.T))) - heat0
    metrics = dict(
        dim=cfg.dim, dx_m=cfg.dx_m, n_particles=int(s.n), steps=int(s.steps), engine_wall_s=wall,
        particle_steps_per_s=s.n * s.steps / max(wall, 1e-9), mass_scale=cfg.mass_scale,
        depth_of_cut_m=cfg.depth_of_cut_m, speed_m_per_s=cfg.speed_m_per_s, rake_deg=cfg.rake_deg,
        edge_radius_m=cfg.edge_radius_m, t_end_s=float(s.time),
        fx_stable_N_per_m=fx_per_width, fx_stable_std_N_per_m=fx_std, fx_stable_se_N_per_m=fx_se,
        fx_max_N_per_m=float(H["force_x_N"].max()),
        fz_stable_N_per_m=float(H["force_z_N"][stable].mean()),
        williams_N_per_m=wil, fx_over_williams=fx_per_width / wil,
        sigma_intact_p0_Pa=sy0, williams_intact_p0_N_per_m=wil0,
        fx_max_over_williams_intact_p0=float(H["force_x_N"].max()) / wil0,
        T_max_K=float(H["T_max_K"].max()), T_max_C=float(H["T_max_K"].max() - 273.15),
        T_mean_rise_K=float(H["T_mean_K"][-1] - T0_K),
        plastic_work_J=float(H["plastic_work_J"][-1]), friction_heat_J=float(H["friction_heat_J"][-1]),
        tool_work_J=float(H["tool_work_J"][-1]), heat_J=heat,
        heat_capacity_J_per_K=M_tot * cp,
        mean_rise_bound_K=(float(H["plastic_work_J"][-1]) + float(H["friction_heat_J"][-1])) / (M_tot * cp),
        damaged_particles=int(H["damaged"][-1]), energy_drift=float(s.energy_drift),
        dt_s=float(s.dt), dt_limiter=str(s.dt_limiter), vtu_frames=n_frames, **chip,
    )
    (outdir / "scene_metrics.json").write_text(json.dumps(metrics, indent=1, default=float))
    return metrics


def _outline_now(spec, moved_m):
    from geometry.tool import section_outline

    o = np.asarray(section_outline(spec)).copy()
    o[:, 0] -= moved_m
    return o
