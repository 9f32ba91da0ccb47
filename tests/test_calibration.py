"""Calibration harness: strict parameter files, CLI, optimiser, quick calibration.

The quick calibration (one packing, one iteration, small specimens) runs once
per session in a temporary folder; its numbers are asserted against the
measurements recorded in ``calibration/README.md`` (quick specimen, start
point), and a second call must reuse every cached evaluation.
"""
from __future__ import annotations

import copy
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tbcrun.config import ConfigError, to_dict

REPO = Path(__file__).resolve().parents[1]


# ----------------------------------------------------------------- parameter files
def _valid_mapping() -> dict:
    from calibration.params import CalibratedParams

    return to_dict(CalibratedParams())


def test_committed_parameter_file_loads_strictly():
    from calibration import load_params

    prm = load_params("tbc")
    assert prm.material.law == "cohfrict"
    assert prm.material.radius_m == pytest.approx(5e-6)
    assert len(prm.packing_seeds) >= 3
    assert prm.yade_version.startswith("2023.02")
    assert not prm.quick
    # the file states honestly which targets it meets
    for key in ("young_Pa", "poisson", "ucs_Pa", "tensile_strength_Pa", "toughness_Pa_sqrt_m"):
        p = getattr(prm.achieved, key)
        assert p.n == len(prm.packing_seeds)
        assert p.within_tolerance == (abs(p.error) <= (0.02 if key == "poisson" else
                                                        0.05 if key.startswith("tough") else 0.03))
        if not p.within_tolerance:
            assert p.note, f"{key} misses its target without a reason"


@pytest.mark.parametrize("path, value, match", [
    (("material", "tensile_strength_Pa"), -1.0, r"material\.tensile_strength_Pa = -1\.0"),
    (("material", "stiffness_ratio"), 0.0, r"material\.stiffness_ratio = 0\.0"),
    (("material", "bonding_range"), 0.8, r"material\.bonding_range = 0\.8"),
    (("achieved", "poisson", "mean"), 0.7, r"poisson\.mean = 0\.7"),
    (("achieved", "ucs_Pa", "mean"), -5.0, r"ucs_Pa"),
    (("material", "law"), "parallel_bond", r"material\.law = 'parallel_bond'"),
])
def test_non_physical_entries_refused(path, value, match):
    from calibration.params import params_from_mapping

    data = _valid_mapping()
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    with pytest.raises(ConfigError, match=match):
        params_from_mapping(data)


@pytest.mark.parametrize("path", [("material", "cohesion_Pa"), ("packing_seeds",),
                                  ("achieved", "toughness_Pa_sqrt_m", "sd"), ("yade_version",)])
def test_missing_entry_refused_and_named(path):
    from calibration.params import params_from_mapping

    data = _valid_mapping()
    node = data
    for k in path[:-1]:
        node = node[k]
    del node[path[-1]]
    with pytest.raises(ConfigError, match=f"missing entry '{path[-1]}'"):
        params_from_mapping(data)


def test_unknown_entry_refused(tmp_path):
    from calibration import load_params

    data = _valid_mapping()
    data["material"]["bond_radius_multiplier"] = 1.0
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"bad\.json.*unknown key\(s\) 'bond_radius_multiplier'"):
        load_params(p)


def test_missing_file_names_available(tmp_path):
    from calibration import load_params

    with pytest.raises(ConfigError, match="does not exist.*available: .*tbc"):
        load_params("no-such-set")


def test_scenes_read_parameter_files_without_importing_the_harness():
    """The dependency runs one way: every scene module, and the scene calls that read a
    parameter file (``inputs()``, ``material()``, the session material), import no
    ``calibration`` module at all; the material they read is the committed file's."""
    code = r"""
import json, pkgutil, sys, importlib
import yade_scripts
mods = [m.name for m in pkgutil.iter_modules(yade_scripts.__path__)]
for m in mods:
    importlib.import_module("yade_scripts." + m)
from yade_scripts.cutting import CuttingConfig
from yade_scripts.indentation import IndentationConfig
from yade_scripts.bonded_material import MaterialConfig, session_material
inp = CuttingConfig().inputs()
assert IndentationConfig().inputs() == inp
mat = session_material(MaterialConfig())
assert CuttingConfig().material().young_Pa == mat.young_Pa
print(json.dumps({"modules": mods, "young_Pa": mat.young_Pa,
                  "input_young_Pa": inp["calibration:tbc"]["young_Pa"],
                  "calibration_modules": sorted(k for k in sys.modules
                                                if k.split(".")[0] == "calibration")}))
"""
    res = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert {"cutting", "indentation", "bonded_material", "params_file",
            "three_point_bend"} <= set(out["modules"])
    assert out["calibration_modules"] == []
    raw = json.loads((REPO / "calibration" / "params" / "tbc.json").read_text())
    assert out["young_Pa"] == raw["material"]["young_Pa"]
    assert out["input_young_Pa"] == raw["material"]["young_Pa"]


