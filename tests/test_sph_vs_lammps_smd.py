"""The Taylor-bar comparison against LAMMPS MACHDYN (benchmarks/sph_vs_lammps_smd.py,
lammps_inputs/smd.py): the generated deck holds our particles, time step, end time, wall and
material; the matched viscosity coefficient gives our pair viscosity; the Wilkins-Guinan value;
LAMMPS accepts both generated decks and its log reads back what went in.  No timings."""
from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest

from lammps_inputs import smd
from lammps_inputs.smd import TaylorBarConfig

ROOT = Path(__file__).resolve().parents[1]


def _bench():
    spec = importlib.util.spec_from_file_location("sph_vs_lammps_smd", ROOT / "benchmarks" / "sph_vs_lammps_smd.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _deck_number(text: str, pattern: str) -> float:
    return float(re.search(pattern, text, re.M).group(1))


def test_wilkins_guinan_value():
    # exp(-rho v^2 / (2 Y)) = exp(-2700 * 200^2 / 6e8) = exp(-0.18)
    assert smd.wilkins_guinan_length_ratio(2700.0, 200.0, 300e6) == pytest.approx(0.8352702114112720, rel=1e-14)
    assert smd.derived(TaylorBarConfig())["wilkins_guinan_L_ratio"] == pytest.approx(math.exp(-0.18), rel=1e-14)


@pytest.mark.parametrize("style", smd.STYLES)
def test_deck_holds_our_particles_step_end_time_wall_and_material(tmp_path, style, sph_serial):
    cfg = TaylorBarConfig(particles_across=6)
    facts = smd.write_taylor_bar(cfg, tmp_path, style)
    sim = _bench().build_ours(cfg)
    s = sim.solver
    x, cols = smd.read_data_positions(tmp_path / smd.DATA)
    dx = 10e-3 / 6
    assert len(x) == s.n == facts["particles"] == 32 * 18   # 32 columns (the 6 x 6 square less its corners) x 18 layers
    np.testing.assert_allclose(x, np.asarray(s.x), rtol=0, atol=1e-15)
    np.testing.assert_allclose(cols[:, 0], dx**3, rtol=1e-14)                 # volume
    np.testing.assert_allclose(cols[:, 1], np.asarray(s.mass), rtol=1e-14)    # mass = rho0 dx^3
    np.testing.assert_allclose(cols[:, 1], 2700.0 * dx**3, rtol=1e-14)
    np.testing.assert_allclose(cols[:, 2], np.asarray(s.h), rtol=1e-14)       # radius = h: support 2h
    deck = (tmp_path / smd.DECK).read_text()
    dt = _deck_number(deck, r"^timestep (\S+)")
    steps = int(_deck_number(deck, r"^run (\d+)"))
    assert dt == pytest.approx(sim.params.dt_fixed, rel=1e-15)
    # the end time rho0 v0 L0 / Y0 (L0 = 18 dx = 30 mm) reached within one step
    t_end = 2700.0 * 200.0 * 30e-3 / 300e6
    assert t_end <= steps * dt < t_end + dt
    # wall: E = eps (r_c - r)^2, so 2 eps = k = m c_L^2 / h^2 with c_L^2 = (K + 4G/3) / rho0
    K, G = 70e9 / (3 * (1 - 0.6)), 70e9 / (2 * 1.3)
    k = 2700.0 * dx**3 * (K + 4 * G / 3) / 2700.0 / (1.3 * dx) ** 2
    wall = re.search(r"^fix wall all wall/harmonic zlo 0.0 (\S+) 1.0 (\S+)$", deck, re.M)
    assert 2 * float(wall.group(1)) == pytest.approx(k, rel=1e-13)
    assert float(wall.group(2)) == pytest.approx(0.5 * dx, rel=1e-14) == sim._rigid[0].contact_distance
    assert f"velocity all set 0 0 -200 units box" in deck
    coeff = " ".join(deck.split("&\n"))
    if style == "ulsph":   # *COMMON rho0 c0 ..., *STRENGTH_LINEAR_PLASTIC G Y0 H
        c0 = math.sqrt(K / 2700.0)
        assert _deck_number(coeff, r"\*COMMON 2700 (\S+)") == pytest.approx(c0, rel=1e-15)
        g, y, hh = map(float, re.search(r"\*STRENGTH_LINEAR_PLASTIC (\S+) (\S+) (\S+)", coeff).groups())
        assert (g, y, hh) == (pytest.approx(G, rel=1e-15), 300e6, 0.0)
    else:                  # *COMMON rho0 E nu ...; *STRENGTH_LINEAR_PLASTIC Y0 H
        assert re.search(r"\*COMMON 2700 70000000000 0.29999999999999999 ", coeff)
        assert re.search(r"\*STRENGTH_LINEAR_PLASTIC 300000000 0 ", coeff)


@pytest.mark.parametrize("style", smd.STYLES)
def test_matched_q1_gives_our_pair_viscosity_at_the_lattice_spacing(tmp_path, style):
    # an approaching pair at r = dx along x, closing at 5 m/s; both laws evaluated here by hand
    cfg = TaylorBarConfig(particles_across=12)
    smd.write_taylor_bar(cfg, tmp_path, style)
    deck = " ".join((tmp_path / smd.DECK).read_text().split("&\n"))
    q1 = float(re.search(r"\*COMMON (\S+) (\S+) (\S+) (\S+)", deck).group(4 if style == "tlsph" else 3))
    dx = 10e-3 / 12
    h, H, rho = 1.3 * dx, 2.6 * dx, 2700.0
    K, G = 70e9 / 1.2, 70e9 / 2.6
    cL, c0 = math.sqrt((K + 4 * G / 3) / rho), math.sqrt(K / rho)
    r, vx = dx, -5.0 * dx                      # v_ij . x_ij < 0
    ours = 1.0 * cL * (h * vx / (r**2 + 0.01 * h**2)) / rho               # alpha c mu / rho (beta 0)
    mu_lmp = H * (vx / (r + 0.1 * H)) / (r + 0.1 * H)
    lmp = q1 * (c0 if style == "ulsph" else cL) * mu_lmp / rho
    assert lmp == pytest.approx(ours, rel=1e-12)
    assert 0.5 < q1 < 1.5


def test_lammps_runs_both_generated_decks_and_reads_back(tmp_path):
    from lammps_inputs.runner import LammpsError, find_install, run_deck

    try:
        find_install()
    except LammpsError as exc:
        pytest.skip(str(exc))
    cfg = TaylorBarConfig(particles_across=4)        # 12 columns x 12 layers
    d = smd.derived(cfg)
    for style in smd.STYLES:
        smd.write_taylor_bar(cfg, tmp_path / style, style, steps=5)
        run = run_deck(tmp_path / style / smd.DECK, timeout_s=120)
        out = smd.read_taylor_bar(run.log_text(), cfg)
        assert out["particles"] == len(smd.bar_particles(cfg)) == 144
        assert out["steps"] == 5 and out["ranks"] == 1
        assert out["time_s"] == pytest.approx(5 * d["dt_s"], rel=1e-6)
        # first contact needs (dx/2) / v0 = 6 us >> 5 steps: the bar has only translated
        # (the thermo columns carry 8 significant digits)
        assert out["L_ratio"] == pytest.approx(1.0, abs=1e-7)
        assert out["foot_radius_ratio"] == pytest.approx(1.0, abs=1e-7)
        assert out["vz_final_m_per_s"] == pytest.approx(-200.0, rel=1e-9)
