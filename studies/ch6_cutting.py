"""DEM cutting of the columnar EB-PVD coating (SPEC §2) on YADE.

Design matrix: depth of cut 5, 25, 75 µm at 2 m/s and cutting speed 2, 4, 8 m/s
at 25 µm (five distinct runs).  Per run: tool forces F_x(t), F_z(t), broken bonds
(tensile, shear) against time, cutting energy (∫F_x dx) against travel, chips
(connected clusters of still-bonded particles no longer connected to the fixed
base) with their size distribution and the fine/chunk split of the removed
mass, the dominant period of the force fluctuations beside column width /
speed, the failure mode (rule in :func:`yade_scripts.cutting.failure_mode`) and
ParaView files.  Beside them: the Liu analytic cutting force and the Griffith
critical depth d_c.

The quick fidelity is a 3 x 1-column, 60 µm thick slab of the calibrated material
(``params="tbc"``, so its tensile/shear split and failure modes are the coating's)
with density scaling x100 (time step x10) and depths scaled to its thickness: a
pipeline check that runs in minutes, not the SPEC result.

Measured on the production candidate (2026-12-18, Intel Xeon VM, d5um-v2 and d25um-v2 of the
full matrix, 144,971 steps, 21 min each on a shared machine): with ``interface="none"`` the
cut is not yet a cut.  The first push snaps the leading column at its root (a 50 µm column
150 µm tall, loaded at its top by 0.17-0.30 N, sees a root bending stress of order 1 GPa
against T = 22 MPa) and the row falls like dominoes: after 200 µm of travel all 8 columns
are chips (353-381 of each column's ~385 particles), the tool touches nothing after the
first 50 µm (mean F_x 5e-6 N at 25 µm, 0 at 5 µm), and the broken bonds (1,219 tensile,
414 shear at 25 µm) are those of the 50 µm runs of ch6-fidelity.

So the production scene bonds the columns to each other (``interface="weak"``) at a tenth of
the column bonds' strength (``interface_factor=0.1``, stiffness unchanged): EB-PVD columns
touch along intercolumnar gaps bridged in places, far weaker than the columns, and without
such bridges each column is a free cantilever.  (The calibration targets are the coating's,
gaps included, so the columns carry the calibrated strength; ch7 tries stronger columns.)  On
one packing (50 µm past contact) the factor 0.1 and 0.5 gave
the same forces (peak F_x 0.586 / 0.582 N, mean 0.034 / 0.031 N) and differed in broken
bonds (2,162 / 3,556 tensile, 2,551 / 2,472 shear), against 0.168 N peak and 0.0098 N mean
without lateral bonds: once the row holds together the force is set by the cut, not by the
bridges.  The factor is a modelling input the SPEC does not fix; ``interface_factor``
moves it.

Over 100 µm past contact (2026-12-18, packing 0) the lateral bonds at 0.1 do not stop the
row from going: the walled slab peaks at 0.586 N and then every column comes off its root
(2,970 of 3,078 particles removed by 36 µm of travel, F_x = 0 after), and the full 8 x 6
model does the same per unit width (ch6-fidelity's page).  The SPEC leaves the coating's
leading face free, so the layer ahead of the tool is held only by its base.  Supporting that
face (``CuttingConfig.end_wall``: the coating goes on beyond the modelled 400 µm) raises the
first peak 6.5-fold, to 3.75 N with the lateral bonds at 0.1 and 3.97 N with the columns
fully bonded (75-79 kN/m; F_x / (width x depth) = 3.0-3.2 GPa, the hardness H = 3.3 GPa), and
the layer then shatters: 520 and 516 chips, 2,240 and 1,119 particles removed, F_x = 0 after
25 µm of travel.  At 5 µm the same holds: 0.437 N free (2,980 particles removed, F_x = 0
after 36 µm), 1.27 N supported (218 chips, 1,239 particles, F_x = 0 after 20 µm).  Neither
is a steady cut, and the supported layer does not shatter from the impact: at 1 m/s (rho c v =
15 MPa, below T) it peaks at 3.75 N and at 0.5 m/s at 4.01 N, as at 2 m/s (31 MPa), the breaks growing with the force
(1,222 at 1.1 N, 6,703 at 3.75 N).  The row fails as a structure: the supported row carries
the push to the wall through its section, 3.75-3.97 N / (150 x 50 µm) = 500-530 MPa, the
UCS (510 MPa); the free row gives way at its roots.  A local damping of 0.2 in place of 0.05
(3.82 N, 381 chips) and a layer twice as long (16 columns: 2.66 N, 12,486 tensile breaks,
3,733 of 6,173 particles removed) change neither.  Both depths are 7 and 36 x the
Griffith d_c = 0.70 µm; what
makes a chip form ahead of the tool before the row fails as a whole is the open question of
the next step (the coating's strength ratio UCS/T = 23 puts the crushing stress under the tool,
about H, far above what the layer carries in bending, shear or compression).  Fragments
leave the shattering layer at up to 370 m/s at the same physical time whether dt is 1.2 or
0.6 sqrt(m/Σk), so the blow-up guard judges a fast particle by the energy the tool has put
in (:func:`yade_scripts.cutting.check_energy`), not by the tool speed.

The production matrix, measured 2026-12-24 (2-core AVX2-only AMD EPYC, family 25 model 1; the
row of 8 columns periodic across y, 3,056-3,078 particles, calibrated material, lateral bonds at
0.1, 200 µm past contact, dt = 1.2 sqrt(m/Σk), packing 0, and packings 1 and 3 at 25 µm / 2 m/s;
`benchmarks/study_times.py ch6 --full --keep`, 7 runs, 8,301 s wall on 2 workers, beside
other jobs for most of it: the 3 h goal is met; study_times-20261224T151903Z.json):

======================  ===========  =============  ============  ============  ============
per 50 µm row           5 µm, 2 m/s  25 µm, 2 m/s   75 µm, 2 m/s  25 µm, 4 m/s  25 µm, 8 m/s
======================  ===========  =============  ============  ============  ============
first peak F_x (N)      0.482        0.647 ± 0.035  0.936         0.837         1.213
Liu F_x (N)             0.066        0.330          0.989         0.330         0.330
cutting energy (µJ)     1.59         2.62 ± 0.45    4.61          2.83          7.10
tensile breaks          2,363        3,288 ± 236    3,662         4,143         6,627
shear breaks            3,401        4,033 ± 161    4,978         4,534         4,943
 of them on y faces     843 / 1,287  722 / 1,392    439 / 1,526   520 / 1,504   479 / 1,656
chips                   13           83 ± 58        210           19            83
removed mass (1e-9 kg)  9.12         9.07 ± 0.12    7.81          7.69          9.08
chunk mass share        0.999        0.969 ± 0.023  0.914         0.999         0.979
failure mode            brittle      3 brittle      brittle       brittle       brittle
engine wall (s)         2,616        2,486-3,178    2,629         2,058         550
======================  ===========  =============  ============  ============  ============

(25 µm at 2 m/s: mean ± sd over packings 0, 1, 3.)  At every point the first push takes the
layer off its base in chunks (91-100 % of the removed mass), so the first peak is the cutting
force of this scene, and the steady-window mean F_x (0 to 3 mN) is the debris left in the tool's
path; its dominant period (5-47 µs) is that of debris contacts, not of the columns (column width /
speed 25, 12.5, 6.25 µs).  The first peak grows with depth far less than Liu's force (x 1.9 from
5 to 75 µm, Liu x 15: 7.3 x Liu at 5 µm, 0.95 x at 75 µm), and with speed far beyond the scatter
(+29 % at 4 m/s, +87 % at 8 m/s against the 2 m/s mean, 5 and 16 sd), as the layer's inertia
would make it; tensile breaks grow with speed too (+26 %, +102 %; 3.6 and 14 sd).  All depths,
7-107 x the Griffith d_c = 0.70 µm, are brittle by the rule, which supports the fracture map's
brittle bound (2 d_c) and cannot test its ductile or mixed bounds: no depth of the SPEC matrix
lies below 2 d_c.  Against the walled row of the earlier matrix (Zen 5 EPYC, the same points):
the same first peak at 25 µm (0.625 ± 0.055 N there), a scatter of the tensile breaks a quarter
of the walls' (236 against 972), and the y faces' shear breaks on top (the walls have none).
What this row leaves out (ch6-fidelity, 100 µm past contact, 3 packings each): against the
full 8 x 6 block it gives 30 % fewer tensile breaks in the columns and 26 % less cutting energy;
against the same six rows periodic across y (the block less its free side faces) it is inside
the band on every quantity but the steady-window means of the debris (first peak -4 %, tensile
breaks +3 %, shear -4 %, energy +5 %).  The free sides are the difference: the block breaks 28 %
more bonds in tension (41 % in the columns) and takes 41 % more energy per width than its
periodic rows.  The figures here are those of the inside of a wide cut.

Long runs checkpoint themselves (:mod:`yade_scripts.checkpoint`): every
``TBC_CHECKPOINT_EVERY_S`` seconds of wall time (default 300; 0: never) the scene and
the loop's state are saved in the run folder, and a study started again after a kill
resumes each interrupted run from its newest checkpoint (refusing one of another
configuration).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tbcrun import Config, ConfigError, RunSpec, Study, param
from tbcrun.config import replace
from yade_scripts.cutting import CuttingConfig


# The production fidelity: one row of 8 columns periodic across y (its +y face bonded to its
# own -y face's image by the interface bonds, as the full model's rows are bonded to each other),
# the calibrated material, no density scaling, the measured step (DT_SAFETY_MAX).  Why this
# reduction, and what it leaves out against the full 8 x 6 model: the module docstring and
# studies/ch6_fidelity.py, which hold the measured verdicts.  LAMMPS runs it too
# (engine="lammps": its box periodic in y, the same bonds across the period, the tool's spheres
# tiling it); the crosscheck study compares the two engines on it.
PRODUCTION_SCENE = CuttingConfig(ny=1, periodic_y=True, mass_scale=1.0, interface="weak",
                                 interface_factor=0.1)


@dataclass(frozen=True)
class CuttingStudyConfig(Config):
    scene: CuttingConfig = param(PRODUCTION_SCENE)
    depths_m: tuple[float, ...] = param((5e-6, 25e-6, 75e-6), unit="m",
                                        doc="depths of the depth series", gt=0.0)
    depth_series_speed_m_per_s: float = param(2.0, unit="m/s", doc="speed of the depth series",
                                              gt=0.0)
    speeds_m_per_s: tuple[float, ...] = param((2.0, 4.0, 8.0), unit="m/s",
                                              doc="speeds of the speed series", gt=0.0)
    speed_series_depth_m: float = param(25e-6, unit="m", doc="depth of the speed series",
                                        gt=0.0)
    hardness_Pa: float = param(3.3e9, unit="Pa", doc="hardness H for d_c", gt=0.0)
    toughness_Pa_sqrt_m: float = param(2.05e6, unit="Pa m^0.5", doc="K_c for d_c", gt=0.0)
    young_Pa: float = param(40e9, unit="Pa", doc="coating Young's modulus for d_c", gt=0.0)
    # seed 2 does not pack at the solid fraction 0.55 (column (7, 0): overlap 0.0052 of R
    # against the packer's 0.005), so the scatter runs take seeds 1 and 3
    scatter_packings: tuple[int, ...] = param((1, 3), doc="further packing seeds run at the point "
                                              "the depth and speed series share (25 µm, 2 m/s), "
                                              "for the scatter that the speed and depth effects "
                                              "are judged by", ge=0)

    def validate(self) -> None:
        if self.scene.packing_seed in self.scatter_packings:
            raise ConfigError(f"CuttingStudyConfig.scatter_packings = {self.scatter_packings}: "
                              f"must not repeat the scene's packing_seed {self.scene.packing_seed}")


def _name(depth_m: float, speed: float, seed: int | None = None) -> str:
    return f"d{depth_m * 1e6:g}um-v{speed:g}" + (f"-p{seed}" if seed is not None else "")


def _cost(depth_m: float, speed: float) -> float:
    """Steps of a run against one at 2 m/s (the stroke is the same, dt too)."""
    return 2.0 / speed


def design(cfg: CuttingStudyConfig) -> list[RunSpec]:
    points = [(d, cfg.depth_series_speed_m_per_s) for d in cfg.depths_m]
    points += [(cfg.speed_series_depth_m, v) for v in cfg.speeds_m_per_s]
    seen, runs = set(), []
    for d, v in points:
        if (d, v) in seen:
            continue
        seen.add((d, v))
        runs.append(RunSpec(_name(d, v), replace(cfg.scene, depth_m=d, speed_m_per_s=v),
                            seed=cfg.scene.packing_seed, cost=_cost(d, v)))
    d, v = cfg.speed_series_depth_m, cfg.depth_series_speed_m_per_s
    for seed in cfg.scatter_packings:
        runs.append(RunSpec(_name(d, v, seed), replace(cfg.scene, depth_m=d, speed_m_per_s=v,
                                                       packing_seed=seed),
                            seed=seed, cost=_cost(d, v)))
    return runs


def execute(run_cfg: CuttingConfig, ctx) -> dict:
    from tbc_analysis.post.signal import dominant_period
    from yade_scripts import checkpoint
    from yade_scripts.cutting import failure_mode, run
    from tbcrun.config import to_dict

    # a long run saves its state every TBC_CHECKPOINT_EVERY_S (default 300 s) of wall time
    # and, when the study is started again after a kill, resumes from the newest
    # checkpoint of this configuration (the interrupted attempt's folder is archived)
    if run_cfg.engine == "lammps":   # the deck of lammps_inputs/bpm_cutting.py, MPI ranks
        from lammps_inputs.bpm_cutting import cut

        out = cut(run_cfg, ctx.outdir, log=ctx.log)
    else:
        out = run(run_cfg, ctx.outdir, progress=ctx.progress,
                  checkpoint_every_s=checkpoint.every_s_from_env(),
                  resume_from=ctx.checkpoint_candidates(), log=ctx.log)
        checkpoint.discard(ctx.outdir)   # the finished run's files supersede it
    np.savez_compressed(ctx.outdir / "history.npz",
                        **{k: out[k] for k in ("t_s", "travel_m", "force_x_N", "force_z_N",
                                               "tensile", "shear")})
    x, fx = out["travel_m"], out["force_x_N"]
    energy = np.concatenate([[0.0], np.cumsum(0.5 * (fx[1:] + fx[:-1]) * np.diff(x))])
    np.save(ctx.outdir / "energy_J.npy", energy)
    steady = x > out["first_contact_travel_m"] + 0.25 * run_cfg.travel_m
    try:
        # the samples are uniform in travel except the last, a partial interval where the
        # stroke ends: resample the window onto a uniform grid of the same count
        t_w = out["t_s"][steady]
        t_u = np.linspace(t_w[0], t_w[-1], t_w.size) if t_w.size else t_w
        period = float(dominant_period(t_u, np.interp(t_u, t_w, fx[steady])))
    except ValueError as exc:  # too short a window, or no force at all (the tool in air)
        ctx.log(f"no dominant period: {exc}")
        period = float("nan")
    chips = out["chips"]
    broken = out["tensile"][-1] + out["shear"][-1]
    tensile_share = float(out["tensile"][-1] / broken) if broken else 0.0
    return {
        "depth_m": run_cfg.depth_m, "speed_m_per_s": run_cfg.speed_m_per_s,
        "n_particles": out["n_particles"], "bonds": out["bonds"],
        "bonds_intact_end": out["bonds_intact_end"],
        "bonds_per_particle": out["bonds_per_particle"], "dt_s": out["dt_s"],
        "steps": out["steps"], "engine_wall_s": out["engine_wall_s"],
        "dt_ratio_max": out["dt_ratio_max"], "work_in_J": out["work_in_J"],
        # the work summed every step: YADE only (LAMMPS's cut gives the sampled one)
        "work_step_J": out.get("work_step_J", float("nan")),
        "kinetic_max_J": out["kinetic_max_J"], "resumed_from_step": out["resumed_from_step"],
        "mean_force_x_N": float(fx[steady].mean()) if steady.any() else float("nan"),
        "peak_force_x_N": float(fx.max()),
        # the first peak: the largest F_x while the tool crosses its first column width
        "first_peak_force_x_N": float(fx[(x >= out["first_contact_travel_m"]) & (
            x <= out["first_contact_travel_m"] + run_cfg.column_width_m)].max(initial=0.0)),
        "mean_force_z_N": float(out["force_z_N"][steady].mean()) if steady.any() else float("nan"),
        "peak_force_z_N": float(np.abs(out["force_z_N"]).max()),
        "cutting_energy_J": float(energy[-1]),
        "broken_tensile": int(out["tensile"][-1]), "broken_shear": int(out["shear"][-1]),
        "tensile_share": tensile_share,
        "force_period_s": period, "column_period_s": run_cfg.column_period_s,
        "chips": chips, "failure_mode": failure_mode(chips["chunk_mass_share"], tensile_share),
        "material": to_dict(out["material"]),
        "uncalibrated": run_cfg.params == "",
        "engine": run_cfg.engine,
        # where the bonds broke (columns, x faces, y faces); CohFrict on YADE only
        **{k: out[k] for k in ("broken_by_site", "broken_by_row") if k in out},
    }


def report(cfg: CuttingStudyConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tbc_analysis.analytic import griffith_critical_depth, liu_cutting_force

    scene = cfg.scene
    d_c = float(griffith_critical_depth(cfg.young_Pa, cfg.hardness_Pa, cfg.toughness_Pa_sqrt_m))
    width = scene.ny * scene.column_width_m
    if scene.ny == 1 and scene.side_walls and scene.nx >= 8 and scene.mass_scale == 1.0:
        page.note("Reduced model: one row of columns between frictionless walls (mirror planes), "
                  "the production candidate; its equality with the full 8 x 6 model is judged by "
                  "the packing ensembles of ch6-fidelity (see its page), not assumed.  Measured "
                  "there (3 reference, 6 slab packings, 100 µm past contact): it gives the full "
                  "model's first peak, peak F_z, removed mass, chunk share, failure mode and "
                  "shear breaks in the columns, but 25 % fewer tensile breaks in the columns, "
                  "25 % less cutting energy, no "
                  "y faces between rows (the full model breaks 99.6 % of its y-face bonds, 37 per "
                  "µm of width, at the first push) and far smaller steady-window means, which "
                  "average the debris left in the tool's path after the layer has gone: read the "
                  "broken-bond totals and the mean forces below with that in mind.")
    if scene.ny == 1 and scene.periodic_y and scene.nx >= 8 and scene.mass_scale == 1.0:
        page.note("Reduced model: one row of columns periodic across y (its y faces bonded to "
                  "their images by the interface bonds), the production fidelity, judged against "
                  "the full 8 x 6 model by the packing ensembles of ch6-fidelity (see its page): "
                  "it gives the inside of a wide cut, and what it leaves out (the free side "
                  "faces' share of the breaks and energy) is under 'What this row leaves out' "
                  "above.")
    if scene.nx * scene.ny < 8 or scene.mass_scale > 1.0:
        page.note(f"Pipeline check: a {scene.nx} x {scene.ny}-column coating "
                  f"{scene.height_m * 1e6:g} µm thick with density scaling x{scene.mass_scale:g}, "
                  "not the SPEC §2 scene; its forces and modes show that every step of the "
                  "study runs, they are not the coating's production result.")
    if any(o.metrics.get("uncalibrated") for o in outcomes):
        page.note("These runs use the SPEC starting bond parameters (params = ''), not a "
                  "calibrated set: forces and failure modes are not yet the coating's.")
    page.text(f"Griffith critical depth d_c = ψ (E/H)(K_c/H)^2 = {d_c * 1e6:.3f} µm: every "
              "depth of the matrix is far above it, so the analytic picture predicts brittle "
              "removal throughout.")
    hist = {o.spec.name: np.load(o.folder.path / "history.npz") for o in outcomes}
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for k, o in enumerate(outcomes):
        h, col = hist[o.spec.name], f"C{k}"
        axes[0].plot(h["t_s"] * 1e6, h["force_x_N"], lw=0.7, color=col, label=o.spec.name)
        axes[1].plot(h["t_s"] * 1e6, h["force_z_N"], lw=0.7, color=col)
        axes[2].plot(h["t_s"] * 1e6, h["tensile"], "--", lw=0.8, color=col)
        axes[2].plot(h["t_s"] * 1e6, h["shear"], "-", lw=0.8, color=col)
    axes[0].set_ylabel("F_x on tool (N)")
    axes[1].set_ylabel("F_z on tool (N)")
    axes[2].set_ylabel("broken bonds\n(-- tensile, — shear)")
    axes[2].set_xlabel("time (µs)")
    axes[0].legend(fontsize=7)
    page.figure(fig, "forces_bonds", "Tool forces and broken bonds against time, every run.")
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for o in outcomes:
        h = hist[o.spec.name]
        a1.plot(h["travel_m"] * 1e6, np.load(o.folder.path / "energy_J.npy") * 1e6, label=o.spec.name)
        sizes = np.array(o.metrics["chips"]["sizes_particles"])
        if sizes.size:
            a2.hist(sizes, bins=np.logspace(0, np.log10(max(sizes.max(), 2)) + 0.1, 15),
                    histtype="step", label=o.spec.name)
    a1.set_xlabel("tool travel (µm)")
    a1.set_ylabel("cutting energy ∫F_x dx (µJ)")
    a2.set_xscale("log")
    a2.set_xlabel("chip size (particles)")
    a2.set_ylabel("chips")
    a1.legend(fontsize=7)
    page.figure(fig, "energy_chips", "Cutting energy against travel; chip size distributions.")
    plt.close(fig)
    rows = []
    for o in outcomes:
        m = o.metrics
        liu = float(liu_cutting_force(m["depth_m"], width))
        site = m.get("broken_by_site")
        where = ("; ".join(f"{k.replace('_', ' ')} {v['tensile']}/{v['shear']} of {v['bonds']}"
                           for k, v in site.items() if v["bonds"]) if site else "—")
        rows.append([o.spec.name, m["n_particles"], m["mean_force_x_N"], m["peak_force_x_N"], liu,
                     m["cutting_energy_J"], m["broken_tensile"], m["broken_shear"], where,
                     m["chips"]["n_chips"], m["chips"]["fine_mass_share"],
                     m["force_period_s"] * 1e6, m["column_period_s"] * 1e6, m["failure_mode"],
                     o.wall_time_s])
    page.table("Per run (steady stage: travel beyond a quarter of the stroke)",
               ["run", "particles", "mean F_x (N)", "peak F_x (N)", "Liu F_x (N)",
                "energy (J)", "tensile", "shear", "tensile/shear by site", "chips",
                "fine mass share",
                "force period (µs)", "column width/speed (µs)", "mode", "wall (s)"], rows,
               csv_name="runs.csv")
    _series_figures(cfg, outcomes, page, d_c, width)
    main = _main_runs(cfg, outcomes)
    modes = {o.metrics["depth_m"]: o.metrics["failure_mode"] for o in main
             if o.metrics["speed_m_per_s"] == cfg.depth_series_speed_m_per_s}
    ductile = [d for d, m in modes.items() if m == "ductile"]
    brittle = [d for d, m in modes.items() if m == "brittle"]
    band = {"ductile_limit_m": max(ductile) if ductile else None,
            "brittle_onset_m": min(brittle) if brittle else None}
    page.metrics.update({"d_c_m": d_c, "runs": {o.spec.name: o.metrics for o in outcomes},
                         "fracture_map_band": band})
    if band["ductile_limit_m"] and band["brittle_onset_m"]:
        import json

        (page.dir / "band.json").write_text(json.dumps(band))
        page.text("Transition depths for the fracture mechanism map written to band.json "
                  "(`make ch8` with `--set band_from=...`).")
    else:
        page.text("The depth series does not bracket a ductile and a brittle run, so no "
                  "mixed band is fed back to the fracture map (it keeps its default).")


def _main_runs(cfg: CuttingStudyConfig, outcomes) -> list:
    """The runs of the depth and speed series: the scene's own packing (the scatter runs at the
    shared point use other seeds)."""
    return [o for o in outcomes if o.spec.config.packing_seed == cfg.scene.packing_seed]


def _scatter(cfg: CuttingStudyConfig, outcomes) -> dict[str, tuple[float, float, int]]:
    """Mean, sample sd and count over the packings run at the shared point (25 µm, 2 m/s)."""
    from studies._ensembles import mean_sd

    pts = [o.metrics for o in outcomes
           if o.metrics["depth_m"] == cfg.speed_series_depth_m
           and o.metrics["speed_m_per_s"] == cfg.depth_series_speed_m_per_s]
    keys = ("first_peak_force_x_N", "mean_force_x_N", "peak_force_x_N", "mean_force_z_N",
            "broken_tensile", "broken_shear", "cutting_energy_J")
    out = {k: mean_sd([m.get(k) for m in pts]) for k in keys}
    out["n_chips"] = mean_sd([m["chips"]["n_chips"] for m in pts])
    out["chunk_mass_share"] = mean_sd([m["chips"]["chunk_mass_share"] for m in pts])
    return out


def _series_figures(cfg: CuttingStudyConfig, outcomes, page, d_c: float, width: float) -> None:
    """Against depth: first peak and mean F_x beside Liu, broken bonds and cutting energy; against
    speed: force, broken bonds and chips with the packings' scatter, the force period beside
    column width / speed; the failure mode of every depth beside the fracture map's band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tbc_analysis.analytic import liu_cutting_force
    from tbc_analysis.fracture_map import MixedBand, classify

    main = [o.metrics for o in _main_runs(cfg, outcomes)]
    depth = sorted((m for m in main if m["speed_m_per_s"] == cfg.depth_series_speed_m_per_s),
                   key=lambda m: m["depth_m"])
    speed = sorted((m for m in main if m["depth_m"] == cfg.speed_series_depth_m),
                   key=lambda m: m["speed_m_per_s"])
    sc = _scatter(cfg, outcomes)
    n_sc = sc["mean_force_x_N"][2]
    if n_sc > 1:
        page.table(f"Scatter over {n_sc} packings at {cfg.speed_series_depth_m * 1e6:g} µm and "
                   f"{cfg.depth_series_speed_m_per_s:g} m/s: the yardstick for the depth and "
                   "speed effects", ["quantity", "mean", "sd", "sd / mean (%)"],
                   [[k, v[0], v[1], 100 * v[1] / abs(v[0]) if v[0] else float("nan")]
                    for k, v in sc.items()], csv_name="scatter.csv")
        page.metrics["scatter"] = {k: {"mean": v[0], "sd": v[1], "n": v[2]} for k, v in sc.items()}
    else:
        page.note("One packing per point: add scatter_packings to judge the depth and speed "
                  "effects against the packings' scatter.")

    def bar(ax, x, key, **kw):   # the scatter of the shared point as an error bar
        if n_sc > 1:
            ax.errorbar([x], [sc[key][0]], yerr=[sc[key][1]], fmt="none", capsize=4,
                        ecolor=kw.get("color", "k"))

    if len(depth) > 1:
        d = np.array([m["depth_m"] for m in depth])
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
        a1.plot(d * 1e6, [m["first_peak_force_x_N"] for m in depth], "o-", label="first peak F_x")
        a1.plot(d * 1e6, [m["mean_force_x_N"] for m in depth], "s-", label="mean F_x")
        bar(a1, cfg.speed_series_depth_m * 1e6, "mean_force_x_N", color="C1")
        bar(a1, cfg.speed_series_depth_m * 1e6, "first_peak_force_x_N", color="C0")
        dd = np.linspace(d.min(), d.max(), 50)
        a1.plot(dd * 1e6, [float(liu_cutting_force(x, width)) for x in dd], "k--", lw=0.8,
                label="Liu (analytic)")
        a1.set_xlabel("depth of cut (µm)")
        a1.set_ylabel("F_x on tool (N)")
        a1.legend(fontsize=7)
        a2.plot(d * 1e6, [m["broken_tensile"] for m in depth], "o-", label="tensile breaks")
        a2.plot(d * 1e6, [m["broken_shear"] for m in depth], "s-", label="shear breaks")
        bar(a2, cfg.speed_series_depth_m * 1e6, "broken_tensile", color="C0")
        bar(a2, cfg.speed_series_depth_m * 1e6, "broken_shear", color="C1")
        a2.set_xlabel("depth of cut (µm)")
        a2.set_ylabel("broken bonds")
        a3 = a2.twinx()
        a3.plot(d * 1e6, [m["cutting_energy_J"] * 1e6 for m in depth], "^:", color="C2",
                label="cutting energy")
        a3.set_ylabel("cutting energy ∫F_x dx (µJ)", color="C2")
        a2.legend(fontsize=7, loc="upper left")
        page.figure(fig, "depth_series", f"Against depth at {cfg.depth_series_speed_m_per_s:g} m/s: "
                    "first peak and mean F_x beside Liu's force, broken bonds and cutting energy; "
                    "error bars: one sd over the packings of the shared point.")
        plt.close(fig)
    if len(speed) > 1:
        v = np.array([m["speed_m_per_s"] for m in speed])
        fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(13, 3.8))
        a1.plot(v, [m["mean_force_x_N"] for m in speed], "s-", label="mean F_x")
        a1.plot(v, [m["first_peak_force_x_N"] for m in speed], "o-", label="first peak F_x")
        bar(a1, cfg.depth_series_speed_m_per_s, "mean_force_x_N", color="C0")
        bar(a1, cfg.depth_series_speed_m_per_s, "first_peak_force_x_N", color="C1")
        a1.set_xlabel("cutting speed (m/s)")
        a1.set_ylabel("F_x on tool (N)")
        a1.legend(fontsize=7)
        a2.plot(v, [m["broken_tensile"] + m["broken_shear"] for m in speed], "o-",
                label="broken bonds")
        a2.plot(v, [m["chips"]["n_chips"] for m in speed], "s-", label="chips")
        if n_sc > 1:
            a2.errorbar([cfg.depth_series_speed_m_per_s], [sc["n_chips"][0]],
                        yerr=[sc["n_chips"][1]], fmt="none", capsize=4, ecolor="C1")
        a2.set_xlabel("cutting speed (m/s)")
        a2.legend(fontsize=7)
        per = [m["force_period_s"] * 1e6 for m in speed]
        col = [m["column_period_s"] * 1e6 for m in speed]
        a3.plot(v, per, "o", label="dominant period of F_x")
        a3.plot(v, col, "k--", label="column width / speed")
        a3.set_xlabel("cutting speed (m/s)")
        a3.set_ylabel("period (µs)")
        a3.set_yscale("log")
        a3.legend(fontsize=7)
        page.figure(fig, "speed_series", f"Against speed at {cfg.speed_series_depth_m * 1e6:g} µm: "
                    "forces, broken bonds and chips (error bars: one sd over packings), and the "
                    "dominant period of F_x beside column width / speed.")
        plt.close(fig)
    # the failure mode of every depth against the fracture map's default band (1, 2) d_c
    band = MixedBand()
    names = {0: "ductile", 1: "mixed", 2: "brittle"}
    rows, agree = [], []
    for m in depth:
        predicted = names[int(classify(np.array([m["depth_m"]]), d_c, band)[0])]
        agree.append(predicted == m["failure_mode"])
        rows.append([m["depth_m"] * 1e6, m["depth_m"] / d_c, m["failure_mode"], predicted,
                     m["tensile_share"], m["chips"]["chunk_mass_share"],
                     "supports" if agree[-1] else "contradicts"])
    if rows:
        page.table(f"Failure mode of every depth (rule: yade_scripts.cutting.failure_mode) beside "
                   f"the fracture map's band: ductile below {band.lower_factor:g} d_c, brittle from "
                   f"{band.upper_factor:g} d_c (d_c = {d_c * 1e6:.3f} µm)",
                   ["depth (µm)", "depth / d_c", "DEM mode", "map", "tensile share",
                    "chunk mass share", "the DEM run"], rows, csv_name="modes.csv")
        page.metrics["fracture_map_check"] = {
            "depths_m": [m["depth_m"] for m in depth], "dem_modes": [r[2] for r in rows],
            "map_modes": [r[3] for r in rows], "supports_brittle_bound": all(agree)}


STUDY = Study(
    name="ch6",
    title="DEM cutting of the columnar coating (SPEC §2)",
    config_cls=CuttingStudyConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"scene": {"nx": 3, "ny": 1, "height_m": 60e-6, "travel_m": 40e-6, "params": "tbc",
                     "solid_fraction": 0.52, "mass_scale": 100.0, "vtk_every_m": 20e-6},
           "depths_m": (5e-6, 15e-6, 30e-6), "speed_series_depth_m": 15e-6},
    description=__doc__,
)
