"""Engine cross-check: YADE and LIGGGHTS on the same inputs, against analytic solutions.

(a) Hertz impacts in both engines: two equal spheres head-on and a sphere on a
rigid wall, undamped (peak force, peak overlap and contact time against Hertz,
restitution 1) and damped with e = 0.5 (both engines' Tsuji damping must return e).
(b) A rigid wedge pushed through the same unbonded Hertz–Mindlin packing with the
same STL tool in both engines; the tool force against travel is compared
(RMS difference after a moving average over one particle diameter, the work
of the tool, and the first contact peak, which is deterministic).  The
LIGGGHTS decks are generated from the YADE scenes' configurations; the
contact-convention differences between the engines and how they are matched
are documented in ``yade_scripts/tool_push.py``.
(c) The bonded cut in YADE and LAMMPS bpm/rotational: the cutting scene of the production
fidelity (``studies.ch6_cutting.PRODUCTION_SCENE``, the row periodic across y, over a stroke
shortened to 50 µm; its quick size for the demo and tests) on the same packings, the same
bonds, tool geometry, speed and step, the calibrated material mapped onto bpm/rotational
(``lammps_inputs/bpm_cutting.py``).  Mean and peak F_x, the work, the broken bonds (tensile,
shear) and the removed mass are compared as ensembles over the packings by the cutting issue's
rule (the YADE runs' sd or 10 % of their mean); the chip size distributions side by side.
Measured on the quick scene (2026-12-24, AMD EPYC, packings 0, 1, 3), periodic: peak F_x -1 %
and removed mass +3 % on LAMMPS agree, its work +23 %, broken bonds +15 % and steady-window
mean F_x (past a quarter of the stroke: the debris) x 2.2 do not; with free side faces
everything agrees (peak F_x -7 %, mean F_x +2 %, work +5 %, broken bonds +7.5 %, removed mass
+3 %); between side walls the first push agrees again (-8 %, +6 %) and the steady mean F_x is
+97 %, work +17 %, broken bonds +16 %.  So the engines part after the first push wherever the debris cannot leave the row sideways.  Why, measured on LAMMPS's
tool (``benchmarks/lammps_cut_tool.py``, quick periodic scene, packings 0, 1, 3, AVX2-only AMD
EPYC, 2026-12-24): not its contact stiffness (each tool sphere at 1/2 and 1/3 of its kn: work
x 1.52 and x 1.46 of YADE's, up, not down), not the height of its envelope's ridges (spheres of
half the radius: x 1.26), but the tool's friction: with a frictionless tool in both engines the
work and the peak F_x are x 0.91 of YADE's (inside the band), the mean F_x x 0.89, the broken
bonds still +13 %.  A reading consistent with all three: a particle pressed onto the ridged
envelope touches several spheres whose normals are inclined by up to 30 degrees (sphere spacing
over radius, the same at any radius), so the friction each contact may carry, mu Fn_i, sums to
more than mu times the net normal force that a flat facet gives.  Tensile breaks are
22-33 % fewer on LAMMPS everywhere, since bpm/rotational breaks on the sum Fr/Fcr + |Fs|/Fcs
(more bonds fail under mixed loading, classed by their larger term).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studies.ch6_cutting import PRODUCTION_SCENE
from tbcrun import Config, RunSpec, Study, param
from tbcrun.config import replace
from yade_scripts.hertz_impact import HertzImpactConfig
from yade_scripts.cutting import CuttingConfig
from yade_scripts.tool_push import ToolPushConfig, compare_histories

ENGINES = ("yade", "liggghts")
CUT_ENGINES = ("yade", "lammps")


@dataclass(frozen=True)
class ImpactRun(Config):
    engine: str = param("yade", doc="DEM engine", choices=ENGINES)
    impact: HertzImpactConfig = param(HertzImpactConfig())


@dataclass(frozen=True)
class PushRun(Config):
    engine: str = param("yade", doc="DEM engine", choices=ENGINES)
    push: ToolPushConfig = param(ToolPushConfig())


@dataclass(frozen=True)
class CrosscheckConfig(Config):
    impact_speed_m_per_s: float = param(1.0, unit="m/s", doc="Hertz impact speed", gt=0.0,
                                        le=100.0)
    damped_restitution: float = param(0.5, doc="restitution of the damped impacts", gt=0.0,
                                      lt=1.0)
    push: ToolPushConfig = param(ToolPushConfig(ny=2, speed_m_per_s=2.0))
    push_seeds: tuple[int, ...] = param(tuple(range(1, 11)),
                                        doc="packing seeds of the push ensemble", ge=0)
    rms_window_diameters: float = param(1.0, doc="moving-average window, particle diameters",
                                        gt=0.0, le=20.0)
    rms_tolerance: float = param(0.10, doc="allowed relative RMS force difference", gt=0.0)
    first_peak_travel_m: float = param(15e-6, unit="m",
                                       doc="travel over which the first contact is compared",
                                       gt=0.0)
    # (c) the bonded cut: ch6's production fidelity over a shortened stroke
    cut: CuttingConfig = param(replace(PRODUCTION_SCENE, travel_m=50e-6, vtk_every_m=0.0))
    cut_seeds: tuple[int, ...] = param((0, 1, 3), doc="packing seeds of the bonded cut in both "
                                       "engines (seed 2 does not pack at 0.55)", ge=0)
    cut_tolerance: float = param(0.10, doc="accepted change of a mean, where the YADE runs' "
                                 "scatter is smaller", ge=0.0, lt=1.0)


def _boundary(sc: CuttingConfig) -> str:
    return (", periodic across y" if sc.periodic_y else
            ", between side walls" if sc.side_walls else ", free side faces")


def design(cfg: CrosscheckConfig) -> list[RunSpec]:
    runs = []
    for target in ("sphere", "wall"):
        for label, e in (("elastic", 1.0), ("damped", cfg.damped_restitution)):
            imp = HertzImpactConfig(target=target, restitution=e,
                                    closing_speed_m_per_s=cfg.impact_speed_m_per_s)
            runs += [RunSpec(f"hertz-{target}-{label}-{eng}", ImpactRun(engine=eng, impact=imp))
                     for eng in ENGINES]
    for seed in cfg.push_seeds:
        push = replace(cfg.push, packing_seed=seed)
        runs += [RunSpec(f"push-s{seed}-{eng}", PushRun(engine=eng, push=push)) for eng in ENGINES]
    for seed in cfg.cut_seeds:
        runs += [RunSpec(f"cut-s{seed}-{eng}", replace(cfg.cut, packing_seed=seed, engine=eng),
                         seed=seed) for eng in CUT_ENGINES]
    return runs


def execute(run_cfg, ctx) -> dict:
    import time

    t0 = time.perf_counter()
    if isinstance(run_cfg, CuttingConfig):   # either engine, as ch6 runs it
        from studies.ch6_cutting import execute as cut

        return cut(run_cfg, ctx)
    if isinstance(run_cfg, ImpactRun):
        if run_cfg.engine == "yade":
            from yade_scripts import hertz_impact as scene

            out = scene.run(run_cfg.impact)
        else:
            from liggghts_inputs import hertz_impact as scene

            out = scene.run(run_cfg.impact, ctx.outdir / "liggghts")
        np.savez_compressed(ctx.outdir / "history.npz", t_s=out["t_s"],
                            overlap_m=out["overlap_m"], force_N=out["force_N"])
        ref = run_cfg.impact.hertz_reference()
        s = out["summary"]
        return {"engine": run_cfg.engine, "dt_s": out["dt_s"],
                **{f"sim_{k}": v for k, v in s.items()},
                **{f"ref_{k}": ref[k] for k in ("max_force_N", "max_overlap_m", "contact_time_s")},
                "engine_wall_s": time.perf_counter() - t0}
    if run_cfg.engine == "yade":
        from yade_scripts import tool_push as scene

        out = scene.run(run_cfg.push, ctx.outdir)
    else:
        from liggghts_inputs import tool_push as scene

        out = scene.run(run_cfg.push, ctx.outdir)
    np.savez_compressed(ctx.outdir / "force.npz", travel_m=out["travel_m"],
                        force_x_N=out["force_x_N"], force_z_N=out["force_z_N"])
    wall = time.perf_counter() - t0
    return {"engine": run_cfg.engine, "dt_s": out["dt_s"], "n_particles": out["n_particles"],
            "n_fixed": out["n_fixed"], "steps": out["steps"], "engine_wall_s": wall,
            "particle_steps_per_s": out["n_particles"] * out["steps"] / wall,
            "work_J": float(np.trapz(out["force_x_N"], out["travel_m"]))}


def ensemble_mean(histories: list) -> dict[str, np.ndarray]:
    """Mean force–travel curve over an ensemble of runs (on the first run's travel grid)."""
    x = histories[0]["travel_m"]
    out = {"travel_m": x}
    for comp in ("x", "z"):
        out[f"force_{comp}_N"] = np.mean(
            [np.interp(x, h["travel_m"], h[f"force_{comp}_N"]) for h in histories], axis=0)
    return out


def push_comparison(cfg: CrosscheckConfig, yade_npz, liggghts_npz) -> dict[str, float]:
    """Force–travel agreement of the two engines (see the module docstring).

    Arguments are force histories (or ensemble means) with ``travel_m``, ``force_x_N``
    and ``force_z_N``.
    """
    y, g = yade_npz, liggghts_npz
    window = cfg.rms_window_diameters * 2 * cfg.push.radius_m
    res = {}
    for comp in ("x", "z"):
        c = compare_histories(y["travel_m"], y[f"force_{comp}_N"], g["travel_m"],
                              g[f"force_{comp}_N"], window)
        res.update({f"F{comp}_{k}": v for k, v in c.items() if k != "window_m"})
    first = cfg.first_peak_travel_m
    sy, sg = y["travel_m"] <= first, g["travel_m"] <= first
    c = compare_histories(y["travel_m"][sy], y["force_x_N"][sy], g["travel_m"][sg],
                          g["force_x_N"][sg], 0.0)
    res["first_contact_rel_rms"] = c["rel_rms_raw"]
    res["first_peak_ratio"] = float(g["force_x_N"][sg].max() / y["force_x_N"][sy].max())
    res["window_m"] = window
    return res


def report(cfg: CrosscheckConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tbc_analysis.analytic import hertz

    by = {o.spec.name: o for o in outcomes}
    page.heading("(a) Hertz impacts against the analytic solution")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    rows = []
    for ax, target in zip(axes, ("sphere", "wall")):
        ref = by[f"hertz-{target}-elastic-yade"].spec.config.impact.hertz_reference()
        d = np.linspace(0, ref["max_overlap_m"], 200)
        ax.plot(d * 1e9, hertz.hertz_force(d, ref["R_eff_m"], ref["E_eff_Pa"]) * 1e3, "k-",
                lw=4, alpha=0.25, label="Hertz (analytic)")
        for label in ("elastic", "damped"):
            for eng, mk in zip(ENGINES, ("-", "--")):
                o = by.get(f"hertz-{target}-{label}-{eng}")
                if o is None:
                    continue
                h = np.load(o.folder.path / "history.npz")
                sel = h["overlap_m"] > 0
                ax.plot(h["overlap_m"][sel] * 1e9, h["force_N"][sel] * 1e3, mk, lw=1,
                        label=f"{eng}, e = {o.spec.config.impact.restitution:g}")
                m = o.metrics
                rows.append([target, label, eng, m["sim_max_force_N"], m["ref_max_force_N"],
                             100 * (m["sim_max_force_N"] / m["ref_max_force_N"] - 1),
                             100 * (m["sim_contact_time_s"] / m["ref_contact_time_s"] - 1),
                             o.spec.config.impact.restitution, m["sim_restitution"]])
        ax.set_title(f"sphere on {'sphere' if target == 'sphere' else 'rigid wall'}")
        ax.set_xlabel("overlap (nm)")
        ax.set_ylabel("normal force (mN)")
        ax.legend(fontsize=7)
    page.figure(fig, "hertz_impacts", "Normal force against overlap, loading and unloading, "
                "both engines; damping makes the loops.")
    plt.close(fig)
    page.table("Impacts: peak force and contact time against undamped Hertz, restitution",
               ["target", "case", "engine", "peak F (N)", "Hertz peak F (N)", "ΔF (%)",
                "Δt_c (%)", "e set", "e measured"], rows, csv_name="impacts.csv")
    page.metrics["impacts"] = {o.spec.name: o.metrics for o in outcomes
                               if o.spec.name.startswith("hertz")}

    seeds = [s for s in cfg.push_seeds
             if f"push-s{s}-yade" in by and f"push-s{s}-liggghts" in by]
    if seeds:
        hist = {e: [np.load(by[f"push-s{s}-{e}"].folder.path / "force.npz") for s in seeds]
                for e in ENGINES}
        y, g = ensemble_mean(hist["yade"]), ensemble_mean(hist["liggghts"])
        c = push_comparison(cfg, y, g)
        per_seed = [push_comparison(cfg, a, b) for a, b in zip(hist["yade"], hist["liggghts"])]
        page.heading("(b) Wedge pushed through the same packings in both engines")
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for ax, comp in zip(axes, ("x", "z")):
            for (name, d), col in zip((("YADE", y), ("LIGGGHTS", g)), ("C0", "C1")):
                for h in hist[name.lower()]:
                    ax.plot(h["travel_m"] * 1e6, h[f"force_{comp}_N"] * 1e3, lw=0.4, color=col,
                            alpha=0.35)
                ax.plot(d["travel_m"] * 1e6, d[f"force_{comp}_N"] * 1e3, lw=1.5, color=col,
                        label=f"{name}, mean of {len(seeds)} packings")
            ax.set_ylabel(f"F_{comp} on tool (mN)")
        axes[0].legend()
        axes[1].set_xlabel("tool travel (µm)")
        page.figure(fig, "push_force", "Force on the tool against travel in YADE and LIGGGHTS "
                    "(same packings, same STL tool, same contact law); thin lines: each packing.")
        plt.close(fig)
        page.table("Per packing", ["seed", "F_x RMS diff., smoothed (%)",
                                   "first-contact RMS diff. (%)", "first peak ratio",
                                   "work LIGGGHTS / YADE"],
                   [[s, 100 * p["Fx_rel_rms_smoothed"], 100 * p["first_contact_rel_rms"],
                     p["first_peak_ratio"],
                     by[f"push-s{s}-liggghts"].metrics["work_J"]
                     / by[f"push-s{s}-yade"].metrics["work_J"]]
                    for s, p in zip(seeds, per_seed)])
        s0 = seeds[0]
        my = {k: float(np.mean([by[f"push-s{s}-yade"].metrics[k] for s in seeds]))
              for k in ("work_J", "particle_steps_per_s", "engine_wall_s")}
        mg = {k: float(np.mean([by[f"push-s{s}-liggghts"].metrics[k] for s in seeds]))
              for k in ("work_J", "particle_steps_per_s", "engine_wall_s")}
        verdict = "meets" if c["Fx_rel_rms_smoothed"] <= cfg.rms_tolerance else "MISSES"
        page.text(
            f"Ensemble of {len(seeds)} packings. The flow is chaotic (trajectories of the two "
            f"engines separate after the first contacts), so the curves are compared as "
            f"ensemble means. F_x relative RMS difference after a {c['window_m'] * 1e6:.0f} µm "
            f"moving average: "
            f"{100 * c['Fx_rel_rms_smoothed']:.1f}% ({verdict} the {100 * cfg.rms_tolerance:.0f}% "
            f"goal); unsmoothed {100 * c['Fx_rel_rms_raw']:.1f}%. Mean F_x: YADE "
            f"{c['Fx_mean_force_1_N'] * 1e3:.4f} mN, LIGGGHTS {c['Fx_mean_force_2_N'] * 1e3:.4f} "
            f"mN. Mean work of the tool: YADE {my['work_J']:.4e} J, LIGGGHTS {mg['work_J']:.4e} J "
            f"({100 * (mg['work_J'] / my['work_J'] - 1):+.1f}%). First contact (travel ≤ "
            f"{cfg.first_peak_travel_m * 1e6:g} µm, deterministic): RMS difference "
            f"{100 * c['first_contact_rel_rms']:.1f}%, peak ratio {c['first_peak_ratio']:.3f}. "
            f"F_z is small and sign-changing, so its relative RMS "
            f"({100 * c['Fz_rel_rms_smoothed']:.0f}%) is not a useful measure.")
        page.table("Speed, same machine, same runs (means over the packings)",
                   ["engine", "particles", "steps", "wall (s)", "particle-steps/s"],
                   [[e, by[f"push-s{s0}-{e}"].metrics["n_particles"],
                     by[f"push-s{s0}-{e}"].metrics["steps"], m["engine_wall_s"],
                     m["particle_steps_per_s"]] for e, m in (("yade", my), ("liggghts", mg))])
        page.metrics["push"] = {**c, "yade": my, "liggghts": mg, "seeds": seeds,
                                "per_seed": per_seed,
                                "speed_ratio_liggghts_over_yade":
                                    mg["particle_steps_per_s"] / my["particle_steps_per_s"]}


    _cut_section(cfg, by, page)


CUT_QUANTITIES = {
    "peak F_x (N)": lambda m: m["peak_force_x_N"],
    "mean F_x (N)": lambda m: m["mean_force_x_N"],
    "work ∫F_x dx (J)": lambda m: m["cutting_energy_J"],
    "broken bonds": lambda m: m["broken_tensile"] + m["broken_shear"],
    "tensile breaks": lambda m: m["broken_tensile"],
    "shear breaks": lambda m: m["broken_shear"],
    "removed mass (kg)": lambda m: m["chips"]["removed_mass_kg"],
    "chips": lambda m: m["chips"]["n_chips"],
}


def _cut_section(cfg: CrosscheckConfig, by: dict, page) -> None:
    """(c): the bonded cut on YADE and LAMMPS, ensembles over the packings."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from studies._ensembles import chip_histogram, compare_ensembles

    seeds = [s for s in cfg.cut_seeds if all(f"cut-s{s}-{e}" in by for e in CUT_ENGINES)]
    if not seeds:
        return
    page.heading("(c) The bonded cut in YADE and LAMMPS bpm/rotational")
    runs = {e: [by[f"cut-s{s}-{e}"] for s in seeds] for e in CUT_ENGINES}
    rows = compare_ensembles({e: [o.metrics for o in runs[e]] for e in CUT_ENGINES},
                             CUT_QUANTITIES, "yade", cfg.cut_tolerance)
    lmp = rows[1]
    table = []
    for q in CUT_QUANTITIES:
        vy, vl = rows[0]["quantities"][q], lmp["quantities"][q]
        table.append([q, f"{vy['mean']:.4g} ± {vy['sd']:.2g}", f"{vl['mean']:.4g} ± {vl['sd']:.2g}",
                      f"{100 * vl['change']:+.1f} %", "agrees" if vl["accepted"] else "differs"])
    walls = {e: float(np.mean([o.metrics["engine_wall_s"] for o in runs[e]])) for e in CUT_ENGINES}
    table.append(["engine wall per run (s)", f"{walls['yade']:.3g}", f"{walls['lammps']:.3g}",
                  f"× {walls['yade'] / walls['lammps']:.2f} faster on LAMMPS", ""])
    sc = cfg.cut
    page.table(f"The cut on {len(seeds)} packings ({sc.nx} x {sc.ny} columns, "
               f"{sc.height_m * 1e6:g} µm, {sc.depth_m * 1e6:g} µm deep at {sc.speed_m_per_s:g} m/s, "
               f"{sc.travel_m * 1e6:g} µm past contact{_boundary(sc)}"
               f", density x{sc.mass_scale:g}), mean ± sd; 'agrees': LAMMPS's mean within max(sd "
               f"of YADE's runs, {100 * cfg.cut_tolerance:g} % of their mean)",
               ["quantity", "YADE", "LAMMPS bpm", "change", "verdict"], table,
               csv_name="cut_engines.csv")
    page.text("Where they differ, why: bpm/rotational breaks a bond on the sum Fr/Fcr + |Fs|/Fcs "
              "(YADE's CohFrict on each strength by itself), so more bonds fail under mixed "
              "loading and, classed by their larger term, fewer count as tensile; the tool is a "
              "rigid set of spheres lining the wedge in LAMMPS, a facet mesh in YADE "
              "(lammps_inputs/bpm_cutting.py).  The work LAMMPS's tool does beyond YADE's goes "
              "with its friction: with a frictionless tool in both engines it is gone (quick "
              "periodic scene, benchmarks/lammps_cut_tool.py), where softening the tool's "
              "spheres or halving their radius leaves it.")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for e, col in zip(CUT_ENGINES, ("C0", "C1")):
        for k, o in enumerate(runs[e]):
            h = np.load(o.folder.path / "history.npz")
            a1.plot(h["travel_m"] * 1e6, h["force_x_N"], color=col, lw=0.8, alpha=0.7,
                    label=f"{e} ({len(seeds)} packings)" if k == 0 else None)
    a1.set_xlabel("tool travel (µm)")
    a1.set_ylabel("F_x on tool (N)")
    a1.legend(fontsize=7)
    chip_histogram(a2, {e: [o.metrics for o in runs[e]] for e in CUT_ENGINES})
    page.figure(fig, "cut_engines", "The bonded cut in both engines: F_x against travel on each "
                "packing, and the chip size distributions per run.")
    plt.close(fig)
    page.metrics["cut"] = {"seeds": seeds, "rows": rows, "wall_s": walls,
                           "all_agree": all(v["accepted"] for q, v in lmp["quantities"].items()
                                            if q not in ("tensile breaks", "shear breaks", "chips"))}


STUDY = Study(
    name="crosscheck",
    title="Engine cross-check: YADE and LIGGGHTS on the same inputs",
    config_cls=CrosscheckConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"push": {"ny": 1, "speed_m_per_s": 5.0, "stroke_m": 20e-6}, "push_seeds": (1,),
           "cut": {"nx": 3, "height_m": 60e-6, "depth_m": 15e-6, "solid_fraction": 0.52,
                   "mass_scale": 100.0, "travel_m": 20e-6, "samples_per_m": 4e6}},
    description=__doc__,
)
