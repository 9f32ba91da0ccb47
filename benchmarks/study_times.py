"""Benchmark: wall time of study matrices against the issues' goals, on this machine.

Runs each named study at its quick fidelity (``--full`` for the full matrix) into a
fresh temporary results folder, so nothing is reused, with the study's usual
process pool, and writes the wall times beside the goals to
``benchmarks/results/study_times-<UTC time>.json``.

    .venv/bin/python benchmarks/study_times.py [STUDY ...] [--full] [--workers 2] [--keep]

``--keep`` runs into the project's ``results/`` and ``reports/`` instead, so the timed matrix
also gives the study's report; it refuses a study that already has a finished run there
(a reused run would not be timed).

Goals (issue tracker): DEM cutting quick matrix (ch6) within 10 min, full within 3 h;
each SPH study (ch3, ch4, ch5) quick within 5 min, full within 3 h.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine_state, write_result  # noqa: E402

GOALS_S = {  # (quick, full)
    "ch6": (600.0, 3 * 3600.0),
    "ch3": (300.0, 3 * 3600.0),
    "ch4": (300.0, 3 * 3600.0),
    "ch5": (300.0, 3 * 3600.0),
}
DEFAULT = ("crosscheck", "ch6", "ch7", "ch3", "ch4", "ch5")


def main() -> None:
    from studies import REGISTRY
    from tbcrun import run_study
    from tbcrun.runs import DONE, RunFolder

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="*", default=list(DEFAULT),
                    help=f"studies to time (default: {' '.join(DEFAULT)})")
    ap.add_argument("--full", action="store_true", help="the full matrix instead of the quick one")
    ap.add_argument("--workers", type=int, default=max(1, os.cpu_count() or 1))
    ap.add_argument("--keep", action="store_true",
                    help="run into the project's results/ and reports/ (refused where a run is already finished)")
    a = ap.parse_args()
    unknown = [s for s in a.studies if s not in REGISTRY]
    if unknown:
        ap.error(f"unknown studies {unknown}; known: {', '.join(sorted(REGISTRY))}")
    before = machine_state()
    rows = []
    for name in a.studies:
        study = importlib.import_module(REGISTRY[name]).STUDY
        cfg = study.config(quick=not a.full)
        with contextlib.ExitStack() as stack:
            if a.keep:   # the project's folders, progress shown
                root, stream = Path(__file__).resolve().parents[1], None
                done = [s.name for s in study.design(cfg)
                        if RunFolder(root / "results", name, s).state() == DONE]
                if done:
                    sys.exit(f"study_times --keep: {name} already has finished runs in results/ "
                             f"({', '.join(done)}); they would be reused, not timed")
            else:
                root = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix=f"bench-{name}-")))
                stream = io.StringIO()
            t0 = time.perf_counter()
            out = run_study(study, cfg, results_root=root / "results", reports_root=root / "reports",
                            workers=a.workers, stream=stream, report_slug=name + ("" if a.full else "-quick"))
            wall = time.perf_counter() - t0
        goal = GOALS_S.get(name, (None, None))[1 if a.full else 0]
        row = {"study": name, "fidelity": "full" if a.full else "quick", "runs": len(out),
               "failed": sum(not o.ok for o in out), "wall_s": wall,
               "run_wall_s": {o.spec.name: o.wall_time_s for o in out},
               "goal_s": goal, "meets_goal": None if goal is None else wall <= goal,
               "load_average_after": list(os.getloadavg())}
        rows.append(row)
        verdict = "" if goal is None else (" (goal %.0f s: %s)" % (goal, "met" if wall <= goal
                                                                    else "NOT met"))
        print(f"{name} {row['fidelity']}: {len(out)} runs, {row['failed']} failed, "
              f"{wall:.0f} s{verdict}", flush=True)
    path = write_result("study_times", {"machine_before": before, "workers": a.workers,
                                        "studies": rows})
    print(f"written {path}")


if __name__ == "__main__":
    main()
