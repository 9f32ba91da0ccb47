"""Cost of the full size study (``make calibrate-size``, issue #23) from measured runs.

    .venv/bin/python benchmarks/size_study_cost.py      # one core, ~5 min CPU

1. The three reference-size tests (60 um, seed 1, the study's own steps) run whole,
   in this process, timed in CPU seconds: their steps per steps-to-peak (where the
   run stopped) and the cost of their ~400 records per time to the peak.
2. At every size of the design the specimen is built as the study builds it
   (packings cached after the first time) and the YADE engines are timed for a few
   hundred steps without records: CPU seconds per particle-step at that size.
3. A full run costs  N (c_step(size) x ratio x steps_to_peak + c_record x records),
   records = 400 x ratio, with the ratio and c_record of its test at the reference
   size (for a bend stopped once its peak is confirmed, the largest beam by default,
   those of a reference beam stopped the same way); the design total is that summed
   over its runs (seeds per size as designed).

Writes ``benchmarks/results/size_study_cost-<UTC time>.json``.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("OMP_NUM_THREADS", "1")

from benchmarks._results import write_result  # noqa: E402


def main() -> int:
    from yade import O

    from calibration.size_study import design, size_config
    from tbcrun.config import replace
    from yade_scripts import three_point_bend as tpb
    from yade_scripts import uniaxial_compression, uniaxial_tension
    from yade_scripts.uniaxial_driver import build_uniaxial

    load0 = os.getloadavg()
    cfg = size_config()
    specs = design(cfg)
    scene = {"bend": tpb, "compression": uniaxial_compression, "tension": uniaxial_tension}
    ref = {}
    # a bend stopped once its peak is confirmed (the largest beam: whole_tail False) has its
    # own steps ratio, measured on a reference beam stopped the same way
    early = any(not s.config.whole_tail for s in specs["bend"])
    for key in ("bend", "bend-early", "compression", "tension"):
        if key == "bend-early" and not early:
            continue
        test = key.split("-")[0]
        sp = next(s for s in specs[test] if s.seed == cfg.seeds[0] and math_eq(
            _size(test, s.config), cfg.reference_size_m))
        c = replace(sp.config, whole_tail=False) if key == "bend-early" else sp.config
        t0 = time.process_time()
        res = scene[test].run(c)
        cpu = time.process_time() - t0
        ref[key] = {"cpu_s": cpu, "steps": res["steps"], "particles": res["n_particles"],
                    "steps_to_peak": c.steps_to_peak,
                    "ratio": res["steps"] / c.steps_to_peak}
        print(key, ref[key], flush=True)
    rows = []
    seen = set()
    for test in ("bend", "compression", "tension"):
        for sp in specs[test]:
            size = _size(test, sp.config)
            if (test, size) in seen:
                continue
            seen.add((test, size))
            if test == "bend":
                tpb.build(sp.config)
            else:
                build_uniaxial(sp.config)
            n = len(O.bodies)
            steps = int(max(300, min(5000, 4e6 / n)))
            O.run(20, True)
            t0 = time.process_time()
            O.run(steps, True)
            c_step = (time.process_time() - t0) / (n * steps)
            rows.append({"test": test, "size_m": size, "particles": n,
                         "ref": ("bend-early" if test == "bend" and not sp.config.whole_tail
                                 else test),
                         "interactions": len(O.interactions), "timed_steps": steps,
                         "cpu_s_per_particle_step": c_step,
                         "steps_to_peak": sp.config.steps_to_peak,
                         "runs": sum(1 for s in specs[test]
                                     if math_eq(_size(test, s.config), size))})
            print(rows[-1], flush=True)
    for key, r in ref.items():
        row = next(x for x in rows if x["test"] == key.split("-")[0]
                   and math_eq(x["size_m"], cfg.reference_size_m))
        records = 400 * r["ratio"]
        engine = row["cpu_s_per_particle_step"] * r["particles"] * r["steps"]
        r["cpu_s_per_particle_record"] = max(0.0, r["cpu_s"] - engine) / (r["particles"] * records)
    total = 0.0
    for row in rows:
        r = ref[row["ref"]]
        steps = r["ratio"] * row["steps_to_peak"]
        row["run_cpu_s"] = row["particles"] * (row["cpu_s_per_particle_step"] * steps
                                               + r["cpu_s_per_particle_record"] * 400 * r["ratio"])
        row["all_runs_cpu_s"] = row["run_cpu_s"] * row["runs"]
        total += row["all_runs_cpu_s"]
        print(f"{row['test']:12s} {row['size_m'] * 1e6:4.0f} um {row['particles']:6d} particles "
              f"{row['run_cpu_s'] / 60:7.1f} min a run x {row['runs']}", flush=True)
    longest = max(r["run_cpu_s"] for r in rows)
    print(f"design: {total / 3600:.2f} core-hours; longest run {longest / 60:.0f} min; on 2 "
          f"free cores >= {max(total / 2, longest) / 3600:.2f} h", flush=True)
    write_result("size_study_cost", {
        "config": {"seeds": list(cfg.seeds), "largest_seeds": cfg.largest_seeds,
                   "heights_m": list(cfg.heights_m), "widths_m": list(cfg.widths_m),
                   "largest_bend_whole_tail": cfg.largest_bend_whole_tail},
        "reference_runs": ref, "rows": rows, "total_cpu_s": total, "longest_run_cpu_s": longest,
        "two_core_wall_s_lower_bound": max(total / 2, longest),
        "load_before": load0, "load_after": os.getloadavg()})
    return 0


def _size(test: str, c) -> float:
    return c.height_m if test == "bend" else c.width_m


def math_eq(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b))


if __name__ == "__main__":
    sys.exit(main())
