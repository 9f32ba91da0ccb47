r"""Rigid wedge cutting tool: 2D section, closed 3D mesh, exact signed distance.

The tool is a wedge in the x-z plane extruded along y.  It moves along -x,
so its rake face leads (its outward normal has a -x component) and its
clearance face is at the bottom, just above the machined surface z = const.

Angle conventions (section seen with x to the right and z up)::

            :     P_rt ______________________ P_bt
            :     /                           |
            :    /                            |
            :   /  rake face (faces -x)       |  back face
      alpha :  /                              |
         -->: /                               |
            :/                      ___.---'' P_ce
            /             ___.---''
           /  ___.---''  gamma     clearance face (bottom)
         P0 - - - - - - - - - - - - - - - - - - - - cut surface (horizontal)
    <-- tool motion (-x)    the layer to be removed lies ahead (x < x0) above the cut surface

    alpha  rake angle, from the normal to the cut surface (the vertical);
           positive when the rake face leans back toward +x going up,
           negative when it leans forward over the tip.
    gamma  clearance angle, from the cut surface (the horizontal), >= 0.
    beta   wedge angle, beta = 90 deg - alpha - gamma (must be > 0).

    Rake face direction from the tip      u_r = ( sin alpha,  cos alpha)
    Clearance face direction from the tip u_c = ( cos gamma,  sin gamma)
    Outward normals  n_rake = (-cos alpha, sin alpha),
                     n_clearance = (sin gamma, -cos gamma).

P0 = (tip_x_m, tip_z_m) is the sharp tip where the two faces (extended)
meet.  The tool is bounded by the top face z = z0 + height_m and the back
face x = x0 + length_m:

    P_rt = (x0 + H tan alpha, z0 + H),  P_bt = (x0 + L, z0 + H),
    P_ce = (x0 + L, z0 + L tan gamma).

Edge radius rho > 0 replaces the tip by a circular fillet tangent to both
faces: centre C = P0 + rho / sin(beta/2) * b on the bisector
b = (u_r + u_c)/|u_r + u_c|, tangent points P0 + rho / tan(beta/2) * u_{r,c},
arc span pi - beta.  The fillet lies inside the sharp wedge, so with a
fillet the lowest point of the tool, C_z - rho, lies above z0; use
:func:`place_tool` to put the lowest point at a given depth.

Section area (exact):
    A = L H - L^2 tan(gamma)/2 - H^2 tan(alpha)/2
        - rho^2 [cot(beta/2) - (pi - beta)/2].

The 3D tool spans y in [y_center_m - width_m/2, y_center_m + width_m/2].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ._validate import check_int, check_positive, check_real
from .mesh import TriangleMesh


@dataclass(frozen=True)
class ToolSpec:
    """Wedge tool parameters (SI; angles in degrees, see the module docstring).

    rake_angle_deg       alpha, in (-90, 90); SPEC uses 26.6 and 11.6
    clearance_angle_deg  gamma, in [0, 90); SPEC uses 18.4
    edge_radius_m        rho >= 0 (0 = sharp; SPEC uses 10e-6)
    height_m             H, tool height above the sharp tip, > 0
    length_m             L, tool length along +x from the tip, > 0
    width_m              W, extent along y, > 0
    tip_x_m, tip_z_m     sharp tip P0 (x, z), m
    y_center_m           centre of the y extent, m
    n_arc                mesh segments on the fillet (exact in the SDF), 1..512
    """

    rake_angle_deg: float = 26.6
    clearance_angle_deg: float = 18.4
    edge_radius_m: float = 0.0
    height_m: float = 100e-6
    length_m: float = 100e-6
    width_m: float = 400e-6
    tip_x_m: float = 0.0
    tip_z_m: float = 0.0
    y_center_m: float = 0.0
    n_arc: int = 24

    def __post_init__(self):
        a = check_real("rake_angle_deg", self.rake_angle_deg, lo=-90.0, hi=90.0, lo_open=True, hi_open=True)
        g = check_real("clearance_angle_deg", self.clearance_angle_deg, lo=0.0, hi=90.0, hi_open=True)
        if a + g >= 90.0:
            raise ValueError(
                f"rake_angle_deg + clearance_angle_deg must be < 90 (wedge angle beta = 90 - alpha - gamma > 0), "
                f"got {a} + {g} = {a + g}"
            )
        rho = check_real("edge_radius_m", self.edge_radius_m, lo=0.0)
        h = check_positive("height_m", self.height_m)
        L = check_positive("length_m", self.length_m)
        check_positive("width_m", self.width_m)
        check_real("tip_x_m", self.tip_x_m)
        check_real("tip_z_m", self.tip_z_m)
        check_real("y_center_m", self.y_center_m)
        check_int("n_arc", self.n_arc, lo=1, hi=512)
        ar, gr = math.radians(a), math.radians(g)
        if L * math.tan(gr) >= h:
            raise ValueError(
                f"length_m must be < height_m / tan(clearance) = {h / math.tan(gr)!r} m so the clearance face "
                f"ends on the back face, got {L!r}"
            )
        if L <= h * math.tan(ar):
            raise ValueError(f"length_m must be > height_m * tan(rake) = {h * math.tan(ar)!r} m, got {L!r}")
        if rho > 0.0:
            beta = math.pi / 2.0 - ar - gr
            t = rho / math.tan(beta / 2.0)
            if t >= min(L / math.cos(gr), h / math.cos(ar)):
                raise ValueError(
                    f"edge_radius_m too large: its tangent length rho/tan(beta/2) = {t!r} m must be shorter than "
                    f"both faces (clearance {L / math.cos(gr)!r} m, rake {h / math.cos(ar)!r} m)"
                )

    # ---- derived geometry (x, z) -------------------------------------------------
    @property
    def wedge_angle_deg(self) -> float:
        """beta = 90 - alpha - gamma, degrees."""
        return 90.0 - self.rake_angle_deg - self.clearance_angle_deg

    def _frame(self):
        a, g = math.radians(self.rake_angle_deg), math.radians(self.clearance_angle_deg)
        p0 = np.array([self.tip_x_m, self.tip_z_m])
        u_r = np.array([math.sin(a), math.cos(a)])
        u_c = np.array([math.cos(g), math.sin(g)])
        return a, g, p0, u_r, u_c

    @property
    def fillet_center_m(self) -> np.ndarray | None:
        """Fillet centre C (x, z), m; None for a sharp tool."""
        if self.edge_radius_m == 0.0:
            return None
        a, g, p0, u_r, u_c = self._frame()
        beta = math.pi / 2.0 - a - g
        b = (u_r + u_c) / np.linalg.norm(u_r + u_c)
        return p0 + self.edge_radius_m / math.sin(beta / 2.0) * b

    @property
    def tangent_points_m(self) -> tuple[np.ndarray, np.ndarray]:
        """(on rake face, on clearance face) where the fillet meets the faces (= P0 if sharp)."""
        a, g, p0, u_r, u_c = self._frame()
        if self.edge_radius_m == 0.0:
            return p0.copy(), p0.copy()
        beta = math.pi / 2.0 - a - g
        t = self.edge_radius_m / math.tan(beta / 2.0)
        return p0 + t * u_r, p0 + t * u_c

    @property
    def lowest_z_m(self) -> float:
        """Lowest z of the tool section: C_z - rho with a fillet, else tip_z_m."""
        c = self.fillet_center_m
        return self.tip_z_m if c is None else float(c[1] - self.edge_radius_m)

    @property
    def leading_x_m(self) -> float:
        """Smallest x of the tool section (its most advanced point along -x)."""
        a = math.radians(self.rake_angle_deg)
        x_rt = self.tip_x_m + self.height_m * math.tan(a)
        c = self.fillet_center_m
        if c is None:
            return float(min(self.tip_x_m, x_rt))
        t_r, _ = self.tangent_points_m
        x_arc = c[0] - self.edge_radius_m if a >= 0.0 else t_r[0]
        return float(min(x_arc, x_rt))

    def section_area_m2(self) -> float:
        """Exact section area A (module docstring), m^2."""
        a, g = math.radians(self.rake_angle_deg), math.radians(self.clearance_angle_deg)
        H, L, rho = self.height_m, self.length_m, self.edge_radius_m
        beta = math.pi / 2.0 - a - g
        area = L * H - 0.5 * L * L * math.tan(g) - 0.5 * H * H * math.tan(a)
        if rho > 0.0:
            area -= rho * rho * (1.0 / math.tan(beta / 2.0) - 0.5 * (math.pi - beta))
        return area

    def volume_m3(self) -> float:
        """Exact prism volume A * W, m^3."""
        return self.section_area_m2() * self.width_m


def place_tool(spec: ToolSpec, *, lowest_z_m: float, leading_x_m: float) -> ToolSpec:
    """Copy of ``spec`` translated so that its lowest point is at ``lowest_z_m``
    and its leading (smallest-x) point at ``leading_x_m``.

    For a cut of depth d into a surface at z_s: ``lowest_z_m = z_s - d``.
    """
    dz = check_real("lowest_z_m", lowest_z_m) - spec.lowest_z_m
    dx = check_real("leading_x_m", leading_x_m) - spec.leading_x_m
    return replace(spec, tip_x_m=spec.tip_x_m + dx, tip_z_m=spec.tip_z_m + dz)


# ---- 2D section --------------------------------------------------------------------
def _corners(spec: ToolSpec):
    a, g, p0, u_r, u_c = spec._frame()
    H, L = spec.height_m, spec.length_m
    p_rt = p0 + np.array([H * math.tan(a), H])
    p_bt = p0 + np.array([L, H])
    p_ce = p0 + np.array([L, L * math.tan(g)])
    return p0, p_ce, p_bt, p_rt


def _arc_angles(spec: ToolSpec) -> tuple[float, float]:
    """(theta_start at the rake tangent point, span), radians, counter-clockwise in (x, z)."""
    a, g = math.radians(spec.rake_angle_deg), math.radians(spec.clearance_angle_deg)
    beta = math.pi / 2.0 - a - g
    return math.pi - a, math.pi - beta


def section_outline(spec: ToolSpec) -> np.ndarray:
    """Vertices (K, 2) of the section (x, z), counter-clockwise, not closed.

    Order: fillet from the rake tangent point to the clearance tangent point
    (``n_arc`` + 1 points on the circle; just P0 when sharp), then P_ce,
    P_bt, P_rt.
    """
    p0, p_ce, p_bt, p_rt = _corners(spec)
    c = spec.fillet_center_m
    if c is None:
        tip = p0[None, :]
    else:
        th0, span = _arc_angles(spec)
        th = th0 + span * np.arange(spec.n_arc + 1) / spec.n_arc
        tip = c[None, :] + spec.edge_radius_m * np.column_stack([np.cos(th), np.sin(th)])
        t_r, t_c = spec.tangent_points_m
        tip[0], tip[-1] = t_r, t_c  # exact tangent points (no round-off)
    return np.vstack([tip, p_ce, p_bt, p_rt])


def _segments(spec: ToolSpec):
    """Straight faces (start, end, outward normal): clearance, back, top, rake."""
    p0, p_ce, p_bt, p_rt = _corners(spec)
    t_r, t_c = spec.tangent_points_m
    a, g = math.radians(spec.rake_angle_deg), math.radians(spec.clearance_angle_deg)
    return [
        (t_c, p_ce, np.array([math.sin(g), -math.cos(g)])),
        (p_ce, p_bt, np.array([1.0, 0.0])),
        (p_bt, p_rt, np.array([0.0, 1.0])),
        (p_rt, t_r, np.array([-math.cos(a), math.sin(a)])),
    ]


def _sdf2_and_grad(spec: ToolSpec, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact 2D signed distance (negative inside) and its gradient at points p (M, 2)."""
    m = p.shape[0]
    best = np.full(m, np.inf)
    q = np.zeros_like(p)
    fnorm = np.zeros_like(p)
    inside = np.ones(m, dtype=bool)
    for s, e, n in _segments(spec):
        d = e - s
        t = np.clip(((p - s) @ d) / float(d @ d), 0.0, 1.0)
        qq = s + t[:, None] * d
        dist = np.linalg.norm(p - qq, axis=1)
        upd = dist < best
        best = np.where(upd, dist, best)
        q[upd] = qq[upd]
        fnorm[upd] = n
        inside &= (p - s) @ n <= 0.0
    c = spec.fillet_center_m
    if c is not None:
        rho = spec.edge_radius_m
        v = p - c
        r = np.linalg.norm(v, axis=1)
        th0, span = _arc_angles(spec)
        phi = np.mod(np.arctan2(v[:, 1], v[:, 0]) - th0, 2.0 * math.pi)
        on_arc = (phi <= span) & (r > 0.0)
        dist = np.where(on_arc, np.abs(r - rho), np.inf)
        upd = dist < best
        best = np.where(upd, dist, best)
        safe_r = np.where(r > 0.0, r, 1.0)
        u = v / safe_r[:, None]
        q[upd] = c + rho * u[upd]
        fnorm[upd] = u[upd]
        # the tip region beyond the chord of the fillet and outside the circle is not tool
        t_r, t_c = spec.tangent_points_m
        b = (c - 0.5 * (t_r + t_c))
        beyond = (p - t_c) @ b < 0.0
        inside &= ~(beyond & (r > rho))
    sdf = np.where(inside, -best, best)
    diff = p - q
    nd = np.linalg.norm(diff, axis=1)
    scale = max(spec.height_m, spec.length_m)
    ok = nd > 1e-12 * scale
    grad = fnorm.copy()
    sgn = np.where(inside, -1.0, 1.0)
    grad[ok] = diff[ok] * (sgn[ok] / nd[ok])[:, None]
    return sdf, grad


