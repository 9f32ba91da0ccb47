"""Shared driver of the uniaxial virtual tests (compression and tension) on YADE.

Specimen: a seeded random dense packing of the bonded material in a box
W × W × H (H = ``height_ratio`` · W, SPEC §1: H = 2 W), axis z.  The particles
of the bottom and top layers (``platen_layer`` mean diameters thick) form two
rigid platens: their axial velocity is prescribed (±v, ramped up linearly over
``ramp_fraction`` of the run to peak), their lateral motion and rotation are
free, so the platens are rigid axially and frictionless laterally.  The platen
particles stay bonded to the specimen: in tension they pull the end layers
apart (SPEC §1 b); in compression they act as ideally lubricated platens.

Measured quantities (tension positive in the raw history):

* axial stress σ = (F_bot,z − F_top,z) / (2 W²) from the contact forces on the
  platen particles (internal platen forces cancel in each sum);
* strains from a gauge: the least-squares affine displacement field
  u(x) = G (x − x̄) + c over the particles of the middle half of the height,
  ε = (G + Gᵀ)/2, so platen and contact-end compliance stay out of E and ν;
* E = dσ/dε_zz and ν = −dε_lat/dε_zz (ε_lat = (ε_xx + ε_yy)/2), both fitted
  over the linear part: |σ| ∈ [``fit_lo``, ``fit_hi``] · |σ_peak| before the peak
  and fewer than ``damage_limit`` of the bonds broken;
* peak stress, and broken bonds (tensile / shear) along the history.

The run stops when |σ| falls below ``stop_drop`` · |σ_peak| after the peak, or at
``max_strain``.  A run that goes unstable stops with :class:`UnstableRun`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tbcrun.config import Config, param

try:  # as a package module and as a script in a YADE session
    from .bonded_material import (MaterialConfig, UnstableRun, add_spheres, bond_counts,
                                  check_stable, create_bonds, cubic_lattice, dense_packing,
                                  engines, make_material, stable_time_step)
except ImportError:  # pragma: no cover
    from bonded_material import (MaterialConfig, UnstableRun, add_spheres, bond_counts,  # type: ignore
                                 check_stable, create_bonds, cubic_lattice, dense_packing,
                                 engines, make_material, stable_time_step)


@dataclass(frozen=True)
class UniaxialConfig(Config):
    """A uniaxial virtual test: specimen, loading and measurement settings."""

    material: MaterialConfig = param(MaterialConfig(), doc="bonded material")
    mode: str = param("compression", doc="loading direction", choices=("compression", "tension"))
    width_m: float = param(60e-6, unit="m", doc="specimen width W (square section)", gt=0.0)
    height_ratio: float = param(2.0, doc="height / width", gt=0.0, le=10.0)
    packing_seed: int = param(1, doc="seed of the random dense packing", ge=0)
    packing: str = param("random", doc="random dense packing, or a simple cubic lattice of "
                         "touching equal spheres (verification)", choices=("random", "cubic"))
    strain_rate_1_per_s: float = param(0.0, unit="1/s",
                                       doc="platen strain rate; 0 = from steps_to_peak", ge=0.0)
    steps_to_peak: int = param(8000, doc="time steps to reach the expected peak strain "
                               "(sets the rate when strain_rate_1_per_s = 0)", ge=100)
    expected_peak_strain: float = param(0.0, doc="expected peak strain; 0 = from the mode "
                                        "(compression 1.3e-2, tension sigma_t/E)", ge=0.0, lt=1.0)
    ramp_fraction: float = param(0.1, doc="fraction of steps_to_peak over which v ramps up",
                                 ge=0.0, le=1.0)
    platen_layer: float = param(1.0, doc="platen layer thickness in mean diameters", gt=0.0, le=5.0)
    record_every: int = param(0, doc="steps between records; 0 = steps_to_peak / 400 "
                              "(peak sampled to ~0.25 %)", ge=0)
    max_strain: float = param(0.05, doc="stop at this platen strain", gt=0.0, lt=0.5)
    stop_drop: float = param(0.7, doc="stop when |sigma| < stop_drop |peak| after the peak",
                             gt=0.0, lt=1.0)
    fit_lo: float = param(0.02, doc="lower end of the linear fit window, fraction of peak",
                          ge=0.0, lt=1.0)
    damage_limit: float = param(0.01, doc="linear part ends when this fraction of the bonds "
                                "has broken", gt=0.0, le=1.0)
    fit_hi: float = param(0.5, doc="upper end of the linear fit window, fraction of peak",
                          gt=0.0, le=1.0)

    def validate(self) -> None:
        from tbcrun.config import ConfigError

        if self.fit_hi <= self.fit_lo:
            raise ConfigError(f"{type(self).__name__}.fit_hi = {self.fit_hi}: must be > fit_lo "
                              f"= {self.fit_lo}")

    @property
    def height_m(self) -> float:
        return self.height_ratio * self.width_m

    @property
    def peak_strain_guess(self) -> float:
        if self.expected_peak_strain > 0:
            return self.expected_peak_strain
        m = self.material
        if self.mode == "compression":
            return 1.3e-2
        return max(3e-4, m.tensile_strength_Pa / m.young_Pa)


def affine_strain(x0: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Symmetric small strain of the least-squares affine map x0 -> x (3 × 3)."""
    xc = x0 - x0.mean(axis=0)
    u = (x - x0) - (x - x0).mean(axis=0)
    G, *_ = np.linalg.lstsq(xc, u, rcond=None)  # u ≈ xc @ G  => grad u = G.T
    grad = G.T
    return 0.5 * (grad + grad.T)


