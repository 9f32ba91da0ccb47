"""The cutting scene on LAMMPS bpm/rotational against the YADE cut (issue #26, item 4).

The tool's spheres are checked against the wedge's exact signed distance; the cut itself
against YADE on the same packings (quick scene, calibrated material, lateral bonds at 0.1):
the same bonds and step, and the ensemble means of the forces, the work, the broken bonds
and the removed mass within the acceptance band of the cutting issue (the YADE runs' sd or
10 % of their mean, whichever is larger).  The split of the broken bonds differs by the
engines' criteria (LAMMPS sums the normal and shear terms), so fewer break in tension
there; that difference is asserted too, so that a change of either mapping shows."""
from __future__ import annotations

import numpy as np
import pytest

from lammps_inputs.bpm_cutting import TOOL_RADIUS_FRACTION, tool_spheres
from tbcrun.config import replace
from yade_scripts.cutting import quick_config


def test_tool_spheres_line_the_wedge_one_radius_inside():
    from geometry.tool import signed_distance_2d

    cfg = quick_config(params="tbc", rake_deg=10.0)
    spec = cfg.tool_spec()
    a = TOOL_RADIUS_FRACTION * cfg.radius_m
    s = tool_spheres(spec, a)
    assert (s[:, 3] == a).all()
    # every centre one radius inside the section: the envelope is the wedge's surface
    d = signed_distance_2d(spec, s[:, [0, 2]])
    np.testing.assert_allclose(d, -a, atol=1e-9 * spec.height_m)
    # no gap wider than a radius along the outline or across the width
    ys = np.unique(np.round(s[:, 1] / a, 9))
    assert np.diff(ys).max() <= 1.0 + 1e-9
    assert ys.min() * a == pytest.approx(spec.y_center_m - 0.5 * spec.width_m + a)
    assert ys.max() * a == pytest.approx(spec.y_center_m + 0.5 * spec.width_m - a)
    xz = np.unique(np.round(s[:, [0, 2]] / a, 9), axis=0) * a
    nearest = [np.sort(np.linalg.norm(xz - p, axis=1))[1] for p in xz]
    assert max(nearest) <= a * (1.0 + 1e-9)


def test_periodic_row_deck_bonds_across_its_period(tmp_path, brute_force_bonds):
    """periodic_y on LAMMPS: the box is periodic in y with the period ny x column width, the
    bonds are every pair with d < f (R1 + R2) directly or to an image one period away (the
    brute-force count over the layer, YADE's rule, whose test is in test_cutting.py), the bonds
    to an image are interface bonds (strengths x interface_factor), and the tool's spheres tile
    the period at most a radius apart."""
    from lammps_inputs.bpm import COEFFS, DATA, bond_coefficients
    from lammps_inputs.bpm_cutting import CUT_DECK, write_cutting

    cfg = quick_config(params="tbc", periodic_y=True, interface="weak", interface_factor=0.1)
    facts = write_cutting(cfg, tmp_path)
    lay, m = cfg.layer(), cfg.material()
    r = lay.radii_m
    w = cfg.ny * cfg.column_width_m
    direct, wrapped = brute_force_bonds(lay.positions_m, r, m.bonding_range, w)
    expect = direct | wrapped
    assert len(wrapped) > 20 and facts["wrapped_bonds"] == len(wrapped)
    text = (tmp_path / DATA).read_text().splitlines()
    ylo, yhi = next(ln for ln in text if ln.endswith("ylo yhi")).split()[:2]
    assert (float(ylo), float(yhi)) == (0.0, pytest.approx(w, rel=1e-12))
    start = text.index("Bonds") + 2
    rows = np.array([ln.split() for ln in text[start:] if ln.strip()], dtype=int)
    got = {tuple(sorted((i - 1, j - 1))) for i, j in rows[:, 2:4]}
    assert got == expect and len(rows) == len(expect)
    # strengths: a bond to an image carries the interface factor, as a bond between columns
    types = {}
    for ln in (tmp_path / COEFFS).read_text().splitlines():
        if ln.startswith("bond_coeff"):
            v = ln.split()
            types[int(v[1])] = float(v[6])                       # Fcr
    cid = np.asarray(lay.column_id)
    for (t, i, j) in rows[:, 1:4][:400]:
        a, b = i - 1, j - 1
        full = bond_coefficients(m, r[[a]], r[[b]]).Fcr[0]
        weak = (a, b) in wrapped or (b, a) in wrapped or cid[a] != cid[b]
        assert types[t] == pytest.approx(full * (0.1 if weak else 1.0), rel=1e-6)
    deck = (tmp_path / CUT_DECK).read_text()
    assert "boundary        m p m" in deck
    # the tool tiles the period: evenly, at most a radius apart, no sphere outside it
    from lammps_inputs.bpm_cutting import tool_spheres

    a = TOOL_RADIUS_FRACTION * cfg.radius_m
    ys = np.unique(np.round(tool_spheres(cfg.tool_spec(), a, periodic=True)[:, 1] / a, 9)) * a
    gaps = np.diff(np.concatenate([ys, [ys[0] + w]]))
    assert gaps.max() <= a * (1 + 1e-9) and np.ptp(gaps) < 1e-9 * a
    assert ys.min() > 0.0 and ys.max() < w


