"""Typed, validated configuration containers.

Every scene, study and calibration configuration is a frozen dataclass derived
from :class:`Config`.  Each field is declared with :func:`param`, which records
its unit, a one-line description and the allowed values (a closed or open
interval, or a set of choices).  Construction validates every field, so a
configuration object that exists is a valid one.

Loading (:func:`from_mapping`, :func:`load_config`) additionally rejects unknown
keys and wrong types, and every error names the offending key (dotted path for
nested configurations) and what is allowed::

    >>> @dataclass(frozen=True)
    ... class Cut(Config):
    ...     depth_m: float = param(25e-6, unit="m", doc="depth of cut", gt=0.0)
    >>> from_mapping(Cut, {"depth_m": -1.0})
    Traceback (most recent call last):
    ...
    tbcrun.config.ConfigError: Cut.depth_m = -1.0: must be > 0.0 (depth of cut, m)
"""
from __future__ import annotations

import dataclasses
import json
import math
import tomllib
import typing
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

__all__ = [
    "Config",
    "ConfigError",
    "param",
    "from_mapping",
    "load_config",
    "parse_overrides",
    "to_dict",
    "to_record",
    "describe",
    "replace",
    "merge",
]


class ConfigError(ValueError):
    """A configuration value, key or type that is not allowed."""


def param(
    default: Any,
    *,
    unit: str = "",
    doc: str = "",
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    choices: tuple | None = None,
    record_default: bool = True,
) -> Any:
    """Declare a configuration field with its unit, description and bounds.

    ``ge``/``gt``/``le``/``lt`` bound numbers (and each element of a tuple of
    numbers); ``choices`` restricts a value to a fixed set.

    ``record_default=False`` is for a field added to a configuration that already has
    results: a run's record (``config.json`` and the hash that names its folder,
    :func:`to_record`) leaves the field out while it holds its default, so every run made
    before the field existed keeps its identity and is reused. Such a default must never
    change afterwards (a changed default would silently mean something else for those runs).
    """
    meta = dict(unit=unit, doc=doc, ge=ge, gt=gt, le=le, lt=lt, choices=choices, record_default=record_default)
    if isinstance(default, (list, dict, set)):
        raise TypeError("use a tuple for sequence defaults (configs are frozen)")
    if dataclasses.is_dataclass(default):
        return field(default_factory=lambda: default, metadata=meta)
    return field(default=default, metadata=meta)


def _describe_allowed(meta: Mapping[str, Any]) -> str:
    parts = []
    for key, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if meta.get(key) is not None:
            parts.append(f"{sym} {meta[key]}")
    if meta.get("choices") is not None:
        parts.append("one of " + ", ".join(repr(c) for c in meta["choices"]))
    return " and ".join(parts)


def _context(meta: Mapping[str, Any]) -> str:
    bits = [b for b in (meta.get("doc"), meta.get("unit")) if b]
    return f" ({', '.join(bits)})" if bits else ""


def _check_bounds(name: str, value: Any, meta: Mapping[str, Any]) -> None:
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        raise ConfigError(
            f"{name} = {value!r}: must be one of {', '.join(repr(c) for c in choices)}"
            f"{_context(meta)}"
        )
    values = value if isinstance(value, tuple) else (value,)
    for v in values:
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            continue
        if isinstance(v, float) and not math.isfinite(v):
            raise ConfigError(f"{name} = {value!r}: must be a finite number{_context(meta)}")
        bad = (
            (meta.get("gt") is not None and not v > meta["gt"])
            or (meta.get("ge") is not None and not v >= meta["ge"])
            or (meta.get("lt") is not None and not v < meta["lt"])
            or (meta.get("le") is not None and not v <= meta["le"])
        )
        if bad:
            raise ConfigError(
                f"{name} = {value!r}: must be {_describe_allowed(meta)}{_context(meta)}"
            )


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _coerce(name: str, value: Any, tp: Any) -> Any:
    """Check ``value`` against the annotation ``tp``; widen int to float, list to tuple."""
    origin = typing.get_origin(tp)
    if origin is typing.Union or origin is getattr(__import__("types"), "UnionType", None):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(name, value, arg)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(errors[0] if errors else f"{name}: unsupported type {tp}")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{name} = {value!r}: must be a list, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(f"{name}[{i}]", v, args[0]) for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{name} = {value!r}: must have {len(args)} entries")
        return tuple(_coerce(f"{name}[{i}]", v, a) for i, (v, a) in enumerate(zip(value, args)))
    if isinstance(tp, type) and issubclass(tp, Config):
        if isinstance(value, tp):
            return value
        if isinstance(value, Mapping):
            return from_mapping(tp, value, where=name)
        raise ConfigError(f"{name}: must be a table of {tp.__name__} settings, got {value!r}")
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{name} = {value!r}: must be a number, got {type(value).__name__}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise ConfigError(f"{name} = {value!r}: must be an integer, got {type(value).__name__}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name} = {value!r}: must be true or false")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name} = {value!r}: must be a string")
        return value
    if tp is Any:
        return value
    raise ConfigError(f"{name}: field type {_type_name(tp)} is not supported by tbcrun.config")


@dataclass(frozen=True)
class Config:
    """Base of all configuration dataclasses: validates on construction."""

    def __post_init__(self) -> None:
        hints = typing.get_type_hints(type(self))
        for f in fields(self):
            name = f"{type(self).__name__}.{f.name}"
            value = _coerce(name, getattr(self, f.name), hints[f.name])
            object.__setattr__(self, f.name, value)
            _check_bounds(name, value, f.metadata)
        self.validate()

    def validate(self) -> None:
        """Cross-field checks; override and raise :class:`ConfigError`."""

    def inputs(self) -> dict[str, Any]:
        """Data this configuration reads from files, as JSON-able values (default: none).

        A run's identity (:attr:`tbcrun.runs.RunSpec.config_hash`) includes it, so a
        run is not reused once a file it read has changed: e.g. a scene that names a
        calibrated parameter set returns that set's material parameters here.
        Override where a field names a file.
        """
        return {}


