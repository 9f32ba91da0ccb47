"""The bond calibration on LAMMPS bpm/rotational, beside YADE's (issue #26, item 3).

The same harness as ``calibration/`` (``python -m calibration run``), on the other engine:

* **parameters**: the four free parameters of the YADE harness, x = (ln E_c, ln ks/kn,
  ln sigma_t, ln c/sigma_t) of a CohFrict :class:`~yade_scripts.bonded_material.MaterialConfig`
  (``calibration.harness.to_vector`` / ``from_vector``, the same rounding and bounds), each
  point mapped onto bpm/rotational by :func:`lammps_inputs.bpm.bond_coefficients`
  (Kr = kn, Ks = ks/kn Kr, Fcr = sigma_t A, Fcs = c A); so the calibrated LAMMPS material is
  a parameter file of the same form as ``calibration/params/tbc.json``, read by
  :func:`yade_scripts.params_file.load_params` and mapped the same way by every LAMMPS deck;
* **targets**: E, nu, UCS, T of :mod:`calibration.targets` (K_Ic measured and reported,
  ``tuned=False``), residuals ln(achieved/target) of the means over the packings
  (``calibration.harness.residual``), the same tolerances;
* **optimiser**: :class:`calibration.optimiser.Broyden` (imported, not copied), one evaluation
  per iteration, its initial Jacobian the YADE one with the two entries that differ on bpm
  replaced by the seed-1 sweep below (:data:`INITIAL_JACOBIAN`);
* **specimens**: the harness's own specs (``calibration.harness.compression_spec``,
  ``tension_spec``, ``bend_spec`` of a :class:`calibration.harness.CalibrationConfig`): the same
  CompressionConfig / TensionConfig / BendConfig, so the same geometry, loading rate, stop rule
  and fit windows; the decks are generated from them by :mod:`lammps_inputs.bpm`;
* **packings**: YADE's, the very files ``results/packings/<hash>.npy`` the YADE specimens are
  cut from (:func:`lammps_inputs.bpm.shared_spheres`), seeds 1, 2, 3;
* **cache**: every evaluated test is a run folder ``results/calibration-lammps/<test>-s<seed>-
  <hash>/`` through :func:`tbcrun.study.run_specs` (inline: one LAMMPS process at a time, on
  one rank), deck, data file, log and dumps inside it, ``history.npz`` as YADE's; a rerun
  replays the cached iterations;
* **YADE beside it**: the YADE tests at the calibrated ``tbc.json`` point on the same packings
  and specs, taken from any finished run folder under ``results/calibration*/`` with the same
  record (config, seed), else run through ``calibration.harness.Runner`` (study
  ``calibration``, one worker, one YADE thread: the harness's own final-point folders);
* **stop**: as the harness, when E, nu, UCS and T are all within tolerance, or at
  ``max_iterations``; then (unlike the harness, which keeps the last point) the calibrated
  point is the iterate nearest the targets (the smallest largest |error| / tolerance): the bpm
  compressive peak of a 270-sphere specimen jumps by ~10 % between nearby points (its sd over
  the 3 packings is ~11 %, against YADE's 0.6 %), a noise the Broyden steps chase;
* **output**: the parameter file ``results/calibration-lammps[-quick]/tbc-lammps[-quick].json``
  (the format of ``calibration/params/tbc.json``; ``--params-dir calibration/params`` puts it
  beside YADE's), ``results/calibration-lammps*/summary.json`` and the page
  ``reports/calibration-lammps[-quick]/index.html``: achieved E, nu, UCS, T, K of both engines
  with their scatter over the packings in one table, the calibrated parameters and bpm
  coefficients, the stress-strain and load-deflection curves of both engines overlaid, the
  broken bonds, the optimisation history.

CLI: ``.venv/bin/python -m lammps_inputs.calibrate_bpm [--quick] [--no-bend] [--no-yade]``.

Why the start and the Jacobian differ from YADE's (measured on seed 1, tbc.json with only
c/sigma_t changed, 60 um specimens): UCS 1503 MPa at c/sigma_t = 6.27 (still rising at the
5 % strain limit: no peak), 849 MPa at 2, 160 MPa at 1; T 22.4, 21.6, 20.5 MPa. bpm/rotational
breaks a bond on Fr/Fcr + |Fs|/Fcs >= 1, so under compression (Fr < 0) its shear strength
grows with a friction coefficient c/sigma_t (6.27, phi = 81 deg at tbc.json), where YADE's
grows with tan 30 deg, and it has no moment cap: the compressive strength at a given
c/sigma_t is far higher, and falls steeply with it (d ln UCS / d ln(c/sigma_t) ~ 2.4 between 1
and 2, against 0.8 in YADE's Jacobian); T feels the shear term too (~0.08). The start is
therefore tbc.json with c/sigma_t = 1.5 (between the sweep's 1 and 2), E_c, ks/kn, sigma_t
unchanged.

Measured 2026-12-18 (full mode, seeds 1, 2, 3, 60 um specimens, one LAMMPS rank, while two
YADE studies held both cores): 10 iterations, not converged (UCS), 328 s from the first to
the last run of the optimisation (60 LAMMPS tests, 3-7 s each), bends 103 s. Calibrated point
(iteration 7): E_c 56.03 GPa, ks/kn 0.2088, sigma_t 39.1 MPa, c 66.24 MPa (c/sigma_t 1.69);
mean ± sd over the packings, LAMMPS against YADE at tbc.json: E 39.99 ± 2.3 / 40.01 ± 2.2 GPa,
nu 0.2003 ± 0.0091 / 0.1997 ± 0.0089, UCS 529.5 ± 56 / 504.5 ± 2.9 MPa (+3.8 %, outside the
3 % tolerance), T 22.32 ± 0.41 / 22.26 ± 0.58 MPa, K 0.168 ± 0.063 / 0.186 ± 0.090 MPa m^0.5.
Two of the three LAMMPS beams (seeds 1, 3) carry load again after their first cracks and
reach the 2 % deflection limit without the stop rule's drop (uncapped bond moments, the
effect YADE's moment cap removes): their K is the load on that reloading branch.

Measured again 2026-12-25 on a fresh machine (the 2-core AVX2-only AMD EPYC, one LAMMPS rank,
``--max-iterations 20``, the YADE reference tests run beside it on the other core's share; no
cache): converged at iteration 10 (all four within tolerance), 585 s of LAMMPS runs (387 s from
the first to the last optimisation run, 69 runs computed; bends 199 s) and 7 min 24 s for the
nine YADE tests at tbc.json.  Calibrated point: E_c 56.01 GPa, ks/kn 0.2095, sigma_t 39.02 MPa,
c 66.76 MPa (c/sigma_t 1.71), within 0.5 % of the point of 2026-12-18 but for c (+0.8 %).
LAMMPS against YADE: E 40.00 ± 2.25 / 40.01 ± 2.20 GPa, nu 0.2001 ± 0.0090 / 0.1997 ± 0.0089,
UCS 517.4 ± 65.4 / 504.5 ± 2.9 MPa (+2.5 %), T 22.30 ± 0.40 / 22.26 ± 0.58 MPa, K 0.168 ±
0.063 / 0.186 ± 0.090 MPa m^0.5.  The UCS of the iterates jumped by -20 % to +28 % between
nearby points (iterations 1-9) and its sd over the three packings is 12.6 %, so its standard
error of the mean (7 %) is twice the 3 % tolerance: that this run met the tolerance and the run
of 2026-12-18 (+3.8 %) did not is within the noise, not a better calibration.  Resolving UCS to
3 % would take about (12.6 / 1.5)^2 = 70 packings, or larger specimens (the YADE UCS sd is 0.6 %).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from calibration.harness import (CalibrationConfig, Runner, bend_spec, bounds, compression_spec,
                                 evaluate_iterate, from_vector, mean_sd, quick_config,
                                 tension_spec, to_vector, uniaxial_properties)
from calibration.optimiser import INITIAL_JACOBIAN as YADE_JACOBIAN
from calibration.optimiser import RESIDUAL_NAMES, Broyden
from calibration.params import (Achieved, AchievedProperty, CalibratedParams, SpecimenSizes,
                                write_params)
from calibration.targets import TARGET, TARGETS, TUNED
from tbcrun.config import replace, to_dict
from tbcrun.runs import RunContext, RunSpec
from yade_scripts.params_file import load_params
from yade_scripts.three_point_bend import BendConfig
from yade_scripts.uniaxial_driver import UniaxialConfig

from . import bpm

REPO_ROOT = Path(__file__).resolve().parents[1]
STUDY = "calibration-lammps"
#: the YADE-calibrated material (calibration/params/tbc.json): the YADE side of the table
YADE_PARAMS = "tbc"
#: c/sigma_t of the start (module docstring: the seed-1 sweep)
START_COHESION_RATIO = 1.5
#: the YADE harness's initial Jacobian with the two bpm entries of the seed-1 sweep
#: (rows E, nu, T, UCS; columns ln E_c, ln ks/kn, ln sigma_t, ln c/sigma_t)
INITIAL_JACOBIAN = YADE_JACOBIAN.copy()
INITIAL_JACOBIAN[2, 3] = 0.08   # T: the shear term of B in tension
INITIAL_JACOBIAN[3, 3] = 2.4    # UCS: Mohr-Coulomb slope c/sigma_t under compression


def start_material():
    """tbc.json's bond parameters with c/sigma_t = :data:`START_COHESION_RATIO`."""
    m = load_params(YADE_PARAMS).material
    return replace(m, cohesion_Pa=float(f"{START_COHESION_RATIO * m.tensile_strength_Pa:.4g}"))


