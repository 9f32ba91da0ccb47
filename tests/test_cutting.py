"""DEM cutting scene: chip finding, failure-mode rule, bond bookkeeping, the quick study."""
from __future__ import annotations

import io
import math

import numpy as np
import pytest

from tbcrun.config import ConfigError
from yade_scripts.cutting import (CuttingConfig, chip_statistics, failure_mode, find_chips,
                                  quick_config)


def test_find_chips_on_a_known_graph():
    # 0-1-2 bonded to the fixed particle 0; 3-4 a chip of two; 5 alone; 6-7-8 a chip of three
    bonds = np.array([[0, 1], [1, 2], [3, 4], [6, 7], [7, 8]])
    fixed = np.zeros(9, bool)
    fixed[0] = True
    chip = find_chips(9, bonds, fixed)
    assert (chip[:3] == -1).all()
    groups = {tuple(np.flatnonzero(chip == c)) for c in set(chip[chip >= 0])}
    assert groups == {(3, 4), (5,), (6, 7, 8)}
    stats = chip_statistics(chip, np.ones(9), fine_max=2)
    assert stats["n_chips"] == 3 and stats["removed_mass_kg"] == 6.0
    assert stats["fine_mass_share"] == pytest.approx(3 / 6)  # chips of 2 and 1 particles
    assert stats["largest_chip_particles"] == 3


def test_broken_bonds_by_site_on_a_known_layout():
    from yade_scripts.cutting import broken_by_site

    # 2 x 2 columns (id = iy nx + ix); bodies 0-1 in column 0, 2 in 1, 3 in 2, 4 in 3
    column_of = {0: 0, 1: 0, 2: 1, 3: 2, 4: 3}
    initial = [(0, 1), (1, 2), (0, 3), (2, 4), (3, 4), (1, 4)]
    broken = {(1, 2): "shear", (0, 3): "tensile", (1, 4): "tensile", (3, 4): "shear"}
    s = broken_by_site(initial, broken, column_of, nx=2)
    assert s["column"] == {"bonds": 1, "tensile": 0, "shear": 0}
    assert s["x_face"] == {"bonds": 2, "tensile": 0, "shear": 2}      # (1, 2), (3, 4)
    assert s["y_face"] == {"bonds": 3, "tensile": 2, "shear": 0}      # (0, 3), (2, 4), (1, 4)


def test_broken_bonds_by_row_on_a_known_layout():
    from studies.ch6_fidelity import _per_width
    from yade_scripts.cutting import broken_by_row

    # 2 x 3 columns (id = iy nx + ix): bodies 0-1 in row 0, 2-3 in row 1, 4-5 in row 2
    column_of = {0: 0, 1: 1, 2: 2, 3: 3, 4: 4, 5: 5}
    initial = [(0, 1), (2, 3), (4, 5), (1, 3), (3, 5), (0, 4)]
    broken = {(0, 1): "tensile", (2, 3): "shear", (4, 5): "tensile", (1, 3): "shear",
              (0, 4): "tensile"}
    rows = broken_by_row(initial, broken, column_of, nx=2, ny=3, wrapped=[(4, 0)])
    assert rows == [{"bonds": 1, "tensile": 1, "shear": 0}, {"bonds": 1, "tensile": 0, "shear": 1},
                    {"bonds": 1, "tensile": 1, "shear": 0}]     # y faces (1,3), (3,5), (0,4) in none
    # per width: the inner row of a model with free sides, every row of a bounded one
    free = CuttingConfig(nx=2, ny=3)
    m = _per_width({"broken_by_row": rows}, free)
    assert m["broken_shear_inner_rows_per_m"] == pytest.approx(1 / 50e-6)
    assert m["broken_tensile_inner_rows_per_m"] == 0.0
    m = _per_width({"broken_by_row": rows}, CuttingConfig(nx=2, ny=3, periodic_y=True))
    assert m["broken_tensile_inner_rows_per_m"] == pytest.approx(2 / 150e-6)
    assert "broken_tensile_inner_rows_per_m" not in _per_width({"broken_by_row": rows[:2]},
                                                               CuttingConfig(nx=2, ny=2))


