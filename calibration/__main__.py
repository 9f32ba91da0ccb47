"""Command line of the calibration harness.

    python -m calibration run [--quick] [--workers N] [--executor processes|inline]
                              [--results DIR] [--reports DIR] [--params-dir DIR]
                              [KEY=VALUE ...]
    python -m calibration show NAME          # print a parameter file (strictly loaded)
    python -m calibration check FILE         # validate a parameter file
    python -m calibration compare-laws       # re-measure the law comparison table
    python -m calibration size [--quick] [--estimate [FRACTION]] [--workers N] [KEY=VALUE ...]
                                             # size study (make calibrate-size), resumable

``make calibrate`` runs ``python -m calibration run``; the tests and the demo use
``--quick``.  ``KEY=VALUE`` overrides any :class:`CalibrationConfig` field
(TOML literals, dotted keys for the starting material, e.g.
``start.bonding_range=1.6 seeds=[1,2,3,4]``).
"""
from __future__ import annotations

import argparse
import json
import sys

from tbcrun.config import ConfigError, describe, from_mapping, parse_overrides, to_dict


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m calibration",
                                description="DEM bond calibration to the SPEC §1 targets")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run or resume the calibration")
    r.add_argument("--quick", action="store_true", help="small specimens, two iterations")
    r.add_argument("--workers", type=int, default=None, help="parallel worker processes (>= 1)")
    r.add_argument("--executor", default="processes", choices=("processes", "inline"),
                   help="processes (default) or inline (debugging)")
    r.add_argument("--results", default="results", help="root of the run folders (cache)")
    r.add_argument("--reports", default="reports", help="root of the report pages")
    r.add_argument("--params-dir", default=None,
                   help="where to write <name>.json (default calibration/params/)")
    r.add_argument("overrides", nargs="*", metavar="KEY=VALUE",
                   help="CalibrationConfig overrides")
    s = sub.add_parser("show", help="print a parameter file after strict validation")
    s.add_argument("name")
    c = sub.add_parser("check", help="validate a parameter file")
    c.add_argument("path")
    sub.add_parser("options", help="list the KEY=VALUE options with defaults and units")
    z = sub.add_parser("size", help="size study: bend at 3 heights (Bažant fit, K_inf, G_f), "
                       "E, nu, UCS, T at 3 widths; resumes from cached runs")
    z.add_argument("--quick", action="store_true", help="small sizes, few steps (tests, demo)")
    z.add_argument("--estimate", nargs="?", const=1 / 64, type=float, default=None,
                   metavar="FRACTION", help="run one shortened run per test and size (steps x "
                   "FRACTION, default 1/64) and print the extrapolated cost of the full design "
                   "(an upper bound: a short run's fixed costs are extrapolated with its steps)")
    z.add_argument("--workers", type=int, default=None, help="parallel worker processes (>= 1)")
    z.add_argument("--executor", default="processes", choices=("processes", "inline"))
    z.add_argument("--results", default="results", help="root of the run folders (cache)")
    z.add_argument("--reports", default="reports", help="root of the report pages")
    z.add_argument("overrides", nargs="*", metavar="KEY=VALUE", help="SizeStudyConfig overrides")
    lc = sub.add_parser("compare-laws", help="re-measure the law comparison (UCS/T per law)")
    lc.add_argument("--workers", type=int, default=None)
    lc.add_argument("--results", default="results")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "options":
            from .harness import CalibrationConfig

            for row in describe(CalibrationConfig):
                print("  ".join(row))
            return 0
        if args.command == "compare-laws":
            from .compare_laws import run as compare

            print(compare(args.results, workers=args.workers))
            return 0
        if args.command in ("show", "check"):
            from .params import load_params

            prm = load_params(args.name if args.command == "show" else args.path)
            if args.command == "show":
                print(json.dumps(to_dict(prm), indent=2))
            else:
                print(f"{args.path}: valid parameter file '{prm.name}'")
            return 0
        if args.command == "size":
            return _size(args)
        from .harness import QUICK, CalibrationConfig, calibrate

        if args.workers is not None and args.workers < 1:
            raise ConfigError(f"--workers = {args.workers}: must be >= 1")
        data = to_dict(CalibrationConfig())
        if args.quick:
            data.update(QUICK)
        over = parse_overrides(args.overrides)
        if "start" in over and isinstance(over["start"], dict):
            data["start"] = {**data["start"], **over.pop("start")}
        data.update(over)
        cfg = from_mapping(CalibrationConfig, data)
        summary = calibrate(cfg, results_root=args.results, reports_root=args.reports,
                            params_dir=args.params_dir, executor=args.executor,
                            workers=args.workers)
        print(json.dumps({"params_file": summary["params_file"], "report": summary["report"],
                          "wall_time_s": round(summary["wall_time_s"], 1)}, indent=2))
        return 0
    except ConfigError as exc:
        print(f"python -m calibration: error: {exc}", file=sys.stderr)
        return 2


def _size(args) -> int:
    from .size_study import estimate_cost, run_size_study, size_config

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers = {args.workers}: must be >= 1")
    if args.estimate is not None and not 0 < args.estimate <= 1:
        raise ConfigError(f"--estimate {args.estimate}: the fraction of the steps must be in "
                          "(0, 1]")
    cfg = size_config(args.quick, **parse_overrides(args.overrides))
    if args.estimate is not None:
        est = estimate_cost(cfg, args.estimate, results_root=args.results,
                            executor=args.executor, workers=args.workers or 1)
        for r in est["rows"]:
            probe = (f"probe {r['steps']:7d} steps {r['probe_wall_s']:8.1f} s" if r["steps"]
                     else f"probe {r['status']} ({r['error'][:40]}), priced from "
                     f"{r['priced_from']}")
            print(f"{r['test']:12s} {r['size_m'] * 1e6:5.0f} um  {r['particles']:6d} particles  "
                  f"{probe}  -> full run {r['run_estimate_s'] / 60:7.1f} min, "
                  f"x{est['seeds']} seeds {r['design_estimate_s'] / 3600:6.2f} h")
        print(f"full design: {est['total_core_s'] / 3600:.1f} core-hours "
              f"({est['total_core_s'] / 7200:.1f} h on 2 workers if perfectly balanced)")
        return 0
    summary = run_size_study(cfg, results_root=args.results, reports_root=args.reports,
                             executor=args.executor, workers=args.workers)
    print(json.dumps({"report": summary["report"], "verdict": summary["verdict"],
                      "wall_time_s": round(summary["wall_time_s"], 1)}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
