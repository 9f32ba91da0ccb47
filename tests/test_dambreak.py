"""Dam break (Martin & Moyce 1952, n² = 2): our SPH solver against LIGGGHTS 3.8.0's SPH on the
same set-up (sph_scenes/dambreak.py, liggghts_inputs/sph_dambreak.py), at a coarse resolution
(a/dx = 16, ~1,000 particles, T = t √(2g/a) up to 2.5; about 20 s on one core in all).

Tolerance of the code-to-code check: half a particle spacing on the front position at
T = 1, 1.5, 2, 2.5.  Both codes discretise the same equations with the same kernel, h, mass,
dynamic wall particles and time step; they differ only in the continuity form (mass vs volume),
the sound speed in the artificial viscosity (constant vs EOS) and the density corrector
(explicit Euler vs trapezoid).  Measured (a/dx = 16): ≤ 0.14 dx up to T = 2.5 (0.3–0.4 dx at
T = 3, where the splash makes the runs diverge).  A mismatch moves the difference out of the band:
measured at T = 2.5, gravity −2 % → 0.64 dx, h −4 % → 0.97 dx, no hydrostatic initial density in
LIGGGHTS → 0.99 dx, α +60 % → 1.68 dx; ``test_mismatched_viscosity_is_detected`` keeps a
doubled α as a negative control (the test can fail).
"""
import math

import numpy as np
import pytest

from sph_scenes import dambreak as D

CHECK_T = (1.0, 1.5, 2.0, 2.5)
TOL_DX = 0.5


def quick_config(**changes) -> D.DamBreakConfig:
    a = 0.05715
    t_end = 2.5 / math.sqrt(2.0 * 9.81 / a)
    return D.DamBreakConfig(**{"column_particles": 16, "t_end_s": t_end, **changes})


def front_at(result, cfg, T_points):
    H = result["history"]
    T = D.nondim_time(H["time_s"], cfg)
    assert T[-1] >= max(T_points) - 1e-9, "the run stops before the last check time"
    return np.interp(T_points, T, H["x_front_m"])


@pytest.fixture(scope="module")
def ours(tmp_path_factory):
    cfg = quick_config()
    return cfg, D.run(cfg, tmp_path_factory.mktemp("dambreak_ours"))


@pytest.fixture(scope="module")
def liggghts(tmp_path_factory):
    from liggghts_inputs import sph_dambreak as L

    cfg = quick_config()
    return cfg, L.run(cfg, tmp_path_factory.mktemp("dambreak_liggghts"))


def test_config_rejects_a_too_slow_sound_speed_and_a_thin_wall():
    from tbcrun import ConfigError

    with pytest.raises(ConfigError, match="10 sqrt"):
        D.DamBreakConfig(sound_speed_m_per_s=10.0)       # 10 √(2 g H) = 15.0 m/s for H = 0.1143 m
    with pytest.raises(ConfigError, match="kernel"):
        D.DamBreakConfig(wall_layers=2)                  # 2 dx < 2h = 2.6 dx
    with pytest.raises(ConfigError, match="whole number"):
        D.DamBreakConfig(tank_length_m=0.2)


def _check_state(x, v, rho, cfg, n0, name):
    assert len(x) == n0, f"{name}: water particles lost ({len(x)} of {n0})"
    for arr, what in ((x, "position"), (v, "velocity"), (rho, "density")):
        assert np.all(np.isfinite(arr)), f"{name}: NaN/inf {what}"
    dx = cfg.dx_m
    # no leak through the dynamic wall particles: every water centre stays inside the first wall row
    assert x[:, 0].min() > -0.5 * dx and x[:, 1].min() > -0.5 * dx, f"{name}: water leaked through a wall"
    assert x[:, 0].max() < cfg.tank_length_m + 0.5 * dx, f"{name}: water leaked through the right wall"
    # weakly compressible: density within ±5 % of ρ0 (c0 ≥ 10 v_max gives ~1 %)
    assert np.all(np.abs(rho / cfg.rho0_kg_m3 - 1.0) < 0.05), f"{name}: density {rho.min():.1f}–{rho.max():.1f}"
    # fluid volume Σ m/ρ within 1 % of the initial column area (mass is carried by fixed particle masses)
    vol = np.sum(cfg.particle_mass_kg_per_m / rho)
    assert abs(vol / (cfg.column_width_m * cfg.column_height_m) - 1.0) < 0.01, f"{name}: volume {vol:.4e} m²"


