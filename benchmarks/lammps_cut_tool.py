"""Benchmark: why YADE and LAMMPS part after the first push of the periodic cut.

On ch6's production row (periodic across y) the two engines agree on the first push (peak F_x,
removed mass) and part after it: LAMMPS's work is about +23 % and its broken bonds +15 %
(``studies/crosscheck.py``, quick scene, packings 0, 1, 3).  The engines' tools differ in three
ways, and each is varied here on LAMMPS alone or on both, on the same packings:

* contact stiffness: LAMMPS's tool is a rigid set of spheres and a particle touches several
  at once, so its contact is stiffer than YADE's facet contact of the same kn;
  ``soft-x2`` / ``soft-x3`` give each tool sphere a half / a third of that kn on LAMMPS
  (``tool_young_factor`` lowered so that kn = 4 f E R / (2 f + 1) drops by 2 / 3);
* the envelope's ridges: ``small-spheres`` halves the tool spheres' radius on LAMMPS (ridges
  half as high; their slope, set by spacing / radius, stays);
* friction: ``frictionless`` sets ``tool_friction`` = 0 in both engines.

Each variant is run on the quick periodic scene of the crosscheck study (one YADE process and
one LAMMPS process per run) and reported as the ensemble mean over the packings with the
ratio LAMMPS / YADE, YADE at the same tool settings.  Results:
``benchmarks/results/lammps_cut_tool-<UTC time>.json``.

    .venv/bin/python benchmarks/lammps_cut_tool.py [--seeds 0 1 3] [--variants ...]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine_state_before, write_result  # noqa: E402
from tbc_analysis.post.stats import mean_sd  # noqa: E402

QUANTITIES = ("peak_Fx_N", "mean_Fx_N", "work_J", "broken", "tensile", "removed_kg")
VARIANTS = ("baseline", "soft-x2", "soft-x3", "small-spheres", "frictionless")


def young_factor_for(kn_ratio: float, f: float) -> float:
    """The tool_young_factor whose kn = 4 f E R / (2 f + 1) is ``kn_ratio`` x that of ``f``."""
    k = kn_ratio * f / (2.0 * f + 1.0)
    if not 0.0 < k < 0.5:
        raise ValueError(f"kn ratio {kn_ratio}: unreachable (kn < 2 E R for every factor)")
    return k / (1.0 - 2.0 * k)


def scene(seed: int, variant: str):
    """The quick periodic cut of the crosscheck study, and (config of LAMMPS, tool sphere radius
    fraction) for ``variant``."""
    from lammps_inputs.bpm_cutting import TOOL_RADIUS_FRACTION
    from studies.crosscheck import STUDY
    from tbcrun.config import replace

    cfg = replace(STUDY.config(quick=True).cut, packing_seed=seed)
    if variant == "frictionless":
        cfg = replace(cfg, tool_friction=0.0)
    lmp, frac = cfg, TOOL_RADIUS_FRACTION
    if variant.startswith("soft-x"):
        lmp = replace(cfg, tool_young_factor=young_factor_for(1.0 / float(variant[6:]),
                                                               cfg.tool_young_factor))
    elif variant == "small-spheres":
        frac = 0.5 * TOOL_RADIUS_FRACTION
    elif variant not in ("baseline", "frictionless"):
        raise ValueError(f"unknown variant {variant!r}; allowed {VARIANTS}")
    return cfg, lmp, frac


def _summary(fx, work, broken, tensile, removed) -> dict:
    import numpy as np

    fx = np.asarray(fx)
    return {"peak_Fx_N": float(fx.max()), "mean_Fx_N": float(fx.mean()), "work_J": float(work),
            "broken": int(broken), "tensile": int(tensile), "removed_kg": float(removed)}


def one(engine: str, seed: int, variant: str, work: Path) -> dict:
    """One run in this process (YADE's scene is global: one run a process)."""
    cfg, lmp, frac = scene(seed, variant)
    t0 = time.time()
    if engine == "yade":
        from yade_scripts.cutting import run

        o = run(cfg, work / f"yade-{variant}-p{seed}")
        res = _summary(o["force_x_N"], o["work_in_J"], o["tensile"][-1] + o["shear"][-1],
                       o["tensile"][-1], o["chips"]["removed_mass_kg"])
    else:
        from lammps_inputs.bpm_cutting import run_cutting

        o = run_cutting(lmp, work / f"lammps-{variant}-p{seed}", timeout_s=900,
                        tool_radius_fraction=frac)
        res = _summary(o["force_x_N"], o["work_in_J"], o["broken"], o["tensile"],
                       o["chips"]["removed_mass_kg"])
        res["tool_kn_N_per_m"] = o["facts"]["tool_kn_N_per_m"]
        res["tool_spheres"] = o["facts"]["tool_spheres"]
    return {**res, "engine": engine, "seed": seed, "variant": variant, "wall_s": time.time() - t0}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 3])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    ap.add_argument("--work", type=Path, default=REPO / "results" / "lammps_cut_tool")
    ap.add_argument("--one", nargs=3, metavar=("ENGINE", "SEED", "VARIANT"), help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(one(a.one[0], int(a.one[1]), a.one[2], a.work)))
        return
    before = machine_state_before()
    runs = []
    # YADE's run does not depend on the LAMMPS-only variants: run it once per tool setting
    yade_setting = {v: ("frictionless" if v == "frictionless" else "baseline") for v in a.variants}
    for seed in a.seeds:
        for v in dict.fromkeys(yade_setting.values()):
            runs.append(("yade", seed, v))
        runs += [("lammps", seed, v) for v in a.variants]
    points = []
    for k, (engine, seed, v) in enumerate(runs, 1):
        p = subprocess.run([sys.executable, __file__, "--work", str(a.work), "--one", engine,
                            str(seed), v], capture_output=True, text=True, cwd=REPO)
        if p.returncode:
            raise SystemExit(f"{engine} {v} p{seed} failed:\n{p.stderr[-3000:]}")
        points.append(json.loads(p.stdout.strip().splitlines()[-1]))
        print(f"[{k}/{len(runs)}] {engine} {v} p{seed}: work {points[-1]['work_J']:.3g} J, "
              f"broken {points[-1]['broken']}, {points[-1]['wall_s']:.0f} s", flush=True)
    table = {}
    for v in a.variants:
        ly = [p for p in points if p["engine"] == "yade" and p["variant"] == yade_setting[v]]
        ll = [p for p in points if p["engine"] == "lammps" and p["variant"] == v]
        row = {}
        for q in QUANTITIES:
            y_mean, y_sd, n_y = mean_sd([p[q] for p in ly])
            l_mean, _, _ = mean_sd([p[q] for p in ll])
            row[q] = {"yade_mean": y_mean, "yade_sd": y_sd if n_y > 1 else None,
                      "lammps_mean": l_mean, "ratio": l_mean / y_mean}
        table[v] = row
        print(f"{v:14s} " + "  ".join(f"{q} x{row[q]['ratio']:.3f}" for q in QUANTITIES))
    write_result("lammps_cut_tool", {"seeds": a.seeds, "variants": a.variants, "points": points,
                                     "ratios": table, "scene": "crosscheck quick cut (periodic)",
                                     "machine_before": before})


if __name__ == "__main__":
    main()
