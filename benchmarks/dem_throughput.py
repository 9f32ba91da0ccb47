"""Benchmark: throughput of the bonded cutting scene on YADE (1 and 2 OpenMP threads) and,
with ``--lammps``, on LAMMPS bpm/rotational (1 and 2 MPI ranks) side by side.

Each measurement is a fresh interpreter (YADE sizes its OpenMP pool from
``OMP_NUM_THREADS`` when it is imported) that builds the cutting scene with the
calibrated material (``nx`` x ``ny`` columns, SPEC size by default), runs
``--warm`` steps, then times ``--steps`` steps with YADE's engine timers on.  Thread
counts alternate over ``--reps`` rounds so that a change in the machine's load
reaches both; the medians and the ratio are written with the load before and after.

    .venv/bin/python benchmarks/dem_throughput.py [--nx 8 --ny 6] [--steps 300] [--reps 3] [--concurrent]
                                                  [--lammps] [--block-width-um 200]

``--lammps`` times the same scene (the same spheres, bonds and step: the deck of
``lammps_inputs/bpm_cutting.py``) on 1 and 2 MPI ranks, alternating with the YADE runs in
each round: LAMMPS's own loop time of ``--steps`` steps after ``--warm``, and its memory per
rank.  Particle-steps count the coating's particles on both engines (the LAMMPS tool is a
further set of rigid spheres, reported beside).  Memory per particle: the peak resident set of
the YADE interpreter, LAMMPS's own allocation summed over ranks, each over the coating's
particles: YADE's includes the interpreter and its modules (a few hundred MB), LAMMPS's the
tool's spheres, so both mean something only for scenes of many thousand particles.

``--block-width-um W`` times the bonded block without a tool instead: the calibrated
compression specimen of calibration (``UniaxialConfig``, W x W x 2W, the same YADE packing
read by both engines through ``lammps_inputs.bpm.shared_spheres``), its platens moving from
the first step, on both engines as above.  The LAMMPS deck is the calibration's own, cut to
``--warm`` + ``--steps`` steps and without its gauge dump (YADE's timed loop records
nothing either); the bond records of its tension/shear split stay.  YADE on two threads packs
its own specimen (``randomDensePack`` depends on the thread count, see
``yade_scripts.bonded_material.dense_packing``): 13,694 spheres against 13,700 at W = 200 µm,
seed 1, a difference the rate per particle-step does not feel.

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

# the timed part of both children: ``info`` (the scene's handles), ``warm``, ``steps`` and
# ``scene`` (a label) set by the head before it
TIMED = r"""
import json, resource, time
from yade import O
O.run(warm, True)
O.timingEnabled = True
for e in O.engines:
    e.execTime = 0
t = time.perf_counter(); O.run(steps, True); wall = time.perf_counter() - t
n = len(info["ids"])
print("RESULT " + json.dumps({"threads": int(O.numThreads), "particles": n, "boundary": scene,
      "rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
      "interactions": len(O.interactions), "wall_s": wall, "particle_steps_per_s": n * steps / wall,
      "engine_s": {type(e).__name__: e.execTime / 1e9 for e in O.engines}}))
"""

CHILD = r"""
import sys
from yade_scripts.cutting import CuttingConfig, build
nx, ny, warm, steps, work = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
# free: the SPEC scene as timed since 2026-12-18 (no lateral bonds); walls / periodic: the
# reduced models of ch6-fidelity, with lateral bonds at 0.1
scene = sys.argv[6]
side = {"free": {}, "walls": {"side_walls": True, "interface": "weak"},
        "periodic": {"periodic_y": True, "interface": "weak"}}[scene]
