"""ch5 (SPEC §6 cutting with heat) in a reduced quick mode, against independent references:
the heat balance (Σ m c_p ΔT = plastic work + friction heat, so the mean rise is bounded by
W/(M c_p)), the Williams cutting force (order of magnitude), and the exact similarity of the
rate-independent mechanics under mass scaling (s, v) → (s/4, 2v)."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest

from sph_scenes.cutting_heat import CP_ZRO2, CuttingConfig, T0_K, intact_strength_at_zero_pressure, run
from studies.ch5_sph_cutting import STUDY
from tbc_analysis.analytic.cutting import williams_cutting_force_per_width
from tbcrun import run_study


SMALL = dict(dx_m=5e-6, n_columns_x=8, height_m=50e-6, cut_length_m=25e-6)   # block of the cheap checks


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("ch5")
    cfg = STUDY.config(quick=True, data={"edge_radii_m": (0.0,), "rakes_deg": (26.6,), "resolution_dx_m": (5e-6,),
                                         "mass_scale_check_s": 0.0, "column_bodies_check": False,
                                         "ref3d_scene": dict(SMALL, n_columns_y=3, mass_scale=100.0, frames=0)})
    out = run_study(STUDY, cfg, results_root=root / "res", reports_root=root / "rep",
                    executor="processes", workers=2, stream=io.StringIO())
    return root, {o.spec.name: o for o in out}


def test_runs_and_page(outcomes):
    root, out = outcomes
    assert set(out) == {"h20-v5-r0-rake26.6", "h30-v5-r0-rake26.6", "h40-v5-r0-rake26.6", "ref3d-slab",
                        "ref3d-plane-strain"}
    assert all(o.ok for o in out.values()), {k: o.error for k, o in out.items()}
    for f in ("index.html", "fx_tmax_time.png", "fx_vs_depth.png", "chip_form.png", "cutting_runs.csv",
              "main_effects.png", "main_effects.csv"):
        assert (root / "rep" / "ch5" / f).stat().st_size > 100
    # depth is the only factor with two or more levels here, so its marginal means are the runs themselves
    eff = json.loads((root / "rep" / "ch5" / "metrics.json").read_text())["main_effects"]["fx_stable_N_per_m"]
    assert list(eff["means"]) == ["depth_of_cut_m"]
    assert eff["means"]["depth_of_cut_m"] == pytest.approx(
        [out[f"h{d}-v5-r0-rake26.6"].metrics["fx_stable_N_per_m"] for d in (20, 30, 40)], rel=1e-9)
    assert eff["r2_additive"] == pytest.approx(1.0, abs=1e-9)
    assert (out["h20-v5-r0-rake26.6"].folder.path / "vtu" / "series.pvd").is_file()


def test_heat_balance_bounds_the_temperature(outcomes):
    _, out = outcomes
    for name, o in out.items():
        m = o.metrics
        W = m["plastic_work_J"] + m["friction_heat_J"]
        assert W > 0 and m["plastic_work_J"] > 0
        # all plastic work and friction heat end up as heat, nothing else heats the coating
        assert m["heat_J"] == pytest.approx(W, rel=1e-6)
        # mean rise = W / (M c_p) (adiabatic faces); M c_p is the physical one despite mass scaling
        mcp = m["heat_capacity_J_per_K"]
        assert mcp == pytest.approx(m["n_particles"] * 5850.0 * m["mass_scale"] * m["dx_m"] ** m["dim"] * CP_ZRO2
                                    / m["mass_scale"], rel=1e-9)
        assert m["T_mean_rise_K"] <= W / mcp * (1 + 1e-9)
        # the hottest particle is hotter than the mean and colder than all the heat in one particle
        m1cp = mcp / m["n_particles"]
        assert m["T_mean_rise_K"] < m["T_max_K"] - T0_K <= W / m1cp
        assert 20.0 < m["T_max_C"] < 1000.0   # measured 60-116 °C


def test_forces_against_williams(outcomes):
    """Williams with σ_y = 1.5(HEL − P_HEL) = 1.995 GPa is a ductile upper bound (the JH-2 material
    fractures: stable F_x is 2-10 % of it); the peak F_x is of the order of Williams with the JH-2
    intact strength at zero pressure (0.563 GPa): measured 0.71-0.97 of it at the quick fidelity's
    mass scaling s = 100 (inertia inflates it: 0.22 at s = 1, see studies/ch5_sph_cutting.py)."""
    _, out = outcomes
    assert intact_strength_at_zero_pressure() == pytest.approx(0.563e9, rel=0.01)
    peaks, stable = [], []
    for d in (20, 30, 40):
        m = out[f"h{d}-v5-r0-rake26.6"].metrics
        w = williams_cutting_force_per_width(mu=0.2, rake_deg=26.6, depth_m=d * 1e-6)
        assert m["williams_N_per_m"] == pytest.approx(w, rel=1e-12)
        assert 0.005 < m["fx_stable_N_per_m"] / w < 1.0
        assert 0.3 < m["fx_max_over_williams_intact_p0"] < 3.0
        peaks.append(m["fx_max_N_per_m"])
        stable.append(m["fx_stable_N_per_m"])
        assert m["chip_particles"] > 0 and m["chip_height_m"] > 0
    assert peaks[0] < peaks[-1] and stable[0] < stable[-1]


def test_mass_scaling_similarity(tmp_path):
    """Rate-independent JH-2 (C = 0): the run depends on s v² only, so (s, v) = (100, 2.5 m/s) and
    (25, 5 m/s) give the same forces at the same travel (heat excluded: conduction is in physical time).
    The quick fidelity's s = 100 is inertia dominated (stable F_x 1093 N/m against 54 N/m at s = 10
    and 2 N/m at s = 1)."""
    base = dict(dx_m=5e-6, n_columns_x=8, height_m=50e-6, cut_length_m=25e-6, frames=0, heat=False, record_every=10)
    a = run(CuttingConfig(**base, mass_scale=100.0, speed_m_per_s=2.5), tmp_path / "a")
    b = run(CuttingConfig(**base, mass_scale=25.0, speed_m_per_s=5.0), tmp_path / "b")
    fa = np.load(tmp_path / "a" / "fields.npz")
    fb = np.load(tmp_path / "b" / "fields.npz")
    assert a["steps"] == b["steps"]
    np.testing.assert_allclose(fa["h_force_x_N"], fb["h_force_x_N"], rtol=1e-6, atol=1e-6 * np.abs(fa["h_force_x_N"]).max())
    assert a["fx_max_N_per_m"] > 0
    # ... and s v² matters: at s = 100 the chip's inertia carries much of the force (study docstring),
    # so the same cut at twice the speed (four times s v²) needs more work from the tool
    c = run(CuttingConfig(**base, mass_scale=100.0, speed_m_per_s=5.0), tmp_path / "c")
    assert c["tool_work_J"] > 1.2 * a["tool_work_J"]


def test_plane_strain_against_the_periodic_3d_slab(outcomes, tmp_path):
    """The 3D slab, periodic across, against the plane-strain section on the same block. At dx 5 µm
    each column is 2 x 2 particles with no gap material, so the slab stays uniform across and its
    force per width must not depend on the period (3 or 4 columns: exact translation invariance).
    Against plane strain it differs by the 3D kernel and neighbourhood only, the same cut: measured
    on this short block (25 µm travel) tool work per width -19 %, peak F_x +11 %, stable F_x -23 %
    (within its fluctuation, std 1000 N/m); on the quick block (60 µm travel) -7 %, +2 %, -3 %."""
    from tbcrun.config import replace

    root, out = outcomes
    m2, m3 = out["ref3d-plane-strain"].metrics, out["ref3d-slab"].metrics
    assert (m2["dim"], m3["dim"]) == (2, 3) and m3["n_particles"] == 6 * m2["n_particles"]
    slab_width = 3 * 10e-6
    assert m3["tool_work_J"] / slab_width == pytest.approx(m2["tool_work_J"], rel=0.3)
    assert m3["fx_max_N_per_m"] == pytest.approx(m2["fx_max_N_per_m"], rel=0.3)
    assert abs(m3["fx_stable_N_per_m"] - m2["fx_stable_N_per_m"]) < m2["fx_stable_std_N_per_m"]
    page = json.loads((root / "rep" / "ch5" / "metrics.json").read_text())["plane_strain_vs_3d"]
    assert page["relative_change"]["fx_stable_N_per_m"] == pytest.approx(m3["fx_stable_N_per_m"] / m2["fx_stable_N_per_m"] - 1)
    wider = run(replace(out["ref3d-slab"].spec.config, n_columns_y=4), tmp_path / "y4")
    assert wider["n_particles"] == 8 * m2["n_particles"]
    f3 = np.load(out["ref3d-slab"].folder.path / "fields.npz")["h_force_x_N"]
    f4 = np.load(tmp_path / "y4" / "fields.npz")["h_force_x_N"]
    np.testing.assert_allclose(f4, f3, rtol=1e-6, atol=1e-6 * np.abs(f3).max())


def test_periodic_slab_refuses_a_period_below_twice_the_cutoff_and_joins_chips_across_it():
    from sph_scenes.cutting_heat import build, chip_form

    with pytest.raises(ValueError, match=r"n_columns_y = 2 .* use n_columns_y >= 3"):
        build(CuttingConfig(dim=3, n_columns_y=2, **SMALL))
    dx, W = 5e-6, 30e-6
    x1 = np.array([[10e-6, 0.2 * dx, 60e-6], [10e-6, W - 0.2 * dx, 60e-6], [40e-6, 15e-6, 60e-6]])
    assert chip_form(x1, 50e-6, dx, period_y_m=W)["chip_fragments"] == 2     # the first two touch across y = 0
    assert chip_form(x1, 50e-6, dx)["chip_fragments"] == 3


def test_nonlocal_damage_and_av_switch_reach_the_cut(tmp_path):
    """The switches of issue #24 on the cut: a damage radius below the spacing is the local law
    (the nonlocal average then holds the particle alone, so every force is the same to round-off),
    a radius of two spacings spreads the damage over more of the coating, and the 3D slab, periodic
    across, refuses the radius with a message that says why."""
    from sph_scenes.cutting_heat import build
    from tbcrun import ConfigError

    base = dict(SMALL, mass_scale=100.0, frames=0, heat=False, record_every=10)
    local = run(CuttingConfig(**base), tmp_path / "local")
    tiny = run(CuttingConfig(**base, damage_radius_m=0.5 * SMALL["dx_m"]), tmp_path / "tiny")
    fl, ft = np.load(tmp_path / "local" / "fields.npz"), np.load(tmp_path / "tiny" / "fields.npz")
    np.testing.assert_allclose(ft["h_force_x_N"], fl["h_force_x_N"], rtol=1e-9, atol=1e-9 * np.abs(fl["h_force_x_N"]).max())
    nl = run(CuttingConfig(**base, damage_radius_m=2.0 * SMALL["dx_m"], av_switch="balsara"), tmp_path / "nl")
    dl = fl["final_damage"]
    dn = np.load(tmp_path / "nl" / "fields.npz")["final_damage"]
    assert np.count_nonzero(dn > 0.0) > 1.5 * np.count_nonzero(dl > 0.0)
    assert nl["fx_max_N_per_m"] > 0.0
    sim, _ = build(CuttingConfig(**base, damage_radius_m=2.0 * SMALL["dx_m"], av_switch="balsara"))
    d = sim.describe()
    assert d["params"]["av_switch"] == "balsara"
    assert d["materials"][0]["strength"]["damage_radius"] == pytest.approx(10e-6)
    with pytest.raises(ConfigError, match="needs dim = 2"):
        CuttingConfig(**base, dim=3, n_columns_y=3, damage_radius_m=10e-6)
