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
from tbcrun.config import replace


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


def test_impact_scene_contact_and_jitter_options_keep_run_identities():
    """``interbody``, ``lattice_jitter`` and ``seed`` reach the scene; their defaults leave every
    cached run's identity as it was, and each non-default value is a run of its own."""
    from sph_scenes.impact import build, surface_z
    from tbcrun.config import ConfigError, replace

    cfg = ImpactConfig(dim=2, dx_m=10e-6)
    assert build(replace(cfg, interbody="contact"))[0].describe()["params"]["interbody_contact"] is True
    assert build(cfg)[0].describe()["params"]["interbody_contact"] is False
    ids = {s.run_id for s in STUDY.design(STUDY.config())}
    same = STUDY.config(data={"scene": {"interbody": "pressure", "lattice_jitter": 0.0, "seed": 0}})
    assert ids == {s.run_id for s in STUDY.design(same)}
    for change in ({"interbody": "contact"}, {"lattice_jitter": 0.01}):
        assert not ids & {s.run_id for s in STUDY.design(STUDY.config(data={"scene": change}))}
    with pytest.raises(ConfigError, match="interbody"):
        ImpactConfig(interbody="glue")
    with pytest.raises(ConfigError, match="lattice_jitter"):
        ImpactConfig(lattice_jitter=0.5)
    # the jitter: bounded by a dx along each axis, the same draw for the same seed, another for
    # another seed, the nominal surface kept
    x0 = block_lattice(cfg)
    j1 = block_lattice(replace(cfg, lattice_jitter=0.01, seed=1))
    d = (j1 - x0) / cfg.dx_m
    assert np.abs(d).max() <= 0.01 and np.abs(d).max() > 0.009
    assert abs(d.mean()) < 1e-3 and np.std(d) == pytest.approx(0.01 / math.sqrt(3.0), rel=0.05)   # uniform
    assert np.array_equal(j1, block_lattice(replace(cfg, lattice_jitter=0.01, seed=1)))
    assert not np.array_equal(j1, block_lattice(replace(cfg, lattice_jitter=0.01, seed=2)))
    assert surface_z(replace(cfg, lattice_jitter=0.01, seed=1)) == surface_z(cfg)


def test_ensemble_means_and_the_resolution_of_their_changes():
    """studies._speed_accuracy.ensemble_means / ensemble_table on hand-made outcomes: the mean,
    sample sd and SE per dx, and z = change / combined SE against numpy's."""
    from types import SimpleNamespace

    from studies._speed_accuracy import ConvergenceQuantity, ensemble_means, ensemble_table

    vals = {10e-6: [1.0, 1.2, 1.1], 5e-6: [2.0, 2.4], 2.5e-6: [2.5, 2.5, 2.6, 2.4]}
    runs = [SimpleNamespace(spec=SimpleNamespace(name=f"res-dx{dx * 1e6:g}um-s{k}", config=dx),
                            metrics=dict(dx_m=dx, crater_depth_m=v * 1e-6, flag=True, note="x",
                                         partial=None if k == 0 else 1.0), wall_time_s=10.0 * (k + 1))
            for dx, vs in vals.items() for k, v in enumerate(vs)]
    means = ensemble_means(runs)
    assert [e.metrics["dx_m"] for e in means] == [10e-6, 5e-6, 2.5e-6]   # coarsest first
    for e, (dx, vs) in zip(means, vals.items()):
        a = np.asarray(vs) * 1e-6
        assert e.metrics["ensemble_n"] == len(vs) and len(e.members) == len(vs)
        assert e.metrics["crater_depth_m"] == pytest.approx(a.mean(), rel=1e-12)
        assert e.metrics["crater_depth_m_sd"] == pytest.approx(a.std(ddof=1), rel=1e-12)
        assert e.metrics["crater_depth_m_se"] == pytest.approx(a.std(ddof=1) / math.sqrt(len(a)), rel=1e-12)
        assert "flag" not in e.metrics and "note" not in e.metrics and "partial" not in e.metrics
        assert e.spec.name == f"res-dx{dx * 1e6:g}um (mean of {len(vs)})"
        assert e.wall_time_s == pytest.approx(10.0 * (len(vs) + 1) / 2, rel=1e-15)   # the members' mean
    rows = []
    page = SimpleNamespace(table=lambda caption, header, r, csv_name: rows.extend(r))
    q = ConvergenceQuantity("crater_depth_m", "crater depth", 1e6, "µm")
    out = ensemble_table(page, {"case": means}, [q], "t", "t.csv")["case"]["crater_depth_m"]
    a, b = (np.asarray(vals[d]) for d in (10e-6, 5e-6))
    z = (b.mean() - a.mean()) / math.hypot(a.std(ddof=1) / math.sqrt(3), b.std(ddof=1) / math.sqrt(2))
    assert out[1]["z_vs_coarser"] == pytest.approx(z, rel=1e-9) and "z_vs_coarser" not in out[0]
    assert len(rows) == 1 and rows[0][2] == "1.1 ± 0.1 (3)"