def test_calibration_params_is_the_scene_reader():
    """``calibration.params`` re-exports the one reader (no second copy to drift)."""
    import calibration
    import calibration.params as cp
    import yade_scripts.params_file as pf

    for name in ("load_params", "params_from_mapping", "params_input", "write_params",
                 "CalibratedParams"):
        assert getattr(cp, name) is getattr(pf, name)
    assert calibration.load_params is pf.load_params
    assert pf.PARAMS_DIR == REPO / "calibration" / "params"


def test_written_file_round_trips(tmp_path):
    from calibration.params import CalibratedParams, load_params, write_params

    p = write_params(CalibratedParams(name="x"), tmp_path / "x.json")
    assert to_dict(load_params(p)) == to_dict(CalibratedParams(name="x"))


# ----------------------------------------------------------------- command line
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "calibration", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("args, match", [
    (("run", "--workers", "0"), "--workers = 0: must be >= 1"),
    (("run", "no_such_key=1"), "unknown key(s) 'no_such_key'"),
    (("run", "seeds=[1,1]"), "seeds must differ"),
    (("run", "start.tensile_strength_Pa=-3e6"), "start.tensile_strength_Pa = -3000000.0"),
    (("run", "--executor", "gpu"), "invalid choice: 'gpu'"),
    (("run", "--bogus"), "unrecognized arguments: --bogus"),
])
def test_cli_rejects_bad_options(args, match):
    res = _cli(*args)
    assert res.returncode == 2
    assert match in res.stderr


def test_cli_check_committed_file():
    res = _cli("check", "calibration/params/tbc.json")
    assert res.returncode == 0, res.stderr
    assert "valid parameter file 'tbc'" in res.stdout


# ----------------------------------------------------------------- optimiser
def test_broyden_solves_a_linear_log_model_in_few_steps():
    """On an exactly log-linear response with a Jacobian unlike the initial guess,
    Broyden's update converges (the property a DEM calibration relies on)."""
    from calibration.optimiser import INITIAL_JACOBIAN, Broyden

    A = INITIAL_JACOBIAN + np.array([[0, 0.1, 0, 0], [0, 0.2, 0, 0.05],
                                     [0.1, 0, -0.2, 0], [0.2, 0, 0.3, 0.3]])
    x_true = np.log([40e9, 0.25, 25e6, 5.0])
    opt = Broyden(np.log([54e9, 0.28, 30e6, 5.7]), np.full(4, -50.0), np.full(4, 50.0))
    for it in range(12):
        r = A @ (opt.x - x_true)
        if np.max(np.abs(r)) < 1e-3:
            break
        opt.update(r)
    assert np.max(np.abs(A @ (opt.x - x_true))) < 1e-3
    assert it <= 10


def test_broyden_respects_bounds_and_reports_pinned():
    from calibration.optimiser import Broyden

    opt = Broyden(np.zeros(4), -np.ones(4), np.array([1, 1, 1, 0.1]))
    opt.update(np.array([0, 0, 0, -5.0]))  # wants c/σ_t far above its bound
    assert opt.x[3] == pytest.approx(0.1)
    assert "cohesion_ratio" in opt.pinned()


def test_rate_check_pairs_the_same_packings_at_both_rates():
    """Issue #23: the quasi-static check runs every test on >= 5 packings at the calibration
    rate and at half of it; the calibration's own packings are reused, not run twice."""
    from calibration.harness import START, quick_config, verification_specs
    from tbcrun.config import ConfigError

    cfg = quick_config()
    ver = verification_specs(cfg, START)
    for kind in ("compression", "tension", "bend"):
        full, half = ver["fullrate"][kind], ver["halfrate"][kind]
        assert [s.config.packing_seed for s in full] == [s.config.packing_seed for s in half] \
            == list(cfg.rate_seeds) and len(cfg.rate_seeds) >= 5
        # the calibration seeds' full-rate runs are the calibration runs themselves
        assert {s.run_id for s in ver[kind]} <= {s.run_id for s in full}
        assert not {s.run_id for s in full} & {s.run_id for s in half}
    with pytest.raises(ConfigError, match="at least 5 distinct packings"):
        quick_config(rate_seeds=(1, 2, 3))
    assert quick_config(rate_check=False, rate_seeds=(1,)).rate_seeds == (1,)


# ----------------------------------------------------------------- quick calibration
@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    pytest.importorskip("yade")
    from calibration.harness import calibrate, quick_config

    root = tmp_path_factory.mktemp("cal")
    cfg = quick_config(seeds=(1,), max_iterations=1, rate_check=False, size_check=False,
                       steps_compression=1500, steps_tension=1500, steps_bend=3000)
    log = io.StringIO()
    summary = calibrate(cfg, results_root=root / "results", reports_root=root / "reports",
                        params_dir=root / "params", executor="inline", stream=log)
    return cfg, root, summary, log.getvalue()


@pytest.mark.yade
def test_quick_calibration_writes_params_and_report(quick_run):
    from calibration import load_params

    cfg, root, summary, log = quick_run
    prm = load_params(root / "params" / "tbc-quick.json")
    assert prm.quick and prm.packing_seeds == (1,)
    assert prm.yade_version.startswith("2023.02")
    html = (root / "reports" / "calibration-quick" / "index.html").read_text()
    for needle in ("Targets and achieved properties", "Optimisation history", "curves.png",
                   "cracks.png", "Wall time"):
        assert needle in html
    assert (root / "reports" / "calibration-quick" / "targets.csv").is_file()
    assert "iteration 0" in log