def _as_points(points, dim: int) -> tuple[np.ndarray, tuple]:
    p = np.asarray(points, dtype=float)
    if p.shape[-1] != dim:
        raise ValueError(f"points must have shape (..., {dim}), got {p.shape}")
    return p.reshape(-1, dim), p.shape[:-1]


def signed_distance_2d(spec: ToolSpec, points_xz) -> np.ndarray:
    """Exact signed distance (m) from points (..., 2) = (x, z) to the tool section.

    Negative inside, zero on the boundary, positive outside; exact for the
    straight faces and the circular fillet (not the meshed chords).
    """
    p, shape = _as_points(points_xz, 2)
    return _sdf2_and_grad(spec, p)[0].reshape(shape)


def sdf_gradient_2d(spec: ToolSpec, points_xz) -> np.ndarray:
    """Gradient of :func:`signed_distance_2d`, shape (..., 2): the unit outward
    normal of the nearest boundary point (|grad| = 1 everywhere)."""
    p, shape = _as_points(points_xz, 2)
    return _sdf2_and_grad(spec, p)[1].reshape(shape + (2,))


def _sdf3_and_grad(spec: ToolSpec, p: np.ndarray):
    d2, g2 = _sdf2_and_grad(spec, p[:, [0, 2]])
    dy = p[:, 1] - spec.y_center_m
    sy = np.where(dy >= 0.0, 1.0, -1.0)
    wy = np.abs(dy) - 0.5 * spec.width_m
    # exact SDF of an extrusion: min(max(d2, wy), 0) + |(max(d2, 0), max(wy, 0))|
    o2, oy = np.maximum(d2, 0.0), np.maximum(wy, 0.0)
    out = np.hypot(o2, oy)
    sdf = np.minimum(np.maximum(d2, wy), 0.0) + out
    grad = np.zeros_like(p)
    both = (d2 > 0.0) & (wy > 0.0)
    use2 = ~both & (d2 >= wy)
    usey = ~both & ~use2
    grad[use2, 0], grad[use2, 2] = g2[use2, 0], g2[use2, 1]
    grad[usey, 1] = sy[usey]
    if np.any(both):
        grad[both, 0] = g2[both, 0] * o2[both] / out[both]
        grad[both, 2] = g2[both, 1] * o2[both] / out[both]
        grad[both, 1] = sy[both] * oy[both] / out[both]
    return sdf, grad