def test_failure_mode_rule():
    assert failure_mode(0.7, 0.1) == "brittle"
    assert failure_mode(0.1, 0.2) == "ductile"
    assert failure_mode(0.1, 0.8) == "mixed"   # fine debris but cracks open in tension
    assert failure_mode(0.4, 0.2) == "mixed"


def test_bad_cutting_config_refused():
    with pytest.raises(ConfigError, match="depth_m = 0.00015: must be < height_m - fixed_layer_m"):
        CuttingConfig(depth_m=150e-6)
    with pytest.raises(ConfigError, match="interface = 'glued': must be one of"):
        CuttingConfig(interface="glued")


@pytest.mark.yade
@pytest.mark.parametrize("interface", ["none", "weak"])
def test_quick_cut_conserves_bonds_and_mass(tmp_path, interface):
    from yade_scripts.cutting import run

    cfg = quick_config(interface=interface, mass_scale=100.0, travel_m=25e-6, vtk_every_m=0.0)
    out = run(cfg, tmp_path)
    # every bond present after the interface choice is either intact or counted broken
    broken = int(out["tensile"][-1] + out["shear"][-1])
    assert broken > 0
    assert out["bonds"] - out["bonds_intact_end"] == broken
    if interface == "none":
        assert out["bonds"] < out["bonds_created"]   # the cross-column bonds are gone
    else:
        assert out["bonds"] == out["bonds_created"]
    # the tool pushes against -x motion: the mean horizontal force on it is positive
    assert out["force_x_N"].mean() > 0
    # removed mass: chips are whole particles of the coating
    chips = out["chips"]
    assert 0 <= chips["removed_mass_kg"] < 439 * 4e-12
    assert chips["fine_mass_share"] + chips["chunk_mass_share"] == pytest.approx(1.0)
    assert (tmp_path / "final_particles.vtu").stat().st_size > 1000


@pytest.mark.yade
def test_boundary_walls_touch_the_layer_without_overlap(tmp_path):
    """side_walls and end_wall: facets in the planes of the outermost particle surfaces (y
    faces; the leading x face, the one the tool moves towards), so no wall starts loaded."""
    from yade import O

    from yade_scripts.cutting import build

    cfg = quick_config(side_walls=True, end_wall=True, vtk_every_m=0.0)
    scene = build(cfg, tmp_path)
    lay = scene["layer"]
    pos, r = lay.positions_m, lay.radii_m
    verts = [np.array([O.bodies[i].state.pos + O.bodies[i].shape.vertices[k] for k in range(3)])
             for i in scene["wall_ids"]]
    assert len(verts) == 6                                  # two facets per wall
    planes = sorted({("x", round(v[0, 0], 12)) if np.ptp(v[:, 0]) < 1e-12 else
                     ("y", round(v[0, 1], 12)) for v in verts})
    assert planes == sorted([("x", round(float(np.min(pos[:, 0] - r)), 12)),
                             ("y", round(float(np.min(pos[:, 1] - r)), 12)),
                             ("y", round(float(np.max(pos[:, 1] + r)), 12))])
    O.step()
    walls = set(scene["wall_ids"])
    loaded = [i for i in O.interactions if i.isReal and (i.id1 in walls or i.id2 in walls)
              and i.geom.penetrationDepth > 1e-9 * cfg.radius_m]
    assert not loaded


def test_periodic_row_refuses_walls_and_wraps_its_y_faces():
    from yade_scripts.cutting import broken_by_site

    with pytest.raises(ConfigError, match="periodic_y and side_walls exclude each other"):
        CuttingConfig(periodic_y=True, side_walls=True)
    assert quick_config(periodic_y=True).tool_spec().width_m == pytest.approx(50e-6)
    # one row: a bond to a particle's image crosses the row's y face, whatever the columns
    column_of = {0: 0, 1: 0, 2: 1}
    s = broken_by_site([(0, 1), (1, 2), (0, 2)], {(0, 1): "tensile"}, column_of, nx=2,
                       wrapped=[(1, 0)])
    assert s["y_face"] == {"bonds": 1, "tensile": 1, "shear": 0}
    assert s["column"]["bonds"] == 0 and s["x_face"]["bonds"] == 2