def lammps_config(quick: bool = False, **over: Any) -> CalibrationConfig:
    """The harness configuration of the LAMMPS calibration: the YADE harness's specimens,
    steps and seeds (its quick mode with ``quick``), started at :func:`start_material`; the
    half-rate and particle-size checks are YADE's (not run here)."""
    base = dict(name="tbc-lammps-quick" if quick else "tbc-lammps", start=start_material(),
                rate_check=False, size_check=False)
    if quick:
        return quick_config(**{**base, **over})
    return replace(CalibrationConfig(), **{**base, **over})


def study_name(cfg: CalibrationConfig) -> str:
    return STUDY + ("-quick" if cfg.quick else "")


# ------------------------------------------------------------------ one LAMMPS test
def evaluate(cfg, ctx: RunContext) -> dict[str, Any]:
    """Run the virtual test of ``cfg`` (CompressionConfig, TensionConfig or BendConfig) on
    LAMMPS in the run folder, on YADE's packing of the same box and seed; writes
    ``history.npz`` (as :func:`calibration.evaluate.evaluate`); returns the scalar results."""
    spheres = bpm.shared_spheres(cfg)
    ctx.log(f"LAMMPS {type(cfg).__name__} seed {cfg.packing_seed}: YADE packing of "
            f"{len(spheres)} spheres")
    if isinstance(cfg, UniaxialConfig):
        res = bpm.run_uniaxial(cfg, ctx.outdir, spheres=spheres, timeout_s=600)
    elif isinstance(cfg, BendConfig):
        res = bpm.run_bend(cfg, ctx.outdir, spheres=spheres, timeout_s=600)
    else:
        raise TypeError(f"no LAMMPS virtual test for a {type(cfg).__name__}")
    hist = res.pop("history")
    np.savez_compressed(Path(ctx.outdir) / "history.npz", **hist)
    ctx.log(", ".join(f"{k} {v:.4g}" for k, v in res.items() if isinstance(v, float)))
    return {k: v for k, v in res.items() if not isinstance(v, (dict, list))}


