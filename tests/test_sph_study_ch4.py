"""ch4 (SPEC §5 abrasive water jet) in a reduced quick mode (normal incidence, with and without
abrasive), against independent references: the energy balance of jet + coating (initial kinetic
energy ½ m v² of the jet), the abrasive loading (mass fraction → volume fraction), causality
(no erosion before the jet front arrives) and the eroded-mass bookkeeping."""
from __future__ import annotations

import dataclasses
import io
import json
import math

import numpy as np
import pytest

from sph_scenes.awj import volume_fraction
from studies.ch4_awj import STUDY, zeng_kim_ratio
from tbcrun import run_study


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("ch4")
    # the boundary check on a stand-in "SPEC" target of 200 x 100 µm (the real one is 2000 x 500 µm)
    cfg = STUDY.config(quick=True, data={"concentrations_wt_percent": (1.0,), "angles_deg": (90.0,),
                                         "grain_target_check_angles_deg": (90.0,), "spec_target_m": (200e-6, 100e-6)})
    # series A (30 deg) is part of every design; keep the test small: the two 90 deg jet runs,
    # the 90 deg grain of series G, the 2D/3D grain pair and the boundary check only
    specs = [s for s in STUDY.design(cfg) if s.name.endswith("a90") or s.name == "grain90deg"
             or s.name.startswith("pair") or s.name.startswith("grain90deg-dx2.5um") or s.name.startswith("w0-a90-layer")]
    assert {s.name for s in specs} == {"w1-a90", "w0-a90", "grain90deg", "pair3d-grain90deg", "pair2d-grain90deg",
                                       "grain90deg-dx2.5um-fixed", "grain90deg-dx2.5um-spec-target",
                                       "w0-a90-layer100um"}
    study = dataclasses.replace(STUDY, design=lambda c: specs)
    out = run_study(study, cfg, results_root=root / "res", reports_root=root / "rep",
                    executor="processes", workers=2, stream=io.StringIO())
    return root, {o.spec.name: o for o in out}


def test_runs_and_page(outcomes):
    root, out = outcomes
    assert all(o.ok for o in out.values()), {k: o.error for k, o in out.items()}
    for f in ("index.html", "pits_eroded.png", "rate_vs_angle.png", "awj_runs.csv"):
        assert (root / "rep" / "ch4" / f).stat().st_size > 100
    assert (out["w1-a90"].folder.path / "vtu" / "series.pvd").is_file()
    m = json.loads((root / "rep" / "ch4" / "metrics.json").read_text())
    assert math.isfinite(m["erosion_vs_angle"]["C_fitted_total"]) and m["erosion_vs_angle"]["C_fitted_total"] > 0
    # series G: the grain on the dry coating erodes, and Zeng–Kim's C is fitted to it
    assert (root / "rep" / "ch4" / "rate_vs_angle_grain.png").stat().st_size > 100
    g = m["erosion_vs_angle_grain"]
    assert g["angles_deg"] == [90.0] and g["ER_eroded"][0] > 1.0
    assert g["C_fitted"] == pytest.approx(g["rate_abrasive_kg_per_s"][0] / g["zeng_kim_C1_kg_per_s"][0], rel=1e-9)


def test_jet_grain_stays_off_the_coating(outcomes):
    """The diagnosis behind series G: the jet run's grain ends above the surface (on the water
    cushion at normal incidence), having given up its kinetic energy to the water."""
    from studies.ch4_awj import grains_in_jet

    _, out = outcomes
    (row,) = grains_in_jet([out["w1-a90"], out["w0-a90"]])
    assert row["run"] == "w1-a90" and row["gap_m"] > 0.5 * row["dx_m"]
    assert row["energy_kept"] < 0.05


def test_energy_balance(outcomes):
    _, out = outcomes
    for name, o in out.items():
        if name.startswith(("grain", "pair")):
            assert abs(o.metrics["energy_balance_rel"]) < 1e-3
            continue
        m = o.metrics
        ke0 = 0.5 * (m["water_mass_kg_per_m"] + m["abrasive_mass_kg_per_m"]) * 300.0 ** 2
        assert m["kinetic_energy_0_J_per_m"] == pytest.approx(ke0, rel=1e-9)
        assert abs(m["energy_balance_rel"]) < 2e-3, name


