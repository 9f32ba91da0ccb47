"""Speed against accuracy of the 2D indentation model (SPEC §3, issue 5 item 3).

One quasi-static indentation (ball radius 50 µm to 20 µm depth at 1 m/s, the
calibrated material) at several fidelities, each a legitimate reduction:

* ``reference``  the full SPEC domain (1028 µm wide, 200 µm top coat on 800 µm
  of substrate), 5 µm particles, density scaling x10;
* ``r10``        particles of twice the radius (4x fewer, time step x2);
* ``mass100``    density scaling x100 instead of x10 (time step x3.2);
* ``window``     a 400 µm wide window with 100 µm of substrate (the contact
  radius sqrt(2 R d) is 45 µm; the far field is cut away);
* ``window-r10`` the window with 10 µm particles (the cheapest);
* ``window-r2.5`` the window with 2.5 µm particles: the refinement the full
  domain cannot afford here (about 4 h on one core), measured against
  ``window`` to bound the discretisation error of the reference.

Compared, against the first run: the indentation force per unit model
thickness at the deepest point (a 2D model of spheres is one particle, 2R,
thick, so forces compare per metre), the cracked and densified areas, the crack
depth and the damage mode.  The chart of wall time against change is what the
quick fidelity of ``make demo`` is chosen from, and the table below it says
what each reduction costs in accuracy.
"""
from __future__ import annotations

from dataclasses import dataclass

from tbcrun import Config, ConfigError, RunSpec, Study, param
from tbcrun.config import replace
from yade_scripts.indentation import IndentationConfig

FIDELITIES = ("reference", "r10", "mass100", "window", "window-r10", "window-r2.5")


@dataclass(frozen=True)
class IndentationFidelityConfig(Config):
    reference: IndentationConfig = param(IndentationConfig(
        radius_m=5e-6, mass_scale=10.0, indenter_radius_m=50e-6, max_depth_m=20e-6))
    window_width_m: float = param(400e-6, unit="m", doc="width of the window reductions", gt=0.0)
    window_substrate_m: float = param(100e-6, unit="m",
                                      doc="substrate thickness of the window reductions", gt=0.0)
    fidelities: tuple[str, ...] = param(FIDELITIES, doc="runs, the first is the reference")

    def validate(self) -> None:
        bad = [f for f in self.fidelities if f not in FIDELITIES]
        if bad:
            raise ConfigError(f"IndentationFidelityConfig.fidelities: unknown {bad}; "
                              f"allowed {FIDELITIES}")


def variant(cfg: IndentationFidelityConfig, name: str) -> IndentationConfig:
    ref = cfg.reference
    win = replace(ref, width_m=cfg.window_width_m, substrate_thickness_m=cfg.window_substrate_m)
    return {
        "reference": ref,
        "r10": replace(ref, radius_m=2 * ref.radius_m),
        "mass100": replace(ref, mass_scale=10 * ref.mass_scale),
        "window": win,
        "window-r10": replace(win, radius_m=2 * ref.radius_m),
        "window-r2.5": replace(win, radius_m=0.5 * ref.radius_m),
    }[name]


def design(cfg: IndentationFidelityConfig) -> list[RunSpec]:
    return [RunSpec(name, variant(cfg, name), seed=cfg.reference.packing_seed)
            for name in cfg.fidelities]


def execute(run_cfg: IndentationConfig, ctx) -> dict:
    from studies.ch7_indentation import execute as indent

    m = indent(run_cfg, ctx)
    m["force_per_thickness_N_per_m"] = m["max_force_N"] / (2.0 * run_cfg.radius_m)
    m["radius_m"] = run_cfg.radius_m
    return m


QUANTITIES = {
    "force/thickness": lambda m: m["force_per_thickness_N_per_m"],
    "cracked area": lambda m: m["cracked_area_m2"],
    "densified area": lambda m: m["densified_area_m2"],
    "crack depth": lambda m: m["max_crack_depth_m"],
}


