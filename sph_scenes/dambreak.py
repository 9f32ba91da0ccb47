"""Dam break: collapse of a water column in a tank (Martin & Moyce 1952, n² = 2), 2D WCSPH.

Set-up (2D, x along the floor, y up, physical seconds, SI units):

* Water column of width ``a`` (``column_width_m``, Martin & Moyce's 2.25 in = 0.05715 m) and
  height ``n² a`` (``column_height_m``, n² = 2) against the left wall of a tank of floor length
  ``tank_length_m`` and wall height ``tank_height_m``; released at t = 0 from rest.
* Particles on a cell-centred square lattice of spacing dx = a / ``column_particles``; every
  particle has the mass m = ρ0 dx² (kg per metre of depth); h = ``h_over_dx`` dx; kernel
  support 2h (cubic spline or Wendland C2).
* Weakly compressible fluid: Tait EOS p = B((ρ/ρ0)^γ − 1), B = ρ0 c0²/γ, with
  c0 >= 10 √(2 g H) (the free-fall speed from the column top; density changes stay below ~1 %).
  Continuity equation for the density, Monaghan artificial viscosity (α, β, η² = ``av_eta2`` h²);
  an optional Newtonian viscosity (our solver only).
* Walls: ``wall_layers`` rows of fixed particles (left wall, floor, right wall) of the same
  material, in the same body as the water: their density follows the continuity equation and
  their pressure the same EOS ("dynamic boundary particles", Crespo et al. 2007), so the
  boundary is the one LIGGGHTS's ``fix nve/sph/stationary`` gives (see
  ``liggghts_inputs/sph_dambreak.py``).  No penalty contact is used: the fluid–wall force is the
  SPH pressure + viscosity pair force.
* Initial density hydrostatic (``hydrostatic_init``): ρ = ρ0 (1 + ρ0 g (H − y)/B)^(1/γ) in the
  column and in the wall particles next to and under it, ρ0 elsewhere; optional seeded jitter of
  the fluid positions (``jitter``, fraction of dx).
* Fixed time step dt = ``courant`` h / c0, the same number of steps in both codes.

Outputs: surge front x_front(t) = max x of the water particles + dx/2 and the residual column
height on the left wall h(t) (:func:`column_height_m`: top of the water in a strip
``wall_band_dx`` dx wide at the wall, not counting a film one particle thick that clings to the
wall; the film's top is recorded too, :func:`wall_film_top_m`); fluid volume Σ m/ρ (m² per
metre of depth), density range, kinetic energy; optional VTU frames.

Reference (non-dimensional, n² = 2): Z = x_front/a against T = t √(2 g/a) and H = h/(n² a)
against τ = t √(g/a).  Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312–324, Tables 2
and 6 (a = 2.25 in), as transcribed in the Ocellaris repository (TormodLandet/Ocellaris,
dam-break plotting script) and, from their Fig. 3, in PySPH (pypr/pysph,
pysph/examples/db_exp_data.py: T = 0.832 → Z = 1.217, 1.997 → 2.292, 2.547 → 2.995,
3.345 → 4.134, consistent with the table below).  The experiment's front lags inviscid
simulations (release of the membrane, floor friction, surface tension).  Measured here
(α = 0.05): Z = 2.42 / 2.51 at T = 2 with a/dx = 16 / 32 (experiment 2.35), 3.05 / 3.14 at
T = 2.5 (2.99): ahead by 3–7 %, more so as refinement lowers the artificial viscosity
(ν ≈ α h c0 / 8 in 2D).  Upper bound: the shallow-water (Ritter 1892) front,
x = a + 2 √(g n² a) t, i.e. Z = 1 + 2 T — frictionless, hydrostatic, released at full speed;
an upper bound, not a prediction.

Agreement to expect between two WCSPH codes: with the same discretisation and the same
boundary particles (this scene and its LIGGGHTS deck) a fraction of dx on the front until the
splash (measured ≤ 0.15 dx to T = 2.5 at a/dx = 16, ≤ 0.35 dx at a/dx = 32, ~1 dx at T = 3).
With different boundary treatments (penalty or Lennard-Jones walls against dummy particles)
the effective wall position differs by ~dx/2 and the near-wall slip differs: expect front
differences of a few dx (a few % of a at a/dx ≈ 30), growing with time, and larger differences
in h(t), which the wall adhesion of dynamic boundary particles dominates.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tbcrun import Config, ConfigError, param

#: Martin & Moyce (1952) Table 2, n² = 2, a = 2.25 in: T = t √(2g/a) and Z = x_front / a.
MM1952_FRONT_T = (0.41, 0.84, 1.19, 1.43, 1.63, 1.83, 1.98, 2.20, 2.32, 2.51, 2.65, 2.83, 2.98, 3.11, 3.33)
MM1952_FRONT_Z = (1.11, 1.22, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67, 3.89, 4.11)
#: Martin & Moyce (1952) Table 6, n² = 2: τ = t √(g/a) and H = h / (n² a) at the left wall.
MM1952_HEIGHT_TAU = (0.56, 0.77, 0.93, 1.08, 1.28, 1.46, 1.66, 1.84, 2.00, 2.21, 2.45, 2.70, 3.06, 3.44,
                     4.20, 5.25, 7.40)
MM1952_HEIGHT_H = (0.94, 0.89, 0.83, 0.78, 0.72, 0.67, 0.61, 0.56, 0.50, 0.44, 0.39, 0.33, 0.28, 0.22,
                   0.17, 0.11, 0.06)


@dataclass(frozen=True)
class DamBreakConfig(Config):
    column_width_m: float = param(0.05715, unit="m", doc="water column width a (Martin & Moyce: 2.25 in)", gt=0.0)
    column_height_m: float = param(0.1143, unit="m", doc="water column height n^2 a (n^2 = 2)", gt=0.0)
    tank_length_m: float = param(0.28575, unit="m", doc="tank floor length from the left wall (5 a)", gt=0.0)
    tank_height_m: float = param(0.142875, unit="m", doc="height of the tank walls above the floor (2.5 a)", gt=0.0)
    column_particles: int = param(40, doc="particles across the column width (dx = a / this)", ge=4)
    h_over_dx: float = param(1.3, doc="smoothing length h / particle spacing (support 2h)", gt=0.5, le=2.5)
    wall_layers: int = param(3, doc="rows of fixed wall particles (need layers * dx >= 2h)", ge=1)
    kernel: str = param("cubic", doc="SPH kernel (LIGGGHTS: cubicspline2d / wendland2d)", choices=("cubic", "wendland"))
    rho0_kg_m3: float = param(1000.0, unit="kg/m^3", doc="reference density", gt=0.0)
    sound_speed_m_per_s: float = param(20.0, unit="m/s", doc="numerical sound speed c0 (>= 10 sqrt(2 g H))", gt=0.0)
    tait_gamma: float = param(7.0, doc="Tait exponent gamma", gt=1.0)
    gravity_m_per_s2: float = param(9.81, unit="m/s^2", doc="gravitational acceleration (along -y)", gt=0.0)
    av_alpha: float = param(0.05, doc="artificial viscosity alpha (Monaghan)", ge=0.0)
    av_beta: float = param(0.0, doc="artificial viscosity beta (Monaghan)", ge=0.0)
    av_eta2: float = param(0.01, doc="artificial viscosity regulariser eta^2 / h^2", gt=0.0)
    viscosity_Pa_s: float = param(0.0, unit="Pa s", ge=0.0,
                                  doc="Newtonian viscosity (our solver only; 0 to compare with LIGGGHTS)")
    courant: float = param(0.05, gt=0.0, le=0.3,
                           doc="fixed time step dt = courant h / c0 (LIGGGHTS needs <= 0.05, see liggghts_inputs/sph_dambreak.py)")
    t_end_s: float = param(0.162, unit="s", doc="simulated time (0.162 s = T 3 for a = 0.05715 m)", gt=0.0)
    record_every: int = param(20, doc="steps between history rows", ge=1)
    frames: int = param(0, doc="VTU frames written (evenly spaced in time)", ge=0)
    hydrostatic_init: bool = param(True, doc="hydrostatic initial density in the column and the walls beside/under it")
    jitter: float = param(0.0, doc="uniform random displacement of the water particles, fraction of dx", ge=0.0, lt=0.25)
    wall_band_dx: float = param(3.0, doc="column height h(t): strip of this many dx next to the left wall", ge=2.0)
    neighbor_skin: float = param(0.1, doc="Verlet skin as a fraction of the support radius 2h (both codes)", ge=0.0)
    seed: int = param(0, doc="seed of the position jitter", ge=0)

    def validate(self) -> None:
        a, H = self.column_width_m, self.column_height_m
        c_min = 10.0 * math.sqrt(2.0 * self.gravity_m_per_s2 * H)
        if self.sound_speed_m_per_s < c_min * (1.0 - 1e-12):
            raise ConfigError(f"DamBreakConfig.sound_speed_m_per_s = {self.sound_speed_m_per_s}: must be >= 10 sqrt(2 g H) "
                              f"= {c_min:.4g} m/s (weakly compressible: Mach <= 0.1 at the free-fall speed)")
        if self.tank_length_m <= a:
            raise ConfigError(f"DamBreakConfig.tank_length_m = {self.tank_length_m}: must exceed the column width {a} m")
        if self.tank_height_m < H:
            raise ConfigError(f"DamBreakConfig.tank_height_m = {self.tank_height_m}: must be >= the column height {H} m")
        dx = a / self.column_particles
        for name, length in (("column_height_m", H), ("tank_length_m", self.tank_length_m),
                             ("tank_height_m", self.tank_height_m)):
            k = length / dx
            if abs(k - round(k)) > 1e-6 * max(k, 1.0):
                raise ConfigError(f"DamBreakConfig.{name} = {length}: must be a whole number of particle spacings "
                                  f"dx = a / column_particles = {dx:.6g} m (got {k:.6f})")
        if self.wall_layers * dx < 2.0 * self.h_over_dx * dx * (1.0 - 1e-12):
            raise ConfigError(f"DamBreakConfig.wall_layers = {self.wall_layers}: the wall must be at least one kernel "
                              f"support thick (layers >= 2 h/dx = {2 * self.h_over_dx:.2f}); a thinner wall leaks")

    # ------------------------------------------------------------------ derived quantities
    @property
    def dx_m(self) -> float:
        """Particle spacing [m]."""
        return self.column_width_m / self.column_particles

    @property
    def h_m(self) -> float:
        """Smoothing length [m] (kernel support 2h in both codes)."""
        return self.h_over_dx * self.dx_m

    @property
    def particle_mass_kg_per_m(self) -> float:
        """Mass of every particle, ρ0 dx² [kg per metre of depth]."""
        return self.rho0_kg_m3 * self.dx_m ** 2

    @property
    def tait_B_Pa(self) -> float:
        """Tait stiffness B = ρ0 c0² / γ [Pa]."""
        return self.rho0_kg_m3 * self.sound_speed_m_per_s ** 2 / self.tait_gamma

    @property
    def dt_s(self) -> float:
        """Fixed time step [s]."""
        return self.courant * self.h_m / self.sound_speed_m_per_s

    @property
    def n_steps(self) -> int:
        """Steps to reach t_end, rounded up to whole history blocks (both codes run exactly these)."""
        blocks = math.ceil(self.t_end_s / (self.dt_s * self.record_every) - 1e-9)
        return max(1, blocks) * self.record_every

    def counts(self) -> tuple[int, int, int, int]:
        """(column columns, column rows, tank floor cells, tank wall rows) in particle spacings."""
        dx = self.dx_m
        return (self.column_particles, int(round(self.column_height_m / dx)),
                int(round(self.tank_length_m / dx)), int(round(self.tank_height_m / dx)))

    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Box [(x_lo, y_lo), (x_hi, y_hi)] [m] that no particle may leave (both codes)."""
        dx, nw = self.dx_m, self.wall_layers
        return ((-(nw + 2) * dx, -(nw + 2) * dx),
                (self.tank_length_m + (nw + 2) * dx, self.tank_height_m + self.column_height_m))


