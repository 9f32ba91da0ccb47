"""Small reusable post-processing helpers (signals, spectra, design-matrix effects, grid convergence)."""

from .convergence import GridConvergence, LeastSquaresConvergence, grid_convergence, least_squares_convergence
from .doe import MainEffects, main_effects
from .signal import dominant_period

__all__ = ["GridConvergence", "LeastSquaresConvergence", "MainEffects", "dominant_period", "grid_convergence",
           "least_squares_convergence", "main_effects"]
