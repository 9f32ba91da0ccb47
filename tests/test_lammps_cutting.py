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


@pytest.mark.yade
def test_lammps_cut_agrees_with_yade_over_packings(tmp_path):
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
    for name in ("peak F_x", "mean F_x", "work", "broken", "removed"):
        vy, vl = np.array(q[name]).T
        band = max(vy.std(ddof=1), 0.10 * abs(vy.mean()))
        assert abs(vl.mean() - vy.mean()) <= band, (name, vy, vl)
    # the criteria differ: the sum Fr/Fcr + |Fs|/Fcs breaks more bonds under mixed loading,
    # classed by their larger term; measured -22 to -33 % tensile breaks per packing
    vy, vl = np.array(q["tensile"]).T
    assert 0.55 < vl.mean() / vy.mean() < 0.90
