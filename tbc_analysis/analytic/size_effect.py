"""Size effect of quasi-brittle fracture: Bažant's size-effect law and the work of fracture.

**Bažant's size-effect law** (SEL; Bažant 1984, Bažant & Kazemi 1990, RILEM TC 89-FMT
1990), for geometrically similar notched specimens of characteristic size D (here
the beam height W, same relative notch a0/D = α0, same span ratio)::

    σ_N = B f_t / sqrt(1 + D/D0)

σ_N  nominal strength [Pa] (a load over an area: see :func:`senb_nominal_strength`)
B f_t  the strength of a vanishingly small specimen [Pa] (one fitted constant: B and
       f_t never appear apart)
D0   transitional size [m]: below it strength governs, above it LEFM (σ_N ∝ D^-1/2)

Fit (the linear regression form): Y = 1/σ_N² = A D + C, with C = 1/(B f_t)² [1/Pa²]
and A = C/D0 [1/(Pa² m)], by least squares on every (D, σ_N) point (each packing a
point), weighted for a constant relative scatter of σ_N by default (ordinary least
squares on request); standard errors of A and C from the residual variance with
n − 2 degrees of freedom, their covariance included, propagated to first order.

Fracture parameters at the large-size limit.  With the nominal strength defined so
that the stress intensity is K = σ_N sqrt(D) k(α0) (k dimensionless, g = k²)::

    G_f = g(α0) (B f_t)² D0 / E = g(α0) / (E A)       [J/m²]
    K_∞ = sqrt(E G_f) = sqrt(g(α0) / A)                [Pa m^0.5]
    K(D) = σ_N sqrt(D) k = K_∞ sqrt(D / (D + D0))     (the law in toughness form)

so K_∞ depends on the slope alone (E cancels) and its relative standard error is
half that of A.  G_f is Bažant's *initial* fracture energy (the area under the
initial tangent of the softening curve), not the total G_F below.  E is whatever
modulus the user passes: E for plane stress, E/(1 − ν²) for plane strain.

**Work of fracture** (RILEM TC 50-FMC 1985, Hillerborg 1985)::

    G_F = W_F / (b (D − a0))        [J/m²],   W_F = ∫ P dδ  [J]

the work of the load along the load–deflection path over the ligament area. The RILEM
self-weight term (m g δ0) is left out: a DEM beam has no gravity. The RILEM test runs
until the load is zero; a record that stops earlier gives a lower bound, and
:class:`WorkOfFracture` says how far down the load had come (``final_load_fraction``).

Sources: Z. P. Bažant, J. Eng. Mech. 110 (1984) 518-535; Z. P. Bažant, M. T. Kazemi,
Int. J. Fract. 44 (1990) 111-131; RILEM TC 89-FMT, Mater. Struct. 23 (1990) 461-465;
RILEM TC 50-FMC, Mater. Struct. 18 (1985) 285-290.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import as_float_array, check_positive, check_range
from .toughness import senb_geometry_factor

__all__ = ["SizeEffectFit", "WorkOfFracture", "fit_size_effect", "senb_nominal_strength",
           "senb_size_effect_g", "size_effect_strength", "work_of_fracture"]


def size_effect_strength(size_m, bft_Pa: float, d0_m: float):
    """Bažant's law σ_N = B f_t / sqrt(1 + D/D0) [Pa] at sizes ``size_m`` [m]."""
    D = check_positive("size_m", size_m, unit="m")
    check_positive("bft_Pa", bft_Pa, unit="Pa")
    check_positive("d0_m", d0_m, unit="m")
    out = bft_Pa / np.sqrt(1.0 + D / d0_m)
    return float(out) if np.ndim(out) == 0 else out


def senb_nominal_strength(load_N, span_m: float, thickness_m: float, height_m: float):
    """Flexural nominal strength of a three-point-bend beam, σ_N = 3 P S / (2 b D²) [Pa].

    The elastic bending stress of the un-notched section at the peak load P [N]
    (span S, thickness b, height D in m). With it K = σ_N sqrt(D) k(α0),
    k = (2/3) f(α0) (ASTM E399 f), see :func:`senb_size_effect_g`.
    """
    P = check_range("load_N", load_N, 0.0, None, unit="N")
    S = float(check_positive("span_m", span_m, unit="m"))
    b = float(check_positive("thickness_m", thickness_m, unit="m"))
    D = float(check_positive("height_m", height_m, unit="m"))
    out = 1.5 * P * S / (b * D * D)
    return float(out) if np.ndim(out) == 0 else out


