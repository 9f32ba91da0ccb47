"""Benchmark: the 2D dam break (sph_scenes/dambreak.py) timed side by side in our solver and in
LIGGGHTS 3.8.0's SPH (liggghts_inputs/sph_dambreak.py), same case.

Both codes get the same particles (positions, densities, mass), kernel, h, Tait EOS, artificial
viscosity, dynamic wall particles, fixed time step, neighbour skin and number of steps; the
neighbour counts of both are recorded.  LIGGGHTS (Debian, MPI-only) runs on 1 and 2 MPI ranks
(``--ranks``), ours with 1 and 2 OpenMP threads (``--threads``); the summary gives the ratio at
each core count (ours with N threads / LIGGGHTS with N ranks) and against 1 rank.  Each configuration is
repeated ``--reps`` times and the median is reported; the timed part is the step loop only
(LIGGGHTS: its ``Loop time``; ours: ``run_steps``), set-up excluded.  The case starts from rest,
so the neighbour lists are rebuilt rarely in both codes during the timed steps.

Every run writes a new file benchmarks/results/sph_vs_liggghts-<UTC time>.json through
benchmarks/_results.py (never overwriting an earlier one) with the host, load average before and
after, git commit, versions, every repetition, the phase breakdowns, the CPU share each run got
(CPU seconds / wall seconds: below 1 on a loaded machine) and the ratios.  Run it under ``nice``
on a shared machine:

    OMP_NUM_THREADS=1 nice .venv/bin/python benchmarks/sph_vs_liggghts.py [--column-particles 100]
        [--steps 300] [--reps 3] [--threads 1 2] [--ranks 1 2] [--core PATH/_core.so]

Suggested make target: ``bench-sph-liggghts`` running exactly that line.  Ours runs the solver's
default pair pass (the cluster pass where the CPU has AVX2); ``SPH_CLUSTER_PASS=0`` measures the
scalar pass (the pass used is recorded per run).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import os
import platform
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
sys.path.insert(0, HERE)
from _results import RESULTS, cpu_model, preload_core, write_result  # noqa: E402


def measure_ours(cfg, steps: int, threads: int) -> dict:
    from sph_ext import _core

    from sph_scenes.dambreak import build

    _core.set_num_threads(threads)
    sim, _ = build(cfg)
    s = sim.solver
    s.run_steps(2)  # warm-up (allocations, first list)
    t_before = dict(s.timers)
    r_before = s.rebuilds
    t0, c0 = time.perf_counter(), time.process_time()
    s.run_steps(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"code": "ours", "threads": threads, "pass": s.pair_pass_used, "particles": s.n, "steps": steps,
            "wall_s": wall, "cpu_s": cpu,
            "particle_steps_per_s": s.n * steps / wall, "particle_steps_per_cpu_s": s.n * steps / cpu,
            "cpu_share": cpu / wall,
            "listed_neighbours_per_particle": s.n_pairs / s.n,  # full list incl. the skin (0: cluster pass)
            "cluster_pairs": s.n_cluster_pairs,
            "neighbour_builds": s.rebuilds - r_before,
            "phase_seconds": {k: v - t_before.get(k, 0.0) for k, v in s.timers.items()},
            "solver_bytes_per_particle": s.memory_bytes() / s.n}


def _run_liggghts(cfg, steps: int, workdir: str, ranks: int) -> dict:
    """The timing of one LIGGGHTS run of the dam-break deck, without output, on ``ranks`` ranks."""
    from liggghts_inputs import sph_dambreak as L

    return L.run(cfg, workdir, steps=steps, output=False, ranks=ranks)["timing"]


def measure_liggghts(cfg, steps: int, workdir: str, ranks: int = 1) -> dict:
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    tm = _run_liggghts(cfg, steps, workdir, ranks)
    total = time.perf_counter() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    n = tm["atoms"]
    return {"code": "liggghts", "ranks": tm["ranks"], "particles": n, "steps": steps, "wall_s": tm["loop_s"],
            "process_wall_s": total,
            "process_cpu_s": (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime),
            "particle_steps_per_s": n * steps / tm["loop_s"],
            "cpu_share": ((ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)) / total,  # whole process, start-up included
            "listed_neighbours_per_particle": 2.0 * tm.get("half_list_neighbours_per_atom", float("nan")),
            "neighbour_builds": tm.get("neighbour_builds"),
            "phase_seconds": {k[:-2]: v for k, v in tm.items() if k.endswith("_s") and k != "loop_s"}}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--column-particles", type=int, default=100,
                    help="particles across the column width a (100: ~23,000 particles)")
    ap.add_argument("--steps", type=int, default=300, help="timed steps per run")
    ap.add_argument("--reps", type=int, default=3, help="repetitions per configuration (median reported)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="our OpenMP thread counts")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2],
                    help="LIGGGHTS MPI rank counts (mpirun for more than one)")
    ap.add_argument("--core", default=None, help="path of another sph_ext._core build to measure")
    ap.add_argument("--results-dir", default=str(RESULTS), help="folder of the results file")
    ap.add_argument("--label", default="", help="free text stored in the results")
    a = ap.parse_args()
    if a.core:
        preload_core(os.path.abspath(a.core))

    from sph_ext import _core

    from sph_scenes.dambreak import DamBreakConfig
    from tbcrun.config import to_dict

    cfg = DamBreakConfig(column_particles=a.column_particles)
    res = {"case": (f"2D dam break (Martin & Moyce n^2 = 2), {cfg.kernel} kernel, h/dx {cfg.h_over_dx}, Tait, "
                    f"Monaghan AV alpha {cfg.av_alpha} beta {cfg.av_beta}, {cfg.wall_layers} rows of dynamic wall "
                    f"particles, fixed dt {cfg.dt_s:.4e} s, {a.steps} steps from rest"),
           "label": a.label,
           "utc": _dt.datetime.now(_dt.timezone.utc).isoformat(),
           "host": platform.node(), "cpu_count": os.cpu_count(), "cpu_model": cpu_model(),
           "load_average_before": os.getloadavg(),
           "core_module": os.path.abspath(_core.__file__),
           "env": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OMP_WAIT_POLICY")},
           "liggghts_note": "Debian LIGGGHTS 3.8.0 is built with MPI only (no OpenMP): one rank = one core",
           "config": to_dict(cfg), "runs": []}
    with tempfile.TemporaryDirectory(prefix="sph_vs_liggghts-") as tmp:
        plan = [("liggghts", rk) for rk in a.ranks] + [("ours", th) for th in a.threads]
        for rep in range(a.reps):          # interleaved, so that a load change hits every code alike
            for code, th in plan:
                r = (measure_liggghts(cfg, a.steps, os.path.join(tmp, f"rep{rep}-ranks{th}"), ranks=th)
                     if code == "liggghts" else measure_ours(cfg, a.steps, th))
                r["rep"] = rep
                r["load_average"] = os.getloadavg()
                res["runs"].append(r)
                print(f"{code:8s} threads/ranks={th} rep={rep}: {r['particle_steps_per_s']:.3e} particle-steps/s, "
                      f"{r['particles']} particles, {r['listed_neighbours_per_particle']:.1f} listed neighbours, "
                      f"load {r['load_average'][0]:.2f}", flush=True)
    res["load_average_after"] = os.getloadavg()
    summary = {}
    for code, th in plan:
        rr = [r for r in res["runs"] if r["code"] == code and r.get("threads", r.get("ranks")) == th]
        med = statistics.median(r["particle_steps_per_s"] for r in rr)
        phases = {k: statistics.median(r["phase_seconds"][k] for r in rr) for k in rr[0]["phase_seconds"]}
        summary[f"{code}_{th}"] = {"median_particle_steps_per_s": med, "reps": len(rr), "particles": rr[0]["particles"],
                                   "steps": a.steps, "listed_neighbours_per_particle": rr[0]["listed_neighbours_per_particle"],
                                   "median_phase_seconds": phases,
                                   "median_cpu_share": statistics.median(r["cpu_share"] for r in rr),
                                   "all_particle_steps_per_s": [r["particle_steps_per_s"] for r in rr]}
    # ratios: ours with N threads against LIGGGHTS with N ranks (same core count), and against 1 rank
    ratios = {}
    if "liggghts_1" in summary:
        base = summary["liggghts_1"]["median_particle_steps_per_s"]
        for th in a.threads:
            summary[f"ours_{th}"]["ratio_to_liggghts_1_rank"] = summary[f"ours_{th}"]["median_particle_steps_per_s"] / base
    for th in a.threads:
        if f"liggghts_{th}" in summary:
            r = summary[f"ours_{th}"]["median_particle_steps_per_s"] / summary[f"liggghts_{th}"]["median_particle_steps_per_s"]
            summary[f"ours_{th}"]["ratio_to_liggghts_same_cores"] = r
            ratios[f"{th}_cores"] = r
    res["summary"] = summary
    res["ratio_ours_to_liggghts_per_core_count"] = ratios
    out = write_result("sph_vs_liggghts", res, results_dir=Path(a.results_dir))
    for k, sm in summary.items():
        extra = "".join(f", {lab} {sm[key]:.2f}" for key, lab in (("ratio_to_liggghts_same_cores", "ratio to LIGGGHTS (same cores)"),
                                                                  ("ratio_to_liggghts_1_rank", "to LIGGGHTS 1 rank")) if key in sm)
        print(f"median {k}: {sm['median_particle_steps_per_s']:.3e} particle-steps/s{extra} "
              f"(CPU share {sm['median_cpu_share']:.2f})")
    for k, r in ratios.items():
        print(f"ours / LIGGGHTS at {k.replace('_', ' ')}: {r:.2f}")
    print("load average before", res["load_average_before"], "after", res["load_average_after"])
    print("wrote", out)


if __name__ == "__main__":
    main()