def linear_fit(x: np.ndarray, y: np.ndarray) -> float:
    """Slope of the least-squares line through (x, y)."""
    if len(x) < 3:
        return float("nan")
    return float(np.polyfit(x, y, 1)[0])


def elastic_constants(stress: np.ndarray, eps_ax: np.ndarray, eps_lat: np.ndarray,
                      lo: float, hi: float, broken: np.ndarray | None = None,
                      bonds0: int = 0, damage_limit: float = 0.01) -> tuple[float, float]:
    """(E, ν) from the linear part of the loading branch.

    The linear part: the pre-peak points with ``lo`` ≤ |σ|/|σ_peak| ≤ ``hi`` and,
    when ``broken`` is given, fewer than ``damage_limit`` · ``bonds0`` broken bonds
    (a bonded packing with UCS/T ≈ 23 cracks laterally long before its peak; the
    dilatancy of that damage is not Poisson's ratio).
    """
    ipk = int(np.argmax(np.abs(stress)))
    s = np.abs(stress[: ipk + 1])
    peak = s[-1] if len(s) else 0.0
    m = (s >= lo * peak) & (s <= hi * peak)
    if broken is not None and bonds0 > 0:
        m &= broken[: ipk + 1] <= damage_limit * bonds0
    E = linear_fit(eps_ax[: ipk + 1][m], stress[: ipk + 1][m])
    nu = -linear_fit(eps_ax[: ipk + 1][m], eps_lat[: ipk + 1][m])
    return E, nu


