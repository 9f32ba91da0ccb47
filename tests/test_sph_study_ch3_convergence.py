"""ch3's grid-convergence set in a reduced quick mode (normal impact at 200 m/s, dx 10 / 5 /
2.5 µm): the page's table and metrics against the closed-form three-grid formulas applied to
the runs' own values, and the crater's smoothed depth against the analytic Gaussian mean of a
parabolic profile."""
from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest

from sph_scenes.impact import (FIXED_DEPTHS_M, ImpactConfig, block_lattice, block_x0, displacement_at_depth,
                               fixed_depth_key, fixed_depth_metrics, smoothed_depth, surface_z)
from studies.ch3_impact import STUDY
from tbcrun import run_study


def test_smoothed_depth_of_a_parabola():
    """depth = d0 (1 - x^2 / a^2) on irregular x: the Gaussian mean with weight exp(-(x/l)^2) is
    d0 (1 - l^2 / (2 a^2)) (<x^2> = l^2 / 2; the tails beyond 4 l weigh e^-16)."""
    rng = np.random.default_rng(3)
    d0, a, l = 6e-6, 60e-6, 5e-6
    x = np.sort(rng.uniform(-80e-6, 80e-6, 300))
    x = np.concatenate([x, [0.0]])
    x.sort()
    depth = np.clip(d0 * (1 - x**2 / a**2), 0.0, None)
    got = smoothed_depth(x, depth, l, sample_m=0.01e-6)
    # linear interpolation of the parabola between samples lowers it by at most d0 (dx_s)^2 / (4 a^2)
    gap = float(np.max(np.diff(x)))
    assert got == pytest.approx(d0 * (1 - l**2 / (2 * a**2)), abs=d0 * gap**2 / (4 * a**2) + 1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_displacement_at_depth_follows_the_material_of_a_linear_field(dim):
    """u_z = -(A - B d0) for the material at initial depth d0 below the surface (uniform in x, y):
    every row moves as a rigid layer, so both the deepest and the smoothed displacement at any d0
    between the row centres are A - B d0 exactly (the interpolation is linear in d0), at every dx,
    while the top row's crater depth is A - B dx/2, which moves with dx."""
    A, B = 4e-6, 0.3
    for dx in (2.5e-6, 1.25e-6):
        cfg = ImpactConfig(dim=dim, dx_m=dx, width_m=20e-6, depth_m=15e-6, jh2_layer_m=10e-6)
        xb = block_lattice(cfg)
        x0 = block_x0(cfg, xb)
        zs = surface_z(cfg, xb)
        x1 = x0.copy()
        x1[:, -1] -= A - B * (zs - x0[:, -1])
        for d0 in (2.5e-6, 3.1e-6, 5e-6):
            r = displacement_at_depth(x0, x1, zs, dx, dim, d0)
            assert r["max_m"] == pytest.approx(A - B * d0, rel=1e-9)
            assert r["smoothed_m"] == pytest.approx(A - B * d0, rel=1e-9)
        got = fixed_depth_metrics(cfg, np.vstack([x1, np.zeros((7, dim))]))   # the sphere's rows after the block's
        assert got["displacement_2.5um_m"] == pytest.approx(A - B * 2.5e-6, rel=1e-9)
        assert got["displacement_5um_smoothed_m"] == pytest.approx(A - B * 5e-6, rel=1e-9)
    with pytest.raises(ValueError, match="above the top row"):
        displacement_at_depth(x0, x1, zs, dx, dim, 0.4 * dx)
    with pytest.raises(ValueError, match="no particle row"):
        displacement_at_depth(x0, x1, zs, dx, dim, 40e-6)


@pytest.fixture(scope="module")
def conv(tmp_path_factory):
    root = tmp_path_factory.mktemp("ch3conv")
    cfg = STUDY.config(quick=True, data={"speeds_m_per_s": (100.0, 200.0), "angles_deg": (0.0,),
                                         "vx_series_m_per_s": (0.0,), "vz_series_m_per_s": 200.0,
                                         "resolution_dx_m": (10e-6, 5e-6, 2.5e-6),
                                         "resolution_vz_m_per_s": (200.0,), "ref3d": False, "hertz": False,
                                         "boundary_check_layers_m": ()})
    out = run_study(STUDY, cfg, results_root=root / "res", reports_root=root / "rep",
                    executor="processes", workers=1, stream=io.StringIO())
    return root, {o.spec.name: o for o in out}


def test_convergence_set_runs_the_same_case_at_each_dx(conv):
    _, out = conv
    # the matrix run v200-a0 is the point at the quick mode's dx 5 µm; no second run there
    assert set(out) == {"v100-a0", "v200-a0", "res-v200-dx10um", "res-v200-dx2.5um"}
    assert all(o.ok for o in out.values()), {k: o.error for k, o in out.items()}
    series = [o.spec.config for k, o in out.items() if k != "v100-a0"]
    assert len({c.t_contact_window_s for c in series}) == 1     # the same window after contact
    assert {(c.vx_m_per_s, c.vz_m_per_s) for c in series} == {(0.0, 200.0)}
    assert sorted(c.dx_m for c in series) == pytest.approx([2.5e-6, 5e-6, 10e-6], rel=1e-12)


def test_convergence_metrics_match_the_closed_form(conv):
    root, out = conv
    m = json.loads((root / "rep" / "ch3" / "metrics.json").read_text())
    recs = {r["quantity"]: r for r in m["grid_convergence"]["records"]}
    fixed = {fixed_depth_key(d0, sm) for d0 in FIXED_DEPTHS_M for sm in (False, True)}
    assert set(recs) == {"crater_depth_m", "crater_depth_smoothed_m", "crater_area_m2", "crater_area_fixed_m2"} | fixed
    names = ["res-v200-dx2.5um", "v200-a0", "res-v200-dx10um"]   # finest first
    # the material 2.5 um deep lies above the top row's centre at dx 10 um: missing there, not guessed
    for sm in (False, True):
        assert recs[fixed_depth_key(2.5e-6, sm)]["missing_in"] == ["res-v200-dx10um"]
        assert recs[fixed_depth_key(2.5e-6, sm)]["three_grid"] is None

    def value(name, key):   # the fixed-depth displacements come from the run's final positions
        o = out[name]
        if key in fixed and key not in o.metrics:
            with np.load(o.folder.path / "fields.npz") as z:
                return fixed_depth_metrics(o.spec.config, z["final_x_m"])[key]
        return o.metrics[key]

    for key, r in recs.items():
        if r.get("missing_in"):
            continue
        f1, f2, f3 = (value(n, key) for n in names)
        assert r["values"] == pytest.approx([f1, f2, f3], rel=1e-12)
        assert r["dx_m"] == pytest.approx([2.5e-6, 5e-6, 10e-6], rel=1e-12)
        g = r["three_grid"]
        ratio = (f3 - f2) / (f2 - f1)
        if ratio < 0:
            assert g["kind"] == "oscillatory" and g["p"] is None
            continue
        p = math.log(ratio) / math.log(2.0)
        assert g["p"] == pytest.approx(p, rel=1e-9)
        if p > 0:
            ext = f1 + (f1 - f2) / (2.0**p - 1.0)
            assert g["kind"] == "monotonic"
            assert g["f_extrapolated"] == pytest.approx(ext, rel=1e-9)
            assert g["gci_fine"] == pytest.approx(1.25 * abs((f1 - f2) / f1) / (2.0**p - 1.0), rel=1e-9)
            assert r["relative_error"][0] == pytest.approx(abs(f1 - ext) / abs(ext), rel=1e-9)
    # the crater depth converges in this quick set (measured: 0.25 / 4.82 / 5.35 µm, p 3.1)
    assert recs["crater_depth_m"]["three_grid"]["kind"] == "monotonic"
    page = root / "rep" / "ch3"
    for f in ("grid_convergence.csv", "speed_accuracy.png", "resolution.csv"):
        assert (page / f).stat().st_size > 100


def test_impact_scene_passes_the_av_switch_to_the_solver_and_keeps_run_identities():
    """``ImpactConfig.av_switch`` reaches the solver; its default leaves every cached run's
    identity as it was (record_default=False), and 'balsara' is a run of its own."""
    from sph_scenes.impact import ImpactConfig, build
    from tbcrun.config import ConfigError, replace

    cfg = ImpactConfig(dim=2, dx_m=10e-6)
    on = replace(cfg, av_switch="balsara")
    assert build(on)[0].describe()["params"]["av_switch"] == "balsara"
    assert build(cfg)[0].describe()["params"]["av_switch"] == "none"
    ids = {s.run_id for s in STUDY.design(STUDY.config())}
    assert ids == {s.run_id for s in STUDY.design(STUDY.config(data={"scene": {"av_switch": "none"}}))}
    with_on = {s.run_id for s in STUDY.design(STUDY.config(data={"scene": {"av_switch": "balsara"}}))}
    assert not ids & with_on
    with pytest.raises(ConfigError, match="av_switch"):
        ImpactConfig(av_switch="cullen")
