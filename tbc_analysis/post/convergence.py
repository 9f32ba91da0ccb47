"""Grid convergence: observed order, Richardson extrapolation and Roache's grid-convergence index.

A result f computed at spacings h_1 < h_2 < h_3 (grid 1 the finest) by a scheme whose error
behaves as f(h) = f_0 + C h^p in its asymptotic range gives, with the refinement ratios
r_21 = h_2 / h_1, r_32 = h_3 / h_2 and the differences e_21 = f_2 - f_1, e_32 = f_3 - f_2
(Roache 1998; Celik et al. 2008, J. Fluids Eng. 130, 078001, eqs. 3-7):

* observed order p, from  e_32 / e_21 = r_21^p (r_32^p - 1) / (r_21^p - 1);  for a constant
  ratio r this is  p = ln(e_32 / e_21) / ln r  =  ln((f_3 - f_2) / (f_2 - f_1)) / ln r.  (For an
  unequal ratio Celik et al. write the same equation as the fixed point
  p = |ln|e_32/e_21| + q(p)| / ln r_21, q = ln((r_21^p - s)/(r_32^p - s)); it is solved here by
  bracketing, without the absolute values, so that a negative order is seen, not folded.)
* Richardson-extrapolated value  f_ext = (r_21^p f_1 - f_2) / (r_21^p - 1)  (the value's unit);
* approximate relative error  e_a = |(f_1 - f_2) / f_1|, extrapolated relative error
  e_ext = |(f_ext - f_1) / f_ext|;
* Roache's grid-convergence index of the fine grid, safety factor F_s = 1.25 for three or more
  grids:  GCI_fine = F_s e_a / (r_21^p - 1)  (a relative band around f_1, ~95 % coverage);
  the coarse-grid GCI of the same pair (the band around f_2):  GCI_coarse = r_21^p GCI_fine;
* asymptotic-range check: GCI_23 / (r_21^p GCI_12) ≈ 1, where GCI_23 = F_s |e_32 / f_2| /
  (r_32^p - 1) is the fine-grid GCI of the pair (2, 3).  With the observed order of the same
  three grids the ratio equals f_1 / f_2 exactly; it tests that the change between the grids is
  small against the value, not the order itself (compare ``p`` with the scheme's order for that).

The sequence is classified (``kind``) before any extrapolation:

* ``"monotonic"``: e_21 and e_32 have the same sign and shrink (p > 0): all numbers above;
* ``"oscillatory"``: e_32 / e_21 < 0 (the solution changes direction between the grids).  No
  order and no Richardson value exist; ``uncertainty`` is half the range of the solutions,
  the estimate of Stern et al. (2001, J. Fluids Eng. 123, 793) for oscillatory convergence;
* ``"divergent"``: same sign but |e_21| does not shrink against |e_32| (p <= 0): the grids are
  not in an asymptotic range; ``p`` is given (negative or 0), no extrapolation, ``uncertainty``
  the half range (a lower bound: the next refinement may move further);
* ``"grid-independent"``: f_1 = f_2 = f_3 within round-off: GCI 0;
* ``"indeterminate"``: f_1 = f_2 but f_3 differs: no order can be taken from the grids.

No field is ever a silent NaN: a number that does not exist for the kind is ``None`` and
``note`` says why.

For more than three grids, :func:`least_squares_convergence` fits f_0, C and p to all of them
(Eça & Hoekstra 2014, J. Comput. Phys. 262, 104): minimise sum_i (f_i - f_0 - C h_i^p)^2, the
error estimate of grid i is delta_i = C h_i^p, its GCI F_s |delta_1| / |f_1| and its
uncertainty U_1 = F_s |delta_1| + sigma + |f_1 - f_fit(h_1)| (sigma the fit's standard
deviation), with F_s 1.25 when 0.5 <= p <= 2.1 and the fit is good, else 3 (their rule for
an order out of the expected range).

Units: every value, difference, extrapolated value and ``uncertainty`` is in the unit of f;
the spacings h in any unit (only ratios enter); e_a, e_ext and the GCI are fractions (not %).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

__all__ = ["GridConvergence", "LeastSquaresConvergence", "grid_convergence", "least_squares_convergence",
           "SAFETY_FACTOR_THREE_GRIDS", "SAFETY_FACTOR_TWO_GRIDS"]

SAFETY_FACTOR_THREE_GRIDS = 1.25   # Roache 1998 with three (or more) grids and an observed order
SAFETY_FACTOR_TWO_GRIDS = 3.0      # Roache 1998 with two grids and an assumed order
_P_BRACKET = (-20.0, 60.0)         # search interval of the observed order


class _Result:
    kind: str

    @property
    def converged(self) -> bool:
        """True where the grids give an order and a GCI (monotonic or grid-independent)."""
        return self.kind in ("monotonic", "grid-independent")

    def as_dict(self) -> dict:
        """The record as plain numbers (JSON-ready: None where a number does not exist)."""
        return asdict(self)


@dataclass(frozen=True)
class GridConvergence(_Result):
    """Three-grid result (grid 1 the finest); see the module docstring for the equations."""

    h: tuple[float, float, float]              # spacings, finest first
    f: tuple[float, float, float]              # solutions, finest first (unit of f)
    r21: float                                 # h2 / h1
    r32: float                                 # h3 / h2
    kind: str                                  # monotonic | oscillatory | divergent | grid-independent | indeterminate
    p: float | None                            # observed order (None where it does not exist)
    f_extrapolated: float | None               # Richardson value (unit of f)
    e_a: float                                 # |(f1 - f2) / f1|
    e_ext: float | None                        # |(f_ext - f1) / f_ext|
    gci_fine: float | None                     # GCI_12 of grid 1 (fraction)
    gci_coarse: float | None                   # r21^p GCI_12, the band of grid 2 (fraction)
    gci_23: float | None                       # fine-grid GCI of the pair (2, 3) (fraction)
    asymptotic_ratio: float | None             # GCI_23 / (r21^p GCI_12), ~1 in the asymptotic range
    uncertainty: float                         # absolute uncertainty of f1 (unit of f)
    safety_factor: float
    note: str


def _check(h, f, n_min):
    h = np.asarray(h, float)
    f = np.asarray(f, float)
    if h.ndim != 1 or h.shape != f.shape:
        raise ValueError(f"h and f must be 1D and of the same length; got {h.shape} and {f.shape}")
    if len(h) < n_min:
        raise ValueError(f"need at least {n_min} grids; got {len(h)}")
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(f))):
        raise ValueError(f"non-finite spacing or value: h={h.tolist()}, f={f.tolist()}")
    if np.any(h <= 0) or np.any(np.diff(h) <= 0):
        raise ValueError(f"spacings must be positive and increasing (finest first); got {h.tolist()}")
    return h, f


def _ratio_model(p, r21, r32):
    """e32 / e21 of f = f0 + C h^p: r21^p (r32^p - 1) / (r21^p - 1), its p -> 0 limit ln r32 / ln r21."""
    if abs(p) < 1e-12:
        return math.log(r32) / math.log(r21)
    return r21**p * math.expm1(p * math.log(r32)) / math.expm1(p * math.log(r21))


def _observed_order(ratio, r21, r32):
    """Solve e32 / e21 = ratio (> 0) for p; exact closed form for r21 == r32."""
    if math.isclose(r21, r32, rel_tol=1e-12):
        return math.log(ratio) / math.log(r21)
    from scipy.optimize import brentq

    g = lambda p: math.log(_ratio_model(p, r21, r32)) - math.log(ratio)   # increasing in p
    lo, hi = _P_BRACKET
    if g(lo) > 0 or g(hi) < 0:
        raise ValueError(f"observed order outside {_P_BRACKET} (e32/e21 = {ratio:g}, r21 = {r21:g}, r32 = {r32:g})")
    return brentq(g, lo, hi, xtol=1e-14, rtol=1e-14)


def grid_convergence(h: Sequence[float], f: Sequence[float],
                     safety_factor: float = SAFETY_FACTOR_THREE_GRIDS, rel_tol: float = 1e-12) -> GridConvergence:
    """Observed order, Richardson value and GCI of three solutions ``f`` at spacings ``h``.

    ``h`` and ``f`` are ordered finest first (h strictly increasing); ``rel_tol`` is the relative
    size below which a difference between two grids counts as zero (round-off).  Raises
    ValueError for fewer or more than three grids, non-finite values or unordered spacings;
    every valid sequence gets a ``kind`` (see the module docstring).
    """
    h, f = _check(h, f, 3)
    if len(h) != 3:
        raise ValueError(f"grid_convergence takes exactly three grids (use least_squares_convergence for "
                         f"more); got {len(h)}")
    h1, h2, h3 = (float(v) for v in h)
    f1, f2, f3 = (float(v) for v in f)
    r21, r32 = h2 / h1, h3 / h2
    scale = max(abs(f1), abs(f2), abs(f3))
    tol = rel_tol * scale
    e21, e32 = f2 - f1, f3 - f2
    e_a = abs(e21 / f1) if f1 != 0 else (0.0 if e21 == 0 else math.inf)
    half_range = 0.5 * (max(f) - min(f))
    common = dict(h=(h1, h2, h3), f=(f1, f2, f3), r21=r21, r32=r32, e_a=e_a, safety_factor=safety_factor)
    none = dict(p=None, f_extrapolated=None, e_ext=None, gci_fine=None, gci_coarse=None, gci_23=None,
                asymptotic_ratio=None)
    if abs(e21) <= tol and abs(e32) <= tol:
        return GridConvergence(**common, kind="grid-independent", p=None, f_extrapolated=f1, e_ext=0.0,
                               gci_fine=0.0, gci_coarse=0.0, gci_23=0.0, asymptotic_ratio=None, uncertainty=0.0,
                               note="the three solutions agree within round-off")
    if abs(e21) <= tol:
        return GridConvergence(**common, **none, kind="indeterminate", uncertainty=half_range,
                               note=f"f1 = f2 but f3 differs by {e32:g}: no order from these grids; "
                                    "uncertainty = half the range")
    if abs(e32) <= tol:
        return GridConvergence(**common, **none, kind="divergent", uncertainty=half_range,
                               note=f"f2 = f3 but f1 differs by {-e21:g}: the change grows on refinement; "
                                    "uncertainty = half the range (a lower bound)")
    ratio = e32 / e21
    if ratio < 0:
        return GridConvergence(**common, **none, kind="oscillatory", uncertainty=half_range,
                               note=f"oscillatory: e32/e21 = {ratio:.3g} < 0 (f goes {f3:.6g} -> {f2:.6g} -> "
                                    f"{f1:.6g}); no order or Richardson value; uncertainty = half the range "
                                    "(Stern et al. 2001)")
    p = _observed_order(ratio, r21, r32)
    if p <= 0:
        return GridConvergence(**{**common, **none, "p": p}, kind="divergent", uncertainty=half_range,
                               note=f"divergent: |f2 - f1| = {abs(e21):.3g} >= what |f3 - f2| = {abs(e32):.3g} "
                                    f"allows for any positive order (p = {p:.3g}); uncertainty = half the range "
                                    "(a lower bound)")
    rp = r21**p
    f_ext = (rp * f1 - f2) / (rp - 1.0)
    gci12 = safety_factor * e_a / (rp - 1.0)
    gci23 = safety_factor * abs(e32 / f2) / (r32**p - 1.0) if f2 != 0 else math.inf
    e_ext = abs((f_ext - f1) / f_ext) if f_ext != 0 else math.inf
    return GridConvergence(**common, kind="monotonic", p=p, f_extrapolated=f_ext, e_ext=e_ext, gci_fine=gci12,
                           gci_coarse=rp * gci12, gci_23=gci23, asymptotic_ratio=gci23 / (rp * gci12),
                           uncertainty=gci12 * abs(f1), note=f"monotonic, observed order {p:.3g}")


@dataclass(frozen=True)
class LeastSquaresConvergence(_Result):
    """Least-squares fit f_i = f0 + C h_i^p over n >= 3 grids (Eça & Hoekstra 2014)."""

    h: tuple[float, ...]               # spacings, finest first
    f: tuple[float, ...]               # solutions (unit of f)
    kind: str                          # monotonic | oscillatory | divergent | grid-independent
    p: float | None                    # fitted order
    f_extrapolated: float | None       # fitted f0 (unit of f)
    C: float | None                    # fitted coefficient (unit of f per h^p, h as given)
    sigma: float | None                # standard deviation of the fit, sqrt(S / (n - 3)) (unit of f; 0 for n = 3)
    residual_fine: float | None        # f1 - fit(h1) (unit of f)
    gci_fine: float | None             # F_s |C h1^p| / |f1| (fraction)
    uncertainty: float                 # U_1 = F_s |C h1^p| + sigma + |residual_fine| (unit of f)
    safety_factor: float | None
    note: str


def _ls_fit(p, hs, f):
    """Least squares of f on [1, (hs^p - 1)/p] (-> ln hs at p = 0); returns (f0, C, S)."""
    if abs(p) < 1e-9:
        g = np.log(hs)
    else:
        g = np.expm1(p * np.log(hs)) / p
    A = np.column_stack([np.ones_like(hs), g])
    coef, *_ = np.linalg.lstsq(A, f, rcond=None)
    S = float(np.sum((f - A @ coef) ** 2))
    a, b = coef
    # f = a + b (hs^p - 1)/p = (a - b/p) + (b/p) hs^p
    if abs(p) < 1e-9:
        return None, None, S
    return float(a - b / p), float(b / p), S


def least_squares_convergence(h: Sequence[float], f: Sequence[float], rel_tol: float = 1e-12,
                              p_bounds: tuple[float, float] = (-8.0, 12.0)) -> LeastSquaresConvergence:
    """Fit f0, C and p of f = f0 + C h^p to n >= 3 grids (finest first) in the least-squares sense.

    The spacings are scaled by h_1 for conditioning (C is returned for h as given).  The
    sequence is non-monotonic (``"oscillatory"``) when the successive differences change sign;
    ``"divergent"`` when the best fit has p <= 0.  For n = 3 and a monotonic sequence the fit is
    exact and equals :func:`grid_convergence` (same p and f0).
    """
    from scipy.optimize import minimize_scalar

    h, f = _check(h, f, 3)
    n = len(h)
    scale = float(np.max(np.abs(f)))
    d = np.diff(f)
    half_range = 0.5 * float(np.ptp(f))
    base = dict(h=tuple(map(float, h)), f=tuple(map(float, f)))
    if np.all(np.abs(d) <= rel_tol * scale):
        return LeastSquaresConvergence(**base, kind="grid-independent", p=None, f_extrapolated=float(f[0]), C=0.0,
                                       sigma=0.0, residual_fine=0.0, gci_fine=0.0, uncertainty=0.0,
                                       safety_factor=None, note="all solutions agree within round-off")
    nz = d[np.abs(d) > rel_tol * scale]
    empty = dict(p=None, f_extrapolated=None, C=None, sigma=None, residual_fine=None, gci_fine=None,
                 safety_factor=None)
    if np.any(np.sign(nz) != np.sign(nz[0])):
        return LeastSquaresConvergence(**base, **empty, kind="oscillatory", uncertainty=half_range,
                                       note=f"non-monotonic: successive differences {d.tolist()} change sign; "
                                            "no fit; uncertainty = half the range (Stern et al. 2001)")
    hs = h / h[0]
    # coarse scan then a bounded refinement around the best scan point
    grid = np.linspace(p_bounds[0], p_bounds[1], 401)
    S = np.array([_ls_fit(p, hs, f)[2] for p in grid])
    k = int(np.argmin(S))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(lambda p: _ls_fit(p, hs, f)[2], bounds=(lo, hi), method="bounded",
                          options=dict(xatol=1e-12))
    p = float(res.x) if res.fun <= S[k] else float(grid[k])
    f0, Cs, Sbest = _ls_fit(p, hs, f)
    sigma = math.sqrt(Sbest / (n - 3)) if n > 3 else 0.0
    if p <= 0 or f0 is None:
        return LeastSquaresConvergence(**{**base, **empty, "p": p}, kind="divergent", uncertainty=half_range,
                                       note=f"divergent: the best fit has p = {p:.3g} <= 0; uncertainty = half "
                                            "the range (a lower bound)")
    delta1 = Cs   # C (h1/h1)^p: the fitted error of the finest grid
    res1 = float(f[0] - (f0 + Cs))
    good = 0.5 <= p <= 2.1 and sigma < abs(delta1) + 1e-300
    fs = SAFETY_FACTOR_THREE_GRIDS if good else SAFETY_FACTOR_TWO_GRIDS
    gci = fs * abs(delta1) / abs(f[0]) if f[0] != 0 else math.inf
    note = f"least-squares fit over {n} grids: p = {p:.3g}, sigma = {sigma:.3g}"
    if not good:
        note += f"; F_s = 3 (p outside [0.5, 2.1] or scatter sigma >= |delta_1| = {abs(delta1):.3g})"
    if abs(p - p_bounds[1]) < 1e-6:
        note += f"; p at the search bound {p_bounds[1]:g}"
    return LeastSquaresConvergence(**base, kind="monotonic", p=p, f_extrapolated=f0, C=Cs / h[0] ** p, sigma=sigma,
                                   residual_fine=res1, gci_fine=gci,
                                   uncertainty=fs * abs(delta1) + sigma + abs(res1), safety_factor=fs, note=note)