def collect_inputs(cfg: Config) -> dict[str, Any]:
    """:meth:`Config.inputs` of ``cfg`` and of every configuration nested in it."""
    out = dict(cfg.inputs())
    for f in fields(cfg):
        v = getattr(cfg, f.name)
        if isinstance(v, Config):
            out.update(collect_inputs(v))
    return out


def from_mapping(cls: type[Config], data: Mapping[str, Any], *, where: str | None = None) -> Config:
    """Build ``cls`` from a mapping, refusing unknown keys, wrong types and bad values."""
    where = where or cls.__name__
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: must be a table of settings, got {type(data).__name__}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
            f"allowed keys are {', '.join(sorted(known))}"
        )
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for key, value in data.items():
        kwargs[key] = _coerce(f"{where}.{key}", value, hints[key])
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        msg = str(exc)
        if where != cls.__name__ and msg.startswith(cls.__name__ + "."):
            msg = where + msg[len(cls.__name__):]
        raise ConfigError(msg) from None


def to_dict(cfg: Config) -> dict[str, Any]:
    """Plain JSON-able dict of a configuration (tuples become lists)."""
    return _plain(cfg, omit_late_defaults=False)


def to_record(cfg: Config) -> dict[str, Any]:
    """:func:`to_dict` without the fields declared ``record_default=False`` that hold their
    default (at every level of nesting): what identifies a run (:class:`tbcrun.runs.RunSpec`)."""
    return _plain(cfg, omit_late_defaults=True)


def _plain(v: Any, omit_late_defaults: bool) -> Any:
    if dataclasses.is_dataclass(v):
        out = {}
        for f in fields(v):
            value = getattr(v, f.name)
            if omit_late_defaults and not f.metadata.get("record_default", True) and value == _default_of(f):
                continue
            out[f.name] = _plain(value, omit_late_defaults)
        return out
    if isinstance(v, tuple):
        return [_plain(x, omit_late_defaults) for x in v]
    return v


def _default_of(f: dataclasses.Field) -> Any:
    return f.default_factory() if f.default is dataclasses.MISSING else f.default


def replace(cfg: Config, **changes: Any) -> Config:
    """``dataclasses.replace`` with validation of the new values."""
    return from_mapping(type(cfg), {**to_dict(cfg), **changes})


def _parse_literal(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word is a string


def parse_overrides(pairs: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Turn ``["a.b=1", "name=x"]`` into a nested dict; values are TOML literals."""
    out: dict[str, Any] = {}
    for pair in pairs:
        if "=" not in pair:
            raise ConfigError(f"override {pair!r}: expected KEY=VALUE")
        key, text = pair.split("=", 1)
        key = key.strip()
        if not key:
            raise ConfigError(f"override {pair!r}: empty key")
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"override {pair!r}: {part} is both a value and a table")
        node[parts[-1]] = _parse_literal(text.strip())
    return out


def merge(base: dict[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge(dict(out[k]), v)
        else:
            out[k] = v
    return out


def load_config(
    cls: type[Config],
    path: str | Path | None = None,
    overrides: list[str] | tuple[str, ...] = (),
    base: Config | None = None,
) -> Config:
    """Defaults (or ``base``) <- file (TOML or JSON) <- ``KEY=VALUE`` overrides."""
    data = to_dict(base if base is not None else cls())
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"configuration file {p} does not exist")
        text = p.read_text()
        try:
            loaded = json.loads(text) if p.suffix == ".json" else tomllib.loads(text)
        except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
            raise ConfigError(f"configuration file {p}: cannot parse: {exc}") from None
        _check_keys(cls, loaded, cls.__name__)
        data = merge(data, loaded)
    over = parse_overrides(list(overrides))
    _check_keys(cls, over, cls.__name__)
    data = merge(data, over)
    return from_mapping(cls, data)


def _check_keys(cls: type[Config], data: Mapping[str, Any], where: str) -> None:
    """Name unknown keys (also nested) before merging hides where they came from."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: must be a table of settings")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
            f"allowed keys are {', '.join(sorted(known))}"
        )
    hints = typing.get_type_hints(cls)
    for k, v in data.items():
        tp = hints[k]
        if isinstance(tp, type) and issubclass(tp, Config) and isinstance(v, Mapping):
            _check_keys(tp, v, f"{where}.{k}")


def describe(cls: type[Config], prefix: str = "", default: Config | None = None) -> list[tuple[str, str, str, str, str]]:
    """Rows (key, default, unit, allowed, description) for help texts and reports.

    A nested configuration shows the values of its parent's default (``default``), which
    may differ from its own class defaults."""
    rows = []
    hints = typing.get_type_hints(cls)
    default = cls() if default is None else default
    for f in fields(cls):
        tp = hints[f.name]
        if isinstance(tp, type) and issubclass(tp, Config):
            rows += describe(tp, prefix=f"{prefix}{f.name}.", default=getattr(default, f.name))
            continue
        rows.append(
            (
                prefix + f.name,
                repr(getattr(default, f.name)),
                f.metadata.get("unit", ""),
                _describe_allowed(f.metadata),
                f.metadata.get("doc", ""),
            )
        )
    return rows