def test_ours_conserves_mass_and_stays_finite(ours):
    cfg, r = ours
    n0 = cfg.counts()[0] * cfg.counts()[1]
    _check_state(r["x_fluid"], r["v_fluid"], r["rho_fluid"], cfg, n0, "ours")
    assert np.all(r["mass_fluid"] == r["mass_fluid"][0])
    assert r["metrics"]["fluid_volume_rel_change_max"] < 0.01


def test_front_below_ritter_bound_and_moving(ours):
    cfg, r = ours
    H = r["history"]
    bound = D.ritter_front_m(H["time_s"], cfg)
    assert np.all(H["x_front_m"] <= bound + 1e-12), "front faster than the shallow-water (Ritter) front"
    # and it did collapse: Z(2.5) well beyond the column (Martin & Moyce: Z ≈ 2.99)
    z = front_at(r, cfg, [2.5])[0] / cfg.column_width_m
    assert 2.5 < z < 3.6


@pytest.mark.liggghts
def test_liggghts_reads_the_same_particles(liggghts):
    cfg, r = liggghts
    p = D.particles(cfg)
    ini = r["initial"]
    x0 = np.concatenate([p["x_fluid"], p["x_wall"]])
    rho0 = np.concatenate([p["rho_fluid"], p["rho_wall"]])
    # the data file and the dumps carry 13 significant digits
    np.testing.assert_allclose(np.c_[ini["x"], ini["y"]], x0, rtol=0, atol=1e-12 * cfg.tank_length_m)
    np.testing.assert_allclose(ini["rho"], rho0, rtol=1e-11)
    assert np.all(ini["type"][: len(p["x_fluid"])] == 1) and np.all(ini["type"][len(p["x_fluid"]):] == 2)


@pytest.mark.liggghts
def test_liggghts_conserves_mass_and_stays_below_ritter(liggghts):
    cfg, r = liggghts
    n0 = cfg.counts()[0] * cfg.counts()[1]
    _check_state(r["x_fluid"], r["v_fluid"], r["rho_fluid"], cfg, n0, "liggghts")
    H = r["history"]
    assert np.all(H["n_fluid"] == n0)
    assert np.all(H["x_front_m"] <= D.ritter_front_m(H["time_s"], cfg) + 1e-12)


@pytest.mark.liggghts
def test_front_agrees_with_liggghts(ours, liggghts):
    cfg, ro = ours
    _, rl = liggghts
    np.testing.assert_allclose(ro["history"]["time_s"], rl["history"]["time_s"], rtol=1e-9)
    zo, zl = front_at(ro, cfg, CHECK_T), front_at(rl, cfg, CHECK_T)
    diff = (zo - zl) / cfg.dx_m
    assert np.all(np.abs(diff) <= TOL_DX), (
        f"front ours - LIGGGHTS at T = {CHECK_T}: {np.round(diff, 3)} dx (tolerance {TOL_DX} dx); "
        f"Z ours {np.round(zo / cfg.column_width_m, 3)}, LIGGGHTS {np.round(zl / cfg.column_width_m, 3)}")


@pytest.mark.liggghts
def test_mismatched_viscosity_is_detected(ours, tmp_path):
    """Negative control: LIGGGHTS with twice our artificial viscosity lies outside the band by T = 2."""
    from liggghts_inputs import sph_dambreak as L

    cfg, ro = ours
    bad = quick_config(av_alpha=2.0 * cfg.av_alpha, t_end_s=2.0 / math.sqrt(2.0 * 9.81 / cfg.column_width_m))
    rl = L.run(bad, tmp_path)
    d = (front_at(ro, cfg, [2.0]) - front_at(rl, bad, [2.0]))[0] / cfg.dx_m
    assert abs(d) > TOL_DX, f"a doubled alpha moved the front by only {d:.3f} dx"
