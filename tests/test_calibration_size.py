"""Size study of the calibrated material (calibration.size_study, issue #23).

Without YADE: the analysis on synthetic beams made from Bažant's law (its parameters
come back, the work of fracture of triangle records, the verdict sentence), the CLI's
refusals.  With YADE: the quick study (three beam heights, two uniaxial widths, one
packing) run once in a temporary folder, checked against hand formulas and an
independent weighted fit of its own run folders, and resumed from its cache.
"""
from __future__ import annotations

import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
B, F_HALF = 20e-6, 2.6625  # SENB thickness (m); ASTM E399 f(0.5)


def _law_beams(bft, d0, heights, tri_area=None):
    """SENB records whose nominal strength follows Bažant's law exactly."""
    out = []
    for s, W in enumerate(heights):
        sN = bft / math.sqrt(1 + W / d0)
        P = sN * 2 * B * W ** 2 / (3 * 4 * W)  # sigma_N = 3 P S / (2 b W^2), S = 4 W
        # a triangle record: up to P at 1 um, down to 0 at 3 um (area 1.5e-6 P)
        d = np.array([0.0, 0.5e-6, 1e-6, 2e-6, 3e-6])
        out.append({"height_m": W, "seed": s, "peak_load_N": P,
                    "toughness_Pa_sqrt_m": P * 4 * W / (B * W ** 1.5) * F_HALF,
                    "deflection_m": d, "load_N": np.array([0, 0.5, 1, 0.5, 0]) * P})
    return out


def test_analysis_recovers_the_law_and_the_work_of_fracture(tmp_path):
    from calibration.size_study import analyse, size_config

    cfg = size_config()
    heights = [60e-6, 60e-6, 120e-6, 120e-6, 240e-6, 240e-6]
    uni = [{"width_m": 240e-6, "seed": 1, "young_Pa": 50e9, "poisson": 0.2,
            "ucs_Pa": 700e6, "tensile_strength_Pa": 30e6}]
    s = analyse(cfg, _law_beams(40e6, 150e-6, heights), uni, calibrated_T_Pa=22.3e6,
                calibrated_E_Pa=40e9)
    fit = s["fit"]
    assert fit["resolved"] and fit["residual_rel_max"] < 1e-9
    assert fit["bft_Pa"] == pytest.approx(40e6, rel=1e-9)
    assert fit["d0_m"] == pytest.approx(150e-6, rel=1e-9)
    g = (2 / 3 * F_HALF) ** 2
    # K_inf = sqrt(g) B f_t sqrt(D0) = 1.775 * 40e6 * sqrt(1.5e-4) = 0.8696 MPa m^0.5
    assert fit["k_inf_Pa_sqrt_m"] == pytest.approx(1.775 * 40e6 * math.sqrt(150e-6), rel=1e-9)
    # G_f = g (B f_t)^2 D0 / E with E of the largest uniaxial specimen (50 GPa)
    assert fit["young_Pa"] == 50e9
    assert fit["fracture_energy_J_m2"] == pytest.approx(g * 1.6e15 * 150e-6 / 50e9, rel=1e-9)
    for row in s["table"]:
        W = row["height_m"]
        assert row["n"] == 2
        # the fitted K(W) = K_inf sqrt(W/(W + D0)) equals the measured K (exact data)
        assert row["fit_toughness_Pa_sqrt_m"] == pytest.approx(
            fit["k_inf_Pa_sqrt_m"] * math.sqrt(W / (W + 150e-6)), rel=1e-9)
        assert row["toughness_Pa_sqrt_m"][0] == pytest.approx(row["fit_toughness_Pa_sqrt_m"],
                                                              rel=1e-9)
        # classical bound 2 T (1 - a/W)^2 sqrt(W) f(1/2) = 1.33125 T sqrt(W)
        assert row["bound_calibrated_T_Pa_sqrt_m"] == pytest.approx(1.33125 * 22.3e6 * math.sqrt(W),
                                                                    rel=1e-12)
        assert math.isnan(row["bound_measured_T_Pa_sqrt_m"]) == (W != 240e-6)
        # RILEM G_F = triangle area / (b (W - a)) = 1.5e-6 P / (b W / 2)
        P = row["peak_load_N"][0]
        assert row["work_of_fracture_J_m2"][0] == pytest.approx(1.5e-6 * P / (B * W / 2),
                                                                rel=1e-12)
    # K_inf < 2.05: the verdict says no, and what radius K ∝ sqrt(R) would need
    assert s["verdict"].startswith("No: at R = 5 um")
    r_need = 5 * (2.05e6 / fit["k_inf_Pa_sqrt_m"]) ** 2
    assert f"R ≈ {r_need:.0f} um" in s["verdict"]
    assert "W ≥ 4.8 mm" in s["verdict"]  # (2.05 / (1.33125 * 22.3))^2 m = 4.77 mm
    # the report page of a resolved fit states K_inf and the verdict
    from tbcrun.config import to_dict

    from calibration.size_study import write_report

    s.update(config=to_dict(cfg), params_file="tbc", wall_time_s=1.0, run_time_s={"x": 2.0},
             evaluations_computed=6, evaluations_reused=0)
    page = write_report(json.loads(json.dumps(s, default=float)), tmp_path / "reports")
    html = page.read_text()
    assert f"{fit['k_inf_Pa_sqrt_m'] / 1e6:.4g} ± " in html and "No: at R = 5 um" in html
    assert (page.parent / "size_effect.png").stat().st_size > 10000
    assert (page.parent / "load_deflection.png").stat().st_size > 10000
    # the parameter file's size_effect block carries the same numbers, read back strictly
    from calibration.params import CalibratedParams, load_params, write_params
    from calibration.size_study import record_in_params
    from tbcrun.config import replace

    pfile = write_params(CalibratedParams(name="x"), tmp_path / "x.json")
    s["material"] = to_dict(CalibratedParams().material)
    record_in_params(replace(cfg, params=str(pfile)), s)
    se = load_params(pfile).size_effect
    assert se.measured and se.resolved and se.heights_m == (60e-6, 120e-6, 240e-6)
    assert se.packings == (2, 2, 2)
    assert se.k_inf_Pa_sqrt_m == pytest.approx(fit["k_inf_Pa_sqrt_m"], rel=1e-12)
    assert se.fracture_energy_J_m2 == pytest.approx(fit["fracture_energy_J_m2"], rel=1e-12)
    assert se.d0_m == pytest.approx(150e-6, rel=1e-9)
    for k, row in enumerate(s["table"]):
        assert se.toughness_Pa_sqrt_m[k] == pytest.approx(row["toughness_Pa_sqrt_m"][0])
        assert se.bound_Pa_sqrt_m[k] == pytest.approx(1.33125 * 22.3e6 * math.sqrt(
            row["height_m"]), rel=1e-12)
    assert se.verdict == s["verdict"] and se.target_Pa_sqrt_m == 2.05e6
    # a parameter file that holds another material is refused, not overwritten
    from tbcrun.config import ConfigError

    other = replace(CalibratedParams(name="x"), material=replace(CalibratedParams().material,
                                                                 young_Pa=1e9))
    write_params(other, pfile)
    with pytest.raises(ConfigError, match="another material"):
        record_in_params(replace(cfg, params=str(pfile)), s)