@pytest.mark.yade
def test_periodic_row_bonds_exactly_the_pairs_across_its_period(tmp_path, brute_force_bonds):
    """periodic_y: YADE's periodic collider bonds every pair with d < f (R1 + R2), counting the
    images one period W away in y, and no other; a bond to an image is an interface bond on a y
    face.  The reference is the brute-force count over the layer's positions."""
    from yade_scripts import bonded_material as bm
    from yade_scripts.cutting import build

    cfg = quick_config(periodic_y=True, params="tbc", interface="weak", vtk_every_m=0.0)
    scene = build(cfg, tmp_path)
    lay, ids = scene["layer"], scene["ids"]
    f = scene["material"].bonding_range
    w = cfg.ny * cfg.column_width_m
    direct, across = brute_force_bonds(lay.positions_m, lay.radii_m, f, w)
    expect_wrapped = {(ids[a], ids[b]) for a, b in across}
    assert len(expect_wrapped) > 20
    assert scene["wrapped_pairs"] == expect_wrapped
    bonds = bm.bond_pairs()
    assert len(bonds) == len(direct) + len(expect_wrapped)
    assert scene["cross_column_pairs"] == scene["interface_changed"]
    # the tool: strips of a quarter column tiling the period exactly
    from yade import O

    ys = np.array([[(O.bodies[i].state.pos + O.bodies[i].shape.vertices[k])[1] for k in range(3)]
                   for i in scene["tool_ids"]])
    assert ys.min() == pytest.approx(0.0, abs=1e-15) and ys.max() == pytest.approx(w)
    assert np.ptp(ys, axis=1).max() == pytest.approx(w / 4)


@pytest.mark.yade
def test_periodic_row_cut_breaks_its_y_faces(tmp_path):
    from yade_scripts.cutting import run

    cfg = quick_config(periodic_y=True, params="tbc", interface="weak", mass_scale=100.0,
                       travel_m=25e-6, vtk_every_m=0.0)
    out = run(cfg, tmp_path)
    site = out["broken_by_site"]
    assert sum(v["bonds"] for v in site.values()) == out["bonds"]
    for k in ("tensile", "shear"):
        assert sum(v[k] for v in site.values()) == out[k][-1]
    # the one row holds every bond but those to its images
    (row,) = out["broken_by_row"]
    assert row == {k: site["column"][k] + site["x_face"][k] for k in row}
    assert site["y_face"]["bonds"] > 20
    assert site["y_face"]["tensile"] + site["y_face"]["shear"] > 0
    assert out["bonds"] - out["bonds_intact_end"] == out["tensile"][-1] + out["shear"][-1]


@pytest.mark.yade
def test_calibrated_cohfrict_cut_conserves_bonds(tmp_path):
    from yade_scripts.cutting import run

    cfg = quick_config(params="tbc", mass_scale=100.0, travel_m=25e-6, vtk_every_m=0.0)
    out = run(cfg, tmp_path)
    assert out["material"].law == "cohfrict"
    broken = int(out["tensile"][-1] + out["shear"][-1])
    assert broken > 0 and out["bonds"] - out["bonds_intact_end"] == broken
    assert out["tensile"][-1] > 0  # the calibrated set fails in tension too
    # by site: every bond and every broken one sits in a column or on an x face (one row)
    site = out["broken_by_site"]
    assert sum(v["bonds"] for v in site.values()) == out["bonds"]
    assert site["y_face"] == {"bonds": 0, "tensile": 0, "shear": 0}
    for k in ("tensile", "shear"):
        assert sum(v[k] for v in site.values()) == out[k][-1]
    assert (site["x_face"]["bonds"] > 0) == (cfg.interface == "weak")   # "none" erases them
    # the ParaView fields: each broken bond is counted on both of its particles
    import meshio

    f = meshio.read(tmp_path / "final_particles.vtu").point_data
    assert f["broken_bonds"].sum() == 2 * broken
    assert f["broken_tensile"].sum() == 2 * out["tensile"][-1]
    assert f["broken_shear"].sum() == 2 * out["shear"][-1]