def senb_size_effect_g(notch_ratio: float) -> float:
    """g(α0) = k(α0)² for :func:`senb_nominal_strength` on an S/D = 4 SENB [-].

    K = P S/(b D^1.5) f(α0) (ASTM E399) = σ_N sqrt(D) (2/3) f(α0), so g = (4/9) f(α0)²
    (f(0.5) = 2.6625: g(0.5) = 3.151).
    """
    return float((2.0 / 3.0 * float(senb_geometry_factor(notch_ratio))) ** 2)


@dataclass(frozen=True)
class SizeEffectFit:
    """Bažant's law fitted as 1/σ_N² = A D + C (SI units; ``*_se`` standard errors)."""

    slope: float             #: A [1/(Pa² m)]
    intercept: float         #: C [1/Pa²]
    slope_se: float
    intercept_se: float
    covariance: float        #: cov(A, C)
    n: int                   #: points fitted
    residual_rel_sd: float   #: sd of ln(σ_N measured / σ_N fitted), dof n - 2 [-]
    residual_rel_max: float  #: largest |σ_N measured / σ_N fitted - 1| [-]
    g: float                 #: g(α0) = k² [-]
    young_Pa: float          #: modulus used for G_f [Pa]

    @property
    def resolved(self) -> bool:
        """Strength falls with size (A > 0): D0, G_f and K_∞ exist."""
        return self.slope > 0 and self.intercept > 0

    @property
    def bft_Pa(self) -> float:
        """B f_t = C^-1/2 [Pa]."""
        return 1.0 / math.sqrt(self.intercept) if self.intercept > 0 else math.nan

    @property
    def bft_se_Pa(self) -> float:
        return 0.5 * self.bft_Pa * self.intercept_se / self.intercept if self.intercept > 0 else math.nan

    @property
    def d0_m(self) -> float:
        """D0 = C / A [m]."""
        return self.intercept / self.slope if self.resolved else math.nan

    @property
    def d0_se_m(self) -> float:
        """Delta method on C/A with the covariance of A and C."""
        if not self.resolved:
            return math.nan
        A, C = self.slope, self.intercept
        rel2 = ((self.intercept_se / C) ** 2 + (self.slope_se / A) ** 2
                - 2.0 * self.covariance / (A * C))
        return self.d0_m * math.sqrt(max(rel2, 0.0))

    @property
    def fracture_energy_J_m2(self) -> float:
        """G_f = g (B f_t)² D0 / E = g / (E A) [J/m²]."""
        return self.g / (self.young_Pa * self.slope) if self.resolved else math.nan

    @property
    def fracture_energy_se_J_m2(self) -> float:
        return self.fracture_energy_J_m2 * self.slope_se / self.slope if self.resolved else math.nan

    @property
    def k_inf_Pa_sqrt_m(self) -> float:
        """K_∞ = sqrt(E G_f) = sqrt(g / A) [Pa m^0.5]."""
        return math.sqrt(self.g / self.slope) if self.resolved else math.nan

    @property
    def k_inf_se_Pa_sqrt_m(self) -> float:
        return 0.5 * self.k_inf_Pa_sqrt_m * self.slope_se / self.slope if self.resolved else math.nan

    def strength_Pa(self, size_m):
        """The fitted σ_N(D) = (A D + C)^-1/2 [Pa]."""
        D = as_float_array("size_m", size_m)
        out = 1.0 / np.sqrt(self.slope * D + self.intercept)
        return float(out) if np.ndim(out) == 0 else out

    def toughness_Pa_sqrt_m(self, size_m):
        """The fitted K(D) = σ_N(D) sqrt(D) sqrt(g) [Pa m^0.5]."""
        D = as_float_array("size_m", size_m)
        out = np.asarray(self.strength_Pa(D)) * np.sqrt(D * self.g)
        return float(out) if np.ndim(out) == 0 else out


