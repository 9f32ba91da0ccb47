"""Image-based 2D indentation: model from image, crack bookkeeping, densification, modes."""
from __future__ import annotations

import io
import math

import numpy as np
import pytest

from tbcrun.config import ConfigError, replace
from yade_scripts.indentation import (IndentationConfig, area_fraction_grid, contact_zone,
                                      crack_depth_quantile_m, damage_mode, indenter_mass_factor,
                                      material_area_change_m2,
                                      quick_config, sheet_thickness_m)


def test_model_column_fraction_matches_the_image():
    from geometry.microstructure import synthetic_ebpvd_image

    cfg = quick_config(radius_m=2.5e-6)
    syn = synthetic_ebpvd_image(width_px=300, height_px=100, pixel_size_m=1e-6,
                                column_fraction=cfg.column_fraction, seed=cfg.image_seed)
    layout = cfg.layout()
    assert abs(layout.column_fraction_by_area() - syn.column_fraction) < 0.02


def test_density_scaling_refused_for_impacts():
    with pytest.raises(ConfigError, match=r"mass_scale = 10 with mode='impact'.*sqrt\(mass_scale\) = 3.16"):
        quick_config(mode="impact", mass_scale=10.0)
    assert quick_config(mode="quasistatic", mass_scale=10.0).mass_scale == 10.0


def test_bad_image_input_refused(tmp_path):
    with pytest.raises(ConfigError, match="an image needs its pixel size"):
        IndentationConfig(image="micrograph.png")
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not an image")
    with pytest.raises(ValueError, match="(?i)read"):
        quick_config(image=str(bad), pixel_size_m=1e-6).layout()
    blank = tmp_path / "blank.png"
    import cv2

    cv2.imwrite(str(blank), np.full((100, 300), 128, np.uint8))
    with pytest.raises(ValueError, match="(?i)blank|contrast"):
        quick_config(image=str(blank), pixel_size_m=1e-6).layout()


def test_area_fraction_grid_exact():
    # two discs of radius 1 inside cell (0, 0) of a 4 x 4 cell, one inside cell (1, 0)
    xz = np.array([[1.0, 1.0], [2.0, 2.0], [5.5, 1.5]])
    phi = area_fraction_grid(xz, np.ones(3), np.array([0.0, 4.0, 8.0]), np.array([0.0, 4.0]))
    assert phi[0, 0] == pytest.approx(2 * math.pi / 16) and phi[1, 0] == pytest.approx(math.pi / 16)


def test_area_fraction_grid_splits_a_disc_on_a_border():
    # a disc centred on the border x = 4 puts half its area on each side (symmetric lattice)
    edges = np.array([0.0, 4.0, 8.0])
    phi = area_fraction_grid(np.array([[4.0, 2.0]]), np.array([1.0]), edges, np.array([0.0, 4.0]))
    assert phi[0, 0] == pytest.approx(phi[1, 0]) == pytest.approx(math.pi / 32)
    # a small move shifts a small fraction: the chord area moved is about 2 r dx
    dx = 0.1
    phi2 = area_fraction_grid(np.array([[4.0 + dx, 2.0]]), np.array([1.0]), edges,
                              np.array([0.0, 4.0]), samples=40)
    assert (phi2[1, 0] - phi2[0, 0]) * 16 == pytest.approx(2 * (2 * dx), rel=0.05)


def test_contact_zone_radius():
    # 10 µm cells; R = 200 µm pressed 2 µm: a = sqrt(2 R d) = 28.3 µm, zone radius 3a = 84.9 µm
    xe, ze = np.arange(0.0, 1001e-6, 10e-6), np.arange(0.0, 201e-6, 10e-6)
    z = contact_zone(xe, ze, 500e-6, 200e-6, 200e-6, 2e-6)
    xc, zc = 0.5 * (xe[:-1] + xe[1:]), 0.5 * (ze[:-1] + ze[1:])
    dist = np.hypot(xc[:, None] - 500e-6, zc[None, :] - 200e-6)
    L = 3 * math.sqrt(2 * 200e-6 * 2e-6)
    assert np.array_equal(z, dist <= L) and z.sum() > 0
    assert not z[np.argmin(np.abs(xc - 700e-6)), -1]          # 200 µm to the side: outside
    # no depth: two cells around the contact point
    z0 = contact_zone(xe, ze, 500e-6, 200e-6, 200e-6, 0.0)
    assert np.array_equal(z0, dist <= 20e-6)