def signed_distance(spec: ToolSpec, points_m) -> np.ndarray:
    """Exact signed distance (m) from points (..., 3) to the 3D tool prism
    (negative inside).  Extrusion formula, with w = (d2(x, z), |y - y_c| - W/2):
    sdf = min(max(w_1, w_2), 0) + |max(w, 0)|."""
    p, shape = _as_points(points_m, 3)
    return _sdf3_and_grad(spec, p)[0].reshape(shape)


def sdf_gradient(spec: ToolSpec, points_m) -> np.ndarray:
    """Gradient (..., 3) of :func:`signed_distance`: unit outward normal of the
    nearest surface point."""
    p, shape = _as_points(points_m, 3)
    return _sdf3_and_grad(spec, p)[1].reshape(shape + (3,))


# ---- 3D mesh -----------------------------------------------------------------------
def tool_mesh(spec: ToolSpec) -> TriangleMesh:
    """Closed, outward-oriented triangle mesh of the 3D tool prism.

    The section outline (:func:`section_outline`, K vertices) is placed at
    y0 = y_c - W/2 and y1 = y_c + W/2; each end cap is a fan around its
    centroid (K triangles each) and each outline edge gives two side
    triangles, 4K triangles in all (4 (n_arc + 4) with a fillet, 16 sharp).
    """
    o = section_outline(spec)
    k = o.shape[0]
    y0 = spec.y_center_m - 0.5 * spec.width_m
    y1 = spec.y_center_m + 0.5 * spec.width_m
    cen = o.mean(axis=0)
    ring0 = np.column_stack([o[:, 0], np.full(k, y0), o[:, 1]])
    ring1 = np.column_stack([o[:, 0], np.full(k, y1), o[:, 1]])
    pts = np.vstack([ring0, ring1, [[cen[0], y0, cen[1]], [cen[0], y1, cen[1]]]])
    c0, c1 = 2 * k, 2 * k + 1
    i = np.arange(k)
    j = (i + 1) % k
    cap0 = np.column_stack([np.full(k, c0), i, j])  # outline is CCW seen from -y: normal -y
    cap1 = np.column_stack([np.full(k, c1), k + j, k + i])
    side_a = np.column_stack([i, k + j, j])
    side_b = np.column_stack([i, k + i, k + j])
    return TriangleMesh(pts, np.vstack([cap0, cap1, side_a, side_b]))


