"""Both DEM engines against analytic Hertz impacts and against each other (tool push)."""
from __future__ import annotations

import io

import numpy as np
import pytest

from tbcrun.config import ConfigError
from yade_scripts.hertz_impact import HertzImpactConfig
from yade_scripts.tool_push import ToolPushConfig, compare_histories

CASES = [("sphere", 1.0), ("wall", 1.0), ("sphere", 0.5), ("wall", 0.5)]


def _run(engine, cfg, tmp_path):
    if engine == "yade":
        from yade_scripts import hertz_impact

        return hertz_impact.run(cfg)
    from liggghts_inputs import hertz_impact

    return hertz_impact.run(cfg, tmp_path)


@pytest.mark.yade
@pytest.mark.liggghts
@pytest.mark.parametrize("target, e", CASES)
@pytest.mark.parametrize("engine", ["yade", "liggghts"])
def test_hertz_impact(engine, target, e, tmp_path):
    cfg = HertzImpactConfig(target=target, restitution=e, closing_speed_m_per_s=2.0,
                            steps_per_contact=200)
    out = _run(engine, cfg, tmp_path)
    ref, s = cfg.hertz_reference(), out["summary"]
    if e == 1.0:
        # Undamped, frictionless Hertz: peak force and overlap to the integration error
        # (dt = t_c/200), contact time to one step, separation at the approach speed.
        assert s["max_force_N"] == pytest.approx(ref["max_force_N"], rel=1e-3)
        assert s["max_overlap_m"] == pytest.approx(ref["max_overlap_m"], rel=1e-3)
        assert s["contact_time_s"] == pytest.approx(ref["contact_time_s"], abs=1.5 * out["dt_s"])
        assert s["restitution"] == pytest.approx(1.0, abs=1e-4)
    else:
        # Tsuji damping is built to return the set restitution coefficient
        assert s["restitution"] == pytest.approx(e, abs=2e-3)
        assert s["max_force_N"] < ref["max_force_N"]


def test_liggghts_error_is_reported(tmp_path):
    from liggghts_inputs.runner import LiggghtsError, run_deck

    with pytest.raises(LiggghtsError, match="ERROR"):
        run_deck("atom_style granular\nno_such_command 1\n", tmp_path, name="bad")


def test_deck_is_generated_from_the_scene_config():
    from liggghts_inputs import hertz_impact

    cfg = HertzImpactConfig(target="wall", young_Pa=1.234567e11)
    text, steps = hertz_impact.deck(cfg)
    assert "1.234567000e+11" in text and "xplane 0.0" in text
    assert steps == int(np.ceil(cfg.duration_s / cfg.time_step_s()))


def test_bad_scene_config_refused():
    with pytest.raises(ConfigError, match="poisson = 0.6: must be > -1.0 and < 0.5"):
        HertzImpactConfig(poisson=0.6)
    with pytest.raises(ConfigError, match="target = 'cone': must be one of 'sphere', 'wall'"):
        HertzImpactConfig(target="cone")
    with pytest.raises(ConfigError, match="depth_m = 5e-05: must be < height_m"):
        ToolPushConfig(depth_m=50e-6)


def test_compare_histories_is_exact_for_known_signals():
    x = np.linspace(0, 1, 2001)
    a = 1.0 + np.sin(2 * np.pi * 5 * x)
    b = a + 0.1  # constant offset: relative RMS = 0.1 / RMS(a) = 0.1 / sqrt(1.5)
    c = compare_histories(x, a, x, b, window_m=0.2)  # window of one period removes the sine
    assert c["rel_rms_raw"] == pytest.approx(0.1 / np.sqrt(1.5), rel=1e-3)
    assert c["rel_rms_smoothed"] == pytest.approx(0.1, rel=2e-2)


@pytest.mark.yade
@pytest.mark.liggghts
def test_crosscheck_quick_tool_push_agrees(tmp_path):
    """Same packing, STL tool and contact law: the deterministic first contact agrees."""
    from studies.crosscheck import STUDY, push_comparison
    from tbcrun import run_study

    cfg = STUDY.config(quick=True)
    out = run_study(STUDY, cfg, results_root=tmp_path / "r", reports_root=tmp_path / "p",
                    executor="processes", workers=2, stream=io.StringIO())
    assert all(o.ok for o in out), [o.error for o in out if not o.ok]
    by = {o.spec.name: o for o in out}
    c = push_comparison(cfg, np.load(by["push-s1-yade"].folder.path / "force.npz"),
                        np.load(by["push-s1-liggghts"].folder.path / "force.npz"))
    # measured on this packing: first-contact RMS 8.8 %, first-peak ratio 0.974, smoothed
    # F_x RMS 1.2 %; the residual comes from the tangential damping and the unloading
    # (tension cut-off) that differ between the engines (yade_scripts/tool_push.py)
    assert c["first_contact_rel_rms"] < 0.12
    assert c["first_peak_ratio"] == pytest.approx(1.0, abs=0.05)
    assert c["Fx_rel_rms_smoothed"] < cfg.rms_tolerance
    assert (by["push-s1-yade"].metrics["n_particles"]
            == by["push-s1-liggghts"].metrics["n_particles"])
    # the damped impacts return the set restitution in both engines
    for name in ("hertz-wall-damped-yade", "hertz-wall-damped-liggghts"):
        assert by[name].metrics["sim_restitution"] == pytest.approx(cfg.damped_restitution,
                                                                   abs=2e-3)
    assert "push_force.png" in (tmp_path / "p" / "crosscheck" / "index.html").read_text()
    # (c) the bonded cut on YADE and LAMMPS over 3 packings, on ch6's production scene (the row
    # periodic across y) at its quick size.  The first push agrees (measured 2026-12-24 on
    # packings 0, 1, 3: peak F_x -1 %, removed mass +3 %); what follows it does not: LAMMPS's
    # work is +23 %, its broken bonds +15 % and its steady-window mean F_x (the debris against
    # the tool past a quarter of the stroke) x 2.2, as between side walls (x 2.0, +17 %, +16 %),
    # where the debris cannot leave the row sideways either; the excess goes with the tool's
    # friction (benchmarks/lammps_cut_tool.py: frictionless in both engines, work x 0.91, not
    # with its stiffness or ridge height).  Asserted as measured, so that a change shows; the free row, where every quantity agrees, is tests/test_lammps_cutting.py's.
    import json

    assert cfg.cut.periodic_y and cfg.cut.ny == 1
    cut = json.loads((tmp_path / "p" / "crosscheck" / "metrics.json").read_text())["cut"]
    rows = {r["variant"]: r["quantities"] for r in cut["rows"]}
    lmp, yd = rows["lammps"], rows["yade"]
    assert lmp["peak F_x (N)"]["accepted"] and lmp["removed mass (kg)"]["accepted"]
    ratio = {k: lmp[k]["mean"] / yd[k]["mean"] for k in lmp}
    for name in ("work ∫F_x dx (J)", "broken bonds"):
        assert 1.0 < ratio[name] < 1.40, (name, lmp[name], yd[name])
    assert 1.5 < ratio["mean F_x (N)"] < 3.0, ratio
    # the criteria differ: the sum Fr/Fcr + |Fs|/Fcs breaks more bonds under mixed loading,
    # classed by their larger term; measured -22 to -33 % tensile breaks per packing
    assert 0.55 < ratio["tensile breaks"] < 0.90, ratio
    assert "cut_engines.png" in (tmp_path / "p" / "crosscheck" / "index.html").read_text()