def build_uniaxial(cfg: UniaxialConfig) -> dict[str, object]:
    """Create the specimen, bonds and platens in YADE's global ``O``.

    Returns the handles the loading loop needs (ids of platens and gauge, the
    reference positions, the platen speed).  In a YADE session the platens then
    move at their final speed with a plain ``O.run()``.
    """
    from yade import O

    mc = cfg.material
    W, H = cfg.width_m, cfg.height_m
    O.reset()
    mat = make_material(mc)
    if cfg.packing == "cubic":
        n = (max(1, round(W / (2 * mc.radius_m))),) * 2 + (max(2, round(H / (2 * mc.radius_m))),)
        sph = cubic_lattice(n, mc.radius_m)
    else:
        sph = dense_packing((W, W, H), mc.radius_m, mc.radius_spread, cfg.packing_seed)
    ids = add_spheres(sph, mat, mc.block_rotations)
    O.engines = engines(mc)
    bonds0 = create_bonds(mc)
    dt_limit = stable_time_step()
    z, r = sph[:, 2], sph[:, 3]
    layer = cfg.platen_layer * 2.0 * mc.radius_m
    zmin, zmax = (z - r).min(), (z + r).max()
    bot = [i for i, zz, rr in zip(ids, z, r) if zz - rr < zmin + 0.999 * layer]
    top = [i for i, zz, rr in zip(ids, z, r) if zz + rr > zmax - 0.999 * layer]
    if set(bot) & set(top):
        raise ValueError("platen layers overlap: specimen too short for the platen_layer")
    ends = set(bot) | set(top)
    zc = 0.5 * (zmin + zmax)
    gauge = [i for i, zz in zip(ids, z) if abs(zz - zc) < H / 4 and i not in ends]
    sign = -1.0 if cfg.mode == "compression" else 1.0
    rate = cfg.strain_rate_1_per_s or cfg.peak_strain_guess / (cfg.steps_to_peak * O.dt)
    v_end = 0.5 * rate * H
    for i in bot + top:
        O.bodies[i].state.blockedDOFs = "zXYZ" if mc.block_rotations else "z"
    for i in top:
        O.bodies[i].state.vel = (0, 0, sign * v_end)
    for i in bot:
        O.bodies[i].state.vel = (0, 0, -sign * v_end)
    return {"ids": ids, "top": top, "bot": bot, "gauge": gauge, "sign": sign, "rate": rate,
            "v_end": v_end, "bonds0": bonds0, "dt_limit": dt_limit,
            "x0": np.array([O.bodies[i].state.pos for i in gauge]),
            "L0": float(np.mean([O.bodies[i].state.pos[2] for i in top])
                        - np.mean([O.bodies[i].state.pos[2] for i in bot]))}