def test_seeded_resolution_series_runs_every_point_on_every_seed():
    """``resolution_seeds``: one jittered run per seed at every dx (the main dx too: the matrix run is
    the perfect lattice, not a member), none without the jitter."""
    cfg = STUDY.config(data={"resolution_seeds": (1, 2, 3), "resolution_jitter": 0.02,
                             "resolution_dx_m": (5e-6, 2.5e-6), "resolution_vz_m_per_s": (200.0,)})
    res = [s for s in STUDY.design(cfg) if s.name.startswith("res-")]
    assert sorted(s.name for s in res) == sorted(f"res-v200-dx{d:g}um-s{k}" for d in (5, 2.5) for k in (1, 2, 3))
    assert {(s.config.dx_m, s.config.seed, s.config.lattice_jitter) for s in res} == \
        {(d, k, 0.02) for d in (5e-6, 2.5e-6) for k in (1, 2, 3)}
    assert len({s.run_id for s in res}) == 6


def test_damage_radius_check_runs_every_radius_at_its_dx_without_the_crack_band():
    cfg = STUDY.config(data={"damage_radius_check_m": (2.5e-6, 10e-6), "damage_radius_check_dx_m": 1.25e-6,
                             "scene": {"damage_reference_dx_m": 2.5e-6}})
    dr = [s for s in STUDY.design(cfg) if s.name.startswith("dr")]
    assert sorted(s.name for s in dr) == sorted(f"dr{r:g}um-v{v:g}" for r in (2.5, 10) for v in (100, 200))
    assert {(s.config.damage_radius_m, s.config.vz_m_per_s, s.config.dx_m, s.config.damage_reference_dx_m)
            for s in dr} == {(r, v, 1.25e-6, 0.0) for r in (2.5e-6, 10e-6) for v in (100.0, 200.0)}
    assert not [s for s in STUDY.design(STUDY.config()) if s.name.startswith("dr")]   # none by default


