"""Slow calibration checks (``make test-slow``): the whole quick mode and quasi-statics.

* the quick mode as ``python -m calibration run --quick`` runs it (three
  packings, two iterations, rate and particle-size checks), its report and file;
* quasi-static: halving the loading rate changes the mean compressive and tensile
  peaks over five packings by less than two standard errors (issue #23).
"""
from __future__ import annotations

import io

import numpy as np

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
    for c in summary["rate_check"].values():     # the paired statistics of the stored peaks
        d = np.subtract(c["peaks_half"], c["peaks_full"])
        assert c["n"] == len(cfg.rate_seeds) >= 5
        assert c["mean_difference"] == pytest.approx(d.mean())
        assert c["se_difference"] == pytest.approx(d.std(ddof=1) / np.sqrt(d.size))
        se_m = np.std(c["peaks_full"], ddof=1) / np.sqrt(d.size)
        assert c["se_mean_full"] == pytest.approx(se_m)
        assert c["passed"] == (abs(d.mean()) < 2 * se_m)
        assert c["resolved"] == (abs(d.mean()) >= 2 * c["se_difference"])
    assert summary["size_check"]["radius_m"] == [5e-6, 10e-6] or \
        tuple(summary["size_check"]["radius_m"]) == (5e-6, 10e-6)
    html = (tmp_path / "rep" / "calibration-quick" / "index.html").read_text()
    assert "Quasi-static check" in html and "Particle-size sensitivity" in html


@pytest.mark.parametrize("mode", ["compression", "tension"])
def test_halving_the_rate_changes_the_mean_peak_by_less_than_two_standard_errors(mode):
    """Calibrated material at the calibration's loading rate, on its rate packings (>= 5).

    Issue #23, decision 2: a single 270-particle specimen's peak follows its failure path
    (at the start point of the optimisation, seed 1 moved +6.6 % on halving the rate; at
    the calibrated point of 2026-12-13 the mean of three packings moved +5.2 % in
    compression while 20,000 and 40,000 steps gave 495.7 and 510.9 MPa: scatter without a
    trend), so the criterion is statistical: the change of the mean peak over the packings
    within two standard errors of that mean (calibration/quasi_static.py).
    """
    from calibration import load_params
    from calibration.harness import CalibrationConfig
    from calibration.quasi_static import quasi_static_check
    from yade_scripts.uniaxial_driver import UniaxialConfig, run_uniaxial

    mat = load_params("tbc").material
    cal = CalibrationConfig()  # the loading rates and packings the calibration itself uses
    n0 = cal.steps_compression if mode == "compression" else cal.steps_tension
    peaks = [[run_uniaxial(UniaxialConfig(material=mat, mode=mode, width_m=cal.uniaxial_width_m,
                                          packing_seed=seed, steps_to_peak=n))["peak_stress_Pa"]
              for seed in cal.rate_seeds] for n in (n0, 2 * n0)]
    chk = quasi_static_check(*peaks)
    assert chk.n == len(cal.rate_seeds) >= 5
    assert chk.passed, chk.text(1e-6, "MPa")
