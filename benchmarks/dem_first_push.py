"""Benchmark: the first push of the ch6-fidelity cut, where the reductions lose their breaks.

The full 8 x 6 model breaks 20-30 % more bonds in tension per width than every one- or
two-row reduction (``studies/ch6_fidelity.py``), and most of that difference is made in the
first 2-3 µm of travel past first contact, at the first force peak.  So a short stroke
(``--travel``, default 3 µm past contact) tells the variants apart at a tenth of a full run's
cost.  Each point is one variant of ch6-fidelity (``reference``, ``slab-periodic``,
``row6-periodic``, ...) on one packing at one time-step factor (``dt_safety``), run in its own
YADE process; the script records, per unit width, the tensile and shear breaks at 1, 2 and 3 µm
past contact (the first sample at or after each mark; samples are 0.5 µm of travel apart and
fall at the same travels in every variant), the peak F_x, the step and the wall time, and writes
``benchmarks/results/dem_first_push-<UTC time>.json``.

    .venv/bin/python benchmarks/dem_first_push.py --variants reference row6-periodic \\
        slab-periodic --seeds 0 1 --dt 1.2 [--travel 3e-6] [--work DIR]
    .venv/bin/python benchmarks/dem_first_push.py --collect DIR   # the points found in DIR

The questions it answers: is the time step converged for the breaks (``--dt 1.2 1.145 0.6``:
1.145 is the full model's step relative to the slab's estimate), and which of the full model's
features the reductions lack (the block made periodic across y keeps its six rows and loses
only its free side faces).  A point already in ``--work`` is not run again.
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

MARKS_M = (1e-6, 2e-6, 3e-6)   # travel past first contact at which the breaks are read


def point_name(variant: str, seed: int, dt_safety: float, travel_m: float) -> str:
    return f"{variant}-p{seed}-f{dt_safety:g}-t{travel_m * 1e6:g}"


def one(variant: str, seed: int, dt_safety: float, travel_m: float, work: Path) -> dict:
    """Run one point in this process (YADE's scene is global: one point a process)."""
    import numpy as np

    from studies.ch6_fidelity import FidelityConfig, variant as make
    from tbcrun.config import replace
    from yade_scripts.cutting import run

    cfg = replace(make(FidelityConfig().reference, variant), dt_safety=dt_safety,
                  travel_m=travel_m, packing_seed=seed)
    name = point_name(variant, seed, dt_safety, travel_m)
    t0 = time.time()
    out = run(cfg, work / name)
    x, fx = np.asarray(out["travel_m"]), np.asarray(out["force_x_N"])
    x0 = out["first_contact_travel_m"]
    w = cfg.ny * cfg.column_width_m
    res = {"variant": variant, "packing_seed": seed, "dt_safety": dt_safety,
           "travel_m": travel_m, "dt_s": out["dt_s"], "steps": out["steps"],
           "particles": out["n_particles"], "wall_s": time.time() - t0,
           "contact_travel_m": x0, "peak_force_x_N_per_m": float(fx.max() / w)}
    for xx in MARKS_M:
        i = min(int(np.searchsorted(x - x0, xx)), len(x) - 1)
        res[f"at {xx * 1e6:g} um: tensile, shear per m"] = [float(out["tensile"][i] / w),
                                                             float(out["shear"][i] / w)]
    res["broken_by_row"] = out.get("broken_by_row")
    res["broken_by_site"] = out.get("broken_by_site")
    np.savez(work / f"{name}.npz", width_m=w, contact_m=x0,
             **{k: np.asarray(out[k]) for k in ("travel_m", "force_x_N", "tensile", "shear")})
    (work / f"{name}.json").write_text(json.dumps(res, indent=1))
    return res


def collect(work: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(work.glob("*.json"))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", nargs="+", default=["reference", "row6-periodic",
                                                      "slab-periodic"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--dt", nargs="+", type=float, default=[1.2], help="dt_safety factors")
    ap.add_argument("--travel", type=float, default=3e-6, help="stroke past contact (m)")
    ap.add_argument("--work", type=Path, default=REPO / "results" / "dem_first_push",
                    help="folder of the points (a point found there is not run again)")
    ap.add_argument("--collect", type=Path, default=None, metavar="DIR",
                    help="run nothing: write the results file from the points in DIR")
    ap.add_argument("--one", nargs=4, metavar=("VARIANT", "SEED", "DT", "TRAVEL"),
                    help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        a.work.mkdir(parents=True, exist_ok=True)
        one(a.one[0], int(a.one[1]), float(a.one[2]), float(a.one[3]), a.work)
        return
    before = machine_state_before()
    if a.collect is None:
        from studies.ch6_fidelity import FIDELITIES, FidelityConfig, variant

        for v in a.variants:   # the variants the study itself builds, nothing else
            try:
                variant(FidelityConfig().reference, v)
            except ValueError:
                ap.error(f"unknown variant {v!r}; known: {', '.join(FIDELITIES)}, rowN-periodic")
        a.work.mkdir(parents=True, exist_ok=True)
        points = [(v, s, f) for s in a.seeds for v in a.variants for f in a.dt]
        for k, (v, s, f) in enumerate(points, 1):
            name = point_name(v, s, f, a.travel)
            if (a.work / f"{name}.json").exists():
                print(f"[{k}/{len(points)}] {name}: found, not rerun", flush=True)
                continue
            print(f"[{k}/{len(points)}] {name} ...", flush=True)
            subprocess.run([sys.executable, __file__, "--work", str(a.work), "--one", v,
                            str(s), str(f), str(a.travel)], check=True, cwd=REPO)
    work = a.collect or a.work
    rows = collect(work)
    for r in rows:
        marks = "  ".join(f"{k.split(':')[0][3:]}: {v[0] / 1e7:.2f}/{v[1] / 1e7:.2f}"
                          for k, v in r.items() if k.startswith("at "))
        print(f"{r['variant']:16s} p{r['packing_seed']} dt x{r['dt_safety']:<6g} "
              f"peak {r['peak_force_x_N_per_m']:7.0f} N/m  tensile/shear 1e7/m  {marks}  "
              f"{r['wall_s']:.0f} s")
    path = write_result("dem_first_push", {"machine_before": before, "work": str(work),
                                           "points": rows})
    print(f"written: {path}")


if __name__ == "__main__":
    main()
