"""One virtual test as one cached run (a worker-process entry point).

:func:`evaluate` is the ``execute`` function handed to
:func:`tbcrun.runs.execute_run`: it runs the YADE scene module that matches the
configuration type (compression, tension, three-point bend), stores the full
history in ``history.npz`` inside the run folder and returns the scalar
results as metrics.  Each evaluated point is a run folder
(``results/<study>/<name>-<hash>/``), so an identical configuration is never
run twice and an interrupted one is archived and redone.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tbcrun.runs import RunContext
from yade_scripts.three_point_bend import BendConfig
from yade_scripts.uniaxial_compression import CompressionConfig
from yade_scripts.uniaxial_tension import TensionConfig


def evaluate(cfg, ctx: RunContext) -> dict[str, Any]:
    """Run the virtual test of ``cfg``; write ``history.npz``; return scalar metrics."""
    if isinstance(cfg, CompressionConfig):
        from yade_scripts import uniaxial_compression as scene
    elif isinstance(cfg, TensionConfig):
        from yade_scripts import uniaxial_tension as scene
    elif isinstance(cfg, BendConfig):
        from yade_scripts import three_point_bend as scene
    else:
        raise TypeError(f"no virtual test for a {type(cfg).__name__}")
    from yade_scripts import checkpoint

    ctx.log(f"{scene.__name__} seed {getattr(cfg, 'packing_seed', '?')}")
    res = scene.run(cfg, progress=ctx.progress, workdir=ctx.outdir,
                    checkpoint_every_s=checkpoint.every_s_from_env(),
                    resume_from=ctx.checkpoint_candidates(), log=ctx.log)
    checkpoint.discard(ctx.outdir)   # the finished run's files supersede it
    hist = res.pop("history")
    np.savez_compressed(Path(ctx.outdir) / "history.npz", **hist)
    ctx.log(scene.summary_line(dict(res, history=None)))
    return {k: v for k, v in res.items()}


def load_history(run_dir: str | Path) -> dict[str, np.ndarray]:
    """The history arrays a run stored."""
    with np.load(Path(run_dir) / "history.npz") as z:
        return {k: z[k] for k in z.files}