info = build(CuttingConfig(nx=nx, ny=ny, params="tbc", vtk_every_m=0.0, **side), work)
""" + TIMED

BLOCK_CHILD = r"""
import sys
from yade_scripts.params_file import load_params
from yade_scripts.uniaxial_driver import UniaxialConfig, build_uniaxial
width, warm, steps, scene = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), "block"
info = build_uniaxial(UniaxialConfig(material=load_params("tbc").material, width_m=width))
""" + TIMED


def measure(threads: int, a, copies: int = 1, boundary: str = "free") -> list[dict]:
    """``copies`` runs at once, each in its own interpreter on ``threads`` threads."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory() as work:
        def child(k: int) -> list[str]:
            if a.block_width_um > 0:
                return [BLOCK_CHILD, str(a.block_width_um * 1e-6), str(a.warm), str(a.steps)]
            return [CHILD, str(a.nx), str(a.ny), str(a.warm), str(a.steps), f"{work}/{k}", boundary]

        procs = [subprocess.Popen([sys.executable, "-c", *child(k)], env=env, text=True,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  cwd=Path(__file__).resolve().parents[1])
                 for k in range(copies)]
        for k in range(copies):
            os.makedirs(work + f"/{k}", exist_ok=True)
        outs = [p.communicate() for p in procs]
    rows = []
    for out, err in outs:
        found = [json.loads(line[7:]) for line in out.splitlines() if line.startswith("RESULT ")]
        if not found:
            raise RuntimeError(f"measurement on {threads} thread(s) failed:\n{err[-3000:]}")
        rows.append(dict(found[0], copies=copies))
    return rows


def measure_lammps(ranks: int, a) -> dict:
    """The LAMMPS deck of the same scene, cut short to ``a.warm`` + ``a.steps`` steps, on
    ``ranks`` MPI ranks: LAMMPS's loop time of the timed run and its memory."""
    import re

    from lammps_inputs.runner import run_deck

    with tempfile.TemporaryDirectory() as work:
        if a.block_width_um > 0:
            from lammps_inputs.bpm import deck_names, shared_spheres, write_uniaxial
            from yade_scripts.params_file import load_params
            from yade_scripts.uniaxial_driver import UniaxialConfig

            cfg = UniaxialConfig(material=load_params("tbc").material,
                                 width_m=a.block_width_um * 1e-6)
            facts = dict(write_uniaxial(cfg, work, spheres=shared_spheres(cfg)), tool_spheres=0)
            deck = Path(work) / deck_names(cfg.mode)[0]
            text = "\n".join(line for line in deck.read_text().splitlines()
                             if not line.startswith(("dump ", "dump_modify ")))
        else:
            from lammps_inputs.bpm_cutting import CUT_DECK, write_cutting
            from yade_scripts.cutting import CuttingConfig

            facts = write_cutting(CuttingConfig(nx=a.nx, ny=a.ny, params="tbc", vtk_every_m=0.0),
                                  work)
            deck = Path(work) / CUT_DECK
            text = deck.read_text()
        head = text[:text.rindex("\nrun ")]
        deck.write_text(head + f"\nrun {a.warm}\nrun {a.steps}\n")
        run = run_deck(deck, ranks=ranks, timeout_s=3600)
        log = run.log.read_text()
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", log)[-1]
    mem = re.findall(r"Per MPI rank memory allocation \(min/avg/max\) = [0-9.]+ \| ([0-9.]+) \|", log)
    wall, steps = float(loop[0]), int(loop[2])
    n = facts["particles"]
    return {"ranks": ranks, "particles": n, "tool_spheres": facts["tool_spheres"],
            "bonds": facts["bonds"], "wall_s": wall, "particle_steps_per_s": n * steps / wall,
            "memory_bytes": float(mem[-1]) * 2**20 * ranks if mem else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, default=8)
    ap.add_argument("--ny", type=int, default=6)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--concurrent", action="store_true",
                    help="also time two one-thread runs at once (the throughput the machine gives "
                    "independent runs, against which the threads' scaling is judged)")
    ap.add_argument("--lammps", action="store_true",
                    help="also time the same scene on LAMMPS bpm/rotational, 1 and 2 MPI ranks")
    ap.add_argument("--block-width-um", type=float, default=0.0,
                    help="instead of the cutting scene: the calibrated compression specimen of "
                    "this width in um (W x W x 2W, no tool; e.g. 200 for about 18k particles)")
    ap.add_argument("--boundaries", nargs="+", choices=("walls", "periodic"), default=[],
                    help="instead: time the scene's y boundaries side by side on one thread "
                    "(frictionless walls against periodic across y; e.g. --ny 1), alternating")
    a = ap.parse_args()
    before = machine_state()
    if a.boundaries:
        return compare_boundaries(a, before)
    rows, pairs, lmp = [], [], []
    for r in range(a.reps):
        for th in (a.threads if r % 2 == 0 else a.threads[::-1]):
            (row,) = measure(th, a)
            rows.append(row)
            print(f"round {r + 1}, {th} thread(s): {row['particle_steps_per_s']:.3g} "
                  f"particle-steps/s, InteractionLoop {row['engine_s'].get('InteractionLoop', 0):.2f} s "
                  f"of {row['wall_s']:.2f} s", flush=True)
            if a.lammps:
                lmp.append(measure_lammps(th, a))
                print(f"round {r + 1}, LAMMPS {th} rank(s): {lmp[-1]['particle_steps_per_s']:.3g} "
                      "particle-steps/s", flush=True)
        if a.concurrent:   # two one-thread runs at once: what the machine gives independent runs
            both = measure(1, a, copies=2)
            pairs.append(sum(x["particle_steps_per_s"] for x in both))
            print(f"round {r + 1}, two 1-thread runs at once: {pairs[-1]:.3g} particle-steps/s "
                  "together", flush=True)
    med = {th: statistics.median(x["particle_steps_per_s"] for x in rows if x["threads"] == th)
           for th in a.threads}
    summary = {"median_particle_steps_per_s": med,
               "ratio_to_one_thread": {th: med[th] / med[a.threads[0]] for th in a.threads}}
    summary["yade_bytes_per_particle"] = statistics.median(x["rss_bytes"] / x["particles"]
                                                           for x in rows)
    if lmp:
        lm = {k: statistics.median(x["particle_steps_per_s"] for x in lmp if x["ranks"] == k)
              for k in a.threads}
        summary["lammps_median_particle_steps_per_s"] = lm
        summary["lammps_over_yade"] = {k: lm[k] / med[k] for k in a.threads}
        summary["lammps_bytes_per_particle"] = {
            k: statistics.median(x["memory_bytes"] / x["particles"] for x in lmp if x["ranks"] == k)
            for k in a.threads}
        summary["lammps_tool_spheres"] = lmp[0]["tool_spheres"]
        rows += [dict(x, engine="lammps") for x in lmp]
    if pairs:
        summary["two_one_thread_runs_together_particle_steps_per_s"] = statistics.median(pairs)
        summary["two_runs_ratio_to_one_thread"] = statistics.median(pairs) / med[1]
        rows += [{"two_runs_together": p} for p in pairs]
    scene = ({"scene": "block", "block_width_m": a.block_width_um * 1e-6} if a.block_width_um > 0
             else {"scene": "cutting", "nx": a.nx, "ny": a.ny})
    path = write_result("dem_throughput", {"machine_before": before, **scene, "warm": a.warm,
                                           "steps": a.steps, "runs": rows, **summary})
    print(json.dumps(summary), f"\ndem_throughput: {path}")