def _lattice(n=20, a=10e-6):
    """Triangular lattice of n x n points, spacing a: every Delaunay triangle has area sqrt(3)/4 a²."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    return np.column_stack([(i + 0.5 * (j % 2)).ravel() * a, (j * math.sqrt(3) / 2).ravel() * a])


def test_material_area_change_is_lagrangian():
    p0 = _lattice()
    c, L, edge = (100e-6, 160e-6), 60e-6, 15e-6
    tri_area = math.sqrt(3) / 4 * 1e-10
    # a rigid move (a dent of the whole block) loses no material area
    moved = material_area_change_m2(p0, p0 + [3e-6, -7e-6], c, L, edge)
    assert moved["change"] == pytest.approx(0.0, abs=1e-22) and moved["noise"] == pytest.approx(0.0, abs=1e-22)
    # an affine compaction by 10 % in z scales every triangle by det F = 0.9
    F = material_area_change_m2(p0, p0 * [1.0, 0.9], c, L, edge)
    n_zone = round(F["area0"] / tri_area)
    assert n_zone > 10 and F["area0"] == pytest.approx(n_zone * tri_area)
    assert F["change"] == pytest.approx(-0.1 * F["area0"]) and F["noise"] == pytest.approx(0.0, abs=1e-22)
    # the noise is the outside scatter times sqrt(N)
    jitter = np.random.default_rng(1).normal(0.0, 0.3e-6, p0.shape)
    far = np.hypot(p0[:, 0] - c[0], p0[:, 1] - c[1]) > L + 20e-6
    J = material_area_change_m2(p0, p0 + jitter * far[:, None], c, L, edge)
    assert J["change"] == pytest.approx(0.0, abs=1e-22) and J["noise"] > 0.01 * tri_area * math.sqrt(n_zone)
    # triangles with an edge longer than max_edge (across a gap) are not material
    whole = material_area_change_m2(p0, p0, c, 1.0, edge)["area0"]
    assert whole == pytest.approx(2 * 19 * 19 * tri_area)             # 2 (n-1)² triangles
    gap = p0 + np.where(p0[:, [0]] > 96e-6, 40e-6, 0.0) * [1.0, 0.0]  # split after column 9
    G = material_area_change_m2(gap, gap, c, 1.0, edge)
    assert G["area0"] == pytest.approx(whole - 2 * 19 * tri_area)    # the 38 across the gap go
    with pytest.raises(ValueError, match="same discs"):
        material_area_change_m2(p0, p0[:5], c, L, edge)


def test_damage_mode_rule():
    d, coat, zone = 10e-6, 200e-6, 1e-8                    # particle diameter, top coat, zone area

    def mode(depth=20e-6, n=5, comp=0.0, noise=1e-12, debond=0.0):
        return damage_mode(crack_depth_m=depth, coat_m=coat, coat_cracks=n, compaction_m2=comp,
                           compaction_noise_m2=noise, zone_area_m2=zone, debond_m=debond,
                           d_particle_m=d)

    big = 0.05 * zone                                      # 5 % of the zone lost, noise 1e-12
    assert mode(debond=3 * d) == "III"                     # delamination
    assert mode(depth=160e-6, comp=big) == "III"           # through-thickness cracks
    assert mode(comp=big, debond=3 * d) == "III"           # compacted, but debonded
    assert mode(depth=50e-6, n=300, comp=big) == "II"      # crushing cracks count
    assert mode(depth=0.0, n=0, comp=big) == "II"          # compaction alone
    assert mode(depth=120e-6, comp=big) == "I"             # cracks below mid-coat
    assert mode(comp=0.005 * zone) == "I"                  # under 1 % of the zone: not compacted
    assert mode(comp=big, noise=big / 2) == "I"            # within 3 noise levels: not compacted
    assert mode(comp=-big) == "I"                          # dilation is not compaction
    assert mode() == "I"
    assert mode(debond=1.5 * d) == "I"                     # one short debond
    assert mode(depth=0.0, n=0) == "none"                  # undamaged
    assert mode(depth=0.0, n=0, comp=0.005 * zone) == "none"
    assert mode(depth=0.0, n=0, debond=0.5 * d) == "I"     # one interface bond


def test_crack_depth_quantile_ignores_a_few_deep_cracks():
    # 19 cracks in the top 10 µm and one 190 µm deep: 90 % lie above 10 µm
    z = np.concatenate([np.linspace(190e-6, 199e-6, 19), [10e-6]])
    assert crack_depth_quantile_m(z, 200e-6) == pytest.approx(np.quantile(200e-6 - z, 0.9))
    assert crack_depth_quantile_m(z, 200e-6) < 11e-6       # the deepest crack is 190 µm down
    assert crack_depth_quantile_m(np.array([]), 200e-6) == 0.0


def test_sheet_thickness_and_plane_strain_mass_factor():
    # equal spheres: a sphere of radius r has the mass of a disc of thickness 4r/3
    assert sheet_thickness_m(np.full(7, 5e-6)) == pytest.approx(4 / 3 * 5e-6, rel=1e-12)
    # radii 1 and 2: 4/3 (1 + 8) / (1 + 4)
    assert sheet_thickness_m(np.array([1.0, 2.0])) == pytest.approx(4 / 3 * 9 / 5, rel=1e-12)
    # cylinder share rho pi R^2 (4r/3) over ball 4/3 pi R^3 rho = r / R
    assert indenter_mass_factor(np.full(3, 5e-6), 25e-6) == pytest.approx(0.2, rel=1e-12)


@pytest.mark.yade
@pytest.mark.parametrize("rule", ["plane_strain", "sphere"])
def test_impactor_mass_per_unit_thickness(tmp_path, rule):
    from yade import O

    from yade_scripts.indentation import build

    cfg = quick_config(mode="impact", indenter_radius_m=40e-6, speed_m_per_s=10.0,
                       mass_scale=1.0, indenter_mass=rule)
    scene = build(cfg)
    m = O.bodies[scene["indenter"]].state.mass
    R, rho = cfg.indenter_radius_m, cfg.indenter_density_kg_m3 * cfg.mass_scale
    if rule == "sphere":
        assert m == pytest.approx(4 / 3 * math.pi * R ** 3 * rho, rel=1e-9)
    else:  # a cylinder's share of the slab the sheet stands for, slab thickness from the radii
        r = np.array([O.bodies[i].shape.radius for i in scene["ids"]])
        t = 4 / 3 * np.sum(r ** 3) / np.sum(r ** 2)
        assert m == pytest.approx(math.pi * R ** 2 * t * rho, rel=1e-9)
        # the sheet's mass per unit area is that of the slab of the coating's density
        mass = sum(O.bodies[i].state.mass for i in scene["ids"])
        area = math.pi * np.sum(r ** 2)
        assert mass / area == pytest.approx(scene["material"].density_kg_m3 * t, rel=1e-9)


@pytest.mark.yade
def test_quick_indentation_records_every_crack(tmp_path):
    from yade_scripts.indentation import run

    out = run(quick_config(max_depth_m=6e-6), tmp_path)
    counts = out["bond_counts"]
    # one line per crack in JCFpm's file, and the same total as its counters
    assert len(out["cracks"]) == counts["tensile"] + counts["shear"] > 0
    assert np.sum(out["cracks"][:, 3] == 2) == counts["shear"]
    # the ball reached the requested depth and pushes up on the coating's resistance
    assert out["max_depth_m"] == pytest.approx(6e-6, rel=0.05)
    assert out["max_force_N"] > 0
    assert 0 <= out["broken_interface_bonds"] <= out["interface_bonds"]
    assert out["mode"] in ("I", "II", "III", "none")
    # quasi-static: the end of the stroke is the deepest point, so nothing has relaxed
    assert np.array_equal(out["phi_end"], out["phi_deepest"])
    assert out["residual_densified_contact_area_m2"] == out["densified_contact_area_m2"]
    assert out["compaction_end_m2"] == out["compaction_deepest_m2"] and out["compaction_zone_area_m2"] > 0
    assert np.array_equal(out["xz_end_m"], out["xz_deepest_m"])
    # the longest debond: at least one bond spacing once a bond broke, at most the width
    spacing = 300e-6 / out["interface_bonds"]
    if out["broken_interface_bonds"]:
        assert 0.5 * spacing < out["longest_debond_m"] <= 300e-6 + 2 * spacing
    # ParaView files: the deepest frame has a field per particle, the cracks one per crack
    import meshio

    deep = meshio.read(tmp_path / "particles_deepest.vtu")
    assert len(deep.points) == out["n_particles"]
    assert np.allclose(deep.points[:, [0, 2]], out["xz_deepest_m"])
    assert np.allclose(deep.point_data["sigma_1_Pa"], out["sigma_1_Pa"])
    assert len(meshio.read(tmp_path / "cracks.vtu").points) == len(out["cracks"])
    comp = meshio.read(tmp_path / "compaction_end.vtu")      # the material triangles at the end
    lost = comp.cell_data["area_lost_fraction"][0]
    assert len(lost) == len(comp.cells_dict["triangle"]) > 0 and np.all(np.isfinite(lost))
    ball = meshio.read(tmp_path / "indenter.vtu")
    # the ball's lowest point is the deepest depth below the initial top surface
    top = float(np.max(out["xz0_m"][:, 1] + out["radii_m"]))
    assert top - (ball.points[0, 2] - ball.point_data["radius_m"][0]) == \
        pytest.approx(out["max_depth_m"], rel=1e-9)


@pytest.mark.yade
def test_calibrated_cohfrict_indentation_tracks_every_crack(tmp_path):
    from yade_scripts.indentation import run

    out = run(quick_config(params="tbc", max_depth_m=6e-6), tmp_path)
    assert out["material"].law == "cohfrict"
    counts = out["bond_counts"]
    cr = out["cracks"]
    # the crack list is the tracker's: tensile (gone) + shear (cohesion broken)
    assert np.sum(cr[:, 3] == 1) == counts["tensile"] and np.sum(cr[:, 3] == 2) == counts["shear"]
    assert out["bonds"] - counts["intact"] == counts["tensile"] + counts["shear"]


@pytest.mark.yade
def test_ch7_quick_single_run(tmp_path):
    from studies.ch7_indentation import STUDY
    from tbcrun import run_study

    cfg = STUDY.config(quick=True, data={"quasistatic_radii_m": [25e-6], "impacts": [],
                                           "seed_repeats": []})
    out = run_study(STUDY, cfg, results_root=tmp_path / "r", reports_root=tmp_path / "p",
                    executor="inline", stream=io.StringIO())
    assert [o.status for o in out] == ["done"]
    html = (tmp_path / "p" / "ch7" / "index.html").read_text()
    assert "maps_indent-R25um.png" in html and "force_depth.png" in html


def test_ch7_report_refuses_runs_of_an_earlier_scene():
    from types import SimpleNamespace

    from studies.ch7_indentation import STUDY, report

    old = SimpleNamespace(spec=SimpleNamespace(name="impact-R25um-v20"), metrics={"mode": "I"})
    with pytest.raises(ConfigError, match="--rerun 'impact-R25um-v20'"):
        report(STUDY.config(quick=True), [old], None)


def test_ch7_design_impacts_in_physical_time_for_each_material():
    from studies.ch7_indentation import STUDY, design

    cfg = STUDY.config()
    runs = {r.name: r.config for r in design(cfg)}
    impacts = {k: c for k, c in runs.items() if c.mode == "impact" and "-seed" not in k}
    assert len(impacts) == len(cfg.impacts) * (1 + len(cfg.impact_materials))
    assert all(c.mass_scale == 1.0 and c.indenter_mass == "plane_strain" for c in impacts.values())
    assert all(c.mass_scale == cfg.scene.mass_scale for c in runs.values() if c.mode == "quasistatic")
    for r, v in cfg.impacts:
        base = impacts[f"impact-R{r * 1e6:g}um-v{v:g}"]
        assert (base.column_strength_factor, base.interface_strength_factor,
                base.column_porosity) == (cfg.scene.column_strength_factor,
                                          cfg.scene.interface_strength_factor, 0.0)
        assert base.crush_stress_Pa == 0.0
        for name, fc, fi, phi, sc in cfg.impact_materials:
            var = impacts[f"impact-R{r * 1e6:g}um-v{v:g}-{name}"]
            assert (var.column_strength_factor, var.interface_strength_factor,
                    var.column_porosity, var.crush_stress_Pa) == (fc, fi, phi, sc)
            assert (var.indenter_radius_m, var.speed_m_per_s) == (r, v)
    with pytest.raises(ConfigError, match="column_porosity = 0.9"):
        STUDY.config(data={"impact_materials": [["x", 1.0, 2.0, 0.9, 0.0]]})
    with pytest.raises(ConfigError, match="crush_stress_Pa = -1"):
        STUDY.config(data={"impact_materials": [["x", 1.0, 2.0, 0.0, -1.0]]})
    # the repeats: the same impact and material on other packings, nothing else changed
    (r, v, name), = cfg.seed_repeats
    for seed in cfg.repeat_seeds:
        rep = runs[f"impact-R{r * 1e6:g}um-v{v:g}-{name}-seed{seed}"]
        assert rep == replace(impacts[f"impact-R{r * 1e6:g}um-v{v:g}-{name}"], packing_seed=seed)
    with pytest.raises(ConfigError, match="material 'nope' is not one of"):
        STUDY.config(data={"seed_repeats": [[200e-6, 30.0, "nope"]]})
    with pytest.raises(ConfigError, match="'calibrated' names the calibrated"):
        STUDY.config(data={"impact_materials": [["calibrated", 10.0, 2.0, 0.0, 0.0]]})
    with pytest.raises(ConfigError, match="is not one of the impacts"):
        STUDY.config(data={"seed_repeats": [[100e-6, 30.0, "calibrated"]]})


def test_ch7_fidelity_variants_are_the_stated_reductions():
    from studies.ch7_fidelity import STUDY, IndentationFidelityConfig, variant

    cfg = IndentationFidelityConfig()
    ref = cfg.reference
    assert variant(cfg, "r10").radius_m == pytest.approx(2 * ref.radius_m)
    assert variant(cfg, "mass100").mass_scale == pytest.approx(10 * ref.mass_scale)
    win = variant(cfg, "window-r2.5")
    assert (win.width_m, win.substrate_thickness_m, win.radius_m) == \
        (cfg.window_width_m, cfg.window_substrate_m, ref.radius_m / 2)
    specs = STUDY.design(cfg)
    assert specs[0].name == "reference" and len({s.run_id for s in specs}) == 6
    with pytest.raises(ConfigError, match="unknown \\['finer'\\]"):
        IndentationFidelityConfig(fidelities=("reference", "finer"))


@pytest.mark.yade
def test_ch7_fidelity_quick_counts_and_report(tmp_path):
    """Particle counts follow the area / radius² scaling; the chart and table are written."""
    import json

    from studies.ch7_fidelity import STUDY
    from tbcrun import run_study

    cfg = STUDY.config(quick=True)
    out = {o.spec.name: o for o in run_study(
        STUDY, cfg, results_root=tmp_path / "r", reports_root=tmp_path / "p",
        executor="inline", stream=io.StringIO())}
    assert all(o.ok for o in out.values())
    ref, r10, win = (out[k].metrics for k in ("reference", "r10", "window"))
    # twice the radius: four times fewer discs (random packing of the same area fraction)
    assert ref["n_particles"] / r10["n_particles"] == pytest.approx(4.0, rel=0.15)
    sc = cfg.reference
    area = lambda w, s: w * (sc.top_coat_thickness_m * sc.column_fraction + s)  # noqa: E731
    expect = area(sc.width_m, sc.substrate_thickness_m) / area(cfg.window_width_m,
                                                               cfg.window_substrate_m)
    assert ref["n_particles"] / win["n_particles"] == pytest.approx(expect, rel=0.15)
    for m in (ref, r10, win):
        assert m["force_per_thickness_N_per_m"] == pytest.approx(
            m["max_force_N"] / (2 * m["radius_m"]))
        assert m["max_force_N"] > 0
    page = tmp_path / "p" / "ch7-fidelity"
    for chart in ("speed_accuracy", "particles_accuracy", "cost_accuracy"):
        assert (page / f"{chart}.png").is_file()
    fid = json.loads((page / "metrics.json").read_text())["fidelity"]
    assert fid["r10"]["particle_steps"] == r10["n_particles"] * r10["steps"]
    assert fid["reference"]["force/thickness_change"] == 0.0
    assert fid["r10"]["force/thickness_change"] > 0.0


@pytest.mark.yade
def test_column_strength_factor_scales_only_the_column_bonds():
    from yade import O

    from yade_scripts.indentation import COATING, INTERFACE, build

    def adhesions(factor):
        sc = build(quick_config(params="tbc", column_strength_factor=factor))
        out = {}
        for (a, b), cls in sc["bond_class"].items():
            it = O.interactions[a, b]
            out.setdefault(cls, []).append(it.phys.normalAdhesion / it.phys.kn)  # a stretch, m
        return {k: np.mean(v) for k, v in out.items()}

    one, three = adhesions(1.0), adhesions(3.0)
    assert three[COATING] == pytest.approx(3.0 * one[COATING], rel=1e-12)
    assert three[INTERFACE] == pytest.approx(one[INTERFACE], rel=1e-12)


def test_a_changed_image_is_a_new_run(tmp_path):
    import cv2

    from tbcrun import RunSpec

    path = tmp_path / "micro.png"
    img = np.zeros((40, 60), np.uint8)
    img[:, ::6] = 255
    cv2.imwrite(str(path), img)
    spec = lambda: RunSpec("r", IndentationConfig(image=str(path), pixel_size_m=1e-6))  # noqa: E731
    first = spec().run_id
    assert spec().run_id == first
    img[:, 1::6] = 255
    cv2.imwrite(str(path), img)
    assert spec().run_id != first
    with pytest.raises(ConfigError, match="cannot read"):
        RunSpec("r", IndentationConfig(image=str(tmp_path / "none.png"), pixel_size_m=1e-6)).run_id


def test_column_pores_take_the_stated_fraction_of_column_discs_only():
    from geometry.microstructure import COLUMN, INTERCOLUMNAR, SUBSTRATE
    from yade_scripts.indentation import column_pores

    label = np.array([COLUMN] * 1000 + [INTERCOLUMNAR] * 300 + [SUBSTRATE] * 700)
    pores = column_pores(label, 0.15, seed=4)
    assert pores.sum() == 150 and np.all(label[pores] == COLUMN)
    assert np.array_equal(column_pores(label, 0.15, seed=4), pores)      # seeded
    assert not np.array_equal(column_pores(label, 0.15, seed=5), pores)
    assert not column_pores(label, 0.0, seed=4).any()
    with pytest.raises(ConfigError, match="column_porosity"):
        quick_config(column_porosity=0.5)


@pytest.mark.yade
def test_porous_columns_lose_that_share_of_their_discs():
    from geometry.microstructure import COLUMN
    from yade_scripts.indentation import build

    dense = build(quick_config())
    porous = build(quick_config(column_porosity=0.2))
    n_dense, n_porous = (int(np.sum(sc["label"] == COLUMN)) for sc in (dense, porous))
    assert n_porous == n_dense - round(0.2 * n_dense)
    assert np.sum(porous["label"] != COLUMN) == np.sum(dense["label"] != COLUMN)


def test_longest_debond_is_the_longest_contiguous_run():
    from yade_scripts.indentation import longest_debond_m

    x = np.arange(10.0) * 2e-6          # bonds every 2 µm, given out of order
    rng = np.random.default_rng(0)
    order = rng.permutation(10)
    broken = np.zeros(10, bool)
    broken[[2, 3, 4, 7]] = True
    # bonds 2-4: from 4 to 8 µm plus one spacing = 6 µm; the single bond 7 counts 2 µm
    assert longest_debond_m(x[order], broken[order]) == pytest.approx(6e-6)
    assert longest_debond_m(x, np.zeros(10, bool)) == 0.0
    every_other = np.arange(10) % 2 == 0
    assert longest_debond_m(x, every_other) == pytest.approx(2e-6)  # scattered: one spacing


def test_crushed_radius_keeps_the_solid_share_of_the_area():
    from yade_scripts.bonded_material import crushed_radius_m, in_plane_pressure_Pa

    r = crushed_radius_m(np.array([2.5e-6, 5e-6]), 0.2)
    assert np.allclose((r / [2.5e-6, 5e-6]) ** 2, 0.8, rtol=1e-15, atol=0)
    assert crushed_radius_m(3e-6, 0.0) == 3e-6
    with pytest.raises(ValueError, match="porosity"):
        crushed_radius_m(3e-6, 1.0)
    # YADE's per-particle stress is negative in compression; p > 0 compresses the disc
    assert in_plane_pressure_Pa(-2e8, -4e8) == pytest.approx(3e8, rel=1e-15)
    assert in_plane_pressure_Pa(1e8, -1e8) == 0.0


@pytest.mark.yade
def test_crushing_changes_nothing_until_a_disc_crushes(tmp_path):
    from yade_scripts.indentation import run

    base = run(quick_config(max_depth_m=4e-6), tmp_path / "off")
    never = run(quick_config(max_depth_m=4e-6, crush_stress_Pa=1e30), tmp_path / "never")
    assert never["crushed_discs"] == 0
    assert np.array_equal(base["force_N"], never["force_N"])
    assert np.array_equal(base["xz_end_m"], never["xz_end_m"])
    assert np.array_equal(base["cracks"], never["cracks"])


@pytest.mark.yade
def test_crushed_discs_shrink_once_and_keep_their_mass(tmp_path):
    from yade import O

    from geometry.microstructure import SUBSTRATE
    from yade_scripts.indentation import build, run

    cfg = quick_config(max_depth_m=6e-6, crush_stress_Pa=2e8, crush_porosity=0.3)
    mass0 = {i: O.bodies[i].state.mass for i in build(cfg)["ids"]}
    out = run(cfg, tmp_path)
    ids = sorted(mass0)
    r_end = np.array([O.bodies[i].shape.radius for i in ids])
    m_end = np.array([O.bodies[i].state.mass for i in ids])
    r0 = out["radii_m"]
    shrunk = r_end < r0
    assert 0 < shrunk.sum() == out["crushed_discs"] < len(ids)
    # once, to sqrt(1 - φ) of the initial radius; every other disc untouched; no mass lost
    assert np.allclose(r_end[shrunk], r0[shrunk] * math.sqrt(0.7), rtol=1e-14, atol=0)
    assert np.array_equal(r_end[~shrunk], r0[~shrunk])
    assert np.array_equal(m_end, [mass0[i] for i in ids])
    # only the top coat crushes
    assert not np.any(shrunk & (np.asarray(out["label"]) == SUBSTRATE))
    assert len(out["crushed_xz0_m"]) == out["crushed_discs"]


def test_an_impact_still_pressed_in_is_told_apart_from_a_rebound_and_a_dent():
    from studies.ch7_indentation import end_force_share, still_pressed

    force = np.array([0.0, 2.0, 4.0, 1.0])
    assert end_force_share(force) == 0.25
    assert end_force_share(np.zeros(3)) == 0.0
    assert still_pressed([0.0, 3e-6, 5e-6, 4e-6], force)               # loaded at the end
    assert not still_pressed([0.0, 3e-6, 5e-6, -1e-6], force)          # rebounded off the surface
    assert not still_pressed([0.0, 3e-6, 5e-6, 4e-6], [0.0, 2.0, 4.0, 0.1])  # resting in its dent
