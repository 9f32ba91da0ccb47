"""Thin Python front of the compiled solver: build a scene from particle blocks, run it,
write VTU time series and CSV energy/force tables, show progress.

    sim = Simulation(dim=2, kernel="wendland", cfl=0.3)
    steel = sim.add_material(materials.material(materials.linear_eos(7800, 5000), materials.elastic(80e9)))
    sim.add_block(lattice(...), material=steel, dx=1e-3, velocity=(0, -10))
    sim.add_plane(point=(0, 0), normal=(0, 1), contact_distance=0.5e-3)
    sim.build()
    sim.run(t_end=1e-4, csv="out/energies.csv", vtu_dir="out/vtu", output_every=100)

The numerical state lives in C++ arrays; ``sim.solver.x`` etc. are zero-copy NumPy views.
A run stops with :class:`StabilityError` (a ``RuntimeError``) whose message names the cause and
the remedy (time step above its limit, NaN, particle outside the domain, energy drift).
"""
from __future__ import annotations

import csv as _csv
import os
import sys
import time as _time
from dataclasses import dataclass, field

import numpy as np

from . import _core

StabilityError = _core.StabilityError

_SOLVERS = {1: _core.Solver1D, 2: _core.Solver2D, 3: _core.Solver3D}
_RIGID = {1: _core.RigidBody1D, 2: _core.RigidBody2D, 3: _core.RigidBody3D}
AV_SWITCHES = ("none", "balsara")   # SolverParams.av_switch: plain Monaghan AV, Balsara (1995) switch


