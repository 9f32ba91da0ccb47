"""Benchmark: a 3D Taylor bar in our SPH core and in LAMMPS's Smooth Mach Dynamics (MACHDYN
``smd/ulsph`` and ``smd/tlsph``), side by side, same particles, same physics as far as the codes
allow (issue #25 item 2).

The case (:class:`lammps_inputs.smd.TaylorBarConfig`, defaults): an aluminium-like cylinder,
D 10 mm, L 30 mm, rho0 2700 kg/m^3, E 70 GPa, nu 0.3, linear EOS p = c0^2 (rho - rho0), J2 with
Y0 300 MPa and no hardening, hits a rigid frictionless wall at 200 m/s; 15 particles across the
diameter (dx 0.667 mm, 7,965 particles), h = 1.3 dx, fixed dt = 0.25 h / (c_L + v0) in both
codes, to t_end = rho0 v0 L0 / Y0 = 54 us (the bar has rebounded by then).  The LAMMPS deck and
data file are generated from the same configuration by :mod:`lammps_inputs.smd` into
``results/sph_vs_lammps_smd/<UTC>/<style>/`` (never hand-written) and run through
:func:`lammps_inputs.runner.run_deck` (``lmp`` of ``.venv-lammps`` as its own process; 2 ranks by
MPICH's ``mpiexec`` from that environment, by full path).  Ours runs as its own process too
(this file with ``--child-ours``), on 1 and 2 OpenMP threads.

Accuracy figure: the final length L_f / L_0 (z_max - z_min + dx over the lattice's L_0, at
t_end).  Reference: the Richardson-extrapolated L_f / L_0 of OUR code over three finer/coarser
grids (``--reference-across``, default D/dx = n, 4n/3, 16n/9, through
:func:`tbc_analysis.post.grid_convergence`; the finest value if the three are not monotonic).
Why ours: there is no exact solution of the elastic-plastic Taylor bar; the classic analytic
estimate of Wilkins & Guinan (1973), L_f/L_0 = exp(-rho0 v0^2 / (2 Y0)) = 0.835 here, is for a
rigid-perfectly-plastic bar and leaves out the elastic part that their own fits add back
(L_f/L_0 = (1 - h/L0) exp(...) + h/L0), so an elastic bar must end longer: ours converges to
~0.87.  The Wilkins-Guinan value is reported beside, as context only.  Using our own converged
value favours a code whose discretisation error has our sign; by default LAMMPS is not run at
the reference grids (its finest grid costs ~3x ours), so the figure compares each code's
error at the benchmark dx against one continuum estimate.  ``--reference-codes ours ulsph``
runs a MACHDYN style at the same grids too (1 rank) and reports its distance from its own
limit beside (``error_vs_own_limit``).  The grids' cross-sections (the lattice columns inside
the circle) exceed pi D^2/4 by a different amount at each D/dx (+0.16 / +0.59 / +0.78 % at
15 / 20 / 27 across, +1.3 % at 14), which puts ~0.1 % of noise on the grid sequence.

What is matched and what is not (each item: ours | LAMMPS):

* particles: identical positions, masses rho0 dx^3, volumes dx^3, initial velocity;
* kernel: Wendland C2, support 2h | spiky W ~ (H - r)^3 with support H = radius_i + radius_j
  = 2h (``radius`` = h): the same neighbours, another shape (its 3D normalisation 14.03/(pi..)
  is 2 % off the exact 15/pi); TLSPH evaluates it in the reference configuration;
* formulation: updated Lagrangian, continuity density, m_i m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2)
  grad W, Jaumann rate | ulsph: updated Lagrangian, volume advanced with tr(D), -V_i V_j (sigma_i
  + sigma_j) grad W, Jaumann rate; tlsph: total Lagrangian (reference neighbours kept for the whole
  run), kernel-gradient correction, PK1 stress, polar decomposition (unrotated frame);
* EOS: p = c0^2 (rho - rho0) | ulsph: K (rho/rho0 - 1), K = rho0 c0^2: the same law; tlsph: the
  rate form dp/dt = -K tr(D) (equal to second order in the volumetric strain, ~1e-2 here);
* strength: J2 radial return, sigma_y = Y0 + H eps_p, in all three (same G, Y0, H);
* artificial viscosity: Monaghan, alpha 1, beta 0, signal speed c_L, approaching pairs only,
  mu = h v.x / (r^2 + 0.01 h^2) | mu' = H v.x / (r + 0.1 H)^2 on approaching AND receding
  pairs, ulsph with the bulk c0 (|v.x|/(r+0.1H) capped at 1.1 c0), tlsph with c_L (capped at
  0.01 c_L); Q1 (:func:`lammps_inputs.smd.lammps_q1`) makes the pair viscosity equal to ours for
  an approaching pair at r = dx (ulsph 0.99, tlsph 0.78); Q2 = 0;
* hourglass control: none | ulsph none (hg 0); tlsph hg = 10 (``tlsph_hourglass``, the MACHDYN
  examples' value: total-Lagrangian SPH needs it against zero-energy modes);
* wall: a plane z = 0, penalty F = k (dx/2 - z), k = kappa m c^2 / h^2, frictionless, undamped, in
  both | ours takes each particle's current signal speed for c, LAMMPS (``fix wall/harmonic``,
  eps = k/2) the reference c_L: equal at rho0 (c varies by < 1 % here);
* time step, end time, neighbour skin (10 % of the support) and the every-step rebuild check:
  the same; integrators: kick-drift-kick with rates at the predicted velocity | velocity Verlet
  with the extrapolated velocity ``vest`` (the same structure);
* parallelism: OpenMP threads | MPI ranks (MACHDYN has no OpenMP styles); "cores" = threads or ranks.

Measured, per code and core count, ``--reps`` repetitions alternated (the order of the codes is
reversed every other repetition, so that a change of the machine's load reaches all alike),
medians reported: wall time of the step loop (LAMMPS's ``Loop time``; ours the ``run_steps`` loop
after the build), particle-steps per second and per core, the process's CPU seconds (CPU share
below the core count on a loaded machine), peak resident memory per particle (ours: the child's
VmHWM after the run; LAMMPS on one rank: the lmp process's peak from RUSAGE_CHILDREN of a fresh
helper process, on two: the ranks' VmHWM summed, sampled every 0.1 s), LAMMPS's own memory
estimate, and the marginal memory per particle ((peak at n - peak at a small size) / (n - n_small),
``--memory-across``, 1 core, 20 steps): the raw figure includes the interpreter and its modules
(ours, ~40 MB) or the binary and its libraries (LAMMPS, ~30 MB), the marginal one does not.
The load average is recorded before, after and with every run.  Writes
``benchmarks/results/sph_vs_lammps_smd-<UTC>.json`` (:mod:`_results`).  On a shared machine run it under ``nice``:

    nice -n 19 .venv/bin/python benchmarks/sph_vs_lammps_smd.py [--particles-across 15] [--reps 3]
        [--cores 1 2] [--styles ulsph tlsph] [--reference-across 15 20 27 | --no-reference]
        [--reference-codes ours ulsph] [--quick] [--label TEXT]

``--quick``: 8 across (1,200 particles), one repetition, reference grids 8, 11, 14 (development).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import resource
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
sys.path.insert(0, HERE)
from _results import RESULTS, machine_state_before, write_result  # noqa: E402

RUN_ROOT = Path(REPO) / "results" / "sph_vs_lammps_smd"
LAUNCHERS = ("mpiexec", "mpiexec.hydra", "hydra_pmi_proxy", "mpirun")


# ------------------------------------------------------------------------------------------ ours
def build_ours(cfg, cluster: bool | None = None):
    """Our Taylor bar from ``cfg`` (:class:`lammps_inputs.smd.TaylorBarConfig`): the Simulation,
    built, with the particles of :func:`lammps_inputs.smd.bar_particles` in their order."""
    import sph_ext as sx
    from sph_ext import materials as M

    from lammps_inputs.smd import bar_particles, derived

    d = derived(cfg)
    opts = {} if cluster is None else {"cluster_pass": cluster}
    sim = sx.Simulation(3, kernel="wendland", av_alpha=cfg.av_alpha, av_beta=0.0, dt_fixed=d["dt_s"],
                        neighbor_skin=cfg.neighbor_skin, **opts)
    m = sim.add_material(M.material(M.linear_eos(cfg.density_kg_per_m3, d["c0_m_per_s"]),
                                    M.j2(d["shear_modulus_Pa"], cfg.yield_Pa, cfg.hardening_Pa)))
    sim.add_block(bar_particles(cfg), m, d["dx_m"], velocity=(0.0, 0.0, -cfg.speed_m_per_s),
                  h_over_dx=cfg.h_over_dx)
    sim.add_plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], stiffness=cfg.wall_stiffness,
                  contact_distance=d["wall_contact_distance_m"])
    sim.build()
    return sim


def _vm(key: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    return 0


def child_ours(cfg_json: str, steps_arg: str, threads: int) -> None:
    """One measurement of ours in this (fresh) process; prints ``RESULT {json}``."""
    import numpy as np

    import sph_ext as sx
    from sph_ext import _core

    from lammps_inputs.smd import TaylorBarConfig, bar_particles, derived
    from tbcrun.config import from_mapping

    cfg = from_mapping(TaylorBarConfig, json.loads(cfg_json))
    d = derived(cfg)
    steps = d["steps"] if steps_arg == "full" else int(steps_arg)
    _core.set_num_threads(threads)
    rss_before_build = _vm("VmRSS")
    t0 = time.perf_counter()
    sim = build_ours(cfg)
    s = sim.solver
    build_s = time.perf_counter() - t0
    x_start = np.array(s.x)
    t0, c0 = time.perf_counter(), time.process_time()
    s.run_steps(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = _vm("VmHWM")   # before the diagnostics below allocate
    x0 = bar_particles(cfg)
    off, _ = sx.neighbor_lists(x_start, d["support_m"])
    z, dx = np.asarray(s.x)[:, 2], d["dx_m"]
    r = np.hypot(np.asarray(s.x)[:, 0], np.asarray(s.x)[:, 1])
    r0 = float(np.max(np.hypot(x0[:, 0], x0[:, 1])))
    print("RESULT " + json.dumps({
        "threads": threads, "pass": s.pair_pass_used, "particles": s.n, "steps": steps, "loop_s": wall,
        "loop_cpu_s": cpu, "build_s": build_s, "time_s": s.time,
        "L_ratio": float(z.max() - z.min() + dx) / d["L0_m"],
        "foot_radius_ratio": float(r.max() + 0.5 * dx) / (r0 + 0.5 * dx),
        "vz_final_m_per_s": float(np.mean(np.asarray(s.v)[:, 2])),
        "neighbours_in_support_per_particle": float(off[-1]) / s.n,
        "neighbour_builds": s.rebuilds, "solver_bytes_per_particle": s.memory_bytes() / s.n,
        "rss_before_build_bytes": rss_before_build, "self_peak_rss_bytes": peak}), flush=True)


# ------------------------------------------------------------------------------- measurement
class _PeakRSS:
    """Samples VmHWM (peak resident set) of every descendant of this process every ``period_s``
    while a LAMMPS measurement runs: ``peak`` maps pid -> (name, bytes), launchers left out."""

    def __init__(self, period_s: float = 0.1):
        self.period_s, self.peak, self._stop = period_s, {}, threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()

    def _descendants(self) -> list[int]:
        kids: dict[int, list[int]] = {}
        for p in os.listdir("/proc"):
            if not p.isdigit():
                continue
            try:
                with open(f"/proc/{p}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            kids.setdefault(ppid, []).append(int(p))
        out, todo = [], [os.getpid()]
        while todo:
            for c in kids.get(todo.pop(), []):
                out.append(c)
                todo.append(c)
        return out

    def _sample(self) -> None:
        for pid in self._descendants():
            try:
                with open(f"/proc/{pid}/status") as f:
                    st = dict(line.split(":", 1) for line in f if ":" in line)
            except OSError:
                continue
            name = st.get("Name", "").strip()
            hwm = int(st.get("VmHWM", "0 kB").split()[0]) * 1024
            if name in LAUNCHERS or hwm == 0:
                continue
            self.peak[pid] = (name, max(hwm, self.peak.get(pid, (name, 0))[1]))

    def _loop(self) -> None:
        while not self._stop.is_set():
            self._sample()
            self._stop.wait(self.period_s)


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def measure_ours(cfg, threads: int, steps: str = "full") -> dict:
    from tbcrun.config import to_dict

    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cpu0, t0 = _children_cpu(), time.perf_counter()
    p = subprocess.run([sys.executable, os.path.abspath(__file__), "--child-ours", json.dumps(to_dict(cfg)),
                        steps, str(threads)], env=env, cwd=REPO, capture_output=True, text=True)
    total, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    found = [json.loads(line[7:]) for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    if p.returncode != 0 or not found:
        raise RuntimeError(f"our Taylor bar on {threads} thread(s) failed (exit {p.returncode}):\n{p.stderr[-3000:]}")
    r = found[0]
    r.update(code="ours", cores=threads, process_wall_s=total, process_cpu_s=cpu,
             peak_rss_bytes=r["self_peak_rss_bytes"], peak_rss_how="the process's VmHWM after the run")
    return r


LAMMPS_HELPER = r"""
import json, resource, sys
from lammps_inputs.runner import LammpsError, run_deck
try:
    run = run_deck(sys.argv[1], ranks=int(sys.argv[2]), log=sys.argv[3], timeout_s=3600)
