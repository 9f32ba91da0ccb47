"""SPH cutting of a columnar zirconia coating with heat (SPEC §6).

Design matrix: depth 20/30/40 µm × speed 2.5/5 m/s × edge radius 0/10 µm × rake 26.6/11.6°
(clearance 18.4°, Coulomb friction 0.2). Extra runs: a resolution series (speed against
accuracy), a mass-scaling check (the reference case at a smaller s, 1 = unscaled), the columns-as-separate-bodies variant and
the plane-strain model against a 3D slab (periodic across) on a smaller block (``ref3d_scene``).

Model: :mod:`sph_scenes.cutting_heat` — plane-strain 2D section of the SPEC coating, JH-2
zirconia, plastic work → heat (fraction 1.0) and friction heat into the coating, conduction
2.0 W/(m K), c_p 278 J/(kg K), initial 20 °C, adiabatic faces, rigid diamond wedge as a
mesh shape. Physical seconds; mass scaling with c_p/s keeps m c_p (temperatures) exact.

Williams et al. (SPEC) is drawn twice: with σ_y = 1.5 (HEL − P_HEL) = 1.995 GPa (the
SPEC/analytic default, a ductile upper bound) and with σ_y = the JH-2 intact strength at zero
pressure, 0.563 GPa, the stress at which the SPH material starts to fail.

Mass scaling and speed: JH-2 here has C = 0 (no strain-rate term), so the mechanics are
exactly similar under (s, v) → (s/k², k v) with time scaled by 1/k: a run depends on s v²
only (verified: s = 25 at 5 m/s reproduces s = 100 at 2.5 m/s to all digits). The runs at
2.5 and 5 m/s with s = 100 are mechanically the unscaled cut at 25 and 50 m/s; the heat
(conduction in physical seconds, m c_p exact) is not scaled. The `ms*` run measures what
the scaling changes. Measured (20 µm, 5 m/s, sharp, 26.6°, 2D, dx 5 µm): stable F_x 1093 /
54 / 2 N/m, peak F_x 8327 / 3109 / 1857 N/m at s = 100 / 10 / 1. With the SPEC JH-2 constants
(T = 0.2 GPa) the first contact fractures the coating ahead of the tool; the fractured JH-2
material has no strength at zero pressure, so the unscaled stable force is near zero and the
force is the peaks of intermittent contact. The quick fidelity (s = 100) is inertia dominated:
it exercises the pipeline and gives trends, not the cutting force. The full fidelity is
unscaled (s = 1) with a check at s = 10.

Plane strain against 3D (``ref3d_scene``: 20 µm, 5 m/s, sharp, 26.6°, s = 1, dx 2.5 µm, 12 columns,
80 µm tall, 60 µm of travel; the 3D slab is 2 columns across, periodic, 12,288 particles, with the
gap material between the cylinders that the section through their axes omits). Measured in the
whole `make ch5` run of 2026-12-18 (commit 1052cba): the slab lowers the stable F_x from 479 to
365 N/m (−24 %), the peak F_x from 1667 to 960 N/m (−42 %) and the stable F_z by 28 %; its force
fluctuates less (std 49 against 148 N/m) and its chip holds together (largest fragment 93 % of the
chip against 28 %). The maximum temperature is 60 °C in plane strain and 66 °C in 3D. The first
measurement (2026-12-17, before the cluster pass) gave the same peaks to four digits but stable
F_x 513 / 403 N/m and maximum temperatures 79 / 66 °C: the stable force of the fractured chip
moves by 7–9 % between builds whose rates agree to 1e-14, and the single-particle maximum
temperature by up to 25 %, so read the 2D/3D change of T_max as unresolved (−21 % then +15 %),
not as a result. So the plane-strain section overstates the cutting force by about a quarter
(stable) to three quarters (peak). The small 2D block gives 479 N/m against 556 N/m for the full
block's h20-v5-r0-rake26.6 (−14 %). Wall: 77 s (2D) against 3626 s (3D, one thread, the other
core busy with the matrix), 47×. The quick pair (dx 5 µm, s = 100) has no gap material
(2 × 2 particles per column), so its slab stays uniform across: −3 % stable, +2 % peak, the 3D
discretisation alone.

Grid convergence (issue #24; ``make ch5-convergence``: the reference cut, 5 m/s, sharp, 26.6°, s =
1, alone at each depth at dx 5 / 2.5 / 1.25 µm on ref3d_scene's smaller 2D block, 12 columns, 80 µm
tall, 60 µm of travel, since at 1.25 µm the main block costs about 2 h a depth; measured 2026-12-25
on the 2-core AVX2-only AMD EPYC, 2 workers of 1 thread, beside the test suite for 24 min of it:
9 runs in 69 min 20 s; the 1.25 µm runs 2,067-2,166 s of engine time, 6,144 particles, 220,000-231,000 steps).
Stable F_x (N/m, ± the SE of its window mean by 8 batch means): 20 µm 8.4 ± 1.7 / 479 ± 26 / 724 ±
24 (p 0.94, GCI of the finest 46 %), 30 µm 13.4 ± 1.9 / 793 ± 46 / 1036 ± 39 (p 1.68, GCI 13 %),
40 µm 82 ± 17 / 988 ± 40 / 1435 ± 37 (p 1.02, GCI 38 %); every refinement's change is 4-21 SE, so the window's noise is not
what moves it. Not converged: the stable force grows 31-51 % over the last halving, and the
asymptotic ratios (1.3-1.5, 1 in the asymptotic range) say the three grids are not in the range
where Richardson holds. The coarse level is the "fractures to no strength" point of the issue:
at dx 5 µm (two particles per column) the first contact fractures the chip's whole section and
fractured JH-2 has no strength at zero pressure, so the stable force is the 1-8 % of the finer
values that friction and the intermittent contacts leave. The peak F_x moves far less: 20 µm 1857
/ 1667 / 1812 (oscillating within 11 %), 30 µm 1826 / 1967 / 2139 (+8 %, +9 %), 40 µm 1878 / 2421
/ 2610 (p 1.52, GCI 4.8 %, the one number within the 5 % goal). The cause is the one ch3 and ch4 met: JH-2's damage has no length, so the fractured zone
ahead of the tool, and with it how much of the chip still carries load, shrinks with dx; the
nonlocal damage (``sph/nonlocal.hpp``) that made ch4's damaged mass converge was the candidate.
The next refinement, dx 0.625 µm on this block, costs about 8 × 2,100 s = 4.7 h a depth on one thread.

Tried (``make ch5-convergence-nonlocal``: the same set with ``scene.damage_radius_m = 10e-6``, one
column diameter, so that dx 5 µm resolves it by two spacings, and ``scene.av_switch = "balsara"``;
2026-12-25, the same machine, 2 workers of 1 thread, beside the test suite for 30 of its minutes;
run at 20 and 40 µm): it fails, and instructively.  At dx 1.25 µm every particle of the block ends
fully damaged (6,144 of 6,144, against 1,458-1,639 with the local law) and the stable F_x falls to
3.5 ± 0.2 N/m at 20 µm and 7.7 ± 1.1 N/m at 40 µm (local: 724 and 1,435); the peak F_x to 1,059 and
1,073 N/m (local: 1,812 and 2,610).  The coarser levels end the same way (dx 5 µm: 362-367 of 384
particles fully damaged, dx 2.5 µm: 1,535-1,536 of 1,536), so the stable force converges, to the
wrong answer: the friction of a fully fractured block, 16.9 / 9.3 / 7.7 N/m at 40 µm (p 2.3, GCI 6.9
%) and 5.3 / 4.2 / 3.5 N/m at 20 µm (GCI 31 %); the peak F_x oscillates or diverges (report
``reports/ch5-nonlocal/``).  The averaging gives each particle within R of a yielding one a
share of its damage increment, also where the material itself never yields; the weakened material
then yields in its turn and passes damage on, so under the cut's low confinement the damage runs
through the whole block (under ch3's and ch4's impacts the same form damaged 79-98 % of the layer
at R 2.5-10 µm, so it over-spreads there too, but the impact is over first).  An averaged JH-2
increment is therefore no cure for the cutting force; what would be: a nonlocal driver with a
threshold (damage only where the averaged plastic strain exceeds the local fracture strain), or a
radius well below the chip thickness, which needs dx 0.625 µm or finer to resolve.  The runs cost
5,774-5,850 s of engine time at dx 1.25 µm, 2.7-2.8 × the local ones (the average over ~200
neighbours of the particles near a yielding one, and the cell list of the members, each step;
since this session a fully damaged particle is no target of the average, which keeps the bits; its
saving was not measured on these runs).

Wall time of the whole full matrix (29 runs, 2 workers, 2-core Intel Xeon VM, 2026-12-18):
8,277 s (2 h 18 min) against the 3 h goal, 276 min of run time; matrix runs 10.5–13.7 min at
2.5 m/s and 5.2–6.9 min at 5 m/s, the 3D slab 60 min
(``benchmarks/results/study_times-20261218T002630Z.json``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sph_scenes.cutting_heat import CuttingConfig
from studies._speed_accuracy import (ConvergenceQuantity, convergence_chart, convergence_records, convergence_table,
                                     resolution_cost)
from tbcrun import Config, RunSpec, Study, param
from tbcrun.config import replace


@dataclass(frozen=True)
class CuttingStudyConfig(Config):
    scene: CuttingConfig = param(CuttingConfig())
    depths_m: tuple[float, ...] = param((20e-6, 30e-6, 40e-6), unit="m", doc="depths of cut", gt=0.0)
    speeds_m_per_s: tuple[float, ...] = param((2.5, 5.0), unit="m/s", doc="cutting speeds", gt=0.0)
    edge_radii_m: tuple[float, ...] = param((0.0, 10e-6), unit="m", doc="edge radii", ge=0.0)
    rakes_deg: tuple[float, ...] = param((26.6, 11.6), unit="deg", doc="rake angles")
    # dx 1.25 µm on the main block (about 2 h a depth, 1 thread) is beyond the 2 h budget of a
    # convergence set: `make ch5-convergence` runs the series alone on the smaller block instead
    resolution_dx_m: tuple[float, ...] = param((5e-6, 2.5e-6), unit="m",
                                               doc="dx of the resolution series (5 m/s, sharp, 26.6°)", gt=0.0)
    resolution_depths_m: tuple[float, ...] = param((20e-6,), unit="m",
                                                   doc="depths of cut of the resolution series (make ch5-convergence: "
                                                       "all three)", gt=0.0)
    # the block of the resolution series: "main" (the scene's: the matrix run at the main dx is its point
    # there) or "ref3d" (ref3d_scene's smaller 2D block, 12 columns, 80 µm tall, 60 µm of travel, about a
    # quarter of the particle-steps: `make ch5-convergence` uses it so that dx 1.25 µm fits its budget)
    resolution_block: str = param("main", doc="block of the resolution series: 'main' (the scene's) or 'ref3d' "
                                  "(ref3d_scene's smaller block, in 2D)", choices=("main", "ref3d"))
    gci_goal: float = param(0.05, doc="goal for the GCI of the finest run (fraction)", gt=0.0, lt=1.0)
    mass_scale_check_s: float = param(10.0, doc="rerun the reference case with this mass scale (0: no run)", ge=0.0)
    column_bodies_check: bool = param(True, doc="rerun the reference case with the other column_bodies")
    ref3d: bool = param(True, doc="run the plane-strain / 3D pair of the reference case on ref3d_scene")
    # the pair's block: 12 columns, 80 µm tall, 60 µm of travel, so that the 3D slab at dx 2.5 µm
    # (cylinders with gap material between them, 2 columns across) costs about 40 min on 1 thread
    ref3d_scene: CuttingConfig = param(CuttingConfig(dx_m=2.5e-6, n_columns_x=12, n_columns_y=2, height_m=80e-6,
                                                     cut_length_m=60e-6, frames=2),
                                       doc="scene of the plane-strain / 3D pair (its dim is set per run; depth, "
                                           "speed, edge and rake are the reference case's)")


def _name(d, v, r, a):
    return f"h{d * 1e6:g}-v{v:g}-r{r * 1e6:g}-rake{a:g}"


def _res_name(d, dx, block="main"):
    """Resolution run at depth d and spacing dx; the 20 µm ones on the main block keep their first names
    (finished runs reused)."""
    if block != "main":
        return f"res-{block}-h{d * 1e6:g}-dx{dx * 1e6:g}um"
    return f"res-dx{dx * 1e6:g}um" if math.isclose(d, 20e-6) else f"res-h{d * 1e6:g}-dx{dx * 1e6:g}um"


def _resolution_base(cfg: CuttingStudyConfig, ref: CuttingConfig) -> CuttingConfig:
    """The reference cut on the resolution series' block (``cfg.resolution_block``)."""
    if cfg.resolution_block == "main":
        return ref
    b = cfg.ref3d_scene
    return replace(ref, dim=2, n_columns_x=b.n_columns_x, height_m=b.height_m, cut_length_m=b.cut_length_m)