@pytest.mark.yade
def test_ch6_quick_single_run(tmp_path):
    from studies.ch6_cutting import STUDY
    from tbcrun import run_study

    cfg = STUDY.config(quick=True, data={"depths_m": [15e-6], "speeds_m_per_s": [2.0],
                                         "scene": {"travel_m": 25e-6}, "scatter_packings": []})
    assert cfg.scene.periodic_y and cfg.scene.params == "tbc"   # the production model, small
    out = run_study(STUDY, cfg, results_root=tmp_path / "r", reports_root=tmp_path / "p",
                    executor="inline", stream=io.StringIO())
    assert [o.status for o in out] == ["done"]
    m = out[0].metrics
    assert m["failure_mode"] in ("ductile", "mixed", "brittle")
    assert m["cutting_energy_J"] > 0
    assert m["column_period_s"] == pytest.approx(50e-6 / 2.0)
    page = (tmp_path / "p" / "ch6" / "index.html").read_text()
    assert "0.702 µm" in page and "forces_bonds.png" in page


def test_fidelity_variants_are_the_stated_reductions():
    from studies.ch6_fidelity import STUDY, FidelityConfig, _per_width, run_cost, variant

    ref = CuttingConfig(nx=8, ny=6)
    assert variant(ref, "slab").ny == 1 and not variant(ref, "slab").side_walls
    walls = variant(ref, "slab-walls-mass10")
    assert (walls.ny, walls.side_walls, walls.mass_scale) == (1, True, 10.0)
    assert (variant(ref, "row3-walls").ny, variant(ref, "row3-walls").side_walls) == (3, True)
    assert run_cost(variant(ref, "row2-walls"), ref) == pytest.approx(1 / 3)
    assert (variant(ref, "short").nx, variant(ref, "short").travel_m) == (4, ref.travel_m)
    assert variant(ref, "coarse").radius_m == pytest.approx(1.5 * ref.radius_m)
    # particle-steps: a sixth of the particles, sqrt(10) fewer steps
    assert run_cost(walls, ref) == pytest.approx(1 / 6 / 10 ** 0.5)
    assert run_cost(variant(ref, "coarse"), ref) == pytest.approx(1.5 ** -4)
    per = variant(ref, "slab-periodic")
    assert (per.ny, per.periodic_y, per.side_walls) == (1, True, False)
    assert (variant(ref, "row2-periodic").ny, variant(ref, "row2-periodic").periodic_y) == (2, True)
    # the reference ensemble is archived (studies/archive): the default design skips its runs
    # unless asked to rerun them
    specs = STUDY.design(FidelityConfig(rerun_archived=True))
    assert [s.name for s in specs][:3] == ["reference-p0", "reference-p1", "reference-p3"]
    assert len({s.run_id for s in specs}) == 12 and {s.config.packing_seed for s in specs} == {0, 1, 3}
    assert [s.name for s in STUDY.design(FidelityConfig())] == [s.name for s in specs[3:]]
    assert {s.config.interface for s in specs} == {"weak"}     # lateral bonds: see ch6_cutting
    # judged against another fidelity, the archived full model is still shown, not rerun
    other = FidelityConfig(fidelities=("row6-periodic", "slab-periodic", "reference"),
                           judge_against="row6-periodic")
    assert [s.name for s in STUDY.design(other)] == [
        f"{f}-p{k}" for f in ("row6-periodic", "slab-periodic") for k in (0, 1, 3)]
    m = _per_width({"mean_force_x_N": 3.0, "peak_force_x_N": 6.0, "broken_tensile": 30,
                    "chips": {"removed_mass_kg": 1e-9}}, ref)
    assert m["mean_force_x_N_per_m"] == pytest.approx(3.0 / 300e-6)
    assert m["broken_tensile_per_m"] == pytest.approx(30 / 300e-6)
    assert m["removed_mass_kg_per_m"] == pytest.approx(1e-9 / 300e-6)
    # breaks in columns and on x faces: the totals less those on y faces
    site = {"y_face": {"bonds": 40, "tensile": 10, "shear": 20}}
    m = _per_width({"broken_tensile": 30, "broken_shear": 50, "broken_by_site": site}, ref)
    assert m["broken_tensile_columns_x_faces_per_m"] == pytest.approx(20 / 300e-6)
    assert m["broken_shear_columns_x_faces_per_m"] == pytest.approx(30 / 300e-6)
    assert m["y_face_broken_fraction"] == pytest.approx(0.75)
    one_row = _per_width({"broken_tensile": 30, "broken_shear": 50}, variant(ref, "slab-walls"))
    assert one_row["broken_shear_columns_x_faces_per_m"] == pytest.approx(50 / 50e-6)
    assert math.isnan(one_row["y_face_broken_fraction"])
    extra = STUDY.design(FidelityConfig(reduced_packings=(4, 5), rerun_archived=True))
    assert sorted(s.name for s in extra if s.name.startswith("slab-periodic")) == [
        f"slab-periodic-p{k}" for k in (0, 1, 3, 4, 5)]
    assert sorted(s.name for s in extra if s.name.startswith("reference")) == [
        "reference-p0", "reference-p1", "reference-p3"]
    with pytest.raises(ConfigError, match="distinct seeds not in packings"):
        FidelityConfig(reduced_packings=(3, 4))
    with pytest.raises(ConfigError, match="unknown \\['faster'\\]"):
        FidelityConfig(fidelities=("reference", "faster"))
    with pytest.raises(ConfigError, match="must include judge_against = .reference."):
        FidelityConfig(fidelities=("slab",))