def test_loading_and_eroded_mass(outcomes):
    _, out = outcomes
    # 1 wt % alumina in water: volume fraction (0.01/3420) / (0.01/3420 + 0.99/1000) = 0.2945 %
    assert volume_fraction(1.0) == pytest.approx((0.01 / 3420) / (0.01 / 3420 + 0.99 / 1000), rel=1e-12)
    assert volume_fraction(1.0) == pytest.approx(2.9452e-3, rel=1e-3)
    w1, w0 = out["w1-a90"].metrics, out["w0-a90"].metrics
    assert w1["n_grains"] == 1 and w0["n_grains"] == 0 and w0["abrasive_mass_kg_per_m"] == 0
    # one 40 µm disc (lattice) of alumina per metre of depth
    assert w1["abrasive_mass_kg_per_m"] == pytest.approx(3420 * math.pi * 20e-6 ** 2, rel=0.1)
    for o in (out["w1-a90"], out["w0-a90"]):
        m = o.metrics
        f = np.load(o.folder.path / "fields.npz")
        e, c = f["h_eroded_mass_kg"], f["h_eroded_mass_cumulative_kg"]
        assert np.all(e >= 0) and np.all(np.diff(c) >= 0) and np.all(e <= c + 1e-18)
        assert c[-1] > 0
        # causality: nothing erodes before the jet front comes within the kernel support of the surface
        assert m["jet_first_interaction_s"] > 0
        assert m["first_erosion_s"] >= m["jet_first_interaction_s"]
        # eroded mass: a minor part of the (small, quick) target and below the jet mass (measured 3.4e-5 kg/m, 12 %)
        target = 5850 * 500e-6 * 100e-6
        assert 0 < m["eroded_mass_kg_per_m"] < 0.25 * target
        assert m["eroded_mass_kg_per_m"] < m["water_mass_kg_per_m"] + m["abrasive_mass_kg_per_m"]
        # the pit lies under the jet (normal incidence, 200 µm wide jet)
        assert m["pit_depth_m"] >= 10e-6 and abs(m["deepest_x_m"]) < 200e-6


def test_zeng_kim_reference():
    """ρ V_T/m of a 40 µm alumina sphere at 300 m/s grows with the angle from the surface."""
    cfg = STUDY.config(quick=True)
    r = [zeng_kim_ratio(cfg, a) for a in (30.0, 45.0, 60.0, 90.0)]
    assert all(b > a for a, b in zip(r, r[1:])) and r[0] > 0


def test_sphere_on_a_square_target_is_symmetric_and_balances_energy(outcomes):
    """The 3D grain (a sphere, ``dim = 3``) at normal incidence on a square target: the exact sphere
    mass, the energy balance, and the symmetry of the problem (x ↔ −x, y ↔ −y, x ↔ y), which every
    mass and damage field must keep. Measured on this small target: ER eroded 4.39 against 6.45 for
    the 2D cylinder (dx 5 µm, 300 ns)."""
    from sph_scenes.awj_grain import grain_mass_kg_per_m

    root, out = outcomes
    o = out["pair3d-grain90deg"]
    cfg = o.spec.config
    assert (cfg.dim, cfg.dx_m, cfg.target_width_m, cfg.t_window_s) == (3, 5e-6, 100e-6, 300e-9)
    assert grain_mass_kg_per_m(cfg) == pytest.approx(3420.0 * 4.0 / 3.0 * math.pi * 12.5e-6 ** 3, rel=1e-12)
    m = o.metrics
    assert m["dim"] == 3 and "eroded_mass_kg" in m and "eroded_mass_kg_per_m" not in m
    assert m["grain_mass_lattice_kg"] == pytest.approx(m["grain_mass_kg"], rel=0.15)   # 5 spacings across
    assert abs(m["energy_balance_rel"]) < 1e-3
    assert m["ER_eroded"] > 1.0 and m["rebound_vz_m_per_s"] > 0.0
    f = np.load(o.folder.path / "fields.npz")
    nt = int(f["n_target"])
    x, er, dmg = f["final_x_m"][:nt], f["eroded"], f["final_damage"][:nt]
    for field in (er.astype(float), dmg):
        tot = field.sum()
        assert tot > 0
        for axis in (0, 1):
            assert field[x[:, axis] > 0].sum() == pytest.approx(field[x[:, axis] < 0].sum(), rel=0.05)
        assert field[x[:, 0] > x[:, 1]].sum() == pytest.approx(field[x[:, 0] < x[:, 1]].sum(), rel=0.05)
    assert abs(m["rebound_vx_m_per_s"]) < 1e-3 * m["rebound_vz_m_per_s"]
    # the page's 2D/3D table divides the two runs' ratios
    m2 = out["pair2d-grain90deg"].metrics
    assert m2["dim"] == 2 and m2["ER_eroded"] > 1.0
    page = json.loads((root / "rep" / "ch4" / "metrics.json").read_text())["grain_2d_vs_3d"]["90"]
    assert page["ratio_3d_over_2d"]["ER_eroded"] == pytest.approx(m["ER_eroded"] / m2["ER_eroded"], rel=1e-12)


