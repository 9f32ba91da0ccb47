"""Stability guards: every failure stops the run with a StabilityError (a RuntimeError)
whose message names the cause and the remedy."""
import numpy as np
import pytest

import sph_ext as sx
from sph_ext import materials as M


pytestmark = pytest.mark.usefixtures("sph_serial")


def _block(dim=2, n=10, drift=0.0, **opts):
    dx = 1e-3
    sim = sx.Simulation(dim, **opts)
    m = sim.add_material(M.material(M.linear_eos(1000.0, 100.0), M.elastic(1e6)))
    x = sx.lattice([0.0] * dim, [n * dx] * dim, dx)
    v = np.zeros_like(x)
    v[:, 0] = 5.0 * (x[:, 0] / (n * dx) - 0.5) + drift
    sim.add_block(x, m, dx, velocity=v)
    return sim


def test_stability_error_is_runtime_error():
    assert issubclass(sx.StabilityError, RuntimeError)


def test_time_step_above_limit():
    sim = _block(dt_fixed=1e-3)
    sim.build()
    with pytest.raises(sx.StabilityError, match=r"time step too large.*CFL.*Remedy: reduce dt"):
        sim.solver.step()
    ok = _block(dt_fixed=1e-7)
    ok.build()
    ok.solver.run_steps(3)
    assert ok.solver.dt == 1e-7 and ok.solver.dt_limiter == "fixed"


def test_nan_detected_with_field_and_particle():
    sim = _block()
    s = sim.build()
    s.step()
    s.S[7, 0, 1] = np.nan
    with pytest.raises(sx.StabilityError, match=r"NaN/invalid state: .* of particle \d+ .*Remedy"):
        s.step()


def test_negative_density_detected():
    sim = _block()
    s = sim.build()
    s.rho[3] = -1.0
    with pytest.raises(sx.StabilityError, match=r"density"):
        s.step()


def test_particle_leaving_domain():
    sim = _block(dim=2, drift=5.0, domain_check=True, domain_lo=[-1e-3, -1e-3], domain_hi=[10.2e-3, 11e-3])
    s = sim.build()
    with pytest.raises(sx.StabilityError, match=r"particle left the domain: particle \d+.*Remedy: enlarge the domain"):
        s.run_until(1e-3)
    assert s.x[:, 0].max() > 10.2e-3


def test_energy_drift_bound():
    # a collision with a rigid wall has a small, resolution-dependent drift of the energy balance
    dx = 1e-3
    sim = sx.Simulation(1, energy_tol=1e-9)
    m = sim.add_material(M.material(M.linear_eos(1000.0, 800.0), M.elastic(2.7e8)))
    x = 0.5 * dx + (np.arange(20) + 0.5) * dx
    sim.add_block(x[:, None], m, dx, velocity=(-50.0,))
    sim.add_plane([0.0], [1.0], contact_distance=0.5 * dx)
    s = sim.build()
    with pytest.raises(sx.StabilityError, match=r"energy drift .* exceeds the bound 1e-09.*Remedy"):
        s.run_until(1e-4)
    # the same run with a realistic bound completes
    sim2 = sx.Simulation(1, energy_tol=1e-2)
    m = sim2.add_material(M.material(M.linear_eos(1000.0, 800.0), M.elastic(2.7e8)))
    sim2.add_block(x[:, None], m, dx, velocity=(-50.0,))
    sim2.add_plane([0.0], [1.0], contact_distance=0.5 * dx)
    s2 = sim2.build()
    s2.run_until(1e-4)
    assert 0 < s2.energy_drift < 1e-2


def test_unknown_option_rejected():
    with pytest.raises(TypeError, match="unknown solver option"):
        sx.Simulation(2, cfl_number=0.3)


def test_adaptive_dt_uses_velocity_not_sqrt():
    """dt = cfl h / (c + |v|): doubling a large bulk velocity shrinks dt accordingly."""
    dts = []
    for u in (100.0, 300.0):
        dx = 1e-3
        sim = sx.Simulation(1, cfl=0.3, av_alpha=0.0, av_beta=0.0)
        m = sim.add_material(M.material(M.linear_eos(1000.0, 100.0)))
        x = (np.arange(10) + 0.5) * dx
        sim.add_block(x[:, None], m, dx, velocity=(u,))
        s = sim.build()
        dts.append(s.stable_dt()[0])
    h = 1.3e-3
    assert dts[0] == pytest.approx(0.3 * h / (100 + 100), rel=1e-12)
    assert dts[1] == pytest.approx(0.3 * h / (100 + 300), rel=1e-12)


def test_tool_starting_inside_particles_rejected():
    dx = 1e-3
    sim = sx.Simulation(2)
    m = sim.add_material(M.material(M.linear_eos(1000.0, 100.0), M.elastic(1e6)))
    sim.add_block(sx.lattice([0, 0], [10 * dx, 10 * dx], dx), m, dx)
    sim.add_sphere([5 * dx, 5 * dx], 2 * dx, contact_distance=0.5 * dx)
    with pytest.raises(sx.StabilityError, match=r"initial overlap: particle \d+ .* inside rigid body 0.*Remedy"):
        sim.build()
