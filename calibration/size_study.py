"""Size study of the calibrated bonded material (issue #23): toughness and strength vs size.

``python -m calibration size [--quick] [--estimate] [KEY=VALUE ...]`` (``make calibrate-size``).

The same bond parameters (``calibration/params/<params>.json``) in specimens of
three sizes or more, each on several packings:

* notched three-point bend (SENB, a/W = 1/2, S = 4W, thickness b fixed) at beam
  heights W = 60, 120, 240 µm: peak load P, K = P S/(b W^1.5) f(a/W) (ASTM E399),
  nominal strength σ_N = 3 P S/(2 b W²), and the RILEM TC 50 work of fracture
  G_F = ∫P dδ / (b (W − a)) of each load–deflection record;
* Bažant's size-effect law σ_N = B f_t / sqrt(1 + W/D0) fitted to every (W, σ_N)
  (:func:`tbc_analysis.analytic.fit_size_effect`), giving K_∞ = sqrt(g/A) and
  G_f = g/(E A) with their standard errors;
* uniaxial compression and tension at widths 60, 120, 180 µm: E, ν, UCS, T.  180, not 240:
  the largest width that fits the issue's 2-hour budget beside the 240 µm beam (measured
  cost per run at 240 µm, 2026-12-18: compression 82 min, tension 50 min on one core, 2.2
  core-hours of the design's 4.2; at 180 µm about 21 and 13 min by the same cost model; on
  the AVX2-only EPYC, 2026-12-24, 32.7 and 16.5 min, the whole design 4.7 core-hours, the 240
  µm bend alone 155 min, a model that priced every beam with the 60 µm beam's long tail;
  measured whole there 2026-12-25: 72 min 35 s on two workers: calibration/README.md §8);
  ``widths_m=[60e-6,120e-6,240e-6]`` runs them.

Next to them the classical bound of the notched beam, K ≤ 1.33 T sqrt(W) (fully
plastic tensile ligament, :func:`yade_scripts.three_point_bend.toughness_bound_Pa_sqrt_m`)
and the SPEC target 2.05 MPa m^0.5.  The time to the peak (steps) grows in
proportion to the specimen size: the first bending period of geometrically similar
beams at a fixed particle size, in time steps, grows as W.

Every test is a run folder under ``results/<study>/`` (:class:`calibration.harness.Runner`,
i.e. :func:`tbcrun.study.run_specs`), so an interrupted study resumes from its cached
runs, and an interrupted run from its last checkpoint (``TBC_CHECKPOINT_EVERY_S``,
:mod:`calibration.evaluate`); a whole study writes its numbers into the parameter file's
``size_effect`` block (:func:`record_in_params`).  ``--estimate`` runs one shortened run per test and size (seed 1, a fraction of
the steps) and extrapolates the wall time of the full design from it.
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tbc_analysis.post import stats
from tbcrun.config import Config, ConfigError, from_mapping, param, to_dict
from tbcrun.runs import RunSpec
from yade_scripts.params_file import load_params
from yade_scripts.three_point_bend import BendConfig, toughness_bound_Pa_sqrt_m
from yade_scripts.uniaxial_compression import CompressionConfig
from yade_scripts.uniaxial_tension import TensionConfig

#: SPEC §1 toughness target [Pa m^0.5]
TARGET_TOUGHNESS_Pa_sqrt_m = 2.05e6


@dataclass(frozen=True)
class SizeStudyConfig(Config):
    """Settings of the size study (``python -m calibration size``)."""

    params: str = param("tbc", doc="parameter set calibration/params/<name>.json")
    heights_m: tuple[float, ...] = param((60e-6, 120e-6, 240e-6), unit="m",
                                         doc="SENB beam heights W", gt=0.0)
    widths_m: tuple[float, ...] = param((60e-6, 120e-6, 180e-6), unit="m",
                                        doc="uniaxial specimen widths (height 2 x width); the "
                                        "largest that fits the 2-hour budget (240 um: +1.6 "
                                        "core-hours, see the module docstring)", gt=0.0)
    seeds: tuple[int, ...] = param((1, 2, 3), doc="packing seeds at every size but the "
                                   "largest", ge=0)
    largest_seeds: int = param(1, doc="packings (the first seeds) at the largest height and "
                               "width, whose runs cost most (measured: ~1.5 h each on one "
                               "core); 0: all seeds", ge=0)
    bend_thickness_m: float = param(20e-6, unit="m", doc="SENB thickness b (the same at "
                                    "every height)", gt=0.0)
    notch_ratio: float = param(0.5, doc="a/W at every height", gt=0.0, lt=1.0)
    reference_size_m: float = param(60e-6, unit="m", doc="size at which the steps below apply "
                                    "(steps to the peak grow in proportion to the size)", gt=0.0)
    steps_bend: int = param(64000, doc="steps to the bending peak at the reference size "
                            "(the calibration's quasi-static value)", ge=100)
    steps_compression: int = param(5000, doc="steps to the compressive peak at the reference "
                                   "size", ge=100)
    steps_tension: int = param(4000, doc="steps to the tensile peak at the reference size",
                               ge=100)
    bend_stop_drop: float = param(0.2, doc="end a bend when the load falls below this share "
                                  "of its peak, or at 2 % of W deflection (the work of fracture "
                                  "wants the whole tail)", gt=0.0, lt=1.0)
    bend_whole_tail: bool = param(True, doc="run each bend through its softening tail (to "
                                  "bend_stop_drop); False: the calibration's earlier stop "
                                  "(P < 0.8 P_max beyond 2.5 x the peak deflection)")
    largest_bend_whole_tail: bool = param(False, doc="the tallest beam too runs through its "
                                          "tail; False: it stops once its peak is confirmed, "
                                          "as in the calibration (its K and sigma_N are what the "
                                          "size-effect fit needs; its work of fracture is then a "
                                          "lower bound where its load has not fallen below "
                                          "bend_stop_drop by then; a beam that breaks through "
                                          "stops at the same step either way)")
    quick: bool = param(False, doc="quick mode (small sizes, few steps: tests and demos)")

    def validate(self) -> None:
        for key in ("heights_m", "widths_m", "seeds"):
            v = getattr(self, key)
            if len(set(v)) != len(v):
                raise ConfigError(f"SizeStudyConfig.{key} = {v}: values must differ")
        if len(self.heights_m) < 2:
            raise ConfigError(f"SizeStudyConfig.heights_m = {self.heights_m}: a size effect "
                              "needs at least two beam heights")
        if not self.seeds:
            raise ConfigError("SizeStudyConfig.seeds: give at least one packing seed")

    @property
    def study(self) -> str:
        return "calibration-size-quick" if self.quick else "calibration-size"


#: quick mode: three small beams and two uniaxial widths on one packing, few steps, the
#: bends stopped early (loading far from quasi-static: numbers for tests and demos only)
QUICK = dict(heights_m=(60e-6, 80e-6, 100e-6), widths_m=(40e-6, 60e-6), seeds=(1,),
             steps_bend=3000, steps_compression=1500, steps_tension=1500,
             bend_whole_tail=False, quick=True)


def size_config(quick: bool = False, **over: Any) -> SizeStudyConfig:
    """The (quick) configuration with ``over`` applied."""
    return from_mapping(SizeStudyConfig,  # type: ignore[return-value]
                        {**to_dict(SizeStudyConfig()), **(QUICK if quick else {}), **over})


def _steps(cfg: SizeStudyConfig, steps: int, size_m: float, fraction: float = 1.0) -> int:
    return max(100, int(round(steps * size_m / cfg.reference_size_m * fraction)))


def _um(x: float) -> str:
    return f"{x * 1e6:.0f}"


def design(cfg: SizeStudyConfig, fraction: float = 1.0, seeds: tuple[int, ...] | None = None
           ) -> dict[str, list[RunSpec]]:
    """Run specs by test: ``bend`` (every height and seed), ``compression``, ``tension``.

    ``fraction`` scales every number of steps (the cost estimate's shortened runs).
    ``RunSpec.cost`` ~ particles x steps, so the longest runs start first.
    """
    mat = load_params(cfg.params).material
    seeds = cfg.seeds if seeds is None else seeds

    def seeds_at(size: float, sizes: tuple[float, ...]) -> tuple[int, ...]:
        if size == max(sizes) and cfg.largest_seeds:
            return seeds[:cfg.largest_seeds]
        return seeds

    tag = "" if fraction == 1.0 else f"-probe{fraction:g}"
    ref = cfg.reference_size_m
    out: dict[str, list[RunSpec]] = {"bend": [], "compression": [], "tension": []}
    for W in cfg.heights_m:
        for s in seeds_at(W, cfg.heights_m):
            c = BendConfig(material=mat, height_m=W, thickness_m=cfg.bend_thickness_m,
                           notch_ratio=cfg.notch_ratio, packing_seed=s,
                           steps_to_peak=_steps(cfg, cfg.steps_bend, W, fraction),
                           stop_drop=cfg.bend_stop_drop,
                           whole_tail=cfg.bend_whole_tail and (
                               cfg.largest_bend_whole_tail or W != max(cfg.heights_m)))
            out["bend"].append(RunSpec(f"bend-W{_um(W)}um{tag}-s{s}", c, seed=s,
                                       cost=(W / ref) ** 3 * cfg.steps_bend / 5000 * fraction))
    for w in cfg.widths_m:
        for s in seeds_at(w, cfg.widths_m):
            cc = CompressionConfig(material=mat, width_m=w, packing_seed=s,
                                   steps_to_peak=_steps(cfg, cfg.steps_compression, w, fraction))
            ct = TensionConfig(material=mat, width_m=w, packing_seed=s,
                               steps_to_peak=_steps(cfg, cfg.steps_tension, w, fraction))
            k = (w / ref) ** 4 * fraction
            out["compression"].append(RunSpec(f"compression-w{_um(w)}um{tag}-s{s}", cc, seed=s,
                                              cost=k * cfg.steps_compression / 5000))
            out["tension"].append(RunSpec(f"tension-w{_um(w)}um{tag}-s{s}", ct, seed=s,
                                          cost=k * cfg.steps_tension / 5000))
    return out


# ------------------------------------------------------------------ analysis
def _mean_sd(values) -> tuple[float, float]:
    """Mean and sample sd over packings; a failed packing (NaN) makes them NaN."""
    return stats.mean_sd(values, drop_nonfinite=False)[:2]


def analyse(cfg: SizeStudyConfig, bends: list[dict[str, Any]], uniaxial: list[dict[str, Any]],
            calibrated_T_Pa: float, calibrated_E_Pa: float) -> dict[str, Any]:
    """Size table, Bažant fit, work of fracture and the toughness verdict.

    ``bends``: per run {height_m, seed, peak_load_N, toughness_Pa_sqrt_m, deflection_m,
    load_N} (the load–deflection record as arrays); ``uniaxial``: per run {width_m,
    seed, young_Pa, poisson, ucs_Pa, tensile_strength_Pa}.  Pure: no YADE, no files.
    """
    from tbc_analysis.analytic import (fit_size_effect, senb_nominal_strength,
                                       senb_size_effect_g, work_of_fracture)

    a_w = cfg.notch_ratio
    b = cfg.bend_thickness_m
    points, curves = [], []
    for r in bends:
        W = float(r["height_m"])
        wof = work_of_fracture(r["deflection_m"], r["load_N"], b, W, a_w * W)
        # the record as sigma_N against deflection / W, thinned to <= 300 points (the figure)
        d, P = np.asarray(r["deflection_m"], float), np.asarray(r["load_N"], float)
        keep = np.unique(np.linspace(0, len(d) - 1, min(len(d), 300)).astype(int)) if len(d) else []
        curves.append({"height_m": W, "seed": int(r["seed"]),
                       "deflection_over_W": (d[keep] / W).tolist(),
                       "nominal_stress_Pa": [senb_nominal_strength(max(float(x), 0.0), 4.0 * W,
                                                                   b, W) for x in P[keep]]})
        points.append({"height_m": W, "seed": int(r["seed"]), "peak_load_N": r["peak_load_N"],
                       "toughness_Pa_sqrt_m": r["toughness_Pa_sqrt_m"],
                       "nominal_strength_Pa": senb_nominal_strength(r["peak_load_N"], 4.0 * W,
                                                                    b, W),
                       "work_of_fracture_J_m2": wof.fracture_energy_J_m2,
                       "final_load_fraction": wof.final_load_fraction})
    # uniaxial properties by width; E for G_f from the largest specimen measured
    uni = {}
    for w in sorted({float(u["width_m"]) for u in uniaxial}):
        rows = [u for u in uniaxial if float(u["width_m"]) == w]
        uni[w] = {k: _mean_sd([u[k] for u in rows]) for k in
                  ("young_Pa", "poisson", "ucs_Pa", "tensile_strength_Pa")}
        uni[w]["n"] = len(rows)
    E_fit = uni[max(uni)]["young_Pa"][0] if uni else calibrated_E_Pa
    g = senb_size_effect_g(a_w)
    fit = fit_size_effect([p["height_m"] for p in points],
                          [p["nominal_strength_Pa"] for p in points], g=g, young_Pa=E_fit)
    table = []
    for W in sorted({p["height_m"] for p in points}):
        rows = [p for p in points if p["height_m"] == W]
        T_here = uni[W]["tensile_strength_Pa"][0] if W in uni else math.nan
        table.append({
            "height_m": W, "n": len(rows),
            **{k: _mean_sd([p[k] for p in rows]) for k in
               ("peak_load_N", "nominal_strength_Pa", "toughness_Pa_sqrt_m",
                "work_of_fracture_J_m2", "final_load_fraction")},
            "fit_strength_Pa": fit.strength_Pa(W), "fit_toughness_Pa_sqrt_m":
                fit.toughness_Pa_sqrt_m(W),
            "bound_calibrated_T_Pa_sqrt_m": toughness_bound_Pa_sqrt_m(calibrated_T_Pa, W, a_w),
            "bound_measured_T_Pa_sqrt_m": (toughness_bound_Pa_sqrt_m(T_here, W, a_w)
                                           if math.isfinite(T_here) else math.nan)})
    fit_d = {"slope": fit.slope, "intercept": fit.intercept, "slope_se": fit.slope_se,
             "intercept_se": fit.intercept_se, "covariance": fit.covariance, "n": fit.n,
             "residual_rel_sd": fit.residual_rel_sd, "residual_rel_max": fit.residual_rel_max,
             "g": g, "young_Pa": E_fit, "resolved": fit.resolved, "bft_Pa": fit.bft_Pa,
             "bft_se_Pa": fit.bft_se_Pa, "d0_m": fit.d0_m, "d0_se_m": fit.d0_se_m,
             "k_inf_Pa_sqrt_m": fit.k_inf_Pa_sqrt_m, "k_inf_se_Pa_sqrt_m": fit.k_inf_se_Pa_sqrt_m,
             "fracture_energy_J_m2": fit.fracture_energy_J_m2,
             "fracture_energy_se_J_m2": fit.fracture_energy_se_J_m2}
    return {"points": points, "curves": curves, "table": table,
            "uniaxial": {str(k): v for k, v in uni.items()},
            "fit": fit_d, "calibrated_T_Pa": calibrated_T_Pa,
            "verdict": verdict(fit_d, calibrated_T_Pa, cfg.notch_ratio)}


def verdict(fit: dict[str, Any], T_Pa: float, notch_ratio: float = 0.5,
            radius_m: float = 5e-6, target: float = TARGET_TOUGHNESS_Pa_sqrt_m) -> str:
    """One sentence: can the model reach the target toughness at this particle size?"""
    # beam height at which the classical ligament bound reaches the target (K_bound ∝ sqrt(W))
    w_bound = (target / toughness_bound_Pa_sqrt_m(T_Pa, 1.0, notch_ratio)) ** 2
    Tm = f"T = {T_Pa / 1e6:.1f} MPa"
    if not fit["resolved"] and not fit["slope"] > 0:
        return (f"The fit resolves no size effect (strength does not fall with height over these "
                f"beams), so no K_inf is measured; the classical ligament bound with {Tm} "
                f"reaches 2.05 MPa m^0.5 only at W = {w_bound * 1e3:.1f} mm.")
    if not fit["resolved"]:
        # strength falls at least as fast as LEFM (C <= 0): no strength limit, no D0, but the
        # large-size limit of the fitted law, K -> sqrt(g/A), rests on the slope alone
        K = math.sqrt(fit["g"] / fit["slope"])
        se = 0.5 * K * fit["slope_se"] / fit["slope"]
        r_need = radius_m * (target / K) ** 2
        return (f"{'No' if K + 2 * se < target else 'Not settled'}: over these beams the nominal "
                f"strength falls at least as fast as LEFM (the fit's intercept is not positive, so "
                f"no strength limit or D0 is resolved); the slope alone gives K_inf = sqrt(g/A) = "
                f"{K / 1e6:.3g} ± {se / 1e6:.2g} MPa m^0.5 at R = {radius_m * 1e6:g} um"
                + (f", below 2.05; with K ∝ sqrt(R) at fixed T (Potyondy & Cundall 2004, an "
                   f"extrapolation) it would need R ≈ {r_need * 1e6:.0f} um"
                   if K + 2 * se < target else "")
                + f"; the classical bound with {Tm} needs W ≥ {w_bound * 1e3:.1f} mm.")
    K, se, D0 = fit["k_inf_Pa_sqrt_m"], fit["k_inf_se_Pa_sqrt_m"], fit["d0_m"]
    if K + 2 * se < target:
        # at a fixed T, bonded-particle toughness grows as sqrt(R) (Potyondy & Cundall 2004)
        r_need = radius_m * (target / K) ** 2
        return (f"No: at R = {radius_m * 1e6:g} um the model's toughness tends to K_inf = "
                f"{K / 1e6:.3g} ± {se / 1e6:.2g} MPa m^0.5 for large beams, below 2.05 even for "
                f"an infinite beam; with K ∝ sqrt(R) at fixed T (Potyondy & Cundall 2004, an "
                f"extrapolation) it would need R ≈ {r_need * 1e6:.0f} um, and the classical "
                f"bound with {Tm} needs W ≥ {w_bound * 1e3:.1f} mm.")
    q = (target / K) ** 2
    w_need = q * D0 / (1 - q) if q < 1 else math.inf
    return (f"{'Yes' if K - 2 * se > target else 'Possibly'}: K_inf = {K / 1e6:.3g} ± "
            f"{se / 1e6:.2g} MPa m^0.5 at R = {radius_m * 1e6:g} um; by the fitted law K(W) = "
            f"K_inf sqrt(W/(W + D0)) reaches 2.05 at W ≈ {w_need * 1e3:.2g} mm "
            f"(classical bound with {Tm}: W ≥ {w_bound * 1e3:.1f} mm).")


# ------------------------------------------------------------------ execution
def _collect(cfg: SizeStudyConfig, specs: dict[str, list[RunSpec]], runner) -> tuple[list, list]:
    from .evaluate import load_history

    bends = []
    for sp in specs["bend"]:
        m = runner.folder(sp).metrics()
        h = load_history(runner.folder(sp).path)
        bends.append({"height_m": sp.config.height_m, "seed": sp.seed,
                      "peak_load_N": m["peak_load_N"],
                      "toughness_Pa_sqrt_m": m["toughness_Pa_sqrt_m"],
                      "deflection_m": h["deflection_m"], "load_N": h["load_N"],
                      "run_id": sp.run_id})
    uni = []
    for sc, st in zip(specs["compression"], specs["tension"]):
        mc, mt = runner.folder(sc).metrics(), runner.folder(st).metrics()
        uni.append({"width_m": sc.config.width_m, "seed": sc.seed, "young_Pa": mc["young_Pa"],
                    "poisson": mc["poisson"], "ucs_Pa": mc["peak_stress_Pa"],
                    "tensile_strength_Pa": mt["peak_stress_Pa"]})
    return bends, uni


def run_size_study(cfg: SizeStudyConfig, *, results_root: str | Path = "results",
                   reports_root: str | Path = "reports", executor: str = "processes",
                   workers: int | None = None, stream=None,
                   write_params_file: bool = True) -> dict[str, Any]:
    """Run (or resume) the size study; write ``reports/<study>/`` and ``summary.json``, and
    (not in quick mode) the ``size_effect`` block of the parameter file it measured."""
    from .harness import Runner

    stream = stream or sys.stderr
    t0 = time.perf_counter()
    prm = load_params(cfg.params)
    specs = design(cfg)
    runner = Runner(cfg.study, Path(results_root), executor, workers, stream)
    runner.run([sp for k in ("bend", "compression", "tension") for sp in specs[k]])
    bends, uni = _collect(cfg, specs, runner)
    summary = analyse(cfg, bends, uni, prm.achieved.tensile_strength_Pa.mean,
                      prm.achieved.young_Pa.mean)
    walls = {sp.run_id: float((runner.folder(sp).meta or {}).get("wall_time_s") or 0.0)
             for k in specs for sp in specs[k]}
    summary.update({"config": to_dict(cfg), "params_file": prm.name, "study": cfg.study,
                    "material": to_dict(prm.material),
                    "results_root": str(results_root), "wall_time_s": time.perf_counter() - t0,
                    "run_time_s": walls, "evaluations_computed": runner.computed,
                    "evaluations_reused": runner.reused,
                    "bend_runs": [b["run_id"] for b in bends]})
    out = Path(results_root, cfg.study)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    summary["report"] = str(write_report(summary, reports_root))
    if not cfg.quick and write_params_file:
        path = record_in_params(cfg, summary)
        print(f"[{cfg.study}] toughness against height written into {path}", file=stream,
              flush=True)
    print(f"[{cfg.study}] done in {summary['wall_time_s']:.0f} s ({runner.computed} computed, "
          f"{runner.reused} reused): {summary['report']}", file=stream, flush=True)
    return summary


def size_effect_block(summary: dict[str, Any]):
    """The parameter file's ``size_effect`` block from a size study's summary."""
    import datetime as _dt

    from .params import SizeEffect

    fit, table = summary["fit"], summary["table"]

    def num(x: float) -> float:
        return float(x) if math.isfinite(x) else 0.0

    return SizeEffect(
        measured=True, heights_m=tuple(r["height_m"] for r in table),
        packings=tuple(int(r["n"]) for r in table),
        toughness_Pa_sqrt_m=tuple(num(r["toughness_Pa_sqrt_m"][0]) for r in table),
        toughness_sd_Pa_sqrt_m=tuple(num(r["toughness_Pa_sqrt_m"][1]) for r in table),
        bound_Pa_sqrt_m=tuple(num(r["bound_calibrated_T_Pa_sqrt_m"]) for r in table),
        work_of_fracture_J_m2=tuple(num(r["work_of_fracture_J_m2"][0]) for r in table),
        final_load_fraction=tuple(max(0.0, num(r["final_load_fraction"][0])) for r in table),
        resolved=bool(fit["resolved"]),
        k_inf_Pa_sqrt_m=num(fit["k_inf_Pa_sqrt_m"]) if fit["resolved"] else 0.0,
        k_inf_se_Pa_sqrt_m=num(fit["k_inf_se_Pa_sqrt_m"]) if fit["resolved"] else 0.0,
        fracture_energy_J_m2=num(fit["fracture_energy_J_m2"]) if fit["resolved"] else 0.0,
        fracture_energy_se_J_m2=num(fit["fracture_energy_se_J_m2"]) if fit["resolved"] else 0.0,
        d0_m=num(fit["d0_m"]) if fit["resolved"] else 0.0,
        target_Pa_sqrt_m=TARGET_TOUGHNESS_Pa_sqrt_m, verdict=summary["verdict"],
        created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))


def record_in_params(cfg: SizeStudyConfig, summary: dict[str, Any]) -> Path:
    """Write the size study's block into ``calibration/params/<cfg.params>.json``, whose
    material it measured (refused if the file now holds another material)."""
    from .params import load_params, params_path, write_params
    from tbcrun.config import replace

    prm = load_params(cfg.params)
    measured = summary.get("material")
    if measured is not None and to_dict(prm.material) != measured:
        raise ConfigError(f"parameter file {params_path(cfg.params)} holds another material than "
                          "the size study measured (a calibration ran since): run the size study "
                          "again")
    return write_params(replace(prm, size_effect=size_effect_block(summary)),
                        params_path(cfg.params))


def estimate_cost(cfg: SizeStudyConfig, fraction: float = 1 / 64, *,
                  results_root: str | Path = "results", executor: str = "processes",
                  workers: int | None = 1, stream=None) -> dict[str, Any]:
    """Wall time of the full design extrapolated from one shortened run per test and size.

    Each probe is the seed-1 run of its test and size with every number of steps times
    ``fraction``.  A run's wall time is its steps times the cost of a step, and its
    steps are in proportion to its steps to the peak (same geometry, same stop
    criteria), so the full run is estimated as probe wall / ``fraction``; the design's
    total is that times the number of seeds, summed.  An upper bound: the probe's fixed
    costs (packing generation, bonding, the ~400 records per time to the peak, each a
    Python pass over the particles) are scaled with its steps, and a probe loaded 1/fraction
    times too fast runs to the deflection limit where a quasi-static run may stop earlier.  A probe that failed (a rate far
    from quasi-static can blow a specimen up) is priced with the cost of a particle-step
    and the steps ratio of the other uniaxial test of its size (the same specimen), and
    marked.  The probes are cached run folders (``results/<study>-probe/``).
    """
    from .harness import Runner

    stream = stream or sys.stderr
    specs = design(cfg, fraction=fraction, seeds=cfg.seeds[:1])
    runner = Runner(cfg.study + "-probe", Path(results_root), executor, workers, stream)
    flat = [sp for k in ("bend", "compression", "tension") for sp in specs[k]]
    try:
        runner.run(flat)
    except RuntimeError as exc:  # priced below from the sibling test; reported
        print(f"[{cfg.study}-probe] {exc}", file=stream, flush=True)
    return price_probes(cfg, fraction, results_root=results_root)


def price_probes(cfg: SizeStudyConfig, fraction: float, *,
                 results_root: str | Path = "results") -> dict[str, Any]:
    """The pricing of :func:`estimate_cost` from the probe folders as they are (runs none)."""
    from .harness import Runner

    specs = design(cfg, fraction=fraction, seeds=cfg.seeds[:1])
    runner = Runner(cfg.study + "-probe", Path(results_root))
    rows = []
    for test in ("bend", "compression", "tension"):
        for sp in specs[test]:
            f = runner.folder(sp)
            meta = f.meta or {}
            wall = float(meta.get("wall_time_s") or 0.0)
            size = sp.config.height_m if test == "bend" else sp.config.width_m
            row = {"test": test, "size_m": size, "run_id": sp.run_id,
                   "steps_to_peak": int(sp.config.steps_to_peak), "probe_wall_s": wall,
                   "status": meta.get("status", "missing"), "error": meta.get("error", "")}
            if row["status"] == "done":
                m = f.metrics()
                row.update(particles=int(m["n_particles"]), steps=int(m["steps"]),
                           steps_ratio=int(m["steps"]) / row["steps_to_peak"],
                           s_per_particle_step=wall / (int(m["n_particles"]) * int(m["steps"])),
                           run_estimate_s=wall / fraction, priced_from="")
            rows.append(row)
    return price_rows(rows, fraction, len(cfg.seeds), results_root, cfg.study)


def price_rows(rows: list[dict[str, Any]], fraction: float, n_seeds: int,
               results_root: str | Path | None = None, study: str = "") -> dict[str, Any]:
    """Price the failed probes from their siblings and total the design (pure arithmetic;
    writes ``<results_root>/<study>-probe/estimate.json`` when a root is given)."""
    for row in rows:
        if row["status"] == "done":
            continue
        sib = next((r for r in rows if r["status"] == "done" and r["test"] != "bend"
                    and row["test"] != "bend" and r["size_m"] == row["size_m"]), None)
        if sib is None:
            raise RuntimeError(f"probe {row['run_id']} {row['status']} ({row['error']}) and no "
                               "other probe of its size to price it from")
        full_steps = sib["steps_ratio"] * row["steps_to_peak"] / fraction
        row.update(particles=sib["particles"], steps=None, steps_ratio=sib["steps_ratio"],
                   s_per_particle_step=sib["s_per_particle_step"],
                   run_estimate_s=sib["s_per_particle_step"] * sib["particles"] * full_steps,
                   priced_from=sib["run_id"])
    for row in rows:
        row["design_estimate_s"] = row["run_estimate_s"] * n_seeds
    total = sum(r["design_estimate_s"] for r in rows)
    out = {"fraction": fraction, "rows": rows, "total_core_s": total,
           "probe_wall_s": sum(r["probe_wall_s"] for r in rows), "seeds": n_seeds}
    if results_root is not None:
        d = Path(results_root, study + "-probe")
        d.mkdir(parents=True, exist_ok=True)
        (d / "estimate.json").write_text(json.dumps(out, indent=2))
    return out


# ------------------------------------------------------------------ report
def write_report(summary: dict[str, Any], reports_root: str | Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tbcrun.report import ReportPage

    cfg = from_mapping(SizeStudyConfig, summary["config"])
    page = ReportPage(reports_root, cfg.study, "Size effect of the calibrated bonded material "
                      "(issue #23)" + (" — quick mode" if cfg.quick else ""))
    fit, T = summary["fit"], summary["calibrated_T_Pa"]
    page.text(
        f"Bond parameters of `calibration/params/{summary['params_file']}.json` at every size; "
        f"notched three-point bend with a/W = {cfg.notch_ratio:g}, S = 4W, thickness "
        f"{cfg.bend_thickness_m * 1e6:g} um at every height; {len(cfg.seeds)} packing(s) per "
        f"size (seeds {', '.join(map(str, cfg.seeds))}); steps to the peak in proportion to the "
        f"size ({cfg.steps_bend} bend, {cfg.steps_compression} compression, "
        f"{cfg.steps_tension} tension at {cfg.reference_size_m * 1e6:g} um)."
        + ((f" Each bend runs through its softening tail (until P < {cfg.bend_stop_drop:g} "
            "P_max or 2 % of W of deflection)"
            + ("." if cfg.largest_bend_whole_tail else
               f" but the tallest ({max(cfg.heights_m) * 1e6:g} um), which stops once its peak "
               "is confirmed (P < 0.8 P_max beyond 2.5 x its deflection): its G_F is a lower "
               "bound.")) if cfg.bend_whole_tail else "")
        + (" Quick mode: far from quasi-static, numbers for tests only." if cfg.quick else ""))
    page.heading("Toughness against beam height")
    page.text(f"**{summary['verdict']}**")
    rows = []
    for r in summary["table"]:
        rows.append([f"{r['height_m'] * 1e6:g}", r["n"],
                     f"{r['peak_load_N'][0] * 1e3:.4g} ± {r['peak_load_N'][1] * 1e3:.2g}",
                     f"{r['nominal_strength_Pa'][0] / 1e6:.4g} ± "
                     f"{r['nominal_strength_Pa'][1] / 1e6:.2g}",
                     f"{r['fit_strength_Pa'] / 1e6:.4g}",
                     f"{r['toughness_Pa_sqrt_m'][0] / 1e6:.4g} ± "
                     f"{r['toughness_Pa_sqrt_m'][1] / 1e6:.2g}",
                     f"{r['bound_calibrated_T_Pa_sqrt_m'] / 1e6:.4g}",
                     f"{r['bound_measured_T_Pa_sqrt_m'] / 1e6:.4g}"
                     if math.isfinite(r["bound_measured_T_Pa_sqrt_m"]) else "–",
                     f"{r['work_of_fracture_J_m2'][0]:.4g} ± {r['work_of_fracture_J_m2'][1]:.2g}",
                     f"{r['final_load_fraction'][0]:.2f}", "2.05"])
    page.table("SENB per beam height W (mean ± sd over packings): peak load, nominal strength "
               "sigma_N = 3PS/(2bW^2) measured and fitted, K (ASTM E399), the classical bound "
               "1.33 T sqrt(W) with the calibrated T and with T measured at width W, RILEM work "
               "of fracture G_F (the record ends at the stated share of the peak load: a lower "
               "bound when above 0), the target",
               ["W (um)", "n", "P_max (mN)", "sigma_N (MPa)", "fit sigma_N (MPa)",
                "K (MPa m^0.5)", "bound, calibrated T", "bound, T at W", "G_F (J/m^2)",
                "last P / P_max", "target K"], rows, "size_table.csv")
    kinf = fit["k_inf_Pa_sqrt_m"]
    rows = [["B f_t", f"{fit['bft_Pa'] / 1e6:.4g} ± {fit['bft_se_Pa'] / 1e6:.2g} MPa"],
            ["D0", f"{fit['d0_m'] * 1e6:.4g} ± {fit['d0_se_m'] * 1e6:.2g} um"],
            ["K_inf = sqrt(E G_f) = sqrt(g/A)",
             f"{kinf / 1e6:.4g} ± {fit['k_inf_se_Pa_sqrt_m'] / 1e6:.2g} MPa m^0.5"],
            ["G_f = g (B f_t)^2 D0 / E",
             f"{fit['fracture_energy_J_m2']:.4g} ± {fit['fracture_energy_se_J_m2']:.2g} J/m^2 "
             f"(E = {fit['young_Pa'] / 1e9:.4g} GPa, the largest uniaxial specimen)"],
            ["g(a/W) = (2/3 f(a/W))^2", f"{fit['g']:.4g}"],
            ["points, residual", f"{fit['n']}, sd {fit['residual_rel_sd']:.2%}, max "
             f"{fit['residual_rel_max']:.2%} of sigma_N"],
            ["target K_Ic (SPEC §1)", "2.05 MPa m^0.5"]]
    page.table("Bažant's size-effect law sigma_N = B f_t / sqrt(1 + W/D0), fitted as "
               "1/sigma_N^2 = A W + C (weighted for a constant relative scatter; ± one "
               "standard error, propagated to first order)", ["quantity", "value"], rows,
               "bazant_fit.csv")
    if not fit["resolved"]:
        page.fail("No size effect resolved: the nominal strength does not fall with height.")
    # figure: sigma_N vs W with the law; K vs W with bound, K_inf and target
    pts = summary["points"]
    Ws = np.array([p["height_m"] for p in pts])
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    wgrid = np.geomspace(0.5 * Ws.min(), 4e-3, 200)
    ax[0].loglog(Ws * 1e6, [p["nominal_strength_Pa"] / 1e6 for p in pts], "o", label="DEM runs")
    if fit["resolved"]:
        ax[0].loglog(wgrid * 1e6, 1e-6 / np.sqrt(fit["slope"] * wgrid + fit["intercept"]), "-",
                     label="Bažant fit")
        ax[0].axhline(fit["bft_Pa"] / 1e6, ls=":", c="gray", label="strength limit B f_t")
        ax[0].loglog(wgrid * 1e6, fit["bft_Pa"] / 1e6 * np.sqrt(fit["d0_m"] / wgrid), "--",
                     c="gray", label="LEFM, slope -1/2")
    ax[0].set(xlabel="beam height W (um)", ylabel="nominal strength sigma_N (MPa)")
    ax[0].legend(fontsize=8)
    ax[1].semilogx(Ws * 1e6, [p["toughness_Pa_sqrt_m"] / 1e6 for p in pts], "o", label="DEM K")
    ax[1].semilogx(wgrid * 1e6, [toughness_bound_Pa_sqrt_m(T, w, cfg.notch_ratio) / 1e6
                                 for w in wgrid], "k--", label="1.33 T sqrt(W)")
    if fit["resolved"]:
        ax[1].semilogx(wgrid * 1e6, 1e-6 / np.sqrt(fit["slope"] * wgrid + fit["intercept"])
                       * np.sqrt(wgrid * fit["g"]), "-", label="Bažant fit K(W)")
        ax[1].axhline(kinf / 1e6, c="C2", ls=":", label="K_inf")
    ax[1].axhline(2.05, c="r", label="target 2.05")
    ax[1].set(xlabel="beam height W (um)", ylabel="K (MPa m^0.5)")
    ax[1].legend(fontsize=8)
    uni = summary["uniaxial"]
    ws = sorted(float(k) for k in uni)
    for key, scale, lab in (("young_Pa", 1e-9, "E (GPa)"), ("ucs_Pa", 1e-7, "UCS (10 MPa)"),
                            ("tensile_strength_Pa", 1e-6, "T (MPa)"), ("poisson", 100, "ν (%)")):
        ax[2].errorbar([w * 1e6 for w in ws], [uni[str(w)][key][0] * scale for w in ws],
                       [uni[str(w)][key][1] * scale for w in ws], marker="o", capsize=3,
                       label=lab)
    ax[2].set(xlabel="uniaxial specimen width (um)", ylabel="property (scaled)")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    page.figure(fig, "size_effect", "Left: nominal strength against beam height with the fitted "
                "size-effect law and its two asymptotes. Middle: K against height, the classical "
                "ligament bound with the calibrated T, K_inf and the target. Right: E, UCS, T, ν "
                "against the uniaxial specimen width (mean ± sd over packings).")
    plt.close(fig)
    curves = summary.get("curves", [])
    if curves:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        heights = sorted({c["height_m"] for c in curves})
        for c in curves:
            k = heights.index(c["height_m"])
            ax.plot(np.asarray(c["deflection_over_W"]) * 100,
                    np.asarray(c["nominal_stress_Pa"]) / 1e6, c=f"C{k}", lw=1,
                    label=f"W = {c['height_m'] * 1e6:g} um" if c["seed"] == min(
                        x["seed"] for x in curves if x["height_m"] == c["height_m"]) else None)
        ax.set(xlabel="loader deflection / W (%)",
               ylabel="3 P S / (2 b W^2) (MPa)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        page.figure(fig, "load_deflection", "Load against deflection of every beam, both scaled "
                    "for similar beams (nominal stress against deflection over height), one line "
                    "a packing: geometrically similar beams of a size-independent material would "
                    "lie on one curve; the peak falling with W is the size effect, the area under "
                    "a curve the work of fracture.")
        plt.close(fig)
    page.heading("Uniaxial properties against specimen size")
    page.table("Compression (E, ν, UCS) and tension (T), mean ± sd over packings",
               ["width (um)", "n", "E (GPa)", "ν", "UCS (MPa)", "T (MPa)", "UCS/T"],
               [[f"{w * 1e6:g}", uni[str(w)]["n"],
                 f"{uni[str(w)]['young_Pa'][0] / 1e9:.4g} ± {uni[str(w)]['young_Pa'][1] / 1e9:.2g}",
                 f"{uni[str(w)]['poisson'][0]:.4f} ± {uni[str(w)]['poisson'][1]:.2g}",
                 f"{uni[str(w)]['ucs_Pa'][0] / 1e6:.4g} ± {uni[str(w)]['ucs_Pa'][1] / 1e6:.2g}",
                 f"{uni[str(w)]['tensile_strength_Pa'][0] / 1e6:.4g} ± "
                 f"{uni[str(w)]['tensile_strength_Pa'][1] / 1e6:.2g}",
                 f"{uni[str(w)]['ucs_Pa'][0] / uni[str(w)]['tensile_strength_Pa'][0]:.1f}"]
                for w in ws], "uniaxial_size.csv")
    runs = summary["run_time_s"]
    page.text(f"Wall time {summary['wall_time_s']:.0f} s; {summary['evaluations_computed']} runs "
              f"computed, {summary['evaluations_reused']} reused from `results/{cfg.study}/`; "
              f"summed run time {sum(runs.values()):.0f} s.")
    page.metrics.update({"k_inf_Pa_sqrt_m": kinf, "k_inf_se_Pa_sqrt_m": fit["k_inf_se_Pa_sqrt_m"],
                         "fracture_energy_J_m2": fit["fracture_energy_J_m2"],
                         "d0_m": fit["d0_m"], "resolved": fit["resolved"],
                         "toughness_by_height": {f"{r['height_m']:.3g}": r["toughness_Pa_sqrt_m"][0]
                                                 for r in summary["table"]}})
    return page.write()
