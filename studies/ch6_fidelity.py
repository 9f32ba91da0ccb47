"""Speed against accuracy of the DEM cutting model (SPEC §2, issue 4 item 3).

One cut (depth and speed of the reference case) at several fidelities, each a
legitimate reduction of the full 8 x 6-column, 5 µm-particle model:

* ``slab``    one column wide (ny = 1): the free side faces replace neighbours;
* ``short``   fewer columns along the cut (nx) and a shorter stroke;
* ``coarse``  larger particles (radius x1.5: 3.4 x fewer particles; the packing of a
  column only 3.3 diameters wide jams earlier, so its solid fraction is 0.48);
* ``massN``   density scaling by N (time step x sqrt N; inertia of the chips x N).

For each: wall time, and the change it makes to the mean and peak cutting
force, the chip statistics and the failure mode, against the most faithful run
of the set (the first in the list).  The chart of wall time against error is
what the quick fidelity of ``make demo`` is chosen from.
"""
from __future__ import annotations

from dataclasses import dataclass

from tbcrun import Config, RunSpec, Study, param
from tbcrun.config import replace
from yade_scripts.cutting import CuttingConfig

FIDELITIES = ("reference", "slab", "short", "coarse", "mass10", "mass100")


@dataclass(frozen=True)
class FidelityConfig(Config):
    reference: CuttingConfig = param(CuttingConfig(nx=4, ny=6, travel_m=120e-6))
    fidelities: tuple[str, ...] = param(FIDELITIES, doc="runs, the first is the reference",
                                        choices=None)

    def validate(self) -> None:
        bad = [f for f in self.fidelities if f not in FIDELITIES]
        if bad:
            from tbcrun import ConfigError

            raise ConfigError(f"FidelityConfig.fidelities: unknown {bad}; allowed {FIDELITIES}")


def variant(ref: CuttingConfig, name: str) -> CuttingConfig:
    if name == "reference":
        return ref
    if name == "slab":
        return replace(ref, ny=1)
    if name == "short":
        return replace(ref, nx=max(1, ref.nx // 2), travel_m=ref.travel_m / 2)
    if name == "coarse":
        # 7.5 µm spheres are only 3.3 diameters across a 50 µm column: the packing jams
        # below 0.55, so the coarse model is also a little looser (part of the reduction)
        return replace(ref, radius_m=1.5 * ref.radius_m, fixed_layer_m=1.5 * ref.fixed_layer_m,
                       solid_fraction=min(ref.solid_fraction, 0.48))
    if name.startswith("mass"):
        return replace(ref, mass_scale=ref.mass_scale * float(name[4:]))
    raise ValueError(name)


def design(cfg: FidelityConfig) -> list[RunSpec]:
    return [RunSpec(name, variant(cfg.reference, name), seed=cfg.reference.packing_seed)
            for name in cfg.fidelities]


def execute(run_cfg: CuttingConfig, ctx) -> dict:
    from studies.ch6_cutting import execute as cut

    return cut(run_cfg, ctx)


def report(cfg: FidelityConfig, outcomes, page) -> None:
    from studies._speed_accuracy import chart, relative_changes

    ref = outcomes[0].metrics
    changes = relative_changes(outcomes, {
        "mean F_x": lambda m: m["mean_force_x_N_per_m"],
        "peak F_x": lambda m: m["peak_force_x_N_per_m"]})
    rows = []
    for o, c in zip(outcomes, changes):
        m = o.metrics
        d_chunk = m["chips"]["chunk_mass_share"] - ref["chips"]["chunk_mass_share"]
        rows.append([o.spec.name, m["n_particles"], m["engine_wall_s"],
                     100 * c["change"]["mean F_x"], 100 * c["change"]["peak F_x"],
                     m["chips"]["n_chips"], 100 * d_chunk, m["failure_mode"]])
    page.table(f"Against the reference run '{outcomes[0].spec.name}' (forces compared per unit "
               "width)", ["run", "particles", "wall (s)", "mean F_x error (%)",
                                           "peak F_x error (%)", "chips",
                                           "Δ chunk mass share (points)", "mode"], rows,
               csv_name="fidelity.csv")
    chart(page, changes, "speed_accuracy", "Speed against accuracy of the cutting model's "
          "reductions.")
    page.metrics["fidelity"] = {c["name"]: {"wall_s": c["wall_s"],
                                            "mean_force_error": c["change"]["mean F_x"],
                                            "peak_force_error": c["change"]["peak F_x"]}
                                for c in changes}


def _per_width(metrics: dict, cfg: CuttingConfig) -> dict:
    """Forces per unit width so that runs of different widths compare."""
    w = cfg.ny * cfg.column_width_m
    out = dict(metrics)
    for k in ("mean_force_x", "peak_force_x"):
        out[f"{k}_N_per_m"] = metrics[f"{k}_N"] / w
    return out


def _normalised_execute(run_cfg: CuttingConfig, ctx) -> dict:
    return _per_width(execute(run_cfg, ctx), run_cfg)


STUDY = Study(
    name="ch6-fidelity",
    title="DEM cutting: speed against accuracy of the model reductions",
    config_cls=FidelityConfig,
    design=design,
    execute=_normalised_execute,
    report=report,
    quick={"reference": {"nx": 3, "ny": 1, "height_m": 60e-6, "depth_m": 15e-6,
                         "travel_m": 30e-6, "params": "", "solid_fraction": 0.52,
                         "mass_scale": 10.0, "vtk_every_m": 0.0},
           "fidelities": ("reference", "short", "mass10")},
    description=__doc__,
)