def design(cfg: CuttingStudyConfig) -> list[RunSpec]:
    runs = []
    for d in cfg.depths_m:
        for v in cfg.speeds_m_per_s:
            for r in cfg.edge_radii_m:
                for a in cfg.rakes_deg:
                    runs.append(RunSpec(_name(d, v, r, a), replace(cfg.scene, depth_of_cut_m=d, speed_m_per_s=v,
                                                                   edge_radius_m=r, rake_deg=a)))
    ref = replace(cfg.scene, depth_of_cut_m=20e-6, speed_m_per_s=5.0, edge_radius_m=0.0, rake_deg=26.6)
    matrix = {r.name for r in runs}
    base = _resolution_base(cfg, ref)
    area = base.n_columns_x * base.height_m * base.cut_length_m / (ref.n_columns_x * ref.height_m * ref.cut_length_m)
    for d in cfg.resolution_depths_m:
        for dx in cfg.resolution_dx_m:
            if cfg.resolution_block == "main" and math.isclose(dx, cfg.scene.dx_m) and _name(d, 5.0, 0.0, 26.6) in matrix:
                continue   # the matrix run is the point at the main resolution
            runs.append(RunSpec(_res_name(d, dx, cfg.resolution_block),
                                replace(base, depth_of_cut_m=d, dx_m=dx, frames=0),
                                cost=area * resolution_cost(cfg.scene.dx_m, dx)))
    if cfg.mass_scale_check_s > 0 and not math.isclose(cfg.mass_scale_check_s, ref.mass_scale):
        runs.append(RunSpec(f"ms{cfg.mass_scale_check_s:g}", replace(ref, mass_scale=cfg.mass_scale_check_s, frames=0)))
    if cfg.column_bodies_check:
        runs.append(RunSpec("columns-" + ("continuum" if ref.column_bodies else "bodies"),
                            replace(ref, column_bodies=not ref.column_bodies, frames=2)))
    if cfg.ref3d:
        pair = replace(cfg.ref3d_scene, depth_of_cut_m=ref.depth_of_cut_m, speed_m_per_s=ref.speed_m_per_s,
                       edge_radius_m=ref.edge_radius_m, rake_deg=ref.rake_deg)
        across = pair.n_columns_y * pair.column_diameter_m / pair.dx_m
        runs.append(RunSpec("ref3d-slab", replace(pair, dim=3), cost=across))   # the longest run: start it first
        runs.append(RunSpec("ref3d-plane-strain", replace(pair, dim=2)))
    return runs


