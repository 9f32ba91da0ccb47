"""The calibration harness: tune the bond parameters to the SPEC §1 targets.

Flow of :func:`calibrate`:

1. **Optimise** (:mod:`calibration.optimiser`, Broyden in log space): each
   iteration evaluates uniaxial compression (E, ν, UCS) and tension (T) on every
   packing seed in parallel worker processes, takes the means over the packings
   and updates (E_c, ks/kn, σ_t, c/σ_t).  The bonding range f and the friction
   angle stay at the values chosen by the law comparison.  It stops when E, ν,
   UCS and T are all within tolerance, at ``max_iterations``, or when the only
   residual left is one that its parameter cannot reduce (pinned at a bound).
   If UCS cannot be reached with T on target (the strength ratio the law can
   give is below 510/22.3 ≈ 23), the UCS equation is dropped and T is matched:
   tensile bond failure is what the cutting and indentation scenes resolve.
2. **Verify** at the final point: the notched three-point bend on every seed
   (K_Ic, measured and reported, not tuned: issue #23), the quasi-static check
   (every test on the ``rate_seeds`` packings, >= 5, at the calibration rate and at
   half of it: the change of the mean peak must lie within two standard errors of that
   mean, and the rate effect paired by packing is reported beside it,
   :mod:`calibration.quasi_static`), and the particle-size sensitivity
   (every test with a coarser radius, specimen scaled with it).
3. **Write** ``calibration/params/<name>.json`` and the report
   ``reports/calibration/index.html`` (:mod:`calibration.report`).

Every evaluation is a run folder under ``results/<study>/`` (the cache): a
re-run reuses finished points, an interrupted point is archived and redone,
and the deterministic optimiser replays the cached iterations, so an
interrupted calibration resumes where it stopped.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tbc_analysis.post import stats
from tbcrun.config import Config, ConfigError, param, replace, to_dict
from tbcrun.runs import RunFolder, RunSpec
from tbcrun.study import Progress, run_specs
from yade_scripts.bonded_material import MaterialConfig
from yade_scripts.three_point_bend import BendConfig, toughness_bound_Pa_sqrt_m
from yade_scripts.uniaxial_compression import CompressionConfig
from yade_scripts.uniaxial_tension import TensionConfig

from .evaluate import evaluate
from .optimiser import PARAM_NAMES, RESIDUAL_NAMES, Broyden
from .quasi_static import MIN_PACKINGS, quasi_static_check
from .params import (Achieved, AchievedProperty, CalibratedParams, SpecimenSizes,
                     write_params)
from .targets import TARGET, TARGETS, TUNED

REPO_ROOT = Path(__file__).resolve().parents[1]

#: start of the optimisation, from the law comparison and sweeps (calibration/README.md):
#: CohFrict with bond moments, bonding range f = 1.6 (bonds at their initial distance);
#: the SPEC §1 starting values (bond modulus 20 GPa, strengths 150/75 MPa) are far off
#: here (E ~ 15 GPa, T ~ 110 MPa), so the start is the measured point nearest the targets.
#: Bond moments are capped at eta R |Fn| (eta = 1): with unlimited elastic moments a
#: notched beam of 3 particles across its ligament never failed (load rising after the
#: first cracks); with the cap it fails, and UCS/T stays the same (35.6 vs 35.9).
START = MaterialConfig(law="cohfrict", young_Pa=54e9, stiffness_ratio=0.28,
                       tensile_strength_Pa=30e6, cohesion_Pa=170e6, friction_deg=30.0,
                       bonding_range=1.6, moment_stiffness_ratio=2.0, rolling_strength=1.0)


@dataclass(frozen=True)
class CalibrationConfig(Config):
    """Settings of one calibration (``python -m calibration run``)."""

    name: str = param("tbc", doc="parameter set name (calibration/params/<name>.json)")
    start: MaterialConfig = param(START, doc="starting bond parameters (law, range fixed)")
    seeds: tuple[int, ...] = param((1, 2, 3), doc="packing seeds (independent packings)", ge=0)
    uniaxial_width_m: float = param(60e-6, unit="m", doc="uniaxial specimen width", gt=0.0)
    bend_height_m: float = param(60e-6, unit="m", doc="SENB beam height W", gt=0.0)
    bend_thickness_m: float = param(20e-6, unit="m", doc="SENB beam thickness B", gt=0.0)
    steps_compression: int = param(5000, doc="time steps to the compressive peak", ge=100)
    steps_tension: int = param(4000, doc="time steps to the tensile peak", ge=100)
    steps_bend: int = param(64000, doc="time steps to the bending peak (the slender beam's "
                            "first bending period is ~3000 steps: measured on W = 60 um, the "
                            "peak load moved -12.6 % from 16000 to 32000 steps, -2.5 % from "
                            "32000 to 64000)", ge=100)
    max_iterations: int = param(10, doc="optimiser iterations at most", ge=1, le=50)
    max_cohesion_ratio: float = param(30.0, doc="upper bound of c/sigma_t", gt=1.0)
    coarse_radius_m: float = param(10e-6, unit="m", doc="coarser radius for the size check",
                                   gt=0.0)
    rate_check: bool = param(True, doc="run the half-rate (quasi-static) check")
    rate_seeds: tuple[int, ...] = param((1, 2, 3, 4, 5), doc="packings of the quasi-static check "
                                        "(each test at the calibration rate and at half of it; "
                                        f"at least {MIN_PACKINGS})", ge=0)
    size_check: bool = param(True, doc="run the coarser-particle check")
    quick: bool = param(False, doc="quick mode (small specimens, for tests and demos)")

    def validate(self) -> None:
        if not self.seeds:
            raise ConfigError("CalibrationConfig.seeds: give at least one packing seed")
        if len(set(self.seeds)) != len(self.seeds):
            raise ConfigError(f"CalibrationConfig.seeds = {self.seeds}: seeds must differ")
        if self.rate_check and (len(set(self.rate_seeds)) != len(self.rate_seeds)
                                or len(self.rate_seeds) < MIN_PACKINGS):
            raise ConfigError(f"CalibrationConfig.rate_seeds = {self.rate_seeds}: the quasi-static "
                              f"check needs at least {MIN_PACKINGS} distinct packings (issue #23: "
                              "the mean over packings, judged by its standard error)")
        if any(c in self.name for c in "/\\ "):
            raise ConfigError(f"CalibrationConfig.name = {self.name!r}: no slashes or spaces")

    @property
    def study(self) -> str:
        return "calibration-quick" if self.quick else "calibration"


#: quick mode: small specimens, few steps, two iterations (tests, demo)
QUICK = dict(name="tbc-quick", seeds=(1, 2, 3), uniaxial_width_m=40e-6, bend_height_m=60e-6,
             bend_thickness_m=20e-6, steps_compression=2500, steps_tension=2500,
             steps_bend=6000, max_iterations=2, quick=True)


def quick_config(**over: Any) -> CalibrationConfig:
    """The quick configuration, with ``over`` applied."""
    from tbcrun.config import from_mapping

    return from_mapping(CalibrationConfig,  # type: ignore[return-value]
                        {**to_dict(CalibrationConfig()), **QUICK, **over})


# ------------------------------------------------------------------ parameters
def _kept_size_effect(name: str, material: MaterialConfig, params_dir=None):
    """The size study's block of the parameter file being replaced, where that file holds the
    same material (the size effect was measured on it); a fresh block otherwise."""
    from .params import SizeEffect, load_params

    path = (Path(params_dir) / f"{name}.json") if params_dir else name
    try:
        old = load_params(path)
    except ConfigError:
        return SizeEffect()
    return old.size_effect if to_dict(old.material) == to_dict(material) else SizeEffect()


def to_vector(m: MaterialConfig) -> np.ndarray:
    return np.log([m.young_Pa, m.stiffness_ratio, m.tensile_strength_Pa,
                   m.cohesion_Pa / m.tensile_strength_Pa])


def from_vector(x: np.ndarray, base: MaterialConfig) -> MaterialConfig:
    """Material at log-vector ``x``, values rounded to 4 significant digits (stable hashes)."""
    E, a, st, cr = (float(f"{v:.4g}") for v in np.exp(x))
    return replace(base, young_Pa=E, stiffness_ratio=a, tensile_strength_Pa=st,
                   cohesion_Pa=float(f"{st * cr:.4g}"))


def bounds(cfg: CalibrationConfig) -> tuple[np.ndarray, np.ndarray]:
    lo = np.log([1e9, 0.02, 1e6, 1.0])
    hi = np.log([1e12, 3.0, 1e10, cfg.max_cohesion_ratio])
    return lo, hi


# ------------------------------------------------------------------ specs
def _scaled(cfg: CalibrationConfig, m: MaterialConfig) -> float:
    """Specimen scale factor: specimens grow with the particle radius."""
    return m.radius_m / 5e-6


def compression_spec(cfg: CalibrationConfig, m: MaterialConfig, seed: int, rate_factor: float = 1.0,
                     tag: str = "") -> RunSpec:
    c = CompressionConfig(material=m, width_m=cfg.uniaxial_width_m * _scaled(cfg, m),
                          packing_seed=seed,
                          steps_to_peak=int(round(cfg.steps_compression * rate_factor)))
    return RunSpec(f"compression{tag}-s{seed}", c, seed=seed)


def tension_spec(cfg: CalibrationConfig, m: MaterialConfig, seed: int, rate_factor: float = 1.0,
                 tag: str = "") -> RunSpec:
    c = TensionConfig(material=m, width_m=cfg.uniaxial_width_m * _scaled(cfg, m),
                      packing_seed=seed, steps_to_peak=int(round(cfg.steps_tension * rate_factor)))
    return RunSpec(f"tension{tag}-s{seed}", c, seed=seed)


def bend_spec(cfg: CalibrationConfig, m: MaterialConfig, seed: int, rate_factor: float = 1.0,
              tag: str = "") -> RunSpec:
    k = _scaled(cfg, m)
    c = BendConfig(material=m, height_m=cfg.bend_height_m * k,
                   thickness_m=cfg.bend_thickness_m * k, packing_seed=seed,
                   steps_to_peak=int(round(cfg.steps_bend * rate_factor)))
    return RunSpec(f"bend{tag}-s{seed}", c, seed=seed)


# ------------------------------------------------------------------ execution
class Runner:
    """Runs batches of specs in parallel processes, reusing finished run folders.

    ``execute``: the function that runs one virtual test in its run folder (default: YADE's
    :func:`calibration.evaluate.evaluate`; the LAMMPS calibration passes its own)."""

    def __init__(self, study: str, results_root: Path, executor: str = "processes",
                 workers: int | None = None, stream=None, execute=None, engine: str = ""):
        self.study, self.root = study, Path(results_root)
        self.execute = execute or evaluate
        self.engine = engine   # prefixes the failure message ("LAMMPS ")
        self.executor = executor
        self.workers = workers or max(1, min(2, os.cpu_count() or 1))
        self.stream = stream or sys.stderr
        self.computed = self.reused = 0

    def folder(self, spec: RunSpec) -> RunFolder:
        return RunFolder(self.root, self.study, spec)

    def run(self, specs: list[RunSpec]) -> list[dict[str, Any]]:
        """Metrics of every spec (in order); raises if a run failed."""
        uniq = {s.run_id for s in specs}
        batch = run_specs(self.study, self.execute, specs, self.root, executor=self.executor,
                          workers=self.workers,
                          progress=Progress(self.study, len(uniq), self.stream))
        self.computed += batch.computed
        self.reused += len(batch.reused)
        if batch.errors:
            raise RuntimeError(f"{self.engine}virtual test(s) failed: " + "; ".join(
                f"{k}: {v}" for k, v in batch.errors.items()))
        return [self.folder(s).metrics() for s in specs]


# ------------------------------------------------------------------ statistics
def mean_sd(values: list[float]) -> tuple[float, float]:
    """Mean and sample standard deviation over packings (:func:`tbc_analysis.post.mean_sd`); a
    failed packing (NaN) makes them NaN."""
    return stats.mean_sd(values, drop_nonfinite=False)[:2]


def uniaxial_properties(comp: list[dict], tens: list[dict]) -> dict[str, tuple[float, float]]:
    """Mean ± sd over packings of E, ν (compression), UCS, T."""
    return {
        "young_Pa": mean_sd([c["young_Pa"] for c in comp]),
        "poisson": mean_sd([c["poisson"] for c in comp]),
        "ucs_Pa": mean_sd([c["peak_stress_Pa"] for c in comp]),
        "tensile_strength_Pa": mean_sd([t["peak_stress_Pa"] for t in tens]),
    }


def residual(props: dict[str, tuple[float, float]]) -> np.ndarray:
    return np.array([math.log(props[k][0] / TARGET[k].value) for k in RESIDUAL_NAMES])


def within(props: dict[str, tuple[float, float]], keys=RESIDUAL_NAMES) -> dict[str, bool]:
    return {k: TARGET[k].within(props[k][0]) for k in keys}


# ------------------------------------------------------------------ main entry
def evaluate_iterate(cfg: CalibrationConfig, runner: Runner, m: MaterialConfig, k: int,
                     t0: float, stream) -> tuple[dict, np.ndarray, dict, dict[str, Any]]:
    """Iteration ``k`` of an optimiser (this harness, or another engine's with its own
    ``runner``): compression and tension of ``m`` on every packing seed; returns the mean ±
    sd properties, the residual, the within-tolerance flags and the history record, and
    prints the iteration's errors."""
    specs = ([compression_spec(cfg, m, s) for s in cfg.seeds]
             + [tension_spec(cfg, m, s) for s in cfg.seeds])
    out = runner.run(specs)
    n = len(cfg.seeds)
    props = uniaxial_properties(out[:n], out[n:])
    r = residual(props)
    ok = within(props)
    rec = {"iteration": k, "material": to_dict(m),
           "properties": {kk: list(v) for kk, v in props.items()},
           "within": ok, "residual": r.tolist(),
           "ratio_ucs_t": props["ucs_Pa"][0] / props["tensile_strength_Pa"][0],
           "elapsed_s": time.perf_counter() - t0, "run_ids": [sp.run_id for sp in specs]}
    print(f"[{runner.study}] iteration {k}: " + ", ".join(
        f"{kk} {TARGET[kk].error_text(props[kk][0])}" for kk in RESIDUAL_NAMES)
        + f", UCS/T {rec['ratio_ucs_t']:.1f}", file=stream, flush=True)
    return props, r, ok, rec


