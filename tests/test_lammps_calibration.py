"""The LAMMPS calibration beside YADE's (issue #26, item 3): lammps_inputs/calibrate_bpm.py.

Each test checks against a reference computed here independently: the exact modulus of a
simple cubic lattice in compression, the cache file of YADE's packing located by the hash
rule written out here, Broyden's update formula evaluated by hand on the iterations'
residuals, and the means over the run folders' own metrics for the report page.
Small specimens only (at most 128 spheres in the lattice, the harness's quick 40-um
specimens in the calibration); one LAMMPS process at a time."""
from __future__ import annotations

import hashlib
import html
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lammps_inputs import bpm
from tbcrun.config import replace
from yade_scripts.params_file import load_params
from yade_scripts.uniaxial_compression import CompressionConfig

TBC = load_params("tbc").material
REPO = Path(__file__).resolve().parents[1]


def test_cubic_lattice_compression_gives_the_lattice_modulus(tmp_path):
    # Simple cubic lattice of touching equal spheres (R 5 um, 4 x 4 x 8 in 40 x 40 x 80 um)
    # bonded to its 6 nearest neighbours (f = 1.2): each column of bonds along z carries the
    # load alone, so E = kn / (2R) = E_c / 2 and nu = 0 exactly at small strain; the bonds
    # are only compressed (no bond breaks in pure compression, Fr/Fcr < 0); the platens push
    # together (stress < 0) and their reactions balance.
    mat = replace(TBC, bonding_range=1.2)
    # the first 2400 of the default 8000 steps to the compressive peak (strain ~3e-3, loaded
    # slowly enough for the gauge to see the platen stress: 2000 steps of 2000 gave -0.8 %)
    cfg = CompressionConfig(material=mat, packing="cubic", width_m=40e-6)
    res = bpm.run_uniaxial(cfg, tmp_path, run_steps=2400, timeout_s=300)
    facts = json.loads((tmp_path / bpm.META).read_text())["facts"]
    assert facts["particles"] == 128 and facts["bonds"] == 4 * 4 * 7 + 2 * 4 * 3 * 8
    assert facts["mode"] == "compression" and facts["sign"] == -1.0
    assert (tmp_path / bpm.COMP_DECK).read_text().startswith("# Uniaxial compression")
    assert res["young_Pa"] == pytest.approx(TBC.young_Pa / 2, rel=0.005)
    assert abs(res["poisson"]) < 1e-3
    h = res["history"]
    assert h["stress_Pa"][-1] < -1e6 and h["strain_axial"][-1] < 0  # compressed, MPa
    assert res["peak_stress_Pa"] == pytest.approx(-h["stress_Pa"].min(), rel=1e-12)
    loaded = np.abs(h["stress_Pa"]) > 0.2 * np.abs(h["stress_Pa"]).max()
    assert np.median(np.abs(h["f_top_N"] + h["f_bot_N"])[loaded]
                     / np.abs(h["f_bot_N"][loaded])) < 0.01
    assert res["bonds_intact"] == res["bonds_initial"] and res["broken_recorded"] == 0


