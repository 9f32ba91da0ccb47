"""SPH scenes of SPEC §4–§6 on the project's C++ solver (``sph_ext``).

Each module holds a frozen configuration dataclass (a :class:`tbcrun.Config`, importable
without running anything), ``build(cfg)`` returning a ready :class:`sph_ext.Simulation`, and
``run(cfg, outdir, progress=None)`` returning histories and metrics (physical seconds, SI
units) and writing a ParaView ``.pvd``/VTU series under ``outdir/vtu``.

* :mod:`sph_scenes.impact`        §4 alumina sphere on an alumina coating (MG + JH-2)
* :mod:`sph_scenes.cutting_heat`  §6 rigid diamond wedge cutting a columnar zirconia coating, with heat
* :mod:`sph_scenes.awj`           §5 water + alumina abrasive jet on a zirconia layer
* :mod:`sph_scenes.dambreak`      verification: the Martin & Moyce dam break, also run in
  LIGGGHTS's SPH from the same configuration (``liggghts_inputs/sph_dambreak.py``)
"""


def av_switch_param():
    """The scenes' ``av_switch`` option (issue #24): ``"balsara"`` scales each pair's artificial
    viscosity by the mean of |div v| / (|div v| + |curl v| + eps c/h), removing it from shear flow;
    ``"none"`` is the plain Monaghan form (``sph_ext.Simulation``'s ``av_switch``)."""
    from tbcrun import param

    return param("none", doc="switch of the artificial viscosity: 'balsara' (Balsara 1995: off in shear and "
                 "rotation, issue #24) or 'none' (the plain Monaghan form)", choices=("none", "balsara"),
                 record_default=False)


def damage_radius_param(where: str, note: str = ""):
    """The scenes' ``damage_radius_m`` option (issue #24): the JH-2 damage of ``where`` made nonlocal
    over that radius [m] (``sph/nonlocal.hpp``); 0 keeps the local law and the earlier run hashes."""
    from tbcrun import param

    return param(0.0, unit="m", doc=f"nonlocal JH-2 damage of {where}: each particle's damage increment averaged "
                 f"over this radius (a material length; sph/nonlocal.hpp, issue #24){note}; 0: the local law",
                 ge=0.0, record_default=False)


def run_recorded(sim, solver, t_end_s: float, record_every: int, n_frames: int, outdir,
                 record, progress=None, progress_every: int = 50):
    """Advance ``solver`` to ``t_end_s`` in blocks of ``record_every`` steps.

    ``record()`` is called before each block and returns one history row (a dict);
    ``n_frames`` VTU frames evenly spaced in time go to ``outdir/vtu`` (created here) with
    a ``.pvd`` series; the rows are written to ``outdir/history.csv``.  Returns (rows, wall time s,
    number of VTU frames written).
    """
    import time
    from pathlib import Path

    import numpy as np

    from sph_ext import io as sio

    vtu = Path(outdir) / "vtu"
    if n_frames:
        vtu.mkdir(parents=True, exist_ok=True)
    else:
        Path(outdir).mkdir(parents=True, exist_ok=True)
    frame_times = list(np.linspace(0.0, t_end_s, n_frames)) if n_frames else []
    frames, hist = [], []
    wall0 = time.perf_counter()
    while True:
        hist.append(record())
        if frame_times and solver.time >= frame_times[0] - 1e-15:
            frames.append((solver.time,
                           sio.write_vtu(sim, str(vtu / f"frame_{solver.steps:08d}.vtu"))))
            while frame_times and frame_times[0] <= solver.time + 1e-15:
                frame_times.pop(0)
        if solver.time >= t_end_s:
            break
        solver.run_steps(record_every)
        if progress is not None and len(hist) % progress_every == 0:
            progress(min(1.0, solver.time / t_end_s), f"t = {solver.time:.3e} s")
    wall = time.perf_counter() - wall0
    if frames:
        sio.write_pvd(str(vtu / "series.pvd"), frames)
    sio.write_csv(str(Path(outdir) / "history.csv"), hist)
    return hist, wall, len(frames)