def test_boundary_check_divides_the_three_targets(outcomes):
    """Series G's target (quick: a 50 µm absorbing layer outside 300 x 150 µm), the same target with
    fixed faces and the stand-in SPEC target: the particle counts follow from the geometry, the page's
    ratios from the runs, and the absorbing run books the energy its layer takes."""
    root, out = outcomes
    ab = out["grain90deg"].metrics          # series G's own run: the check's dx is series G's
    fx = out["grain90deg-dx2.5um-fixed"].metrics
    big = out["grain90deg-dx2.5um-spec-target"].metrics
    assert out["grain90deg-dx2.5um-spec-target"].spec.config.target_width_m == 200e-6
    assert fx["n_particles"] - big["n_particles"] == 120 * 60 - 80 * 40      # 300 x 150 against 200 x 100 µm at 2.5 µm
    assert ab["n_particles"] - fx["n_particles"] == 160 * 80 - 120 * 60      # 400 x 200 µm with the layer
    page = json.loads((root / "rep" / "ch4" / "metrics.json").read_text())["grain_target_check"]["90"]
    assert page["ratio_spec_over_absorbing"]["ER_eroded"] == pytest.approx(big["ER_eroded"] / ab["ER_eroded"], rel=1e-12)
    assert page["ratio_fixed_over_absorbing"]["ER_damaged"] == pytest.approx(fx["ER_damaged"] / ab["ER_damaged"], rel=1e-12)
    # the layer takes energy, and the balance (kinetic + internal - work of constraints and layer) holds
    assert ab["absorbed_energy_share"] > 1e-3 and fx["absorbed_energy_share"] == 0.0
    assert abs(ab["energy_balance_rel"]) < 1e-3 and abs(big["energy_balance_rel"]) < 1e-3
    assert ab["eroded_in_layer_share"] == 0.0


def test_jet_boundary_check(outcomes):
    """The water-only jet on the fixed-face target against the same target with an absorbing layer
    (quick: 100 µm outside the 500 x 100 µm target at dx 10 µm): the particle count follows from the
    geometry, the same water is shot, the layer books its work and the balance holds, and the page's
    ratio is the runs' own."""
    root, out = outcomes
    fx, ab = out["w0-a90"].metrics, out["w0-a90-layer100um"].metrics
    assert ab["n_particles"] - fx["n_particles"] == 70 * 20 - 50 * 10
    assert ab["water_mass_kg_per_m"] == fx["water_mass_kg_per_m"]
    assert fx["absorbed_energy_J_per_m"] == 0.0 and ab["absorbed_energy_J_per_m"] > 0.0
    assert abs(ab["energy_balance_rel"]) < 1e-3 and abs(fx["energy_balance_rel"]) < 1e-3
    page = json.loads((root / "rep" / "ch4" / "metrics.json").read_text())["jet_layer_check"]["w0-a90"]
    if fx["eroded_mass_kg_per_m"] > 0:
        assert page["eroded_ratio_absorbing_over_fixed"] == pytest.approx(
            ab["eroded_mass_kg_per_m"] / fx["eroded_mass_kg_per_m"], rel=1e-12)
    assert (root / "rep" / "ch4" / "jet_layer_check.csv").stat().st_size > 100
