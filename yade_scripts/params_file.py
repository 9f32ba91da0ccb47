"""Calibrated parameter files ``calibration/params/<name>.json`` and their strict loader.

Why this module lives in ``yade_scripts`` and not in ``calibration``: every DEM
scene (cutting, indentation, the virtual tests in a YADE session) reads its
bonded material from a parameter file, and the calibration harness writes those
files and runs the scenes.  With the reader inside ``calibration`` the two
packages imported each other.  The reader is here, next to the scenes, and needs
only :mod:`tbcrun.config` and :class:`yade_scripts.bonded_material.MaterialConfig`;
the dependency runs one way, ``calibration`` -> ``yade_scripts``
(:mod:`calibration.params` re-exports this module).  The files themselves stay
in ``calibration/params/`` (data, not code).

A parameter file is what every production DEM scene reads: the bond parameters
(:class:`yade_scripts.bonded_material.MaterialConfig`), the properties they
achieved over independent packings (mean, standard deviation, error against the
SPEC §1 target, within tolerance or not), the packing seeds, the YADE version
and the specimen sizes used.

Loading is strict (:func:`load_params`): every key of every table must be
present (a missing entry is refused, unlike :func:`tbcrun.config.load_config`,
which fills defaults), unknown keys and non-physical values (negative strength,
ν outside (−1, 0.5)) are refused, and every message names the entry.
"""
from __future__ import annotations

import json
import typing
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from tbcrun.config import Config, ConfigError, from_mapping, param, to_dict
from yade_scripts.bonded_material import MaterialConfig

#: where the committed parameter files live (written by ``python -m calibration run``)
PARAMS_DIR = Path(__file__).resolve().parents[1] / "calibration" / "params"


@dataclass(frozen=True)
class AchievedProperty(Config):
    """One calibrated property over the packings."""

    target: float = param(0.0, doc="SPEC §1 target (SI)")
    mean: float = param(0.0, doc="mean over packings (SI)")
    sd: float = param(0.0, doc="sample standard deviation over packings (SI)", ge=0.0)
    n: int = param(1, doc="number of packings", ge=1)
    error: float = param(0.0, doc="relative (E, UCS, T, K_Ic) or absolute (nu) error")
    within_tolerance: bool = param(False, doc="error within the issue #3 tolerance")
    note: str = param("", doc="why a target is missed, if it is")


def _prop(value: float) -> AchievedProperty:
    return AchievedProperty(target=value, mean=value)


@dataclass(frozen=True)
class Achieved(Config):
    young_Pa: AchievedProperty = param(_prop(40e9), doc="Young's modulus")
    poisson: AchievedProperty = param(_prop(0.2), doc="Poisson's ratio")
    ucs_Pa: AchievedProperty = param(_prop(510e6), doc="unconfined compressive strength")
    tensile_strength_Pa: AchievedProperty = param(_prop(22.3e6), doc="tensile strength")
    toughness_Pa_sqrt_m: AchievedProperty = param(_prop(2.05e6), doc="fracture toughness")

    def validate(self) -> None:
        for key in ("young_Pa", "ucs_Pa", "tensile_strength_Pa", "toughness_Pa_sqrt_m"):
            p = getattr(self, key)
            if p.mean < 0 or p.target <= 0:
                raise ConfigError(f"Achieved.{key}: mean = {p.mean}, target = {p.target}: a "
                                  "modulus, strength or toughness must be >= 0 (target > 0)")
        nu = self.poisson
        for what in ("mean", "target"):
            v = getattr(nu, what)
            if not -1.0 < v < 0.5:
                raise ConfigError(f"Achieved.poisson.{what} = {v}: Poisson's ratio must be in "
                                  "(-1, 0.5)")


@dataclass(frozen=True)
class SpecimenSizes(Config):
    uniaxial_width_m: float = param(60e-6, unit="m", doc="uniaxial specimen width", gt=0.0)
    bend_height_m: float = param(60e-6, unit="m", doc="SENB beam height", gt=0.0)
    bend_thickness_m: float = param(20e-6, unit="m", doc="SENB beam thickness", gt=0.0)


