"""LIGGGHTS 3.8.0 SPH deck for the dam break of ``sph_scenes/dambreak.py``.

Generated from the same :class:`~sph_scenes.dambreak.DamBreakConfig` as our scene: the data
file holds the very particle positions and initial densities of
:func:`sph_scenes.dambreak.particles`; mass, smoothing length, kernel, Tait parameters,
artificial viscosity, gravity, walls, time step and number of steps are written from the config.
Never edit the deck by hand.

Mapping (ours → LIGGGHTS 3.8.0, read in the public sources, CFDEMproject/LIGGGHTS-PUBLIC
src/pair_sph_artvisc_tenscorr.cpp, fix_sph_density_continuity.cpp, fix_sph_pressure.cpp,
fix_nve_sph*.cpp, sph_kernel_*2D.h; the Debian build behaves as they say: the two codes' water
positions agree to 2e-4 dx after 220 steps):

===========================  ==============================================================
ours                         LIGGGHTS
===========================  ==============================================================
2D solver                    ``dimension 2``, ``boundary f f p`` (thin z slab),
                             ``fix enforce2d``; 2D kernels
kernel cubic / wendland,     ``cubicspline2d`` (kernel id 1; 10/(7π h²), support 2h) /
q = r/h, support 2h          ``wendland2d`` (id 5; 7/(4π h²), support 2h): the same functions
                             of q = r/h (checked term by term); the name goes to ``pair_style``
                             and to ``fix sph/density/continuity sphkernel``.  (3D ids:
                             cubicspline, wendland; not used)
h = h_over_dx dx             ``sl peratomtype h h`` (``pair_style ... <h>`` is a dummy for
                             per-type mass); pair cutoff 2h
mass ρ0 dx² (per m depth)    ``mass * ρ0 dx²``; the 2D kernel makes it a mass per unit depth
initial ρ per particle       data file ``Atoms`` line ``id type rho 0 x y 0 0 0`` (3.8.0's
                             atom_vec_sph declares 6 columns with x in column 5, so a line has
                             9 words read as 6 + 3 image flags; checked by the round trip
                             ``initial.dump``)
Tait p = B((ρ/ρ0)^γ − 1)     ``fix sph/pressure Tait B ρ0 γ`` (same form, B = ρ0 c0²/γ, P0 = 0)
AV Π = (−α c̄ μ + β μ²)/ρ̄,    ``pair_style sph/artVisc/tensCorr <kernel> <h> artVisc`` with
μ = h v·x/(r² + η² h²)        ``artViscAlpha``, ``artViscBeta`` (per type), ``artViscEta``
                             (absolute: η² h²); the same formula, c̄ = mean of the per-type
                             ``speedOfSound`` c0.  No tensile correction (``tensCorr`` off)
dt_fixed                     ``timestep`` (same value, same number of steps)
gravity −g ŷ                 ``fix gravity g vector 0 −1 0``
fixed wall particles, same   type 2, ``fix nve/sph/stationary`` (density by continuity, never
body (full pair coupling)    moved), in the groups of the pair style and both density and
                             pressure fixes: the same dynamic boundary
neighbour skin 0.1 × 2h      ``neighbor 0.2 h bin``, ``neigh_modify delay 0 every 1 check yes``
===========================  ==============================================================

What cannot be matched (and what it does):

* Continuity: LIGGGHTS uses dρ_i/dt = Σ_j m_j v_ij·∇W_ij (mass form), ours
  ρ_i Σ_j (m_j/ρ_j) v_ij·∇W_ij (volume form); equal to first order in the density ratio
  (differences ~|ρ_i − ρ_j|/ρ ≲ 1 %).
* Sound speed in the artificial viscosity: LIGGGHTS the constant c0, ours the EOS sound speed
  c0 (ρ/ρ0)^((γ−1)/2) (a few % higher/lower where the density is ±1 % off).
* Time integration: both evaluate the forces with the predicted velocity v + dt a and the
  predicted density ρ + dt dρ/dt (LIGGGHTS's ``vest``); LIGGGHTS then keeps the explicit-Euler
  density, ours corrects it with the trapezoid rule (kick–drift–kick).  Velocity and position
  are velocity Verlet in both.
* Stability of the time step: LIGGGHTS's explicit-Euler density update grows a checkerboard
  density noise at c0 dt/h = 0.1 (water densities 861–1095 kg/m³ at t = 0.07 s, a/dx = 20;
  ours 993–1009) and loses particles through the walls at 0.15 and above; our kick–drift–kick
  runs at 0.2.  At 0.05 (the config default) LIGGGHTS's density stays as smooth as ours and
  both codes agree: water positions within 2e-4 dx after 220 steps, fronts within 0.15 dx up
  to T = 2.5 (``tests/test_dambreak.py``).
* Newtonian viscosity: the 3.8.0 ``sph/artVisc/tensCorr`` pair has none (no Morris term in the
  Debian build): :func:`deck` refuses ``viscosity_Pa_s > 0``.
* Boundary: the same dynamic boundary particles in both; no ``wall/sph`` or
  ``wall/region/sph`` repulsion (a Lennard-Jones-like wall that ours lacks) is used.
* Threads: the Debian LIGGGHTS is MPI-only; one rank here.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from sph_scenes.dambreak import DamBreakConfig, column_height_m, front_position_m, particles, wall_film_top_m

from .runner import LiggghtsError, run_deck

KERNELS = {"cubic": "cubicspline2d", "wendland": "wendland2d"}


def data_file(cfg: DamBreakConfig) -> tuple[str, int]:
    """The ``read_data`` text (water = type 1, walls = type 2) and the number of water particles."""
    p = particles(cfg)
    lo, hi = cfg.domain()
    half_z = 0.5 * cfg.dx_m
    x = np.concatenate([p["x_fluid"], p["x_wall"]])
    rho = np.concatenate([p["rho_fluid"], p["rho_wall"]])
    typ = np.concatenate([np.ones(len(p["x_fluid"]), int), np.full(len(p["x_wall"]), 2)])
    lines = [f"{k + 1} {t} {r:.12e} 0 {xx:.12e} {yy:.12e} 0 0 0"
             for k, (t, r, (xx, yy)) in enumerate(zip(typ, rho, x))]
    head = (f"LIGGGHTS data file written by liggghts_inputs/sph_dambreak.py from DamBreakConfig; do not edit\n\n"
            f"{len(x)} atoms\n2 atom types\n\n"
            f"{lo[0]:.12e} {hi[0]:.12e} xlo xhi\n{lo[1]:.12e} {hi[1]:.12e} ylo yhi\n"
            f"{-half_z:.12e} {half_z:.12e} zlo zhi\n\nAtoms\n\n")
    return head + "\n".join(lines) + "\n", len(p["x_fluid"])


def deck(cfg: DamBreakConfig, steps: int | None = None, output: bool = True) -> str:
    """The deck text.  ``output=False`` leaves out the history, the dumps and the thermo output
    (for timing)."""
    if cfg.viscosity_Pa_s > 0:
        raise ValueError("LIGGGHTS 3.8.0 pair sph/artVisc/tensCorr has no Newtonian viscosity: "
                         "set viscosity_Pa_s = 0 to compare the two codes")
    steps = cfg.n_steps if steps is None else int(steps)
    h, dx = cfg.h_m, cfg.dx_m
    ker = KERNELS[cfg.kernel]
    c0, a, b = cfg.sound_speed_m_per_s, cfg.av_alpha, cfg.av_beta
    f = "{:.12e}".format
    hist = (f"dump traj fluid custom {cfg.record_every} trajectory.dump id x y\n"
            f"dump_modify traj sort id format \"%d %.12e %.12e\"\n") if output else ""
    text = f"""# generated by liggghts_inputs/sph_dambreak.py from DamBreakConfig; do not edit