class LammpsRunner(Runner):
    """The harness's :class:`calibration.harness.Runner` (run folders reused, failures raised)
    with the LAMMPS :func:`evaluate`, one run at a time (inline: one LAMMPS process, on one
    rank)."""

    def __init__(self, study: str, results_root: Path, stream=None):
        super().__init__(study, results_root, "inline", 1, stream, execute=evaluate,
                         engine="LAMMPS ")


# ------------------------------------------------------------------ the YADE side
def _record_key(rec: dict[str, Any]) -> str:
    return json.dumps({k: v for k, v in rec.items() if k != "name"}, sort_keys=True)


def find_yade_runs(specs: list[RunSpec], results_root: str | Path) -> dict[str, Path]:
    """Finished YADE run folders under ``results_root/calibration*/`` whose record (config
    type, config, seed, inputs; any run name) equals that of a spec: {run_id: folder}."""
    want = {_record_key(s.record()): s.run_id for s in specs}
    found: dict[str, Path] = {}
    for study in sorted(Path(results_root).glob("calibration*")):
        if study.name.startswith(STUDY):
            continue
        for cfg_file in study.glob("*/config.json"):
            try:
                key = _record_key(json.loads(cfg_file.read_text()))
                meta = json.loads((cfg_file.parent / "meta.json").read_text())
            except (OSError, json.JSONDecodeError):
                continue
            if key in want and meta.get("status") == "done" and want[key] not in found \
                    and (cfg_file.parent / "history.npz").is_file():
                found[want[key]] = cfg_file.parent
    return found


def yade_reference(cfg: CalibrationConfig, *, results_root: str | Path = "results",
                   bend: bool = True, run_missing: bool = True, stream=None
                   ) -> dict[str, list[Path]]:
    """The YADE tests at the calibrated point (``calibration/params/tbc.json``) on the same
    packings and specs as the LAMMPS calibration: {test: [run folder per seed]}. Found in
    ``results/calibration*/`` (:func:`find_yade_runs`), else run by the YADE harness's
    ``Runner`` (study ``calibration``, one worker with one YADE thread, as the harness's
    workers), so they are the harness's own final-point folders."""
    stream = stream or sys.stderr
    m = load_params(YADE_PARAMS).material
    makers = {"compression": compression_spec, "tension": tension_spec}
    if bend:
        makers["bend"] = bend_spec
    specs = {k: [f(cfg, m, s) for s in cfg.seeds] for k, f in makers.items()}
    flat = [sp for v in specs.values() for sp in v]
    found = find_yade_runs(flat, results_root)
    missing = [sp for sp in flat if sp.run_id not in found]
    if missing and run_missing:
        print(f"[{STUDY}] running {len(missing)} YADE test(s) at tbc.json: "
              + ", ".join(sp.name for sp in missing), file=stream, flush=True)
        study = "calibration-quick" if cfg.quick else "calibration"
        old = os.environ.get("OMP_NUM_THREADS")
        os.environ["OMP_NUM_THREADS"] = "1"  # the packings' thread count (one worker)
        try:
            runner = Runner(study, Path(results_root), "processes", 1, stream)
            runner.run(missing)
        finally:
            if old is None:
                os.environ.pop("OMP_NUM_THREADS", None)
            else:
                os.environ["OMP_NUM_THREADS"] = old
        found.update({sp.run_id: runner.folder(sp).path for sp in missing})
    return {k: [found.get(sp.run_id) for sp in v] for k, v in specs.items()}


