"""Bonded material and virtual tests on YADE against independent references.

* a simple cubic lattice of equal touching spheres bonded to its 6 face
  neighbours (f = 1.2 < √2) loaded along a lattice axis is a set of parallel
  spring chains: E = kn/(2R) = E_c/2 (kn = E_c R in CohFrict and JCFpm), ν = 0, and every bond
  breaks at Fn = σ_t π R², so T = σ_t π R²/(2R)² = σ_t π/4;
* broken bonds counted by JCFpm (tensile + shear) equal the bonds that
  disappeared from the interaction list; the CohFrict tracker classifies a bond
  pulled apart as tensile and one sheared off as shear; a bond beyond contact is
  created at zero force;
* the SENB toughness of the bend test is the ASTM E399 formula of its peak load,
  within the plastic-ligament limit 2 T (1 − a/W)² √W f(a/W) plus the couple-stress
  share of the bond moments;
* a time step above the stable limit stops the run with a message naming it.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

pytest.importorskip("yade")

from yade_scripts.bonded_material import MaterialConfig, UnstableRun  # noqa: E402
from yade_scripts.three_point_bend import BendConfig, toughness_bound_Pa_sqrt_m  # noqa: E402
from yade_scripts.uniaxial_driver import UniaxialConfig, run_uniaxial  # noqa: E402

pytestmark = pytest.mark.yade

LATTICE = dict(bonding_range=1.2, tensile_strength_Pa=20e6, cohesion_Pa=200e6,
               young_Pa=30e9, stiffness_ratio=0.3, radius_spread=0.0)


def _lattice(mode: str, law: str):
    mat = MaterialConfig(law=law, **LATTICE)
    # compression never breaks the lattice below 1.2e-3 (no shear); tension breaks at 1.05e-3
    return mat, run_uniaxial(UniaxialConfig(material=mat, mode=mode, packing="cubic",
                                            width_m=40e-6, steps_to_peak=1500,
                                            expected_peak_strain=1.05e-3,
                                            max_strain=0.0012 if mode == "compression"
                                            else 0.003))


@pytest.mark.parametrize("law", ["cohfrict", "jcfpm"])
def test_cubic_lattice_modulus_and_poisson(law):
    mat, res = _lattice("compression", law)
    nx, ny, nz = 4, 4, 8  # face-neighbour bonds of the 4 x 4 x 8 lattice only
    bonds = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1)
    assert res["bonds_initial"] == bonds
    assert res["n_particles"] == nx * ny * nz
    assert res["young_Pa"] == pytest.approx(mat.young_Pa / 2, rel=0.01)
    assert abs(res["poisson"]) < 0.005


@pytest.mark.parametrize("law", ["cohfrict", "jcfpm"])
def test_cubic_lattice_tensile_strength(law):
    mat, res = _lattice("tension", law)
    expected = mat.tensile_strength_Pa * math.pi / 4
    assert res["peak_stress_Pa"] == pytest.approx(expected, rel=0.02)
    assert res["young_Pa"] == pytest.approx(mat.young_Pa / 2, rel=0.03)
    # the 16 columns break in one plane, in tension
    assert res["broken_shear"] == 0
    assert res["broken_tensile"] >= 16


def _pair(law: str, cohesion_Pa: float):
    """Two spheres 0.2 R apart, bonded with f = 1.2; returns (O, ids)."""
    from yade import O

    from yade_scripts.bonded_material import add_spheres, create_bonds, engines, make_material

    m = MaterialConfig(law=law, bonding_range=1.2, tensile_strength_Pa=100e6,
                       cohesion_Pa=cohesion_Pa, young_Pa=30e9, radius_spread=0.0)
    O.reset()
    mat = make_material(m)
    R = m.radius_m
    import numpy as np

    ids = add_spheres(np.array([[0, 0, 0, R], [2.2 * R, 0, 0, R]]), mat)
    O.engines = engines(m)
    info = create_bonds(m)
    for i in ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
    return O, ids, info


def test_distant_bond_is_created_at_zero_force():
    O, ids, info = _pair("cohfrict", 100e6)
    assert info["bonds"] == 1
    O.step()
    assert O.forces.f(ids[1]).norm() < 1e-12


@pytest.mark.parametrize("direction, tensile, shear", [((1, 0, 0), 1, 0), ((0, 1, 0), 0, 1)])
def test_cohfrict_bond_tracker_splits_tension_and_shear(direction, tensile, shear):
    from yade_scripts.bonded_material import bond_counts

    # shear failure needs a weak cohesion: 1 MPa against 100 MPa in tension
    O, ids, _ = _pair("cohfrict", 1e6)
    O.bodies[ids[1]].state.vel = tuple(0.05 * c for c in direction)
    for _ in range(200):
        O.run(20, True)
        bc = bond_counts()
        if bc["intact"] == 0:
            break
    assert bc == {"intact": 0, "tensile": tensile, "shear": shear}


QUICK_MAT = MaterialConfig(law="cohfrict", bonding_range=1.6, tensile_strength_Pa=30e6,
                           cohesion_Pa=170e6, young_Pa=54e9, stiffness_ratio=0.28,
                           rolling_strength=1.0)


def test_jcfpm_crack_counters_equal_lost_bonds_in_compression():
    """JCFpm's own counters against the interaction container (independent counts)."""
    mat = MaterialConfig(law="jcfpm", bonding_range=1.6, tensile_strength_Pa=30e6,
                         cohesion_Pa=90e6, young_Pa=54e9, stiffness_ratio=0.28)
    res = run_uniaxial(UniaxialConfig(material=mat, width_m=40e-6, steps_to_peak=1500))
    broken = res["broken_tensile"] + res["broken_shear"]
    assert broken > 0.05 * res["bonds_initial"]  # the specimen failed
    assert res["bonds_initial"] - res["bonds_intact"] == broken
    assert res["post_peak_reached"]


