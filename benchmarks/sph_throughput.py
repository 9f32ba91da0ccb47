"""Benchmark: 3D solid SPH with JH-2 (SPEC zirconia) at ~50 neighbours per particle.

Measures particle-steps per second (wall clock and per CPU-second) with 1 and 2 OpenMP threads,
the median of --reps repetitions, and the memory per particle. Every run writes a new file
benchmarks/results/sph_throughput-<UTC timestamp>.json (never overwriting an earlier one) with the
host, CPU count, load average before and after, git commit, versions and every repetition.

    .venv/bin/python benchmarks/sph_throughput.py [--n 30] [--steps 20] [--reps 3] [--threads 1 2]
                                                   [--skin F] [--out FILE] [--core PATH/_core.so]
                                                   [--passes cluster scalar]

--passes measures the cluster-pair pass (sph/cluster_pass.hpp, the solver's default where the CPU
has AVX2; "cluster" = the best instruction set the CPU has, "cluster-avx2" = AVX2 even where
AVX-512VL is there) and the scalar pair pass side by side, alternating, in the same process.

--core loads another build of sph_ext._core (e.g. a saved copy of an earlier build) so that two
builds can be compared under the same machine load.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from _results import machine_state_before, preload_core, write_result  # noqa: E402


def build(sx, M, n_side: int, h_over_dx: float, seed: int = 0, skin: float | None = None, cluster: bool = True,
          cluster_isa: int = 0):
    dx = 2e-6
    opts = {"cluster_pass": cluster, "cluster_isa": cluster_isa}
    if skin is not None:
        opts["neighbor_skin"] = skin
    sim = sx.Simulation(3, kernel="wendland", av_alpha=1.0, av_beta=2.0, **opts)
    m = sim.add_material(M.zirconia())
    x = sx.lattice([0, 0, 0], [n_side * dx] * 3, dx)
    rng = np.random.default_rng(seed)
    x += rng.uniform(-0.05, 0.05, x.shape) * dx  # break the lattice symmetry a little
    v = np.zeros_like(x)
    v[:, 2] = -300.0 * (x[:, 2] / (n_side * dx))  # compressive velocity field: JH-2 yields and damages within the run
    sim.add_block(x, m, dx, velocity=v, h_over_dx=h_over_dx)
    sim.build()
    return sim


def _neighbours_in_support(sx, s) -> float:
    off, _ = sx.neighbor_lists(np.array(s.x), 2.0 * float(np.mean(s.h)))
    return float(off[-1]) / s.n


def measure(sx, M, core, n_side: int, steps: int, threads: int, h_over_dx: float,
            skin: float | None = None, cluster: bool = True, cluster_isa: int = 0) -> dict:
    core.set_num_threads(threads)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    sim = build(sx, M, n_side, h_over_dx, skin=skin, cluster=cluster, cluster_isa=cluster_isa)
    s = sim.solver
    s.run_steps(2)  # warm-up (allocations)
    t_before = dict(s.timers)
    t0, c0 = time.perf_counter(), time.process_time()
    s.run_steps(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {
        "threads": threads, "pass": s.pair_pass_used, "particles": s.n, "steps": steps, "wall_s": wall,
        "particle_steps_per_s": s.n * steps / wall,
        "cpu_s": cpu,
        "particle_steps_per_cpu_s": s.n * steps / cpu,  # robust to other jobs on a shared machine
        "listed_pairs_per_particle": s.n_pairs / s.n,   # Verlet list incl. skin (0 with the cluster pass)
        "cluster_pairs": s.n_cluster_pairs,              # the cluster pass's list (4 x 4 lanes each)
        "neighbours_per_particle": _neighbours_in_support(sx, s),
        "neighbour_rebuilds": s.rebuilds,
        "neighbor_skin": sim.params.neighbor_skin,
        "max_damage": float(np.max(s.damage)), "max_eps_p": float(np.max(s.eps_p)),
        "checksum_rho_mean": float(np.mean(s.rho)), "checksum_v_rms": float(np.sqrt(np.mean(np.square(s.v)))),
        "peak_rss_growth_bytes_per_particle": (rss1 - rss0) * 1024.0 / s.n,
        "solver_bytes_per_particle": s.memory_bytes() / s.n,
        "phase_seconds_timed_steps": {k: v - t_before.get(k, 0.0) for k, v in s.timers.items()},
    }


def _git(*args) -> str | None:
    try:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=30, help="particles per side (n^3 particles)")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--reps", type=int, default=3, help="repetitions per thread count (the median is reported)")
    ap.add_argument("--h-over-dx", type=float, default=1.2)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--skin", type=float, default=None,
                    help="Verlet skin as a fraction of the support radius (default: the solver's)")
    ap.add_argument("--out", default=None, help="output file (default: a new benchmarks/results/sph_throughput-<UTC>.json)")
    ap.add_argument("--core", default=None, help="path of another sph_ext._core build to measure")
    ap.add_argument("--label", default="", help="free text stored in the results (e.g. 'baseline')")
    ap.add_argument("--passes", nargs="+", choices=["cluster", "cluster-avx2", "scalar"], default=["cluster", "scalar"],
                    help="pair passes to measure (alternated within each repetition)")
    a = ap.parse_args()
    if a.core:
        preload_core(os.path.abspath(a.core))
    import sph_ext as sx
    from sph_ext import _core
    from sph_ext import materials as M

    if a.out and os.path.exists(a.out):
        raise SystemExit(f"{a.out} exists; results files are never overwritten")
    res = {"case": "3D JH-2 zirconia block, Wendland C2, h/dx %.2f, AV, KDK integrator, %d^3 particles"
                   % (a.h_over_dx, a.n),
           "label": a.label,
           "utc": _dt.datetime.now(_dt.timezone.utc).isoformat(),
           **machine_state_before(),
           "git_commit": _git("rev-parse", "HEAD"), "git_dirty": bool(_git("status", "--porcelain", "sph_ext")),
           "core_module": os.path.abspath(_core.__file__),
           "runtime": {"python": platform.python_version(), "numpy": np.__version__,
                        "OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY")},
           "target_particle_steps_per_s": 1.5e6,
           "runs": []}
    res["cluster_pass_available"] = bool(_core.cluster_pass_available())
    res["cluster_isa_of_this_cpu"] = {0: "none", 1: "AVX2", 2: "AVX-512VL"}[_core.cluster_isa()]
    for th in a.threads:
        for rep in range(a.reps):
          for ps in a.passes:
            r = measure(sx, M, _core, a.n, a.steps, th, a.h_over_dx, a.skin, cluster=ps != "scalar",
                        cluster_isa=1 if ps == "cluster-avx2" else 0)
            r["rep"] = rep
            r["requested_pass"] = ps
            r["load_average"] = os.getloadavg()
            res["runs"].append(r)
            print(f"threads={th} rep={rep} pass={r['pass']}: {r['particle_steps_per_s']:.3e} particle-steps/s (wall), "
                  f"{r['particle_steps_per_cpu_s']:.3e} per CPU-second, {r['neighbours_per_particle']:.1f} neighbours, "
                  f"{r['solver_bytes_per_particle']:.0f} B/particle (solver arrays), load {r['load_average'][0]:.2f}",
                  flush=True)
    res["load_average_after"] = os.getloadavg()
    summary = {}
    for ps in a.passes:
        for th in a.threads:
            rr = [r for r in res["runs"] if r["threads"] == th and r["requested_pass"] == ps]
            summary[f"{ps}/{th}"] = {
                "pass": rr[0]["pass"], "threads": th,
                "median_particle_steps_per_s": statistics.median(r["particle_steps_per_s"] for r in rr),
                "median_particle_steps_per_cpu_s": statistics.median(r["particle_steps_per_cpu_s"] for r in rr),
                "median_pair_pass_s": statistics.median(r["phase_seconds_timed_steps"]["pass_density_gradient"] for r in rr),
                "solver_bytes_per_particle": rr[0]["solver_bytes_per_particle"],
                "reps": len(rr),
            }
        base = summary[f"{ps}/{a.threads[0]}"]["median_particle_steps_per_s"]
        for th in a.threads:
            summary[f"{ps}/{th}"]["speedup_vs_%d_thread" % a.threads[0]] = summary[f"{ps}/{th}"]["median_particle_steps_per_s"] / base
    if "cluster" in a.passes and "scalar" in a.passes:
        for th in a.threads:
            summary[f"cluster/{th}"]["speedup_vs_scalar_pass"] = (summary[f"cluster/{th}"]["median_particle_steps_per_s"]
                                                                  / summary[f"scalar/{th}"]["median_particle_steps_per_s"])
    res["summary"] = summary
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "x") as f:   # "x": never overwrite
            json.dump(res, f, indent=2)
        out = a.out
    else:   # benchmarks/results/sph_throughput-<UTC>.json through the shared writer (adds versions, git)
        out = str(write_result("sph_throughput", res))
    for key, sm in summary.items():
        print(f"median {key} ({sm['pass']}): {sm['median_particle_steps_per_s']:.3e} /s wall, "
              f"{sm['median_particle_steps_per_cpu_s']:.3e} /CPU-s, {sm['solver_bytes_per_particle']:.0f} B/particle")
    print("wrote", out)


if __name__ == "__main__":
    main()
