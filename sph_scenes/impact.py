"""SPEC §4: an alumina sphere (60 µm) hits an alumina coating block (SPH), physical seconds.

Model (stated reductions):

* Sphere: SPEC alumina, Mie–Grüneisen EOS + elastic shear (G 108 GPa); body 1.
* Coating block: width × width × depth (3D) or width × depth plane strain (2D, the sphere is
  then a cylinder of diameter 60 µm per unit depth). The top ``jh2_layer_m`` (SPEC 25 µm) is
  Mie–Grüneisen + JH-2 (SPEC constants); the support below it (SPEC: 100 µm of finite
  elements) is modelled as SPH alumina with Mie–Grüneisen + elastic strength in the same
  body, perfectly bonded to the JH-2 layer; the bottom two particle rows are fixed.
  The contact lasts ~50 ns; the stress wave crosses 125 µm in 14 ns, so a fixed bottom
  reflects within the window, as in the source model.
* ``absorbing_layer_m`` = L > 0 (a check, not the SPEC model): the block grows by L at its sides
  and bottom and that band damps the outgoing waves (:mod:`sph_ext.absorbing`, c the alumina
  longitudinal speed from the Mie–Grüneisen C and G, ``absorbing_strength`` = ζ_max L / c): a
  coating on a substrate thick enough that nothing returns within the window.
* Sphere–coating interface: different bodies, no adhesion, frictionless.  ``interbody =
  "pressure"`` (default): only compressive pressure and artificial viscosity act across it, at the
  kernel's reach, so the bodies meet across a gap of a fraction of h; ``"contact"``: a penalty
  that acts only where the particles' surfaces overlap, with the stiffness of the material
  between the centres (``SolverParams.interbody_contact``, ``pair_terms::contact_coef``).
* 2D is plane strain (a cylinder, not a sphere): the reduction is measured against 3D by the
  study (run ``ref3d-*``).

Outputs: crater depth (permanent downward displacement of the original surface particles,
end of the window), peak surface depression (the same during contact, elastic + permanent),
crater width / area, peak penetration of the sphere (its lowest surface, particle centre −
dx/2, below the original surface level; negative when SPH's kernel-range contact, ~h, keeps
it above), per-body kinetic / internal / total
energy histories, sphere flattening, von Mises fields (VTU frames and a snapshot at peak
penetration).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sph_ext.absorbing import DEFAULT_STRENGTH
from sph_scenes import av_switch_param, damage_radius_param, run_recorded
from tbcrun import Config, ConfigError, param
from tbcrun.config import replace

RHO_ALUMINA = 3420.0
G_ALUMINA = 108e9
NU_ALUMINA = 0.22


@dataclass(frozen=True)
class ImpactConfig(Config):
    dim: int = param(2, doc="2 = plane strain, 3 = full 3D", choices=(2, 3))
    dx_m: float = param(2.5e-6, unit="m", doc="particle spacing", gt=0.0)
    sphere_diameter_m: float = param(60e-6, unit="m", doc="sphere diameter", gt=0.0)
    width_m: float = param(500e-6, unit="m", doc="block width (x and y)", gt=0.0)
    depth_m: float = param(125e-6, unit="m", doc="block depth (JH-2 layer + support)", gt=0.0)
    jh2_layer_m: float = param(25e-6, unit="m", doc="top layer with JH-2 strength", ge=0.0)
    vx_m_per_s: float = param(0.0, unit="m/s", doc="tangential velocity of the sphere")
    vz_m_per_s: float = param(200.0, unit="m/s", doc="normal velocity of the sphere (towards the block)", gt=0.0)
    coating_strength: str = param("jh2", doc="strength of the top layer", choices=("jh2", "elastic"))
    t_contact_window_s: float = param(120e-9, unit="s", doc="simulated time after first contact", gt=0.0)
    gap_m: float = param(0.0, unit="m", doc="initial gap sphere-surface (0: one dx)", ge=0.0)
    frames: int = param(6, doc="VTU frames written", ge=0)
    record_every: int = param(10, doc="steps between history rows", ge=1)
    av_alpha: float = param(1.0, doc="artificial viscosity alpha", ge=0.0)
    av_beta: float = param(2.0, doc="artificial viscosity beta", ge=0.0)
    av_switch: str = av_switch_param()
    cfl: float = param(0.3, doc="CFL number", gt=0.0, le=1.0)
    lattice_jitter: float = param(0.0, doc="random displacement of the block's particles from their lattice sites, "
                                  "uniform in +-lattice_jitter dx along each axis (seeded by ``seed``; 0: the perfect "
                                  "lattice). A perturbation far below any physical scale: an ensemble of seeds says "
                                  "how much of a result the lattice's symmetry sets (issue #24)", ge=0.0, lt=0.5,
                                  record_default=False)
    seed: int = param(0, doc="seed of the lattice jitter", ge=0, record_default=False)
    interbody: str = param("pressure", doc="how the sphere and the coating meet: 'pressure' (compressive pressure "
                           "and AV across the interface at the kernel's reach) or 'contact' (a frictionless penalty "
                           "where the particles' surfaces overlap, with the materials' own stiffness; issue #24; "
                           "SolverParams.interbody_contact)", choices=("pressure", "contact"), record_default=False)
    damage_reference_dx_m: float = param(0.0, unit="m", doc="crack band of the JH-2 layer's damage: its "
                                         "fracture strain scaled by this dx over the run's dx, so that the "
                                         "damage energy per crack area does not change with dx (issue #24; "
                                         "0: the SPEC constants at every dx; see "
                                         "sph_ext.materials.crack_band_scale)", ge=0.0, record_default=False)
    absorbing_layer_m: float = param(0.0, unit="m", doc="absorbing layer added below the block and at its sides "
                                     "(0: the SPEC block with its fixed bottom; see sph_ext.absorbing)", ge=0.0,
                                     record_default=False)
    absorbing_strength: float = param(DEFAULT_STRENGTH, doc="zeta_max L / c of the absorbing layer", gt=0.0,
                                      record_default=False)
    damage_radius_m: float = damage_radius_param("the top layer", ". Excludes the crack band (damage_reference_dx_m), the other regularisation")

    def validate(self) -> None:
        super().validate()
        if self.damage_radius_m > 0 and self.damage_reference_dx_m > 0:
            raise ConfigError(f"ImpactConfig: damage_radius_m = {self.damage_radius_m} and damage_reference_dx_m = "
                              f"{self.damage_reference_dx_m}: pick one regularisation of the JH-2 damage (the nonlocal "
                              "radius or the crack band), not both")


def sphere_mass(cfg: ImpactConfig) -> float:
    """Exact mass [kg] (2D: per unit depth, kg/m) of the sphere (disc)."""
    R = 0.5 * cfg.sphere_diameter_m
    return RHO_ALUMINA * (4.0 / 3.0 * math.pi * R**3 if cfg.dim == 3 else math.pi * R**2)


def build(cfg: ImpactConfig):
    """The scene: returns (sim, info) with index slices of the block and the sphere."""
    import sph_ext as sx
    from sph_ext import materials as M

    from geometry.spheres import sph_disc, sph_sphere

    d, dx = cfg.dim, cfg.dx_m
    sim = sx.Simulation(d, av_alpha=cfg.av_alpha, av_beta=cfg.av_beta, av_switch=cfg.av_switch, cfl=cfg.cfl,
                        interbody_contact=cfg.interbody == "contact")
    scale = M.crack_band_scale(dx, cfg.damage_reference_dx_m) if cfg.damage_reference_dx_m > 0 else 1.0
    top = sim.add_material(M.alumina("jh2" if cfg.coating_strength == "jh2" else "elastic",
                                     fracture_strain_scale=scale, damage_radius_m=cfg.damage_radius_m))
    sup_mat = M.alumina("elastic")
    sup = sim.add_material(sup_mat)
    ball = sim.add_material(M.alumina("elastic"))
    hw = 0.5 * cfg.width_m
    L = cfg.absorbing_layer_m
    xb = block_lattice(cfg)
    z = xb[:, -1]
    fixed = (z < -cfg.depth_m - L + 2.0 * dx).astype(np.int8)
    in_top = _in_layer(cfg, xb)
    zeta = None
    if L > 0:   # a coating on a thick substrate: the waves leaving the SPEC block are damped, not reflected
        from sph_ext import absorbing
        eos = sup_mat.eos   # the support's alumina: bulk modulus rho0 C^2 of its Mie-Grueneisen EOS
        c = absorbing.longitudinal_wave_speed(eos.rho0, eos.rho0 * eos.C ** 2, sup_mat.strength.G)
        zeta = absorbing.layer_rates(xb, [-hw] * (d - 1) + [-cfg.depth_m], [hw] * (d - 1) + [np.inf], L, c,
                                     cfg.absorbing_strength)
    s_top = sim.add_block(xb[in_top], top, dx, body=0, fixed=fixed[in_top], damping=None if zeta is None else zeta[in_top])
    s_sup = sim.add_block(xb[~in_top], sup, dx, body=0, fixed=fixed[~in_top],
                          damping=None if zeta is None else zeta[~in_top])
    R = 0.5 * cfg.sphere_diameter_m
    gap = cfg.gap_m if cfg.gap_m > 0 else dx
    z_top = surface_z(cfg, xb)
    centre = [0.0] * (d - 1) + [z_top + R + gap]
    body = sph_sphere(R, dx, centre) if d == 3 else sph_disc(R, dx, centre)
    xs = np.asarray(body.positions_m) if hasattr(body, "positions_m") else np.asarray(body.positions)
    vel = [cfg.vx_m_per_s] + [0.0] * (d - 2) + [-cfg.vz_m_per_s]
    # the lattice volume dx^d per particle; rescale the density so the sphere has its exact mass
    rho = RHO_ALUMINA
    s_ball = sim.add_block(xs, ball, dx, body=1, velocity=vel, rho=rho)
    nb = len(xb)
    # the JH-2 particles inside the SPEC block's footprint (all of them without an absorbing layer):
    # the damaged fraction is taken over these, so that a layer does not change its denominator
    lateral = np.abs(xb[in_top, :-1]) <= hw
    top_inner = s_top.start + np.nonzero(np.all(lateral, axis=1))[0]
    info = dict(n_block=nb, n_sphere=len(xs), block_x0=block_x0(cfg, xb),
                sphere_x0=xs, z_surface=z_top, gap=gap, radius=R, top_inner=top_inner,
                slices=dict(top=s_top, support=s_sup, sphere=s_ball))
    return sim, info


def _von_mises(S: np.ndarray) -> np.ndarray:
    d = S.shape[1]
    tr = np.einsum("nii->n", S)
    j2 = 0.5 * (np.einsum("nij,nij->n", S, S) + (tr**2 / (3 - d) if d < 3 else 0.0))
    return np.sqrt(3.0 * j2)


CRATER_SMOOTHING_M = 5e-6       # Gaussian width of the smoothed crater depth (fixed, not a dx multiple)
CRATER_THRESHOLD_M = 0.1e-6     # depth threshold of the fixed-threshold crater area


def crater(x0: np.ndarray, x1: np.ndarray, z_surface: float, dx: float, dim: int, radius: float,
           x_centre=None, smoothing_m: float = CRATER_SMOOTHING_M, threshold_m: float = CRATER_THRESHOLD_M):
    """Crater from the original surface particles (top row, initial z > z_surface - dx).

    depth(x) = z0 - z (downward displacement, clipped at 0); returns depth_m (maximum),
    width_m (2D: extent where depth > dx/4) or area_m2 (3D: projected area where depth > dx/4),
    volume (2D: cross-section area m^2; 3D: m^3) and the profile (x, depth) along the x axis.

    Two measures with fixed physical lengths in place of particle-based ones, kept beside the old
    ones (grid convergence of ch3, issue 24):

    * ``depth_smoothed_m``: the profile (depth against the particles' final x, linearly
      interpolated onto a fixed 0.05 µm grid) averaged with a Gaussian weight
      exp(-((x - x_d)/smoothing_m)^2) around the deepest particle x_d.  ``depth_m`` is the
      displacement of one particle, the deepest of the few (dx 5 µm) or many (dx 0.625 µm) that
      rest on the crater floor: a maximum over more samples of a floor with particle-scale
      roughness rises with the count alone.  The smoothed depth weighs the same physical width of
      the floor at every dx.  (Both carry the top row's extra squeeze against the sphere, 0.4-0.8
      dx more than the row below, measured; it vanishes with dx.)
    * ``area_fixed_m2`` (2D: cross-section m^2, 3D: projected m^2): as ``area_m2`` with a fixed
      depth threshold ``threshold_m`` in place of dx/4, which moves with the resolution.
    """
    top = x0[:, -1] > z_surface - dx
    dep = np.clip(x0[top, -1] - x1[top, -1], 0.0, None)
    xy = x1[top, :-1]
    thr = 0.25 * dx
    out = dict(depth_m=float(dep.max()) if dep.size else 0.0)
    hit = dep > thr
    fixed = dep > threshold_m
    if dim == 2:
        out["width_m"] = float(np.ptp(xy[hit, 0]) + dx) if hit.any() else 0.0
        out["area_m2"] = float(dep[hit].sum() * dx)            # cross-section area per unit depth
        out["area_fixed_m2"] = float(dep[fixed].sum() * dx)
        out["volume_m3"] = out["area_m2"]
        order = np.argsort(xy[:, 0])
        out["profile_x_m"] = xy[order, 0]
        out["profile_depth_m"] = dep[order]
    else:
        out["area_m2"] = float(hit.sum() * dx * dx)
        out["area_fixed_m2"] = float(fixed.sum() * dx * dx)
        out["width_m"] = float(np.ptp(xy[hit, 0]) + dx) if hit.any() else 0.0
        out["volume_m3"] = float(dep[hit].sum() * dx * dx)
        band = np.abs(x0[top, 1]) < 0.5 * dx + 1e-12
        order = np.argsort(xy[band, 0])
        out["profile_x_m"] = xy[band, 0][order]
        out["profile_depth_m"] = dep[band][order]
    out["depth_smoothed_m"] = smoothed_depth(out["profile_x_m"], out["profile_depth_m"], smoothing_m)
    return out


def smoothed_depth(x: np.ndarray, depth: np.ndarray, smoothing_m: float = CRATER_SMOOTHING_M,
                   sample_m: float = 0.05e-6) -> float:
    """Gaussian-weighted mean [m] of a crater profile (depth against x, both m) around its deepest
    point, the profile linearly interpolated onto a grid of spacing ``sample_m`` within 4 widths."""
    if len(x) == 0:
        return 0.0
    xd = float(x[int(np.argmax(depth))])
    xs = np.arange(xd - 4.0 * smoothing_m, xd + 4.0 * smoothing_m + 0.5 * sample_m, sample_m)
    w = np.exp(-(((xs - xd) / smoothing_m) ** 2))
    return float(np.sum(w * np.interp(xs, x, depth)) / np.sum(w))


def block_lattice(cfg: ImpactConfig) -> np.ndarray:
    """The coating block's particles [m] as laid out before the split into the JH-2 layer and the
    support (the absorbing band included), rows (x, [y,] z), z = 0 the top of the lattice cells."""
    import sph_ext as sx

    d, hw, L = cfg.dim, 0.5 * cfg.width_m, cfg.absorbing_layer_m
    x = np.asarray(sx.lattice([-hw - L] * (d - 1) + [-cfg.depth_m - L], [hw + L] * (d - 1) + [0.0], cfg.dx_m))
    if cfg.lattice_jitter > 0:   # the same draw for the same seed: the measures rebuild these positions
        rng = np.random.default_rng(cfg.seed)
        x = x + rng.uniform(-cfg.lattice_jitter, cfg.lattice_jitter, x.shape) * cfg.dx_m
    return x


def _in_layer(cfg: ImpactConfig, xb: np.ndarray) -> np.ndarray:
    return xb[:, -1] > -cfg.jh2_layer_m


def surface_z(cfg: ImpactConfig, xb: np.ndarray | None = None) -> float:
    """The original surface [m]: the top particle row's centre + dx/2, that of the lattice sites
    (a jittered lattice keeps its nominal surface)."""
    if cfg.lattice_jitter > 0:
        return surface_z(replace(cfg, lattice_jitter=0.0))
    xb = block_lattice(cfg) if xb is None else xb
    return float(xb[:, -1].max()) + 0.5 * cfg.dx_m


def block_x0(cfg: ImpactConfig, xb: np.ndarray | None = None) -> np.ndarray:
    """The block's initial positions [m] in the simulation's order (JH-2 layer, then support): the
    rows of ``final_x_m`` in a run's ``fields.npz`` up to ``n_block``."""
    xb = block_lattice(cfg) if xb is None else xb
    top = _in_layer(cfg, xb)
    return np.concatenate([xb[top], xb[~top]])