atom_style sph
atom_modify map array sort 0 0
communicate single vel yes
boundary f f p
newton off
dimension 2
units si
read_data dambreak.data
mass * {f(cfg.particle_mass_kg_per_m)}
group fluid type 1
group wall type 2
neighbor {f(cfg.neighbor_skin * 2.0 * h)} bin
neigh_modify delay 0 every 1 check yes
fix m1 all property/global speedOfSound peratomtype {f(c0)} {f(c0)}
fix m2 all property/global sl peratomtype {f(h)} {f(h)}
fix m3 all property/global artViscAlpha peratomtype {f(a)} {f(a)}
fix m4 all property/global artViscBeta peratomtype {f(b)} {f(b)}
fix m5 all property/global artViscEta scalar {f(cfg.av_eta2 * h * h)}
pair_style sph/artVisc/tensCorr {ker} {f(h)} artVisc
pair_coeff * *
fix density all sph/density/continuity sphkernel {ker}
fix pressure all sph/pressure Tait {f(cfg.tait_B_Pa)} {f(cfg.rho0_kg_m3)} {f(cfg.tait_gamma)}
timestep {f(cfg.dt_s)}
fix integr fluid nve/sph
fix integrWall wall nve/sph/stationary
fix gravi all gravity {f(cfg.gravity_m_per_s2)} vector 0.0 -1.0 0.0
fix only2d all enforce2d
{hist}thermo_style custom step atoms ke cpu
thermo_modify norm no lost error
thermo {steps if not output else max(1000, cfg.record_every)}
"""
    if output:
        text += f"""dump ini all custom 1 initial.dump id type x y z rho
