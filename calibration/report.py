"""The calibration report ``reports/calibration/index.html`` (tbcrun.report.ReportPage).

Sections: target / achieved (mean ± sd over packings) / error / tolerance table
with the reason for every missed target; stress–strain curves (compression,
tension) and load–deflection curves (notched bend) of every packing; broken
bonds (tensile / shear) along each test; the optimisation history; the
quasi-static rate check; the particle-size sensitivity; the law comparison
measured for the choice of law; and the wall time.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from tbcrun.report import ReportPage
from tbcrun.runs import RunFolder

from .targets import TARGET, TARGETS

LAW_COMPARISON = Path(__file__).resolve().parent / "law_comparison.json"


def _hist(results_root: str, study: str, run_id: str) -> dict[str, np.ndarray] | None:
    p = Path(results_root) / study / run_id / "history.npz"
    if not p.is_file():
        return None
    with np.load(p) as z:
        return {k: z[k] for k in z.files}


def write_report(summary: dict[str, Any], params, reports_root: str | Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    slug = "calibration-quick" if summary["config"]["quick"] else "calibration"
    page = ReportPage(reports_root, slug, "DEM bond calibration (issue #3)"
                      + (" — quick mode" if summary["config"]["quick"] else ""))
    props = summary["properties"]
    ach = params.achieved
    page.text(
        f"Bonded-particle material on YADE ({params.yade_version}), law "
        f"`{params.material.law}`, bonding range f = {params.material.bonding_range:g} "
        f"(equivalent gap {params.material.equivalent_gap_m * 1e6:.2f} um), particle rotations "
        f"{'blocked' if params.material.block_rotations else 'free'}, radius "
        f"{params.material.radius_m * 1e6:g} um. Properties are the mean ± sample standard "
        f"deviation over {len(params.packing_seeds)} independent packings (seeds "
        f"{', '.join(map(str, params.packing_seeds))}). Parameter file: "
        f"`{Path(summary['params_file']).name}`.")
    page.heading("Targets and achieved properties")
    rows = []
    for t in TARGETS:
        a = getattr(ach, t.key)
        s = t.display_scale
        rows.append([t.label, f"{t.value * s:.4g} {t.display_unit}",
                     f"{a.mean * s:.4g} ± {a.sd * s:.2g}", t.error_text(a.mean), t.tol_text(),
                     ("yes" if a.within_tolerance else "NO") if t.tuned
                     else "measured, not tuned (size-dependent: make calibrate-size)", a.note])
    page.table("SPEC §1 targets, achieved mean ± sd over packings, error, tolerance",
               ["property", "target", "achieved", "error", "tolerance", "met", "reason if not"],
               rows, "targets.csv")
    for t in TARGETS:
        a = getattr(ach, t.key)
        if a.within_tolerance:
            continue
        if t.tuned:
            page.fail(f"{t.label} misses its target: {a.note}")
        else:
            page.note(f"{t.label} is measured, not tuned (issue #23): {a.note}")
    page.metrics.update({t.key: getattr(ach, t.key).mean for t in TARGETS})
    page.metrics.update({f"{t.key}_sd": getattr(ach, t.key).sd for t in TARGETS})
    page.metrics["all_targets_met"] = params.all_targets_met
    page.metrics["wall_time_s"] = summary["wall_time_s"]
    page.heading("Calibrated bond parameters")
    m = params.material
    page.table(f"Bond parameters ({m.law}, see yade_scripts/bonded_material.py for the "
               "mapping from the parallel bond)", ["parameter", "value"],
               [["contact modulus E_c (kn = E_c R)", f"{m.young_Pa / 1e9:.4g} GPa"],
                ["ks/kn", f"{m.stiffness_ratio:.4g}"],
                ["bond tensile strength sigma_t", f"{m.tensile_strength_Pa / 1e6:.4g} MPa"],
                ["bond cohesion c", f"{m.cohesion_Pa / 1e6:.4g} MPa"],
                ["friction angle", f"{m.friction_deg:g} deg"],
                ["bonding range f", f"{m.bonding_range:g}"],
                ["moment stiffness ratio beta (kr = beta ks R1 R2)",
                 f"{m.moment_stiffness_ratio:g}"],
                ["moment cap eta (|M| <= eta R |Fn|)", f"{m.rolling_strength:g}"],
                ["particle rotations blocked", str(m.block_rotations)],
                ["radius (spread)", f"{m.radius_m * 1e6:g} um (±{m.radius_spread:g})"]],
               "parameters.csv")

    root, study = summary["results_root"], summary["study"]
    fs = summary["final_specs"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    cracks = []
    for kind, ax in zip(("compression", "tension", "bend"), axes):
        for rid in fs[kind]:
            h = _hist(root, study, rid)
            if h is None:
                continue
            seed = rid.split("-s")[-1].split("-")[0]
            if kind == "bend":
                ax.plot(h["deflection_m"] * 1e6, h["load_N"] * 1e3, label=f"seed {seed}")
                ax.set_xlabel("loader deflection [um]")
                ax.set_ylabel("load [mN]")
            else:
                sg = -1 if kind == "compression" else 1
                ax.plot(sg * h["strain_axial"] * 100, sg * h["stress_Pa"] / 1e6,
                        label=f"seed {seed} (gauge)")
                ax.plot(sg * h["strain_platen"] * 100, sg * h["stress_Pa"] / 1e6, ":", lw=0.8)
                ax.set_xlabel(f"{kind} strain [%]")
                ax.set_ylabel(f"{kind} stress [MPa]")
            cracks.append((kind, seed, h))
        ax.set_title(kind)
        ax.legend(fontsize=7)
    page.figure(fig, "curves", "Stress-strain curves of compression and tension (solid: gauge "
                "strain over the middle half, dotted: platen strain) and load-deflection of "
                "the notched beam, every packing at the calibrated parameters.")
    plt.close(fig)
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.6))
    crows = []
    for kind, ax in zip(("compression", "tension", "bend"), axes):
        for k2, seed, h in cracks:
            if k2 != kind:
                continue
            x = -h["strain_axial"] * 100 if kind == "compression" else (
                h["strain_axial"] * 100 if kind == "tension" else h["deflection_m"] * 1e6)
            ax.plot(x, h["broken_tensile"], label=f"tensile s{seed}")
            ax.plot(x, h["broken_shear"], "--", label=f"shear s{seed}")
            crows.append([kind, seed, int(h["broken_tensile"][-1]), int(h["broken_shear"][-1])])
        ax.set_title(f"broken bonds, {kind}")
        ax.set_xlabel("deflection [um]" if kind == "bend" else "strain [%]")
        ax.legend(fontsize=6)
    page.figure(fig, "cracks", "Broken bonds (tensile, shear) along each test.")
    plt.close(fig)
    page.table("Broken bonds at the end of each test", ["test", "seed", "tensile", "shear"],
               crows, "cracks.csv")

    page.heading("Optimisation history")
    page.text(
        "Broyden's method in log space on (E_c, ks/kn, sigma_t, c/sigma_t), residuals "
        "ln(achieved/target) of E, nu, T and UCS; one evaluation (all packings, compression "
        "and tension) per iteration (calibration/optimiser.py)."
        + (" UCS was dropped from the system once c/sigma_t reached its bound with UCS "
           "still low: T is matched and UCS reported." if summary["dropped_ucs"] else ""))
    hrows = []
    for h in summary["history"]:
        p, mm = h["properties"], h["material"]
        hrows.append([h["iteration"], f"{mm['young_Pa'] / 1e9:.4g}", f"{mm['stiffness_ratio']:.3g}",
                      f"{mm['tensile_strength_Pa'] / 1e6:.4g}", f"{mm['cohesion_Pa'] / 1e6:.4g}",
                      f"{p['young_Pa'][0] / 1e9:.3g}", f"{p['poisson'][0]:.3f}",
                      f"{p['ucs_Pa'][0] / 1e6:.4g}", f"{p['tensile_strength_Pa'][0] / 1e6:.4g}",
                      f"{h['ratio_ucs_t']:.2f}", f"{h['elapsed_s']:.0f}"])
    page.table("Iterations: parameters and mean properties",
               ["it", "E_c [GPa]", "ks/kn", "sigma_t [MPa]", "c [MPa]", "E [GPa]", "nu",
                "UCS [MPa]", "T [MPa]", "UCS/T", "elapsed [s]"], hrows, "history.csv")
    if summary["history"]:
        fig, ax = plt.subplots(figsize=(7, 4))
        its = [h["iteration"] for h in summary["history"]]
        for key in ("young_Pa", "poisson", "ucs_Pa", "tensile_strength_Pa"):
            ax.plot(its, [100 * TARGET[key].error(h["properties"][key][0]) /
                          (1 if TARGET[key].kind == "rel" else 100 * TARGET[key].value)
                          for h in summary["history"]], "o-", label=key)
        ax.axhspan(-3, 3, color="0.9")
        ax.set_xlabel("iteration")
        ax.set_ylabel("relative error [%]")
        ax.legend()
        page.figure(fig, "history", "Relative error of each tuned property per iteration "
                    "(grey band: ±3 %).")
        plt.close(fig)

    if summary["rate_check"]:
        page.heading("Quasi-static check: half the loading rate")
        rrows, ok = [], True
        for kind, c in summary["rate_check"].items():
            ok &= bool(c["passed"])
            # the statistics of calibration.quasi_static as the harness stored them (summaries
            # written before 2026-12-24 lack the SE of the mean peak and the paired verdict)
            se_m, z_m = c.get("se_mean_full", math.nan), c.get("z_mean")
            resolved = c.get("resolved")
            rrows.append([kind, c["n"], f"{c['mean_full']:.4g}", f"{c['mean_half']:.4g}",
                          f"{100 * c['relative_change']:+.2f} %", f"{se_m:.2g}",
                          f"{z_m:+.2f}" if z_m is not None else "–",
                          "yes" if c["passed"] else "NO",
                          f"{c['mean_difference']:+.3g} ± {c['se_difference']:.2g}",
                          f"{c['z']:+.2f}",
                          "–" if resolved is None else ("yes" if resolved else "no")])
        page.text("A test is quasi-static when halving its loading rate changes the mean peak "
                  "over the packings by less than two standard errors of that mean (issue #23; "
                  "calibration/quasi_static.py): the calibrated property is then the same at "
                  "either rate to its own uncertainty.  Beside it, the rate effect measured "
                  "paired by packing (the same packing at both rates, so their scatter "
                  "cancels): a resolved effect (|z| >= 2) is real, and its size says whether "
                  "it matters.")
        page.table("Mean peak over the packings at the calibration rate and at half of it "
                   "(stress in Pa, load in N): the change against the standard error of the "
                   "mean peak (the verdict), and the paired rate effect ± one standard error",
                   ["test", "packings", "mean peak", "mean peak at half rate", "change",
                    "SE of the mean peak", "change / SE", "quasi-static (|.| < 2)",
                    "paired effect ± SE", "z = d / SE_d", "effect resolved"], rrows,
                   "rate_check.csv")
        if not ok:
            page.fail("halving the loading rate moved a mean peak by two standard errors of "
                      "that mean or more: that test is not quasi-static at the calibration rate (more steps "
                      "to the peak: steps_compression / steps_tension / steps_bend)")
        page.metrics["rate_check_ok"] = bool(ok)
        fig, axes = plt.subplots(1, 3, figsize=(15, 3.6))
        for kind, ax in zip(("compression", "tension", "bend"), axes):
            for lab, r_id in (("rate", fs["fullrate"][kind][0]),
                              ("half rate", fs["halfrate"][kind][0])):
                h = _hist(root, study, r_id)
                if h is None:
                    continue
                if kind == "bend":
                    ax.plot(h["deflection_m"] * 1e6, h["load_N"] * 1e3, label=lab)
                else:
                    sg = -1 if kind == "compression" else 1
                    ax.plot(sg * h["strain_axial"] * 100, sg * h["stress_Pa"] / 1e6, label=lab)
            ax.set_title(kind)
            ax.set_xlabel("loader deflection [um]" if kind == "bend" else f"{kind} strain [%]")
            ax.set_ylabel("load [mN]" if kind == "bend" else f"{kind} stress [MPa]")
            ax.legend()
        seed = next(iter(summary["rate_check"].values()))["seeds"][0]
        page.figure(fig, "rate_check", f"Curves of one packing (seed {seed}) at the calibration "
                    "loading rate and at half of it.")
        plt.close(fig)

    if summary["size_check"]:
        page.heading("Particle-size sensitivity")
        sz = summary["size_check"]
        r0, r1 = sz["radius_m"]
        srows = []
        for t in TARGETS:
            a, b = sz[t.key]
            s = t.display_scale
            srows.append([t.label, f"{a * s:.4g}", f"{b * s:.4g}", f"{100 * (b - a) / a:+.1f} %"])
        page.table(f"Same bond parameters, radius {r0 * 1e6:g} um vs {r1 * 1e6:g} um (specimens "
                   f"scaled with the radius, seed {params.packing_seeds[0]}; units as in the "
                   "target table)", ["property", f"R = {r0 * 1e6:g} um", f"R = {r1 * 1e6:g} um",
                                     "change"], srows, "size_check.csv")
        page.text("The bonded law is scale-free for E, nu and the strengths (kn = E_c R, bond "
                  "force = strength × pi R^2, bond moment stiffness ~ kn R^2), so those should "
                  "stay within the packing scatter; K_Ic is expected to scale with sqrt(R) "
                  "(x1.41 for R x2) at a fixed particle count per specimen: the particle size "
                  "is the length scale of the toughness.")

    if LAW_COMPARISON.is_file():
        page.heading("Choice of the law: measured compressive/tensile strength ratio")
        data = json.loads(LAW_COMPARISON.read_text())
        page.text(data.get("note", ""))
        page.table("Small specimen (60 × 60 × 120 um, ~270 particles, seed 1)",
                   data["header"], data["rows"], "law_comparison.csv")

    page.heading("Cost")
    cpu = summary.get("cpu_s")
    rerun = summary.get("rerun_wall_s")
    page.text(f"Wall time of the calibration: {summary['wall_time_s']:.0f} s "
              f"({summary['wall_time_s'] / 60:.1f} min) on this machine (2 cores shared with "
              "other work, 2 worker processes, YADE single-threaded)"
              + (f"; summed run time of its virtual tests {cpu:.0f} s" if cpu else "")
              + (f". This page was re-made from the cache in {rerun:.0f} s "
                 f"({summary['evaluations_reused']} tests reused)." if rerun is not None else
                 f"; {summary['evaluations_computed']} virtual tests computed, "
                 f"{summary['evaluations_reused']} reused from the run-folder cache."))
    page.metrics["wall_time_s"] = summary["wall_time_s"]
    return page.write()