# ------------------------------------------------------------------ the calibration
def lammps_version() -> str:
    try:
        from .runner import describe

        return describe().split(" | ")[0]
    except Exception:  # pragma: no cover - reported, not needed
        return "LAMMPS (version not found)"


def calibrate(cfg: CalibrationConfig, *, results_root: str | Path = "results",
              reports_root: str | Path = "reports", params_dir: str | Path | None = None,
              bend: bool = True, yade: bool = True, stream=None) -> dict[str, Any]:
    """Run (or resume) the LAMMPS calibration of ``cfg`` (:func:`lammps_config`), then the
    bends at the final point (``bend``), the YADE reference at tbc.json (``yade``), the
    parameter file and the side-by-side report; returns the summary (also
    ``results/<study>/summary.json``)."""
    stream = stream or sys.stderr
    t0 = time.perf_counter()
    study = study_name(cfg)
    runner = LammpsRunner(study, Path(results_root), stream)
    lo, hi = bounds(cfg)
    opt = Broyden(to_vector(cfg.start), lo, hi, J=INITIAL_JACOBIAN.copy())
    history: list[dict[str, Any]] = []
    m = cfg.start
    converged = False
    for k in range(cfg.max_iterations):
        m = from_vector(opt.x, cfg.start)
        props, r, ok, rec = evaluate_iterate(cfg, runner, m, k, t0, stream)
        history.append(rec)
        if all(ok.values()):
            converged = True
            break
        opt.update(r)
    # not converged: the iterate nearest the targets (largest |error| / tolerance smallest),
    # not the last one (the bpm UCS of a 270-particle specimen jumps by ~10 % between nearby
    # points, a noise the Broyden steps then chase)
    best = min(range(len(history)), key=lambda i: score(history[i]["properties"]))
    from tbcrun.config import from_mapping
    from yade_scripts.bonded_material import MaterialConfig

    final = from_mapping(MaterialConfig, history[best]["material"])
    final_specs = {"compression": [compression_spec(cfg, final, s) for s in cfg.seeds],
                   "tension": [tension_spec(cfg, final, s) for s in cfg.seeds]}
    comp, tens = runner.run(final_specs["compression"]), runner.run(final_specs["tension"])
    props = uniaxial_properties(comp, tens)
    bends: list[dict] = []
    if bend:
        final_specs["bend"] = [bend_spec(cfg, final, s) for s in cfg.seeds]
        bends = runner.run(final_specs["bend"])
        props["toughness_Pa_sqrt_m"] = mean_sd([b["toughness_Pa_sqrt_m"] for b in bends])
    else:
        props["toughness_Pa_sqrt_m"] = (float("nan"), float("nan"))
    wall = time.perf_counter() - t0
    metas = [runner.folder(sp).meta or {} for sp in _all_specs(cfg, history, final_specs)]
    lammps_cpu = sum(float(mt.get("wall_time_s") or 0.0) for mt in metas)
    bend_s = sum(float((runner.folder(sp).meta or {}).get("wall_time_s") or 0.0)
                 for sp in final_specs.get("bend", []))
    # the runs' own clock, whichever call computed them (a rerun reuses them): the span of
    # the optimisation from its first run's start to its last run's end, and each
    # iteration's summed run time
    metas = [json.loads((runner.root / study / rid / "meta.json").read_text())
             for h in history for rid in h["run_ids"]]
    starts = [mt["started"] for mt in metas if mt.get("started")]
    ends = [mt["finished"] for mt in metas if mt.get("finished")]
    span = ((_dt.datetime.fromisoformat(max(ends)) - _dt.datetime.fromisoformat(min(starts))
             ).total_seconds() if starts and ends else wall)
    run_s = 0.0
    for h in history:
        run_s += sum(float((runner.root / study / rid / "meta.json").is_file() and json.loads(
            (runner.root / study / rid / "meta.json").read_text()).get("wall_time_s") or 0.0)
            for rid in h["run_ids"])
        h["run_time_s"] = run_s
    # ---------------------------------------------------------------- YADE beside it
    yade_runs = yade_reference(cfg, results_root=results_root, bend=True, run_missing=yade,
                               stream=stream)
    yade_props = engine_properties({k: [_metrics(p) for p in v] for k, v in yade_runs.items()})
    notes = {}
    if bend:
        from calibration.harness import miss_reasons

        notes = miss_reasons(cfg, props, False, bends)
    def achieved_property(t) -> AchievedProperty:
        mean, sd = (float(v) for v in props[t.key])
        if not math.isfinite(mean):  # K without a LAMMPS bend: a parameter file holds numbers
            return AchievedProperty(target=t.value, mean=0.0, sd=0.0, n=len(cfg.seeds),
                                    error=0.0, within_tolerance=False,
                                    note="not measured on LAMMPS (no bend run)")
        return AchievedProperty(target=t.value, mean=mean, sd=sd if math.isfinite(sd) else 0.0,
                                n=len(cfg.seeds), error=float(t.error(mean)),
                                within_tolerance=bool(t.within(mean)),
                                note=notes.get(t.key, ""))

    achieved = Achieved(**{t.key: achieved_property(t) for t in TARGETS})
    params = CalibratedParams(
        name=cfg.name, material=final, achieved=achieved, packing_seeds=tuple(cfg.seeds),
        specimen=SpecimenSizes(uniaxial_width_m=cfg.uniaxial_width_m,
                               bend_height_m=cfg.bend_height_m,
                               bend_thickness_m=cfg.bend_thickness_m),
        yade_version="", quick=cfg.quick,
        all_targets_met=all(getattr(achieved, t.key).within_tolerance for t in TUNED),
        wall_time_s=round(wall, 1),
        created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    pdir = Path(params_dir) if params_dir else Path(results_root) / study
    ppath = write_params(params, pdir / f"{cfg.name}.json")
    co = bpm.bond_coefficients(final, [final.radius_m], [final.radius_m])
    summary = {"config": to_dict(cfg), "study": study, "results_root": str(results_root),
               "engine": lammps_version(), "history": history, "converged": converged,
               "final_iteration": best,
               "iterations": len(history), "properties": {k: list(v) for k, v in props.items()},
               "yade_properties": {k: list(v) for k, v in yade_props.items()},
               "yade_params": YADE_PARAMS, "yade_runs": {k: [str(p) if p else None for p in v]
                                                          for k, v in yade_runs.items()},
               "final_specs": {k: [sp.run_id for sp in v] for k, v in final_specs.items()},
               "bpm_coefficients_equal_radii": {n: float(getattr(co, n)[0])
                                                for n in co.NAMES},
               "wall_time_s": wall, "lammps_run_s": lammps_cpu, "runs_span_s": span, "bend_run_s": bend_s,
               "runs_first_started": min(starts) if starts else None,
               "runs_last_finished": max(ends) if ends else None,
               "evaluations_computed": runner.computed, "evaluations_reused": runner.reused,
               "params_file": str(ppath), "notes": notes}
    Path(results_root, study).mkdir(parents=True, exist_ok=True)
    Path(results_root, study, "summary.json").write_text(
        json.dumps(summary, indent=2, default=float))
    summary["report"] = str(write_report(summary, params, reports_root))
    print(f"[{study}] done in {wall:.0f} s ({len(history)} iterations, {runner.computed} LAMMPS "
          f"runs computed): {ppath}, report {summary['report']}", file=stream, flush=True)
    return summary


def score(props: dict[str, Any]) -> float:
    """Largest |error| / tolerance of the tuned targets (<= 1: all within tolerance)."""
    return max(abs(TARGET[k].error(props[k][0])) / TARGET[k].tol for k in RESIDUAL_NAMES)


def _metrics(folder: Path | None) -> dict[str, Any]:
    if folder is None:
        return {}
    return json.loads((Path(folder) / "metrics.json").read_text())


def engine_properties(runs: dict[str, list[dict[str, Any]]]) -> dict[str, tuple[float, float]]:
    """Mean ± sd over packings of E, nu, UCS (compression), T (tension) and K (bend) of one
    engine's runs {test: [metrics per seed]} (NaN where a run is missing)."""
    def col(test: str, key: str) -> list[float]:
        return [float(r.get(key, float("nan"))) for r in runs.get(test, [])] or [float("nan")]

    comp, tens = runs.get("compression", []), runs.get("tension", [])
    out = uniaxial_properties([{"young_Pa": float(c.get("young_Pa", "nan")),
                                "poisson": float(c.get("poisson", "nan")),
                                "peak_stress_Pa": float(c.get("peak_stress_Pa", "nan"))}
                               for c in comp],
                              [{"peak_stress_Pa": float(t.get("peak_stress_Pa", "nan"))}
                               for t in tens])
    out["toughness_Pa_sqrt_m"] = mean_sd(col("bend", "toughness_Pa_sqrt_m"))
    return out


def _all_specs(cfg: CalibrationConfig, history: list[dict[str, Any]],
               final_specs: dict[str, list[RunSpec]]) -> list[RunSpec]:
    from tbcrun.config import from_mapping
    from yade_scripts.bonded_material import MaterialConfig

    specs: dict[str, RunSpec] = {}
    for h in history:
        m = from_mapping(MaterialConfig, h["material"])
        for s in cfg.seeds:
            for sp in (compression_spec(cfg, m, s), tension_spec(cfg, m, s)):
                specs[sp.run_id] = sp
    for v in final_specs.values():
        specs.update({sp.run_id: sp for sp in v})
    return list(specs.values())


# ------------------------------------------------------------------ the report
def _hist(folder: str | Path | None) -> dict[str, np.ndarray] | None:
    if folder is None or not (Path(folder) / "history.npz").is_file():
        return None
    with np.load(Path(folder) / "history.npz") as z:
        return {k: z[k] for k in z.files}


def _pm(mean: float, sd: float, t) -> str:
    s = t.display_scale
    if not math.isfinite(mean):
        return "not run"
    return f"{mean * s:.4g} ± {sd * s:.2g}"


def side_by_side_rows(summary: dict[str, Any]) -> list[list[str]]:
    """One row per target: target, LAMMPS and YADE mean ± sd (their errors), the difference
    LAMMPS - YADE in units of the larger sd, tuned or measured."""
    rows = []
    for t in TARGETS:
        lm, ls = summary["properties"][t.key]
        ym, ys = summary["yade_properties"][t.key]
        sd = max(ls, ys)
        diff = (lm - ym) / sd if math.isfinite(lm - ym) and sd > 0 else float("nan")
        rows.append([t.label, f"{t.value * t.display_scale:.4g} {t.display_unit}",
                     _pm(lm, ls, t), t.error_text(lm) if math.isfinite(lm) else "-",
                     _pm(ym, ys, t), t.error_text(ym) if math.isfinite(ym) else "-",
                     f"{diff:+.2f}" if math.isfinite(diff) else "-",
                     "tuned" if t.tuned else "measured, not tuned"])
    return rows


def write_report(summary: dict[str, Any], params: CalibratedParams,
                 reports_root: str | Path) -> Path:
    """``reports/calibration-lammps[-quick]/index.html``: the two engines side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tbcrun.report import ReportPage

    quick = summary["config"]["quick"]
    page = ReportPage(reports_root, summary["study"], "DEM bond calibration on LAMMPS "
                      "bpm/rotational beside YADE (issue #26, item 3)"
                      + (" — quick mode" if quick else ""))
    seeds = params.packing_seeds
    page.text(
        f"The same calibration harness on two engines: {summary['engine']} with "
        "`bond_style bpm/rotational` (mapping in lammps_inputs/bpm.py), and YADE with the "
        f"CohFrict bond of calibration/params/{summary['yade_params']}.json. Both run the same "
        "virtual tests (the harness's CompressionConfig, TensionConfig and BendConfig: same "
        "geometry, loading rate, stop rule and fit windows) on the same packings: YADE's "
        "cached randomDensePack files results/packings/<hash>.npy, seeds "
        f"{', '.join(map(str, seeds))}. Values are the mean ± sample standard deviation over "
        "the packings. The LAMMPS bond parameters are tuned by calibration/optimiser.py "
        "(Broyden in log space on E_c, ks/kn, sigma_t, c/sigma_t) to E, nu, UCS and T; "
        "K_Ic is measured and reported, not tuned (calibration/targets.py).")
    page.heading("Achieved properties, both engines")
    page.table("Targets and achieved mean ± sd over the packings; 'LAMMPS - YADE' is the "
               "difference of the means in units of the larger of the two sds",
               ["property", "target", "LAMMPS bpm", "error", "YADE CohFrict", "error",
                "LAMMPS - YADE [sd]", ""], side_by_side_rows(summary), "side_by_side.csv")
    for t in TARGETS:
        a = getattr(params.achieved, t.key)
        if t.tuned and not a.within_tolerance:
            page.fail(f"LAMMPS: {t.label} misses its target ({t.error_text(a.mean)}, "
                      f"tolerance {t.tol_text()}) after {summary['iterations']} iterations")
        elif not t.tuned and a.note:
            page.note(f"{t.label} (LAMMPS): {a.note}")
    root = Path(summary["results_root"]) / summary["study"]
    unfinished = [seeds[i] for i, rid in enumerate(summary["final_specs"].get("bend", []))
                  if not _metrics(root / rid).get("post_peak_reached", True)]
    if unfinished:
        page.note(
            f"LAMMPS notched beam, seed(s) {', '.join(map(str, unfinished))}: the load rose "
            "again after the first cracks and the run reached the deflection limit (2 % of W) "
            "without the stop rule's drop, so its P_max (and K) is the load on that reloading "
            "branch, not a first-crack peak: bpm/rotational bond moments are elastic up to "
            "breaking, while YADE caps them at eta R |Fn| (eta = 1) precisely because uncapped "
            "moments let a notched beam carry load after its first cracks "
            "(calibration/README.md, section 1).")
    page.metrics["lammps_bend_without_drop"] = unfinished
    for k, (mean, sd) in summary["properties"].items():
        page.metrics[f"lammps_{k}"], page.metrics[f"lammps_{k}_sd"] = mean, sd
    for k, (mean, sd) in summary["yade_properties"].items():
        page.metrics[f"yade_{k}"], page.metrics[f"yade_{k}_sd"] = mean, sd
    page.metrics.update({"all_targets_met": params.all_targets_met,
                         "iterations": summary["iterations"],
                         "wall_time_s": summary["wall_time_s"]})

    page.heading("Calibrated bond parameters")
    from yade_scripts.params_file import load_params as _load

    ym = _load(summary["yade_params"]).material
    lm = params.material
    rows = [["contact modulus E_c (kn = 2 E_c R1 R2/(R1+R2), Kr = kn)",
             f"{lm.young_Pa / 1e9:.4g} GPa", f"{ym.young_Pa / 1e9:.4g} GPa"],
            ["ks/kn (Ks/Kr)", f"{lm.stiffness_ratio:.4g}", f"{ym.stiffness_ratio:.4g}"],
            ["bond tensile strength sigma_t (Fcr = sigma_t pi min(R)^2)",
             f"{lm.tensile_strength_Pa / 1e6:.4g} MPa", f"{ym.tensile_strength_Pa / 1e6:.4g} MPa"],
            ["bond cohesion c (Fcs = c pi min(R)^2)", f"{lm.cohesion_Pa / 1e6:.4g} MPa",
             f"{ym.cohesion_Pa / 1e6:.4g} MPa"],
            ["c/sigma_t", f"{lm.cohesion_Pa / lm.tensile_strength_Pa:.3g}",
             f"{ym.cohesion_Pa / ym.tensile_strength_Pa:.3g}"],
            ["bonding range f, beta, friction",
             f"{lm.bonding_range:g}, {lm.moment_stiffness_ratio:g}, {lm.friction_deg:g} deg",
             f"{ym.bonding_range:g}, {ym.moment_stiffness_ratio:g}, {ym.friction_deg:g} deg"],
            ["moment cap eta", "none (bpm moments elastic)", f"{ym.rolling_strength:g}"]]
    page.table("Bond parameters of each engine's calibration (LAMMPS: mapped onto "
               "bpm/rotational by lammps_inputs.bpm.bond_coefficients)",
               ["parameter", "LAMMPS", "YADE"], rows, "parameters.csv")
    co = summary["bpm_coefficients_equal_radii"]
    page.table("bpm/rotational coefficients of a bond between two spheres of R = "
               f"{lm.radius_m * 1e6:g} um (SI)", ["Kr", "Ks", "Kt = Kb", "Fcr", "Fcs"],
               [[f"{co['Kr']:.5g}", f"{co['Ks']:.5g}", f"{co['Kt']:.5g}", f"{co['Fcr']:.5g}",
                 f"{co['Fcs']:.5g}"]], "bpm_coefficients.csv")

    # ---- curves, both engines overlaid
    kinds = [k for k in ("compression", "tension", "bend")
             if k in summary["final_specs"] or any(summary["yade_runs"].get(k) or [])]
    fig, axes = plt.subplots(1, len(kinds), figsize=(5 * len(kinds), 4), squeeze=False)
    crows = []
    for kind, ax in zip(kinds, axes[0]):
        lruns = summary["final_specs"].get(kind) or [None] * len(seeds)
        for i, (rid, ydir) in enumerate(zip(lruns, summary["yade_runs"].get(kind, []))):
            col = f"C{i}"
            for engine, folder, style in (("LAMMPS", root / rid if rid else None, "-"),
                                          ("YADE", ydir, "--")):
                h = _hist(folder)
                if h is None:
                    continue
                lab = f"{engine} s{seeds[i]}"
                if kind == "bend":
                    ax.plot(h["deflection_m"] * 1e6, h["load_N"] * 1e3, style, color=col,
                            label=lab)
                else:
                    sg = -1.0 if kind == "compression" else 1.0
                    ax.plot(sg * h["strain_axial"] * 100, sg * h["stress_Pa"] / 1e6, style,
                            color=col, label=lab)
                met = _metrics(folder)
                crows.append([kind, seeds[i], engine, met.get("broken_tensile", "-"),
                              met.get("broken_shear", "-"),
                              f"{met.get('wall_s', float('nan')):.1f}"])
        ax.set_title(kind)
        if kind == "bend":
            ax.set_xlabel("loader deflection [um]")
            ax.set_ylabel("load [mN]")
        else:
            ax.set_xlabel(f"{kind} strain (gauge, middle half) [%]")
            ax.set_ylabel(f"{kind} stress [MPa]")
        ax.legend(fontsize=7)
    page.figure(fig, "curves", "Stress-strain curves (gauge strain of the middle half) of "
                "compression and tension" + (" and load-deflection of the notched beam" if
                                             "bend" in kinds else "")
                + ": LAMMPS at its calibrated point (solid), YADE at tbc.json (dashed), one "
                "colour per packing.")
    plt.close(fig)
    page.table("Broken bonds at the end of each test (tensile / shear: each engine's rule, "
               "lammps_inputs/bpm.py and yade_scripts/bonded_material.py) and run time",
               ["test", "seed", "engine", "tensile", "shear", "run time [s]"], crows,
               "broken_bonds.csv")

    page.heading("LAMMPS optimisation history")
    hrows = []
    for h in summary["history"]:
        p, mm = h["properties"], h["material"]
        hrows.append([h["iteration"], f"{mm['young_Pa'] / 1e9:.4g}", f"{mm['stiffness_ratio']:.4g}",
                      f"{mm['tensile_strength_Pa'] / 1e6:.4g}", f"{mm['cohesion_Pa'] / 1e6:.4g}",
                      f"{p['young_Pa'][0] / 1e9:.4g}", f"{p['poisson'][0]:.4f}",
                      f"{p['ucs_Pa'][0] / 1e6:.4g}", f"{p['tensile_strength_Pa'][0] / 1e6:.4g}",
                      f"{h['run_time_s']:.0f}"])
    page.table("Iterations: parameters and mean properties over the packings; run time: the "
               "LAMMPS run time summed up to that iteration",
               ["it", "E_c [GPa]", "ks/kn", "sigma_t [MPa]", "c [MPa]", "E [GPa]", "nu",
                "UCS [MPa]", "T [MPa]", "run time [s]"], hrows, "history.csv")
    page.text(
        f"{summary['iterations']} iteration(s), "
        + ("converged (E, nu, UCS, T within tolerance)" if summary["converged"]
           else "NOT converged within max_iterations: the calibrated point is the iterate "
           f"nearest the targets, iteration {summary['final_iteration']} (largest |error| / "
           "tolerance smallest); the compressive peak of these 270-particle specimens on bpm "
           "jumps by ~10 % between nearby parameter points (seed 1: c/sigma_t 1.78 -> 421 MPa, "
           "1.79 -> 507 MPa), a noise of the mean over 3 packings larger than the 3 % "
           "tolerance, which the Broyden steps then chase") + "; wall time "
        f"of the optimisation {summary['runs_span_s']:.0f} s from its first LAMMPS run's start to "
        f"its last run's end ({summary['runs_first_started']} to "
        f"{summary['runs_last_finished']}), the bends {summary['bend_run_s']:.0f} s of runs; "
        f"LAMMPS run time summed over the evaluated tests {summary['lammps_run_s']:.0f} s "
        f"(this call: "
        f"{summary['wall_time_s']:.0f} s, {summary['evaluations_computed']} runs computed, "
        f"{summary['evaluations_reused']} reused from results/{summary['study']}/). Start: "
        "tbc.json with c/sigma_t = 1.5; initial Jacobian the YADE harness's with "
        "d ln UCS/d ln(c/sigma_t) = 2.4 and d ln T/d ln(c/sigma_t) = 0.08 from a seed-1 sweep "
        "(lammps_inputs/calibrate_bpm.py). Why the engines' bond strengths differ: bpm breaks "
        "a bond at Fr/Fcr + |Fs|/Fcs = 1, so under compression its shear strength rises with a "
        "friction coefficient c/sigma_t where YADE's rises with tan 30 deg, and its bond "
        "moments are not capped; the same UCS needs a much lower c/sigma_t.")
    return page.write()


# ------------------------------------------------------------------ CLI
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m lammps_inputs.calibrate_bpm",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the harness's quick specimens")
    ap.add_argument("--no-bend", action="store_true", help="skip the notched bends (K)")
    ap.add_argument("--no-yade", action="store_true",
                    help="do not run missing YADE reference tests (report what is cached)")
    ap.add_argument("--max-iterations", type=int, default=None)
    ap.add_argument("--results", default="results")
    ap.add_argument("--reports", default="reports")
    ap.add_argument("--params-dir", default=None,
                    help="folder of the parameter file (default results/<study>/)")
    a = ap.parse_args(argv)
    over = {"max_iterations": a.max_iterations} if a.max_iterations else {}
    cfg = lammps_config(quick=a.quick, **over)
    s = calibrate(cfg, results_root=a.results, reports_root=a.reports, params_dir=a.params_dir,
                  bend=not a.no_bend, yade=not a.no_yade)
    return 0 if s["converged"] else 1


if __name__ == "__main__":
    sys.exit(main())
