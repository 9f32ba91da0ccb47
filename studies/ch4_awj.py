"""SPH abrasive water jet on a ZrO2 coating (SPEC §5).

Design matrix: A) abrasive 1 and 3 wt % at 30°; B) 1 wt % at 30, 45, 60, 90° (from the
surface); each angle also water-only (0 wt %), which separates the water's share of the
erosion; C) 1 wt % at 30° for four exposure times, from the time scaling below. Extra: a
resolution series at 1 wt %, 30° (speed against accuracy).

Model: :mod:`sph_scenes.awj` (2D plane strain, water MG + viscosity, alumina discs MG +
elastic, ZrO2 JH-2, all faces but the top fixed). Eroded = coating particles whose density
fell below the initial one (by 2 %) or that left the surface.

Time scaling: a simulated window of a few µs delivers the abrasive mass m_abr of its discs
(per metre of depth). The erosion ratio ER = m_eroded / m_abr (kg/kg) is taken as steady,
so an exposure t of the SPEC jet (abrasive flow ṁ = 12.9 g/s) erodes ER ṁ t and the erosion
rate is R = ER ṁ (kg/s); for the exposure series the water's and the abrasive's shares are
scaled separately (the window's water-to-abrasive ratio differs from the nominal one). For Zeng–Kim, R_ZK = C ρ ṁ (V_p + V_f)/m with the abrasive
grain as a sphere of the disc diameter; C is fitted to the abrasive share
ER_abr = (m_eroded − m_eroded, water only)/m_abr over the angles.

Measured (full matrix, ``benchmarks/study_times.py ch4 --full --keep``, 2026-12-16): 11 runs
in 87 min wall on 2 workers (goal 3 h; a third job shared the 2 cores most of the time), the
dx 2.5 µm run 87 min of it (it now starts first), the matrix runs 5.4-11.4 min each. What the
report shows is not yet a usable erosion result:

* the water-only runs erode 89-110 % of what the 1 wt % runs erode (the window carries two
  grains), so the abrasive share is <= 0 at 30° and 45° and Zeng–Kim's C is not identifiable;
* the eroded mass halves with each halving of dx (3.45e-5, 1.67e-5, 0.90e-5 kg/m at 10, 5,
  2.5 µm), the pit being 2-3 particle spacings deep at every resolution, and the pit profiles
  are scattered eroded particles, not a crater: the eroded criterion marks the surface layer
  the water hammer damages, one or two particles thick.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sph_scenes.awj import AWJConfig
from studies._speed_accuracy import resolution_cost
from tbcrun import Config, RunSpec, Study, param
from tbcrun.config import replace

ZK = dict(rho_p_kg_m3=3420.0, sigma_f_Pa=23e9, E_Pa=2 * 95.31e9 * 1.22, f_w=6.65e-4, gamma_J_m2=5.8,
          grain_size_m=12e-6)
MDOT_KG_S = 12.9e-3


@dataclass(frozen=True)
class AWJStudyConfig(Config):
    scene: AWJConfig = param(AWJConfig())
    concentrations_wt_percent: tuple[float, ...] = param((1.0, 3.0), unit="%", doc="series A at 30°", gt=0.0)
    angles_deg: tuple[float, ...] = param((30.0, 45.0, 60.0, 90.0), unit="deg", doc="series B at 1 wt %",
                                          gt=0.0, le=90.0)
    water_only: bool = param(True, doc="water-only run at each angle")
    exposure_times_s: tuple[float, ...] = param((1.0, 2.0, 5.0, 10.0), unit="s", doc="series C exposure times", gt=0.0)
    abrasive_flow_kg_per_s: float = param(MDOT_KG_S, unit="kg/s", doc="abrasive flow of the SPEC jet", gt=0.0)
    resolution_dx_m: tuple[float, ...] = param((10e-6, 5e-6, 2.5e-6), unit="m",
                                               doc="dx of the resolution series (1 wt %, 30°)", gt=0.0)


def _n(wt, a):
    return f"w{wt:g}-a{a:g}"


def design(cfg: AWJStudyConfig) -> list[RunSpec]:
    runs, names = [], set()

    def add(name, c, cost=1.0):
        if name not in names:
            names.add(name)
            runs.append(RunSpec(name, c, cost=cost))

    for wt in cfg.concentrations_wt_percent:
        add(_n(wt, 30.0), replace(cfg.scene, abrasive_wt_percent=wt, angle_deg=30.0))
    for a in cfg.angles_deg:
        add(_n(1.0, a), replace(cfg.scene, abrasive_wt_percent=1.0, angle_deg=a))
        if cfg.water_only:
            add(_n(0.0, a), replace(cfg.scene, abrasive_wt_percent=0.0, angle_deg=a, frames=0))
    for dx in cfg.resolution_dx_m:
        if math.isclose(dx, cfg.scene.dx_m):
            continue
        add(f"res-dx{dx * 1e6:g}um", replace(cfg.scene, dx_m=dx, abrasive_wt_percent=1.0, angle_deg=30.0, frames=0,
                                            abrasive_diameter_m=cfg.scene.abrasive_diameter_m),
            cost=resolution_cost(cfg.scene.dx_m, dx))
    return runs


def execute(run_cfg: AWJConfig, ctx) -> dict:
    from sph_scenes.awj import run

    return run(run_cfg, ctx.outdir, progress=ctx.progress)


def zeng_kim_ratio(cfg: AWJStudyConfig, angle_deg: float) -> float:
    """Zeng–Kim eroded mass per abrasive mass ρ V_T / m with C = 1 [kg/kg] (V_p clipped at 0)."""
    from tbc_analysis.analytic.erosion import sphere_mass, zeng_kim_volumes

    m = float(sphere_mass(cfg.scene.abrasive_diameter_m, 3420.0))
    vol = zeng_kim_volumes(m, cfg.scene.jet_speed_m_per_s, angle_deg, clip_negative=True, **ZK)
    return 5850.0 * float(vol.V_T_m3) / m


def report(cfg: AWJStudyConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tbc_analysis.analytic.erosion import fit_zeng_kim_efficiency

    from sph_scenes.awj import pit_profile

    by = {o.spec.name: o for o in outcomes}
    sc = cfg.scene
    for o in outcomes:   # the pit from the saved final state (2-dx bins), same rule as the scene
        f = np.load(o.folder.path / "fields.npz")
        nt = int(f["n_target"])
        pit = pit_profile(f["final_x_m"][:nt], f["eroded"], o.spec.config.dx_m, o.spec.config.target_width_m)
        o.metrics.update(pit_depth_m=pit["pit_depth_m"], pit_width_m=pit["pit_width_m"], deepest_x_m=pit["deepest_x_m"])
        o.metrics["_profile"] = (pit["profile_x_m"], pit["profile_depth_m"])
    mdot = cfg.abrasive_flow_kg_per_s
    page.text(f"2D plane strain, dx = {sc.dx_m * 1e6:g} µm, target {sc.target_width_m * 1e6:g} × "
              f"{sc.target_depth_m * 1e6:g} µm, jet {sc.nozzle_diameter_m * 1e6:g} µm wide and "
              f"{sc.jet_length_m * 1e6:g} µm long at {sc.jet_speed_m_per_s:g} m/s, abrasive discs of "
              f"{sc.abrasive_diameter_m * 1e6:g} µm. Masses per metre of depth (kg/m). ParaView: each run "
              "folder's `vtu/series.pvd` (body 0 coating, 1 water, 2 abrasive; damage, density).")
    rows = []
    for o in outcomes:
        m = o.metrics
        er = m["eroded_mass_kg_per_m"] / m["abrasive_mass_kg_per_m"] if m["abrasive_mass_kg_per_m"] > 0 else float("nan")
        rows.append([o.spec.name, m["angle_deg"], m["abrasive_wt_percent"], m["realised_wt_percent"], m["n_grains"],
                     m["t_end_s"] * 1e6, m["eroded_mass_kg_per_m"], m["eroded_mass_cumulative_kg_per_m"], er,
                     m["pit_depth_m"] * 1e6, m["pit_width_m"] * 1e6, m["deepest_x_m"] * 1e6, m["n_particles"],
                     o.wall_time_s])
    page.heading("Pits and eroded mass")
    page.table("Runs", ["run", "angle (°)", "wt %", "realised wt %", "grains", "window (µs)", "eroded (kg/m)",
                        "eroded, cumulative (kg/m)", "ER = eroded / abrasive (kg/kg)", "pit depth (µm)",
                        "pit width (µm)", "deepest point x (µm)", "particles", "wall (s)"], rows, csv_name="awj_runs.csv")
    metrics = {}
    fig, ax = plt.subplots(1, 2, figsize=(13, 4))
    for o in outcomes:
        if o.spec.name.startswith("res-"):
            continue
        f = np.load(o.folder.path / "fields.npz")
        px, pd = o.metrics["_profile"]
        l, = ax[0].plot(px * 1e6, -pd * 1e6, label=o.spec.name)
        ax[1].plot(f["h_time_s"] * 1e6, f["h_eroded_mass_kg"], color=l.get_color(), label=o.spec.name)
        ax[1].plot(f["h_time_s"] * 1e6, f["h_eroded_mass_cumulative_kg"], ":", color=l.get_color())
    ax[0].set_xlabel("x (µm)"); ax[0].set_ylabel("pit surface (µm)"); ax[0].legend(fontsize=6)
    ax[1].set_xlabel("simulated time (µs)"); ax[1].set_ylabel("eroded mass (kg/m)")
    ax[1].set_title("solid: eroded now, dotted: ever eroded")
    page.figure(fig, "pits_eroded", "Pit cross-section profiles at the end of the window; eroded mass against "
                "simulated time.")
    plt.close(fig)
    # erosion rate against angle, Zeng-Kim fit
    ang = [a for a in cfg.angles_deg if _n(1.0, a) in by]
    if ang:
        er_tot = np.array([by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"] / by[_n(1.0, a)].metrics["abrasive_mass_kg_per_m"]
                           for a in ang])
        er_w = np.array([by[_n(0.0, a)].metrics["eroded_mass_kg_per_m"] if _n(0.0, a) in by else 0.0 for a in ang])
        er_abr = np.array([(by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"] - w) / by[_n(1.0, a)].metrics["abrasive_mass_kg_per_m"]
                           for a, w in zip(ang, er_w)])
        zk = np.array([zeng_kim_ratio(cfg, a) for a in ang])
        C = fit_zeng_kim_efficiency(er_abr * mdot, zk * mdot) if np.any(zk > 0) else float("nan")
        C_tot = fit_zeng_kim_efficiency(er_tot * mdot, zk * mdot) if np.any(zk > 0) else float("nan")
        metrics["erosion_vs_angle"] = dict(angles_deg=ang, rate_total_kg_per_s=(er_tot * mdot).tolist(),
                                           rate_abrasive_share_kg_per_s=(er_abr * mdot).tolist(),
                                           zeng_kim_C1_kg_per_s=(zk * mdot).tolist(),
                                           C_fitted_abrasive_share=C, C_fitted_total=C_tot)
        fig, ax = plt.subplots(figsize=(6.5, 4))
        ax.plot(ang, er_tot * mdot, "o-", label="SPH, water + abrasive")
        ax.plot(ang, er_abr * mdot, "s-", label="SPH, abrasive share (minus water-only run)")
        ax.plot(ang, C * zk * mdot, "k--", label=f"Zeng–Kim, C = {C:.3g} (fitted to the abrasive share)")
        ax.set_xlabel("jet angle from the surface (°)"); ax.set_ylabel("erosion rate at ṁ = 12.9 g/s (kg/s)")
        ax.legend(fontsize=7)
        page.heading("Erosion rate against angle")
        page.figure(fig, "rate_vs_angle", "Erosion rate against angle (time scaling: R = ER ṁ) beside Zeng–Kim "
                    "with its efficiency C fitted (V_p clipped at 0).")
        plt.close(fig)
        bad = [a for a, b in zip(ang, er_abr) if b <= 0.0]
        if bad or not C > 0.0:
            ratio = [w / by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"] for a, w in zip(ang, er_w)]
            grains = sorted({by[_n(1.0, a)].metrics["n_grains"] for a in ang})
            page.note(f"The abrasive share is not resolved: the water-only runs erode {min(ratio):.0%}–"
                      f"{max(ratio):.0%} of what the 1 wt % runs erode, and the share is ≤ 0 at "
                      f"{', '.join(f'{a:g}°' for a in bad) or 'no angle'}; the fitted C = {C:.3g} is then "
                      "not an efficiency of the abrasive. The window carries "
                      f"{' or '.join(str(g) for g in grains)} grains, and the eroded criterion (density 2 % "
                      "below the initial, or above the surface) also counts the coating the water alone damages.")
            metrics["erosion_vs_angle_unresolved"] = {"angles_share_le_0_deg": bad, "water_over_total": ratio}
        page.table("Erosion rate against angle", ["angle (°)", "R total (kg/s)", "R abrasive share (kg/s)",
                                                  "Zeng–Kim C=1 (kg/s)", "Zeng–Kim fitted (kg/s)"],
                   [[a, t * mdot, b * mdot, z * mdot, C * z * mdot] for a, t, b, z in zip(ang, er_tot, er_abr, zk)],
                   csv_name="rate_vs_angle.csv")
    if _n(1.0, 30.0) in by:
        m = by[_n(1.0, 30.0)].metrics
        er = m["eroded_mass_kg_per_m"] / m["abrasive_mass_kg_per_m"]
        mdot_w = mdot * (1.0 - 0.01) / 0.01          # water flow that carries 1 wt % abrasive
        page.heading("Exposure times (series C, 1 wt %, 30°)")
        page.text(f"Time scaling: the {m['t_end_s'] * 1e6:.2f} µs window delivers {m['abrasive_mass_kg_per_m']:.3e} kg/m "
                  f"of abrasive (realised {m['realised_wt_percent']:.2f} wt %) and erodes {m['eroded_mass_kg_per_m']:.3e} "
                  f"kg/m (ER = {er:.3g} kg/kg). The window is the equivalent of {m['abrasive_mass_kg_per_m'] / mdot:.3e} s "
                  "of the SPEC abrasive flow per metre of jet depth. Because the window's water-to-abrasive ratio is not "
                  "the nominal one, an exposure t is scaled per phase: m(t) = ER_abr ṁ t + ER_w ṁ_w t, with ER_abr = "
                  "(eroded − eroded by water alone)/m_abr, ER_w = eroded by water alone / water mass (the 0 wt % run) "
                  f"and ṁ_w = ṁ (1 − w)/w = {mdot_w:.3g} kg/s at w = 1 %.")
        rows_e, e_abr, e_w = [], None, None
        if _n(0.0, 30.0) in by:
            w0 = by[_n(0.0, 30.0)].metrics
            er_w = w0["eroded_mass_kg_per_m"] / w0["water_mass_kg_per_m"]
            er_a = (m["eroded_mass_kg_per_m"] - er_w * m["water_mass_kg_per_m"]) / m["abrasive_mass_kg_per_m"]
            e_abr = [er_a * mdot * t for t in cfg.exposure_times_s]
            e_w = [er_w * mdot_w * t for t in cfg.exposure_times_s]
            rows_e = [[t, a, b, a + b, er * mdot * t] for t, a, b in zip(cfg.exposure_times_s, e_abr, e_w)]
            page.table("Eroded mass against exposure time", ["exposure (s)", "abrasive share (kg)", "water share (kg)",
                                                             "total (kg)", "unsplit ER ṁ t (kg)"], rows_e,
                       csv_name="exposure.csv")
        else:
            page.table("Eroded mass against exposure time (unsplit ER ṁ t)", ["exposure (s)", "eroded mass (kg)"],
                       [[t, er * mdot * t] for t in cfg.exposure_times_s], csv_name="exposure.csv")
        metrics["exposure"] = dict(ER_kg_per_kg=er, times_s=list(cfg.exposure_times_s),
                                   eroded_unsplit_kg=[er * mdot * t for t in cfg.exposure_times_s],
                                   eroded_abrasive_share_kg=e_abr, eroded_water_share_kg=e_w)
    res = sorted([o for o in outcomes if o.spec.name.startswith("res-")] +
                 ([by[_n(1.0, 30.0)]] if _n(1.0, 30.0) in by else []), key=lambda o: -o.metrics["dx_m"])
    if len(res) > 1:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        er = [o.metrics["eroded_mass_kg_per_m"] / o.metrics["abrasive_mass_kg_per_m"] for o in res]
        w = [o.metrics["engine_wall_s"] for o in res]
        ax.plot(w, er, "o-")
        for o, x, y in zip(res, w, er):
            ax.annotate(f"dx {o.metrics['dx_m'] * 1e6:g} µm", (x, y), fontsize=7)
        ax.set_xscale("log"); ax.set_xlabel("wall time (s, 1 thread)"); ax.set_ylabel("ER (kg/kg)")
        page.heading("Speed against accuracy")
        page.figure(fig, "speed_accuracy", "Erosion ratio at 1 wt %, 30° against wall time, one point per resolution.")
        plt.close(fig)
        page.text("Chosen: quick dx = 10 µm (20 particles across the jet, 4 across the 40 µm grain: pipeline "
                  "and trends, ~20–40 s a run), full dx = 5 µm (40 across the jet, 5 across a 25 µm grain); "
                  "dx = 2.5 µm (full series) is the accuracy reference.")
        page.table("Resolution series (1 wt %, 30°)", ["dx (µm)", "particles", "eroded (kg/m)", "ER (kg/kg)",
                                                       "pit depth (µm)", "pit depth / dx", "wall (s, 1 thread)"],
                   [[o.metrics["dx_m"] * 1e6, o.metrics["n_particles"], o.metrics["eroded_mass_kg_per_m"], e,
                     o.metrics["pit_depth_m"] * 1e6, o.metrics["pit_depth_m"] / o.metrics["dx_m"], x]
                    for o, e, x in zip(res, er, w)], csv_name="resolution.csv")
        m2, m1 = (o.metrics["eroded_mass_kg_per_m"] for o in res[-2:])
        if abs(m1 - m2) > 0.2 * abs(m2):
            depth = [o.metrics["pit_depth_m"] / o.metrics["dx_m"] for o in res]
            page.note(f"The eroded mass is not converged in dx: {m2:.3g} → {m1:.3g} kg/m "
                      f"({m1 / m2 - 1:+.0%}) from dx {res[-2].metrics['dx_m'] * 1e6:g} to "
                      f"{res[-1].metrics['dx_m'] * 1e6:g} µm, and the pit is {min(depth):.1f}–{max(depth):.1f} "
                      "particle spacings deep at every resolution: the eroded layer is set by the particle size, "
                      "so the eroded masses, rates and the fitted C of this page scale with dx.")
        metrics["resolution"] = [dict(dx_m=o.metrics["dx_m"], ER=e, wall_s=x,
                                      eroded_kg_per_m=o.metrics["eroded_mass_kg_per_m"],
                                      pit_depth_m=o.metrics["pit_depth_m"]) for o, e, x in zip(res, er, w)]
    page.metrics.update(metrics)
    page.metrics["runs"] = {o.spec.name: {k: v for k, v in o.metrics.items() if k != "_profile"} for o in outcomes}


STUDY = Study(
    name="ch4",
    title="SPH abrasive water jet on a ZrO2 coating (SPEC §5)",
    config_cls=AWJStudyConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"scene": {"dx_m": 10e-6, "target_width_m": 500e-6, "target_depth_m": 100e-6, "jet_length_m": 300e-6,
                     "abrasive_diameter_m": 40e-6, "frames": 3, "t_after_s": 0.2e-6},
           "concentrations_wt_percent": (1.0,), "resolution_dx_m": (10e-6,)},
    description=__doc__,
)