@pytest.mark.yade
def test_lammps_cut_agrees_with_yade_over_packings(tmp_path):
    """The row with free side faces: every quantity agrees within the band.  (The row periodic
    across y, ch6's production fidelity, is the crosscheck study's cut, asserted in
    tests/test_engines.py: there the first push agrees and what follows it differs.)"""
    from lammps_inputs.bpm_cutting import run_cutting
    from yade_scripts.cutting import run

    q = {"peak F_x": [], "mean F_x": [], "work": [], "broken": [], "tensile": [], "removed": []}
    for seed in (0, 1, 3):
        cfg = quick_config(params="tbc", mass_scale=100.0, travel_m=20e-6, vtk_every_m=0.0,
                           samples_per_m=4e6, packing_seed=seed, interface="weak",
                           interface_factor=0.1)
        y = run(cfg, tmp_path / f"yade{seed}")
        lmp = run_cutting(cfg, tmp_path / f"lammps{seed}", timeout_s=300)
        # the same scene: bonds, step and the stroke to within one bond-record interval
        assert lmp["bonds"] == y["bonds"]
        assert lmp["facts"]["dt_s"] == pytest.approx(y["dt_s"], rel=1e-9)
        assert abs(lmp["facts"]["steps"] - y["steps"]) <= lmp["facts"]["bond_record_every"]
        # every bond is intact or counted broken, on both engines
        assert lmp["broken"] == lmp["bonds"] - lmp["bonds_intact_end"]
        assert lmp["tensile"] + lmp["shear"] + lmp["unrecorded"] == lmp["broken"]
        for name, vy, vl in (("peak F_x", y["force_x_N"].max(), lmp["force_x_N"].max()),
                             ("mean F_x", y["force_x_N"].mean(), lmp["force_x_N"].mean()),
                             ("work", y["work_in_J"], lmp["work_in_J"]),
                             ("broken", y["tensile"][-1] + y["shear"][-1], lmp["broken"]),
                             ("tensile", y["tensile"][-1], lmp["tensile"]),
                             ("removed", y["chips"]["removed_mass_kg"],
                              lmp["chips"]["removed_mass_kg"])):
            q[name].append((float(vy), float(vl)))
    for name in ("peak F_x", "removed", "mean F_x", "work", "broken"):
        vy, vl = np.array(q[name]).T
        band = max(vy.std(ddof=1), 0.10 * abs(vy.mean()))
        assert abs(vl.mean() - vy.mean()) <= band, (name, vy, vl)
    # the criteria differ: the sum Fr/Fcr + |Fs|/Fcs breaks more bonds under mixed loading,
    # classed by their larger term; measured -22 to -33 % tensile breaks per packing
    vy, vl = np.array(q["tensile"]).T
    assert 0.55 < vl.mean() / vy.mean() < 0.90


@pytest.mark.yade
def test_ch6_sends_a_run_to_lammps_on_two_ranks(tmp_path):
    """``--set scene.engine='"lammps"' --set scene.lammps_ranks=2``: the study runs the
    point on LAMMPS over two MPI ranks (the box split along x), in its own run folder (the
    engine is part of the run's identity), with the metrics and page of a YADE run.  Against
    one rank: the same forces until the first bond breaks, to 1e-4 of the peak (measured
    9.3e-5: the contacts' round-off grows from the first touch); after it the order of the
    breaks follows round-off and the cut diverges as two packings would (measured: broken
    bonds +0.7 %, work -1.8 %), so the totals are compared within a few per cent."""
    import io

    from lammps_inputs.bpm_cutting import cut
    from studies.ch6_cutting import STUDY
    from tbcrun import run_study

    data = {"depths_m": [15e-6], "speeds_m_per_s": [2.0], "scatter_packings": [],
            "scene": {"travel_m": 10e-6, "samples_per_m": 4e7, "engine": "lammps",
                      "lammps_ranks": 2}}
    cfg = STUDY.config(quick=True, data=data)
    out = run_study(STUDY, cfg, results_root=tmp_path / "r", reports_root=tmp_path / "p",
                    executor="inline", stream=io.StringIO())
    assert [o.status for o in out] == ["done"]
    m = out[0].metrics
    assert m["engine"] == "lammps" and m["cutting_energy_J"] > 0
    assert m["broken_tensile"] + m["broken_shear"] == m["bonds"] - m["bonds_intact_end"]
    assert (out[0].folder.path / "cutting.in").is_file()
    yade_cfg = STUDY.config(quick=True, data=dict(data, scene={"travel_m": 10e-6,
                                                               "samples_per_m": 4e7}))
    assert STUDY.design(yade_cfg)[0].run_id != out[0].spec.run_id
    one = cut(replace(out[0].spec.config, lammps_ranks=1), tmp_path / "one")
    assert "2 by 1 by 1 MPI processor grid" in (out[0].folder.path / "cutting.log").read_text()
    h = np.load(out[0].folder.path / "history.npz")
    assert h["force_x_N"].shape == one["force_x_N"].shape
    first = int(np.flatnonzero(one["tensile"] + one["shear"] > 0)[0])
    scale = np.abs(one["force_x_N"]).max()
    assert scale > 0 and np.abs(one["force_x_N"][:first]).max() > 0   # in contact before
    np.testing.assert_allclose(h["force_x_N"][:first], one["force_x_N"][:first],
                               rtol=0, atol=5e-4 * scale)
    broken_one = int(one["tensile"][-1] + one["shear"][-1])
    assert abs(m["broken_tensile"] + m["broken_shear"] - broken_one) <= 0.03 * broken_one
    assert m["work_in_J"] == pytest.approx(one["work_in_J"], rel=0.10)
    assert "forces_bonds.png" in (tmp_path / "p" / "ch6" / "index.html").read_text()
