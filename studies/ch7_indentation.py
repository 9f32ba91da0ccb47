"""Image-based 2D DEM of an EB-PVD microstructure: indentation and impact (SPEC §3).

Runs: quasi-static indentation with rigid balls of radius 200 µm (Rockwell C)
and 50 µm, and impacts from low to high momentum (a small ball slow, a small
ball fast, a large ball slow and faster) for the three damage modes of the
erosion literature: I near-surface cracking, II compaction/densification, III
foreign-object damage.  Each run writes force against depth, the broken-bond map
coloured by type, the first-principal-stress map, the densified zone at the
deepest point, the material's compaction after the rebound and the interface
damage; the mode is identified by the rule of
:func:`yade_scripts.indentation.damage_mode`.

The full fidelity is the SPEC domain (1028 µm wide, 200 µm top coat on 800 µm of
substrate) with 5 µm particles (about 10^4) and density scaling x10, chosen from
``ch7-fidelity`` (``make ch7-fidelity``): 2.5 µm particles would take about 4 h a
quasi-static run on one core here, and the source model's 10^5 particles about
40 h.  ``ch7-fidelity`` measures what the 5 µm particles, the density scaling and
a cut-down window change; its particle-size series (in a 400 µm window: 10, 5,
2.5 µm) shows the indentation force is *not* converged in particle size (−27 %,
then −59 % per halving of the radius, measured 2026-12-14), so the full-fidelity
forces carry that uncertainty.

Impacts run in physical time (``mass_scale`` 1: density scaling multiplies the
wave impedance and so the impact stresses by sqrt(mass_scale)) with the
plane-strain impactor mass, a cylinder's share of the one-particle-thick sheet
(``IndentationConfig.indenter_mass``; a 3D ball's mass is R/r_3 times too heavy
for the sheet, x5 to x40 here).  With the 3D ball's mass and density x10 every
impact of the set was foreign-object damage (III), the 25 µm ball at 20 m/s
included; with both corrected that impact gives near-surface cracking (I).

The impacts are repeated with further materials (``impact_materials``), built
from what the calibration does not fix.  Its targets are the strengths of the
coating with its intercolumnar gaps, which this model resolves explicitly, so the
columns themselves may be much stronger (dense 7YSZ fails at a few hundred MPa);
EB-PVD adhesion strengths are usually reported above 60 MPa; and a dense disc
packing has none of the 10-25 % intra-column porosity of EB-PVD columns, which
``porous-columns`` adds (it does not make the packing compact either, see below).
``dense-columns``: bonds inside the columns x10 and across the interface
x2 the calibrated coating's tensile strength (360 and 72 MPa);
``strong-interface``: x10 and x10; ``porous-columns``: x10 and x10 with 20 % of
the column discs left out as pores (``IndentationConfig.column_porosity``);
``crushable-columns``: porous-columns whose discs crush (pore collapse, below).

Measured at full fidelity (``make ch7``, 2026-12-16: 24 runs in 64 min wall on 2
workers; CPU 28-240 s an impact with rigid discs, 100-460 s with crushable ones,
1255-1274 s a quasi-static stroke):

=================  ======  ==========  =============  ================  =============  =================
impact             mJ/m    calibrated  dense-columns  strong-interface  porous-columns  crushable-columns
=================  ======  ==========  =============  ================  =============  =================
R 25 µm, 20 m/s       1.3  I           none           none              none           none
R 25 µm, 300 m/s      302  III         I              I                 I              I
R 200 µm, 10 m/s       21  III         none           none              none           III
R 200 µm, 30 m/s      193  III         III            I                 I              II
=================  ======  ==========  =============  ================  =============  =================

Crushable columns, R 200 µm at 30 m/s, on packings 0, 1 and 2: mode II each time,
with 22, 23 and 27 discs crushed and 1507, 756 and 1631 µm² lost under the contact
(1.86, 1.02 and 2.06 % of the zone, noise 6-8 µm²; packing 1 is just above the 1 %
threshold), cracks within 66-90 µm of the surface.  The ball does not rebound: it
rests in a permanent dent 7-16 µm deep with the force 0-2 % of its peak, so the area
lost is not elastic.  The other crushable impacts: R 25 µm at 300 m/s crushes 22
discs and *dilates* its zone by 20 % (a crater of loose crushed discs, mode I);
R 200 µm at 10 m/s crushes 3 discs, one at the interface, whose broken bonds put 4 of
the run's 10 cracks near the interface: mode III from a handful of cracks (the rule
reads the depth above which 90 % of them lie), where the rigid porous columns broke
none.  The crushing is instantaneous (the radius drops by 11 % in one step, far
more than the elastic overlap, about 1 % of the diameter): its bonds snap and the
neighbours are released at once, which a gradual collapse would soften.

Rerun for the new rule (2026-12-16, packing 0 unless said): every impact classed I
(an I could turn II only by compaction), and the mode II candidate on all three
packings; the IIIs come from cracks or debond as before and the nones broke no bond.
Area lost under the contact after the rebound (negative: dilated), noise in
brackets: calibrated R 25 µm at 20 m/s 0 µm² (0); R 25 µm at 300 m/s -94 (9)
dense-columns, -94 (9) strong-interface, -169 (27) porous-columns; R 200 µm at
30 m/s -18 (2) strong-interface and, porous-columns, +79 (16), -41 (11) and -29
(21) µm² on packings 0, 1 and 2; 1 % of the zone is 21-26 µm² for the 25 µm ball
and 237-384 µm² for the 200 µm one.  Both quasi-static indentations (R 200 and
50 µm, 20 µm deep, calibrated) are III.

**Mode II needs pore collapse.**  The rule of 2026-12-14 called the porous-columns
impact R 200 µm at 30 m/s mode II on two of three packings, from two to four 20 µm
cells whose area fraction stayed 0.05 above the initial one after the rebound.
That was the noise of a grid fixed in space: on the same run, zones of the same
size away from the contact hold cells up to 0.06 too, and the net change summed
over the contact zone (-33 to +35 µm² on the three packings) is within that of
the zones beside it (-42 to +32 µm²).  The rule now sums the material's own area
change under the contact (Lagrangian, :func:`yade_scripts.indentation.material_area_change_m2`)
and asks for a loss above three noise levels and 1 % of the zone's area.  Rerun
with it, that impact loses at most 79 µm² (noise 16 µm², 0.21 % of the 37,067 µm²
zone: about one disc's area of pores closed): mode I on all three packings.
Explored outside the study, packing 0, R 200 µm at 30 m/s: columns x2 with 20 %
pores (interface x10) crush with 332 broken bonds and *dilate* by 449 µm² (III,
cracks to 163 µm), and with the CohFrict bonds made ductile (``fragile = False``:
cohesion kept after a shear failure) by 658 µm² (III); dense columns x2 dilate by
106 µm² (III); 30 % pores leave loose discs that move through the whole coat (area
fraction changes of ±0.6 far from the contact).  A bonded packing of rigid discs
opens its cracks as it breaks and dilates as it shears, brittle or ductile bonds
alike: nothing in it lets crushed material fill the pores, which is what mode II's
densification is.

So the scene has crushable discs (``IndentationConfig.crush_stress_Pa``,
:func:`yade_scripts.bonded_material.crush_discs`): a coating disc whose in-plane mean
compressive stress exceeds the crush stress loses its pore share of area (radius
x sqrt(1 - 0.2), mass kept), its bonds unload and break, and the load pushes the
material into the space.  ``crushable-columns`` is porous-columns with the crush
stress set to the coating's uniaxial compressive strength (SPEC, 510 MPa), not
tuned.  Sweep, R 200 µm at 30 m/s, packing 0, 2026-12-16 (crush stress: discs
crushed, area lost after the rebound with noise, share of the zone, mode):
strong-interface (no pores) 1 GPa: 12, -268 µm² (1), I; 0.5 GPa: 31, +98 µm² (1),
0.17 %, I; 0.25 GPa: 65, +1794 µm² (2), 1.9 %, II; porous-columns (20 % pores) at
0.5 GPa: 23, +1925 µm² (2), 2.2 % of the 86,398 µm² zone, II (90 % of cracks within
53 µm, longest debond 14 µm), where the same material without crushing lost 79 µm²
(mode I).  The crushed discs' own pores are a small part of that (23 x 0.2 x
π (5 µm)² = 361 µm²): crushing unlocks the pores around them.  To repeat one (with
the calibrated impact beside it): ``python -m tbcrun run ch7 --set
'impact_materials=[["crush-250MPa", 10.0, 10.0, 0.0, 2.5e8]]' --set 'impacts=[[200e-6,
30.0]]' --set 'seed_repeats=[]' --set 'quasistatic_radii_m=[]'``.

The quick fidelity (``make demo``) is chosen from ``ch7-fidelity``: it keeps
the 5 µm particles (10 µm ones raise the indentation force per unit thickness
by 59 %) and the calibrated material, takes the density scaling x100 (force
+10 % against x10 at 37 % of the CPU time) and a 300 x 150 µm window with
indenters scaled to it (a cut-down window shifts the force by +12 % but cuts the
cracked area by 41 % and the densified area by 59 %, which spread over the whole
model width): it runs the whole pipeline in about a minute and is not the SPEC
result.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geometry.microstructure import SUBSTRATE
from tbcrun import Config, ConfigError, RunSpec, Study, param
from tbcrun.config import replace
from yade_scripts.indentation import (COMPACTION_MIN_FRACTION, IndentationConfig, contact_zone,
                                      contact_zone_radius_m, material_edge_m, triangle_area_change)


# an impact that ends in contact with more than this share of its peak force is still
# pressed in: its compaction includes the elastic part (see still_pressed)
PRESSED_FORCE_SHARE = 0.05


def end_force_share(force_N) -> float:
    """Force on the ball at the end of the run as a share of its peak (0 when it never pushed)."""
    f = np.asarray(force_N, float)
    peak = float(np.max(f)) if f.size else 0.0
    return float(f[-1]) / peak if peak > 0 else 0.0


def still_pressed(depth_m, force_N, share: float = PRESSED_FORCE_SHARE) -> bool:
    """True when an impact's window ends with the ball below the surface (depth >= 0) and
    pushing with more than ``share`` of its peak force: not rebounded and not at rest in a
    permanent dent, so the area lost under it is partly elastic."""
    return float(np.asarray(depth_m, float)[-1]) >= 0.0 and end_force_share(force_N) > share


# in-plane mean compressive stress at which the discs of "crushable-columns" crush (their
# pores collapse: yade_scripts.bonded_material.crush_discs): the coating's uniaxial compressive
# strength of SPEC §1, 510 MPa, which the calibrated bonds reproduce
CRUSH_STRESS_PA = 510e6


@dataclass(frozen=True)
class IndentationStudyConfig(Config):
    scene: IndentationConfig = param(IndentationConfig(radius_m=5e-6, mass_scale=10.0))
    quasistatic_radii_m: tuple[float, ...] = param((200e-6, 50e-6), unit="m",
                                                   doc="indenter radii, quasi-static", gt=0.0)
    impacts: tuple[tuple[float, float], ...] = param(
        ((25e-6, 20.0), (25e-6, 300.0), (200e-6, 10.0), (200e-6, 30.0)),
        doc="impacts as (ball radius m, speed m/s)")
    impact_materials: tuple[tuple[str, float, float, float, float], ...] = param(
        (("dense-columns", 10.0, 2.0, 0.0, 0.0), ("strong-interface", 10.0, 10.0, 0.0, 0.0),
         ("porous-columns", 10.0, 10.0, 0.2, 0.0), ("crushable-columns", 10.0, 10.0, 0.2, CRUSH_STRESS_PA)),
        doc="further materials for the impacts, as (name, column_strength_factor, "
            "interface_strength_factor, column_porosity, crush_stress_Pa): what the calibration "
            "does not fix; crush_stress_Pa 0: discs that never crush")

    seed_repeats: tuple[tuple[float, float, str], ...] = param(
        ((200e-6, 30.0, "crushable-columns"),),
        doc="impacts repeated on other disc packings, as (ball radius m, speed m/s, material: "
            "a name of impact_materials or 'calibrated')")
    repeat_seeds: tuple[int, ...] = param((1, 2), doc="packing seeds of the repeats", ge=0)

    def validate(self) -> None:
        for m in self.impact_materials:  # entry types and counts: checked by Config
            if m[0] == "calibrated":
                raise ConfigError("IndentationStudyConfig.impact_materials: 'calibrated' names "
                                  "the calibrated material's impacts; choose another name")
            replace(self.scene, column_strength_factor=m[1], interface_strength_factor=m[2],
                    column_porosity=m[3], crush_stress_Pa=m[4])  # the scene's checks name a bad value
        names = {m[0] for m in self.impact_materials} | {"calibrated"}
        for r, v, name in self.seed_repeats:
            if (r, v) not in {tuple(i) for i in self.impacts}:
                raise ConfigError(f"IndentationStudyConfig.seed_repeats: ({r!r}, {v!r}) is not "
                                  "one of the impacts, the first packing's run to compare with")
            if name not in names:
                raise ConfigError(f"IndentationStudyConfig.seed_repeats: material {name!r} is "
                                  f"not one of {sorted(names)}")


def design(cfg: IndentationStudyConfig) -> list[RunSpec]:
    runs = [RunSpec(f"indent-R{r * 1e6:g}um", replace(cfg.scene, mode="quasistatic",
                                                       indenter_radius_m=r), cost=10.0)  # full stroke
            for r in cfg.quasistatic_radii_m]
    # impacts in physical time: density scaling would raise the impact stresses (see
    # IndentationConfig.validate); each material is the scene's bond factors and porosity
    mats = {"calibrated": {}} | {
        name: dict(column_strength_factor=fc, interface_strength_factor=fi, column_porosity=phi,
                   crush_stress_Pa=sc)
        for name, fc, fi, phi, sc in cfg.impact_materials}

    def impact(r, v, name, suffix="", **over):
        tag = "" if name == "calibrated" else f"-{name}"
        return RunSpec(f"impact-R{r * 1e6:g}um-v{v:g}{tag}{suffix}",
                       replace(cfg.scene, mode="impact", indenter_radius_m=r, speed_m_per_s=v,
                               mass_scale=1.0, **mats[name], **over))

    runs += [impact(r, v, name) for name in mats for r, v in cfg.impacts]
    runs += [impact(r, v, name, f"-seed{seed}", packing_seed=seed)
             for r, v, name in cfg.seed_repeats for seed in cfg.repeat_seeds
             if seed != cfg.scene.packing_seed]
    return runs


def execute(run_cfg: IndentationConfig, ctx) -> dict:
    from tbcrun.config import to_dict
    from yade_scripts.indentation import run

    out = run(run_cfg, ctx.outdir, progress=ctx.progress)
    np.savez_compressed(ctx.outdir / "fields.npz",
                        **{k: out[k] for k in ("t_s", "depth_m", "force_N", "cracks", "xz0_m",
                                               "xz_deepest_m", "xz_end_m", "radii_m", "sigma_1_Pa", "phi0",
                                               "phi_deepest", "phi_end", "grid_x_m", "grid_z_m",
                                               "label", "crushed_xz0_m")})
    keys = ("n_particles", "bonds", "interface_bonds", "broken_interface_bonds",
            "delaminated_length_m", "longest_debond_m", "max_crack_depth_m",
            "densified_area_m2", "densified_contact_area_m2", "cracked_area_m2",
            "max_depth_m", "max_force_N", "column_fraction_image", "dt_s", "steps",
            "engine_wall_s", "engine_cpu_s", "mode", "indenter_mass_kg", "sheet_thickness_m", "crack_depth_90_m",
            "impact_energy_J_per_m", "residual_densified_area_m2",
            "residual_densified_contact_area_m2", "compaction_zone_area_m2", "compaction_deepest_m2",
            "compaction_end_m2", "compaction_noise_m2", "crushed_discs")
    cr = out["cracks"]
    return {**{k: out[k] for k in keys},
            "tensile_cracks": int(np.sum(cr[:, 3] == 1)) if cr.size else 0,
            "shear_cracks": int(np.sum(cr[:, 3] == 2)) if cr.size else 0,
            "indenter_radius_m": run_cfg.indenter_radius_m, "speed_m_per_s": run_cfg.speed_m_per_s,
            "column_strength_factor": run_cfg.column_strength_factor,
            "interface_strength_factor": run_cfg.interface_strength_factor,
            "column_porosity": run_cfg.column_porosity,
            "crush_stress_Pa": run_cfg.crush_stress_Pa, "crush_porosity": run_cfg.crush_porosity,
            "kind": run_cfg.mode, "material": to_dict(out["material"]),
            "uncalibrated": run_cfg.params == ""}


def report(cfg: IndentationStudyConfig, outcomes, page) -> None:
    stale = [o.spec.name for o in outcomes if "compaction_end_m2" not in o.metrics]
    if stale:  # finished before the scene measured compaction (the hash holds no code version)
        raise ConfigError(f"ch7: {len(stale)} run(s) were made by an earlier version of the scene, "
                          f"without the compaction the mode rule needs: rerun them with "
                          + " ".join(f"--rerun '{n}'" for n in stale))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if any(o.metrics.get("uncalibrated") for o in outcomes):
        page.note("These runs use the SPEC starting bond parameters (params = ''), not a "
                  "calibrated set. With them the Mohr–Coulomb shear limit c/tan φ = 130 MPa lies "
                  "below the tensile strength 150 MPa, so JCFpm labels every failure 'shear'.")
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for o in outcomes:
        f = np.load(o.folder.path / "fields.npz")
        ax.plot(f["depth_m"] * 1e6, f["force_N"], label=o.spec.name)
    ax.set_xlabel("depth below the surface (µm)")
    ax.set_ylabel("force on the ball (N per model thickness)")
    ax.legend(fontsize=7)
    page.figure(fig, "force_depth", "Force against depth, every run.")
    plt.close(fig)
    pressed = []  # impacts whose window ends with the ball still pressed in
    for o in outcomes:
        f = np.load(o.folder.path / "fields.npz")
        m = o.metrics
        fig, axes = plt.subplots(2, 2, figsize=(13, 7.5), gridspec_kw={"height_ratios": [5, 2]})
        axes = axes.ravel()
        xz, xzd = f["xz0_m"] * 1e6, f["xz_deepest_m"] * 1e6
        col = np.where(f["label"] == 2, "0.75", "0.45")
        for a in axes:
            a.set_aspect("equal")
        axes[0].scatter(xz[:, 0], xz[:, 1], s=1, c=col)
        cr = f["cracks"]
        if cr.size:
            for t, c, lab in ((1, "red", "tensile"), (2, "blue", "shear")):
                sel = cr[:, 3] == t
                axes[0].scatter(cr[sel, 0] * 1e6, cr[sel, 1] * 1e6, s=6, c=c, label=lab)
            axes[0].legend(fontsize=7, loc="lower right")
        axes[0].set_title("broken bonds")
        sc = axes[1].scatter(xzd[:, 0], xzd[:, 1], s=2, c=f["sigma_1_Pa"] / 1e6, cmap="coolwarm",
                             vmin=-np.percentile(np.abs(f["sigma_1_Pa"]), 98) / 1e6,
                             vmax=np.percentile(np.abs(f["sigma_1_Pa"]), 98) / 1e6)
        fig.colorbar(sc, ax=axes[1], label="σ₁ (MPa)")
        axes[1].set_title("first principal stress, deepest point")
        for a in axes[:2]:
            a.set_ylim(-cfg.scene.substrate_thickness_m * 1e6,
                       cfg.scene.top_coat_thickness_m * 1e6 * 1.05)
            a.set_ylabel("z (µm); interface at 0")
        # the densification maps: the top coat round the contact, with the contact zone
        # (contact_zone) the mode rule counts compacted cells in
        xe, ze = f["grid_x_m"], f["grid_z_m"]
        extent = [xe[0] * 1e6, xe[-1] * 1e6, ze[0] * 1e6, ze[-1] * 1e6]
        top = float(np.max(f["xz0_m"][:, 1] + f["radii_m"]))
        under = contact_zone(xe, ze, 0.5 * xe[-1], top, m["indenter_radius_m"], m["max_depth_m"])
        half = min(0.5 * xe[-1], 300e-6) * 1e6
        im = axes[2].imshow((f["phi_deepest"] - f["phi0"]).T, origin="lower", cmap="PuOr",
                            extent=extent, vmin=-0.2, vmax=0.2)
        axes[2].contour(0.5 * (xe[:-1] + xe[1:]) * 1e6, 0.5 * (ze[:-1] + ze[1:]) * 1e6,
                        under.T.astype(float), levels=[0.5], colors="k", linewidths=0.8,
                        linestyles="--")
        fig.colorbar(im, ax=axes[2], label="Δ area fraction", shrink=0.8)
        axes[2].set_title("densification (grid fixed in space), deepest point")
        # what the mode rule measures: the material's own area change (Lagrangian)
        coat = f["label"] != SUBSTRATE
        tri, a0, da = triangle_area_change(f["xz0_m"][coat], f["xz_end_m"][coat],
                                           material_edge_m(cfg.scene.radius_m))
        p0 = f["xz0_m"][coat] * 1e6
        tp = axes[3].tripcolor(p0[:, 0], p0[:, 1], tri, facecolors=-da / a0, cmap="PuOr",
                               vmin=-0.2, vmax=0.2)
        L = contact_zone_radius_m(m["indenter_radius_m"], m["max_depth_m"], float(xe[1] - xe[0]))
        th = np.linspace(np.pi, 2 * np.pi, 100)
        axes[3].plot(0.5 * xe[-1] * 1e6 + L * 1e6 * np.cos(th), top * 1e6 + L * 1e6 * np.sin(th),
                     "k--", lw=0.8)
        fig.colorbar(tp, ax=axes[3], label="area lost / initial area", shrink=0.8)
        if len(f["crushed_xz0_m"]):
            cx = f["crushed_xz0_m"] * 1e6
            axes[3].scatter(cx[:, 0], cx[:, 1], s=4, c="k", marker=".", label="crushed discs")
            axes[3].legend(fontsize=7, loc="lower right")
        f_end = 100 * end_force_share(f["force_N"])
        axes[3].set_title("material compaction, " + ("end of the stroke (= deepest)"
                          if m["kind"] != "impact" else "after the rebound"
                          if f["depth_m"][-1] < 0 else f"end, ball in its dent, force {f_end:.0f} % of peak"),
                          fontsize=10)
        if m["kind"] == "impact" and still_pressed(f["depth_m"], f["force_N"]):
            pressed.append(f"{o.spec.name} ({f_end:.0f} %)")
        for a in axes[2:]:
            a.set_xlim(0.5 * xe[-1] * 1e6 - half, 0.5 * xe[-1] * 1e6 + half)
            a.set_ylim(ze[0] * 1e6, ze[-1] * 1e6)
            a.set_ylabel("z (µm)")
        for a in axes:
            a.set_xlabel("x (µm)")
        page.heading(f"{o.spec.name}: mode {m['mode']}")
        page.figure(fig, f"maps_{o.spec.name}", f"{o.spec.name}: broken bonds (red tensile, blue "
                    "shear), σ₁ at the deepest point; below, the top coat round the contact: "
                    "change of local area fraction on a grid fixed in space at the deepest point, "
                    "and the area each triangle of discs has lost at the end (purple, as on the grid: "
                    "compacted, orange: dilated; what is lost after the rebound is compaction; "
                    "black dots: discs whose pores collapsed, where they started); "
                    "dashed: the zone under the contact that the mode rule sums.")
        plt.close(fig)
    rows = [[o.spec.name, o.metrics["n_particles"], o.metrics["max_depth_m"] * 1e6,
             o.metrics["max_force_N"], o.metrics["tensile_cracks"], o.metrics["shear_cracks"],
             o.metrics["max_crack_depth_m"] * 1e6, o.metrics["crack_depth_90_m"] * 1e6,
             o.metrics["densified_area_m2"] * 1e12, o.metrics["densified_contact_area_m2"] * 1e12,
             o.metrics["compaction_deepest_m2"] * 1e12, o.metrics["compaction_end_m2"] * 1e12,
             o.metrics["compaction_noise_m2"] * 1e12,
             100 * o.metrics["compaction_end_m2"] / o.metrics["compaction_zone_area_m2"],
             o.metrics["crushed_discs"], o.metrics["broken_interface_bonds"],
             o.metrics["delaminated_length_m"] * 1e6,
             o.metrics["longest_debond_m"] * 1e6, o.metrics["impact_energy_J_per_m"] * 1e3,
             o.metrics["mode"], o.wall_time_s] for o in outcomes]
    page.heading("Summary")
    seed0 = cfg.scene.packing_seed
    impacts = [o for o in outcomes
               if o.metrics["kind"] == "impact" and o.spec.config.packing_seed == seed0]
    if impacts:
        def material(o):
            return (o.metrics["column_strength_factor"], o.metrics["interface_strength_factor"],
                    o.metrics["column_porosity"], o.metrics["crush_stress_Pa"])

        def shot(o):  # ball radius and speed
            return o.metrics["indenter_radius_m"], o.metrics["speed_m_per_s"]

        def key(o):
            return (*shot(o), material(o))

        def label(mat):
            return (f"columns x{mat[0]:g}, interface x{mat[1]:g}"
                    + (f", {100 * mat[2]:g} % pores" if mat[2] else "")
                    + (f", crush at {mat[3] / 1e6:g} MPa" if mat[3] else ""))

        mats = sorted({material(o) for o in impacts})
        fig, axes = plt.subplots(1, len(mats), figsize=(5.2 * len(mats), 4), sharey=True,
                                 squeeze=False)
        top = cfg.scene.top_coat_thickness_m * 1e6
        for ax, mat in zip(axes[0], mats):
            sel = [o for o in impacts if material(o) == mat]
            e = np.array([o.metrics["impact_energy_J_per_m"] for o in sel]) * 1e3
            ax.plot(e, [o.metrics["crack_depth_90_m"] * 1e6 for o in sel], "o",
                    label="90 % of cracks within (µm)")
            ax.plot(e, [o.metrics["longest_debond_m"] * 1e6 for o in sel], "s",
                    label="longest debond (µm)")
            for o, x in zip(sel, e):
                ax.annotate(f"R{o.metrics['indenter_radius_m'] * 1e6:g} v{o.metrics['speed_m_per_s']:g}: "
                            f"{o.metrics['mode']}", (x, o.metrics["crack_depth_90_m"] * 1e6),
                            fontsize=7, xytext=(4, 4), textcoords="offset points")
            ax.axhline(0.75 * top, color="0.5", ls="--", lw=0.8)
            ax.axhline(0.5 * top, color="0.5", ls=":", lw=0.8)
            ax.set_xscale("log")
            ax.set_xlabel("impact kinetic energy per unit thickness (mJ/m)")
            ax.set_title(label(mat), fontsize=9)
        axes[0][0].set_ylabel("µm")
        axes[0][0].legend(fontsize=7)
        page.figure(fig, "impact_modes", "Impacts: crack depth (90 % of the cracks) and longest "
                    "interface debond against the impact energy, with the damage mode, one panel "
                    "per material (bond strengths inside the columns and across the interface, "
                    "as factors on the calibrated coating's, and the share of column discs left "
                    "out as pores); dashed: 3/4 of the top coat (mode III above), dotted: 1/2 "
                    "(mode II needs its cracks above it and the material under the contact "
                    f"compacted by more than {100 * COMPACTION_MIN_FRACTION:g} % of the zone's "
                    "area and three noise levels; the compaction is in the tables).")
        plt.close(fig)
        shots = sorted({shot(o) for o in impacts})
        by = {key(o): o for o in impacts}
        energy = {shot(o): o.metrics["impact_energy_J_per_m"] for o in impacts}
        page.table("Damage mode of each impact for each material (bond strength inside the "
                   "columns and across the interface, factors on the calibrated coating's; "
                   "share of column discs left out as pores)",
                   ["ball radius (µm)", "speed (m/s)", "energy (mJ/m)"]
                   + [label(m) for m in mats],
                   [[R * 1e6, v, energy[(R, v)] * 1e3]
                    + [by[(R, v, m)].metrics["mode"] if (R, v, m) in by else "" for m in mats]
                    for R, v in shots], csv_name="impact_modes.csv")
        _seed_repeats(outcomes, impacts, key, label, page)
    if pressed:
        page.note(f"The window ends with the ball still pressed in (force above "
                  f"{100 * PRESSED_FORCE_SHARE:g} % of its peak) for {', '.join(pressed)}: the area "
                  "lost there includes the elastic part, so its mode II is not proven; lengthen "
                  "impact_duration_s (--set 'scene.impact_duration_s=4e-6').")
    modes = {o.metrics["mode"] for o in outcomes}
    missing = sorted({"I", "II", "III"} - modes)
    if len(outcomes) > 1 and missing and len(modes) > 1:
        most = max(outcomes, key=lambda o: o.metrics["compaction_end_m2"] / o.metrics["compaction_zone_area_m2"])
        mm = most.metrics
        page.note(f"Mode(s) not produced by this set: {', '.join(missing)}.  The most compacted "
                  f"run, {most.spec.name}, lost {100 * mm['compaction_end_m2'] / mm['compaction_zone_area_m2']:.2f} % "
                  f"of the area under the contact ({mm['compaction_end_m2'] * 1e12:.0f} µm², noise "
                  f"{mm['compaction_noise_m2'] * 1e12:.0f} µm²); mode II needs "
                  f"{100 * COMPACTION_MIN_FRACTION:g} % and three noise levels.")
    if len(outcomes) > 1 and len(modes) == 1:
        deep = np.mean([o.metrics["crack_depth_90_m"] for o in outcomes])
        page.note(f"Every run is classified mode {modes.pop()}: this set does not separate the "
                  f"three damage modes.  90 % of the cracks lie within {deep * 1e6:.0f} µm of the "
                  f"surface on average (the top coat is "
                  f"{cfg.scene.top_coat_thickness_m * 1e6:.0f} µm).")
    page.table("Runs and their damage mode (rule: yade_scripts/indentation.py, damage_mode)",
               ["run", "particles", "max depth (µm)", "max force (N)", "tensile", "shear",
                "deepest crack (µm)", "90 % of cracks within (µm)", "densified area (µm²)",
                "of it under the contact (µm²)", "material area lost under the contact, deepest (µm²)",
                "lost at the end (µm²)", "its noise (µm²)", "lost at the end (% of the zone)",
                "crushed discs", "broken interface bonds",
                "delaminated: broken fraction x width (µm)", "longest debond (µm)",
                "impact energy (mJ/m)", "mode",
                "wall (s)"], rows, csv_name="runs.csv")
    page.metrics["runs"] = {o.spec.name: o.metrics for o in outcomes}


def _seed_repeats(outcomes, impacts, key_of, label, page) -> None:
    """The repeated impacts on other disc packings beside the first: is the mode robust?

    ``key_of(o)`` is (ball radius, speed, material) of a run.
    """
    reps = [o for o in outcomes if o.metrics["kind"] == "impact" and o not in impacts]
    rows, summary = [], []
    for o0 in impacts:
        key = key_of(o0)
        same = [o for o in reps if key_of(o) == key]
        if not same:
            continue
        group = [o0] + sorted(same, key=lambda o: o.spec.config.packing_seed)
        for o in group:
            m = o.metrics
            rows.append([f"R{key[0] * 1e6:g} v{key[1]:g}, {label(key[2])}",
                         o.spec.config.packing_seed,
                         m["densified_contact_area_m2"] * 1e12,
                         m["compaction_end_m2"] * 1e12, m["compaction_noise_m2"] * 1e12,
                         m["crack_depth_90_m"] * 1e6, m["longest_debond_m"] * 1e6, m["mode"]])
        modes = [o.metrics["mode"] for o in group]
        summary.append(f"R{key[0] * 1e6:g} µm at {key[1]:g} m/s ({label(key[2])}): "
                       f"{', '.join(modes)} over {len(group)} packings")
    if rows:
        page.table("The same impacts on other disc packings (packing_seed; the pores are "
                   "redrawn with it)", ["impact, material", "packing seed",
                                        "densified under the contact, deepest (µm², grid)",
                                        "material area lost under the contact, end (µm²)",
                                        "its noise (µm²)",
                                        "90 % of cracks within (µm)", "longest debond (µm)",
                                        "mode"], rows, csv_name="seed_repeats.csv")
        page.text("Mode across packings: " + "; ".join(summary) + ".")
        page.metrics["seed_repeats"] = summary


STUDY = Study(
    name="ch7",
    title="Image-based 2D DEM: indentation and impact of an EB-PVD coating (SPEC §3)",
    config_cls=IndentationStudyConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"scene": {"width_m": 300e-6, "top_coat_thickness_m": 100e-6,
                     "substrate_thickness_m": 50e-6, "radius_m": 5e-6, "params": "tbc",
                     "max_depth_m": 10e-6, "mass_scale": 100.0, "samples": 100},
           "quasistatic_radii_m": (100e-6, 25e-6),
           "impacts": ((10e-6, 20.0), (10e-6, 300.0), (50e-6, 10.0)),
           "impact_materials": (("crushable-columns", 10.0, 10.0, 0.2, CRUSH_STRESS_PA),),
           "seed_repeats": ((10e-6, 300.0, "crushable-columns"),), "repeat_seeds": (1,)},
    description=__doc__,
)
