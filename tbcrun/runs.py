"""One folder per run: ``results/<study>/<run-id>/``.

A run is named by its study, a short human name and the hash of its resolved
configuration and seed, so

* an identical configuration maps to the same folder, and a finished result
  there is reused;
* a changed configuration gets a new folder;
* an unfinished or failed folder (an interrupted study) is never overwritten:
  its contents move to ``attempts/<n>-<status>/`` inside the folder before the
  run starts again, so a resumed study redoes only what did not finish.

Each folder holds ``config.json`` (the resolved configuration, its type and
seed), ``meta.json`` (status, seed, versions, git commit, host, start/end time,
wall time, error text) and ``metrics.json`` once done, beside whatever files
the run writes.
"""
from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import json
import math
import os
import shutil
import socket
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .config import Config, collect_inputs, to_dict, to_record
from .provenance import versions

DONE, RUNNING, FAILED, MISSING = "done", "running", "failed", "missing"


def canonical_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


@dataclass(frozen=True)
class RunSpec:
    """One entry of a design matrix: a name, a resolved configuration and a seed.

    ``cost`` is the run's expected cost relative to the others of its design (1 = typical). It
    only orders the work: pending runs start most expensive first, so that a long run does not
    start last and leave the other workers idle.  It is not part of the record or the hash.
    """

    name: str
    config: Config
    seed: int = 0
    cost: float = field(default=1.0, compare=False)

    def __post_init__(self) -> None:
        if not self.name or any(c in self.name for c in "/\\ \t\n"):
            raise ValueError(f"run name {self.name!r}: must be non-empty without slashes or spaces")
        if not isinstance(self.config, Config):
            raise TypeError(f"run {self.name}: config must be a tbcrun.config.Config")
        if not (isinstance(self.cost, (int, float)) and math.isfinite(self.cost) and self.cost > 0):
            raise ValueError(f"run {self.name}: cost {self.cost!r} must be a finite number > 0")

    def record(self) -> dict[str, Any]:
        """Name, configuration, seed and, where the configuration reads files, their data."""
        cls = type(self.config)
        rec = {
            "name": self.name,
            "config_type": f"{cls.__module__}.{cls.__qualname__}",
            "config": to_record(self.config),
            "seed": self.seed,
        }
        inputs = collect_inputs(self.config)
        if inputs:  # absent when empty: the hashes of runs that read no file stay as they were
            rec["inputs"] = inputs
        return rec

    @functools.cached_property
    def config_hash(self) -> str:
        """Hash of the record without the name; computed once (a worker gets the parent's
        value with the pickled spec, so both agree on the folder even if a file changed)."""
        rec = self.record()
        rec.pop("name")
        return hashlib.sha256(canonical_json(rec).encode()).hexdigest()[:12]

    @property
    def run_id(self) -> str:
        return f"{self.name}-{self.config_hash}"


class RunInProgress(RuntimeError):
    """Another live process is running the same configuration."""