def calibrate(cfg: CalibrationConfig, *, results_root: str | Path = "results",
              reports_root: str | Path = "reports", params_dir: str | Path | None = None,
              executor: str = "processes", workers: int | None = None,
              stream=None) -> dict[str, Any]:
    """Run (or resume) the calibration; returns a summary (also in the report)."""
    stream = stream or sys.stderr
    t0 = time.perf_counter()
    runner = Runner(cfg.study, Path(results_root), executor, workers, stream)
    lo, hi = bounds(cfg)
    opt = Broyden(to_vector(cfg.start), lo, hi)
    history: list[dict[str, Any]] = []
    dropped_ucs = False
    m = cfg.start
    for k in range(cfg.max_iterations):
        m = from_vector(opt.x, cfg.start)
        props, r, ok, rec = evaluate_iterate(cfg, runner, m, k, t0, stream)
        history.append(rec)
        tuned = [kk for kk in RESIDUAL_NAMES if not (dropped_ucs and kk == "ucs_Pa")]
        if all(ok[kk] for kk in tuned):
            break
        # UCS out of reach: c/σ_t at its bound and UCS still too low -> match T instead
        if (not dropped_ucs and r[3] < -math.log(1 + TARGET["ucs_Pa"].tol)
                and np.isclose(opt.x[3], hi[3])):
            dropped_ucs = True
            print(f"[{cfg.study}] UCS cannot reach its target with T on target at c/sigma_t = "
                  f"{cfg.max_cohesion_ratio:g}: matching E, nu, T and reporting UCS",
                  file=stream, flush=True)
        if dropped_ucs:
            r = r.copy()
            r[3] = 0.0
            opt.J[3, :] = 0.0
            opt.J[3, 3] = 1.0
        opt.update(r)
    final = m
    # ---------------------------------------------------------------- verification
    ver = verification_specs(cfg, final)
    half, coarse = ver["halfrate"], ver["coarse"]
    res = dict(zip([sp.run_id for sp in ver["all"]], runner.run(ver["all"])))
    bends = [res[sp.run_id] for sp in ver["bend"]]
    comp = runner.run(ver["compression"])
    tens = runner.run(ver["tension"])
    props = uniaxial_properties(comp, tens)
    props["toughness_Pa_sqrt_m"] = mean_sd([b["toughness_Pa_sqrt_m"] for b in bends])
    rate = {}
    if half:
        peak = {"compression": "peak_stress_Pa", "tension": "peak_stress_Pa", "bend": "peak_load_N"}
        for kind, key in peak.items():
            full_p = [res[sp.run_id][key] for sp in ver["fullrate"][kind]]
            half_p = [res[sp.run_id][key] for sp in half[kind]]
            chk = quasi_static_check(full_p, half_p)
            rate[kind] = {"seeds": list(cfg.rate_seeds), "quantity": key, "peaks_full": full_p,
                          "peaks_half": half_p, "n": chk.n, "mean_full": chk.mean_full,
                          "mean_half": chk.mean_half, "mean_difference": chk.mean_difference,
                          "se_difference": chk.se_difference, "relative_change":
                          chk.relative_change, "z": chk.z, "se_mean_full": chk.se_mean_full,
                          "z_mean": chk.z_mean, "passed": chk.passed,
                          "resolved": chk.resolved}
    size = {}
    if coarse:
        cc, ct, cb = (res[coarse[k].run_id] for k in ("compression", "tension", "bend"))
        size = {"radius_m": (final.radius_m, cfg.coarse_radius_m),
                "young_Pa": (comp[0]["young_Pa"], cc["young_Pa"]),
                "poisson": (comp[0]["poisson"], cc["poisson"]),
                "ucs_Pa": (comp[0]["peak_stress_Pa"], cc["peak_stress_Pa"]),
                "tensile_strength_Pa": (tens[0]["peak_stress_Pa"], ct["peak_stress_Pa"]),
                "toughness_Pa_sqrt_m": (bends[0]["toughness_Pa_sqrt_m"],
                                        cb["toughness_Pa_sqrt_m"])}
    wall = time.perf_counter() - t0
    rerun_s = None
    prev = Path(results_root, cfg.study, "summary.json")
    if runner.computed == 0 and prev.is_file():
        # everything came from the cache: the wall time of the calibration is that of the
        # run that computed it (recorded in its summary), this one only re-reported
        try:
            old = json.loads(prev.read_text())
            if old.get("properties") and old.get("wall_time_s"):
                rerun_s, wall = wall, float(old.get("wall_time_s"))
                old_h = old.get("history") or []
                if len(old_h) == len(history):
                    for h, o in zip(history, old_h):
                        h["elapsed_s"] = o.get("elapsed_s", h["elapsed_s"])
        except (json.JSONDecodeError, OSError, TypeError, ValueError):
            pass
    notes = miss_reasons(cfg, props, dropped_ucs, bends)
    achieved = Achieved(**{
        t.key: AchievedProperty(target=t.value, mean=props[t.key][0], sd=props[t.key][1],
                                n=len(cfg.seeds), error=t.error(props[t.key][0]),
                                within_tolerance=t.within(props[t.key][0]),
                                note=notes.get(t.key, ""))
        for t in TARGETS})
    params = CalibratedParams(
        name=cfg.name, material=final, achieved=achieved, packing_seeds=tuple(cfg.seeds),
        specimen=SpecimenSizes(uniaxial_width_m=cfg.uniaxial_width_m,
                               bend_height_m=cfg.bend_height_m,
                               bend_thickness_m=cfg.bend_thickness_m),
        yade_version=yade_version(), quick=cfg.quick,
        all_targets_met=all(getattr(achieved, t.key).within_tolerance for t in TUNED),
        wall_time_s=round(wall, 1),
        created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        size_effect=_kept_size_effect(cfg.name, final, params_dir))
    ppath = write_params(params, (Path(params_dir) / f"{cfg.name}.json") if params_dir else None)
    summary = {"config": to_dict(cfg), "history": history, "properties": props,
               "rate_check": rate, "size_check": size, "dropped_ucs": dropped_ucs,
               "wall_time_s": wall, "rerun_wall_s": rerun_s, "params_file": str(ppath),
               "notes": notes, "cpu_s": sum(float((runner.folder(sp).meta or {}).get(
                   "wall_time_s") or 0.0) for sp in _all_specs(cfg, history, final)),
               "evaluations_computed": runner.computed, "evaluations_reused": runner.reused,
               "study": cfg.study, "results_root": str(results_root),
               "final_specs": {**{k: [sp.run_id for sp in ver[k]]
                                  for k in ("compression", "tension", "bend")},
                               "halfrate": {k: [sp.run_id for sp in v] for k, v in half.items()},
                               "fullrate": {k: [sp.run_id for sp in v]
                                            for k, v in ver["fullrate"].items()}}}
    Path(results_root, cfg.study).mkdir(parents=True, exist_ok=True)
    Path(results_root, cfg.study, "summary.json").write_text(
        json.dumps(summary, indent=2, default=float))
    from .report import write_report

    summary["report"] = str(write_report(summary, params, reports_root))
    print(f"[{cfg.study}] done in {wall:.0f} s: {ppath}, report {summary['report']}",
          file=stream, flush=True)
    return summary