def compare_boundaries(a, before) -> None:
    """The same scene with each y boundary of ``a.boundaries`` on one thread, the order
    alternating over ``a.reps`` rounds; medians and their ratio to the first boundary's."""
    rows = []
    for r in range(a.reps):
        for b in (a.boundaries if r % 2 == 0 else a.boundaries[::-1]):
            (row,) = measure(1, a, boundary=b)
            rows.append(row)
            print(f"round {r + 1}, {b}: {row['particle_steps_per_s']:.3g} particle-steps/s "
                  f"({row['wall_s']:.1f} s), Collider "
                  f"{row['engine_s'].get('InsertionSortCollider', 0):.2f} s", flush=True)
    med = {b: statistics.median(x["particle_steps_per_s"] for x in rows if x["boundary"] == b)
           for b in a.boundaries}
    summary = {"median_particle_steps_per_s": med,
               "ratio_to_first": {b: med[b] / med[a.boundaries[0]] for b in a.boundaries}}
    path = write_result("dem_throughput", {"machine_before": before, "nx": a.nx, "ny": a.ny,
                                           "steps": a.steps, "warm": a.warm, "mode": "boundaries",
                                           "runs": rows, **summary})
    print(json.dumps(summary), f"\ndem_throughput: {path}")


if __name__ == "__main__":
    main()
