"""DEM bond calibration (issue #3): tune the bonded-particle material to SPEC §1.

* :func:`load_params` – the calibrated, validated parameters every production
  DEM scene reads (``calibration/params/<name>.json``; the reader is
  :mod:`yade_scripts.params_file`, which the scenes import directly);
* :func:`calibrate` – the harness (``python -m calibration run [--quick]``);
* targets and tolerances in :mod:`calibration.targets`.

See ``calibration/README.md`` for the law comparison, the mapping of the
parallel bond onto JCFpm and what the calibration achieves.
"""
from __future__ import annotations

from .params import (CalibratedParams, load_params, params_from_mapping, params_input,
                     write_params)
from .targets import TARGET, TARGETS

__all__ = ["CalibratedParams", "load_params", "params_from_mapping", "params_input", "write_params",
           "TARGET", "TARGETS", "calibrate"]


def calibrate(*args, **kwargs):
    """See :func:`calibration.harness.calibrate`."""
    from .harness import calibrate as _calibrate

    return _calibrate(*args, **kwargs)
