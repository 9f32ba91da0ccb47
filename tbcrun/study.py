"""Studies: a declared design matrix executed in parallel, then reported.

A study module (under ``studies/``) defines a module-level ``STUDY = Study(...)``:

* ``config_cls`` – the study configuration (a :class:`~tbcrun.config.Config`);
* ``design(cfg) -> list[RunSpec]`` – the design matrix;
* ``execute(run_cfg, ctx) -> dict`` – one run, in a worker process, writing its
  files to ``ctx.outdir`` and returning JSON-able metrics;
* ``report(cfg, outcomes, page)`` – turns the finished runs into a page;
* ``quick`` – overrides that make the quick fidelity (``--quick``), which the
  tests and ``make demo`` run.

:func:`run_study` skips runs whose identical configuration already finished,
archives interrupted or failed attempts, and runs the rest through one of three
executors, all behind the ``concurrent.futures.Executor`` interface:

``processes`` (default)
    a local process pool over the cores; each run gets a fresh interpreter
    (spawn, one task per child), so YADE's global scene never leaks between runs;
``dask``
    a Dask distributed cluster: ``--scheduler tcp://host:8786`` sends the runs to
    an existing cluster (workers must see this repository and the results
    folder, e.g. on a shared file system); without an address a
    ``LocalCluster`` over the local cores is started;
``inline``
    in this process, one after another (debugging, tests).
"""
from __future__ import annotations

import concurrent.futures as cf
import fnmatch
import json
import multiprocessing
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from .config import Config, ConfigError, from_mapping, merge, to_dict
from .report import ReportPage
from .runs import DONE, FAILED, MISSING, RUNNING, RunArchive, RunFolder, RunSpec, execute_run

EXECUTORS = ("processes", "dask", "inline")


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    config_cls: type[Config]
    design: Callable[[Config], list[RunSpec]]
    execute: Callable[..., dict[str, Any]]
    report: Callable[[Config, list["RunOutcome"], ReportPage], None]
    quick: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""
    # finished runs kept in the repository (tbcrun.runs.RunArchive), restored where missing
    archive: Path | None = None

    def config(self, quick: bool = False, data: Mapping[str, Any] | None = None) -> Config:
        """Default (or quick) configuration, updated by ``data``."""
        base = to_dict(self.config_cls())
        if quick:
            base = merge(base, self.quick)
        if data:
            base = merge(base, data)
        return from_mapping(self.config_cls, base)


@dataclass
class RunOutcome:
    spec: RunSpec
    folder: RunFolder
    status: str
    reused: bool
    wall_time_s: float | None
    metrics: dict[str, Any]
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.status == DONE