def test_depth_fit_over_vz_converges_to_the_line_of_a_known_field(tmp_path):
    """The line fitted to the depths at each dx, and its grid convergence: with depth(V_z, dx) =
    a + b V_z + c V_z dx^2 the slope at dx is b + c dx^2 exactly, so the three finest give the
    observed order 2 and the Richardson slope b, the intercept stays a (no order: equal values),
    and R^2 is 1 at every dx. The window series is not one of the speeds."""
    from types import SimpleNamespace

    from studies.ch3_impact import ImpactStudyConfig, _depth_fit_convergence
    from tbcrun.report import ReportPage

    a, b, c = 0.4e-6, 50e-9, 2e6   # m, s, 1/(m s)
    series = {}
    for vz in (100.0, 200.0, 259.8, 300.0):
        series[f"V_z {vz:g} m/s"] = [SimpleNamespace(spec=SimpleNamespace(name=f"res-v{vz:g}-dx{dx * 1e6:g}um",
                                                                          config=SimpleNamespace(vz_m_per_s=vz)),
                                                     metrics=dict(dx_m=dx, crater_depth_m=a + b * vz + c * vz * dx**2,
                                                                  engine_wall_s=1.0 / dx))
                                     for dx in (5e-6, 2.5e-6, 1.25e-6, 0.625e-6)]
    series["V_z 200 m/s, window 300 ns"] = [SimpleNamespace(spec=SimpleNamespace(name="win", config=SimpleNamespace(vz_m_per_s=200.0)),
                                                            metrics=dict(dx_m=2.5e-6, crater_depth_m=1.0, engine_wall_s=1.0))]
    page = ReportPage(tmp_path, "fit", "fit")
    out = _depth_fit_convergence(ImpactStudyConfig(), series, page)
    lv = out["levels"]
    assert [f["dx_m"] for f in lv] == [5e-6, 2.5e-6, 1.25e-6, 0.625e-6] and all(f["n"] == 4 for f in lv)
    for f in lv:
        assert f["slope_s"] == pytest.approx(b + c * f["dx_m"] ** 2, rel=1e-9)
        assert f["intercept_m"] == pytest.approx(a, rel=1e-6)
        assert f["r2"] == pytest.approx(1.0, abs=1e-12)
    slope = next(r for r in out["records"] if r["quantity"] == "depth_vs_vz_slope_s")
    assert slope["three_grid"]["kind"] == "monotonic"
    assert slope["three_grid"]["p"] == pytest.approx(2.0, abs=1e-6)
    assert slope["f_reference"] == pytest.approx(b, rel=1e-6)
    # one speed only: no line to fit
    assert _depth_fit_convergence(ImpactStudyConfig(), {"V_z 200 m/s": series["V_z 200 m/s"]}, page) is None


def test_the_2d_3d_pair_at_further_dx_keeps_the_first_pair_and_reports_each_ratio(tmp_path):
    from types import SimpleNamespace

    from studies.ch3_impact import ImpactStudyConfig, _groups, _reduction_report, design
    from tbcrun.report import ReportPage

    cfg = ImpactStudyConfig(speeds_m_per_s=(), vx_series_m_per_s=(), resolution_dx_m=(), hertz=False,
                            av_check_alphas=(), boundary_check_layers_m=(), ref3d_extra_dx_m=(2.5e-6,))
    runs = {r.name: r.config for r in design(cfg)}
    assert set(runs) == {"ref2d-v200", "ref3d-v200", "ref2d-v200-dx2.5um", "ref3d-v200-dx2.5um"}
    assert runs["ref3d-v200"] == design(replace(cfg, ref3d_extra_dx_m=()))[1].config   # the first pair as before
    assert runs["ref3d-v200-dx2.5um"].dx_m == 2.5e-6 and runs["ref3d-v200-dx2.5um"].dim == 3
    depth = {("ref2d-v200", 2): 5e-6, ("ref3d-v200", 3): 4e-6, ("ref2d-v200-dx2.5um", 2): 8e-6,
             ("ref3d-v200-dx2.5um", 3): 6e-6}
    outs = [SimpleNamespace(spec=SimpleNamespace(name=n, config=c), ok=True,
                            metrics=dict(crater_depth_m=depth[(n, c.dim)], peak_penetration_m=1e-6 * c.dim, n_particles=10,
                                         rebound_vz_m_per_s=1.0, internal_coating_final_J=1.0, kinetic_energy_0_J=2.0,
                                         engine_wall_s=1.0))
            for n, c in runs.items()]
    _, _, ref, _, _ = _groups(outs)
    assert list(ref) == [5e-6, 2.5e-6]
    m = _reduction_report(ref, ReportPage(tmp_path, "r", "r"))
    assert m["reduction_2d_vs_3d"]["depth_ratio_3d_over_2d"] == pytest.approx(0.8)
    assert [b["depth_ratio_3d_over_2d"] for b in m["reduction_2d_vs_3d_by_dx"]] == pytest.approx([0.8, 0.75])