CONVERGENCE_QUANTITIES = (ConvergenceQuantity("fx_stable_N_per_m", "stable F_x", 1.0, "N/m"),
                          ConvergenceQuantity("fx_max_N_per_m", "peak F_x", 1.0, "N/m"))


def _resolution_series(cfg: CuttingStudyConfig, main, extra) -> dict:
    """Per depth of the resolution series: its runs at every dx, the matrix run at the main dx included."""
    series = {}
    for d in cfg.resolution_depths_m:
        names = {_res_name(d, dx, cfg.resolution_block) for dx in cfg.resolution_dx_m}
        runs = [o for o in extra if o.spec.name in names]
        if cfg.resolution_block == "main":
            runs += [o for o in main if o.spec.name == _name(d, 5.0, 0.0, 26.6)]
        if runs:
            series[f"depth {d * 1e6:g} µm"] = runs
    return series


def _window_noise(series: dict, page) -> dict:
    """Per depth and dx: the stable F_x with the standard error of its window mean (batch means,
    from each run's saved history, so cached runs have it too) and each refinement's change over
    the combined SE: a |z| below 2 is a change the window's own noise could make."""
    from sph_scenes.cutting_heat import fx_stable_se, stable_window

    rows, out = [], {}
    for case, runs in series.items():
        pts = []
        for o in sorted(runs, key=lambda o: -o.metrics["dx_m"]):
            f = np.load(o.folder.path / "fields.npz")
            w = stable_window(f["h_travel_m"], o.spec.config)
            pts.append(dict(dx_m=o.metrics["dx_m"], fx_N_per_m=o.metrics["fx_stable_N_per_m"],
                            se_N_per_m=fx_stable_se(f["h_force_x_N"][w])))
        for a, b in zip(pts, pts[1:]):
            ok = a["se_N_per_m"] is not None and b["se_N_per_m"] is not None
            se = math.hypot(a["se_N_per_m"], b["se_N_per_m"]) if ok else 0.0
            b["z_vs_coarser"] = (b["fx_N_per_m"] - a["fx_N_per_m"]) / se if se > 0 else None
        out[case] = pts
        rows.append([case] + ["; ".join(f"{p['dx_m'] * 1e6:g} µm: {p['fx_N_per_m']:.4g} ± "
                                        + ("—" if p["se_N_per_m"] is None else f"{p['se_N_per_m']:.2g}") for p in pts)]
                    + ["; ".join("—" if p.get("z_vs_coarser") is None else f"{p['z_vs_coarser']:+.1f}"
                                 for p in pts[1:])])
    page.table("Stable F_x (N/m) ± the standard error of its window mean (8 batch means over the last half of the "
               "travel), and each refinement's change over the combined SE", ["case", "dx: F_x ± SE",
                                                                               "z of each refinement"],
               rows, csv_name="window_noise.csv")
    return out


