"""Design experiment for the SPH pair pass (issue #6): a cluster-pair layout against the solver's
present half-list form, the same pair terms on the same 27,000-particle lattice.

Compiles ``benchmarks/cluster_pair_prototype.cpp`` (see its header: what is compared and how) for
AVX2 (x86-64-v3) and for the portable baseline (x86-64-v2), runs the two builds alternately
``--reps`` times on one core, and writes the medians and every repetition to a new
``benchmarks/results/cluster_pair-<UTC time>.json``. The prototype is not part of the library:
it answers whether rewriting the solver's pass this way is worth it.

    .venv/bin/python benchmarks/cluster_pair.py [--reps 3]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _results import cpu_model, write_result  # noqa: E402

SRC = os.path.join(HERE, "cluster_pair_prototype.cpp")
FLAGS = ["-std=c++17", "-O3", "-ffp-contract=off", "-fno-math-errno", "-fno-trapping-math", "-Wno-psabi"]
ARCHES = {"avx2": "-march=x86-64-v3", "baseline": "-march=x86-64-v2"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3, help="alternating runs per build (each a median of 7 passes)")
    ap.add_argument("--label", default="", help="free text stored in the results")
    args = ap.parse_args()
    runs = {k: [] for k in ARCHES}
    with tempfile.TemporaryDirectory() as tmp:
        exe = {}
        for k, march in ARCHES.items():
            exe[k] = os.path.join(tmp, f"cp_{k}")
            subprocess.run(["g++", *FLAGS, march, "-o", exe[k], SRC], check=True)
        for rep in range(args.reps):
            for k in ARCHES:
                out = subprocess.run([exe[k]], capture_output=True, text=True)
                if out.returncode != 0:
                    raise SystemExit(f"{k} build, rep {rep}: the two passes disagree or failed (rc {out.returncode}): "
                                     f"{out.stdout}{out.stderr}")
                r = json.loads(out.stdout.strip().splitlines()[-1])
                r["speedup"] = r["ref_pass_s"] / (r["cluster_gather_s"] + r["cluster_pass_s"])
                runs[k].append(r)
                print(f"{k:8s} rep {rep}: reference pass {r['ref_pass_s']:.4f} s, cluster gather + pass "
                      f"{r['cluster_gather_s'] + r['cluster_pass_s']:.4f} s, speed-up {r['speedup']:.2f}, "
                      f"lane efficiency {r['lane_efficiency']:.2f}")
    med = {k: dict(speedup=statistics.median(x["speedup"] for x in v),
                   ref_pass_s=statistics.median(x["ref_pass_s"] for x in v),
                   cluster_s=statistics.median(x["cluster_gather_s"] + x["cluster_pass_s"] for x in v))
           for k, v in runs.items()}
    path = write_result("cluster_pair", {"label": args.label, "cpu_model": cpu_model(), "cpu_count": os.cpu_count(),
                                         "load_average_after": list(os.getloadavg()), "median": med, "runs": runs})
    for k, m in med.items():
        print(f"median {k}: speed-up {m['speedup']:.2f} (reference {m['ref_pass_s']:.4f} s, cluster {m['cluster_s']:.4f} s)")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
