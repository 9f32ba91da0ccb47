"""Wedge tool: angles, fillet, watertight mesh, volume, exact SDF and its gradient, file output."""

import math

import meshio
import numpy as np
import pytest

from geometry.mesh import write_mesh
from geometry.tool import (
    ToolSpec,
    place_tool,
    sdf_gradient,
    sdf_gradient_2d,
    section_outline,
    signed_distance,
    signed_distance_2d,
    tool_band_mesh,
    tool_mesh,
)

SPECS = [
    ToolSpec(rake_angle_deg=26.6, clearance_angle_deg=18.4, edge_radius_m=0.0),
    ToolSpec(rake_angle_deg=26.6, clearance_angle_deg=18.4, edge_radius_m=10e-6),
    ToolSpec(rake_angle_deg=11.6, clearance_angle_deg=18.4, edge_radius_m=10e-6, tip_x_m=3e-5, tip_z_m=-2e-5, y_center_m=1e-4),
    ToolSpec(rake_angle_deg=-10.0, clearance_angle_deg=7.0, edge_radius_m=5e-6, width_m=50e-6),
]


def _side_normals(spec):
    m = tool_mesh(spec)
    n = m.face_normals()
    side = np.abs(n[:, 1]) < 1e-12
    return np.unique(np.round(n[side], 12), axis=0)


@pytest.mark.parametrize("alpha, gamma", [(26.6, 18.4), (11.6, 18.4), (-10.0, 7.0), (0.0, 0.0)])
def test_face_normals_give_rake_and_clearance_angles(alpha, gamma):
    spec = ToolSpec(rake_angle_deg=alpha, clearance_angle_deg=gamma, length_m=80e-6)
    normals = _side_normals(spec)
    assert len(normals) == 4  # clearance, back, top, rake
    rake = normals[np.argmin(normals[:, 0])]  # the leading face: most negative x
    assert rake[0] < 0.0  # rake face faces -x, the direction of travel
    assert math.degrees(math.atan2(rake[2], -rake[0])) == pytest.approx(alpha, abs=1e-9)
    clear = normals[np.argmin(normals[:, 2])]  # the bottom face
    assert math.degrees(math.atan2(clear[0], -clear[2])) == pytest.approx(gamma, abs=1e-9)
    assert spec.wedge_angle_deg == pytest.approx(90.0 - alpha - gamma)


def test_fillet_on_circle_and_tangent_to_both_faces():
    s = SPECS[1]
    a, g = math.radians(26.6), math.radians(18.4)
    beta = math.pi / 2 - a - g
    c = s.fillet_center_m
    # centre on the bisector at rho / sin(beta/2) from the sharp tip
    assert np.linalg.norm(c) == pytest.approx(10e-6 / math.sin(beta / 2), rel=1e-12)
    arc = section_outline(s)[: s.n_arc + 1]
    assert np.allclose(np.linalg.norm(arc - c, axis=1), 10e-6, rtol=1e-12, atol=0)
    t_r, t_c = s.tangent_points_m
    n_r = np.array([-math.cos(a), math.sin(a)])
    n_c = np.array([math.sin(g), -math.cos(g)])
    # tangent points lie on the face lines through the tip ...
    assert abs(t_r @ n_r) < 1e-18 and abs(t_c @ n_c) < 1e-18
    # ... and the radius there is along the face normal (tangency), so the centre is rho from each face
    assert np.allclose((t_r - c) / 10e-6, n_r, atol=1e-12)
    assert np.allclose((t_c - c) / 10e-6, n_c, atol=1e-12)
    assert -(c @ n_r) == pytest.approx(10e-6, rel=1e-12)
    assert -(c @ n_c) == pytest.approx(10e-6, rel=1e-12)
    # the arc lies inside the sharp wedge, lowest point C_z - rho above the tip
    assert s.lowest_z_m == pytest.approx(c[1] - 10e-6, rel=1e-12)
    assert 0.0 < s.lowest_z_m < 10e-6