def lattice(lo, hi, dx: float) -> np.ndarray:
    """Cell-centred square/cubic lattice filling the box [lo, hi] with spacing dx."""
    lo = np.atleast_1d(np.asarray(lo, float))
    hi = np.atleast_1d(np.asarray(hi, float))
    axes = [np.arange(l + 0.5 * dx, h - 0.25 * dx, dx) for l, h in zip(lo, hi)]
    g = np.meshgrid(*axes, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


@dataclass
class _Block:
    x: np.ndarray
    material: int
    rho: float
    volume: float
    h: float
    v: np.ndarray
    body: int
    fixed: np.ndarray
    T: float
    e: float
    damping: np.ndarray


class Simulation:
    """Scene builder and runner around ``_core.Solver{1,2,3}D``.

    Keyword options are the fields of :class:`_core.SolverParams` (``cfl``, ``av_alpha``,
    ``xsph_eps``, ``art_stress_eps``, ``kernel_correction``, ``heat``, ``dt_fixed`` ...);
    unknown options are rejected.

    ``cluster_pass`` (the AVX2 cluster-pair pass, on by default where it applies) takes its default
    from the environment variable ``SPH_CLUSTER_PASS`` (``0`` = the scalar pass everywhere), so
    that a whole study can be run both ways for comparison; an explicit option wins, and the value
    used is recorded with the rest of the parameters (``describe()``).

    ``av_switch``: ``"none"`` (default: the plain Monaghan AV) or ``"balsara"`` (Balsara 1995: the
    pair's Pi_ij times (f_i + f_j)/2, f = |div v| / (|div v| + |curl v| + av_switch_eps c/h),
    av_switch_eps 1e-4; ~1 in compression, ~0 in shear and rotation; ``solver.av_factor`` reads f
    back). Any other value is rejected with a ValueError.

    Bodies (``add_block(body=...)``) meet by compressive pressure and AV at the kernel's reach by
    default; ``interbody_coupling=True`` glues them; ``interbody_contact=True`` makes them touch: a
    frictionless penalty where the particles' surfaces overlap, with the materials' own stiffness
    times ``contact_stiffness`` (see ``sph_ext/README.md``). The two exclude each other.
    """

    def __init__(self, dim: int, kernel: str = "wendland", **options):
        if dim not in _SOLVERS:
            raise ValueError("dim must be 1, 2 or 3")
        self.dim = dim
        self.params = _core.SolverParams()
        self.params.kernel = {"cubic": _core.KernelKind.cubic, "wendland": _core.KernelKind.wendland}[kernel]
        env = os.environ.get("SPH_CLUSTER_PASS")
        if env is not None:
            if env not in ("0", "1"):
                raise ValueError(f"SPH_CLUSTER_PASS must be 0 or 1, not {env!r}")
            self.params.cluster_pass = env == "1"
        known = {k for k in dir(self.params) if not k.startswith("_")}
        for k, v in options.items():
            if k not in known:
                raise TypeError(f"unknown solver option {k!r}; known: {sorted(known)}")
            if k == "av_switch" and v not in AV_SWITCHES:
                raise ValueError(f"unknown av_switch {v!r}; use one of {AV_SWITCHES}")
            setattr(self.params, k, v)
        self._materials: list[_core.Material] = []
        self._blocks: list[_Block] = []
        self._rigid: list = []
        self.solver = None
        self.history: list[dict] = []

    # ------------------------------------------------------------------ scene
    def add_material(self, material: _core.Material) -> int:
        self._materials.append(material)
        return len(self._materials) - 1

    def add_block(self, x, material: int, dx: float, rho: float | None = None, velocity=None, h_over_dx: float = 1.3,
                  body: int = 0, fixed=None, T: float = 293.15, e: float = 0.0, volume: float | None = None,
                  damping=None) -> slice:
        """Add particles at positions x (n, dim) with spacing dx; mass = rho dx^dim (or rho volume).

        ``damping``: absorbing-layer rate zeta [1/s] per particle (scalar or (n,)), the force
        -m zeta v on free particles, its work booked as ``damping_work`` (see
        ``sph_ext.absorbing``); 0 everywhere by default."""
        x = np.asarray(x, float).reshape(-1, self.dim)
        n = len(x)
        mat = self._materials[material]
        rho = mat.eos.rho0 if rho is None else float(rho)
        v = np.zeros((n, self.dim)) if velocity is None else np.broadcast_to(np.asarray(velocity, float), (n, self.dim)).copy()
        fx = np.zeros(n, np.int8) if fixed is None else np.broadcast_to(np.asarray(fixed, np.int8), (n,)).copy()
        zeta = np.zeros(n) if damping is None else np.broadcast_to(np.asarray(damping, float), (n,)).copy()
        if not np.all(np.isfinite(zeta)) or np.any(zeta < 0):
            raise ValueError("add_block: damping rates must be finite and >= 0 [1/s]")
        vol = dx**self.dim if volume is None else volume
        start = sum(len(b.x) for b in self._blocks)
        self._blocks.append(_Block(x, material, rho, vol, h_over_dx * dx, v, body, fx, T, e, zeta))
        return slice(start, start + n)

    def set_rotation(self, k: int, omega) -> None:
        """Prescribe the angular velocity [rad/s] of rigid body k about its centre
        (2D: a scalar about z; 3D: a vector)."""
        w = np.atleast_1d(np.asarray(omega, float))
        self._rigid[k].omega = [0.0, 0.0, float(w[0])] if self.dim == 2 else list(w)

    def _rigid_body(self, kind, velocity, stiffness, damping, friction, contact_distance, heat_fraction):
        b = _RIGID[self.dim]()
        b.kind = kind
        b.velocity = list(np.zeros(self.dim) if velocity is None else np.asarray(velocity, float))
        b.stiffness, b.damping, b.friction = stiffness, damping, friction
        b.contact_distance, b.heat_fraction = contact_distance, heat_fraction
        return b

    def _add_rigid(self, b) -> int:
        """Register a rigid body; returns its index (reaction forces, ``set_rigid_*``)."""
        self._rigid.append(b)
        return len(self._rigid) - 1

    def add_plane(self, point, normal, velocity=None, stiffness=1.0, damping=0.0, friction=0.0,
                  contact_distance=0.0, heat_fraction=1.0) -> int:
        """Rigid half-space; the solid lies on the side opposite to ``normal``."""
        b = self._rigid_body(_core.ShapeKind.plane, velocity, stiffness, damping, friction, contact_distance, heat_fraction)
        b.center, b.normal = list(map(float, point)), list(map(float, normal))
        return self._add_rigid(b)

    def add_sphere(self, center, radius, velocity=None, stiffness=1.0, damping=0.0, friction=0.0,
                   contact_distance=0.0, heat_fraction=1.0) -> int:
        b = self._rigid_body(_core.ShapeKind.sphere, velocity, stiffness, damping, friction, contact_distance, heat_fraction)
        b.center, b.radius = list(map(float, center)), float(radius)
        return self._add_rigid(b)

    def add_box(self, center, half, velocity=None, stiffness=1.0, damping=0.0, friction=0.0,
                contact_distance=0.0, heat_fraction=1.0) -> int:
        b = self._rigid_body(_core.ShapeKind.box, velocity, stiffness, damping, friction, contact_distance, heat_fraction)
        b.center, b.half = list(map(float, center)), list(map(float, half))
        return self._add_rigid(b)

    def add_polytope(self, center, normals, offsets, velocity=None, stiffness=1.0, damping=0.0, friction=0.0,
                     contact_distance=0.0, heat_fraction=1.0) -> int:
        """Convex rigid tool (e.g. a wedge with rake and clearance faces): inside where
        n_k . (x - center) <= d_k for every face k."""
        b = self._rigid_body(_core.ShapeKind.polytope, velocity, stiffness, damping, friction, contact_distance, heat_fraction)
        b.center = list(map(float, center))
        b.set_faces([list(map(float, n)) for n in normals], [float(d) for d in offsets])
        return self._add_rigid(b)

    def add_mesh(self, vertices, faces, center=None, velocity=None, stiffness=1.0, damping=0.0, friction=0.0,
                 contact_distance=0.0, heat_fraction=1.0) -> int:
        """Rigid tool from a closed triangle mesh (3D, outward normals) or a closed counter-clockwise
        polyline (2D, faces = segments); vertices are absolute, ``center`` is the torque reference."""
        v = np.asarray(vertices, float).reshape(-1, self.dim)
        c = v.mean(axis=0) if center is None else np.asarray(center, float)
        b = self._rigid_body(_core.ShapeKind.mesh, velocity, stiffness, damping, friction, contact_distance, heat_fraction)
        b.center = list(map(float, c))
        b.set_mesh(np.ascontiguousarray(v - c), np.ascontiguousarray(np.asarray(faces, np.int32).reshape(-1, self.dim)))
        return self._add_rigid(b)

    def build(self):
        """Create the compiled solver, copy the blocks into its arrays and evaluate the first rates."""
        n = sum(len(b.x) for b in self._blocks)
        if n == 0:
            raise ValueError("no particles")
        s = _SOLVERS[self.dim](n)
        s.params = self.params
        for m in self._materials:
            s.add_material(m)
        for b in self._rigid:
            s.add_rigid_body(b)
        i = 0
        for b in self._blocks:
            k = slice(i, i + len(b.x))
            s.x[k] = b.x
            s.v[k] = b.v
            s.rho[k] = b.rho
            s.mass[k] = b.rho * b.volume
            s.h[k] = b.h
            s.mat[k] = b.material
            s.body[k] = b.body
            s.fixed[k] = b.fixed
            s.T[k] = b.T
            s.e[k] = b.e
            s.damp[k] = b.damping
            i += len(b.x)
        s.initialize()
        self.solver = s
        return s

    # ------------------------------------------------------------------ config echo
    @staticmethod
    def _fields(obj) -> dict:
        out = {}
        for k in dir(obj):
            if k.startswith("_"):
                continue
            v = getattr(obj, k)
            if callable(v):
                continue
            if hasattr(v, "name") and hasattr(v, "value"):   # pybind11 enums
                v = v.name
            elif isinstance(v, (list, tuple)):
                v = [float(x) if isinstance(x, (int, float)) else x for x in v]
            elif not isinstance(v, (int, float, str, bool)):
                try:
                    v = Simulation._fields(v)
                except Exception:  # pragma: no cover
                    v = repr(v)
            out[k] = v
        return out

    def describe(self) -> dict:
        """The resolved configuration (solver options, materials, rigid bodies, blocks) as a
        JSON-able dict; ``run`` writes it next to its CSV/VTU output as ``sph_config.json``."""
        mats = [{"eos": self._fields(m.eos), "strength": self._fields(m.strength),
                 "thermal": self._fields(m.thermal), "p_min": m.p_min} for m in self._materials]
        rig = []
        for b in self._rigid:
            d = {k: getattr(b, k) for k in ("center", "velocity", "omega", "radius", "stiffness", "damping",
                                            "friction", "contact_distance", "heat_fraction")}
            d["kind"] = b.kind.name
            rig.append(d)
        blocks = [{"n": len(b.x), "material": b.material, "rho": b.rho, "h": b.h, "body": b.body,
                   "fixed": int(np.count_nonzero(b.fixed)), "damped": int(np.count_nonzero(b.damping)),
                   "damping_max_per_s": float(b.damping.max(initial=0.0))} for b in self._blocks]
        return {"dim": self.dim, "params": self._fields(self.params), "materials": mats, "rigid_bodies": rig,
                "blocks": blocks}

    # ------------------------------------------------------------------ run
    def rigid(self, k: int):
        return self.solver.rigid_body(k)

    def record(self) -> dict:
        """One row of the energy/force history (per body and per rigid body)."""
        s = self.solver
        row = {"step": s.steps, "time_s": s.time, "dt_s": s.dt}
        en = s.energies()
        for name, arr in en.items():
            for b, val in enumerate(arr):
                row[f"{name}_J_body{b}"] = float(val)
        for k in range(s.n_rigid):
            rb = s.rigid_body(k)
            for d, f in enumerate(rb.force):
                row[f"force_{'xyz'[d]}_N_rigid{k}"] = f
            row[f"torque_z_Nm_rigid{k}"] = rb.torque[2]
            row[f"work_J_rigid{k}"] = rb.work
            row[f"friction_heat_J_rigid{k}"] = rb.friction_heat
        self.history.append(row)
        return row

    def run(self, t_end: float, record_every: int = 10, output_every: int | None = None, vtu_dir: str | None = None,
            csv: str | None = None, progress: bool = False, max_steps: int = 10**9, chunk: int | None = None):
        """Advance to ``t_end`` [s]. Every ``record_every`` steps append an energy/force row;
        every ``output_every`` steps write a VTU frame (needs ``vtu_dir``)."""
        s = self.solver if self.solver is not None else self.build()
        chunk = chunk or record_every
        t0 = _time.perf_counter()
        n0 = s.steps
        frames = []
        if vtu_dir:
            from . import io as _io
            os.makedirs(vtu_dir, exist_ok=True)
            frames.append((s.time, _io.write_vtu(self, os.path.join(vtu_dir, f"frame_{s.steps:08d}.vtu"))))
        self.record()
        last_print = t0
        while s.time < t_end and s.steps - n0 < max_steps:
            s.run_until(t_end, chunk)
            if (s.steps - n0) % record_every == 0 or s.time >= t_end:
                self.record()
            if vtu_dir and output_every and ((s.steps - n0) % output_every == 0 or s.time >= t_end):
                from . import io as _io
                frames.append((s.time, _io.write_vtu(self, os.path.join(vtu_dir, f"frame_{s.steps:08d}.vtu"))))
            now = _time.perf_counter()
            if progress and (now - last_print > 2.0 or s.time >= t_end):
                rate = s.n * (s.steps - n0) / max(now - t0, 1e-9)
                sys.stderr.write(f"\r[sph] t = {s.time:.4e} s / {t_end:.4e} s  ({100 * s.time / t_end:5.1f} %)  "
                                 f"step {s.steps}  dt = {s.dt:.3e} s ({s.dt_limiter})  {rate:.3e} particle-steps/s")
                sys.stderr.flush()
                last_print = now
        if progress:
            sys.stderr.write("\n")
        if vtu_dir:
            from . import io as _io
            _io.write_pvd(os.path.join(vtu_dir, "series.pvd"), frames)
        if csv:
            from . import io as _io
            _io.write_csv(csv, self.history)
        for target in (csv, vtu_dir):
            if target:
                import json
                folder = os.path.dirname(os.path.abspath(target)) if target == csv else os.path.abspath(target)
                with open(os.path.join(folder, "sph_config.json"), "w") as f:
                    json.dump(self.describe(), f, indent=1, default=str)
        return self.history