def report(cfg: IndentationFidelityConfig, outcomes, page) -> None:
    from studies._speed_accuracy import chart, relative_changes

    changes = relative_changes(outcomes, QUANTITIES)
    rows = []
    for o, c in zip(outcomes, changes):
        m = o.metrics
        rows.append([o.spec.name, m["radius_m"] * 1e6, m["n_particles"], m["steps"],
                     m["engine_wall_s"], m["engine_cpu_s"], m["force_per_thickness_N_per_m"] / 1e3,
                     100 * c["change"]["force/thickness"], m["cracked_area_m2"] * 1e12,
                     m["densified_area_m2"] * 1e12, m["max_crack_depth_m"] * 1e6,
                     m["delaminated_length_m"] * 1e6, m["mode"]])
    page.table(f"Against the reference run '{outcomes[0].spec.name}'",
               ["run", "particle radius (µm)", "particles", "steps", "wall (s)", "CPU (s)",
                "force/thickness at max depth (kN/m)", "force change (%)",
                "cracked area (µm²)", "densified area (µm²)", "crack depth (µm)",
                "delaminated (µm)", "mode"], rows, csv_name="fidelity.csv")
    chart(page, changes, "speed_accuracy", "Wall time against the change of each result "
          "(relative to the reference run), one point per reduction and result.")
    chart(page, changes, "cost_accuracy", "Particles x time steps (the cost of a run, "
          "independent of the machine's load) against the change of each result.",
          x="particle_steps")
    chart(page, changes, "particles_accuracy", "Particle count against the change of each "
          "result.", x="particles")
    _size_series(outcomes, page)
    page.metrics["fidelity"] = {c["name"]: {"wall_s": c["wall_s"], "particles": c["particles"],
                                            "particle_steps": c["particle_steps"],
                                            **{f"{k}_change": v for k, v in c["change"].items()}}
                                for c in changes}


def _size_series(outcomes, page) -> None:
    """The window runs at three particle sizes: is the force converging as R halves?"""
    runs = sorted((o for o in outcomes if o.spec.name.startswith("window")),
                  key=lambda o: -o.metrics["radius_m"])
    if len(runs) < 2:
        return
    f = [o.metrics["force_per_thickness_N_per_m"] for o in runs]
    steps = [100 * (b / a - 1) for a, b in zip(f, f[1:])]
    page.table("Particle-size series in the window (each row against the coarser one above it)",
               ["run", "particle radius (µm)", "particles", "force/thickness (kN/m)",
                "change (%)", "cracked area (µm²)"],
               [[o.spec.name, o.metrics["radius_m"] * 1e6, o.metrics["n_particles"], v / 1e3,
                 "" if k == 0 else steps[k - 1], o.metrics["cracked_area_m2"] * 1e12]
                for k, (o, v) in enumerate(zip(runs, f))], csv_name="size_series.csv")
    if len(steps) >= 2:
        trend = ("shrinks: the force converges as the particles get finer" if
                 abs(steps[-1]) < abs(steps[-2]) else
                 "does not shrink: the force is not converged in particle size, and the "
                 "finest affordable model sets it only to within the last change")
        page.text(f"Halving the particle radius changed the force per unit thickness by "
                  f"{', then '.join(f'{c:+.0f} %' for c in steps)}; the change {trend}.")
    page.metrics["size_series_force_changes_percent"] = steps


STUDY = Study(
    name="ch7-fidelity",
    title="2D indentation: speed against accuracy of the model reductions",
    config_cls=IndentationFidelityConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"reference": {"width_m": 300e-6, "top_coat_thickness_m": 100e-6,
                         "substrate_thickness_m": 50e-6, "radius_m": 5e-6, "params": "",
                         "indenter_radius_m": 50e-6, "max_depth_m": 10e-6,
                         "mass_scale": 30.0, "samples": 50},
           "window_width_m": 200e-6, "window_substrate_m": 25e-6,
           "fidelities": ("reference", "r10", "window")},
    description=__doc__,
)