class RunFolder:
    """The folder of one run and its bookkeeping files."""

    def __init__(self, results_root: Path, study: str, spec: RunSpec):
        self.spec = spec
        self.study = study
        self.path = Path(results_root) / study / spec.run_id

    # -- reading -------------------------------------------------------
    def _read(self, name: str) -> dict[str, Any] | None:
        p = self.path / name
        if not p.is_file():
            return None
        try:
            return json.loads(p.read_text())
        except json.JSONDecodeError:
            return None

    @property
    def meta(self) -> dict[str, Any] | None:
        return self._read("meta.json")

    def metrics(self) -> dict[str, Any]:
        return self._read("metrics.json") or {}

    def state(self) -> str:
        """``missing``, ``done``, ``running`` (live or interrupted) or ``failed``."""
        if not self.path.exists():
            return MISSING
        meta = self.meta
        stored = self._read("config.json")
        if stored is not None and stored != self.spec.record():
            raise RuntimeError(
                f"{self.path}: config.json differs from the configuration that hashes to this "
                "folder (edited by hand, or a hash collision); move the folder away to rerun"
            )
        if meta is None:
            leftovers = [p for p in self.path.iterdir() if p.name != "attempts"]
            return FAILED if leftovers else MISSING
        status = meta.get("status")
        if status == DONE and (self.path / "metrics.json").is_file():
            return DONE
        return RUNNING if status == RUNNING else FAILED

    def is_live(self) -> bool:
        """True if the process recorded as running this folder is still alive here."""
        meta = self.meta or {}
        if meta.get("status") != RUNNING or meta.get("host") != socket.gethostname():
            return False
        pid = meta.get("pid")
        if not isinstance(pid, int):
            return False
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return pid != os.getpid() and not _is_zombie(pid)

    # -- writing -------------------------------------------------------
    def archive(self) -> Path | None:
        """Move everything in the folder (but earlier attempts) to ``attempts/<n>-<status>/``."""
        if not self.path.exists():
            return None
        if self.is_live():
            raise RunInProgress(
                f"{self.path} is being run by live process {self.meta.get('pid')}; "
                "wait for it or stop it"
            )
        entries = [p for p in self.path.iterdir() if p.name != "attempts"]
        if not entries:
            return None
        status = (self.meta or {}).get("status", "unknown")
        attempts = self.path / "attempts"
        attempts.mkdir(exist_ok=True)
        n = 1 + sum(1 for _ in attempts.iterdir())
        dest = attempts / f"{n:03d}-{status}"
        dest.mkdir()
        for p in entries:
            shutil.move(str(p), str(dest / p.name))
        return dest

    def _write(self, name: str, data: dict[str, Any]) -> None:
        tmp = self.path / (name + ".tmp")
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=_json_default))
        tmp.replace(self.path / name)

    def begin(self) -> dict[str, Any]:
        self.path.mkdir(parents=True, exist_ok=True)
        self._write("config.json", self.spec.record())
        meta = {
            "study": self.study,
            "run": self.spec.name,
            "run_id": self.spec.run_id,
            "config_hash": self.spec.config_hash,
            "seed": self.spec.seed,
            "status": RUNNING,
            "started": _now(),
            "host": socket.gethostname(),
            "pid": os.getpid(),
            "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
            "sph_cluster_pass": os.environ.get("SPH_CLUSTER_PASS"),   # None: the SPH default (sph_ext.Simulation)
            "config_resolved": to_dict(self.spec.config),   # config.json leaves out late fields at default
            "versions": versions(),
        }
        self._write("meta.json", meta)
        return meta

    def end(self, meta: dict[str, Any], status: str, wall_s: float, **extra: Any) -> None:
        meta = dict(meta, status=status, finished=_now(), wall_time_s=round(wall_s, 3), **extra)
        self._write("meta.json", meta)


ARCHIVED_FILES = ("config.json", "meta.json", "metrics.json")


class RunArchive:
    """Finished runs kept in the repository, since ``results/`` is not: the bookkeeping files
    (``ARCHIVED_FILES``) of runs too costly to repeat (hours of a core each), in one JSON file
    ``{"runs": {run_id: {file name: content}}}``.  A run folder missing from the results root is
    restored from it (:meth:`restore`) and is then a finished run like any other, reused by its
    run id, so a changed configuration or input (another hash) finds nothing.  The run's data
    files (histories, VTK, checkpoints) are not kept: a study archives runs only where its
    report reads nothing but their metrics."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def runs(self) -> dict[str, dict[str, Any]]:
        if not self.path.is_file():
            return {}
        return json.loads(self.path.read_text())["runs"]

    def add(self, folder: str | Path) -> str:
        """Keep the finished run in ``folder`` (``results/<study>/<run id>``); returns its id."""
        folder = Path(folder)
        files = {}
        for name in ARCHIVED_FILES:
            f = folder / name
            if not f.is_file():
                raise FileNotFoundError(f"{folder}: no {name}, so not a finished run")
            files[name] = json.loads(f.read_text())
        if files["meta.json"].get("status") != DONE:
            raise ValueError(f"{folder}: status {files['meta.json'].get('status')!r}, not "
                             f"{DONE!r}: only finished runs are archived")
        run_id = files["meta.json"]["run_id"]
        if run_id != folder.name:
            raise ValueError(f"{folder}: meta.json names run {run_id!r}, not the folder's")
        runs = self.runs()
        runs[run_id] = files
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".tmp")
        tmp.write_text(json.dumps({"about": "finished runs restored into a results root where "
                                   "their folders are missing (tbcrun.runs.RunArchive)",
                                   "runs": dict(sorted(runs.items()))}, indent=1,
                                  sort_keys=True, default=_json_default) + "\n")
        tmp.replace(self.path)
        return run_id

    def restore(self, folder: RunFolder) -> bool:
        """Write the archived files of ``folder``'s run where its folder does not exist; True if
        it did.  An existing folder (finished, failed or running) is never touched."""
        rec = self.runs().get(folder.spec.run_id)
        if rec is None or folder.path.exists():
            return False
        folder.path.mkdir(parents=True)
        for name in ARCHIVED_FILES:
            data = rec[name]
            if name == "meta.json":
                data = dict(data, restored_from=str(self.path), restored=_now())
            folder._write(name, data)
        return True


def _is_zombie(pid: int) -> bool:
    """True if ``pid`` has exited but was not reaped (a killed worker whose parent died
    before it, where nothing reaps orphans): it holds no run folder any more."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except (OSError, IndexError):
        return False