@pytest.mark.parametrize("spec", SPECS)
def test_mesh_watertight_oriented_outward(spec):
    m = tool_mesh(spec)
    k = 4 if spec.edge_radius_m == 0 else spec.n_arc + 4
    assert m.n_triangles == 4 * k
    assert m.edge_check() == (True, True)
    # convex solid: every outward normal points away from an interior point
    inner = np.array([spec.tip_x_m + 0.6 * spec.length_m, spec.y_center_m, spec.tip_z_m + 0.6 * spec.height_m])
    assert signed_distance(spec, inner) < 0
    p = m.points_m[m.triangles].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", m.face_normals(), p - inner) > 0)


def test_sharp_volume_hand_computed():
    s = SPECS[0]
    H = L = 100e-6
    corners = np.array([[0, 0], [L, L * math.tan(math.radians(18.4))], [L, H], [H * math.tan(math.radians(26.6)), H]])
    x, z = corners[:, 0], corners[:, 1]
    shoelace = 0.5 * np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z)
    assert s.section_area_m2() == pytest.approx(shoelace, rel=1e-13)
    assert tool_mesh(s).volume_m3() == pytest.approx(shoelace * 400e-6, rel=1e-12)


@pytest.mark.parametrize("spec", SPECS[1:])
def test_fillet_volume(spec):
    rho, n = spec.edge_radius_m, spec.n_arc
    beta = math.radians(spec.wedge_angle_deg)
    sharp = ToolSpec(**{**spec.__dict__, "edge_radius_m": 0.0})
    # removed area: kite (tip, tangent points, centre) minus the sector of angle pi - beta
    removed = rho * (rho / math.tan(beta / 2)) - 0.5 * (math.pi - beta) * rho**2
    assert sharp.section_area_m2() - spec.section_area_m2() == pytest.approx(removed, rel=1e-9)
    dth = (math.pi - beta) / n
    chords = n * 0.5 * rho**2 * (dth - math.sin(dth))  # area between arc and its chords
    vol = tool_mesh(spec).volume_m3()
    assert vol == pytest.approx((spec.section_area_m2() - chords) * spec.width_m, rel=1e-11)
    assert vol == pytest.approx(spec.volume_m3(), rel=1e-4)


@pytest.mark.parametrize("spec", SPECS)
def test_sdf_zero_on_mesh_vertices_and_sign(spec):
    m = tool_mesh(spec)
    assert np.max(np.abs(signed_distance(spec, m.points_m))) < 1e-18
    rng = np.random.default_rng(3)
    # points scaled toward an interior point are inside, points pushed outward are outside
    inner = np.array([spec.tip_x_m + 0.6 * spec.length_m, spec.y_center_m, spec.tip_z_m + 0.6 * spec.height_m])
    v = m.points_m[rng.integers(0, m.points_m.shape[0], 200)]
    assert np.all(signed_distance(spec, inner + 0.9 * (v - inner)) < 0)
    assert np.all(signed_distance(spec, inner + 1.1 * (v - inner)) > 0)


def test_sdf_hand_computed_sharp():
    s = SPECS[0]  # tip at origin, y in [-200, 200] um
    a, g = math.radians(26.6), math.radians(18.4)
    u_r, n_r = np.array([math.sin(a), math.cos(a)]), np.array([-math.cos(a), math.sin(a)])
    u_c, n_c = np.array([math.cos(g), math.sin(g)]), np.array([math.sin(g), -math.cos(g)])
    beta = math.pi / 2 - a - g
    b = (u_r + u_c) / np.linalg.norm(u_r + u_c)
    d = 3e-6
    pts2 = np.array(
        [
            [0.0, -d],  # straight below the tip: nearest is the tip
            [-d, 0.0],  # straight ahead of the tip
            50e-6 * u_r + d * n_r,  # in front of the rake face
            40e-6 * u_c + d * n_c,  # under the clearance face
            d * b,  # inside, on the bisector
            [100e-6 + d, 90e-6],  # behind the back face
        ]
    )
    want = np.array([d, d, d, d, -d * math.sin(beta / 2), d])
    assert np.allclose(signed_distance_2d(s, pts2), want, rtol=1e-10, atol=1e-18)
    p3 = np.column_stack([pts2[:, 0], np.full(6, 7e-6), pts2[:, 1]])
    assert np.allclose(signed_distance(s, p3), want, rtol=1e-10, atol=1e-18)
    # beyond the side face y = 200 um, and beyond the edge rake/side
    assert signed_distance(s, [60e-6, 200e-6 + d, 50e-6]) == pytest.approx(d, rel=1e-12)
    e = np.array([50e-6 * u_r[0] + d * n_r[0], 200e-6 + 4e-6, 50e-6 * u_r[1] + d * n_r[1]])
    assert signed_distance(s, e) == pytest.approx(5e-6, rel=1e-10)