def execute(run_cfg: CuttingConfig, ctx) -> dict:
    from sph_scenes.cutting_heat import run

    return run(run_cfg, ctx.outdir, progress=ctx.progress)


_FACTORS = (("depth_of_cut_m", "depth of cut", "µm", 1e6), ("speed_m_per_s", "speed", "m/s", 1.0),
            ("edge_radius_m", "edge radius", "µm", 1e6), ("rake_deg", "rake", "°", 1.0))   # key, name, unit, scale
_RESPONSES = (("fx_stable_N_per_m", "stable F_x (N/m)"), ("fx_max_N_per_m", "peak F_x (N/m)"),
              ("T_max_C", "max T (°C)"), ("chip_fragments", "chip fragments"))


def _effects(main, page, metrics, plt) -> None:
    """Main-effects chart and table of the matrix: each factor's marginal means of each response."""
    from tbc_analysis.post import main_effects

    runs = [o.metrics for o in main]
    factors = [f for f in _FACTORS if len({r[f[0]] for r in runs}) > 1]
    if not factors:
        return
    page.heading("Effects of depth, speed, edge radius and rake")
    fig, ax = plt.subplots(len(_RESPONSES), len(factors), figsize=(3.2 * len(factors), 2.4 * len(_RESPONSES)),
                           squeeze=False, sharey="row")
    rows, out = [], {}
    for i, (key, label) in enumerate(_RESPONSES):
        try:
            me = main_effects(runs, [f[0] for f in factors], key)
        except ValueError as exc:   # e.g. too few runs for a subset matrix
            page.note(f"Main effects of {label}: not computed ({exc}).")
            continue
        out[key] = dict(r2_additive=me.r2_additive, grand_mean=me.grand_mean,
                        levels={f: [float(v) for v in me.levels[f]] for f in me.levels},
                        means=me.means, span={f: me.span(f) for f in me.levels})
        rows.append([label, *[me.span(f[0]) for f in factors], me.r2_additive])
        for j, (fk, name, unit, fscale) in enumerate(factors):
            a = ax[i, j]
            a.plot([v * fscale for v in me.levels[fk]], me.means[fk], "o-", color="C0")
            a.axhline(me.grand_mean, color="0.6", lw=0.8, ls=":")
            if i == len(_RESPONSES) - 1:
                a.set_xlabel(f"{name} ({unit})")
            if j == 0:
                a.set_ylabel(label)
    page.figure(fig, "main_effects", "Main effects over the matrix: the mean of each response at each level of a "
                "factor, averaged over the other factors' levels (additive least-squares model, so a failed run does "
                "not bias the means); dotted: the grand mean.")
    plt.close(fig)
    page.table("Effect size: largest minus smallest marginal mean per factor, in the response's unit; R² of the "
               "additive model (near 1: the factors act independently, lower: they interact)",
               ["response", *[f"span over {f[1]}" for f in factors], "R² additive"], rows, csv_name="main_effects.csv")
    metrics["main_effects"] = out


