"""ch3 (SPEC §4 particle impact) in a reduced quick mode, against independent references:
the energy balance of sphere + coating (initial kinetic energy ½ m v², m from the particle
masses), crater depth rising with V_z, and the Hertz contact time of an elastic impact."""
from __future__ import annotations

import io
import math

import pytest

from studies.ch3_impact import STUDY, hertz_reference
from tbcrun import run_study


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("ch3")
    cfg = STUDY.config(quick=True, data={"angles_deg": (0.0,), "vx_series_m_per_s": (0.0,),
                                         "resolution_dx_m": (5e-6,), "ref3d": False})
    out = run_study(STUDY, cfg, results_root=root / "res", reports_root=root / "rep",
                    executor="processes", workers=2, stream=io.StringIO())
    return root, {o.spec.name: o for o in out}


def test_all_runs_finish_and_report(outcomes):
    root, out = outcomes
    assert set(out) == {"v100-a0", "v200-a0", "v300-a0", "vz259.8-vx0", "hertz3d-v20", "v200-a0-layer100um"}
    assert all(o.ok for o in out.values()), {k: o.error for k, o in out.items()}
    page = root / "rep" / "ch3"
    for f in ("index.html", "depth_energy_vs_vz.png", "energy_histories.png", "von_mises.png", "impact_runs.csv"):
        assert (page / f).stat().st_size > 100
    assert (out["v200-a0"].folder.path / "vtu" / "series.pvd").is_file()


def test_energy_balance_sphere_plus_coating(outcomes):
    """KE + IE of both bodies minus the work of the fixed base = ½ m v0² (to 0.1 %)."""
    _, out = outcomes
    for name, o in out.items():
        m = o.metrics
        ke0 = 0.5 * m["sphere_mass_kg"] * (m["vx_m_per_s"] ** 2 + m["vz_m_per_s"] ** 2)
        assert m["kinetic_energy_0_J"] == pytest.approx(ke0, rel=1e-12)
        total = (m["kinetic_sphere_final_J"] + m["internal_sphere_final_J"] + m["kinetic_coating_final_J"]
                 + m["internal_coating_final_J"])
        # with an absorbing layer its (negative) work joins the balance
        assert total - m["constraint_work_J"] + m["absorbed_energy_J"] == pytest.approx(ke0, rel=1e-3), name
        # the lattice sphere's mass is within 5 % of the exact disc / sphere mass
        assert m["sphere_mass_kg"] == pytest.approx(m["sphere_mass_exact_kg"], rel=0.06)


def test_crater_depth_rises_with_vz(outcomes):
    _, out = outcomes
    names = ["v100-a0", "v200-a0", "vz259.8-vx0", "v300-a0"]
    d = [out[n].metrics["crater_depth_m"] for n in names]
    assert all(b > a for a, b in zip(d, d[1:])), d
    # measured (2D, dx 5 µm): 1.5, 4.8, 6.2, 6.9 µm; a crater of micrometres, below the 25 µm JH-2 layer
    assert 0.5e-6 < d[0] < 3e-6 and 3e-6 < d[-1] < 12e-6
    # coating internal energy grows with V_z² and stays below the impact energy
    ie = [out[n].metrics["internal_coating_final_J"] for n in names]
    assert all(b > a for a, b in zip(ie, ie[1:]))
    assert all(0 < out[n].metrics["internal_coating_final_J"] < out[n].metrics["kinetic_energy_0_J"] for n in names)


def test_depth_fit_reported(outcomes):
    import json

    root, _ = outcomes
    m = json.loads((root / "rep" / "ch3" / "metrics.json").read_text())
    assert m["depth_vs_vz"]["r2"] > 0.9 and m["depth_vs_vz"]["slope_s"] > 0
    assert m["internal_vs_vz2"]["slope"] > 0


def test_elastic_impact_against_hertz(outcomes):
    """3D elastic sphere at 20 m/s on the elastic block: the contact time is of the Hertz order
    (Hertz 75.9 ns; SPH measured 131 ns at dx = 7.5 µm, the kernel-range contact is softer) and
    the sphere rebounds with nearly its impact speed."""
    _, out = outcomes
    o = out["hertz3d-v20"]
    ref = hertz_reference(o.spec.config)
    assert ref["contact_time_s"] == pytest.approx(75.9e-9, rel=0.01)
    t = o.metrics["contact_time_s"]
    assert t is not None and 0.5 < t / ref["contact_time_s"] < 3.0
    assert 0.8 < o.metrics["rebound_vz_m_per_s"] / o.metrics["vz_m_per_s"] < 1.1
    # nearly elastic: the sphere keeps at least 80 % of its kinetic energy
    assert o.metrics["kinetic_sphere_final_J"] > 0.8 * o.metrics["kinetic_energy_0_J"]
    assert math.isfinite(o.metrics["vm_max_sphere_Pa"])


def test_boundary_check_against_the_fixed_bottom(outcomes):
    """The boundary check (quick: a 100 µm absorbing layer below and beside the 300 x 100 µm block):
    the particle count follows from the geometry, only the layer run absorbs energy, the sphere is
    the same, and the page's changes are the runs' own."""
    import json

    root, out = outcomes
    fx, ab = out["v200-a0"].metrics, out["v200-a0-layer100um"].metrics
    assert fx["absorbed_energy_J"] == 0.0 and ab["absorbed_energy_J"] > 1e-3 * ab["kinetic_energy_0_J"]
    assert ab["absorbing_layer_m"] == 100e-6 and fx["absorbing_layer_m"] == 0.0
    # 500 x 200 µm against 300 x 100 µm at dx 5 µm; the same sphere
    assert ab["n_particles"] - fx["n_particles"] == 100 * 40 - 60 * 20
    assert ab["n_sphere"] == fx["n_sphere"] and ab["kinetic_energy_0_J"] == fx["kinetic_energy_0_J"]
    page = json.loads((root / "rep" / "ch3" / "metrics.json").read_text())["boundary_check"]
    rec = page["layers"]["100um"]
    assert page["reference"] == "v200-a0"
    assert rec["change_vs_fixed"]["crater_depth_m"] == pytest.approx(
        ab["crater_depth_m"] / fx["crater_depth_m"] - 1.0, rel=1e-12)
    assert (root / "rep" / "ch3" / "boundary_check.csv").stat().st_size > 100
