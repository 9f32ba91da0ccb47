"""The calibrated parameter files, as the harness sees them.

The strict reader and writer live in :mod:`yade_scripts.params_file` (the scenes
read the files without importing the harness; the dependency runs one way,
``calibration`` -> ``yade_scripts``).  This module re-exports them under their
old names so that ``calibration.params`` and ``from calibration import
load_params`` keep working.
"""
from __future__ import annotations

from yade_scripts.params_file import (PARAMS_DIR, Achieved, AchievedProperty, CalibratedParams,
                                      SizeEffect, SpecimenSizes, load_params, params_from_mapping,
                                      params_input, params_path, write_params)

__all__ = ["PARAMS_DIR", "Achieved", "AchievedProperty", "CalibratedParams", "SizeEffect",
           "SpecimenSizes", "load_params", "params_from_mapping", "params_input", "params_path",
           "write_params"]
