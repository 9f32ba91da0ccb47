"""Absorbing (sponge) layer: a mass-proportional damping -m zeta(x) v in a band outside the
region of interest, so that stress waves leaving a finite block are not reflected back by its
fixed faces.

Profile: zeta = zeta_max (d / L)^2, d the distance [m] of a particle beyond the inner box
(0 inside it, at most L), L the layer thickness. For a wave whose frequency is well above zeta,
mass damping attenuates the amplitude as exp(-int zeta / (2 c) dx); down to the fixed face and
back through a quadratic layer that is exp(-zeta_max L / (3 c)), so ``strength = zeta_max L / c``
sets the amplitude of the wave reflected at the outer face, exp(-strength / 3); too steep a
profile reflects at the gradient instead. ``tests/test_sph_absorbing.py`` measures both on a 1D
bar and fixes the defaults. The damping acts on velocity only: a static stress field is not
changed, and its work is booked per body as ``damping_work`` (energy balance stays exact).
"""
from __future__ import annotations

import numpy as np

DEFAULT_STRENGTH = 30.0   # zeta_max L / c (see the module docstring and its test)


def layer_rates(x, inner_lo, inner_hi, thickness_m: float, wave_speed_m_s: float,
                strength: float = DEFAULT_STRENGTH) -> np.ndarray:
    """Damping rate zeta [1/s] of each particle at positions ``x`` (n, dim) [m].

    ``inner_lo`` / ``inner_hi``: corners of the undamped box (length dim; use -inf / +inf on a
    side without a layer). ``thickness_m``: L; ``wave_speed_m_s``: the longitudinal wave speed c
    of the material [m/s]; ``strength``: zeta_max L / c."""
    x = np.asarray(x, float)
    if x.ndim != 2:
        raise ValueError("layer_rates: x must be (n, dim)")
    lo = np.broadcast_to(np.asarray(inner_lo, float), (x.shape[1],))
    hi = np.broadcast_to(np.asarray(inner_hi, float), (x.shape[1],))
    if not thickness_m > 0 or not wave_speed_m_s > 0 or not strength > 0:
        raise ValueError("layer_rates: thickness_m, wave_speed_m_s and strength must be > 0 "
                         f"(got {thickness_m}, {wave_speed_m_s}, {strength})")
    if np.any(lo > hi):
        raise ValueError("layer_rates: inner_lo must not exceed inner_hi")
    out = np.maximum(np.maximum(lo[None, :] - x, x - hi[None, :]), 0.0)
    d = np.sqrt(np.sum(out * out, axis=1))
    zeta_max = strength * wave_speed_m_s / thickness_m
    return zeta_max * np.minimum(d / thickness_m, 1.0) ** 2


def longitudinal_wave_speed(rho_kg_m3: float, bulk_Pa: float, shear_Pa: float) -> float:
    """c_L [m/s] of an elastic solid: sqrt((K + 4G/3) / rho) in 3D and plane strain; in 1D the
    bar speed of the SPH uniaxial-strain model is the same (lateral strain zero)."""
    if not (rho_kg_m3 > 0 and bulk_Pa > 0 and shear_Pa >= 0):
        raise ValueError("longitudinal_wave_speed: rho, K must be > 0 and G >= 0")
    return float(np.sqrt((bulk_Pa + 4.0 * shear_Pa / 3.0) / rho_kg_m3))