def verification_specs(cfg: CalibrationConfig, final: MaterialConfig) -> dict[str, Any]:
    """The runs at the calibrated point ``final``.

    ``compression``, ``tension``, ``bend``: one per packing seed; ``fullrate`` and
    ``halfrate``: {test: [spec per rate seed]} at the calibration rate and at half of it;
    ``coarse``: {test: spec} on the first seed (empty when a check is off); ``all``: the
    bends and both checks, the batch run after the optimisation.
    """
    s1 = cfg.seeds[0]
    out: dict[str, Any] = {
        "compression": [compression_spec(cfg, final, s) for s in cfg.seeds],
        "tension": [tension_spec(cfg, final, s) for s in cfg.seeds],
        "bend": [bend_spec(cfg, final, s) for s in cfg.seeds],
        "fullrate": {}, "halfrate": {}, "coarse": {}}
    if cfg.rate_check:
        makers = {"compression": compression_spec, "tension": tension_spec, "bend": bend_spec}
        # the same packings at both rates (a paired check); the calibration seeds among them
        # are the runs above, reused by identity
        out["fullrate"] = {k: [f(cfg, final, s) for s in cfg.rate_seeds] for k, f in makers.items()}
        out["halfrate"] = {k: [f(cfg, final, s, 2.0, "-halfrate") for s in cfg.rate_seeds]
                           for k, f in makers.items()}
    if cfg.size_check:
        coarse = replace(final, radius_m=cfg.coarse_radius_m)
        out["coarse"] = {"compression": compression_spec(cfg, coarse, s1, tag="-coarse"),
                         "tension": tension_spec(cfg, coarse, s1, tag="-coarse"),
                         "bend": bend_spec(cfg, coarse, s1, tag="-coarse")}
    out["all"] = (out["bend"] + [sp for k in ("fullrate", "halfrate") for v in out[k].values()
                                 for sp in v] + list(out["coarse"].values()))
    return out