def run_uniaxial(cfg: UniaxialConfig, progress=None, *, workdir=None,
                 checkpoint_every_s: float = 0.0, resume_from: tuple | list = (),
                 log=None) -> dict[str, object]:
    """Build and run one uniaxial test in YADE's global ``O``; returns history and results.

    ``checkpoint_every_s`` > 0 saves the scene and the loop's state to ``workdir/checkpoint``
    every that many seconds of wall time; ``resume_from`` are folders (newest first) whose
    checkpoint of this configuration the run continues from
    (:class:`yade_scripts.checkpoint.LoopCheckpoints`).
    """
    from yade import O

    try:
        from yade_scripts import checkpoint as ck
    except ImportError:  # pragma: no cover  (as a script in a YADE session)
        import checkpoint as ck  # type: ignore

    W, H = cfg.width_m, cfg.height_m
    ckp = ck.LoopCheckpoints(cfg, workdir, checkpoint_every_s, log)
    st = ckp.resume(resume_from) or {
        "sc": build_uniaxial(cfg), "steps": 0, "peak": 0.0, "peak_i": 0,
        "hist": {k: [] for k in ("t_s", "strain_platen", "strain_axial", "strain_lateral",
                                 "stress_Pa", "broken_tensile", "broken_shear")}}
    sc, hist = st["sc"], st["hist"]
    ids, top, bot, gauge = sc["ids"], sc["top"], sc["bot"], sc["gauge"]
    sign, rate, v_end, bonds0, dt_limit = (sc["sign"], sc["rate"], sc["v_end"], sc["bonds0"],
                                           sc["dt_limit"])
    x0, L0 = sc["x0"], sc["L0"]
    t_ramp = cfg.ramp_fraction * cfg.peak_strain_guess / rate
    A = W * W
    box_min, box_max = np.zeros(3), np.array([W, W, H])
    ended_by = ""
    every = cfg.record_every or max(5, int(cfg.peak_strain_guess / (rate * O.dt)) // 400)
    max_steps = int(cfg.max_strain / (rate * O.dt)) + every
    while st["steps"] < max_steps:
        t = O.time
        v = v_end * min(1.0, t / t_ramp) if t_ramp > 0 else v_end
        for i in top:
            O.bodies[i].state.vel = (O.bodies[i].state.vel[0], O.bodies[i].state.vel[1], sign * v)
        for i in bot:
            O.bodies[i].state.vel = (O.bodies[i].state.vel[0], O.bodies[i].state.vel[1], -sign * v)
        O.run(every, True)
        st["steps"] += every
        try:
            check_stable(ids, box_min, box_max, margin_m=W, dt_limit_s=dt_limit)
        except UnstableRun as exc:
            # fragments thrown off by a violent post-peak failure end the test; before
            # the peak (or a NaN) it is an instability and the run fails
            if ("lost" in str(exc) and st["peak"] > 0
                    and len(hist["t_s"]) - 1 > st["peak_i"] + 1):
                ended_by = str(exc)
                break
            raise
        f_top = sum(O.forces.f(i)[2] for i in top)
        f_bot = sum(O.forces.f(i)[2] for i in bot)
        if not (math.isfinite(f_top) and math.isfinite(f_bot)):
            raise UnstableRun(f"NaN platen force at step {O.iter}")
        sigma = (f_bot - f_top) / (2.0 * A)
        x = np.array([O.bodies[i].state.pos for i in gauge])
        eps = affine_strain(x0, x)
        ztop = np.mean([O.bodies[i].state.pos[2] for i in top])
        zbot = np.mean([O.bodies[i].state.pos[2] for i in bot])
        bc = bond_counts(None, cheap=True)
        hist["t_s"].append(O.time)
        hist["strain_platen"].append((ztop - zbot - L0) / L0)
        hist["strain_axial"].append(eps[2, 2])
        hist["strain_lateral"].append(0.5 * (eps[0, 0] + eps[1, 1]))
        hist["stress_Pa"].append(sigma)
        hist["broken_tensile"].append(bc["tensile"])
        hist["broken_shear"].append(bc["shear"])
        s = sign * sigma  # positive in the loading direction
        if s > st["peak"]:
            st["peak"], st["peak_i"] = s, len(hist["t_s"]) - 1
        peak, peak_i = st["peak"], st["peak_i"]
        if (peak > 0 and s < cfg.stop_drop * peak and len(hist["t_s"]) - 1 > peak_i
                and bc["tensile"] + bc["shear"] > 0):
            break
        if progress is not None:
            progress(min(1.0, st["steps"] / max_steps), f"{cfg.mode} step {O.iter}")
        ckp.maybe_save(st, st["steps"])
    peak, peak_i = st["peak"], st["peak_i"]
    h = {k: np.asarray(v, dtype=float) for k, v in hist.items()}
    stress_load = sign * h["stress_Pa"]
    E, nu = elastic_constants(stress_load, sign * h["strain_axial"], sign * h["strain_lateral"],
                              cfg.fit_lo, cfg.fit_hi, h["broken_tensile"] + h["broken_shear"],
                              int(bonds0["bonds"]), cfg.damage_limit)
    bc = bond_counts(bonds0["bonds"])
    reached_drop = bool(peak > 0 and stress_load[-1] < cfg.stop_drop * peak)
    return {
        "history": h,
        "peak_stress_Pa": float(peak),
        "peak_strain_platen": float(sign * h["strain_platen"][peak_i]),
        "young_Pa": E,
        "poisson": nu,
        "strain_rate_1_per_s": float(rate),
        "dt_s": float(O.dt),
        "dt_limit_s": float(dt_limit),
        "steps": int(O.iter),
        "n_particles": len(ids),
        "bonds_initial": int(bonds0["bonds"]),
        "bonds_per_particle": float(bonds0["bonds_per_particle"]),
        "bonds_intact": int(bc["intact"]),
        "broken_tensile": int(bc["tensile"]),
        "broken_shear": int(bc["shear"]),
        "post_peak_reached": reached_drop or bool(ended_by),
        "ended_by": ended_by or ("stress drop" if reached_drop else "strain limit"),
        **ckp.summary(),
    }


def summary_line(res: dict[str, object]) -> str:
    """One human line of a uniaxial result."""
    return (f"peak {res['peak_stress_Pa'] / 1e6:.1f} MPa, E {res['young_Pa'] / 1e9:.2f} GPa, "
            f"nu {res['poisson']:.3f}, {res['n_particles']} particles, "
            f"{res['bonds_per_particle']:.1f} bonds/particle, broken tensile/shear "
            f"{res['broken_tensile']}/{res['broken_shear']}, {res['steps']} steps, "
            f"{res['wall_s']:.1f} s")
