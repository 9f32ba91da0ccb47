"""Small reusable post-processing helpers (signals, spectra, design-matrix effects)."""

from .doe import MainEffects, main_effects
from .signal import dominant_period

__all__ = ["MainEffects", "dominant_period", "main_effects"]