def displacement_at_depth(x0: np.ndarray, x1: np.ndarray, z_surface: float, dx: float, dim: int,
                          depth0_m: float, smoothing_m: float = CRATER_SMOOTHING_M) -> dict:
    """Permanent downward displacement [m] of the material that lay ``depth0_m`` below the original
    surface ``z_surface`` (x0 initial, x1 final positions, m): its deepest value and its value
    smoothed over ``smoothing_m`` (as :func:`crater`), each interpolated linearly in initial depth
    between the particle rows that bracket ``depth0_m`` (row k lies at (k + 1/2) dx).

    The crater depth of :func:`crater` is the top row's, and the top row lies dx/2 below the
    surface and is one particle thick: a layer whose depth and thickness move with dx.  This
    measure follows the same material at every dx.  Refused for a depth above the top row's
    centre (dx/2) or below the block's rows."""
    if not depth0_m >= 0.5 * dx:
        raise ValueError(f"depth0_m = {depth0_m:.3g} m lies above the top row's centre (dx/2 = {0.5 * dx:.3g} m)")
    k = int(np.floor(depth0_m / dx - 0.5))
    w = depth0_m / dx - 0.5 - k
    vals = []
    for row in (k, k + 1):
        z_row = z_surface - row * dx   # the row's initial z lies within dx below this
        sel = (x0[:, -1] <= z_row) & (x0[:, -1] > z_row - dx)
        if not sel.any():
            raise ValueError(f"depth0_m = {depth0_m:.3g} m: no particle row at {(row + 0.5) * dx:.3g} m depth")
        c = crater(x0[sel], x1[sel], z_row, dx, dim, 0.0, smoothing_m=smoothing_m)   # the row as its top row
        vals.append((c["depth_m"], c["depth_smoothed_m"]))
    return dict(max_m=(1 - w) * vals[0][0] + w * vals[1][0], smoothed_m=(1 - w) * vals[0][1] + w * vals[1][1])