def test_sdf_hand_computed_fillet():
    s = SPECS[1]
    c = s.fillet_center_m
    assert signed_distance_2d(s, c) == pytest.approx(-10e-6, rel=1e-12)
    assert signed_distance_2d(s, c + [0.0, -10e-6 - 2e-6]) == pytest.approx(2e-6, rel=1e-10)
    # the sharp tip point is now outside, at |P0 - C| - rho
    assert signed_distance_2d(s, [0.0, 0.0]) == pytest.approx(np.linalg.norm(c) - 10e-6, rel=1e-12)


@pytest.mark.parametrize("spec", SPECS)
def test_gradient_unit_and_matches_finite_differences(spec):
    rng = np.random.default_rng(11)
    lo = np.array([spec.tip_x_m - 40e-6, spec.y_center_m - spec.width_m / 2 - 30e-6, spec.tip_z_m - 30e-6])
    hi = np.array([spec.tip_x_m + spec.length_m + 30e-6, spec.y_center_m + spec.width_m / 2 + 30e-6, spec.tip_z_m + spec.height_m + 30e-6])
    p = rng.uniform(lo, hi, (4000, 3))
    g = sdf_gradient(spec, p)
    assert np.allclose(np.linalg.norm(g, axis=1), 1.0, atol=1e-12)
    h = 1e-10
    fd = np.stack([(signed_distance(spec, p + h * e) - signed_distance(spec, p - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    err = np.linalg.norm(fd - g, axis=1)
    assert np.mean(err > 1e-4) < 0.005  # only points on the medial axis (ties) may differ
    # 2D gradient on the rake face is the rake normal
    a = math.radians(spec.rake_angle_deg)
    t_r, _ = spec.tangent_points_m
    q = t_r + 20e-6 * np.array([math.sin(a), math.cos(a)])
    assert np.allclose(sdf_gradient_2d(spec, q), [-math.cos(a), math.sin(a)], atol=1e-12)


def test_2d_sdf_is_the_3d_mid_section():
    s = SPECS[2]
    rng = np.random.default_rng(5)
    xz = rng.uniform([-50e-6, -60e-6], [200e-6, 120e-6], (500, 2))
    p3 = np.column_stack([xz[:, 0], np.full(500, s.y_center_m), xz[:, 1]])
    # the half-width (200 um) exceeds every inside depth of the section, so on the mid-plane 3D = 2D
    assert np.all(signed_distance_2d(s, xz) > -s.width_m / 2)
    assert np.allclose(signed_distance(s, p3), signed_distance_2d(s, xz), rtol=0, atol=1e-18)


def test_place_tool_sets_depth():
    s = place_tool(SPECS[1], lowest_z_m=150e-6 - 25e-6, leading_x_m=450e-6)
    assert s.lowest_z_m == pytest.approx(125e-6, rel=1e-12)
    assert s.leading_x_m == pytest.approx(450e-6, rel=1e-12)
    m = tool_mesh(s)
    # meshed arc: chords lie above the exact lowest point by at most rho (1 - cos(dtheta/2))
    dth = math.radians(180.0 - s.wedge_angle_deg) / s.n_arc
    assert 125e-6 - 1e-15 <= m.points_m[:, 2].min() <= 125e-6 + 10e-6 * (1 - math.cos(dth / 2))
    assert signed_distance(s, [500e-6, s.y_center_m, 125e-6 - 1e-6]) > 0  # cuts no deeper than 25 um


@pytest.mark.parametrize(
    "kw, name",
    [
        (dict(rake_angle_deg=95.0), "rake_angle_deg"),
        (dict(clearance_angle_deg=-1.0), "clearance_angle_deg"),
        (dict(rake_angle_deg=60.0, clearance_angle_deg=30.0), "rake_angle_deg"),
        (dict(edge_radius_m=-1e-6), "edge_radius_m"),
        (dict(edge_radius_m=1e-4), "edge_radius_m"),
        (dict(height_m=0.0), "height_m"),
        (dict(length_m=400e-6), "length_m"),
        (dict(width_m=-1.0), "width_m"),
        (dict(n_arc=0), "n_arc"),
        (dict(tip_x_m=float("nan")), "tip_x_m"),
    ],
)
def test_bad_tool_refused(kw, name):
    with pytest.raises(ValueError, match=name):
        ToolSpec(**kw)


def test_points_shape_checked():
    with pytest.raises(ValueError, match="points"):
        signed_distance(SPECS[0], np.zeros((4, 2)))


@pytest.mark.parametrize("suffix", [".stl", ".vtk", ".vtu"])
def test_files_round_trip(tmp_path, suffix):
    m = tool_mesh(SPECS[1])
    path = write_mesh(m, tmp_path / f"tool{suffix}")
    back = meshio.read(path)
    tri = back.get_cells_type("triangle")
    assert tri.shape == (m.n_triangles, 3)
    assert np.allclose(back.points[tri], m.points_m[m.triangles], rtol=1e-14, atol=0)
    if suffix == ".stl":
        assert path.read_text().startswith("solid")


def test_write_mesh_suffix_checked(tmp_path):
    with pytest.raises(ValueError, match="path"):
        write_mesh(tool_mesh(SPECS[0]), tmp_path / "tool.obj")


@pytest.mark.yade
def test_yade_ymport_loads_stl(tmp_path):
    yade = pytest.importorskip("yade")  # noqa: F841
    from yade import ymport

    for spec in SPECS[:2]:
        m = tool_mesh(spec)
        path = write_mesh(m, tmp_path / "tool.stl")
        facets = ymport.stl(str(path))
        assert len(facets) == m.n_triangles


@pytest.mark.parametrize("spec", SPECS)
@pytest.mark.parametrize("n", [1, 4])
def test_band_mesh_is_the_prism_side_in_strips(spec, n):
    """The periodic tool: the prism's side surface (its area less the two end caps), the same
    outward normals, each triangle within one strip W / n wide, no end caps."""
    band, prism = tool_band_mesh(spec, n), tool_mesh(spec)
    k = section_outline(spec).shape[0]
    assert band.n_triangles == 2 * k * n
    side = prism.face_areas_m2().sum() - 2 * spec.section_area_m2()
    assert band.face_areas_m2().sum() == pytest.approx(side, rel=1e-12)
    normals = np.unique(np.round(band.face_normals(), 9), axis=0)
    assert (np.abs(normals[:, 1]) < 1e-12).all()          # no cap: nothing faces +-y
    pn = prism.face_normals()
    assert {tuple(v) for v in normals} == {tuple(v) for v in
                                          np.unique(np.round(pn[np.abs(pn[:, 1]) < 1e-12], 9), axis=0)}
    y = band.points_m[band.triangles][:, :, 1]
    assert np.ptp(y, axis=1).max() == pytest.approx(spec.width_m / n, rel=1e-12)
    y0 = spec.y_center_m - spec.width_m / 2
    assert y.min() == pytest.approx(y0) and y.max() == pytest.approx(y0 + spec.width_m)
    with pytest.raises(ValueError, match="positive integer"):
        tool_band_mesh(spec, 0)
