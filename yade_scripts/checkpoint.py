"""Checkpoints of a long YADE run: the scene and the Python state of the loop driving it.

A YADE scene lives in the C++ ``O``; a scene script adds Python state around it (the
recorded histories, counters, a bond tracker).  A checkpoint holds both, written
together every ``every_s`` seconds of wall time so that a run interrupted by a kill or a
stopped machine loses at most that much work:

``checkpoint/``
    ``scene.yade.gz``  YADE's own ``O.save`` (binary, gzip): bodies, interactions with
                       their bond state, engines, time, iteration, time step;
    ``state.pkl``      the loop's Python state (a dict the scene chooses);
    ``meta.json``      the identity of the configuration it belongs to (a hash of its
                       record and of the files it reads), the iteration, the wall time
                       spent so far, YADE's version and the thread count.

Writing is atomic: the three files go to ``checkpoint.new/``, which then replaces
``checkpoint/`` by renames, so a kill during a write leaves the previous checkpoint
whole.  :func:`load` refuses a checkpoint of another configuration
(:class:`CheckpointMismatch`, naming both identities), never resuming it silently.

Where a run resumes from: :func:`find` takes candidate folders newest first (the run
folder, then its archived attempts: ``tbcrun`` moves an interrupted attempt to
``attempts/NNN-running/`` before the run starts again, see
:meth:`tbcrun.runs.RunContext.checkpoint_candidates`).

After :func:`load` the run continues from the saved iteration; with one thread the
result equals an uninterrupted run to round-off (the collider rebuilds its bounds on
the first step after loading, and new contacts may enter the interaction container in
another order, which changes the order of force sums).
"""
from __future__ import annotations

import hashlib
import json
import os
import pickle
import shutil
import time
from pathlib import Path
from typing import Any, Callable, Iterable

DIRNAME = "checkpoint"
SCENE, STATE, META = "scene.yade.gz", "state.pkl", "meta.json"
ENV_EVERY = "TBC_CHECKPOINT_EVERY_S"
DEFAULT_EVERY_S = 300.0
FORMAT = 2   # raise when the layout of meta.json or of a scene's state changes (2: LoopCheckpoints)


class CheckpointMismatch(RuntimeError):
    """A checkpoint that belongs to another configuration (or another scene)."""


def every_s_from_env(default: float = DEFAULT_EVERY_S) -> float:
    """Checkpoint interval in seconds of wall time: ``TBC_CHECKPOINT_EVERY_S`` or ``default``.

    0 disables checkpoints.  The interval is not part of a run's configuration: it
    changes when the state is saved, never what is computed.
    """
    raw = os.environ.get(ENV_EVERY)
    if raw is None or raw == "":
        return default
    try:
        value = float(raw)
    except ValueError:
        raise ValueError(f"{ENV_EVERY}={raw!r}: must be a number of seconds (0: no "
                         "checkpoints)") from None
    if not value >= 0.0:
        raise ValueError(f"{ENV_EVERY}={raw!r}: must be >= 0 (0: no checkpoints)")
    return value


def identity(cfg) -> str:
    """Hash of a configuration's record and of the data it reads from files."""
    from tbcrun.config import collect_inputs, to_record
    from tbcrun.runs import canonical_json

    cls = type(cfg)
    rec = {"type": f"{cls.__module__}.{cls.__qualname__}", "config": to_record(cfg),
           "inputs": collect_inputs(cfg)}
    return hashlib.sha256(canonical_json(rec).encode()).hexdigest()[:16]