# ---------------------------------------------------------------------- reference formulas
def nondim_time(t_s, cfg: DamBreakConfig):
    """T = t √(2 g / a) (Martin & Moyce's front time for n² = 2; in general n t √(g/a))."""
    n = math.sqrt(cfg.column_height_m / cfg.column_width_m)
    return np.asarray(t_s) * n * math.sqrt(cfg.gravity_m_per_s2 / cfg.column_width_m)


def nondim_height_time(t_s, cfg: DamBreakConfig):
    """τ = t √(g / a) (Martin & Moyce's time for the residual column height)."""
    return np.asarray(t_s) * math.sqrt(cfg.gravity_m_per_s2 / cfg.column_width_m)


def ritter_front_m(t_s, cfg: DamBreakConfig):
    """Shallow-water (Ritter 1892) front a + 2 √(g H) t [m]: frictionless, hydrostatic, an upper bound."""
    return cfg.column_width_m + 2.0 * math.sqrt(cfg.gravity_m_per_s2 * cfg.column_height_m) * np.asarray(t_s)


def hydrostatic_density(depth_m, cfg: DamBreakConfig):
    """ρ with p = ρ0 g depth in the Tait EOS (depth below the column top, clipped at 0)."""
    d = np.clip(np.asarray(depth_m, float), 0.0, None)
    return cfg.rho0_kg_m3 * (1.0 + cfg.rho0_kg_m3 * cfg.gravity_m_per_s2 * d / cfg.tait_B_Pa) ** (1.0 / cfg.tait_gamma)