def test_ensemble_acceptance_rule():
    from studies._ensembles import compare_ensembles, mean_sd

    m, sd, n = mean_sd([1.0, 2.0, 3.0, float("nan")])
    assert (m, n) == (2.0, 3) and sd == pytest.approx(1.0)
    groups = {"reference": [{"f": 9.0}, {"f": 10.0}, {"f": 11.0}],     # mean 10, sd 1
              "inside_sd": [{"f": 11.0}, {"f": 10.6}, {"f": 11.4}],    # mean 11: within sd 1
              "inside_tol": [{"f": 8.9}, {"f": 9.0}, {"f": 9.1}],      # -1.0 = 10 %: the band
              "outside": [{"f": 13.0}, {"f": 14.0}]}                   # +35 %
    rows = {r["variant"]: r for r in compare_ensembles(groups, {"F": lambda q: q["f"]},
                                                        "reference", tolerance=0.10)}
    assert rows["inside_sd"]["quantities"]["F"]["change"] == pytest.approx(0.10)
    assert rows["inside_sd"]["accepted"] and rows["inside_tol"]["accepted"]
    assert not rows["outside"]["accepted"]
    assert rows["outside"]["quantities"]["F"]["band"] == pytest.approx(1.0)
    # a tight reference: the 10 % tolerance is the band
    tight = {"reference": [{"f": 10.0}, {"f": 10.01}], "v": [{"f": 10.9}, {"f": 11.1}]}
    (r0, r1) = compare_ensembles(tight, {"F": lambda q: q["f"]}, "reference", 0.10)
    assert r1["quantities"]["F"]["band"] == pytest.approx(1.0005) and r1["accepted"]
    with pytest.raises(KeyError, match="reference 'ref'"):
        compare_ensembles(groups, {"F": lambda q: q["f"]}, "ref")
    # an archived reference ensemble (mean, sd, n) judges as its runs would
    stats = {"F": (10.0, 1.0, 3)}
    arch = compare_ensembles(dict(groups, reference=[]), {"F": lambda q: q["f"]}, "reference",
                             0.10, archived={"reference": stats})
    for a, b in zip(arch, compare_ensembles(groups, {"F": lambda q: q["f"]}, "reference", 0.10)):
        assert a["accepted"] == b["accepted"] and a["runs"] == b["runs"]
        for k in ("mean", "sd", "n", "change", "band"):
            assert a["quantities"]["F"][k] == pytest.approx(b["quantities"]["F"][k])
    assert arch[0]["archived"] and not arch[1]["archived"]
    # an archived variant that is not the reference: its row shows the archive, judged against
    # the reference's runs (the archived full model judged against a periodic block, say)
    out = compare_ensembles(dict(groups, outside=[]), {"F": lambda q: q["f"]}, "reference",
                            0.10, archived={"outside": {"F": (13.5, 0.7071, 2)}})
    o = next(r for r in out if r["variant"] == "outside")
    assert o["archived"] and o["runs"] == 2 and not o["accepted"]
    assert o["quantities"]["F"]["change"] == pytest.approx(0.35)
    assert o["quantities"]["F"]["band"] == pytest.approx(1.0)
    # a quantity the reference lacks judges nothing; one the variant lacks refuses it
    two = {"F": lambda q: q["f"], "G": lambda q: q["g"]}
    rows = compare_ensembles({"reference": [{"f": 10.0}], "v": [{"f": 10.5, "g": 1.0}]}, two,
                             "reference")
    assert rows[1]["quantities"]["G"]["accepted"] is None and rows[1]["accepted"]
    rows = compare_ensembles({"reference": [{"f": 10.0, "g": 1.0}], "v": [{"f": 10.5}]}, two,
                             "reference")
    assert rows[1]["quantities"]["G"]["accepted"] is False and not rows[1]["accepted"]