def test_lammps_reads_the_packing_file_yade_cut_its_specimen_from():
    # The cache key of yade_scripts.bonded_material.dense_packing, written out here: the
    # sha256 of [box, radius, spread, seed, YADE threads] (one thread, the harness's).
    cfg = CompressionConfig(material=TBC, packing_seed=1)
    key = hashlib.sha256(json.dumps([[60e-6, 60e-6, 120e-6], 5e-6, 0.3, 1, 1]).encode()
                         ).hexdigest()[:16]
    path = REPO / "results" / "packings" / f"{key}.npy"
    sph = bpm.shared_spheres(cfg)  # writes the file through YADE's code if it was missing
    assert path.is_file()
    assert np.array_equal(sph, np.load(path))
    assert 240 < len(sph) < 300  # the calibration specimen (~270 spheres)
    # read in a child process: a fresh interpreter that calls it never imports YADE itself
    # (checked apart from this test session, whose other tests may have imported YADE)
    code = ("import sys; from lammps_inputs import bpm; "
            "from yade_scripts.uniaxial_compression import CompressionConfig; "
            "from yade_scripts.params_file import load_params; "
            "n = len(bpm.shared_spheres(CompressionConfig(material=load_params('tbc').material)));"
            " print(n, 'yade' in sys.modules, 'lammps' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == [str(len(sph)), "False", "False"]


# ----------------------------------------------------------------- the quick calibration
@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The harness's quick specimens (40 um uniaxial, 60 um beam), one packing, at most
    five iterations and the bend at the final point; the YADE reference at tbc.json on the
    same packing (three YADE runs)."""
    from lammps_inputs.calibrate_bpm import calibrate, lammps_config

    root = tmp_path_factory.mktemp("lammps_cal")
    cfg = lammps_config(quick=True, seeds=(1,), max_iterations=5)
    log = root / "log.txt"
    with open(log, "w") as stream:
        s = calibrate(cfg, results_root=root / "results", reports_root=root / "reports",
                      stream=stream)
    return cfg, root, s


def _broyden_by_hand(x0, history_r, lo, hi, J0, max_step=math.log(3.0)):
    """Broyden's good update (Broyden 1965), written out: the points it visits."""
    x, J, xp, rp, pts = np.array(x0, float), np.array(J0, float), None, None, []
    for r in history_r:
        pts.append(x.copy())
        r = np.asarray(r, float)
        if xp is not None:
            dx, dr = x - xp, r - rp
            J = J + np.outer(dr - J @ dx, dx) / (dx @ dx)
        step = np.linalg.solve(J, -r)
        step *= min(1.0, max_step / np.max(np.abs(step)))
        xp, rp = x.copy(), r
        x = np.clip(x + step, lo, hi)
    return pts


def test_quick_calibration_runs_the_harness_optimiser(quick):
    from calibration.harness import bounds, to_vector
    from calibration.targets import TARGET
    from lammps_inputs.calibrate_bpm import INITIAL_JACOBIAN
    from tbcrun.config import from_mapping
    from yade_scripts.bonded_material import MaterialConfig

    cfg, root, s = quick
    hist = s["history"]
    # E, nu and T (smooth in the parameters) reach their tolerances within three iterations
    # from a start 31 %, 0.03 and 43 % off (the quick specimen, ~80 spheres, is far softer
    # and weaker than the 270-sphere one the start came from) and stay there.
    smooth = ("young_Pa", "poisson", "tensile_strength_Pa")
    first = next(i for i, h in enumerate(hist)
                 if all(abs(TARGET[k].error(h["properties"][k][0])) <= TARGET[k].tol for k in smooth))
    assert first <= 3
    assert all(abs(TARGET[k].error(h["properties"][k][0])) <= TARGET[k].tol
               for h in hist[first:] for k in smooth)
    # UCS does not converge, the stated reason: on ~80 spheres the bpm compressive peak
    # jumps by a factor of ~2 between nearby points (-28 % to +136 % measured here with E,
    # nu, T within 1.1 %), so the iteration stops at max_iterations (5) unconverged and the
    # calibrated point is the iterate nearest the targets (largest |error| / tolerance)
    ucs = [TARGET["ucs_Pa"].error(h["properties"]["ucs_Pa"][0]) for h in hist[first:]]
    assert not s["converged"] and len(hist) == 5 and max(ucs) - min(ucs) > 0.3
    def score(p):
        return max(abs(TARGET[k].error(p[k][0])) / TARGET[k].tol
                   for k in ("young_Pa", "poisson", "ucs_Pa", "tensile_strength_Pa"))
    scores = [score(h["properties"]) for h in hist]
    assert s["final_iteration"] == int(np.argmin(scores))
    # every iteration's properties are the metrics of its own LAMMPS run folders
    study = root / "results" / s["study"]
    for h in hist:
        comp_id, tens_id = h["run_ids"]
        comp = json.loads((study / comp_id / "metrics.json").read_text())
        tens = json.loads((study / tens_id / "metrics.json").read_text())
        assert h["properties"]["young_Pa"][0] == comp["young_Pa"]
        assert h["properties"]["ucs_Pa"][0] == comp["peak_stress_Pa"]
        assert h["properties"]["tensile_strength_Pa"][0] == tens["peak_stress_Pa"]
        assert (study / comp_id / bpm.COMP_DECK).is_file() and (study / tens_id / bpm.DECK).is_file()
    # the points visited are Broyden's, evaluated by hand from the recorded residuals
    lo, hi = bounds(cfg)
    pts = _broyden_by_hand(to_vector(cfg.start), [h["residual"] for h in hist[:-1]], lo, hi,
                           INITIAL_JACOBIAN)
    for p, h in zip(pts[1:], hist[1:]):
        m = from_mapping(MaterialConfig, h["material"])
        # from_vector rounds each value to 4 significant digits (|d ln| <= 5e-4) and c = sigma_t
        # (c/sigma_t) after rounding sigma_t (<= 1e-3 on ln c/sigma_t)
        assert np.allclose(to_vector(m), p, rtol=0, atol=1.1e-3)
    # the parameter file holds the final point and reads back through the strict reader
    from yade_scripts.params_file import load_params as strict

    final = strict(s["params_file"]).material
    assert final == from_mapping(MaterialConfig, hist[s["final_iteration"]]["material"])
    # a second call computes nothing (every run folder reused)
    from lammps_inputs.calibrate_bpm import calibrate

    with open(root / "log2.txt", "w") as stream:
        s2 = calibrate(cfg, results_root=root / "results", reports_root=root / "reports",
                       stream=stream)
    assert s2["evaluations_computed"] == 0 and s2["history"] == [
        {**h, "elapsed_s": h2["elapsed_s"]} for h, h2 in zip(hist, s2["history"])]


def test_side_by_side_page_shows_both_engines(quick):
    cfg, root, s = quick
    page = Path(s["report"])
    assert page == root / "reports" / "calibration-lammps-quick" / "index.html"
    text = html.unescape(page.read_text())
    assert (page.parent / "curves.png").is_file()
    # the YADE side: the harness's own quick runs at tbc.json on the same packing
    yade = {k: json.loads((Path(v[0]) / "metrics.json").read_text())
            for k, v in s["yade_runs"].items()}
    for k in ("compression", "tension", "bend"):
        assert json.loads((Path(s["yade_runs"][k][0]) / "config.json").read_text())[
            "config"]["material"] == json.loads(json.dumps(_tbc_record()))
    lam = {k: json.loads((root / "results" / s["study"] / v[0] / "metrics.json").read_text())
           for k, v in s["final_specs"].items()}
    rows = {r.split("</td>")[0]: r for r in re.findall(r"<tr><td>(.*?)</tr>", text)}
    e_row = next(r for k, r in rows.items() if k.startswith("Young"))
    assert f"{lam['compression']['young_Pa'] / 1e9:.4g} ± " in e_row
    assert f"{yade['compression']['young_Pa'] / 1e9:.4g} ± " in e_row
    t_row = next(r for k, r in rows.items() if k.startswith("Tensile"))
    assert f"{lam['tension']['peak_stress_Pa'] / 1e6:.4g} ± " in t_row
    assert f"{yade['tension']['peak_stress_Pa'] / 1e6:.4g} ± " in t_row
    k_row = next(r for k, r in rows.items() if k.startswith("Fracture"))
    assert f"{yade['bend']['toughness_Pa_sqrt_m'] / 1e6:.4g} ± " in k_row
    assert f"{lam['bend']['toughness_Pa_sqrt_m'] / 1e6:.4g} ± " in k_row
    # K of each engine is the SENB formula of its own peak load (ASTM E399, written out:
    # f(x) = 3 sqrt(x) [1.99 - x (1 - x)(2.15 - 3.93 x + 2.7 x^2)] / (2 (1 + 2x)(1 - x)^1.5))
    x = 0.5
    f = 3 * math.sqrt(x) * (1.99 - x * (1 - x) * (2.15 - 3.93 * x + 2.7 * x * x)) / (
        2 * (1 + 2 * x) * (1 - x) ** 1.5)
    S, B, W = 4 * cfg.bend_height_m, cfg.bend_thickness_m, cfg.bend_height_m
    for met in (lam["bend"], yade["bend"]):
        assert met["toughness_Pa_sqrt_m"] == pytest.approx(
            met["peak_load_N"] * S / (B * W**1.5) * f, rel=1e-9)
    # the notch and the beam: the same particles and bonds in both engines
    assert lam["bend"]["n_particles"] == yade["bend"]["n_particles"]
    assert lam["bend"]["notch_bonds_cut"] == yade["bend"]["notch_bonds_cut"]
    assert lam["bend"]["bonds_initial"] == yade["bend"]["bonds_initial"]
    # the LAMMPS and YADE specimens were cut from the same packing file
    meta = json.loads((root / "results" / s["study"] / s["final_specs"]["compression"][0]
                       / bpm.META).read_text())
    cfgc = CompressionConfig(material=TBC, width_m=40e-6, packing_seed=1)
    ref = bpm.shared_spheres(cfgc)
    assert meta["facts"]["packing_sha256"] == hashlib.sha256(
        np.ascontiguousarray(ref).tobytes()).hexdigest()
    assert meta["facts"]["particles"] == yade["compression"]["n_particles"]


def _tbc_record():
    from tbcrun.config import to_dict

    return to_dict(TBC)