def test_bend_toughness_is_senb_of_peak_and_below_ligament_bound():
    from tbc_analysis.analytic.toughness import senb_toughness
    from yade_scripts import three_point_bend

    cfg = BendConfig(material=QUICK_MAT, height_m=60e-6, thickness_m=20e-6, steps_to_peak=3000,
                     max_deflection_ratio=0.012)
    res = three_point_bend.run(cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K = senb_toughness(res["peak_load_N"], cfg.span_m, cfg.thickness_m, cfg.height_m,
                           cfg.notch_m)
    assert res["toughness_Pa_sqrt_m"] == pytest.approx(K, rel=1e-12)
    assert res["peak_load_N"] > 0
    assert res["notch_bonds_cut"] > 0
    assert res["bonds_initial"] - res["bonds_intact"] == res["broken_tensile"] + res["broken_shear"]
    # a classical tensile ligament holds at most T B (W-a)^2/2 (here with the bond strength,
    # above the material's T); the bond moments add couple stresses of order R/(W-a), which
    # the full calibration measured at ~1.3x that limit: 1.6x is the ceiling asserted
    bound = toughness_bound_Pa_sqrt_m(QUICK_MAT.tensile_strength_Pa, cfg.height_m)
    assert 0.2 * bound < res["toughness_Pa_sqrt_m"] < 1.6 * bound


def test_ligament_bound_matches_senb_formula():
    from tbc_analysis.analytic.toughness import senb_toughness

    T, W, B = 22.3e6, 100e-6, 30e-6
    S, a = 4 * W, W / 2
    P_plastic = 2 * T * B * (W - a) ** 2 / S  # M = T B (W-a)^2/2 = P S/4
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K = senb_toughness(P_plastic, S, B, W, a)
    assert toughness_bound_Pa_sqrt_m(T, W) == pytest.approx(K, rel=1e-12)
    # the numbers quoted in the docs: K <= 1.33 T sqrt(W)
    assert toughness_bound_Pa_sqrt_m(T, W) / (T * math.sqrt(W)) == pytest.approx(1.33, abs=0.01)


def test_time_step_above_limit_is_refused():
    import numpy as np
    from yade import O

    from yade_scripts.bonded_material import check_stable, stable_time_step
    from yade_scripts.uniaxial_driver import build_uniaxial

    sc = build_uniaxial(UniaxialConfig(material=MaterialConfig(law="cohfrict", **LATTICE),
                                       packing="cubic", width_m=20e-6))
    limit = stable_time_step()
    O.dt = 3 * limit
    with pytest.raises(UnstableRun, match="above the stable limit"):
        check_stable(sc["ids"], np.zeros(3), np.ones(3), 1.0, dt_limit_s=limit)
    O.run(400, True)  # three times the limit: the lattice blows up
    with pytest.raises(UnstableRun, match="NaN|lost"):
        check_stable(sc["ids"], np.zeros(3), np.array([20e-6, 20e-6, 40e-6]), 20e-6)


def test_negative_packing_seed_refused():
    from tbcrun.config import ConfigError

    with pytest.raises(ConfigError, match="packing_seed"):
        UniaxialConfig(packing_seed=-1)


# ---------------------------------------------------------------- checkpoints of long tests
class _Interrupt(Exception):
    """Stands for a kill in the middle of a run (raised from the progress callback)."""


def _interrupted_then_resumed(run, cfg, tmp_path, share: float):
    """The whole run, a run killed at ``share`` of its records with a checkpoint at every
    record, and a run resumed from that checkpoint."""
    from yade_scripts import checkpoint

    whole = run(cfg)
    n_calls = int(share * len(whole["history"]["t_s"]))
    calls = []

    def stop(fraction, msg):
        calls.append(fraction)
        if len(calls) == n_calls:
            raise _Interrupt

    with pytest.raises(_Interrupt):
        run(cfg, progress=stop, workdir=tmp_path / "cut", checkpoint_every_s=1e-9)
    meta = checkpoint.read_meta(tmp_path / "cut" / "checkpoint")
    assert 0 < meta["iteration"] < whole["steps"]
    resumed = run(cfg, resume_from=[tmp_path / "cut"])
    assert resumed["resumed_from_step"] is not None and resumed["resumed_from_step"] > 0
    assert whole["resumed_from_step"] is None and whole["checkpoints"] == 0
    assert resumed["steps"] == whole["steps"]
    return whole, resumed


def test_interrupted_bend_resumes_from_its_checkpoint_to_round_off(tmp_path):
    """The size study's 240 um beam runs for hours: a kill loses at most one interval."""
    from yade_scripts import checkpoint, three_point_bend

    cfg = BendConfig(material=QUICK_MAT, height_m=60e-6, thickness_m=20e-6, steps_to_peak=3000,
                     max_deflection_ratio=0.012)
    whole, resumed = _interrupted_then_resumed(three_point_bend.run, cfg, tmp_path, 0.6)
    h0, h1 = whole["history"], resumed["history"]
    np.testing.assert_array_equal(h1["t_s"], h0["t_s"])
    scale = np.abs(h0["load_N"]).max()
    assert np.abs(h1["load_N"] - h0["load_N"]).max() < 1e-6 * scale
    assert np.abs(h1["deflection_m"] - h0["deflection_m"]).max() < 1e-6 * np.abs(
        h0["deflection_m"]).max()
    assert resumed["peak_load_N"] == pytest.approx(whole["peak_load_N"], rel=1e-6)
    assert abs(resumed["broken_tensile"] - whole["broken_tensile"]) <= 1
    assert abs(resumed["broken_shear"] - whole["broken_shear"]) <= 1
    # another configuration's checkpoint is refused, never resumed
    other = BendConfig(material=QUICK_MAT, height_m=60e-6, thickness_m=20e-6,
                       steps_to_peak=3100, max_deflection_ratio=0.012)
    with pytest.raises(checkpoint.CheckpointMismatch, match="refusing to resume"):
        three_point_bend.run(other, resume_from=[tmp_path / "cut"])


def test_interrupted_tension_resumes_from_its_checkpoint_to_round_off(tmp_path):
    from yade_scripts.uniaxial_tension import TensionConfig, run

    cfg = TensionConfig(material=QUICK_MAT, width_m=40e-6, steps_to_peak=1500)
    whole, resumed = _interrupted_then_resumed(run, cfg, tmp_path, 0.6)
    h0, h1 = whole["history"], resumed["history"]
    np.testing.assert_array_equal(h1["t_s"], h0["t_s"])
    scale = np.abs(h0["stress_Pa"]).max()
    assert np.abs(h1["stress_Pa"] - h0["stress_Pa"]).max() < 1e-6 * scale
    assert resumed["peak_stress_Pa"] == pytest.approx(whole["peak_stress_Pa"], rel=1e-6)
    assert resumed["young_Pa"] == pytest.approx(whole["young_Pa"], rel=1e-6)


def test_checkpoints_without_a_folder_are_refused():
    from yade_scripts import three_point_bend

    with pytest.raises(ValueError, match="need a workdir"):
        three_point_bend.run(BendConfig(material=QUICK_MAT), checkpoint_every_s=10.0)