# ---------------------------------------------------------------------- particles
def particles(cfg: DamBreakConfig) -> dict:
    """The water and wall particles shared by both codes: positions [m] (cell-centred lattice,
    integer indices times dx), densities [kg/m³].  Walls: ``wall_layers`` rows outside the tank
    (x < 0, y < 0, x > tank length), up to the wall height."""
    dx, nw = cfg.dx_m, cfg.wall_layers
    na, nh, nl, nt = cfg.counts()
    i, j = np.meshgrid(np.arange(na), np.arange(nh), indexing="ij")
    xf = (np.stack([i.ravel(), j.ravel()], axis=1) + 0.5) * dx
    if cfg.jitter > 0:
        rng = np.random.default_rng(cfg.seed)
        xf = xf + rng.uniform(-cfg.jitter, cfg.jitter, xf.shape) * dx
    i, j = np.meshgrid(np.arange(-nw, nl + nw), np.arange(-nw, nt), indexing="ij")
    i, j = i.ravel(), j.ravel()
    keep = (i < 0) | (i >= nl) | (j < 0)
    xw = (np.stack([i[keep], j[keep]], axis=1) + 0.5) * dx
    H = cfg.column_height_m
    if cfg.hydrostatic_init:
        rf = hydrostatic_density(H - xf[:, 1], cfg)
        beside = xw[:, 0] < cfg.column_width_m          # left wall and the floor under the column
        rw = np.where(beside, hydrostatic_density(H - xw[:, 1], cfg), cfg.rho0_kg_m3)
    else:
        rf = np.full(len(xf), cfg.rho0_kg_m3)
        rw = np.full(len(xw), cfg.rho0_kg_m3)
    return dict(x_fluid=xf, x_wall=xw, rho_fluid=rf, rho_wall=rw)