#: the quick point (start parameters, 40 x 40 x 80 um, seed 1, 1500/1500/3000 steps to the
#: peaks), measured 2026-12-13 with YADE 2023.02a single-threaded (bit-reproducible) on a
#: packing generated single-threaded (randomDensePack depends on the thread count; an
#: earlier record, 32.8 GPa / 14.7 MPa, came from a packing cached under two threads).
#: The small specimen is softer and weaker than the 60-um one of the full calibration.
QUICK_REFERENCE = {"young_Pa": 25.65e9, "poisson": 0.2447, "ucs_Pa": 258.2e6,
                   "tensile_strength_Pa": 11.62e6, "toughness_Pa_sqrt_m": 0.1593e6}


@pytest.mark.yade
def test_quick_calibration_numbers(quick_run):
    """Regression against the recorded quick values, plus physical consistency."""
    cfg, root, summary, log = quick_run
    p = {k: v[0] for k, v in summary["properties"].items()}
    for key, ref in QUICK_REFERENCE.items():
        assert p[key] == pytest.approx(ref, rel=0.03), key
    T, K = p["tensile_strength_Pa"], p["toughness_Pa_sqrt_m"]
    assert 10 < p["ucs_Pa"] / T < 40
    # K_Ic of a 60 um beam is far below 2.05 MPa m^0.5, near the ligament limit
    from yade_scripts.three_point_bend import toughness_bound_Pa_sqrt_m

    bound = toughness_bound_Pa_sqrt_m(T, cfg.bend_height_m)
    assert 0.3 * bound < K < 1.6 * bound
    assert K < 0.2 * 2.05e6  # far below the target, and the report says why
    assert "needs W of" in summary["notes"]["toughness_Pa_sqrt_m"]


@pytest.mark.yade
def test_quick_calibration_resumes_from_cache(quick_run):
    from calibration.harness import calibrate

    cfg, root, summary, log = quick_run
    again = calibrate(cfg, results_root=root / "results", reports_root=root / "reports",
                      params_dir=root / "params", executor="inline", stream=io.StringIO())
    assert again["evaluations_computed"] == 0
    assert again["properties"] == summary["properties"]


def test_a_run_is_not_reused_once_its_calibrated_material_changed(tmp_path):
    """The run identity includes the material of the parameter set a scene names."""
    from calibration.params import load_params, write_params
    from tbcrun import RunSpec
    from tbcrun.config import replace
    from yade_scripts.cutting import CuttingConfig
    from yade_scripts.indentation import IndentationConfig

    base = load_params("tbc")
    path = tmp_path / "set.json"
    for cls in (CuttingConfig, IndentationConfig):
        def run_id() -> str:
            return RunSpec("r", cls(params=str(path))).run_id

        write_params(base, path)
        first = run_id()
        # the same material, another timestamp and wall time: the same run
        write_params(replace(base, created="2000-01-01T00:00:00+00:00", wall_time_s=1.0), path)
        assert run_id() == first
        # a 1 % stiffer bond in the same file: another run
        write_params(replace(base, material=replace(
            base.material, young_Pa=1.01 * base.material.young_Pa)), path)
        assert run_id() != first
        # a scene that reads no file keeps the identity it had before inputs existed
        assert "inputs" not in RunSpec("r", cls(params="")).record()


def test_a_calibration_keeps_the_size_effect_of_its_own_material_only(tmp_path):
    """The size study's block of a parameter file survives a calibration that lands on the
    same material, and is reset where the material changed (it was measured on the old one);
    a size_effect block with one value missing is refused by name."""
    from calibration.harness import _kept_size_effect
    from calibration.params import CalibratedParams, SizeEffect, params_from_mapping, write_params
    from tbcrun.config import replace

    block = SizeEffect(measured=True, heights_m=(60e-6, 120e-6), packings=(3, 3),
                       toughness_Pa_sqrt_m=(0.19e6, 0.25e6), toughness_sd_Pa_sqrt_m=(0.09e6, 0.05e6),
                       bound_Pa_sqrt_m=(0.23e6, 0.325e6), work_of_fracture_J_m2=(2.0, 2.5),
                       final_load_fraction=(0.3, 0.25), verdict="No.")
    base = replace(CalibratedParams(name="set"), size_effect=block)
    write_params(base, tmp_path / "set.json")
    assert _kept_size_effect("set", base.material, tmp_path) == block
    stiffer = replace(base.material, young_Pa=1.01 * base.material.young_Pa)
    assert _kept_size_effect("set", stiffer, tmp_path) == SizeEffect()
    assert _kept_size_effect("absent", base.material, tmp_path) == SizeEffect()
    data = to_dict(base)
    data["size_effect"]["packings"] = [3]
    with pytest.raises(ConfigError, match="size_effect.packings: 1 values for 2 beam heights"):
        params_from_mapping(data)
