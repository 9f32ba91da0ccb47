"""Benchmark: the stable time step of the DEM cutting scene, measured by a sweep.

The scene's step is ``dt_safety`` x sqrt(m/Σk) (``bonded_material.stable_time_step``, the
translational stiffness of the bonds; the bond moments' rotational stiffness and the
tool contacts are not in the estimate).  This sweep finds the factor at which the cut
fails, on the SPEC cutting scene's material and tool (calibrated CohFrict with bond
moments, ``calibration/params/tbc.json``; 2 m/s; the tool in contact for ``--travel``),
on a small coating (3 x 1 columns, 60 µm tall, 25 µm depth) so that each run takes
seconds: the limit is a property of the contact stiffnesses and masses, not of the
scene's size.

For each tool contact modulus (``tool_young_factor``) and each factor: the run's status
(``ok``, or the check that stopped it: NaN, energy growth, particle speed), the largest
ratio dt / sqrt(m/Σk) with the tool contacts included, the tool's work, the largest
kinetic energy, and the mean and peak F_x.  Then, at the chosen factor, F_x over
``--seeds`` packings for each tool modulus: what the tool's stiffness changes in force,
with the packings' scatter to judge it by.

    .venv/bin/python benchmarks/dem_time_step.py [--factors 0.3 0.6 ...] [--tool 1 10]

Writes ``benchmarks/results/dem_time_step-<UTC>.json`` and a PNG beside it.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import RESULTS, machine_state, write_result  # noqa: E402


def one_run(factor: float, tool_factor: float, seed: int, travel_m: float, workdir: Path
            ) -> dict:
    import numpy as np

    from yade_scripts.bonded_material import UnstableRun
    from yade_scripts.cutting import quick_config, run

    cfg = quick_config(params="tbc", depth_m=25e-6, travel_m=travel_m, dt_safety=factor,
                       tool_young_factor=tool_factor, packing_seed=seed, vtk_every_m=0.0,
                       samples_per_m=2e7)
    t0 = time.perf_counter()
    row = {"dt_safety": factor, "tool_young_factor": tool_factor, "seed": seed}
    try:
        out = run(cfg, workdir, check_dt_limit=False)
    except UnstableRun as exc:
        text = str(exc)
        row.update(status=("nan" if "NaN" in text else "energy" if "energy" in text
                           else "speed" if "speed" in text else "unstable"), error=text)
    else:
        x, fx = out["travel_m"], out["force_x_N"]
        steady = x > out["first_contact_travel_m"] + 0.25 * travel_m
        row.update(status="ok", dt_s=out["dt_s"], dt_ratio_max=out["dt_ratio_max"],
                   steps=out["steps"], work_in_J=out["work_in_J"],
                   kinetic_max_J=out["kinetic_max_J"],
                   mean_force_x_N=float(np.mean(fx[steady])), peak_force_x_N=float(fx.max()),
                   broken=int(out["tensile"][-1] + out["shear"][-1]))
    row["wall_s"] = time.perf_counter() - t0
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factors", type=float, nargs="+",
                    default=[0.3, 0.5, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.7, 2.0])
    ap.add_argument("--tool", type=float, nargs="+", default=[1.0, 10.0],
                    help="tool_young_factor values")
    ap.add_argument("--travel", type=float, default=30e-6, help="travel past contact (m)")
    ap.add_argument("--seeds", type=int, default=3, help="packings for the force comparison")
    ap.add_argument("--force-factors", type=float, nargs="+", default=None,
                    help="factors of the force comparison (default: 0.3, the old step, and the "
                    "scene's DT_SAFETY_MAX)")
    ap.add_argument("--no-sweep", action="store_true", help="only the force comparison")
    a = ap.parse_args()
    import tempfile

    from yade_scripts.cutting import DT_SAFETY_MAX

    before = machine_state()
    work = Path(tempfile.mkdtemp(prefix="dem_dt_"))
    sweep = []
    for tf in ([] if a.no_sweep else a.tool):
        for f in sorted(a.factors):
            row = one_run(f, tf, 0, a.travel, work)
            sweep.append(row)
            print(f"tool x{tf:g} dt_safety {f:g}: {row['status']} "
                  f"({row.get('dt_ratio_max', float('nan')):.3f} max dt/estimate, "
                  f"{row['wall_s']:.0f} s)", flush=True)
            if row["status"] != "ok" and f > 1.0:
                break   # past the first failure above 1 the rest fail too
    factors = a.force_factors or [0.3, DT_SAFETY_MAX]
    forces = []
    for f in factors:
        for tf in a.tool:
            for seed in range(a.seeds):
                r = one_run(f, tf, seed, a.travel, work)
                forces.append(r)
                print(f"force check dt_safety {f:g} tool x{tf:g} seed {seed}: {r['status']} "
                      f"mean F_x {r.get('mean_force_x_N', float('nan')):.4g} N, peak "
                      f"{r.get('peak_force_x_N', float('nan')):.4g} N", flush=True)
    path = write_result("dem_time_step", {"machine_before": before, "sweep": sweep,
                                          "force_factors": factors, "forces": forces,
                                          "travel_m": a.travel})
    plot(path, sweep, forces)
    print(f"dem_time_step: {path}")


def plot(path: Path, sweep: list[dict], forces: list[dict]) -> None:
    """Broken bonds and peak F_x against the factor (failures marked), and the packings'
    peak F_x and broken bonds at the factors of the force comparison."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for k, tf in enumerate(sorted({r["tool_young_factor"] for r in sweep})):
        rows = [r for r in sweep if r["tool_young_factor"] == tf]
        ok = [r for r in rows if r["status"] == "ok"]
        for ax, key in zip(axes[:2], ("broken", "peak_force_x_N")):
            ax.plot([r["dt_safety"] for r in ok], [r[key] for r in ok], "o-", color=f"C{k}",
                    label=f"tool x{tf:g}")
            for r in rows:
                if r["status"] != "ok":
                    ax.axvline(r["dt_safety"], color=f"C{k}", ls="--", lw=0.8)
                    ax.text(r["dt_safety"], 0.05 + 0.12 * k, f"{r['status']} (x{tf:g})",
                            color=f"C{k}", fontsize=7, rotation=90,
                            transform=ax.get_xaxis_transform())
    axes[0].set_ylabel("broken bonds at the end")
    axes[1].set_ylabel("peak F_x (N)")
    for ax in axes[:2]:
        ax.set_xlabel("dt_safety (dt / sqrt(m/Σk)); dashed: the run blew up")
        if sweep:
            ax.legend(fontsize=7)
        else:
            ax.set_visible(False)
    keys = sorted({(r["dt_safety"], r["tool_young_factor"]) for r in forces})
    if not keys:
        axes[2].set_visible(False)
    a2, a3 = axes[2], axes[2].twinx()
    a3.set_visible(bool(keys))
    for k, (f, tf) in enumerate(keys):
        sel = [r for r in forces if (r["dt_safety"], r["tool_young_factor"]) == (f, tf)
               and r["status"] == "ok"]
        for ax, key, col, dx in ((a2, "peak_force_x_N", "C0", -0.1), (a3, "broken", "C3", 0.1)):
            vals = [r[key] for r in sel]
            if vals:
                ax.errorbar([k + dx], [np.mean(vals)], capsize=4, color=col, fmt="o",
                            yerr=[np.std(vals, ddof=1) if len(vals) > 1 else 0])
                ax.plot([k + dx] * len(vals), vals, "x", color="0.5")
    a2.set_xticks(range(len(keys)), [f"dt x{f:g}\ntool x{tf:g}" for f, tf in keys], fontsize=7)
    a2.set_ylabel("peak F_x (N), packings ± sd", color="C0")
    a3.set_ylabel("broken bonds, packings ± sd", color="C3")
    fig.tight_layout()
    fig.savefig(path.with_suffix(".png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