def front_position_m(x_fluid, cfg: DamBreakConfig) -> float:
    """Surge front: the largest x of the water particles + dx/2 (x_front(0) = a)."""
    return float(np.max(x_fluid[:, 0])) + 0.5 * cfg.dx_m


def column_height_m(x_fluid, cfg: DamBreakConfig) -> float:
    """Residual column height at the left wall [m]: the strip x < ``wall_band_dx`` dx is cut into
    rows one dx high; the height is the top of the highest row reached from the floor through rows
    that each hold at least 2 water particles (h(0) = column height).  A film one particle thick
    that clings to the wall above the column (dynamic-boundary adhesion, the same in both codes:
    the wall particles' density drops below ρ0, their Tait pressure turns negative) is thereby
    not counted; :func:`wall_film_top_m` gives the top of that film."""
    dx = cfg.dx_m
    y = x_fluid[x_fluid[:, 0] < cfg.wall_band_dx * dx, 1]
    if y.size == 0:
        return 0.0
    rows = np.bincount(np.clip(np.floor(y / dx).astype(int), 0, None))
    full = rows >= 2
    k = int(np.argmin(full)) if not full.all() else len(full)
    return k * dx


def wall_film_top_m(x_fluid, cfg: DamBreakConfig) -> float:
    """Largest y of the water particles within ``wall_band_dx`` dx of the left wall, + dx/2 [m]."""
    near = x_fluid[:, 0] < cfg.wall_band_dx * cfg.dx_m
    return float(np.max(x_fluid[near, 1])) + 0.5 * cfg.dx_m if np.any(near) else 0.0


# ---------------------------------------------------------------------- our solver
def build(cfg: DamBreakConfig):
    """A ready :class:`sph_ext.Simulation` (built, densities set, first rates evaluated) and the
    particle dict of :func:`particles`."""
    import sph_ext as sx
    from sph_ext import materials as M

    p = particles(cfg)
    lo, hi = cfg.domain()
    sim = sx.Simulation(
        2, kernel=cfg.kernel, av_alpha=cfg.av_alpha, av_beta=cfg.av_beta, av_eta2=cfg.av_eta2,
        dt_fixed=cfg.dt_s, cfl=0.3, gravity=[0.0, -cfg.gravity_m_per_s2, 0.0],
        domain_check=True, domain_lo=[lo[0], lo[1], 0.0], domain_hi=[hi[0], hi[1], 0.0],
        neighbor_skin=cfg.neighbor_skin)
    strength = M.newtonian(cfg.viscosity_Pa_s) if cfg.viscosity_Pa_s > 0 else M.fluid()
    water = sim.add_material(M.material(M.tait_eos(cfg.rho0_kg_m3, cfg.sound_speed_m_per_s, cfg.tait_gamma), strength))
    dx = cfg.dx_m
    sim.add_block(p["x_fluid"], water, dx, h_over_dx=cfg.h_over_dx, body=0)
    sim.add_block(p["x_wall"], water, dx, h_over_dx=cfg.h_over_dx, body=0, fixed=1)
    s = sim.build()                      # mass = ρ0 dx² for every particle
    s.rho[:] = np.concatenate([p["rho_fluid"], p["rho_wall"]])
    s.initialize()                       # rates at the (hydrostatic) initial densities
    return sim, p