def fit_size_effect(size_m, strength_Pa, g: float, young_Pa: float,
                    weighting: str = "relative") -> SizeEffectFit:
    """Least-squares fit of Bažant's law to nominal strengths σ_N [Pa] at sizes D [m].

    ``g`` is g(α0) of the specimen (:func:`senb_size_effect_g` for an SENB with
    :func:`senb_nominal_strength`), ``young_Pa`` the modulus for G_f.

    ``weighting``: ``"relative"`` (default) weights each point by 1/Y_fit², i.e. the
    scatter of σ_N is taken as a constant fraction of σ_N (what packings of one size
    give), iterated to convergence; with it the standard errors match the scatter of
    repeated fits (tested).  ``"none"``: ordinary least squares on Y = 1/σ_N², the
    form of the RILEM TC 89 recommendation; with a constant relative scatter its
    standard errors understate the scatter of the large sizes (Y grows with D).

    Needs at least three points at two sizes or more (ValueError otherwise). A fit
    whose slope is not positive (no size effect resolved) is returned with
    ``resolved`` False and NaN for D0, G_f and K_∞.
    """
    D = np.ravel(check_positive("size_m", size_m, unit="m"))
    s = np.ravel(check_positive("strength_Pa", strength_Pa, unit="Pa"))
    if D.shape != s.shape:
        raise ValueError(f"size_m and strength_Pa must have the same length; got {D.size} "
                         f"and {s.size}")
    if D.size < 3 or np.unique(D).size < 2:
        raise ValueError(f"a size-effect fit needs >= 3 points at >= 2 sizes; got {D.size} "
                         f"points at {np.unique(D).size} size(s)")
    if weighting not in ("relative", "none"):
        raise ValueError(f"weighting must be 'relative' or 'none'; got {weighting!r}")
    g = float(check_positive("g", g))
    E = float(check_positive("young_Pa", young_Pa, unit="Pa"))
    # D in units of its mean, Y in units of its mean (conditioning only)
    d_ref, y = float(D.mean()), 1.0 / s ** 2
    y_ref = float(y.mean())
    X = np.column_stack([D / d_ref, np.ones_like(D)])
    yy = y / y_ref
    w = np.ones_like(yy)
    for _ in range(50 if weighting == "relative" else 1):
        sw = np.sqrt(w)
        coef, *_ = np.linalg.lstsq(X * sw[:, None], yy * sw, rcond=None)
        if weighting == "none":
            break
        fit_y = X @ coef
        w_new = 1.0 / np.maximum(fit_y, 1e-12 * yy.max()) ** 2
        if np.allclose(w_new, w, rtol=1e-12, atol=0.0):
            break
        w = w_new
    resid = (yy - X @ coef) * np.sqrt(w)
    dof = D.size - 2
    s2 = float(resid @ resid) / dof if dof > 0 else 0.0
    cov = s2 * np.linalg.inv((X * w[:, None]).T @ X)
    scale = np.array([y_ref / d_ref, y_ref])
    cov = cov * np.outer(scale, scale)
    A, C = coef * scale
    fitted = 1.0 / np.sqrt(np.maximum(A * D + C, np.finfo(float).tiny))
    lr = np.log(s / fitted)
    return SizeEffectFit(
        slope=float(A), intercept=float(C), slope_se=float(math.sqrt(cov[0, 0])),
        intercept_se=float(math.sqrt(cov[1, 1])), covariance=float(cov[0, 1]), n=int(D.size),
        residual_rel_sd=float(math.sqrt(lr @ lr / dof)) if dof > 0 else 0.0,
        residual_rel_max=float(np.max(np.abs(s / fitted - 1.0))), g=g, young_Pa=E)


@dataclass(frozen=True)
class WorkOfFracture:
    """RILEM TC 50 work of fracture of one load–deflection record (SI units)."""

    work_J: float                #: W_F = ∫ P dδ along the record [J]
    ligament_area_m2: float      #: b (D − a0) [m²]
    fracture_energy_J_m2: float  #: G_F = W_F / (b (D − a0)) [J/m²]
    final_load_fraction: float   #: last load / peak load: 0 for a complete RILEM record [-]


def work_of_fracture(deflection_m, load_N, thickness_m: float, height_m: float,
                     notch_m: float) -> WorkOfFracture:
    """G_F = ∫ P dδ / (b (D − a0)) from a load–deflection record (RILEM TC 50-FMC).

    deflection_m, load_N : the record in the order it was taken [m], [N] (trapezoid
    rule along the path); thickness_m b, height_m D, notch_m a0 [m] with 0 < a0 < D.
    """
    d = np.ravel(as_float_array("deflection_m", deflection_m))
    P = np.ravel(as_float_array("load_N", load_N))
    if d.shape != P.shape or d.size < 2:
        raise ValueError(f"deflection_m and load_N must be equal-length records of >= 2 "
                         f"points; got {d.size} and {P.size}")
    b = float(check_positive("thickness_m", thickness_m, unit="m"))
    D = float(check_positive("height_m", height_m, unit="m"))
    a0 = float(check_range("notch_m", notch_m, 0.0, D, True, False, unit="m"))
    work = float(np.sum(0.5 * (P[1:] + P[:-1]) * np.diff(d)))
    area = b * (D - a0)
    peak = float(P.max())
    return WorkOfFracture(work_J=work, ligament_area_m2=area, fracture_energy_J_m2=work / area,
                          final_load_fraction=float(P[-1] / peak) if peak > 0 else math.nan)
