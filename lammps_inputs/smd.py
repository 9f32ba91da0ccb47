"""A 3D Taylor bar on LAMMPS's Smooth Mach Dynamics (MACHDYN: ``pair_style smd/ulsph`` or
``smd/tlsph``), generated from the same :class:`TaylorBarConfig` that builds the bar in our SPH
core (``benchmarks/sph_vs_lammps_smd.py``), never by hand: issue #25 item 2.

The case: an elastic-perfectly-plastic cylinder (diameter ``diameter_m``, length ``length_m``)
hits a rigid, frictionless wall at ``speed_m_per_s``; linear EOS p = c0^2 (rho - rho0) =
K (rho/rho0 - 1) with K = rho0 c0^2, c0 = sqrt(K/rho0), K = E / (3 (1 - 2 nu)); von Mises (J2)
strength sigma_y = Y0 + H eps_p, shear modulus G = E / (2 (1 + nu)).  The accuracy figure is
the final length L_f / L_0.  Wilkins & Guinan (1973, J. Appl. Phys. 44, 1200) give for a
rigid-perfectly-plastic bar L_f / L_0 = exp(-rho0 v0^2 / (2 Y0)) (:func:`wilkins_guinan_length_ratio`);
their fits add an elastic length h (L_f/L_0 = (1 - h/L_0) exp(...) + h/L_0), so an elastic bar
ends longer than the rigid-plastic estimate.

Particles: the cubic lattice of spacing dx = ``diameter_m / particles_across`` (cell centred),
the columns whose centre lies inside the circle of radius D/2, ``round(L/dx)`` layers, the
lowest layer's centres at z = dx (half a spacing clear of the contact distance dx/2 above the
wall z = 0); mass rho0 dx^3, volume dx^3; all moving at -v0 along z.  L_0 = layers x dx (the
lattice's length), the length measured at any time as z_max - z_min + dx.

Everything the two codes share is computed here once (:func:`derived`): dx, h = ``h_over_dx`` dx
(ours: Wendland C2, support 2h; LAMMPS: particle ``radius`` = h, so its kernel support
radius_i + radius_j = 2h is ours), the fixed time step dt = ``cfl`` h / (c_L + v0) with
c_L = sqrt((K + 4G/3)/rho0), the step count to t_end = ``end_time_factor`` rho0 v0 L_0 / Y0
(the time in which the yield stress would stop a rigid bar of length L_0; the bar rebounds
before it), the wall's penalty stiffness k = kappa m c_L^2 / h^2 (ours: ``add_plane(stiffness=kappa)``;
LAMMPS: ``fix wall/harmonic``, E = eps (r_c - r)^2, so eps = k/2, r_c = dx/2), the neighbour skin
(``neighbor_skin`` x support, ours' default) and the viscosity coefficient of each LAMMPS style
matched to our Monaghan alpha (:func:`lammps_q1`).

:func:`write_taylor_bar` writes ``bar.data`` and ``taylor_bar.in`` into a folder;
:func:`read_taylor_bar` reads a finished run's log (loop time, memory, neighbours, final length,
foot radius).  The deck runs by itself: ``lmp -in taylor_bar.in`` in its folder.  Nothing here
imports ``lammps`` or YADE.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tbcrun.config import Config, ConfigError, param

DATA, DECK = "bar.data", "taylor_bar.in"
STYLES = ("ulsph", "tlsph")
AV_ETA2 = 0.01   # our Monaghan AV's regulariser eta^2 (sph_ext SolverParams.av_eta2 default)


@dataclass(frozen=True)
class TaylorBarConfig(Config):
    diameter_m: float = param(10e-3, unit="m", doc="bar diameter D", gt=0.0)
    length_m: float = param(30e-3, unit="m", doc="nominal bar length (the lattice's is round(L/dx) dx)", gt=0.0)
    particles_across: int = param(15, doc="particles across the diameter, D/dx", ge=3)
    density_kg_per_m3: float = param(2700.0, unit="kg/m^3", doc="reference density rho0 (aluminium-like)", gt=0.0)
    young_Pa: float = param(70e9, unit="Pa", doc="Young's modulus E", gt=0.0)
    poisson: float = param(0.3, doc="Poisson's ratio nu", gt=-1.0, lt=0.5)
    yield_Pa: float = param(300e6, unit="Pa", doc="yield stress Y0", gt=0.0)
    hardening_Pa: float = param(0.0, unit="Pa", doc="linear hardening modulus H (sigma_y = Y0 + H eps_p)", ge=0.0)
    speed_m_per_s: float = param(200.0, unit="m/s", doc="impact speed v0", gt=0.0)
    h_over_dx: float = param(1.3, doc="smoothing length h / dx (support 2h in both codes)", gt=0.5)
    cfl: float = param(0.25, doc="fixed time step dt = cfl h / (c_L + v0), both codes", gt=0.0, le=0.3)
    av_alpha: float = param(1.0, doc="our Monaghan alpha (beta = 0); LAMMPS Q1 matched by lammps_q1", ge=0.0)
    wall_stiffness: float = param(1.0, doc="penalty kappa: k = kappa m c_L^2 / h^2", gt=0.0)
    neighbor_skin: float = param(0.1, doc="Verlet skin, fraction of the support radius 2h", gt=0.0)
    end_time_factor: float = param(1.0, doc="t_end / (rho0 v0 L0 / Y0)", gt=0.0)
    tlsph_hourglass: float = param(10.0, doc="hourglass coefficient of smd/tlsph (MACHDYN examples: 10)", ge=0.0)

    def validate(self) -> None:
        if round(self.length_m / (self.diameter_m / self.particles_across)) < 3:
            raise ConfigError("TaylorBarConfig: fewer than 3 layers along the bar; raise particles_across")


def bar_particles(cfg: TaylorBarConfig) -> np.ndarray:
    """Particle centres (n, 3) [m] of the bar: cubic lattice in the cylinder, lowest layer at z = dx.
    Ordered layer by layer from the bottom, x then y within a layer (the data file keeps the order)."""
    dx = cfg.diameter_m / cfg.particles_across
    nd = cfg.particles_across
    g = (np.arange(nd) + 0.5 - 0.5 * nd) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    inside = X**2 + Y**2 <= (0.5 * cfg.diameter_m) ** 2 * (1.0 + 1e-12)
    xy = np.column_stack([X[inside], Y[inside]])
    nz = int(round(cfg.length_m / dx))
    z = (np.arange(nz) + 1.0) * dx
    return np.concatenate([np.column_stack([xy, np.full(len(xy), zz)]) for zz in z])


def wilkins_guinan_length_ratio(density_kg_per_m3: float, speed_m_per_s: float, yield_Pa: float) -> float:
    """L_f / L_0 = exp(-rho v^2 / (2 Y)) of a rigid-perfectly-plastic Taylor bar (Wilkins & Guinan 1973)."""
    return math.exp(-density_kg_per_m3 * speed_m_per_s**2 / (2.0 * yield_Pa))


def derived(cfg: TaylorBarConfig) -> dict:
    """The quantities both codes take from ``cfg`` (SI units)."""
    rho, E, nu = cfg.density_kg_per_m3, cfg.young_Pa, cfg.poisson
    G = E / (2.0 * (1.0 + nu))
    K = E / (3.0 * (1.0 - 2.0 * nu))
    c0 = math.sqrt(K / rho)
    cL = math.sqrt((K + 4.0 * G / 3.0) / rho)
    dx = cfg.diameter_m / cfg.particles_across
    h = cfg.h_over_dx * dx
    layers = int(round(cfg.length_m / dx))
    L0 = layers * dx
    dt = cfg.cfl * h / (cL + cfg.speed_m_per_s)
    t_scale = rho * cfg.speed_m_per_s * L0 / cfg.yield_Pa
    steps = int(math.ceil(cfg.end_time_factor * t_scale / dt))
    mass = rho * dx**3
    k = cfg.wall_stiffness * mass * (cL / h) ** 2
    m = int(math.ceil(2.0 * cfg.h_over_dx))
    ijk = np.mgrid[-m:m + 1, -m:m + 1, -m:m + 1].reshape(3, -1).T
    rr = np.linalg.norm(ijk, axis=1)
    in_support = int(np.count_nonzero((rr > 0) & (rr < 2.0 * cfg.h_over_dx)))
    return {"dx_m": dx, "h_m": h, "support_m": 2.0 * h, "layers": layers, "L0_m": L0,
            "shear_modulus_Pa": G, "bulk_modulus_Pa": K, "c0_m_per_s": c0, "cL_m_per_s": cL,
            "dt_s": dt, "steps": steps, "t_end_s": steps * dt, "stop_time_scale_s": t_scale,
            "particle_mass_kg": mass, "particle_volume_m3": dx**3,
            "wall_k_N_per_m": k, "wall_contact_distance_m": 0.5 * dx,
            "skin_m": cfg.neighbor_skin * 2.0 * h, "interior_neighbours_in_support": in_support,
            "wilkins_guinan_L_ratio": wilkins_guinan_length_ratio(rho, cfg.speed_m_per_s, cfg.yield_Pa)}


def lammps_q1(cfg: TaylorBarConfig, style: str) -> float:
    """The LAMMPS linear viscosity coefficient Q1 whose pair viscosity equals ours for an approaching
    nearest-neighbour pair (r = dx).

    Ours (Monaghan, beta = 0): Pi = -alpha c_L mu / rho, mu = h v.x / (r^2 + eta^2 h^2).
    smd/ulsph: Q1 c0 mu' / rho with mu' = H v.x / (r + 0.1 H)^2, H = 2h the support, c0 the bulk
    sound speed; smd/tlsph: the same mu' with the signal speed c_L.  Both multiply m_i m_j grad W
    as ours does, so Q1 = alpha (c_L / c) (h / H) (dx + 0.1 H)^2 / (dx^2 + eta^2 h^2), c = c0 (ulsph)
    or c_L (tlsph)."""
    if style not in STYLES:
        raise ValueError(f"unknown MACHDYN style {style!r}; use one of {STYLES}")
    d = derived(cfg)
    dx, h = d["dx_m"], d["h_m"]
    H = 2.0 * h
    c = d["c0_m_per_s"] if style == "ulsph" else d["cL_m_per_s"]
    return cfg.av_alpha * (d["cL_m_per_s"] / c) * (h / H) * (dx + 0.1 * H) ** 2 / (dx**2 + AV_ETA2 * h**2)


def _pair_lines(cfg: TaylorBarConfig, style: str) -> list[str]:
    d = derived(cfg)
    rho, G, Y0, Hh = cfg.density_kg_per_m3, d["shear_modulus_Pa"], cfg.yield_Pa, cfg.hardening_Pa
    q1 = lammps_q1(cfg, style)
    if style == "ulsph":
        # *COMMON rho0 c0 Q1 Cp hg; *STRENGTH_LINEAR_PLASTIC G Y0 H; EOS p = rho0 c0^2 (rho/rho0 - 1)
        return ["pair_style smd/ulsph *DENSITY_CONTINUITY *VELOCITY_GRADIENT *NO_GRADIENT_CORRECTION",
                f"pair_coeff 1 1 *COMMON {rho:.17g} {d['c0_m_per_s']:.17g} {q1:.17g} 0.0 0.0 &",
                "    *EOS_LINEAR &",
                f"    *STRENGTH_LINEAR_PLASTIC {G:.17g} {Y0:.17g} {Hh:.17g} &",
                "    *END",
                "fix integrate all smd/integrate_ulsph"]
    # *COMMON rho0 E nu Q1 Q2 hg Cp; *STRENGTH_LINEAR_PLASTIC Y0 H (G from E, nu)
    return ["group tlsph type 1",
            "pair_style smd/tlsph",
            f"pair_coeff 1 1 *COMMON {rho:.17g} {cfg.young_Pa:.17g} {cfg.poisson:.17g} {q1:.17g} 0.0 "
            f"{cfg.tlsph_hourglass:.17g} 0.0 &",
            "    *EOS_LINEAR &",
            f"    *STRENGTH_LINEAR_PLASTIC {Y0:.17g} {Hh:.17g} &",
            "    *END",
            "fix integrate tlsph smd/integrate_tlsph"]


def write_taylor_bar(cfg: TaylorBarConfig, folder: str | Path, style: str = "ulsph",
                     steps: int | None = None) -> dict:
    """Write ``bar.data`` and ``taylor_bar.in`` (``style`` "ulsph" or "tlsph") into ``folder``;
    ``steps`` overrides the step count (the memory runs).  Returns the facts of the deck."""
    if style not in STYLES:
        raise ValueError(f"unknown MACHDYN style {style!r}; use one of {STYLES}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    d = derived(cfg)
    x = bar_particles(cfg)
    n = len(x)
    dx, h = d["dx_m"], d["h_m"]
    nsteps = d["steps"] if steps is None else int(steps)
    R = 0.5 * cfg.diameter_m
    # atom_style smd data line: id type molecule volume mass radius contact_radius x0 y0 z0 x y z
    rows = np.column_stack([np.arange(1, n + 1), np.ones(n), np.ones(n), np.full(n, d["particle_volume_m3"]),
                            np.full(n, d["particle_mass_kg"]), np.full(n, h), np.full(n, 0.5 * dx), x, x])
    with open(folder / DATA, "w") as f:
        f.write(f"Taylor bar, {n} particles, dx {dx:.6g} m (lammps_inputs/smd.py)\n\n{n} atoms\n1 atom types\n\n"
                f"{-2 * R:.17g} {2 * R:.17g} xlo xhi\n{-2 * R:.17g} {2 * R:.17g} ylo yhi\n"
                f"{-4 * dx:.17g} {d['L0_m'] + 10 * dx:.17g} zlo zhi\n\nAtoms # smd\n\n")
        np.savetxt(f, rows, fmt=["%d", "%d", "%d"] + ["%.17g"] * 10)
    lines = [f"# Taylor bar on MACHDYN smd/{style}, written by lammps_inputs/smd.py from TaylorBarConfig",
             "dimension 3", "units si", "boundary sm sm f", "atom_style smd", "atom_modify map array",
             "comm_modify vel yes", "newton off",
             f"neighbor {d['skin_m']:.17g} bin", "neigh_modify every 1 delay 0 check yes",
             f"read_data {DATA}",
             f"velocity all set 0 0 {-cfg.speed_m_per_s:.17g} units box",
             *_pair_lines(cfg, style),
             # E = eps (r_c - r)^2 below r_c: F = 2 eps (r_c - r) = k (r_c - r); sigma unused
             f"fix wall all wall/harmonic zlo 0.0 {0.5 * d['wall_k_N_per_m']:.17g} 1.0 {d['wall_contact_distance_m']:.17g}",
             "variable r atom sqrt(x*x+y*y)", "compute rmax all reduce max v_r",
             "variable zmax equal bound(all,zmax)", "variable zmin equal bound(all,zmin)",
             "variable vz equal vcm(all,z)",
             f"timestep {d['dt_s']:.17g}",
             f"thermo {max(nsteps, 1)}",
             "thermo_style custom step time v_zmax v_zmin v_vz c_rmax",
             "thermo_modify norm no flush yes",
             f"run {nsteps}"]
    (folder / DECK).write_text("\n".join(lines) + "\n")
    return {"style": style, "particles": n, "steps": nsteps, "dt_s": d["dt_s"], "t_end_s": nsteps * d["dt_s"],
            "q1": lammps_q1(cfg, style), "deck": str(folder / DECK), "data": str(folder / DATA)}


def read_data_positions(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(positions (n, 3), per-particle columns volume, mass, radius, contact radius (n, 4)) of a
    ``bar.data`` file, in the file's order."""
    text = Path(path).read_text().splitlines()
    start = next(i for i, line in enumerate(text) if line.startswith("Atoms")) + 2
    a = np.loadtxt(text[start:])
    return a[:, 10:13], a[:, 3:7]