#: initial depths [m] below the original surface at which ch3's grid convergence follows the material
FIXED_DEPTHS_M = (2.5e-6, 5e-6)


def fixed_depth_key(depth0_m: float, smoothed: bool = False) -> str:
    """Metric name of :func:`displacement_at_depth` at ``depth0_m`` (e.g. ``displacement_2.5um_m``)."""
    return f"displacement_{depth0_m * 1e6:g}um{'_smoothed' if smoothed else ''}_m"


def fixed_depth_metrics(cfg: ImpactConfig, final_x: np.ndarray, depths_m=FIXED_DEPTHS_M) -> dict:
    """:func:`displacement_at_depth` at each of ``depths_m`` for a run of ``cfg`` whose final
    positions are ``final_x`` (all particles, the block's first, as ``fields.npz`` holds them);
    None at a depth above the top row's centre (dx/2), where the dx cannot place it."""
    xb = block_lattice(cfg)
    x0 = block_x0(cfg, xb)
    return displacements_at_depths(x0, np.asarray(final_x)[: len(x0)], surface_z(cfg, xb), cfg.dx_m, cfg.dim,
                                   depths_m)


def displacements_at_depths(x0: np.ndarray, x1: np.ndarray, z_surface: float, dx: float, dim: int,
                            depths_m=FIXED_DEPTHS_M) -> dict:
    """:func:`displacement_at_depth` at each of ``depths_m`` as metrics named by
    :func:`fixed_depth_key` (deepest and smoothed), for any block of initial / final positions
    ``x0`` / ``x1`` [m]; None at a depth above the top row's centre (dx/2)."""
    out = {}
    for d0 in depths_m:
        if d0 < 0.5 * dx:
            out[fixed_depth_key(d0)] = out[fixed_depth_key(d0, True)] = None
            continue
        r = displacement_at_depth(x0, x1, z_surface, dx, dim, d0)
        out[fixed_depth_key(d0)] = r["max_m"]
        out[fixed_depth_key(d0, True)] = r["smoothed_m"]
    return out


