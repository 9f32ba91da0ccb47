"""Command line: ``python -m tbcrun {list,describe,run,archive} ...``.

``run STUDY`` resolves the study configuration (defaults, ``--quick``
overrides, ``--config FILE`` (TOML/JSON), ``--set KEY=VALUE``), executes its
design matrix and writes ``reports/<study>/index.html``.  Unknown studies,
options, keys, wrong types and out-of-range values are refused with a message
that names them, and the exit status is 2.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path

from .config import ConfigError, describe, load_config
from .study import EXECUTORS, Study, run_study
from .runs import MISSING, RUNNING


def registry() -> dict[str, str]:
    """Study name -> module, from ``studies/__init__.py``."""
    mod = importlib.import_module("studies")
    return dict(mod.REGISTRY)


def load_study(name: str) -> Study:
    reg = registry()
    if name not in reg:
        raise ConfigError(f"study {name!r}: unknown; available studies are {', '.join(sorted(reg))}")
    study = importlib.import_module(reg[name]).STUDY
    if not isinstance(study, Study):
        raise TypeError(f"{reg[name]}.STUDY is not a tbcrun.Study")
    return study


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m tbcrun", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the studies")
    d = sub.add_parser("describe", help="list a study's configuration keys")
    d.add_argument("study")
    r = sub.add_parser("run", help="run a study and write its report")
    r.add_argument("study")
    r.add_argument("--quick", action="store_true", help="the quick fidelity (tests, demo)")
    r.add_argument("--config", type=Path, help="TOML or JSON file with configuration keys")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one configuration key (value as a TOML literal)")
    r.add_argument("--executor", choices=EXECUTORS, default="processes")
    r.add_argument("--workers", type=_positive_int, default=os.cpu_count() or 1)
    r.add_argument("--scheduler", help="Dask scheduler address (with --executor dask)")
    r.add_argument("--force", action="store_true",
                   help="rerun finished runs (earlier results are kept under attempts/)")
    r.add_argument("--report-only", action="store_true",
                   help="run nothing: write the report from the runs that have finished (a "
                        "partial report of a long study; unfinished runs are listed)")
    r.add_argument("--rerun", action="append", default=[], metavar="GLOB",
                   help="rerun the finished runs whose name (or id) matches GLOB (e.g. 'impact-*'), "
                        "keeping earlier results under attempts/; repeatable")
    r.add_argument("--results", type=Path, default=Path("results"))
    r.add_argument("--reports", type=Path, default=Path("reports"))
    a = sub.add_parser("archive", help="keep finished runs of a study in its archive file (in "
                       "the repository), so that a fresh checkout restores them")
    a.add_argument("study")
    a.add_argument("runs", nargs="+", metavar="RUN_ID", help="run folder names "
                   "(results/<study>/<run id>)")
    a.add_argument("--results", type=Path, default=Path("results"))
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "list":
            for name in sorted(registry()):
                st = load_study(name)
                print(f"{name:12s} {st.title}")
            return 0
        study = load_study(args.study)
        if args.command == "describe":
            print(f"{study.name}: {study.title}\n")
            for key, default, unit, allowed, doc in describe(study.config_cls):
                print(f"  {key:28s} {default:>14s} {unit:8s} {allowed:22s} {doc}")
            if study.quick:
                print(f"\n  --quick sets: {dict(study.quick)}")
            return 0
        if args.command == "archive":
            from .runs import RunArchive

            if study.archive is None:
                raise ConfigError(f"study {study.name!r} keeps no archive of runs (Study.archive)")
            for run_id in args.runs:
                try:
                    RunArchive(study.archive).add(args.results / study.name / run_id)
                except (FileNotFoundError, ValueError) as exc:
                    raise ConfigError(str(exc)) from None
                print(f"[{study.name}] archived {run_id} in {study.archive}", file=sys.stderr)
            return 0
        if args.scheduler and args.executor != "dask":
            raise ConfigError("--scheduler needs --executor dask")
        cfg = load_config(study.config_cls, args.config, args.overrides,
                          base=study.config(quick=args.quick))
        slug = study.name + ("-quick" if args.quick else "")
        outcomes = run_study(study, cfg, results_root=args.results, reports_root=args.reports,
                             executor=args.executor, workers=args.workers,
                             scheduler=args.scheduler, force=args.force, rerun=args.rerun,
                             report_slug=slug, report_only=args.report_only)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.report_only:   # unfinished runs are expected there; only failures count
        for o in outcomes:
            if o.status in (MISSING, RUNNING):
                print(f"[{study.name}] not finished: {o.spec.name} ({o.status})", file=sys.stderr)
        outcomes = [o for o in outcomes if o.status not in (MISSING, RUNNING)]
    failed = [o for o in outcomes if not o.ok]
    print(f"[{study.name}] report: {args.reports / slug / 'index.html'}", file=sys.stderr)
    if failed:
        for o in failed:
            print(f"[{study.name}] FAILED {o.spec.run_id}: {o.error}", file=sys.stderr)
        return 1
    return 0