def _all_specs(cfg: CalibrationConfig, history: list[dict[str, Any]],
               final: MaterialConfig) -> list[RunSpec]:
    """Every spec this calibration evaluated (for the summed run time)."""
    from tbcrun.config import from_mapping

    specs = {}
    for h in history:
        m = from_mapping(MaterialConfig, h["material"])
        for s in cfg.seeds:
            for sp in (compression_spec(cfg, m, s), tension_spec(cfg, m, s)):
                specs[sp.run_id] = sp
    for sp in verification_specs(cfg, final)["all"]:
        specs[sp.run_id] = sp
    return list(specs.values())


def miss_reasons(cfg: CalibrationConfig, props: dict[str, tuple[float, float]],
                 dropped_ucs: bool, bends: list[dict] | None = None) -> dict[str, str]:
    """Why each missed target is missed (empty for targets that are met)."""
    notes = {}
    T = props["tensile_strength_Pa"][0]
    ratio = props["ucs_Pa"][0] / T
    if not TARGET["ucs_Pa"].within(props["ucs_Pa"][0]):
        notes["ucs_Pa"] = (
            f"UCS/T reached {ratio:.1f}, the target needs {510 / 22.3:.1f}: "
            + ("with c/sigma_t at its bound the law gives no higher ratio, so T was matched "
               "and UCS is low" if dropped_ucs else "not converged within the iterations"))
    K = props["toughness_Pa_sqrt_m"][0]
    Kt = TARGET["toughness_Pa_sqrt_m"].value
    if not TARGET["toughness_Pa_sqrt_m"].within(K):
        W = cfg.bend_height_m
        bound = toughness_bound_Pa_sqrt_m(T, W)
        need_classical = (Kt / bound) ** 2 * W
        need_measured = (Kt / K) ** 2 * W if K > 0 else float("inf")
        notes["toughness_Pa_sqrt_m"] = (
            f"K_Ic is not a free parameter once T is matched. A notched beam of height W = "
            f"{W * 1e6:.0f} um and tensile strength T = {T / 1e6:.1f} MPa holds at most "
            f"1.33 T sqrt(W) = {bound / 1e6:.3f} MPa m^0.5 in a classical continuum (fully "
            f"plastic tensile ligament); the DEM beam gave {K / 1e6:.3f} "
            f"({K / bound:.2f} x that limit"
            + (": the bond moments carry couple stresses at this resolution" if K > bound
               else "") + "). K grows as sqrt(W) at a "
            f"fixed material, so 2.05 MPa m^0.5 needs W of {need_measured * 1e3:.1f} mm "
            f"(measured scaling) to {need_classical * 1e3:.1f} mm (classical limit): "
            f"{need_measured / (2 * 5e-6):.0f}+ particle diameters across the beam, millions "
            "of particles even as a thin slab")
    for key in ("young_Pa", "poisson", "tensile_strength_Pa"):
        if not TARGET[key].within(props[key][0]):
            notes[key] = "not converged within the iterations (see the optimisation history)"
    return notes


def yade_version() -> str:
    try:
        from tbcrun.provenance import versions

        v = versions()
        for key in ("yade", "yade_package", "yade_version"):
            if v.get(key):
                return str(v[key])
    except Exception:  # pragma: no cover
        pass
    try:
        import yade.config

        return str(yade.config.version)
    except Exception:  # pragma: no cover
        return "unknown"
