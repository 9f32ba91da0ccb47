"""Three-point bending of a notched beam (SENB, SPEC §1 c) on YADE: fracture toughness.

Beam of height W, thickness B, length L = S + 2·overhang with span S = 4 W
(ASTM E399), a central bottom notch of depth a = W/2 made by deleting every
bond that crosses the mid-span plane below height a (a sharp notch, one bond
length wide).  Supports: the bottom particles within half a mean diameter
of x = L/2 ± S/2, vertical motion fixed (the left one also horizontally, the
right one a roller).  Loader: the top particles within half a mean diameter of
mid-span move down at constant speed, horizontally free (a roller; fixing it
too turns the half-beams into struts and multiplies the load).  Thickness
direction free.

Measured: load P = (Σ F_z on the loader − Σ F_z on the supports)/2, as a running
mean over ``smooth`` records, against the loader deflection δ; the toughness from the peak load (ASTM E399 SE(B), Srawley 1976)::

    K_Ic = P_max S / (B W^1.5) f(a/W)         (tbc_analysis.analytic.toughness)

Limit worth knowing (used in the calibration report): a ligament of height
W − a cannot carry more than its fully plastic moment in tension,
M ≤ σ_t B (W − a)² / 2, so P_max ≤ 2 σ_t B (W − a)² / S and, at a/W = 1/2,
K_Ic ≤ 1.33 σ_t √W (f(0.5) = 2.66): the limit of a classical continuum.  The
bonded particles with bond moments also carry couple stresses, of relative size
~R/(W − a): the calibrated material gave 1.4 × that limit at W = 10 diameters.
Either way K grows only as √W (and √R) once σ_t is fixed.

Open in a session (runs the test with the calibrated material of
``calibration/params/tbc.json``; the scene stays in ``O``)::

    bin/yade yade_scripts/three_point_bend.py
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tbcrun.config import Config, ConfigError, param

from yade_scripts.bonded_material import (MaterialConfig, UnstableRun, add_spheres, bond_counts,
                                          bond_pairs, check_stable, create_bonds, dense_packing,
                                          engines, make_material, stable_time_step)


@dataclass(frozen=True)
class BendConfig(Config):
    """Notched three-point bend test (SENB)."""

    material: MaterialConfig = param(MaterialConfig(), doc="bonded material")
    height_m: float = param(60e-6, unit="m", doc="beam height W", gt=0.0)
    thickness_m: float = param(20e-6, unit="m", doc="beam thickness B", gt=0.0)
    span_ratio: float = param(4.0, doc="span / height S/W (E399: 4)", gt=1.0, le=20.0)
    overhang_ratio: float = param(0.25, doc="overhang beyond each support / W", ge=0.0, le=2.0)
    notch_ratio: float = param(0.5, doc="notch depth / height a/W", gt=0.0, lt=1.0)
    packing_seed: int = param(1, doc="seed of the random dense packing", ge=0)
    speed_m_per_s: float = param(0.0, unit="m/s", doc="loader speed; 0 = from steps_to_peak",
                                 ge=0.0)
    steps_to_peak: int = param(64000, doc="time steps to the expected peak deflection "
                               "(quasi-static: see calibration/README.md)", ge=100)
    ramp_fraction: float = param(0.1, doc="fraction of the time to peak for the speed ramp",
                                 ge=0.0, le=1.0)
    record_every: int = param(0, doc="steps between records; 0 = steps_to_peak / 400", ge=0)
    stop_drop: float = param(0.5, doc="stop when P < stop_drop P_max after the peak",
                             gt=0.0, lt=1.0)
    max_deflection_ratio: float = param(0.02, doc="stop at deflection / W", gt=0.0, le=0.5)
    whole_tail: bool = param(False, record_default=False, doc="end only when P < stop_drop "
                             "P_max beyond 1.5 x the peak deflection (or at max_deflection_ratio):"
                             " the whole softening tail, for the RILEM work of fracture; False: "
                             "also at P < 0.8 P_max beyond 2.5 x the peak deflection")
    smooth: int = param(40, doc="records in the running mean of the load (10 % of the "
                        "time to the expected peak)", ge=1)
    damping: float = param(0.7, doc="local damping in the bend test (quasi-static: the "
                           "slender beam's first bending period is thousands of steps)",
                           ge=0.0, lt=1.0)

    def validate(self) -> None:
        if self.thickness_m < 2.0 * self.material.radius_m * (1 + self.material.radius_spread):
            raise ConfigError(f"{type(self).__name__}.thickness_m = {self.thickness_m}: must "
                              "hold at least one particle diameter")

    @property
    def span_m(self) -> float:
        return self.span_ratio * self.height_m

    @property
    def length_m(self) -> float:
        return self.span_m + 2.0 * self.overhang_ratio * self.height_m

    @property
    def notch_m(self) -> float:
        return self.notch_ratio * self.height_m

    @property
    def peak_deflection_guess_m(self) -> float:
        """δ_peak ≈ 8 (σ_t/E) W: the unnotched elastic beam reaches ε = σ_t/E at
        δ = ε S²/(6W) = 2.67 ε W (S = 4W); the notch roughly triples the compliance."""
        m = self.material
        return 8.0 * m.tensile_strength_Pa / m.young_Pa * self.height_m


def toughness_bound_Pa_sqrt_m(tensile_strength_Pa: float, height_m: float,
                              notch_ratio: float = 0.5, span_ratio: float = 4.0) -> float:
    """Upper bound of the SENB K from a fully plastic tensile ligament.

    M ≤ σ_t B (W − a)²/2 (tension-only ligament, compression zone of zero
    height), P = 4M/S, K = P S/(B W^1.5) f(a/W) → K ≤ 2 σ_t (1 − a/W)² √W f(a/W).
    """
    from tbc_analysis.analytic.toughness import senb_geometry_factor

    x = notch_ratio
    return float(2.0 * tensile_strength_Pa * (1 - x) ** 2 * math.sqrt(height_m)
                 * float(senb_geometry_factor(x)))


def build(cfg: BendConfig) -> dict[str, object]:
    """Create beam, notch, supports and loader in ``O``; returns the handles."""
    from yade import O

    mc = cfg.material
    L, B, W = cfg.length_m, cfg.thickness_m, cfg.height_m
    O.reset()
    mat = make_material(mc)
    sph = dense_packing((L, B, W), mc.radius_m, mc.radius_spread, cfg.packing_seed)
    ids = add_spheres(sph, mat, mc.block_rotations)
    O.engines = engines(mc)
    create_bonds(mc)
    xm = 0.5 * L
    x, z, r = sph[:, 0], sph[:, 2], sph[:, 3]
    zmin, zmax = (z - r).min(), (z + r).max()
    # the notch: delete the bonds crossing x = xm below z = zmin + a
    cut = 0
    for i in list(O.interactions):
        p1, p2 = O.bodies[i.id1].state.pos, O.bodies[i.id2].state.pos
        if (p1[0] - xm) * (p2[0] - xm) < 0 and 0.5 * (p1[2] + p2[2]) < zmin + cfg.notch_m:
            O.interactions.erase(i.id1, i.id2)
            cut += 1
    bonds0 = len(bond_pairs())
    import yade_scripts.bonded_material as bm

    if bm._TRACKER is not None:  # the notch is not a crack: count from here on
        bm._TRACKER = bm.BondTracker()
    newton = next(e for e in O.engines if type(e).__name__ == "NewtonIntegrator")
    newton.damping = cfg.damping
    dt_limit = stable_time_step()
    d = 2.0 * mc.radius_m
    half_span = 0.5 * cfg.span_m
    # narrow supports and loader: the particles of the bottom (top) layer nearest to the
    # support (load) line, within half a diameter of it or of the nearest one; a wide
    # group of particles fixed in z would clamp the beam and carry a moment
    def nearest(x_line: float, layer: np.ndarray) -> list[int]:
        cand = np.flatnonzero(layer)
        if len(cand) == 0:
            return []
        dist = np.abs(x[cand] - x_line)
        keep = cand[dist <= max(0.5 * d, dist.min() + 0.25 * d)]
        return [ids[k] for k in keep]

    bottom = (z - r) < zmin + d
    top = (z + r) > zmax - d
    sup_l = nearest(xm - half_span, bottom)
    sup_r = nearest(xm + half_span, bottom)
    loader = nearest(xm, top)
    if not (sup_l and sup_r and loader):
        raise ValueError("beam too small: no particles found for a support or the loader")
    rot = "XYZ" if mc.block_rotations else ""
    for i in sup_l:
        O.bodies[i].state.blockedDOFs = "xz" + rot
    for i in sup_r:
        O.bodies[i].state.blockedDOFs = "z" + rot
    speed = cfg.speed_m_per_s or cfg.peak_deflection_guess_m / (cfg.steps_to_peak * O.dt)
    for i in loader:  # a roller: horizontal motion free (fixing it makes a strut, not a beam)
        O.bodies[i].state.blockedDOFs = "z" + rot
        O.bodies[i].state.vel = (0, 0, -speed)
    return {"ids": ids, "loader": loader, "supports": sup_l + sup_r, "speed": speed,
            "bonds0": bonds0, "notch_bonds_cut": cut, "dt_limit": dt_limit,
            "z0_loader": float(np.mean([O.bodies[i].state.pos[2] for i in loader]))}


def run(cfg: BendConfig, progress=None, *, workdir=None, checkpoint_every_s: float = 0.0,
        resume_from: tuple | list = (), log=None) -> dict[str, object]:
    """Load to failure; returns load–deflection history, P_max, K_Ic and crack counts.

    A long bend (the 240 µm beam of the size study: hours of a core) survives a kill:
    ``checkpoint_every_s`` > 0 saves the scene and the loop's state to
    ``workdir/checkpoint`` every that many seconds of wall time
    (:mod:`yade_scripts.checkpoint`), and ``resume_from`` are folders (newest first)
    whose checkpoint of this configuration the run continues from (another
    configuration's is refused).
    """
    from yade import O

    from tbc_analysis.analytic.toughness import senb_toughness
    from yade_scripts import checkpoint as ck

    ckp = ck.LoopCheckpoints(cfg, workdir, checkpoint_every_s, log)
    st = ckp.resume(resume_from) or {
        "sc": build(cfg), "steps": 0, "peak": 0.0, "peak_i": 0, "raw": [],
        "hist": {k: [] for k in ("t_s", "deflection_m", "load_N", "broken_tensile",
                                 "broken_shear")}}
    sc, hist, raw_hist = st["sc"], st["hist"], st["raw"]
    ids, loader, speed = sc["ids"], sc["loader"], sc["speed"]
    t_ramp = cfg.ramp_fraction * cfg.peak_deflection_guess_m / speed
    box_min = np.zeros(3)
    box_max = np.array([cfg.length_m, cfg.thickness_m, cfg.height_m])
    every = cfg.record_every or max(5, int(cfg.peak_deflection_guess_m / (speed * O.dt)) // 400)
    max_steps = int(cfg.max_deflection_ratio * cfg.height_m / (speed * O.dt)) + every
    while st["steps"] < max_steps:
        v = speed * min(1.0, O.time / t_ramp) if t_ramp > 0 else speed
        for i in loader:
            vel = O.bodies[i].state.vel
            O.bodies[i].state.vel = (vel[0], vel[1], -v)
        O.run(every, True)
        st["steps"] += every
        check_stable(ids, box_min, box_max, margin_m=0.5 * cfg.height_m,
                     dt_limit_s=sc["dt_limit"])
        # load: mean of the loader force and the support reactions (equal in equilibrium),
        # then a running mean over ``smooth`` records (the contact force on a few driven
        # particles rattles at the particle scale)
        raw = 0.5 * (sum(O.forces.f(i)[2] for i in loader)
                     - sum(O.forces.f(i)[2] for i in sc["supports"]))
        raw_hist.append(raw)
        load = float(np.mean(raw_hist[-cfg.smooth:]))
        if not math.isfinite(load):
            raise UnstableRun(f"NaN loader force at step {O.iter}")
        bc = bond_counts(None, cheap=True)
        hist["t_s"].append(O.time)
        hist["deflection_m"].append(sc["z0_loader"]
                                    - float(np.mean([O.bodies[i].state.pos[2] for i in loader])))
        hist["load_N"].append(load)
        hist["broken_tensile"].append(bc["tensile"])
        hist["broken_shear"].append(bc["shear"])
        if load > st["peak"]:
            st["peak"], st["peak_i"] = load, len(hist["t_s"]) - 1
        peak, peak_i = st["peak"], st["peak_i"]
        # failure: the load fell well below its peak after bonds broke, past the peak
        d_now, d_pk = hist["deflection_m"][-1], hist["deflection_m"][peak_i]
        if (peak > 0 and len(hist["t_s"]) - 1 > peak_i and bc["tensile"] + bc["shear"] > 0
                and ((load < cfg.stop_drop * peak and d_now > 1.5 * d_pk)
                     or (not cfg.whole_tail and load < 0.8 * peak and d_now > 2.5 * d_pk))):
            break
        if progress is not None:
            progress(min(1.0, st["steps"] / max_steps), f"bend step {O.iter}")
        ckp.maybe_save(st, st["steps"])
    peak, peak_i = st["peak"], st["peak_i"]
    h = {k: np.asarray(v, dtype=float) for k, v in hist.items()}
    bc = bond_counts(sc["bonds0"])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a/W = 0.5, S/W = 4 by construction unless changed
        K = float(senb_toughness(peak, cfg.span_m, cfg.thickness_m, cfg.height_m, cfg.notch_m))
    return {
        "history": h,
        "peak_load_N": float(peak),
        "deflection_at_peak_m": float(h["deflection_m"][peak_i]) if len(h["t_s"]) else 0.0,
        "toughness_Pa_sqrt_m": K,
        "speed_m_per_s": float(speed),
        "dt_s": float(O.dt),
        "steps": int(O.iter),
        "n_particles": len(ids),
        "notch_bonds_cut": int(sc["notch_bonds_cut"]),
        "bonds_initial": int(sc["bonds0"]),
        "bonds_intact": int(bc["intact"]),
        "broken_tensile": int(bc["tensile"]),
        "broken_shear": int(bc["shear"]),
        "post_peak_reached": bool(peak > 0 and h["load_N"][-1] < cfg.stop_drop * peak),
        **ckp.summary(),
    }


def summary_line(res: dict[str, object]) -> str:
    return (f"P_max {res['peak_load_N'] * 1e3:.3f} mN, K_Ic "
            f"{res['toughness_Pa_sqrt_m'] / 1e6:.4f} MPa m^0.5, {res['n_particles']} particles, "
            f"broken tensile/shear {res['broken_tensile']}/{res['broken_shear']}, "
            f"{res['steps']} steps, {res['wall_s']:.1f} s")


if __name__ == "__main__":
    from yade_scripts.bonded_material import session_material

    res = run(BendConfig(material=session_material(BendConfig().material)))
    print("three_point_bend:", summary_line(res))