def save(directory: str | Path, cfg, state: dict[str, Any], wall_s: float) -> Path:
    """Write the scene in ``O`` and ``state`` to ``directory/checkpoint``; returns it."""
    from yade import O
    import yade

    directory = Path(directory)
    final, new, old = directory / DIRNAME, directory / (DIRNAME + ".new"), directory / (DIRNAME + ".old")
    if new.exists():
        shutil.rmtree(new)
    new.mkdir(parents=True)
    t0 = time.perf_counter()
    O.save(str(new / SCENE), True)
    with open(new / STATE, "wb") as fh:
        pickle.dump(state, fh, protocol=pickle.HIGHEST_PROTOCOL)
    meta = {"format": FORMAT, "identity": identity(cfg), "iteration": int(O.iter),
            "time_s": float(O.time),
            "wall_s": float(wall_s), "yade_version": str(yade.config.version),
            "threads": int(O.numThreads), "save_s": time.perf_counter() - t0,
            "written": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    (new / META).write_text(json.dumps(meta, indent=2))
    if final.exists():
        if old.exists():
            shutil.rmtree(old)
        final.rename(old)
    new.rename(final)
    if old.exists():
        shutil.rmtree(old)
    return final


def find(candidates: Iterable[str | Path]) -> Path | None:
    """The first complete checkpoint among ``candidates`` (run folders, newest first)."""
    for c in candidates:
        for name in (DIRNAME, DIRNAME + ".old"):   # .old: a kill between the two renames
            p = Path(c) / name
            if all((p / f).is_file() for f in (SCENE, STATE, META)):
                return p
    return None


def discard(directory: str | Path) -> None:
    """Remove the checkpoint of ``directory`` (a finished run's results supersede it)."""
    for name in (DIRNAME, DIRNAME + ".new", DIRNAME + ".old"):
        p = Path(directory) / name
        if p.exists():
            shutil.rmtree(p)


def read_meta(path: str | Path) -> dict[str, Any]:
    return json.loads((Path(path) / META).read_text())


def load(path: str | Path, cfg) -> dict[str, Any]:
    """Check that the checkpoint at ``path`` belongs to ``cfg``, load its scene into ``O``
    and return ``{"meta": ..., "state": ...}``; raise :class:`CheckpointMismatch` if not."""
    from yade import O

    path = Path(path)
    meta = read_meta(path)
    mine = identity(cfg)
    if meta.get("format") != FORMAT:
        raise CheckpointMismatch(f"checkpoint {path} has format {meta.get('format')}, this code "
                                 f"reads format {FORMAT}: written by another version; move it "
                                 "away to start this run from the beginning")
    if meta.get("identity") != mine:
        raise CheckpointMismatch(
            f"checkpoint {path} belongs to configuration {meta.get('identity')}, this run is "
            f"{mine}: refusing to resume another configuration's state (move the checkpoint "
            "folder away to start this run from the beginning)")
    with open(path / STATE, "rb") as fh:
        state = pickle.load(fh)
    O.load(str(path / SCENE))
    if int(O.iter) != int(meta["iteration"]):
        raise CheckpointMismatch(f"checkpoint {path}: scene at iteration {O.iter}, meta.json "
                                 f"says {meta['iteration']} (a damaged checkpoint)")
    return {"meta": meta, "state": state}


class LoopCheckpoints:
    """The checkpoint bookkeeping of a scene's loading loop, written once for the scenes
    that share it (the three-point bend, the uniaxial tests).

    The loop keeps its Python state in one picklable dict ``state``; this object adds the
    bond tracker, the wall time spent before a resume and the count of checkpoints::

        ckp = LoopCheckpoints(cfg, workdir, every_s, log)
        state = ckp.resume(resume_from) or {"sc": build(cfg), "steps": 0, ...}
        while ...:
            O.run(...); ...
            ckp.maybe_save(state, state["steps"])
        result.update(ckp.summary())
    """

    def __init__(self, cfg, workdir: str | Path | None = None, every_s: float = 0.0,
                 log: Callable[[str], None] | None = None, t_start: float | None = None):
        if every_s > 0 and workdir is None:
            raise ValueError(f"{type(cfg).__name__}: checkpoints every {every_s:g} s need a "
                             "workdir to write them in")
        self.cfg, self.workdir, self.every_s = cfg, workdir, float(every_s)
        self.say = log or (lambda msg: None)
        # t_start: time.perf_counter() when this attempt began (default: now)
        self.t_start = time.perf_counter() if t_start is None else float(t_start)
        self.t_last = time.perf_counter()
        self.wall_before_s = 0.0
        self.resumed_from_step: int | None = None
        self.count = 0

    def resume(self, candidates: Iterable[str | Path], step_key: str = "steps"
               ) -> dict[str, Any] | None:
        """The loop state of the newest checkpoint of this configuration among
        ``candidates`` (its scene loaded into ``O``), or None where there is none."""
        found = find(candidates) if candidates else None
        if found is None:
            return None
        import yade_scripts.bonded_material as bm

        loaded = load(found, self.cfg)   # refuses another configuration's checkpoint
        state = loaded["state"]
        bm._TRACKER = state.pop("tracker")
        extra = state.pop("_checkpoints")
        self.wall_before_s, self.count = extra["wall_s"], extra["count"]
        self.resumed_from_step = int(state[step_key])
        self.say(f"resumed from {found} at step {self.resumed_from_step} "
                 f"({self.wall_before_s:.0f} s of wall time before)")
        return state

    def wall_s(self) -> float:
        """Wall time of the run over every attempt [s]."""
        return self.wall_before_s + time.perf_counter() - self.t_start

    def maybe_save(self, state: dict[str, Any], step: int) -> bool:
        """Save ``state`` and the scene if ``every_s`` has passed since the last save."""
        if self.every_s <= 0 or time.perf_counter() - self.t_last < self.every_s:
            return False
        import yade_scripts.bonded_material as bm

        self.count += 1
        wall = self.wall_s()
        save(self.workdir, self.cfg, dict(state, tracker=bm._TRACKER,
                                          _checkpoints={"wall_s": wall, "count": self.count}),
             wall)
        self.say(f"checkpoint at step {step}")
        self.t_last = time.perf_counter()
        return True

    def summary(self) -> dict[str, Any]:
        """``wall_s`` (every attempt), ``resumed_from_step`` and ``checkpoints`` of the run."""
        return {"wall_s": self.wall_s(), "resumed_from_step": self.resumed_from_step,
                "checkpoints": self.count}