def _json_default(obj: Any) -> Any:
    try:
        import numpy as np

        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


@dataclass
class RunContext:
    """What a run's ``execute`` function gets besides its configuration."""

    outdir: Path
    seed: int
    run_id: str

    def log(self, message: str) -> None:
        """Append a time-stamped line to ``log.txt`` in the run folder."""
        with open(self.outdir / "log.txt", "a") as fh:
            fh.write(f"{_now()} {message}\n")

    def checkpoint_candidates(self) -> list[Path]:
        """Folders a resumed run may find its checkpoint in, newest first: this attempt's
        folder, then the earlier attempts that :meth:`RunFolder.archive` kept (an
        interrupted run's files move to ``attempts/NNN-running/`` before it starts again).
        A scene checks that a checkpoint found there belongs to its configuration."""
        attempts = self.outdir / "attempts"
        earlier = sorted((p for p in attempts.iterdir() if p.is_dir()),
                         key=lambda p: p.name, reverse=True) if attempts.is_dir() else []
        return [self.outdir, *earlier]

    def progress(self, fraction: float, message: str = "") -> None:
        """Record progress of a long run in ``progress.json`` (read by the study display)."""
        data = {"fraction": max(0.0, min(1.0, float(fraction))), "message": message, "time": _now()}
        tmp = self.outdir / "progress.json.tmp"
        tmp.write_text(json.dumps(data))
        tmp.replace(self.outdir / "progress.json")


def _main_builtins_as_module() -> None:
    """Make ``__main__.__builtins__`` the builtins module, as in a normal main script.

    YADE binds labelled engines with ``__builtins__.<label> = ...`` evaluated in
    ``__main__``; in a spawned worker whose parent ran a script, ``__main__`` is the
    re-imported script, whose ``__builtins__`` is a dict, and YADE fails with
    "'dict' object has no attribute 'collider'".
    """
    import builtins
    import sys

    main = sys.modules.get("__main__")
    if main is not None and isinstance(getattr(main, "__builtins__", None), dict):
        main.__builtins__ = builtins


def execute_run(
    results_root: str | Path,
    study: str,
    spec: RunSpec,
    execute: Callable[[Config, RunContext], dict[str, Any]],
) -> dict[str, Any]:
    """Run one design point in this process and record it; returns a summary dict.

    Exceptions inside ``execute`` are recorded in ``meta.json`` (status ``failed``
    with the traceback) and reported back, not raised: one failed run does not
    lose the others of a study.
    """
    _main_builtins_as_module()
    folder = RunFolder(Path(results_root), study, spec)
    meta = folder.begin()
    ctx = RunContext(outdir=folder.path, seed=spec.seed, run_id=spec.run_id)
    t0 = time.perf_counter()
    try:
        metrics = execute(spec.config, ctx)
        if not isinstance(metrics, dict):
            raise TypeError(f"execute() must return a dict of metrics, got {type(metrics).__name__}")
        folder._write("metrics.json", metrics)
    except BaseException as exc:  # recorded, including KeyboardInterrupt in a worker
        wall = time.perf_counter() - t0
        err = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        folder.end(meta, FAILED, wall, error=err, traceback=traceback.format_exc())
        if isinstance(exc, KeyboardInterrupt):
            raise
        return {"run_id": spec.run_id, "status": FAILED, "error": err, "wall_time_s": wall}
    wall = time.perf_counter() - t0
    folder.end(meta, DONE, wall)
    return {"run_id": spec.run_id, "status": DONE, "wall_time_s": wall}
