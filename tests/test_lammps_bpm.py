"""The bonded material on LAMMPS bpm/rotational (issue #26, item 2; two ranks, item 6).

Each test runs a small deck (at most a few hundred spheres, seconds) through the runner and
checks it against a reference computed here independently: the bond law of the LAMMPS
documentation evaluated by hand for a bonded pair, the exact modulus and strength of a simple
cubic lattice, the affine (Voigt) stiffness of the random packing's bond network, force
balance of the two platens and the bond count, and a one-rank run for the two-rank run."""
from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

from lammps_inputs import bpm
from lammps_inputs.runner import run_deck
from tbcrun.config import replace
from yade_scripts.params_file import load_params
from yade_scripts.uniaxial_tension import TensionConfig

TBC = load_params("tbc").material


def test_module_imports_neither_yade_nor_lammps():
    # bpm and calibrate_bpm with the project's modules they import pull neither YADE nor
    # lammps in: checked in a fresh interpreter (in a whole test session another test file
    # may already have imported YADE into this one)
    import subprocess
    from pathlib import Path

    code = ("import sys; import lammps_inputs.bpm, lammps_inputs.calibrate_bpm, lammps_inputs.bpm_cutting; "
            "print('yade' in sys.modules, 'lammps' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).resolve().parents[1],
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_cohfrict_mapping_against_hand_values():
    # R1 = 4 um, R2 = 6 um: kn = 2 E R1 R2/(R1+R2) = 2 E 24e-12/10e-6 = E 4.8e-6 N/m
    c = bpm.bond_coefficients(TBC, [4e-6], [6e-6])
    kn = TBC.young_Pa * 4.8e-6
    ks = 0.2639 * kn
    assert c.Kr[0] == pytest.approx(kn, rel=1e-12)
    assert c.Ks[0] == pytest.approx(ks, rel=1e-12)
    assert c.Kb[0] == c.Kt[0] == pytest.approx(2.0 * ks * 24e-12, rel=1e-12)
    assert c.Fcr[0] == pytest.approx(35.91e6 * math.pi * 16e-12, rel=1e-12)
    assert c.Fcs[0] == pytest.approx(225e6 * math.pi * 16e-12, rel=1e-12)
    assert c.Tcb[0] >= 1e29 and c.Tct[0] >= 1e29  # moments never break a CohFrict bond
    # SPEC §1 parallel bond, equal radii 5 um, lambda 1: A = pi 25e-12, I = pi 625e-24/4
    p = bpm.parallel_bond_coefficients(20e9, 3.0, 150e6, 75e6, [5e-6], [5e-6])
    A, I = math.pi * 25e-12, math.pi * 625e-24 / 4
    assert p.Kr[0] == pytest.approx(20e9 * A / 10e-6, rel=1e-12)
    assert p.Ks[0] == pytest.approx(20e9 * A / 10e-6 / 3.0, rel=1e-12)
    assert p.Kb[0] == pytest.approx(20e9 * I / 10e-6, rel=1e-12)
    assert p.Tcb[0] == pytest.approx(150e6 * I / 5e-6, rel=1e-12)
    assert p.Tct[0] == pytest.approx(75e6 * 2 * I / 5e-6, rel=1e-12)


# ----------------------------------------------------------------- a bonded pair, by hand
PAIR_DECK = """units si
atom_style bpm/sphere
boundary f f f
newton on off
comm_modify vel yes
region box block -3e-5 3e-5 -3e-5 3e-5 -3e-5 3e-5
create_box 1 box bond/types 1 extra/bond/per/atom 1 extra/special/per/atom 1
create_atoms 1 single 0 0 0
create_atoms 1 single {r0} 0 0
set type 1 diameter {d}
set type 1 density {rho}
pair_style zero {cut}
pair_coeff * *
special_bonds lj 0 1 1 coul 0 1 1
create_bonds single/bond 1 1 2
special_bonds lj 0 1 1 coul 1 1 1
bond_style bpm/rotational smooth no store/local brk 1 id1 id2 time
bond_coeff 1 {coeffs} 0 0 0 0
group moved id 2
timestep 1e-9
fix drive moved move linear {vx} {vy} 0
variable f1x equal fx[1]
variable f1y equal fy[1]
thermo_style custom step v_f1x v_f1y
thermo_modify norm no format float %.15g
thermo 1
{records}
run {steps}
"""


def _pair_run(tmp_path, direction: str, steps: int = 400):
    """Two bonded spheres (R 5 um, touching) of the calibrated material; sphere 2 moves at a
    constant speed, without rotating, along the bond (tension) or across it (shear), so that
    the bond reaches its limit after about half the steps."""
    R = 5e-6
    c = bpm.bond_coefficients(TBC, [R], [R])
    r0 = 2 * R
    dt = 1e-9
    if direction == "tension":
        delta = c.Fcr[0] / c.Kr[0]
        vx, vy = 2 * delta / (steps * dt), 0.0
    else:
        delta = c.Fcs[0] / c.Ks[0]
        vx, vy = 0.0, 2 * delta / (steps * dt)
    coeffs = " ".join(f"{v:.17g}" for v in c.table()[0])
    deck = PAIR_DECK.format(r0=r0, d=2 * R, rho=TBC.density_kg_m3, cut=3 * R, coeffs=coeffs,
                            vx=vx, vy=vy, records=bpm.record_commands(1), steps=steps)
    (tmp_path / "pair.in").write_text(deck)
    (tmp_path / bpm.META).write_text(json.dumps({"type_Kr_Fcr_Fcs": [[c.Kr[0], c.Fcr[0], c.Fcs[0]]]}))
    th = run_deck(tmp_path / "pair.in").thermo()[0]
    return c, r0, dt, vx, vy, th, bpm.broken_bonds(tmp_path)


def test_pair_in_shear_follows_the_documented_law_and_breaks_in_shear(tmp_path):
    c, r0, dt, _, vy, th, br = _pair_run(tmp_path, "shear")
    # LAMMPS doc/source: Fs = Ks r gamma, gamma the bond's rotation (no particle rotation here),
    # Fr = Kr (r - r0), B = Fr/Fcr + |Fs|/Fcs; evaluated here by hand at each step
    steps = np.asarray(th["Step"])
    delta = vy * dt * steps
    r = np.hypot(r0, delta)
    gamma = np.arctan2(delta, r0)
    fs, fr = c.Ks[0] * r * gamma, c.Kr[0] * (r - r0)
    B = fr / c.Fcr[0] + fs / c.Fcs[0]
    intact = B < 1.0
    # the force on sphere 1: shear perpendicular to the current bond, normal along it
    fy_hand = fs * np.cos(gamma) + fr * np.sin(gamma)
    sel = intact & (steps > 10)
    assert np.asarray(th["v_f1y"])[sel] == pytest.approx(fy_hand[sel], rel=1e-6)
    # it breaks on the first step with B >= 1, and LAMMPS stops the force there
    first = int(steps[~intact][0])
    assert br["step"].tolist() == [first]
    assert np.all(np.asarray(th["v_f1y"])[steps >= first] == 0.0)
    # the rule: at the last record (the step before) the shear term |Fs|/Fcs (0.81) is above
    # the normal term Fr/Fcr (0.19: the bond lengthens as it turns); both as by hand
    assert (br["tensile"], br["shear"], br["unrecorded"]) == (0, 1, 0)
    last = steps == first - 1
    assert br["shear_term"][0] == pytest.approx(fs[last][0] / c.Fcs[0], rel=1e-6)
    assert br["normal_term"][0] == pytest.approx(fr[last][0] / c.Fcr[0], rel=1e-4)
    assert br["shear_term"][0] > br["normal_term"][0] > 0.1


def test_pair_in_tension_breaks_at_fcr_and_counts_as_tensile(tmp_path):
    c, r0, dt, vx, _, th, br = _pair_run(tmp_path, "tension")
    steps = np.asarray(th["Step"])
    fr_hand = c.Kr[0] * vx * dt * steps
    f1x = np.asarray(th["v_f1x"])
    sel = (fr_hand < c.Fcr[0]) & (steps > 10)
    assert f1x[sel] == pytest.approx(fr_hand[sel], rel=1e-6)   # normal stiffness Kr = kn
    first = int(steps[fr_hand >= c.Fcr[0]][0])                   # Fcr = sigma_t pi R^2
    assert br["step"].tolist() == [first]
    assert (br["tensile"], br["shear"], br["unrecorded"]) == (1, 0, 0)
    assert br["normal_term"][0] == pytest.approx(fr_hand[steps == first - 1][0] / c.Fcr[0],
                                                 rel=1e-6)


# ----------------------------------------------------------------- uniaxial tension
def _tension(folder, cfg):
    res = bpm.run_tension(cfg, folder, timeout_s=300)
    return json.loads((folder / bpm.META).read_text())["facts"], res


def test_cubic_lattice_tension_gives_the_lattice_modulus_and_strength(tmp_path):
    # Simple cubic lattice of touching equal spheres (R 5 um, 6 x 6 x 12 in 60 x 60 x 120 um)
    # bonded to its 6 nearest neighbours only (f = 1.2 < sqrt 2): every column of bonds
    # along z carries the load alone, so the exact small-strain answers are
    # E = kn / (2R) = E_c / 2, nu = 0, and the peak stress T = Fcr / (2R)^2 = pi sigma_t / 4
    # (all axial bonds reach Fcr together); every broken bond is tensile.
    mat = replace(TBC, bonding_range=1.2)
    cfg = TensionConfig(material=mat, packing="cubic")
    facts, res = _tension(tmp_path, cfg)
    assert facts["particles"] == 432 and facts["bonds"] == 6 * 6 * 11 + 2 * 6 * 5 * 12
    assert facts["bond_types"] == 1
    assert res["young_Pa"] == pytest.approx(TBC.young_Pa / 2, rel=0.005)
    assert abs(res["poisson"]) < 1e-3
    assert res["peak_stress_Pa"] == pytest.approx(math.pi * TBC.tensile_strength_Pa / 4, rel=0.01)
    # a whole cross-section (36 bonds) at least broke, all of them in tension, and the
    # broken-bond records account for every bond LAMMPS lost
    broken = res["bonds_initial"] - res["bonds_intact"]
    assert broken >= 36
    assert res["broken_recorded"] == broken
    assert (res["broken_tensile"], res["broken_shear"], res["broken_unrecorded"]) == (broken, 0, 0)
    assert (tmp_path / bpm.DECK).read_text().startswith("# Uniaxial tension")


def _affine_modulus(sph, pairs, coeffs, cfg, zc):
    """Young's modulus and Poisson's ratio of the affine (Voigt) estimate of the bond network
    in the middle half of the specimen (where the gauge is): every bond of length L and
    direction n stretched by the mean strain, C = (1/V) sum L^2 [(kn - ks) nnnn + ks d n n]."""
    d = sph[pairs[:, 1], :3] - sph[pairs[:, 0], :3]
    L = np.linalg.norm(d, axis=1)
    n = d / L[:, None]
    mid = 0.5 * (sph[pairs[:, 0], 2] + sph[pairs[:, 1], 2])
    w = (np.abs(mid - zc) < cfg.height_m / 4).astype(float)
    I = np.eye(3)
    C = (np.einsum("b,bi,bj,bk,bl->ijkl", w * L**2 * (coeffs.Kr - coeffs.Ks), n, n, n, n)
         + np.einsum("b,ik,bj,bl->ijkl", w * L**2 * coeffs.Ks, I, n, n))
    C = 0.5 * (C + C.transpose(0, 1, 3, 2))
    C = 0.5 * (C + C.transpose(1, 0, 2, 3)) / (cfg.width_m**2 * cfg.height_m / 2)
    voigt = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    M = np.array([[C[a][b] * (1 if k < 3 else 2) for k, b in enumerate(voigt)] for a in voigt])
    S = np.linalg.inv(M)
    return 1.0 / S[2, 2], -0.5 * (S[0, 2] + S[1, 2]) / S[2, 2]


@pytest.fixture(scope="module")
def random_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bpm_random")
    cfg = TensionConfig(material=TBC, packing="random", packing_seed=1)
    return (cfg, folder) + _tension(folder, cfg)


def test_random_packing_tension_against_affine_network_and_force_balance(random_run):
    # The calibrated material (tbc.json) on one 60 x 60 x 120 um column of the geometry/
    # packer (seed 1). Independent references: the affine (Voigt) stiffness of the same bond
    # network, an upper estimate that a dense bonded network (13 bonds per particle) comes
    # close to; the two platen reactions, equal and opposite while the loading is slow; the
    # broken-bond records against the bonds LAMMPS lost.
    cfg, folder, facts, res = random_run
    sph = bpm.specimen_spheres(cfg)
    pairs = bpm.bonded_pairs(sph, TBC.bonding_range)
    co = bpm.bond_coefficients(TBC, sph[pairs[:, 0], 3], sph[pairs[:, 1], 3])
    z, r = sph[:, 2], sph[:, 3]
    E_aff, nu_aff = _affine_modulus(sph, pairs, co, cfg, 0.5 * ((z - r).min() + (z + r).max()))
    assert facts["bonds"] == len(pairs) and 12 < facts["bonds_per_particle"] < 14
    assert 0.85 * E_aff < res["young_Pa"] <= 1.0 * E_aff
    assert res["poisson"] == pytest.approx(nu_aff, abs=0.03)
    h = res["history"]
    ipk = int(np.argmax(h["stress_Pa"]))
    load = (h["stress_Pa"] > 0.2 * h["stress_Pa"][ipk]) & (np.arange(len(h["stress_Pa"])) < ipk)
    imbalance = np.abs(h["f_top_N"] + h["f_bot_N"])[load] / h["f_bot_N"][load]
    assert np.median(imbalance) < 0.01
    broken = res["bonds_initial"] - res["bonds_intact"]
    assert broken > 0 and res["broken_recorded"] == broken
    assert res["broken_tensile"] + res["broken_shear"] + res["broken_unrecorded"] == broken
    # the run went past its peak and stopped on the stress drop
    assert h["stress_Pa"][-1] < facts["stop_drop"] * res["peak_stress_Pa"]


def test_two_ranks_agree_with_one_rank_at_small_strain(random_run, tmp_path):
    # The same deck (random packing, the first 1520 steps, about a fifth of the way to the
    # peak, all bonds intact) on 1 and 2 MPI ranks. The bond set is the same; the stress
    # differs by round-off only: each rank sums the forces of a particle in another order
    # (ghost particles, a bond that straddles the ranks computed on both with newton bond
    # off, the platen sums reduced across ranks) and floating-point addition is not
    # associative. bpm/rotational then magnifies those 1e-16 differences: it takes the shear
    # angle of a bond as acos(r0.r / (|r0| |r|)), which near 1 resolves angles of only
    # sqrt(2e-16) ~ 1.5e-8 rad, i.e. a force noise of Ks r 1.5e-8 ~ 1e-8 N per bond against
    # ~1e-3 N at the peak. Measured here: 2.5e-6 of the largest stress (3.3e-6 with no
    # damping at all, so it is not the sign switch of the Cundall damping). Tolerance 2e-5.
    cfg, *_ = random_run
    out = {}
    for ranks in (1, 2):
        folder = tmp_path / f"ranks{ranks}"
        facts = bpm.write_tension(cfg, folder, run_steps=1520)
        run = run_deck(folder / bpm.DECK, ranks=ranks, log=folder / bpm.LOG, timeout_s=300)
        th = bpm.read_thermo(folder / bpm.LOG)
        grid = [ln for ln in run.log_text().splitlines() if "MPI processor grid" in ln]
        out[ranks] = (facts, th, grid)
    (f1, t1, g1), (f2, t2, g2) = out[1], out[2]
    assert "1 by 1 by 1" in g1[0] and "1 by 1 by 2" in g2[0]
    assert f1["bonds"] == f2["bonds"]
    assert t1["v_intact"].tolist() == t2["v_intact"].tolist() == [f1["bonds"]] * len(t1["Step"])
    assert t1["Step"].tolist() == t2["Step"].tolist() and t1["Step"][-1] == 1520
    s1, s2 = t1["v_sig"], t2["v_sig"]
    assert s1[-1] > 1e6  # loaded: several MPa at the end
    assert np.max(np.abs(s2 - s1)) < 2e-5 * np.max(np.abs(s1))
