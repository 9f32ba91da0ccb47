"""Series G of ch4: one abrasive grain of the SPEC §5 jet on the dry ZrO2 coating
(:mod:`sph_scenes.awj_grain`), against independent references: the exact grain mass, the
energy balance (kinetic energy ½ m v² of the grain at the start), convergence of the eroded
mass under a halving of dx, and Zeng–Kim's ordering (normal impacts erode more than 30° ones)."""
from __future__ import annotations

import math

import pytest

from sph_scenes.awj_grain import GrainImpactConfig, build, grain_mass_kg_per_m, run
from tbcrun.config import replace


def test_grain_mass_and_bad_input():
    cfg = GrainImpactConfig()
    assert grain_mass_kg_per_m(cfg) == pytest.approx(3420.0 * math.pi * 12.5e-6 ** 2, rel=1e-12)
    with pytest.raises(ValueError, match="grain_diameter_m"):
        build(replace(cfg, dx_m=10e-6))                      # 2.5 spacings across the grain
    with pytest.raises(ValueError, match="target_width_m"):
        build(replace(cfg, target_width_m=80e-6))
    sim, info = build(cfg)
    # the lowest grain particle starts one dx above the surface, on a path that reaches x = 0
    assert info["centre"][1] == pytest.approx(info["z_surface"] + 12.5e-6 + cfg.dx_m, rel=1e-12)
    assert info["grain_mass_lattice_kg"] == pytest.approx(grain_mass_kg_per_m(cfg), rel=0.05)


@pytest.fixture(scope="module")
def impacts(tmp_path_factory):
    root = tmp_path_factory.mktemp("grain")
    out = {}
    for name, kw in {"a90-dx2.5": dict(angle_deg=90.0, dx_m=2.5e-6), "a90-dx1.25": dict(angle_deg=90.0, dx_m=1.25e-6),
                     "a30-dx2.5": dict(angle_deg=30.0, dx_m=2.5e-6)}.items():
        # a 150 ns window (the eroded mass still grows; it levels off by ~600 ns): the test checks the
        # numerics on a short run
        out[name] = run(replace(GrainImpactConfig(), frames=0, t_window_s=150e-9, **kw), root / name)
    return out


def test_energy_balance(impacts):
    for name, m in impacts.items():
        assert m["grain_kinetic_energy_J_per_m"] == pytest.approx(0.5 * m["grain_mass_kg_per_m"] * 300.0 ** 2, rel=1e-12)
        # kinetic + internal of grain and coating minus the work of the fixed faces = ½ m v² of the grain
        assert abs(m["energy_balance_rel"]) < 1e-3, name


def test_eroded_mass_converges_and_orders_with_angle(impacts):
    fine, coarse, a30 = impacts["a90-dx1.25"], impacts["a90-dx2.5"], impacts["a30-dx2.5"]
    # measured 8.28 -> 7.14 kg/kg (-14 %) at normal incidence
    assert coarse["ER_eroded"] > 1.0 and fine["ER_eroded"] > 1.0
    assert abs(fine["ER_eroded"] / coarse["ER_eroded"] - 1.0) < 0.25
    assert abs(fine["ER_damaged"] / coarse["ER_damaged"] - 1.0) < 0.25
    # Zeng–Kim (and every brittle-erosion model): a normal impact erodes more than a 30° one
    assert a30["ER_eroded"] < coarse["ER_eroded"]
    for m in impacts.values():
        # the grain rebounds, the damage stays clear of the fixed bottom (150 µm)
        assert m["rebound_vz_m_per_s"] > 0.0
        assert 0.0 < m["damaged_depth_m"] < 0.8 * 150e-6



def test_nonlocal_contact_switches_and_threshold_free_measures(tmp_path):
    """The switches of issue #24 on the grain: a damage radius below the spacing is the local law
    (the nonlocal average then holds the particle alone), surface contact keeps the energy balance,
    and the two threshold-free measures (mass-weighted damage, crack volume) obey their bounds."""
    base = replace(GrainImpactConfig(), dx_m=5e-6, t_window_s=100e-9, frames=0)
    local = run(base, tmp_path / "local")
    tiny = run(replace(base, damage_radius_m=0.5 * base.dx_m), tmp_path / "tiny")
    for k in ("ER_eroded", "ER_damaged", "ER_damage_integral", "ER_dilated", "crater_depth_m"):
        assert tiny[k] == pytest.approx(local[k], rel=1e-9, abs=1e-15), k
    nl = run(replace(base, damage_radius_m=10e-6, av_switch="balsara", interbody="contact"), tmp_path / "nl")
    assert abs(local["energy_balance_rel"]) < 1e-3
    # the penalty contact integrates less exactly (measured 1.05 % with contact alone at dx 5 um,
    # 6e-5 without; 1.4 % with all three switches): a bound, not the pair sums' round-off
    assert abs(nl["energy_balance_rel"]) < 0.03
    for m in (local, nl):
        # sum m D lies between the fully damaged mass (D > 0.99 counted as 1) and the whole damaged set
        assert 0.99 * m["ER_damaged"] <= m["ER_damage_integral"] + 1e-12
        assert m["ER_dilated"] > 0.0
    # averaging spreads the damage over R around each yielding particle: more mass damaged
    assert nl["ER_damage_integral"] > 1.5 * local["ER_damage_integral"]