def test_verdict_for_a_toughness_the_model_can_reach():
    from calibration.size_study import verdict

    # K_inf 4.1 MPa m^0.5 ± 0.1, D0 = 1 mm: K(W) = 2.05 at W/(W + D0) = 1/4, W = D0/3
    fit = {"resolved": True, "k_inf_Pa_sqrt_m": 4.1e6, "k_inf_se_Pa_sqrt_m": 0.1e6,
           "d0_m": 1e-3}
    v = verdict(fit, 22.3e6)
    assert v.startswith("Yes: K_inf = 4.1")
    assert "W ≈ 0.33 mm" in v


def test_verdict_where_strength_falls_as_fast_as_lefm():
    """A positive slope with an intercept <= 0 (sigma_N falling at least as fast as W^-1/2):
    no D0, but K_inf = sqrt(g/A) from the slope, and the radius K ∝ sqrt(R) would need."""
    from calibration.size_study import verdict

    g = (2 / 3 * F_HALF) ** 2
    A = g / 0.3e6 ** 2            # K_inf = 0.3 MPa m^0.5, slope SE 10 % -> K SE 5 %
    fit = {"resolved": False, "slope": A, "slope_se": 0.1 * A, "intercept": -1e-16, "g": g}
    v = verdict(fit, 22.3e6)
    assert v.startswith("No: over these beams the nominal strength falls at least as fast as LEFM")
    assert "K_inf = sqrt(g/A) = 0.3 ± 0.015 MPa m^0.5" in v
    assert f"R ≈ {5 * (2.05 / 0.3) ** 2:.0f} um" in v and "W ≥ 4.8 mm" in v
    # no fall at all: nothing measured
    assert verdict({"resolved": False, "slope": -A, "slope_se": A, "g": g}, 22.3e6).startswith(
        "The fit resolves no size effect")