def test_archived_ensemble_is_found_by_its_run_ids(tmp_path):
    import json

    from studies._ensembles import archived_ensemble, ensemble_record

    runs = [{"f": 9.0}, {"f": 11.0}]
    rec = ensemble_record("reference", ["reference-p1-bb", "reference-p0-aa"], runs,
                          {"F": lambda q: q["f"]}, measured="2026-12-24", cpu="test")
    assert rec["quantities"]["F"] == [10.0, pytest.approx(2 ** 0.5), 2]
    path = tmp_path / "archive.json"
    path.write_text(json.dumps({"ensembles": [rec]}))
    assert archived_ensemble(path, "reference", ["reference-p0-aa", "reference-p1-bb"]) == rec
    assert archived_ensemble(path, "reference", ["reference-p0-aa"]) is None   # another design
    assert archived_ensemble(path, "reference", ["reference-p0-XX", "reference-p1-bb"]) is None
    assert archived_ensemble(tmp_path / "none.json", "reference", []) is None


@pytest.mark.yade
def test_ch6_fidelity_quick_ensembles(tmp_path):
    import json

    from studies.ch6_fidelity import STUDY
    from tbcrun import run_study

    cfg = STUDY.config(quick=True)
    out = run_study(STUDY, cfg, results_root=tmp_path / "r", reports_root=tmp_path / "p",
                    executor="inline", stream=io.StringIO())
    assert [o.status for o in out] == ["done"] * 4
    metrics = json.loads((tmp_path / "p" / "ch6-fidelity" / "metrics.json").read_text())
    ref = [o.metrics["mean_force_x_N_per_m"] for o in out if o.spec.name.startswith("reference")]
    fid = metrics["fidelity"]
    assert fid["reference"]["quantities"]["mean F_x (N/m)"]["mean"] == pytest.approx(np.mean(ref))
    assert fid["reference"]["quantities"]["mean F_x (N/m)"]["sd"] == pytest.approx(np.std(ref, ddof=1))
    slab = fid["slab-walls"]["quantities"]["mean F_x (N/m)"]
    assert slab["change"] == pytest.approx(slab["mean"] / np.mean(ref) - 1.0)
    # the walled slab is one row of the reference's two: half the particles
    n = {o.spec.name: o.metrics["n_particles"] for o in out}
    assert n["slab-walls-p0"] < 0.6 * n["reference-p0"]
    page = (tmp_path / "p" / "ch6-fidelity" / "index.html").read_text()
    assert "speed_accuracy.png" in page and "chip_sizes.png" in page