def tool_band_mesh(spec: ToolSpec, n_strips: int) -> TriangleMesh:
    """The tool's side surface without end caps, cut across y into ``n_strips`` equal strips.

    For a scene periodic across y whose period is the tool's width ``W``: the band tiles the
    period, so the tool has no ends, and each triangle spans ``W / n_strips`` in y.  (A
    periodic collider, such as YADE's, refuses a body longer than half the period, which a
    triangle spanning the whole width would be.)  The outline's K edges give 2 K triangles
    per strip, outward-oriented as in :func:`tool_mesh`; the band is open at its two y ends,
    which the periodicity closes.
    """
    if int(n_strips) != n_strips or n_strips < 1:
        raise ValueError(f"n_strips must be a positive integer, got {n_strips!r}")
    n = int(n_strips)
    o = section_outline(spec)
    k = o.shape[0]
    ys = spec.y_center_m - 0.5 * spec.width_m + spec.width_m * np.arange(n + 1) / n
    pts = np.vstack([np.column_stack([o[:, 0], np.full(k, y), o[:, 1]]) for y in ys])
    i = np.arange(k)
    j = (i + 1) % k
    tris = []
    for s in range(n):
        a, b = s * k, (s + 1) * k
        tris.append(np.column_stack([a + i, b + j, a + j]))
        tris.append(np.column_stack([a + i, b + i, b + j]))
    return TriangleMesh(pts, np.vstack(tris))