except LammpsError as exc:
    sys.exit(f"LAMMPS failed: {exc}")
print("RESULT " + json.dumps({"warnings": run.warnings[:5], "wall_s": run.wall_s,
      "largest_process_peak_rss_bytes": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024}))
"""


def measure_lammps(cfg, style: str, ranks: int, folder: Path, tag: str, steps: int | None = None) -> dict:
    """One LAMMPS run of the deck in ``folder`` (written first if missing, or for ``steps``), through
    :func:`lammps_inputs.runner.run_deck` in a fresh helper process, so that the helper's
    RUSAGE_CHILDREN peak is this run's (the largest of its processes: exact on one rank)."""
    from lammps_inputs.smd import DECK, read_taylor_bar, write_taylor_bar

    deck = folder / DECK
    facts = write_taylor_bar(cfg, folder, style, steps=steps) if steps is not None or not deck.exists() else None
    log = folder / f"{tag}.log"
    cpu0, t0 = _children_cpu(), time.perf_counter()
    with _PeakRSS() as mem:
        p = subprocess.run([sys.executable, "-c", LAMMPS_HELPER, str(deck), str(ranks), str(log)], cwd=REPO,
                           capture_output=True, text=True)
    total, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    found = [json.loads(line[7:]) for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    if p.returncode != 0 or not found:
        raise RuntimeError(f"LAMMPS smd/{style} on {ranks} rank(s) failed (exit {p.returncode}): "
                           f"{(p.stderr or p.stdout)[-3000:]}")
    r = read_taylor_bar(log.read_text(errors="replace"), cfg)
    largest = found[0]["largest_process_peak_rss_bytes"]
    sampled = sum(v for name, v in mem.peak.values() if name == "lmp")
    if ranks == 1:   # exact: the helper's only child
        peak, how = largest, "the lmp process's peak (RUSAGE_CHILDREN of a fresh helper)"
    else:            # the sampler's sum over the ranks; never below the largest rank's exact peak
        peak, how = max(sampled, largest), "sum of the ranks' VmHWM (sampled every 0.1 s)"
    r.update(code=style, cores=ranks, process_wall_s=total, process_cpu_s=cpu, log=str(log),
             peak_rss_bytes=peak, peak_rss_how=how, peak_rss_largest_process_bytes=largest,
             lammps_warnings=found[0]["warnings"])
    if facts:
        r["deck_facts"] = facts
    return r


def _finish(r: dict) -> dict:
    n, steps = r["particles"], r["steps"]
    r["particle_steps_per_s"] = n * steps / r["loop_s"]
    r["particle_steps_per_s_per_core"] = r["particle_steps_per_s"] / r["cores"]
    r["cpu_share"] = r["process_cpu_s"] / r["process_wall_s"]   # whole process, start-up included
    r["peak_rss_bytes_per_particle"] = r["peak_rss_bytes"] / n
    r["load_average"] = os.getloadavg()
    return r


def _print(r: dict) -> None:
    print(f"{r['code']:6s} cores={r['cores']} rep={r.get('rep', '-')}: {r['loop_s']:.2f} s loop, "
          f"{r['particle_steps_per_s']:.3e} particle-steps/s, L_f/L0 {r['L_ratio']:.4f}, "
          f"peak RSS {r['peak_rss_bytes'] / 2**20:.0f} MiB, CPU share {r['cpu_share']:.2f}, "
          f"load {r['load_average'][0]:.2f}", flush=True)


# ------------------------------------------------------------------------------------- main
def reference(cfg, across: list[int], cores: int, code: str = "ours", run_dir: Path | None = None) -> dict:
    """L_f/L0 of ``code`` ("ours" or a MACHDYN style) at ``across`` particles across the diameter
    on ``cores`` threads/ranks, and its grid-convergence record (Richardson value where monotonic)."""
    from tbc_analysis.post import grid_convergence
    from tbcrun.config import replace

    from lammps_inputs.smd import derived

    runs = []
    for n in sorted(across, reverse=True):   # finest first
        c = replace(cfg, particles_across=n)
        r = (measure_ours(c, cores) if code == "ours"
             else measure_lammps(c, code, cores, run_dir / f"{code}-reference-{n}", "reference"))
        r["dx_m"] = derived(c)["dx_m"]
        runs.append(r)
        print(f"reference {code}: {n} across, {r['particles']} particles, L_f/L0 {r['L_ratio']:.5f} "
              f"({r['loop_s']:.1f} s)", flush=True)
    out = {"code": code, "across": sorted(across, reverse=True), "cores": cores,
           "runs": [{k: r[k] for k in ("particles", "steps", "dx_m", "L_ratio", "foot_radius_ratio", "loop_s")}
                    for r in runs]}
    if len(runs) == 3:
        gc = grid_convergence([r["dx_m"] for r in runs], [r["L_ratio"] for r in runs])
        out["grid_convergence"] = gc.as_dict()
        if gc.kind == "monotonic":
            out["L_ratio"], out["how"] = gc.f_extrapolated, f"Richardson value, observed order {gc.p:.2f}"
        else:
            out["L_ratio"], out["how"] = runs[0]["L_ratio"], f"finest grid ({gc.kind}: no extrapolation)"
        out["uncertainty"] = gc.uncertainty
    else:
        out["L_ratio"], out["how"] = runs[0]["L_ratio"], "finest grid (fewer than three grids)"
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles-across", type=int, default=15, help="particles across the diameter D/dx")
    ap.add_argument("--reps", type=int, default=3, help="repetitions per code and core count (median reported)")
    ap.add_argument("--cores", type=int, nargs="+", default=[1, 2], help="our threads / LAMMPS's MPI ranks")
    ap.add_argument("--styles", nargs="+", choices=["ulsph", "tlsph"], default=["ulsph", "tlsph"],
                    help="MACHDYN pair styles to run")
    ap.add_argument("--reference-across", type=int, nargs="+", default=None,
                    help="grids of our reference run (default n, 4n/3, 16n/9)")
    ap.add_argument("--no-reference", action="store_true", help="skip the reference grids")
    ap.add_argument("--reference-codes", nargs="+", choices=["ours", "ulsph", "tlsph"], default=["ours"],
                    help="codes run at the reference grids (the accuracy reference is ours'; a LAMMPS "
                    "style's own limit is reported beside, on 1 rank)")
    ap.add_argument("--memory-across", type=int, default=None, help="small size of the marginal-memory runs (default n/2)")
    ap.add_argument("--quick", action="store_true", help="8 across, 1 repetition, reference grids 8 11 14")
    ap.add_argument("--results-dir", default=str(RESULTS), help="folder of the results file")
    ap.add_argument("--label", default="", help="free text stored in the results")
    ap.add_argument("--child-ours", nargs=3, metavar=("CONFIG_JSON", "STEPS", "THREADS"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child_ours:
        child_ours(a.child_ours[0], a.child_ours[1], int(a.child_ours[2]))
        return
    if a.quick:
        a.particles_across, a.reps = 8, 1
        a.reference_across = a.reference_across or [8, 11, 14]

    from lammps_inputs.runner import describe
    from lammps_inputs.smd import TaylorBarConfig, derived, lammps_q1
    from tbcrun.config import replace, to_dict

    cfg = TaylorBarConfig(particles_across=a.particles_across)
    d = derived(cfg)
    n = a.particles_across
    ref_across = a.reference_across or [n, round(4 * n / 3), round(16 * n / 9)]
    mem_across = a.memory_across or max(4, n // 2)
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    run_dir = RUN_ROOT / stamp
    res = {"case": (f"3D Taylor bar D {cfg.diameter_m * 1e3:g} mm x L0 {d['L0_m'] * 1e3:g} mm, rho0 "
                    f"{cfg.density_kg_per_m3:g}, E {cfg.young_Pa / 1e9:g} GPa, nu {cfg.poisson:g}, linear EOS, J2 Y0 "
                    f"{cfg.yield_Pa / 1e6:g} MPa H {cfg.hardening_Pa:g}, v0 {cfg.speed_m_per_s:g} m/s on a rigid "
                    f"frictionless wall; {n} across (dx {d['dx_m'] * 1e3:.4g} mm), h/dx {cfg.h_over_dx}, fixed dt "
                    f"{d['dt_s']:.4e} s, {d['steps']} steps to {d['t_end_s'] * 1e6:.2f} us"),
           "label": a.label, "utc": _dt.datetime.now(_dt.timezone.utc).isoformat(),
           **machine_state_before(), "niceness": os.nice(0),
           "lammps": describe(), "run_dir": str(run_dir),
           "env": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OMP_WAIT_POLICY", "SPH_CLUSTER_PASS")},
           "lammps_note": "MACHDYN pair styles have no OpenMP variants: LAMMPS cores are MPI ranks",
           "config": to_dict(cfg), "derived": d, "lammps_q1": {s: lammps_q1(cfg, s) for s in a.styles},
           "runs": []}
    print(res["case"], flush=True)
    plan = [("ours", c) for c in a.cores] + [(s, c) for s in a.styles for c in a.cores]
    for rep in range(a.reps):
        for code, c in (plan if rep % 2 == 0 else plan[::-1]):
            r = (measure_ours(cfg, c) if code == "ours"
                 else measure_lammps(cfg, code, c, run_dir / code, f"rep{rep}-cores{c}"))
            r["rep"] = rep
            res["runs"].append(_finish(r))
            _print(r)
    # marginal memory: the same code at a small size, 1 core, 20 steps
    small = replace(cfg, particles_across=mem_across)
    mem_runs = []
    for code in ["ours"] + a.styles:
        r = (measure_ours(small, 1, steps="20") if code == "ours"
             else measure_lammps(small, code, 1, run_dir / f"{code}-memory", "memory", steps=20))
        r["rep"] = "memory"
        mem_runs.append(_finish(r))
        _print(r)
    res["memory_runs"] = mem_runs
    if not a.no_reference:
        for code in a.reference_codes:
            rec = reference(cfg, ref_across, max(a.cores) if code == "ours" else 1, code, run_dir)
            res.setdefault("reference_by_code", {})[code] = rec
        if "ours" in a.reference_codes:
            res["reference"] = res["reference_by_code"]["ours"]
    res["load_average_after"] = os.getloadavg()
    ref = res.get("reference", {}).get("L_ratio")
    summary = {}
    for code, c in plan:
        rr = [r for r in res["runs"] if r["code"] == code and r["cores"] == c]
        mr = next(m for m in mem_runs if m["code"] == code)
        L = statistics.median(r["L_ratio"] for r in rr)
        peak1 = statistics.median(r["peak_rss_bytes"] for r in res["runs"] if r["code"] == code and r["cores"] == min(a.cores))
        sm = {"cores": c, "reps": len(rr), "particles": rr[0]["particles"], "steps": rr[0]["steps"],
              "median_loop_s": statistics.median(r["loop_s"] for r in rr),
              "median_particle_steps_per_s": statistics.median(r["particle_steps_per_s"] for r in rr),
              "median_particle_steps_per_s_per_core": statistics.median(r["particle_steps_per_s_per_core"] for r in rr),
              "all_particle_steps_per_s": [r["particle_steps_per_s"] for r in rr],
              "median_cpu_share": statistics.median(r["cpu_share"] for r in rr),
              "L_ratio": L, "L_ratio_spread": max(r["L_ratio"] for r in rr) - min(r["L_ratio"] for r in rr),
              "foot_radius_ratio": statistics.median(r["foot_radius_ratio"] for r in rr),
              "error_vs_wilkins_guinan": L / d["wilkins_guinan_L_ratio"] - 1.0,
              "median_peak_rss_bytes_per_particle": statistics.median(r["peak_rss_bytes_per_particle"] for r in rr),
              "marginal_bytes_per_particle": (peak1 - mr["peak_rss_bytes"]) / (rr[0]["particles"] - mr["particles"])}
        if ref is not None:
            sm["error_vs_reference"] = L / ref - 1.0
        own = res.get("reference_by_code", {}).get(code)
        if own is not None:
            sm["error_vs_own_limit"] = L / own["L_ratio"] - 1.0
        if code != "ours":
            sm["lammps_memory_per_rank_MiB"] = rr[0]["memory_per_rank_MiB"]
        summary[f"{code}_{c}"] = sm
    comparison = {}
    for s in a.styles:
        for c in a.cores:
            o, l = summary[f"ours_{c}"], summary[f"{s}_{c}"]
            cmp = {"speed_ratio_ours_over_lammps": o["median_particle_steps_per_s"] / l["median_particle_steps_per_s"]}
            if ref is not None:
                cmp["abs_error_ours"], cmp["abs_error_lammps"] = abs(o["error_vs_reference"]), abs(l["error_vs_reference"])
                cmp["goal_met"] = (cmp["speed_ratio_ours_over_lammps"] >= 2.0
                                   and cmp["abs_error_ours"] <= cmp["abs_error_lammps"])
            comparison[f"{s}_{c}_cores"] = cmp
    res["summary"], res["comparison"] = summary, comparison
    res["goal"] = "ours >= 2x particle-steps/s per core at equal or better |L_f/L0 - reference|"
    out = write_result("sph_vs_lammps_smd", res, results_dir=Path(a.results_dir))
    for k, sm in summary.items():
        err = f", error vs reference {sm['error_vs_reference']:+.2%}" if "error_vs_reference" in sm else ""
        print(f"median {k}: {sm['median_loop_s']:.2f} s, {sm['median_particle_steps_per_s']:.3e} particle-steps/s "
              f"({sm['median_particle_steps_per_s_per_core']:.3e} per core), L_f/L0 {sm['L_ratio']:.4f}{err}, "
              f"{sm['median_peak_rss_bytes_per_particle']:.0f} B/particle peak, "
              f"{sm['marginal_bytes_per_particle']:.0f} B/particle marginal, CPU share {sm['median_cpu_share']:.2f}")
    if ref is not None:
        print(f"reference L_f/L0 {ref:.5f} ({res['reference']['how']}); Wilkins-Guinan {d['wilkins_guinan_L_ratio']:.5f}")
    for k, cmp in comparison.items():
        print(k, json.dumps(cmp))
    print("load average before", res["load_average_before"], "after", res["load_average_after"])
    print("wrote", out)


if __name__ == "__main__":
    main()