def run(cfg: DamBreakConfig, outdir, progress=None) -> dict:
    """Run the dam break on our solver; writes ``history.csv``, ``scene_metrics.json`` (and VTU
    frames) under ``outdir``; returns the history arrays, the final water state and metrics."""
    import time

    from sph_scenes import run_recorded

    outdir = Path(outdir)
    sim, p = build(cfg)
    s = sim.solver
    nf = len(p["x_fluid"])
    mass = np.array(s.mass[:nf])

    def record():
        x = np.array(s.x[:nf])
        rho = np.array(s.rho[:nf])
        v = np.array(s.v[:nf])
        return dict(step=int(s.steps), time_s=float(s.time), x_front_m=front_position_m(x, cfg),
                    column_height_m=column_height_m(x, cfg), wall_film_top_m=wall_film_top_m(x, cfg),
                    fluid_volume_m2=float(np.sum(mass / rho)),
                    rho_min_kg_m3=float(rho.min()), rho_max_kg_m3=float(rho.max()),
                    kinetic_J_per_m=float(0.5 * np.sum(mass[:, None] * v * v)))

    t_stop = (cfg.n_steps - 0.5) * cfg.dt_s
    wall0 = time.perf_counter()
    hist, wall, n_frames = run_recorded(sim, s, t_stop, cfg.record_every, cfg.frames, outdir, record, progress)
    wall_total = time.perf_counter() - wall0
    H = {k: np.array([r[k] for r in hist]) for k in hist[0]}
    x1 = np.array(s.x[:nf])
    metrics = dict(
        n_fluid=nf, n_wall=int(s.n - nf), n_particles=int(s.n), steps=int(s.steps), dt_s=cfg.dt_s,
        t_end_s=float(s.time), engine_wall_s=wall, wall_s=wall_total,
        particle_steps_per_s=s.n * s.steps / max(wall, 1e-9),
        neighbours_listed_per_particle=s.n_pairs / s.n,
        x_front_final_m=float(H["x_front_m"][-1]), column_height_final_m=float(H["column_height_m"][-1]),
        fluid_volume_rel_change_max=float(np.max(np.abs(H["fluid_volume_m2"] / H["fluid_volume_m2"][0] - 1.0))),
        rho_min_kg_m3=float(H["rho_min_kg_m3"].min()), rho_max_kg_m3=float(H["rho_max_kg_m3"].max()),
        vtu_frames=n_frames,
        reference=reference_table(H["time_s"], H["x_front_m"], cfg),
    )
    (outdir / "scene_metrics.json").write_text(json.dumps(metrics, indent=1, default=float))
    return dict(history=H, x_fluid=x1, v_fluid=np.array(s.v[:nf]), rho_fluid=np.array(s.rho[:nf]),
                mass_fluid=mass, metrics=metrics)


def reference_table(t_s, x_front_m, cfg: DamBreakConfig) -> list[dict]:
    """Z of a run at Martin & Moyce's T points (linear interpolation, within the run only) next to
    the experiment and the Ritter bound (Z = 1 + 2T for any n, with T = n t √(g/a))."""
    T = nondim_time(t_s, cfg)
    Z = np.asarray(x_front_m) / cfg.column_width_m
    rows = []
    for Tm, Zm in zip(MM1952_FRONT_T, MM1952_FRONT_Z):
        if Tm > T[-1]:
            break
        rows.append(dict(T=Tm, Z_run=float(np.interp(Tm, T, Z)), Z_martin_moyce=Zm, Z_ritter=1.0 + 2.0 * Tm))
    return rows


if __name__ == "__main__":  # pragma: no cover - manual run
    import sys

    out = sys.argv[1] if len(sys.argv) > 1 else "results/dambreak"
    m = run(DamBreakConfig(), out)["metrics"]
    print(json.dumps({k: v for k, v in m.items() if k != "reference"}, indent=1, default=float))
    for r in m["reference"]:
        print(f"T {r['T']:.2f}: Z = {r['Z_run']:.3f} (Martin & Moyce {r['Z_martin_moyce']:.2f}, Ritter {r['Z_ritter']:.2f})")
