"""SPEC §6 in miniature (plane strain): a rigid wedge (rake 26.6 deg, clearance 18.4 deg,
Coulomb friction 0.2) cuts a JH-2 zirconia workpiece with heat (plastic work fraction 1.0,
friction heat).  A smoke test of the cutting pipeline with physical checks."""
import math

import numpy as np
import pytest

import sph_ext as sx
from sph_ext import materials as M


def wedge_faces(rake_deg, clearance_deg, height, width):
    a, g = math.radians(rake_deg), math.radians(clearance_deg)
    normals = [(-math.cos(a), math.sin(a)),   # rake face (chip side, tool moves along -x)
               (math.sin(g), -math.cos(g)),   # flank (clearance) face
               (0.0, 1.0), (1.0, 0.0)]        # closing faces
    return normals, [0.0, 0.0, height, width]


def test_wedge_cuts_jh2_zirconia_with_heat():
    with sx.num_threads(2):
        dx = 2.5e-6
        W, Hh = 100e-6, 40e-6
        depth, speed = 10e-6, 50.0
        sim = sx.Simulation(2, heat=True, av_alpha=1.0, av_beta=2.0, energy_tol=0.05, energy_scale_min=1e-3)
        zr = sim.add_material(M.zirconia())
        x = sx.lattice([0, 0], [W, Hh], dx)
        fixed = (x[:, 1] < 2 * dx).astype(np.int8)
        sim.add_block(x, zr, dx, fixed=fixed, T=293.15)
        tip = [W + 2 * dx, Hh - depth]  # the tool enters from the right edge
        normals, offsets = wedge_faces(26.6, 18.4, 30e-6, 30e-6)
        k = sim.add_polytope(tip, normals, offsets, velocity=[-speed, 0.0], friction=0.2, contact_distance=0.5 * dx)
        s = sim.build()
        fx, tool_work = [], 0.0
        f_prev = s.rigid_body(k).force[0]
        while s.time < 20e-6 / speed:   # 20 um of tool travel
            s.step()
            f = s.rigid_body(k).force[0]
            tool_work += 0.5 * (f + f_prev) * speed * s.dt   # power of the tool on the workpiece
            f_prev = f
            fx.append(f)
        b = s.rigid_body(k)
        en = s.energies()
        print("tool work", tool_work, "mean Fx", np.mean(fx), "force", b.force, "work", b.work, "friction heat", b.friction_heat, "Tmax", s.T.max(),
              "damage>0.5", int((s.damage > 0.5).sum()), "plastic work", en["plastic_work"], "drift", s.energy_drift)
        assert np.mean(fx) > 0                   # the workpiece resists the cut (reaction along +x)
        # tool power = work on the particles + friction dissipation (+ small penalty-spring energy)
        assert tool_work == pytest.approx(b.work + b.friction_heat, rel=0.1)
        assert b.work > 0 and b.friction_heat > 0
        assert s.T.max() > 293.15 + 1.0          # plastic and friction heat
        assert en["plastic_work"][0] > 0
        assert (s.damage > 0.5).sum() > 0
        # material ahead of the tool is pushed up into a chip above the original surface
        assert s.x[:, 1].max() > Hh + dx
        assert s.energy_drift < 0.05
        assert np.all(np.isfinite(s.x))