def read_taylor_bar(log_text: str, cfg: TaylorBarConfig) -> dict:
    """The measured quantities of a finished run from its log: LAMMPS's loop time [s], steps,
    ranks, atoms, memory per rank [MiB] (LAMMPS's own estimate, min/avg/max), neighbours, the
    simulated time [s], final length L_f / L_0 and foot radius (r_max + dx/2) / (r_0 + dx/2)."""
    from lammps_inputs.runner import thermo_tables

    d = derived(cfg)
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log_text)
    if not loop:
        raise ValueError("no 'Loop time' line in the LAMMPS log: the run did not finish")
    wall, procs, steps, atoms = float(loop[-1][0]), int(loop[-1][1]), int(loop[-1][2]), int(loop[-1][3])
    mem = re.findall(r"Per MPI rank memory allocation \(min/avg/max\) = ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) Mbytes",
                     log_text)
    half = re.findall(r"Ave neighs/atom = ([0-9.eE+-]+)", log_text)
    tl = re.findall(r"average # of neighbors/particle in group tlsph = ([0-9.eE+-]+)", log_text)
    table = thermo_tables(log_text)[-1]
    r0 = float(np.max(np.hypot(*bar_particles(cfg)[:, :2].T)))
    dx = d["dx_m"]
    return {"loop_s": wall, "ranks": procs, "steps": steps, "particles": atoms,
            "memory_per_rank_MiB": [float(v) for v in mem[-1]] if mem else None,
            "listed_neighbours_per_particle": 2.0 * float(half[-1]) if half else None,  # half list incl. skin
            "tlsph_reference_neighbours_per_particle": float(tl[-1]) if tl else None,
            "time_s": table["Time"][-1],
            "L_ratio": (table["v_zmax"][-1] - table["v_zmin"][-1] + dx) / d["L0_m"],
            "foot_radius_ratio": (table["c_rmax"][-1] + 0.5 * dx) / (r0 + 0.5 * dx),
            "vz_final_m_per_s": table["v_vz"][-1]}