@pytest.mark.parametrize("args, match", [
    (("size", "--workers", "0"), "--workers = 0: must be >= 1"),
    (("size", "--estimate", "2"), "--estimate 2.0: the fraction"),
    (("size", "heights_m=[6e-5]"), "needs at least two beam heights"),
    (("size", "seeds=[1,1]"), "values must differ"),
])
def test_size_cli_rejects_bad_options(args, match):
    res = subprocess.run([sys.executable, "-m", "calibration", *args], cwd=REPO,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    assert match in res.stderr


# ----------------------------------------------------------------- the quick study (YADE)
@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    pytest.importorskip("yade")
    from calibration.size_study import run_size_study, size_config

    root = tmp_path_factory.mktemp("size")
    cfg = size_config(quick=True)
    summary = run_size_study(cfg, results_root=root / "results", reports_root=root / "reports",
                             executor="inline", stream=io.StringIO())
    return cfg, root, summary


def _runs(root, cfg, summary, prefix):
    out = []
    for d in sorted((root / "results" / cfg.study).glob(prefix + "-*")):
        if (d / "metrics.json").is_file():
            out.append((json.loads((d / "config.json").read_text()),
                        json.loads((d / "metrics.json").read_text()), d))
    return out


@pytest.mark.yade
def test_quick_study_numbers_follow_from_its_runs(quick):
    cfg, root, summary = quick
    bends = _runs(root, cfg, summary, "bend")
    assert len(bends) == 3 == len(summary["points"])
    W = np.array([c["config"]["height_m"] for c, m, d in bends])
    P = np.array([m["peak_load_N"] for c, m, d in bends])
    # nominal strength and K by hand from the stored peak loads
    sN = 1.5 * P * 4 * W / (B * W ** 2)
    K = P * 4 * W / (B * W ** 1.5) * F_HALF
    by_w = {p["height_m"]: p for p in summary["points"]}
    for w, s, k, (c, m, d) in zip(W, sN, K, bends):
        assert by_w[w]["nominal_strength_Pa"] == pytest.approx(s, rel=1e-12)
        assert by_w[w]["toughness_Pa_sqrt_m"] == pytest.approx(k, rel=1e-9)
        assert m["toughness_Pa_sqrt_m"] == pytest.approx(k, rel=1e-9)
        with np.load(d / "history.npz") as h:
            area = float(np.trapz(h["load_N"], h["deflection_m"]))
        assert by_w[w]["work_of_fracture_J_m2"] == pytest.approx(area / (B * w / 2), rel=1e-9)
    # an independent weighted regression of 1/sigma_N^2 on W (numpy polyfit, w = 1/Y_fit)
    fit = summary["fit"]
    yfit = fit["slope"] * W + fit["intercept"]
    coef, cov = np.polyfit(W, 1 / sN ** 2, 1, w=1 / yfit, cov=True)
    assert fit["slope"] == pytest.approx(coef[0], rel=1e-7)
    assert fit["intercept"] == pytest.approx(coef[1], rel=1e-7)
    assert fit["slope_se"] == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-6)
    # the fit reproduces every measured point within its stated residual
    pred = 1 / np.sqrt(coef[0] * W + coef[1])
    assert np.max(np.abs(sN / pred - 1)) <= fit["residual_rel_max"] * (1 + 1e-9)
    assert math.sqrt(np.sum(np.log(sN / pred) ** 2) / (len(W) - 2)) == pytest.approx(
        fit["residual_rel_sd"], rel=1e-6)
    for row in summary["table"]:
        assert row["fit_strength_Pa"] == pytest.approx(
            1 / math.sqrt(coef[0] * row["height_m"] + coef[1]), rel=1e-7)
    # K_inf = sqrt(g/A) where the strength falls with size, none where it does not
    assert fit["resolved"] == (coef[0] > 0)
    if fit["resolved"]:
        assert fit["k_inf_Pa_sqrt_m"] == pytest.approx(math.sqrt((2 / 3 * F_HALF) ** 2 / coef[0]),
                                                       rel=1e-7)
    else:
        assert math.isnan(fit["k_inf_Pa_sqrt_m"])
        assert "resolves no size effect" in summary["verdict"]


@pytest.mark.yade
def test_quick_study_bound_and_uniaxial_table(quick):
    cfg, root, summary = quick
    T = json.loads((REPO / "calibration" / "params" / "tbc.json").read_text())[
        "achieved"]["tensile_strength_Pa"]["mean"]
    for row in summary["table"]:
        assert row["bound_calibrated_T_Pa_sqrt_m"] == pytest.approx(
            1.33125 * T * math.sqrt(row["height_m"]), rel=1e-12)
    tens = {c["config"]["width_m"]: m for c, m, d in _runs(root, cfg, summary, "tension")}
    comp = {c["config"]["width_m"]: m for c, m, d in _runs(root, cfg, summary, "compression")}
    assert sorted(tens) == sorted(cfg.widths_m) == sorted(comp)
    for w in cfg.widths_m:
        u = summary["uniaxial"][str(w)]
        assert u["tensile_strength_Pa"][0] == tens[w]["peak_stress_Pa"]
        assert u["ucs_Pa"][0] == comp[w]["peak_stress_Pa"]
    assert summary["fit"]["young_Pa"] == comp[max(cfg.widths_m)]["young_Pa"]
    page = root / "reports" / cfg.study
    html = (page / "index.html").read_text()
    for needle in ("Bažant", "1.33 T sqrt(W)", "K_inf", "2.05", "size_effect.png"):
        assert needle in html
    assert (page / "size_table.csv").is_file() and (page / "bazant_fit.csv").is_file()