def report(cfg: CuttingStudyConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from geometry.sph_columns import sph_columnar_layer
    from sph_scenes.cutting_heat import T0_K, intact_strength_at_zero_pressure
    from tbc_analysis.analytic.cutting import williams_cutting_force_per_width

    main = [o for o in outcomes if o.spec.name.startswith("h")]
    extra = [o for o in outcomes if not o.spec.name.startswith("h")]
    sc = cfg.scene
    page.text(f"{sc.dim}D, dx = {sc.dx_m * 1e6:g} µm, coating {sc.n_columns_x * sc.column_diameter_m * 1e6:g} × "
              f"{sc.height_m * 1e6:g} µm of {sc.n_columns_x} columns (columns as separate bodies: {sc.column_bodies}), "
              f"tool travel {sc.cut_length_m * 1e6:g} µm, mass scaling s = {sc.mass_scale:g} with c_p/s. "
              "Forces are the workpiece's reaction on the tool per metre of width (N/m). ParaView: each run "
              "folder's `vtu/series.pvd` (temperature, von_mises, damage).")
    if sc.mass_scale > 1.0:
        page.note(f"Mass scaling s = {sc.mass_scale:g}: the forces on this page are dominated by the chip's scaled "
                  "inertia (reference case at dx 5 µm: stable F_x 1093 / 54 / 2 N/m at s = 100 / 10 / 1). Use them for "
                  "the pipeline and trends only; the unscaled full fidelity gives the cutting force.")
    metrics = {}
    if main:
        rows = [[o.spec.name, o.metrics["depth_of_cut_m"] * 1e6, o.metrics["speed_m_per_s"],
                 o.metrics["edge_radius_m"] * 1e6, o.metrics["rake_deg"], o.metrics["fx_stable_N_per_m"],
                 o.metrics["fx_stable_std_N_per_m"], o.metrics["fx_max_N_per_m"], o.metrics["williams_N_per_m"],
                 o.metrics["williams_intact_p0_N_per_m"], o.metrics["T_max_C"], o.metrics["T_mean_rise_K"],
                 o.metrics["plastic_work_J"], o.metrics["friction_heat_J"], o.metrics["chip_particles"],
                 o.metrics["chip_fragments"], o.metrics["largest_fragment_fraction"], o.wall_time_s] for o in main]
        page.heading("Forces, temperatures, chips")
        page.table("Runs (stable stage = last half of the travel)",
                   ["run", "depth (µm)", "speed (m/s)", "edge radius (µm)", "rake (°)", "stable F_x (N/m)",
                    "F_x std (N/m)", "peak F_x (N/m)", "Williams σ_y 1.995 GPa (N/m)", "Williams σ_y 0.563 GPa (N/m)",
                    "max T (°C)", "mean ΔT (K)", "plastic work (J/m)", "friction heat (J/m)", "chip particles",
                    "chip fragments", "largest fragment share", "wall (s)"], rows, csv_name="cutting_runs.csv")
        # F_x(t) and T_max(t)
        fig, ax = plt.subplots(1, 2, figsize=(13, 4))
        for o in main:
            if o.metrics["edge_radius_m"] > 0 or o.metrics["rake_deg"] != cfg.rakes_deg[0]:
                continue
            f = np.load(o.folder.path / "fields.npz")
            t = f["h_time_s"] * 1e6
            l, = ax[0].plot(t, f["h_force_x_N"], lw=0.8, label=o.spec.name)
            ax[1].plot(t, f["h_T_max_K"] - 273.15, color=l.get_color(), label=o.spec.name)
        ax[0].set_xlabel("time (µs)"); ax[0].set_ylabel("F_x (N/m)"); ax[0].legend(fontsize=7)
        ax[1].set_xlabel("time (µs)"); ax[1].set_ylabel("maximum temperature (°C)")
        page.figure(fig, "fx_tmax_time", f"F_x(t) and maximum temperature against time (sharp tool, rake {cfg.rakes_deg[0]:g}°).")
        plt.close(fig)
        # stable F_x vs depth beside Williams
        fig, ax = plt.subplots(figsize=(7, 4.5))
        hh = np.linspace(0.5 * min(cfg.depths_m), 1.1 * max(cfg.depths_m), 30)
        sy0 = intact_strength_at_zero_pressure()
        for a, ls in zip(cfg.rakes_deg, ("-", "--")):
            ax.plot(hh * 1e6, williams_cutting_force_per_width(mu=sc.friction, rake_deg=a, depth_m=hh), "k" + ls,
                    label=f"Williams σ_y 1.995 GPa, rake {a:g}°")
            ax.plot(hh * 1e6, williams_cutting_force_per_width(mu=sc.friction, rake_deg=a, depth_m=hh, sigma_y_Pa=sy0),
                    "g" + ls, label=f"Williams σ_y {sy0 / 1e9:.3f} GPa, rake {a:g}°")
        for o in main:
            m = o.metrics
            mk = "o" if m["edge_radius_m"] == 0 else "s"
            col = "C0" if m["speed_m_per_s"] == cfg.speeds_m_per_s[0] else "C3"
            fill = col if m["rake_deg"] == cfg.rakes_deg[0] else "none"
            ax.errorbar(m["depth_of_cut_m"] * 1e6, m["fx_stable_N_per_m"], yerr=m["fx_stable_std_N_per_m"], fmt=mk,
                        mec=col, mfc=fill, ecolor=col, capsize=2)
            ax.plot(m["depth_of_cut_m"] * 1e6, m["fx_max_N_per_m"], "x", color=col)
        ax.set_yscale("log"); ax.set_xlabel("depth of cut (µm)"); ax.set_ylabel("F_x per width (N/m)")
        ax.legend(fontsize=7)
        page.figure(fig, "fx_vs_depth", "Stable-stage F_x (markers with ±1 std; circles sharp, squares 10 µm edge; "
                    f"blue {cfg.speeds_m_per_s[0]:g} m/s, red {cfg.speeds_m_per_s[-1]:g} m/s; filled rake "
                    f"{cfg.rakes_deg[0]:g}°, open {cfg.rakes_deg[-1]:g}°), peak F_x (x), Williams lines.")
        plt.close(fig)
        _effects(main, page, metrics, plt)
        ratio = [o.metrics["fx_over_williams"] for o in main]
        metrics["fx_over_williams"] = dict(min=float(min(ratio)), max=float(max(ratio)), mean=float(np.mean(ratio)))
        metrics["fx_max_over_williams_intact_p0"] = float(np.mean([o.metrics["fx_max_over_williams_intact_p0"]
                                                                   for o in main]))
        metrics["T_max_C"] = float(max(o.metrics["T_max_C"] for o in main))
        # chip form
        sel = [o for o in main if o.metrics["edge_radius_m"] == 0 and o.metrics["rake_deg"] == cfg.rakes_deg[0]
               and o.metrics["speed_m_per_s"] == cfg.speeds_m_per_s[-1]]
        if sel:
            fig, axes = plt.subplots(2, len(sel), figsize=(5 * len(sel), 7), squeeze=False)
            for j, o in enumerate(sel):
                f = np.load(o.folder.path / "fields.npz")
                x = f["final_x_m"] * 1e6
                if x.shape[1] == 3:
                    x = x[:, [0, 2]]
                tool = f["tool_outline_m"] * 1e6
                s1 = axes[0, j].scatter(x[:, 0], x[:, 1], c=f["final_T_K"] - 273.15, s=3, cmap="hot")
                fig.colorbar(s1, ax=axes[0, j], label="T (°C)")
                s2 = axes[1, j].scatter(x[:, 0], x[:, 1], c=f["final_von_mises_Pa"] / 1e9, s=3, cmap="viridis")
                fig.colorbar(s2, ax=axes[1, j], label="von Mises (GPa)")
                for a in axes[:, j]:
                    a.fill(tool[:, 0], tool[:, 1], color="0.7", alpha=0.6)
                    a.set_aspect("equal"); a.set_title(o.spec.name, fontsize=9)
            page.figure(fig, "chip_form", "Chip form at the end of the travel: temperature (top) and von Mises "
                        "stress (bottom); the tool in grey.")
            plt.close(fig)
    if extra:
        page.heading("Checks: resolution, mass scaling, column model, 3D")
        rows = [[o.spec.name, o.metrics["dim"], o.metrics["dx_m"] * 1e6, o.metrics["mass_scale"], o.metrics["n_particles"],
                 o.metrics["fx_stable_N_per_m"], o.metrics["fx_max_N_per_m"], o.metrics["T_max_C"],
                 o.metrics["chip_fragments"], o.metrics["engine_wall_s"]] for o in extra]
        refm = [o for o in main if o.spec.name == _name(20e-6, 5.0, 0.0, 26.6)]
        rows += [[o.spec.name + " (reference)", o.metrics["dim"], o.metrics["dx_m"] * 1e6, o.metrics["mass_scale"],
                  o.metrics["n_particles"], o.metrics["fx_stable_N_per_m"], o.metrics["fx_max_N_per_m"],
                  o.metrics["T_max_C"], o.metrics["chip_fragments"], o.metrics["engine_wall_s"]] for o in refm]
        page.table("Reference case (20 µm, 5 m/s, sharp, 26.6°) under changed numerics",
                   ["run", "dim", "dx (µm)", "mass scale", "particles", "stable F_x (N/m)", "peak F_x (N/m)",
                    "max T (°C)", "chip fragments", "wall (s)"], rows, csv_name="checks.csv")
        pair = {o.metrics["dim"]: o.metrics for o in extra if o.spec.name.startswith("ref3d-")}
        if len(pair) == 2:
            m2, m3 = pair[2], pair[3]
            rel = {k: m3[k] / m2[k] - 1.0 for k in ("fx_stable_N_per_m", "fx_max_N_per_m", "fz_stable_N_per_m")}
            rel["T_rise"] = (m3["T_max_K"] - T0_K) / (m2["T_max_K"] - T0_K) - 1.0
            sc3 = cfg.ref3d_scene
            one = sph_columnar_layer(dx_m=m3["dx_m"], dim=3, nx=1, ny=1, column_diameter_m=sc3.column_diameter_m,
                                     height_m=m3["dx_m"])   # one column, one layer: the slab's cross-section
            gap = 1.0 - one.column_fraction()
            page.text(f"Plane strain against 3D (`ref3d-*`, {cfg.ref3d_scene.n_columns_x} columns, "
                      f"{cfg.ref3d_scene.height_m * 1e6:g} µm tall, dx {m2['dx_m'] * 1e6:g} µm, s = {m2['mass_scale']:g}; "
                      f"3D slab {cfg.ref3d_scene.n_columns_y} columns across, periodic): the 3D slab changes the "
                      f"stable F_x by {100 * rel['fx_stable_N_per_m']:+.1f} %, the peak F_x by "
                      f"{100 * rel['fx_max_N_per_m']:+.1f} %, the stable F_z by {100 * rel['fz_stable_N_per_m']:+.1f} % "
                      f"and the maximum temperature rise by {100 * rel['T_rise']:+.1f} %, for "
                      f"{m3['engine_wall_s'] / max(m2['engine_wall_s'], 1e-9):.0f}× the wall time. "
                      + (f"At this dx the cylinders leave gap material between them ({gap:.0%} of the slab's "
                         "particles), the 3D structure that the section through the column axes omits." if gap > 0 else
                         "At this dx no particle falls between the cylinders, so the slab stays uniform across and "
                         "the pair measures the 3D discretisation only (a finer dx resolves the gap material)."))
            metrics["plane_strain_vs_3d"] = dict(dx_m=m2["dx_m"], mass_scale=m2["mass_scale"],
                                                 relative_change=rel, wall_s_2d=m2["engine_wall_s"],
                                                 wall_s_3d=m3["engine_wall_s"])
        series = _resolution_series(cfg, main, extra)
        if any(len(v) > 1 for v in series.values()):
            recs = convergence_records(series, CONVERGENCE_QUANTITIES, cfg.scene.dx_m, cfg.gci_goal)
            page.heading("Grid convergence and speed against accuracy")
            page.text("The same cut (5 m/s, sharp edge, rake 26.6°) at every dx of the series, the same stable-stage "
                      "window; observed order, Richardson value and Roache's GCI of the finest run from the three "
                      f"finest runs (studies/_speed_accuracy.py). Goal: GCI below {100 * cfg.gci_goal:g} %.")
            convergence_table(page, recs, "Grid convergence per depth of cut", "grid_convergence.csv")
            metrics["window_noise"] = _window_noise(series, page)
            convergence_chart(page, recs, "speed_accuracy",
                              "Error against the Richardson value (else the finest run, marked) against wall time, "
                              f"one point per dx (µm); large ring: the production dx {cfg.scene.dx_m * 1e6:g} µm.")
            finest = min(o.metrics["dx_m"] for v in series.values() for o in v)
            if cfg.resolution_block != "main":
                b = _resolution_base(cfg, cfg.scene)
                page.text(f"Block of the series: {b.n_columns_x} columns, {b.height_m * 1e6:g} µm tall, "
                          f"{b.cut_length_m * 1e6:g} µm of travel (ref3d_scene's, in 2D), not the matrix's "
                          f"{cfg.scene.n_columns_x} columns, {cfg.scene.height_m * 1e6:g} µm and "
                          f"{cfg.scene.cut_length_m * 1e6:g} µm: the series measures the discretisation error of "
                          "the cut, which the block's size changes less than it changes the force itself.")
            page.text("Chosen: quick dx = 5 µm (two particles per column diameter, 4–8 across the depth of cut: "
                      "pipeline and trends, ~10 s a run), full dx = 2.5 µm (four per column, 8–16 across the cut); "
                      + (f"dx = {finest * 1e6:g} µm is the accuracy reference." if finest < 2.5e-6 * 0.99 else
                         "the accuracy reference dx = 1.25 µm is run by `make ch5-convergence` (on the smaller "
                         "block)."))
            metrics["grid_convergence"] = dict(records=recs)
    page.metrics.update(metrics)
    page.metrics["runs"] = {o.spec.name: o.metrics for o in outcomes}


STUDY = Study(
    name="ch5",
    title="SPH cutting of a columnar zirconia coating with heat (SPEC §6)",
    config_cls=CuttingStudyConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"scene": {"dx_m": 5e-6, "n_columns_x": 12, "height_m": 80e-6, "cut_length_m": 60e-6, "frames": 3,
                     "mass_scale": 100.0},
           "speeds_m_per_s": (5.0,), "resolution_dx_m": (5e-6, 2.5e-6), "mass_scale_check_s": 10.0,
           "ref3d_scene": {"dx_m": 5e-6, "n_columns_y": 3, "mass_scale": 100.0, "frames": 0}},
    description=__doc__,
)