@dataclass(frozen=True)
class SizeEffect(Config):
    """The toughness of this material against beam height, from the size study
    (``python -m calibration size``, issue #23); ``measured`` False until one has run.

    Per beam height (same order as ``heights_m``): K (ASTM E399, mean and sd over the
    packings), the classical bound 1.33 T √W with the calibrated T, and the RILEM work of
    fracture; for the whole series: Bažant's K_∞ and G_f with their standard errors and
    the transitional size D0 (0 where the fit resolves no size effect), the target, and
    the one-sentence verdict.
    """

    measured: bool = param(False, doc="written by a whole size study")
    heights_m: tuple[float, ...] = param((), unit="m", doc="SENB beam heights W", gt=0.0)
    packings: tuple[int, ...] = param((), doc="packings at each height", ge=1)
    toughness_Pa_sqrt_m: tuple[float, ...] = param((), unit="Pa m^0.5", doc="K at each "
                                                   "height, mean over its packings", ge=0.0)
    toughness_sd_Pa_sqrt_m: tuple[float, ...] = param((), unit="Pa m^0.5", doc="sd of K over "
                                                      "the packings (0 for one packing)", ge=0.0)
    bound_Pa_sqrt_m: tuple[float, ...] = param((), unit="Pa m^0.5", doc="1.33 T sqrt(W) with "
                                               "the calibrated T", ge=0.0)
    work_of_fracture_J_m2: tuple[float, ...] = param((), unit="J/m^2", doc="RILEM G_F at each "
                                                     "height (a lower bound where the record "
                                                     "ended above zero load)", ge=0.0)
    final_load_fraction: tuple[float, ...] = param((), doc="last load / peak load of the "
                                                   "records at each height", ge=0.0)
    resolved: bool = param(False, doc="the fit resolves a size effect (strength falls with W)")
    k_inf_Pa_sqrt_m: float = param(0.0, unit="Pa m^0.5", doc="Bažant K_inf = sqrt(g/A)", ge=0.0)
    k_inf_se_Pa_sqrt_m: float = param(0.0, unit="Pa m^0.5", doc="its standard error", ge=0.0)
    fracture_energy_J_m2: float = param(0.0, unit="J/m^2", doc="Bažant G_f = g/(E A)", ge=0.0)
    fracture_energy_se_J_m2: float = param(0.0, unit="J/m^2", doc="its standard error", ge=0.0)
    d0_m: float = param(0.0, unit="m", doc="transitional size D0", ge=0.0)
    target_Pa_sqrt_m: float = param(2.05e6, unit="Pa m^0.5", doc="SPEC §1 K_Ic", gt=0.0)
    verdict: str = param("", doc="can the model reach the target, and at what size")
    created: str = param("", doc="UTC time the size study wrote this")

    def validate(self) -> None:
        n = len(self.heights_m)
        for key in ("packings", "toughness_Pa_sqrt_m", "toughness_sd_Pa_sqrt_m",
                    "bound_Pa_sqrt_m", "work_of_fracture_J_m2", "final_load_fraction"):
            if len(getattr(self, key)) != n:
                raise ConfigError(f"SizeEffect.{key}: {len(getattr(self, key))} values for "
                                  f"{n} beam heights")
        if self.measured and n < 2:
            raise ConfigError("SizeEffect: a measured size effect needs two beam heights or "
                              f"more, got {n}")


@dataclass(frozen=True)
class CalibratedParams(Config):
    """Contents of ``calibration/params/<name>.json``."""

    name: str = param("tbc", doc="parameter set name")
    material: MaterialConfig = param(MaterialConfig(), doc="bond parameters for every scene")
    achieved: Achieved = param(Achieved(), doc="properties achieved over the packings")
    packing_seeds: tuple[int, ...] = param((1,), doc="seeds of the packings used", ge=0)
    specimen: SpecimenSizes = param(SpecimenSizes(), doc="virtual-test specimen sizes")
    yade_version: str = param("", doc="YADE version the calibration ran on")
    quick: bool = param(False, doc="made by the quick (test) mode: not for production")
    all_targets_met: bool = param(False, doc="every target within its tolerance")
    wall_time_s: float = param(0.0, unit="s", doc="wall time of the calibration", ge=0.0)
    created: str = param("", doc="UTC time the file was written")
    size_effect: SizeEffect = param(SizeEffect(), doc="toughness against beam height (the "
                                    "size study; kept by a calibration that lands on the same "
                                    "material)")

    def validate(self) -> None:
        if not self.packing_seeds:
            raise ConfigError("CalibratedParams.packing_seeds: must list at least one seed")


def _strict_keys(cls: type[Config], data: Any, where: str) -> None:
    """Refuse missing and unknown keys at every level of nested configurations."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: must be a table of settings, got {type(data).__name__}")
    known = [f.name for f in fields(cls)]
    missing = [k for k in known if k not in data]
    if missing:
        raise ConfigError(f"{where}: missing entr{'y' if len(missing) == 1 else 'ies'} "
                          f"{', '.join(map(repr, missing))} (a parameter file must give every "
                          "entry)")
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; allowed "
                          f"keys are {', '.join(sorted(known))}")
    hints = typing.get_type_hints(cls)
    for k in known:
        tp = hints[k]
        if isinstance(tp, type) and issubclass(tp, Config):
            _strict_keys(tp, data[k], f"{where}.{k}")


def params_from_mapping(data: Mapping[str, Any], where: str = "CalibratedParams"
                        ) -> CalibratedParams:
    """Strictly validated :class:`CalibratedParams` from a mapping."""
    _strict_keys(CalibratedParams, data, where)
    return from_mapping(CalibratedParams, data)  # type: ignore[return-value]


def params_path(name: str | Path) -> Path:
    p = Path(name)
    if p.suffix == ".json" or p.parent != Path("."):
        return p
    return PARAMS_DIR / f"{name}.json"


def params_input(name: str) -> dict[str, Any]:
    """The material of parameter set ``name`` as a run input (see ``tbcrun.Config.inputs``).

    Only the material parameters count: a re-run of the calibration that lands on the
    same parameters (new timestamps, wall time) leaves every dependent run valid.
    """
    if not name:
        return {}
    return {f"calibration:{name}": to_dict(load_params(name).material)}


def load_params(name: str | Path) -> CalibratedParams:
    """Load ``calibration/params/<name>.json`` (or a path) strictly; see the module docstring.

    Production scenes use ``load_params("tbc").material`` as their bonded material.
    """
    p = params_path(name)
    if not p.is_file():
        avail = sorted(q.stem for q in PARAMS_DIR.glob("*.json"))
        raise ConfigError(f"parameter file {p} does not exist (available: "
                          f"{', '.join(avail) or 'none'}; run `make calibrate`)")
    try:
        data = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ConfigError(f"parameter file {p}: cannot parse JSON: {exc}") from None
    try:
        return params_from_mapping(data)
    except ConfigError as exc:
        raise ConfigError(f"parameter file {p}: {exc}") from None


def write_params(params: CalibratedParams, path: str | Path | None = None) -> Path:
    """Write a parameter file (validated again on the way out)."""
    p = params_path(path or params.name)
    params_from_mapping(to_dict(params))
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(to_dict(params), indent=2) + "\n")
    return p