# ---------------------------------------------------------------- checkpoints and stability
class _Interrupt(Exception):
    """Stands for a kill in the middle of a run (raised from the progress callback)."""


def _short_cut(**over):
    base = dict(params="tbc", mass_scale=100.0, travel_m=20e-6, vtk_every_m=0.0,
                samples_per_m=4e6)
    base.update(over)
    return quick_config(**base)


@pytest.mark.yade
def test_interrupted_cut_resumes_from_its_checkpoint_to_round_off(tmp_path):
    from yade_scripts import checkpoint
    from yade_scripts.cutting import run

    cfg = _short_cut()
    whole = run(cfg, tmp_path / "whole")
    calls = []

    def stop_late(fraction, msg):   # a kill after at least two checkpoints were written
        calls.append(fraction)
        if len(calls) == 3:
            raise _Interrupt

    with pytest.raises(_Interrupt):
        run(cfg, tmp_path / "cut", progress=stop_late, checkpoint_every_s=1e-9)
    meta = checkpoint.read_meta(tmp_path / "cut" / "checkpoint")
    assert 0 < meta["iteration"] < whole["steps"]
    resumed = run(cfg, tmp_path / "resumed", resume_from=[tmp_path / "cut"])
    assert resumed["resumed_from_step"] == meta["iteration"] - 1   # O.iter counts the bonding step
    assert resumed["steps"] == whole["steps"]
    # the same history, sample for sample, to round-off of the force sums
    np.testing.assert_array_equal(resumed["t_s"], whole["t_s"])
    scale = np.abs(whole["force_x_N"]).max()
    assert np.abs(resumed["force_x_N"] - whole["force_x_N"]).max() < 1e-6 * scale
    assert np.abs(resumed["force_z_N"] - whole["force_z_N"]).max() < 1e-6 * scale
    assert abs(int(resumed["tensile"][-1]) - int(whole["tensile"][-1])) <= 1
    assert abs(int(resumed["shear"][-1]) - int(whole["shear"][-1])) <= 1
    assert resumed["work_in_J"] == pytest.approx(whole["work_in_J"], rel=1e-6)
    assert resumed["work_step_J"] == pytest.approx(whole["work_step_J"], rel=1e-6)
    # another configuration's checkpoint is refused, never resumed
    with pytest.raises(checkpoint.CheckpointMismatch, match="refusing to resume"):
        run(_short_cut(depth_m=16e-6), tmp_path / "other", resume_from=[tmp_path / "cut"])


def test_checkpoint_interval_from_the_environment(monkeypatch):
    from yade_scripts import checkpoint

    monkeypatch.delenv(checkpoint.ENV_EVERY, raising=False)
    assert checkpoint.every_s_from_env() == checkpoint.DEFAULT_EVERY_S
    monkeypatch.setenv(checkpoint.ENV_EVERY, "12.5")
    assert checkpoint.every_s_from_env() == 12.5
    for bad in ("soon", "-1"):
        monkeypatch.setenv(checkpoint.ENV_EVERY, bad)
        with pytest.raises(ValueError, match="TBC_CHECKPOINT_EVERY_S"):
            checkpoint.every_s_from_env()


def test_run_context_finds_the_archived_attempts_newest_first(tmp_path):
    from tbcrun.runs import RunContext

    for name in ("001-running", "003-failed", "002-running"):
        (tmp_path / "attempts" / name).mkdir(parents=True)
    ctx = RunContext(outdir=tmp_path, seed=0, run_id="x")
    assert [p.name for p in ctx.checkpoint_candidates()] == [
        tmp_path.name, "003-failed", "002-running", "001-running"]


def test_energy_and_time_step_checks_name_the_cause():
    from yade_scripts.bonded_material import UnstableRun
    from yade_scripts.cutting import (DT_FACTOR_LIMIT, ENERGY_GROWTH_LIMIT, check_energy,
                                      check_time_step)

    check_energy(1.0, 1.0 / ENERGY_GROWTH_LIMIT, 1e-12, 10)   # at the threshold: accepted
    with pytest.raises(UnstableRun, match="energy growth at step 10"):
        check_energy(1.0 + 1e-9, 1.0 / ENERGY_GROWTH_LIMIT, 0.0, 10)
    check_time_step(DT_FACTOR_LIMIT * 1e-9, 1e-9, 5)
    with pytest.raises(UnstableRun, match="above the measured stable limit"):
        check_time_step(DT_FACTOR_LIMIT * 1.001e-9, 1e-9, 5)


