"""Shared by the benchmarks: result files (a new JSON file per run, never overwriting an
earlier one), the machine's state, and loading another build of the SPH core.

``write_result("sph_throughput", data)`` writes
``benchmarks/results/sph_throughput-<UTC time>.json`` with the data and the
machine's state (host, core count, load averages before and after when given,
versions and git commit from :mod:`tbcrun.provenance`).
"""
from __future__ import annotations

import datetime as _dt
import json
import os
import platform
from pathlib import Path
from typing import Any

from tbcrun.provenance import cpu_model  # noqa: F401  (benchmarks import it from here)

RESULTS = Path(__file__).resolve().parent / "results"


def preload_core(path: str) -> None:
    """Make ``import sph_ext`` use the extension module at ``path`` instead of the installed
    one (to time two builds side by side under the same load)."""
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location("sph_ext._core", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sys.modules["sph_ext._core"] = mod


def machine_state() -> dict[str, Any]:
    return {"host": platform.node(), "cpu_count": os.cpu_count(), "cpu_model": cpu_model(),
            "load_average": list(os.getloadavg())}


def machine_state_before() -> dict[str, Any]:
    """:func:`machine_state` for the top of a results file, its load average named
    ``load_average_before`` (``write_result`` adds the state after as ``machine_after``)."""
    state = machine_state()
    state["load_average_before"] = state.pop("load_average")
    return state


def write_result(name: str, data: dict[str, Any], results_dir: Path = RESULTS) -> Path:
    """Write ``data`` (plus provenance) to a new file; returns its path."""
    from tbcrun.provenance import versions

    results_dir.mkdir(parents=True, exist_ok=True)
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    path = results_dir / f"{name}-{stamp}.json"
    k = 1
    while path.exists():  # two runs in the same second
        path = results_dir / f"{name}-{stamp}-{k}.json"
        k += 1
    payload = {"benchmark": name, "written_utc": stamp, "machine_after": machine_state(),
               "versions": versions(), **data}
    with open(path, "x") as fh:  # "x": fails rather than overwrite
        json.dump(payload, fh, indent=2, sort_keys=True, default=str)
    return path
