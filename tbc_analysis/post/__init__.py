"""Small reusable post-processing helpers (signals, spectra, design-matrix effects, grid convergence, ensemble statistics)."""

from .convergence import GridConvergence, LeastSquaresConvergence, grid_convergence, least_squares_convergence
from .doe import MainEffects, main_effects
from .signal import dominant_period
from .stats import batch_means_se, mean_sd

__all__ = ["GridConvergence", "batch_means_se", "LeastSquaresConvergence", "MainEffects", "dominant_period", "grid_convergence",
           "least_squares_convergence", "main_effects", "mean_sd"]