@pytest.mark.yade
def test_quick_study_resumes_from_its_cache(quick):
    from calibration.size_study import run_size_study

    cfg, root, summary = quick
    again = run_size_study(cfg, results_root=root / "results", reports_root=root / "reports",
                           executor="inline", stream=io.StringIO())
    assert again["evaluations_computed"] == 0 and again["evaluations_reused"] == 7
    assert again["fit"]["slope"] == summary["fit"]["slope"]


def test_cost_estimate_arithmetic():
    """Probe wall / fraction per run, x seeds; a failed probe priced per particle-step from
    the other uniaxial test of its size."""
    from calibration.size_study import price_rows

    done = {"test": "compression", "size_m": 1e-4, "run_id": "c", "steps_to_peak": 100,
            "probe_wall_s": 10.0, "status": "done", "error": "", "particles": 100, "steps": 400,
            "steps_ratio": 4.0, "s_per_particle_step": 10.0 / (100 * 400),
            "run_estimate_s": 10.0 / 0.25, "priced_from": ""}
    failed = {"test": "tension", "size_m": 1e-4, "run_id": "t", "steps_to_peak": 50,
              "probe_wall_s": 3.0, "status": "failed", "error": "blew up"}
    est = price_rows([done, dict(failed)], 0.25, n_seeds=3)
    c, t = est["rows"]
    assert c["design_estimate_s"] == pytest.approx(120.0)
    # 2.5e-4 s per particle-step x 100 particles x (4 x 50 / 0.25 = 800 steps) = 20 s
    assert t["run_estimate_s"] == pytest.approx(20.0) and t["priced_from"] == "c"
    assert est["total_core_s"] == pytest.approx(3 * (40.0 + 20.0))
    assert est["probe_wall_s"] == pytest.approx(13.0)
    with pytest.raises(RuntimeError, match="no other probe of its size"):
        price_rows([dict(failed)], 0.25, 3)


def test_design_sizes_seeds_and_steps():
    """Three seeds below the largest size, one at it; steps to the peak grow with the size;
    the same bonds (calibration/params/tbc.json) and a/W everywhere."""
    from calibration.size_study import design, size_config

    raw = json.loads((REPO / "calibration" / "params" / "tbc.json").read_text())["material"]
    specs = design(size_config())
    bends = [(sp.config.height_m, sp.seed, sp.config.steps_to_peak) for sp in specs["bend"]]
    assert bends == [(60e-6, 1, 64000), (60e-6, 2, 64000), (60e-6, 3, 64000),
                     (120e-6, 1, 128000), (120e-6, 2, 128000), (120e-6, 3, 128000),
                     (240e-6, 1, 256000)]
    comp = [(sp.config.width_m, sp.config.steps_to_peak) for sp in specs["compression"]]
    assert comp == [(60e-6, 5000)] * 3 + [(120e-6, 10000)] * 3 + [(180e-6, 15000)]
    assert [sp.config.steps_to_peak for sp in specs["tension"]][-1] == 12000
    for sp in specs["bend"] + specs["compression"] + specs["tension"]:
        assert sp.config.material.young_Pa == raw["young_Pa"]
        assert sp.config.material.tensile_strength_Pa == raw["tensile_strength_Pa"]
    assert {sp.config.notch_ratio for sp in specs["bend"]} == {0.5}
    assert {sp.config.thickness_m for sp in specs["bend"]} == {20e-6}
    # the longest runs first: the 240 um tests carry the highest cost
    assert max(specs["bend"], key=lambda sp: sp.cost).config.height_m == 240e-6
    assert len(design(size_config(largest_seeds=0))["bend"]) == 9
    # every beam but the tallest runs through its softening tail (the work of fracture); the
    # tallest stops once its peak is confirmed unless asked
    assert [sp.config.whole_tail for sp in specs["bend"]] == [True] * 6 + [False]
    assert all(sp.config.whole_tail for sp in
               design(size_config(largest_bend_whole_tail=True))["bend"])