def contact_interval(t, pz, frac=0.02):
    """Contact start/end [s] from the sphere's normal momentum history: the interval where the
    contact force |dp_z/dt| exceeds ``frac`` of its maximum (None if it never ends in the window)."""
    f = np.abs(np.gradient(pz, t))
    if f.max() <= 0:
        return None, None
    on = np.nonzero(f > frac * f.max())[0]
    t0 = float(t[on[0]])
    t1 = float(t[on[-1]]) if on[-1] < len(t) - 2 else None
    return t0, t1


def run(cfg: ImpactConfig, outdir, progress=None) -> dict:
    """Run the impact; writes ``history.csv``, ``fields.npz``, ``vtu/series.pvd``; returns metrics."""
    import sph_ext as sx

    outdir = Path(outdir)
    sim, info = build(cfg)
    s = sim.build()
    nb, ns = info["n_block"], info["n_sphere"]
    sph = slice(nb, nb + ns)
    m_ball = float(np.sum(s.mass[sph]))
    ke0 = 0.5 * m_ball * (cfg.vx_m_per_s**2 + cfg.vz_m_per_s**2)
    p0 = np.array([cfg.vx_m_per_s, -cfg.vz_m_per_s]) * m_ball
    t_first = info["gap"] / cfg.vz_m_per_s
    t_end = t_first + cfg.t_contact_window_s
    zs = info["z_surface"]
    best = dict(pen=-1.0)
    contact_t0 = contact_t1 = None
    top_rows = np.nonzero(info["block_x0"][:, -1] > zs - cfg.dx_m)[0]
    z0_top = info["block_x0"][top_rows, -1]

    def snapshot(tag):
        return dict(x=np.array(s.x), vm=_von_mises(np.array(s.S)), damage=np.array(s.damage),
                    p=np.array(s.p), t=s.time, tag=tag)

    def record():
        nonlocal best
        x = np.array(s.x[sph])
        v = np.array(s.v[sph])
        en = s.energies()
        pen = zs - (float(x[:, -1].min()) - 0.5 * cfg.dx_m)   # lowest sphere surface below z_surface
        ext = float(np.ptp(x[:, -1])) + cfg.dx_m
        row = dict(time_s=s.time, step=s.steps, dt_s=s.dt,
                   penetration_m=pen, sphere_extent_z_m=ext,
                   surface_depression_m=float(np.max(z0_top - np.array(s.x[top_rows, -1]))),
                   sphere_vx_m_per_s=float(np.sum(s.mass[sph] * v[:, 0]) / m_ball),
                   sphere_vz_m_per_s=float(np.sum(s.mass[sph] * v[:, -1]) / m_ball),
                   vm_max_coating_Pa=float(_von_mises(np.array(s.S[:nb])).max()),
                   vm_max_sphere_Pa=float(_von_mises(np.array(s.S[sph])).max()),
                   p_max_Pa=float(np.max(s.p)),
                   damaged_fraction=float(np.mean(np.array(s.damage)[info["top_inner"]] > 0.99)))
        for key in ("kinetic", "internal", "constraint_work", "dissipation", "plastic_work"):
            row[f"{key}_coating_J"] = float(en[key][0])
            row[f"{key}_sphere_J"] = float(en[key][1])
        row["total_coating_J"] = row["kinetic_coating_J"] + row["internal_coating_J"]
        row["total_sphere_J"] = row["kinetic_sphere_J"] + row["internal_sphere_J"]
        if pen > best["pen"]:
            best = dict(pen=pen, snap=None, t=s.time)
            best["snap"] = snapshot("peak")
        return row

    hist, wall, n_frames = run_recorded(sim, s, t_end, cfg.record_every, cfg.frames,
                                        outdir, record, progress, progress_every=20)
    x1 = np.array(s.x)
    cr = crater(info["block_x0"], x1[:nb], zs, cfg.dx_m, cfg.dim, info["radius"])
    en = s.energies()
    H = {k: np.array([r[k] for r in hist]) for k in hist[0]}
    # balance: sum of kinetic + internal of both bodies minus external (constraint) work = KE0
    total = sum(float(en[k][b]) for k in ("kinetic", "internal") for b in range(2))
    ext_work = float(sum(en["constraint_work"]))
    damp_work = float(sum(en["damping_work"]))   # absorbing layer (<= 0; 0 without one)
    mom = np.array([np.sum(s.mass * np.array(s.v)[:, 0]), np.sum(s.mass * np.array(s.v)[:, -1])])
    contact_t0, contact_t1 = contact_interval(H["time_s"], H["sphere_vz_m_per_s"] * m_ball)
    snap = best["snap"]
    np.savez_compressed(outdir / "fields.npz", peak_x_m=snap["x"], peak_von_mises_Pa=snap["vm"],
                        peak_damage=snap["damage"], peak_t_s=snap["t"],
                        final_x_m=x1, final_von_mises_Pa=_von_mises(np.array(s.S)),
                        final_damage=np.array(s.damage), n_block=nb,
                        profile_x_m=cr["profile_x_m"], profile_depth_m=cr["profile_depth_m"],
                        **{f"h_{k}": v for k, v in H.items()})
    xs = x1[sph]
    metrics = dict(
        dim=cfg.dim, dx_m=cfg.dx_m, n_particles=int(s.n), n_sphere=ns, steps=int(s.steps),
        engine_wall_s=wall, particle_steps_per_s=s.n * s.steps / max(wall, 1e-9),
        vx_m_per_s=cfg.vx_m_per_s, vz_m_per_s=cfg.vz_m_per_s,
        speed_m_per_s=math.hypot(cfg.vx_m_per_s, cfg.vz_m_per_s),
        angle_from_normal_deg=math.degrees(math.atan2(cfg.vx_m_per_s, cfg.vz_m_per_s)),
        sphere_mass_kg=m_ball, sphere_mass_exact_kg=sphere_mass(cfg), kinetic_energy_0_J=ke0,
        crater_depth_m=cr["depth_m"], crater_width_m=cr["width_m"], crater_area_m2=cr["area_m2"],
        crater_volume_m3=cr["volume_m3"], crater_depth_smoothed_m=cr["depth_smoothed_m"],
        crater_area_fixed_m2=cr["area_fixed_m2"],
        peak_penetration_m=float(best["pen"]), t_peak_penetration_s=float(best["t"]),
        peak_surface_depression_m=float(H["surface_depression_m"].max()),
        contact_start_s=contact_t0, contact_end_s=contact_t1,
        contact_time_s=(contact_t1 - contact_t0) if (contact_t0 is not None and contact_t1 is not None) else None,
        rebound_vx_m_per_s=float(H["sphere_vx_m_per_s"][-1]), rebound_vz_m_per_s=float(H["sphere_vz_m_per_s"][-1]),
        kinetic_sphere_final_J=float(en["kinetic"][1]), internal_sphere_final_J=float(en["internal"][1]),
        kinetic_coating_final_J=float(en["kinetic"][0]), internal_coating_final_J=float(en["internal"][0]),
        plastic_work_coating_J=float(en["plastic_work"][0]),
        internal_coating_max_J=float(H["internal_coating_J"].max()),
        constraint_work_J=ext_work, energy_total_final_J=total,
        energy_balance_rel=(total - ext_work - damp_work - ke0) / ke0,
        absorbing_layer_m=cfg.absorbing_layer_m, absorbed_energy_J=max(0.0, -damp_work),
        energy_drift=float(s.energy_drift),
        momentum_final_kg_m_per_s=mom.tolist(), momentum_initial_kg_m_per_s=p0.tolist(),
        sphere_flattening_max=float(1.0 - H["sphere_extent_z_m"].min() / H["sphere_extent_z_m"][0]),
        sphere_flattening_final=float(1.0 - (np.ptp(xs[:, -1]) + cfg.dx_m) / H["sphere_extent_z_m"][0]),
        vm_max_coating_Pa=float(H["vm_max_coating_Pa"].max()), vm_max_sphere_Pa=float(H["vm_max_sphere_Pa"].max()),
        p_max_Pa=float(H["p_max_Pa"].max()), damaged_fraction_top=float(H["damaged_fraction"][-1]),
        t_end_s=float(s.time), vtu_frames=n_frames,
    )
    (outdir / "scene_metrics.json").write_text(json.dumps(metrics, indent=1, default=float))
    return metrics
