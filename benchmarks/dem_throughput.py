"""Benchmark: YADE throughput of the bonded cutting scene on 1 and 2 OpenMP threads.

Each measurement is a fresh interpreter (YADE sizes its OpenMP pool from
``OMP_NUM_THREADS`` when it is imported) that builds the cutting scene with the
calibrated material (``nx`` x ``ny`` columns, SPEC size by default), runs
``--warm`` steps, then times ``--steps`` steps with YADE's engine timers on.  Thread
counts alternate over ``--reps`` rounds so that a change in the machine's load
reaches both; the medians and the ratio are written with the load before and after.

    .venv/bin/python benchmarks/dem_throughput.py [--nx 8 --ny 6] [--steps 300] [--reps 3]

Writes ``benchmarks/results/dem_throughput-<UTC>.json``.  Pause other jobs while it
runs: two threads on a machine whose other core is busy measure the contention, not
the code.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine_state, write_result  # noqa: E402

CHILD = r"""
import json, sys, time
from yade import O
from yade_scripts.cutting import CuttingConfig, build
nx, ny, warm, steps, work = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
info = build(CuttingConfig(nx=nx, ny=ny, params="tbc", vtk_every_m=0.0), work)
O.run(warm, True)
O.timingEnabled = True
for e in O.engines:
    e.execTime = 0
t = time.perf_counter(); O.run(steps, True); wall = time.perf_counter() - t
n = len(info["ids"])
print("RESULT " + json.dumps({"threads": int(O.numThreads), "particles": n,
      "interactions": len(O.interactions), "wall_s": wall, "particle_steps_per_s": n * steps / wall,
      "engine_s": {type(e).__name__: e.execTime / 1e9 for e in O.engines}}))
"""


def measure(threads: int, a) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory() as work:
        res = subprocess.run([sys.executable, "-c", CHILD, str(a.nx), str(a.ny), str(a.warm),
                              str(a.steps), work], env=env, capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parents[1], check=False)
    for line in res.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    raise RuntimeError(f"measurement on {threads} thread(s) failed:\n{res.stderr[-3000:]}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, default=8)
    ap.add_argument("--ny", type=int, default=6)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    a = ap.parse_args()
    before = machine_state()
    rows = []
    for r in range(a.reps):
        for th in (a.threads if r % 2 == 0 else a.threads[::-1]):
            row = measure(th, a)
            rows.append(row)
            print(f"round {r + 1}, {th} thread(s): {row['particle_steps_per_s']:.3g} "
                  f"particle-steps/s, InteractionLoop {row['engine_s'].get('InteractionLoop', 0):.2f} s "
                  f"of {row['wall_s']:.2f} s", flush=True)
    med = {th: statistics.median(x["particle_steps_per_s"] for x in rows if x["threads"] == th)
           for th in a.threads}
    summary = {"median_particle_steps_per_s": med,
               "ratio_to_one_thread": {th: med[th] / med[a.threads[0]] for th in a.threads}}
    path = write_result("dem_throughput", {"machine_before": before, "nx": a.nx, "ny": a.ny,
                                           "steps": a.steps, "runs": rows, **summary})
    print(json.dumps(summary), f"\ndem_throughput: {path}")


if __name__ == "__main__":
    main()