dump_modify ini sort id format "%d %d %.12e %.12e %.12e %.12e"
run 0
undump ini
run {steps}
dump fin all custom 1 final.dump id type x y z vx vy rho p
dump_modify fin sort id format "%d %d %.12e %.12e %.12e %.12e %.12e %.12e %.12e"
run 0
"""
    else:
        text += f"run {steps}\n"
    return text


def _loop(log: str, steps: int) -> dict:
    """Loop time and phase breakdown of the ``run steps`` block in a log."""
    blocks = log.split("Loop time of ")
    for blk in blocks[1:]:
        m = re.match(r"([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", blk)
        if m and int(m.group(3)) == steps:
            out = {"loop_s": float(m.group(1)), "ranks": int(m.group(2)), "steps": steps, "atoms": int(m.group(4))}
            for name in ("Pair", "Neigh", "Comm", "Outpt", "Modify", "Other"):
                mm = re.search(rf"^{name}\s+time \(%\) = ([0-9.eE+-]+)", blk, re.M)
                if mm:
                    out[f"{name.lower()}_s"] = float(mm.group(1))
            mm = re.search(r"Ave neighs/atom = ([0-9.eE+-]+)", blk)
            if mm:
                out["half_list_neighbours_per_atom"] = float(mm.group(1))
            mm = re.search(r"Neighbor list builds = (\d+)", blk)
            if mm:
                out["neighbour_builds"] = int(mm.group(1))
            return out
    raise LiggghtsError(f"no 'Loop time' line for a run of {steps} steps in the log")


def _read_frames(path: Path) -> list[tuple[int, np.ndarray]]:
    """(step, water positions (n, 2)) of every frame of the ``id x y`` trajectory dump."""
    lines = path.read_text().splitlines()
    frames, k = [], 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            rows = np.array([ln.split() for ln in lines[k + 9:k + 9 + n]], float).reshape(-1, 3)
            frames.append((step, rows[np.argsort(rows[:, 0]), 1:3]))
            k += 9 + n
        else:
            k += 1
    if not frames:
        raise LiggghtsError(f"{path}: LIGGGHTS wrote no frames")
    return frames


def _read_dump(path: Path) -> dict:
    lines = path.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    cols = lines[k].split()[2:]
    data = np.loadtxt(lines[k + 1:], ndmin=2)
    data = data[np.argsort(data[:, cols.index("id")])]
    return {c: data[:, i] for i, c in enumerate(cols)}


def run(cfg: DamBreakConfig, workdir: str | Path, steps: int | None = None, output: bool = True,
        timeout_s: float = 1800.0, ranks: int = 1) -> dict:
    """Write the data file and the deck into ``workdir``, run LIGGGHTS on ``ranks`` MPI ranks and
    read back the history (same columns as our scene: time, front, column height), the initial
    and final states and the timing."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    data, nf = data_file(cfg)
    (workdir / "dambreak.data").write_text(data)
    steps = cfg.n_steps if steps is None else int(steps)
    log = run_deck(deck(cfg, steps, output), workdir, name="sph_dambreak", ranks=ranks,
                   timeout_s=timeout_s)
    text = log.read_text(errors="replace")
    out = {"timing": _loop(text, steps), "n_fluid": nf, "workdir": str(workdir)}
    if not output:
        return out
    frames = _read_frames(workdir / "trajectory.dump")
    ini, fin = _read_dump(workdir / "initial.dump"), _read_dump(workdir / "final.dump")
    fl = fin["type"] == 1
    xf = np.stack([fin["x"][fl], fin["y"][fl]], axis=1)
    steps_rec = np.array([k for k, _ in frames], float)
    out.update(
        history=dict(step=steps_rec, time_s=steps_rec * cfg.dt_s,
                     x_front_m=np.array([front_position_m(x, cfg) for _, x in frames]),
                     column_height_m=np.array([column_height_m(x, cfg) for _, x in frames]),
                     wall_film_top_m=np.array([wall_film_top_m(x, cfg) for _, x in frames]),
                     n_fluid=np.array([len(x) for _, x in frames], float)),
        initial=ini, final=fin, x_fluid=xf,
        v_fluid=np.stack([fin["vx"][fl], fin["vy"][fl]], axis=1), rho_fluid=fin["rho"][fl],
        mass_fluid_kg_per_m=float(np.count_nonzero(fl)) * cfg.particle_mass_kg_per_m,
    )
    return out