@pytest.mark.yade
def test_killed_study_resumes_when_started_again(tmp_path):
    """`tbcrun run ch6` killed (SIGKILL, as a stopped machine) after a checkpoint: started
    again, it archives the interrupted attempt, resumes from its checkpoint and gives the
    result of an uninterrupted run."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from studies.ch6_cutting import STUDY
    from tbcrun import run_study

    repo = Path(__file__).resolve().parents[1]
    over = {"depths_m": [15e-6], "speeds_m_per_s": [2.0], "scene": {"travel_m": 20e-6},
            "scatter_packings": []}
    args = [sys.executable, "-m", "tbcrun", "run", "ch6", "--quick", "--workers", "1",
            "--set", "depths_m=[15e-6]", "--set", "speeds_m_per_s=[2.0]",
            "--set", "scatter_packings=[]",
            "--set", "scene.travel_m=20e-6",
            "--results", str(tmp_path / "r"), "--reports", str(tmp_path / "p")]
    env = dict(os.environ, TBC_CHECKPOINT_EVERY_S="1", OMP_NUM_THREADS="1")
    first = subprocess.Popen(args, cwd=repo, env=env, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 600
    while not list((tmp_path / "r").glob("ch6/*/checkpoint/meta.json")):
        assert first.poll() is None, first.stderr.read().decode()[-2000:]
        assert time.time() < deadline, "no checkpoint written in 600 s"
        time.sleep(0.2)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    second = subprocess.run(args, cwd=repo, env=env, capture_output=True, text=True, timeout=900)
    assert second.returncode == 0, second.stderr[-2000:]
    assert "earlier running attempt kept in" in second.stderr
    (folder,) = (tmp_path / "r" / "ch6").iterdir()
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["resumed_from_step"] > 0
    assert "resumed from" in (folder / "log.txt").read_text()
    assert not (folder / "checkpoint").exists()          # discarded once finished
    assert list((folder / "attempts").glob("001-running/checkpoint/scene.yade.gz"))
    # the same numbers as a run that was never interrupted
    cfg = STUDY.config(quick=True, data=over)
    (whole,) = run_study(STUDY, cfg, results_root=tmp_path / "r2", reports_root=tmp_path / "p2",
                         executor="inline", stream=io.StringIO())
    assert whole.metrics["resumed_from_step"] is None
    assert metrics["steps"] == whole.metrics["steps"]
    for key in ("mean_force_x_N", "peak_force_x_N", "cutting_energy_J"):
        assert metrics[key] == pytest.approx(whole.metrics[key], rel=1e-6), key


@pytest.mark.yade
def test_a_step_above_the_measured_limit_is_refused_and_blows_up(tmp_path):
    """Above DT_SAFETY_MAX the scene refuses to start; past the measured limit itself (the
    sweep's first failing factor, 2.8 x sqrt(m/Σk)) the run, with the limit switched off,
    creates kinetic energy the tool never put in and the energy check stops it."""
    from yade_scripts.bonded_material import UnstableRun
    from yade_scripts.cutting import DT_FACTOR_LIMIT, DT_SAFETY_MAX, run

    with pytest.raises(UnstableRun, match="above the largest safe factor"):
        run(_short_cut(dt_safety=1.01 * DT_SAFETY_MAX), tmp_path / "refused")
    cfg = quick_config(params="tbc", depth_m=25e-6, travel_m=30e-6, vtk_every_m=0.0,
                       samples_per_m=2e7, dt_safety=2.8)
    assert cfg.dt_safety > DT_FACTOR_LIMIT
    with pytest.raises(UnstableRun, match="energy growth|NaN|particle speed"):
        run(cfg, tmp_path / "unstable", check_dt_limit=False)
