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
