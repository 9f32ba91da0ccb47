"""Slow calibration checks (``make test-slow``): the whole quick mode and quasi-statics.

* the quick mode as ``python -m calibration run --quick`` runs it (three
  packings, two iterations, rate and particle-size checks), its report and file;
* quasi-static: halving the loading rate moves the mean compressive and tensile
  peaks over the three packings by less than 2 % (the issue's criterion).
"""
from __future__ import annotations

import io

import pytest

pytest.importorskip("yade")

pytestmark = [pytest.mark.slow, pytest.mark.yade]


def test_quick_mode_end_to_end(tmp_path):
    from calibration import load_params
    from calibration.harness import calibrate, quick_config

    cfg = quick_config()
    summary = calibrate(cfg, results_root=tmp_path / "r", reports_root=tmp_path / "rep",
                        params_dir=tmp_path / "p", executor="processes", workers=2,
                        stream=io.StringIO())
    prm = load_params(tmp_path / "p" / "tbc-quick.json")
    assert prm.packing_seeds == (1, 2, 3)
    assert prm.achieved.young_Pa.n == 3 and prm.achieved.young_Pa.sd > 0
    assert set(summary["rate_check"]) == {"compression", "tension", "bend"}
    assert summary["size_check"]["radius_m"] == [5e-6, 10e-6] or \
        tuple(summary["size_check"]["radius_m"]) == (5e-6, 10e-6)
    html = (tmp_path / "rep" / "calibration-quick" / "index.html").read_text()
    assert "Quasi-static check" in html and "Particle-size sensitivity" in html


@pytest.mark.parametrize("mode", ["compression", "tension"])
def test_halving_the_rate_moves_the_mean_peak_less_than_2_percent(mode):
    """Calibrated material, mean over the three packings of the calibration.

    A single 270-particle specimen's compressive peak follows its failure path: at the
    start point of the optimisation, seed 1 moved +6.6 % on halving the rate.  The
    criterion is applied to the mean over the packings, the quantity the calibration
    reports.  At the calibrated point of 2026-12-13 the compression case FAILS
    (504.5 -> 530.9 MPa, +5.2 %; 20,000 and 40,000 steps give 495.7 and 510.9 MPa: scatter
    of ±3 % without a trend, calibration/README.md §4); tension passes.
    """
    import numpy as np

    from calibration import load_params
    from yade_scripts.uniaxial_driver import UniaxialConfig, run_uniaxial

    from calibration.harness import CalibrationConfig

    mat = load_params("tbc").material
    cal = CalibrationConfig()  # the loading rates the calibration itself uses
    n0 = cal.steps_compression if mode == "compression" else cal.steps_tension
    means = []
    for n in (n0, 2 * n0):
        means.append(np.mean([run_uniaxial(UniaxialConfig(
            material=mat, mode=mode, width_m=60e-6, packing_seed=seed,
            steps_to_peak=n))["peak_stress_Pa"] for seed in (1, 2, 3)]))
    assert abs(means[1] - means[0]) / means[0] < 0.02