def _fmt_s(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class Progress:
    """One line per finished run with counts, elapsed time and an ETA.

    The ETA weighs the runs by ``RunSpec.cost`` once :meth:`plan` has named the pending
    runs: worker-seconds per unit of cost, from the runs finished so far, times the cost
    still to run, over the pool's workers.  A count-based ETA (elapsed / runs done × runs
    left) misleads badly here, because the expensive runs start first.  Runs in flight
    count as not started, so the estimate errs long.
    """

    def __init__(self, study: str, total: int, stream=None):
        self.study, self.total = study, total
        self.done = self.failed = self.reused = 0
        self.t0 = time.perf_counter()
        self.stream = stream or sys.stderr
        self._walls: list[float] = []
        self._cost: dict[str, float] = {}   # pending run id -> cost
        self._workers = 1
        self._cost_done = 0.0               # cost of the computed runs with a wall time

    def plan(self, costs: Mapping[str, float], workers: int) -> None:
        """The pending runs (run id -> ``RunSpec.cost``) and the pool's worker count."""
        self._cost, self._workers = dict(costs), max(1, int(workers))

    def eta_s(self) -> float | None:
        """Seconds left, by run cost; None before a computed run has finished."""
        if self._cost and self._cost_done > 0:
            cost_left = sum(self._cost.values())
            workers = min(self._workers, len(self._cost)) or 1
            return sum(self._walls) / self._cost_done * cost_left / workers
        computed = self.done - self.reused
        if not self._cost and computed and self.total > self.done:
            return (time.perf_counter() - self.t0) / computed * (self.total - self.done)
        return None

    def update(self, run_id: str, status: str, wall: float | None, reused: bool = False) -> None:
        self.done += 1
        self.failed += status != DONE
        self.reused += reused
        cost = self._cost.pop(run_id, None)
        if wall is not None and not reused:
            self._walls.append(wall)
            if cost is not None:
                self._cost_done += cost
        elapsed = time.perf_counter() - self.t0
        eta_s = self.eta_s() if self.total > self.done else None
        eta = f", ETA ~{_fmt_s(eta_s)}" if eta_s is not None else ""
        what = "reused" if reused else (status if wall is None else f"{status} in {_fmt_s(wall)}")
        print(
            f"[{self.study}] {self.done}/{self.total} {run_id}: {what} "
            f"(failed {self.failed}, reused {self.reused}; elapsed {_fmt_s(elapsed)}{eta})",
            file=self.stream, flush=True,
        )


def _threads_per_worker(workers: int) -> Callable[[], None]:
    """Share the cores among local workers: OMP_NUM_THREADS = cores // workers.

    YADE and sph_ext size their OpenMP pools from it; two runs of two threads each on
    two cores are several times slower than two runs of one thread (measured with
    YADE 2023.02a).  A value the user set is kept.
    """
    if "OMP_NUM_THREADS" in os.environ:
        return lambda: None
    os.environ["OMP_NUM_THREADS"] = str(max(1, (os.cpu_count() or 1) // max(1, workers)))
    return lambda: os.environ.pop("OMP_NUM_THREADS", None)


def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: end this worker when the runner that started it dies.

    A runner stopped by a signal (Ctrl-C on ``make``, ``kill``) runs no clean-up, and
    its spawned workers would go on computing and holding their run folders' locks.
    Linux: ``prctl(PR_SET_PDEATHSIG, SIGTERM)``; elsewhere nothing is set.
    """
    import signal

    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:  # the runner died before prctl took effect
        os._exit(1)


def make_executor(kind: str, workers: int, scheduler: str | None = None):
    """An Executor and a closer for ``kind`` in :data:`EXECUTORS`."""
    if kind == "inline":
        return None, lambda: None
    restore = _threads_per_worker(workers) if not scheduler else (lambda: None)
    if kind == "processes":
        ex = cf.ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
            max_tasks_per_child=1, initializer=_die_with_parent, initargs=(os.getpid(),),
        )

        def close_pool() -> None:
            ex.shutdown(wait=True)
            restore()

        return ex, close_pool
    if kind == "dask":
        from distributed import Client, LocalCluster

        cluster = None
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        ex = client.get_executor(pure=False)

        def close() -> None:
            client.close()
            if cluster is not None:
                cluster.close()
            restore()

        return ex, close
    raise ConfigError(f"executor {kind!r}: must be one of {', '.join(EXECUTORS)}")


@dataclass
class Batch:
    """What :func:`run_specs` did, per run id: wall time (s), error text, reuse."""
    walls: dict[str, float | None] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)
    reused: set[str] = field(default_factory=set)
    computed: int = 0


def run_specs(
    study_name: str,
    execute: Callable[..., dict[str, Any]],
    specs: list[RunSpec],
    results_root: str | Path,
    *,
    executor: str = "processes",
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    rerun: Sequence[str] = (),
    progress: Progress | None = None,
) -> Batch:
    """Run every distinct spec whose run folder has not finished; reuse the rest.

    An interrupted or failed earlier attempt is archived (``attempts/NNN-status/``)
    before the new one starts; ``force`` archives finished runs too, ``rerun`` (shell-style
    patterns of run names or ids, ``impact-*``) only those it matches.  A worker that
    dies is recorded as a failed run, never raised, so one bad run does not lose the
    others of the batch.  Pending runs start in order of decreasing ``RunSpec.cost``.
    The one implementation of reuse / archive / execute that :func:`run_study` and the
    calibration harness share.
    """
    results_root = Path(results_root)
    workers = workers or max(1, os.cpu_count() or 1)
    unique = list({s.run_id: s for s in specs}.values())

    def matches(spec: RunSpec, pattern: str) -> bool:
        return fnmatch.fnmatchcase(spec.name, pattern) or fnmatch.fnmatchcase(spec.run_id, pattern)

    for pattern in rerun:
        if not any(matches(s, pattern) for s in unique):
            raise ConfigError(f"{study_name}: --rerun {pattern!r} matches no run of the design "
                              f"({', '.join(s.name for s in unique)})")
    progress = progress or Progress(study_name, len(unique))
    batch = Batch()
    pending = []
    for spec in unique:
        folder = RunFolder(results_root, study_name, spec)
        state = folder.state()
        forced = force or any(matches(spec, p) for p in rerun)
        if state == DONE and not forced:
            batch.reused.add(spec.run_id)
            batch.walls[spec.run_id] = (folder.meta or {}).get("wall_time_s")
            progress.update(spec.run_id, DONE, None, reused=True)
            continue
        if state != "missing":
            moved = folder.archive()
            if moved is not None:
                print(f"[{study_name}] {spec.run_id}: earlier {state} attempt kept in {moved}",
                      file=progress.stream, flush=True)
        pending.append(spec)

    def record(spec: RunSpec, res: dict[str, Any]) -> None:
        batch.computed += 1
        batch.walls[spec.run_id] = res["wall_time_s"]
        if res["status"] != DONE:
            batch.errors[spec.run_id] = res.get("error", "")
        progress.update(spec.run_id, res["status"], res["wall_time_s"])

    if not pending:
        return batch
    pending.sort(key=lambda s: -s.cost)  # longest first (stable: design order among equals)
    n_workers = 1 if executor == "inline" else min(workers, len(pending))
    progress.plan({s.run_id: s.cost for s in pending}, n_workers)
    ex, close = make_executor(executor, n_workers, scheduler)
    try:
        if ex is None:
            for spec in pending:
                record(spec, execute_run(results_root, study_name, spec, execute))
        else:
            futs = {ex.submit(execute_run, str(results_root.resolve()), study_name, spec, execute):
                    spec for spec in pending}
            for fut in cf.as_completed(futs):
                try:
                    res = fut.result()
                except Exception as exc:  # the worker died (killed, out of memory, ...)
                    res = {"status": FAILED, "wall_time_s": None,
                           "error": f"worker process failed: {type(exc).__name__}: {exc}"}
                record(futs[fut], res)
    finally:
        close()
    return batch


def run_study(
    study: Study,
    cfg: Config,
    *,
    results_root: str | Path = "results",
    reports_root: str | Path = "reports",
    executor: str = "processes",
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    rerun: Sequence[str] = (),
    report_slug: str | None = None,
    stream=None,
    report_only: bool = False,
) -> list[RunOutcome]:
    """Execute the design matrix of ``study`` for ``cfg`` and write its report page.

    ``report_only``: run nothing, touch no existing run folder, and write the page from the
    runs that have finished (a partial report of a long study, while its runs go on or after a
    stop); the unfinished ones are listed as such on the page, not as failures.

    Runs of the study's ``archive`` whose folders are missing are restored first (both modes),
    and are then reused like any finished run.
    """
    results_root, reports_root = Path(results_root), Path(reports_root)
    specs = study.design(cfg)
    ids = [s.run_id for s in specs]
    if len(set(ids)) != len(ids):
        raise ValueError(f"study {study.name}: design matrix has duplicate runs {ids}")
    if study.archive is not None:
        arch = RunArchive(study.archive)
        restored = [s.name for s in specs
                    if arch.restore(RunFolder(results_root, study.name, s))]
        if restored:
            print(f"[{study.name}] restored {len(restored)} finished run(s) from "
                  f"{study.archive}: {', '.join(restored)}", file=stream or sys.stderr,
                  flush=True)
    if report_only:
        if force or rerun:
            raise ConfigError(f"{study.name}: --report-only runs nothing; it cannot be combined "
                              "with --force or --rerun")
        batch = Batch()
    else:
        batch = run_specs(study.name, study.execute, specs, results_root, executor=executor,
                          workers=workers, scheduler=scheduler, force=force,
                          rerun=rerun, progress=Progress(study.name, len(specs), stream))
    outcomes = []
    for spec in specs:
        folder = RunFolder(results_root, study.name, spec)
        state = folder.state()
        err = batch.errors.get(spec.run_id) or (
            (folder.meta or {}).get("error") if state != DONE else None)
        reused = spec.run_id in batch.reused or (report_only and state == DONE)
        outcomes.append(RunOutcome(spec, folder, state, reused,
                                   batch.walls.get(spec.run_id),
                                   folder.metrics() if state == DONE else {}, err))
    write_report(study, cfg, outcomes, reports_root, report_slug or study.name,
                 partial=report_only)
    return outcomes


def write_report(study: Study, cfg: Config, outcomes: list[RunOutcome],
                 reports_root: Path, slug: str, partial: bool = False) -> ReportPage:
    """The study's page from ``outcomes``; with ``partial`` (``--report-only``) the runs not
    started or still running are noted as unfinished, and only failed runs count as failures."""
    page = ReportPage(reports_root, slug, study.title)
    if study.description:
        page.text(study.description)
    unfinished = [o for o in outcomes if partial and o.status in (MISSING, RUNNING)]
    if unfinished:
        page.note(f"Partial report (--report-only): {len(unfinished)} of {len(outcomes)} runs "
                  "not finished (" + ", ".join(f"{o.spec.name} {o.status}" for o in unfinished)
                  + "); every number below is over the finished runs only.")
    skip = {o.spec.run_id for o in unfinished}
    failed = [o for o in outcomes if not o.ok and o.spec.run_id not in skip]
    for o in failed:
        page.fail(f"run {o.spec.run_id} {o.status}: {o.error or 'no error text'} "
                  f"(see {o.folder.path}/meta.json)")
    ok = [o for o in outcomes if o.ok]
    if ok:
        study.report(cfg, ok, page)
    page.heading("Runs")
    page.table(
        "Design matrix and run folders", ["run", "status", "reused", "wall time (s)", "folder"],
        [[o.spec.name, o.status, "yes" if o.reused else "no",
          o.wall_time_s if o.wall_time_s is not None else "", str(o.folder.path)]
         for o in outcomes],
    )
    page.heading("Resolved study configuration")
    page.text("`" + json.dumps(to_dict(cfg), sort_keys=True) + "`")
    page.metrics.setdefault("runs", {o.spec.run_id: o.status for o in outcomes})
    page.metrics.setdefault("study_config", to_dict(cfg))
    page.write()
    return page
