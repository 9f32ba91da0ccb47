"""SPH abrasive water jet on a ZrO2 coating (SPEC §5).

Design matrix: A) abrasive 1 and 3 wt % at 30°; B) 1 wt % at 30, 45, 60, 90° (from the
surface); each angle also water-only (0 wt %), which separates the water's share of the
erosion; C) 1 wt % at 30° for four exposure times, from the time scaling below; G) one grain
of the jet on the dry coating at each angle of B (the abrasive's share, see below), with a
resolution series at 30° and 90°, a boundary check (series G's absorbing target against fixed
faces and the SPEC target) with the absorbing layer's own check, and a pair per angle of
``grain_pair_angles_deg`` that puts a 2D cylinder beside a 3D sphere on the same target section
(what the plane-strain reduction changes). Extra: a resolution series of the jet at 1 wt %, 30°
(speed against accuracy).

Models: the jet, :mod:`sph_scenes.awj` (2D plane strain, water MG + viscosity, alumina discs
MG + elastic, ZrO2 JH-2, all faces but the top fixed); the grain, :mod:`sph_scenes.awj_grain`
(the same target material and grain material, a 25 µm disc at 300 m/s, 600 ns after contact, dx
2.5 µm, on 300 × 150 µm with a 200 µm absorbing layer outside its sides and bottom, see below).
Eroded = coating particles whose density fell below the initial one (by 2 %) or that left the
surface (SPEC).

Why series G's target absorbs: fixed faces (SPEC §5: all but the top) are rigid walls that send
the impact's stress wave back within the window; the reflected tension opens the damaged
material, which the density-drop rule counts as eroded, so with fixed faces ER measures the
domain as much as the impact (below: 1.6–3.6× the absorbing value). A real coating sends the
wave on into its substrate: zirconia and a nickel superalloy have nearly the same acoustic
impedance (ρc ≈ 3.9e7 and 4.6e7 kg/(m² s), amplitude reflection 0.08) and the substrate is
millimetres thick, so the absorbing layer (:mod:`sph_ext.absorbing`) is the closer model. The
SPEC target is kept as the boundary check.

Why series G: in the jet runs the grains add no erosion. The water-only runs erode 89–110 % of
what the 1 wt % runs erode, and at the end of the window the grains sit 1.5–8.7 particle
spacings above the coating, having kept 66–89 % of their kinetic energy at 30–60° (they ride
the wall jet) and none at 90° (they stop on a cushion of water particles 3.2 spacings thick:
SPH bodies interact over the kernel range, and the squeeze film under a grain is not
resolved). The jet runs give the water's share; G gives the abrasive's, the water film under
the grain neglected.

Time scaling: a grain of mass m_g erodes ER m_g (ER = eroded / grain mass, kg/kg, both per
metre of depth in 2D, taken for the sphere of the same diameter); the SPEC abrasive flow ṁ =
12.9 g/s delivers ṁ / m_g grains a second, so the abrasive erosion rate is R_abr = ER ṁ and an
exposure t erodes R_abr t (grain impacts taken as independent: no overlap of craters, no
shielding). The water's share: ER_w = eroded by the water-only jet / water mass of its window,
at the water flow ṁ (1 − w)/w that carries w = 1 wt %. For Zeng–Kim, R_ZK = C ρ ṁ (V_p + V_f)/m
with the grain as a sphere of the disc diameter; C is fitted to R_abr over the angles of G.

Measured (jet: full matrix, 2026-12-16/17, 2 workers, the 11 jet runs in 87 min wall, the dx
2.5 µm run 87 min of it, the matrix runs 5.4–11.4 min each; series G and its checks:
2026-12-17, 2 workers, about 75 min wall, of which the two dx 1.25 µm runs ~26 min each
(157,116 particles) and the two SPEC-target runs 13–14 min each; a series G run at dx 2.5 µm
takes 160–200 s on 1 thread; all on the AMD EPYC VM with the scalar pair pass). The whole
full study, measured in one run on 2026-12-17 (Intel Xeon VM, cluster pass, 2 workers,
benchmarks/study_times.py): 34 runs in 1 h 34 min wall, 187 min of run time, the dx 2.5 µm jet
run 57 min of it. Goal 3 h.

* Series G (absorbing, dx 2.5 µm): ER by the SPEC rule = 1.37 / 2.33 / 3.96 / 4.92 kg/kg at
  30 / 45 / 60 / 90°, R_abr = 0.018–0.063 kg/s. Zeng–Kim's angle dependence follows with one
  constant: R_abr / R_ZK(C = 1) = 11.2 / 9.6 / 10.9 / 10.2, fitted C = 10.3 (90°/30° = 3.6).
  The fully damaged mass (D > 0.99) is 6.4 / 11.6 / 15.3 / 18.2 kg/kg, reaching 94–131 µm deep.
* Resolution (absorbing): at 90° ER 5.58 / 4.92 / 6.11 at dx 5 / 2.5 / 1.25 µm (+24 % over the
  last halving; the damaged mass 12.5 / 18.2 / 13.4 moves as much), at 30° 0 / 1.37 / 1.92
  (+40 %; damaged 1.4 / 6.4 / 5.7): not converged, so series G's values carry about ±25 % at
  90° and ±40 % at 30°; the 90°/30° ratio is 3.6 at dx 2.5 µm and 3.2 at 1.25 µm.
* Grid convergence (issue #24; ``make ch4-convergence``: series G alone at every angle at dx 5 /
  2.5 / 1.25 µm, 12 runs in 45 min 16 s on 2 workers of 1 thread, two of them cached, the dx 1.25
  µm runs 1,260-1,306 s each; AVX2-only AMD EPYC, 2026-12-25; ``reports/ch4-convergence/``).
  Production model (local JH-2 damage, plain AV, the pressure rule at the interface): ER eroded
  30° 0 / 1.37 / 1.92 (GCI of the finest 24 %), 45° 1.13 / 2.33 / 2.83 (16 %), 60° 2.44 / 4.07 /
  4.71 (10.8 %), 90° 5.58 / 4.99 / 6.08 (oscillatory); Zeng–Kim C 8.75 / 10.50 / 12.65, the
  changes growing (divergent). The fully damaged mass oscillates at every angle (90°: 12.5 /
  18.2 / 13.4); the two threshold-free measures do no better (sum m D equals it to 0.1 %: the
  local damage is all or nothing; the crack volume converges at 45° and 60°, GCI 1.8 % and 3.2 %,
  not at 30° and 90°), and the crater is none (the grain rebounds and the damaged surface swells:
  no top-row particle ends below its start by more than 0.04 µm). The dx 5 µm level (5 particles
  across the grain) is outside the asymptotic range everywhere (30°: nothing eroded).
  With the combination that converged ch3's 200 m/s crater (``make ch4-convergence-nonlocal-contact``:
  nonlocal JH-2 damage over R = 5 µm, Balsara's switch, surface contact; 30° and 90° first, 6 runs
  in 26 min 07 s, the 1.25 µm runs 1,378 / 1,392 s, 1.07× the local ones; 45° and 60° added on
  2026-12-25, 6 runs in 31 min 07 s, the 1.25 µm runs 1,652 / 1,691 s beside a short probe run;
  same machine, perfect lattice, one run per point): the damaged mass converges, sum m D 30° 10.1 /
  26.0 / 31.2 (p 1.6, GCI 9.9 %), 45° 9.9 / 37.9 / 47.2 (p 1.6, GCI 12.2 %), 60° 16.9 / 46.2 / 52.1
  (p 2.3, GCI 3.5 %), 90° 19.4 / 55.9 / 57.5 (p 4.5, GCI 0.16 %); ER damaged (D > 0.99) 30° 10.1 /
  24.5 / 29.8 (GCI 12.7 %), 45° 9.8 / 36.0 / 45.2 (13.8 %), 60° 16.8 / 44.2 / 49.9 (3.8 %), 90° 19.3
  / 53.0 / 55.3 (0.39 %). Zeng–Kim C fitted over the four angles: of sum m D 43.4 / 127.6 / 140.7
  (p 2.7, Richardson 143.2, GCI 2.2 %), of ER damaged 43.3 / 121.2 / 135.1 (GCI 2.8 %), both within
  the 10 % goal; over 30° and 90° alone it was 42.7 / 121.4 / 127.1 (GCI 0.43 %), so the middle
  angles, which converge more slowly, set the uncertainty. Each angle's sum m D meets the goal at
  30° (9.9 %; the count D > 0.99 there: 12.7 %), 60° and 90°, and misses it at 45° (12.2 %); the next refinement, dx 0.625 µm, is about 630,000 particles and 8 × 1,400 s a run.
  ER eroded (the SPEC rule) converges at 30° (4.09 / 5.42 / 5.63, p 2.7, GCI 0.85 %) but diverges at
  45° (4.27 / 5.29 / 7.19), 60° (4.53 / 8.10 / 13.68) and 90° (5.40 / 6.12 / 14.85), and its C with
  it (13.2 / 17.8 / 33.1). Why the rule fails there: it
  counts density 2 % down, i.e. the dilation of material already fractured, and fractured JH-2
  has no tensile strength, so it goes on opening for as long as the unloading pulls on it: at 90°
  the damaged mass is flat after 300 ns (within 4 % at both fine dx), the eroded count doubles
  from 180 to 600 ns at dx 1.25 µm (4.8 → 14.9) where at 2.5 µm it grows 1.5× (4.0 → 6.1). The
  count depends on the window's end and on dx; the damaged mass is the converging measure of
  what a grain comminutes. The averaging radius is a material length the SPEC does not give
  (R = 5 µm here, as in ch3, where the crater moves 5–20 % between R = 2.5 and 10 µm): the values
  converge for that R, they are not calibrated. Nothing of this is in production yet (the
  combination changes ER damaged 2–4× at dx 2.5 µm); adopting it needs the rest of series G and
  its checks redone with it and R tied to a measured fracture length. The penalty contact also
  costs energy accuracy: the balance error is 1.2 / 0.6 / 0.4 % at dx 5 / 2.5 / 1.25 µm (first
  order) against 5e-5 without it.
  The earlier series on the fixed 300 × 150 µm target reached dx
  0.625 µm: 6.45 / 12.8 / 8.82 / 8.78 at 5 / 2.5 / 1.25 / 0.625 µm at 90°, 0 / 4.92 / 3.12 / 4.20
  at 30° (with the layer dx 0.625 µm is 630,000 particles, several hours a run here).
* Boundary check (dx 2.5 µm; ER absorbing / fixed 300 × 150 µm / SPEC 2000 × 500 µm): 90°:
  4.92 / 12.76 / 7.91; 30°: 1.37 / 4.92 / 1.39. The SPEC target equals the absorbing one at 30°
  (1.02×) and gives 1.61× at 90°, where its fixed bottom 500 µm down sends the normal-incidence
  wave straight back; the small fixed target gives 3.6× and 2.6×. The fully damaged mass moves
  far less: 18.2 / 19.3 / 18.9 at 90°, 6.4 / 10.5 / 6.5 at 30°. Zeng–Kim C fitted over 30° and
  90° at this dx: 10.2 absorbing, 16.1 SPEC target, 27.2 small fixed target (the series G of
  2026-12-16, fixed faces at dx 1.25 µm, had C = 20.4: an overstatement by the reflections).
* Absorbing-layer check (90°, dx 2.5 µm): L = 100 / 200 / 300 / 400 µm at strength ζ_max L / c
  = 30: ER 10.1 / 4.92 / 5.07 / 5.05 (the layer converges from 200 µm on, 2–3 %); at L = 200 µm,
  strength 15 / 30 / 60: 4.01 / 4.92 / 7.43 (too steep a layer reflects at its gradient); an
  inner target twice as deep (300 × 300 µm, ad hoc) gives 5.49. ER 4.0–5.5 is the layer's own
  uncertainty; the damaged mass is 18.2–18.5 in every variant and the layer takes 4.0–4.6 % of
  the grain's energy (none of the eroded particles lie in it).
* ER counts the cracked and dilated zone (density 2 % down), an upper bound of what the jet
  removes; the mass lifted above the surface alone (ER detached) is 0.26 / 0.41 / 0.52 / 0.48
  kg/kg in series G and 1.07 at 90°, dx 1.25 µm: a lower bound, not converged. The eroded
  particles lie near the surface (within 78 µm on the fixed target, 99th percentile), yet the
  fixed bottom 150 µm down sets how many there are: the wave it reflects opens them (an
  earlier reading of this study, that the bottom barely touches ER because no eroded particle
  lies near it, was wrong).
* 2D cylinder against 3D sphere (``grain_pair``: dx 5 µm on the 300 × 150 µm section with
  fixed faces, 300 µm square in 3D, 600 ns; measured 2026-12-17 before series G took its layer): per unit grain mass the sphere erodes 0.75 (90°) and 0.54 (60°)
  of what the cylinder erodes (ER 4.81 against 6.45, 1.88 against 3.48; 0.71 and 0.51 per
  lattice-carried mass), its fully damaged mass is 0.46 / 0.44 of the cylinder's and it lifts
  little (ER detached 0.10 / 0 against 0.70 / 0.35); its damage reaches 17.5 µm deep against
  63–68 µm (the sphere's stress field decays faster). So series G's plane-strain ratios overstate
  a spherical grain's by about 1.3–2× (on fixed faces; with the layer the 3D target would be 1.4
  million particles). Measured at 5 particles across the grain; the 3D runs took 1322–
  1327 s each on one thread (108,056 particles, sharing the 2 cores with three other jobs).
* The same pair on 200 × 100 µm (200 µm square in 3D, an earlier default): ER 7.67 / 5.23 (2D)
  and 5.54 / 2.56 (3D) at 90 / 60°, so the 3D/2D ratio holds (0.72 / 0.49) while ER itself
  drops 13–33 % from the smaller to the 300 × 150 µm fixed target at dx 5 µm.
* Fixed target size (ad hoc, dx 2.5 µm, 90°): ER 12.8 / 11.5 / 10.2 on 300 × 150 / 450 × 225 /
  600 × 300 µm, 13.8 / 13.4 on 600 / 900 × 150 µm, 10.5 on 300 × 300 µm and 7.9 on the SPEC
  2000 × 500 µm: the depth of the fixed bottom sets it; the absorbing layer removes that
  dependence (the layer check above).
* Water share (jet, dx 5 µm): 0.082–0.093 kg/s, not converged: the jet's eroded mass halves
  with each halving of dx (3.45e-5, 1.67e-5, 0.90e-5 kg/m at 10, 5, 2.5 µm, 1 wt % at 30°),
  the pit being 2–3 particle spacings deep at every resolution: the eroded criterion marks the
  surface layer the water hammer damages, one or two particles thick. The water share is an
  upper bound that falls with dx.
* Jet boundary check (``jet_layer_check_*``: 90°, water only and 1 wt %, dx 5 µm, measured
  2026-12-17): the scene's fixed-face 1000 × 250 µm target against the same target with a 250 µm
  absorbing layer outside its sides and bottom (fixed / absorbing). The eroded mass at the end,
  which the rates and the water share use: water only 1.96e-5 / 2.12e-5 kg/m (+8 %), 1 wt %
  2.19e-5 / 2.24e-5 kg/m (+2 %); the water's share 0.89 / 0.95. So the jet's eroded mass and the
  water share carry no reflection bias (unlike series G's grain), and the pit is the same (9.9–
  10.0 µm deep, 440–500 µm wide). What the fixed faces do inflate is the transient and the
  damage: the cumulative ("ever eroded") mass is 7.2e-5 / 3.3e-5 kg/m (water) and 7.5e-5 /
  3.3e-5 (1 wt %), 2.2×, most of it within the first microsecond; the fully damaged mass is
  2.06e-4 / 4.86e-5 and 1.92e-4 / 5.12e-5 kg/m, about 4× (the damaged mass counts the whole
  target, but no damaged particle lies in the layer). The jet runs' damaged mass describes the
  fixed block, not a coating on a substrate. The layer takes 0.26–0.27 % of the jet's
  energy, and no eroded particle lies in it. Wall time on one thread each (two jobs on the 2
  cores): 460 / 837 s (water), 590 / 1149 s (1 wt %); 41,200 particles with the layer.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sph_scenes.awj import AWJConfig
from sph_scenes.awj_grain import GrainImpactConfig
from studies._speed_accuracy import (ConvergenceQuantity, convergence_chart, convergence_record, convergence_records,
                                     convergence_table, layer_cost, resolution_cost)
from tbcrun import Config, RunSpec, Study, param
from tbcrun.config import replace

ZK = dict(rho_p_kg_m3=3420.0, sigma_f_Pa=23e9, E_Pa=2 * 95.31e9 * 1.22, f_w=6.65e-4, gamma_J_m2=5.8,
          grain_size_m=12e-6)
MDOT_KG_S = 12.9e-3


@dataclass(frozen=True)
class AWJStudyConfig(Config):
    scene: AWJConfig = param(AWJConfig())
    concentrations_wt_percent: tuple[float, ...] = param((1.0, 3.0), unit="%", doc="series A at 30°", gt=0.0)
    angles_deg: tuple[float, ...] = param((30.0, 45.0, 60.0, 90.0), unit="deg", doc="series B at 1 wt %",
                                          gt=0.0, le=90.0)
    water_only: bool = param(True, doc="water-only run at each angle")
    exposure_times_s: tuple[float, ...] = param((1.0, 2.0, 5.0, 10.0), unit="s", doc="series C exposure times", gt=0.0)
    abrasive_flow_kg_per_s: float = param(MDOT_KG_S, unit="kg/s", doc="abrasive flow of the SPEC jet", gt=0.0)
    resolution_dx_m: tuple[float, ...] = param((10e-6, 5e-6, 2.5e-6), unit="m",
                                               doc="dx of the resolution series (1 wt %, 30°)", gt=0.0)
    # series G's target: 300 x 150 µm with a 200 µm absorbing layer outside its sides and bottom (the coating
    # on a nearly impedance-matched substrate: the impact's wave leaves instead of coming back from fixed faces)
    # (dx 2.5 µm: 39,000 particles, ~3 min a run; at dx 1.25 µm the layer makes it 157,000 and ~40 min)
    grain: GrainImpactConfig = param(GrainImpactConfig(dx_m=2.5e-6, absorbing_layer_m=200e-6),
                                     doc="series G: one grain on the dry coating")
    grain_angles_deg: tuple[float, ...] = param((30.0, 45.0, 60.0, 90.0), unit="deg",
                                                doc="series G angles (empty: no grain runs)", gt=0.0, le=90.0)
    grain_resolution_dx_m: tuple[float, ...] = param((5e-6, 1.25e-6), unit="m",
                                                     doc="dx of the grain resolution series", gt=0.0)
    grain_resolution_angles_deg: tuple[float, ...] = param((30.0, 90.0), unit="deg", gt=0.0, le=90.0,
                                                           doc="angles of the grain resolution series (make "
                                                               "ch4-convergence: every series-G angle, so that the "
                                                               "Zeng-Kim C is fitted at each dx)")
    gci_goal: float = param(0.10, doc="goal for the GCI of the finest run (fraction)", gt=0.0, lt=1.0)
    # the 2D/3D pair on series G's 300 x 150 µm section with fixed faces (a layer 200 µm thick would
    # make the 3D target 1.4 million particles at dx 5 µm): the 3D sphere on a 300 × 300 × 150 µm target
    # (108,000 particles) costs about 15 min on 1 thread
    grain_pair: GrainImpactConfig = param(GrainImpactConfig(dx_m=5e-6, frames=0),
                                          doc="scene of the 2D/3D grain pair (its dim and angle are set per run)")
    grain_pair_angles_deg: tuple[float, ...] = param((90.0, 60.0), unit="deg", gt=0.0, le=90.0,
                                                     doc="angles of the 2D/3D grain pair (empty: none)")
    # the boundary check at one dx: series G's absorbing target against the same 300 x 150 µm with fixed faces
    # and the SPEC §5 target (2000 µm wide, 500 µm deep, fixed faces: 160,000 particles at dx 2.5 µm, about
    # 16 min a run on 1 thread)
    grain_target_check_angles_deg: tuple[float, ...] = param((30.0, 90.0), unit="deg", gt=0.0, le=90.0,
                                                             doc="angles of the boundary check (empty: none)")
    grain_target_check_dx_m: float = param(2.5e-6, unit="m", doc="dx of the boundary check", gt=0.0)
    # the absorbing layer's own check (90°, the boundary check's dx): other thicknesses at the default
    # strength, other strengths at the default thickness
    grain_layer_check_thickness_m: tuple[float, ...] = param((100e-6, 300e-6, 400e-6), unit="m", gt=0.0,
                                                             doc="layer thicknesses of the layer check (empty: none)")
    grain_layer_check_strength: tuple[float, ...] = param((15.0, 60.0), gt=0.0,
                                                          doc="layer strengths zeta_max L / c of the layer check")
    spec_target_m: tuple[float, float] = param((2000e-6, 500e-6), unit="m", doc="SPEC §5 target width and depth",
                                               gt=0.0)
    # the jet's boundary check: jet runs on the scene's target with fixed faces against the same runs on the
    # target with an absorbing layer outside its sides and bottom (at dx 5 µm about twice the particles)
    jet_layer_check_angles_deg: tuple[float, ...] = param((90.0,), unit="deg", gt=0.0, le=90.0,
                                                          doc="angles of the jet boundary check (empty: none)")
    jet_layer_check_m: float = param(250e-6, unit="m", doc="absorbing-layer thickness of the jet boundary check",
                                     gt=0.0)
    jet_layer_check_wt_percent: tuple[float, ...] = param((0.0, 1.0), unit="%", ge=0.0, lt=100.0,
                                                          doc="abrasive fractions of the jet boundary check "
                                                              "(0: water only)")


def _n(wt, a):
    return f"w{wt:g}-a{a:g}"


def _g(a, dx=None):
    return f"grain{a:g}deg" + (f"-dx{dx * 1e6:g}um" if dx is not None else "")


def _layer(a, dx, L, strength):
    return _g(a, dx) + f"-layer{L * 1e6:g}um-s{strength:g}"


def _pair(a, dim):
    return f"pair{dim}d-grain{a:g}deg"


def design(cfg: AWJStudyConfig) -> list[RunSpec]:
    runs, names = [], set()

    def add(name, c, cost=1.0):
        if name not in names:
            names.add(name)
            runs.append(RunSpec(name, c, cost=cost))

    for wt in cfg.concentrations_wt_percent:
        add(_n(wt, 30.0), replace(cfg.scene, abrasive_wt_percent=wt, angle_deg=30.0))
    for a in cfg.angles_deg:
        add(_n(1.0, a), replace(cfg.scene, abrasive_wt_percent=1.0, angle_deg=a))
        if cfg.water_only:
            add(_n(0.0, a), replace(cfg.scene, abrasive_wt_percent=0.0, angle_deg=a, frames=0))
    for a in cfg.jet_layer_check_angles_deg:
        L = cfg.jet_layer_check_m
        sc = cfg.scene
        for wt in cfg.jet_layer_check_wt_percent:
            add(_n(wt, a), replace(sc, abrasive_wt_percent=wt, angle_deg=a) if wt > 0
                else replace(sc, abrasive_wt_percent=0.0, angle_deg=a, frames=0))
            add(_n(wt, a) + f"-layer{L * 1e6:g}um", replace(sc, abrasive_wt_percent=wt, angle_deg=a, frames=0,
                                                            absorbing_layer_m=L),
                cost=layer_cost(sc.target_width_m, sc.target_depth_m, L))
    for dx in cfg.resolution_dx_m:
        if math.isclose(dx, cfg.scene.dx_m):
            continue
        add(f"res-dx{dx * 1e6:g}um", replace(cfg.scene, dx_m=dx, abrasive_wt_percent=1.0, angle_deg=30.0, frames=0,
                                            abrasive_diameter_m=cfg.scene.abrasive_diameter_m),
            cost=resolution_cost(cfg.scene.dx_m, dx))
    g = cfg.grain

    def gcost(c: GrainImpactConfig) -> float:
        # particle-steps against a 300 x 150 µm target at dx 1.25 µm without a layer (~3 min on 1 thread)
        area = c.target_width_m * c.target_depth_m / (300e-6 * 150e-6)
        return 0.4 * area * layer_cost(c.target_width_m, c.target_depth_m, c.absorbing_layer_m) \
            * resolution_cost(1.25e-6, c.dx_m)

    def addg(name, c):
        add(name, c, cost=gcost(c))

    for a in cfg.grain_angles_deg:
        addg(_g(a), replace(g, angle_deg=a))
    for a in cfg.grain_resolution_angles_deg:
        for dx in cfg.grain_resolution_dx_m:
            if not math.isclose(dx, g.dx_m):
                addg(_g(a, dx), replace(g, angle_deg=a, dx_m=dx, frames=0))
    dx = cfg.grain_target_check_dx_m
    w, d = cfg.spec_target_m
    for a in cfg.grain_target_check_angles_deg:
        if not math.isclose(dx, g.dx_m):
            addg(_g(a, dx), replace(g, angle_deg=a, dx_m=dx, frames=0))
        addg(_g(a, dx) + "-fixed", replace(g, angle_deg=a, dx_m=dx, frames=0, absorbing_layer_m=0.0))
        addg(_g(a, dx) + "-spec-target", replace(g, angle_deg=a, dx_m=dx, frames=0, target_width_m=w, target_depth_m=d,
                                                 absorbing_layer_m=0.0))
    if g.absorbing_layer_m > 0:
        for L in cfg.grain_layer_check_thickness_m:
            addg(_layer(90.0, dx, L, g.absorbing_strength), replace(g, angle_deg=90.0, dx_m=dx, frames=0, absorbing_layer_m=L))
        for st in cfg.grain_layer_check_strength:
            addg(_layer(90.0, dx, g.absorbing_layer_m, st), replace(g, angle_deg=90.0, dx_m=dx, frames=0,
                                                                    absorbing_strength=st))
    for a in cfg.grain_pair_angles_deg:
        p = cfg.grain_pair
        add(_pair(a, 3), replace(p, angle_deg=a, dim=3), cost=0.05 * p.target_width_m / p.dx_m)
        add(_pair(a, 2), replace(p, angle_deg=a, dim=2), cost=0.05)
    return runs


def execute(run_cfg, ctx) -> dict:
    if isinstance(run_cfg, GrainImpactConfig):
        from sph_scenes.awj_grain import run as run_grain

        return run_grain(run_cfg, ctx.outdir, progress=ctx.progress)
    from sph_scenes.awj import run

    return run(run_cfg, ctx.outdir, progress=ctx.progress)


def zeng_kim_ratio(cfg: AWJStudyConfig, angle_deg: float, diameter_m: float | None = None,
                   speed_m_per_s: float | None = None) -> float:
    """Zeng–Kim eroded mass per abrasive mass ρ V_T / m with C = 1 [kg/kg] (V_p clipped at 0), for a
    sphere of ``diameter_m`` at ``speed_m_per_s`` (default: the jet scene's grain and jet speed)."""
    from tbc_analysis.analytic.erosion import sphere_mass, zeng_kim_volumes

    d = cfg.scene.abrasive_diameter_m if diameter_m is None else diameter_m
    v = cfg.scene.jet_speed_m_per_s if speed_m_per_s is None else speed_m_per_s
    m = float(sphere_mass(d, 3420.0))
    vol = zeng_kim_volumes(m, v, angle_deg, clip_negative=True, **ZK)
    return 5850.0 * float(vol.V_T_m3) / m


def report(cfg: AWJStudyConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sph_scenes.awj import pit_profile

    pair_runs = [o for o in outcomes if o.spec.name.startswith("pair")]
    target_runs = [o for o in outcomes if isinstance(o.spec.config, GrainImpactConfig)
                   and (o.spec.name.endswith(("-spec-target", "-fixed")) or "-layer" in o.spec.name)]
    grain_runs = [o for o in outcomes if isinstance(o.spec.config, GrainImpactConfig)
                  and o not in pair_runs and o not in target_runs]
    jet_layer_runs = [o for o in outcomes if not isinstance(o.spec.config, GrainImpactConfig)
                      and o.spec.config.absorbing_layer_m > 0]
    outcomes = [o for o in outcomes if not isinstance(o.spec.config, GrainImpactConfig) and o not in jet_layer_runs]
    by = {o.spec.name: o for o in outcomes}
    for o in outcomes:   # the pit from the saved final state (2-dx bins), same rule as the scene
        f = np.load(o.folder.path / "fields.npz")
        nt = int(f["n_target"])
        pit = pit_profile(f["final_x_m"][:nt], f["eroded"], o.spec.config.dx_m, o.spec.config.target_width_m)
        o.metrics.update(pit_depth_m=pit["pit_depth_m"], pit_width_m=pit["pit_width_m"], deepest_x_m=pit["deepest_x_m"])
        o.metrics["_profile"] = (pit["profile_x_m"], pit["profile_depth_m"])
    metrics = {}
    if outcomes:
        _jet_pits(cfg, outcomes, page, plt)
    _jet_rates_and_resolution(cfg, outcomes, by, page, metrics, plt)
    if grain_runs:
        _grain_report(cfg, grain_runs, by, page, metrics, plt)
    if pair_runs:
        _grain_pair_report(cfg, pair_runs, page, metrics)
    if target_runs:
        _grain_target_report(cfg, target_runs, {o.spec.name: o for o in grain_runs}, page, metrics)
    if jet_layer_runs:
        _jet_layer_report(cfg, jet_layer_runs, by, page, metrics)
    page.metrics.update(metrics)
    page.metrics["runs"] = {o.spec.name: {k: v for k, v in o.metrics.items() if k != "_profile"}
                            for o in outcomes + grain_runs + pair_runs + target_runs + jet_layer_runs}


def _jet_pits(cfg: AWJStudyConfig, outcomes, page, plt) -> None:
    """The jet runs' table, pit profiles and eroded mass against time."""
    sc = cfg.scene
    page.text(f"2D plane strain, dx = {sc.dx_m * 1e6:g} µm, target {sc.target_width_m * 1e6:g} × "
              f"{sc.target_depth_m * 1e6:g} µm, jet {sc.nozzle_diameter_m * 1e6:g} µm wide and "
              f"{sc.jet_length_m * 1e6:g} µm long at {sc.jet_speed_m_per_s:g} m/s, abrasive discs of "
              f"{sc.abrasive_diameter_m * 1e6:g} µm. Masses per metre of depth (kg/m). ParaView: each run "
              "folder's `vtu/series.pvd` (body 0 coating, 1 water, 2 abrasive; damage, density).")
    rows = []
    for o in outcomes:
        m = o.metrics
        er = m["eroded_mass_kg_per_m"] / m["abrasive_mass_kg_per_m"] if m["abrasive_mass_kg_per_m"] > 0 else float("nan")
        rows.append([o.spec.name, m["angle_deg"], m["abrasive_wt_percent"], m["realised_wt_percent"], m["n_grains"],
                     m["t_end_s"] * 1e6, m["eroded_mass_kg_per_m"], m["eroded_mass_cumulative_kg_per_m"], er,
                     m["pit_depth_m"] * 1e6, m["pit_width_m"] * 1e6, m["deepest_x_m"] * 1e6, m["n_particles"],
                     o.wall_time_s])
    page.heading("Pits and eroded mass")
    page.table("Runs", ["run", "angle (°)", "wt %", "realised wt %", "grains", "window (µs)", "eroded (kg/m)",
                        "eroded, cumulative (kg/m)", "ER = eroded / abrasive (kg/kg)", "pit depth (µm)",
                        "pit width (µm)", "deepest point x (µm)", "particles", "wall (s)"], rows, csv_name="awj_runs.csv")
    fig, ax = plt.subplots(1, 2, figsize=(13, 4))
    for o in outcomes:
        if o.spec.name.startswith("res-"):
            continue
        f = np.load(o.folder.path / "fields.npz")
        px, pd = o.metrics["_profile"]
        l, = ax[0].plot(px * 1e6, -pd * 1e6, label=o.spec.name)
        ax[1].plot(f["h_time_s"] * 1e6, f["h_eroded_mass_kg"], color=l.get_color(), label=o.spec.name)
        ax[1].plot(f["h_time_s"] * 1e6, f["h_eroded_mass_cumulative_kg"], ":", color=l.get_color())
    ax[0].set_xlabel("x (µm)"); ax[0].set_ylabel("pit surface (µm)"); ax[0].legend(fontsize=6)
    ax[1].set_xlabel("simulated time (µs)"); ax[1].set_ylabel("eroded mass (kg/m)")
    ax[1].set_title("solid: eroded now, dotted: ever eroded")
    page.figure(fig, "pits_eroded", "Pit cross-section profiles at the end of the window; eroded mass against "
                "simulated time.")
    plt.close(fig)


def _jet_rates_and_resolution(cfg: AWJStudyConfig, outcomes, by, page, metrics, plt) -> None:
    """The jet's erosion rate against angle (Zeng–Kim fit), exposure series and resolution series."""
    from tbc_analysis.analytic.erosion import fit_zeng_kim_efficiency

    mdot = cfg.abrasive_flow_kg_per_s
    # erosion rate against angle, Zeng-Kim fit
    ang = [a for a in cfg.angles_deg if _n(1.0, a) in by]
    if ang:
        er_tot = np.array([by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"] / by[_n(1.0, a)].metrics["abrasive_mass_kg_per_m"]
                           for a in ang])
        er_w = np.array([by[_n(0.0, a)].metrics["eroded_mass_kg_per_m"] if _n(0.0, a) in by else 0.0 for a in ang])
        er_abr = np.array([(by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"] - w) / by[_n(1.0, a)].metrics["abrasive_mass_kg_per_m"]
                           for a, w in zip(ang, er_w)])
        zk = np.array([zeng_kim_ratio(cfg, a) for a in ang])
        C = fit_zeng_kim_efficiency(er_abr * mdot, zk * mdot) if np.any(zk > 0) else float("nan")
        C_tot = fit_zeng_kim_efficiency(er_tot * mdot, zk * mdot) if np.any(zk > 0) else float("nan")
        metrics["erosion_vs_angle"] = dict(angles_deg=ang, rate_total_kg_per_s=(er_tot * mdot).tolist(),
                                           rate_abrasive_share_kg_per_s=(er_abr * mdot).tolist(),
                                           zeng_kim_C1_kg_per_s=(zk * mdot).tolist(),
                                           C_fitted_abrasive_share=C, C_fitted_total=C_tot)
        fig, ax = plt.subplots(figsize=(6.5, 4))
        ax.plot(ang, er_tot * mdot, "o-", label="SPH, water + abrasive")
        ax.plot(ang, er_abr * mdot, "s-", label="SPH, abrasive share (minus water-only run)")
        ax.plot(ang, C * zk * mdot, "k--", label=f"Zeng–Kim, C = {C:.3g} (fitted to the abrasive share)")
        ax.set_xlabel("jet angle from the surface (°)"); ax.set_ylabel("erosion rate at ṁ = 12.9 g/s (kg/s)")
        ax.legend(fontsize=7)
        page.heading("Erosion rate against angle")
        page.figure(fig, "rate_vs_angle", "Erosion rate against angle (time scaling: R = ER ṁ) beside Zeng–Kim "
                    "with its efficiency C fitted (V_p clipped at 0).")
        plt.close(fig)
        bad = [a for a, b in zip(ang, er_abr) if b <= 0.0]
        if bad or not C > 0.0:
            ratio = [w / by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"] for a, w in zip(ang, er_w)]
            grains = sorted({by[_n(1.0, a)].metrics["n_grains"] for a in ang})
            page.note(f"The abrasive share is not resolved: the water-only runs erode {min(ratio):.0%}–"
                      f"{max(ratio):.0%} of what the 1 wt % runs erode, and the share is ≤ 0 at "
                      f"{', '.join(f'{a:g}°' for a in bad) or 'no angle'}; the fitted C = {C:.3g} is then "
                      "not an efficiency of the abrasive. The window carries "
                      f"{' or '.join(str(g) for g in grains)} grains, and the eroded criterion (density 2 % "
                      "below the initial, or above the surface) also counts the coating the water alone damages. "
                      "Series G below measures the abrasive's share from single grains.")
            metrics["erosion_vs_angle_unresolved"] = {"angles_share_le_0_deg": bad, "water_over_total": ratio}
        page.table("Erosion rate against angle", ["angle (°)", "R total (kg/s)", "R abrasive share (kg/s)",
                                                  "Zeng–Kim C=1 (kg/s)", "Zeng–Kim fitted (kg/s)"],
                   [[a, t * mdot, b * mdot, z * mdot, C * z * mdot] for a, t, b, z in zip(ang, er_tot, er_abr, zk)],
                   csv_name="rate_vs_angle.csv")
    if _n(1.0, 30.0) in by:
        m = by[_n(1.0, 30.0)].metrics
        er = m["eroded_mass_kg_per_m"] / m["abrasive_mass_kg_per_m"]
        mdot_w = water_flow_kg_per_s(cfg)          # water flow that carries 1 wt % abrasive
        page.heading("Exposure times (series C, 1 wt %, 30°)")
        page.text(f"Time scaling: the {m['t_end_s'] * 1e6:.2f} µs window delivers {m['abrasive_mass_kg_per_m']:.3e} kg/m "
                  f"of abrasive (realised {m['realised_wt_percent']:.2f} wt %) and erodes {m['eroded_mass_kg_per_m']:.3e} "
                  f"kg/m (ER = {er:.3g} kg/kg). The window is the equivalent of {m['abrasive_mass_kg_per_m'] / mdot:.3e} s "
                  "of the SPEC abrasive flow per metre of jet depth. Because the window's water-to-abrasive ratio is not "
                  "the nominal one, an exposure t is scaled per phase: m(t) = ER_abr ṁ t + ER_w ṁ_w t, with ER_abr = "
                  "(eroded − eroded by water alone)/m_abr, ER_w = eroded by water alone / water mass (the 0 wt % run) "
                  f"and ṁ_w = ṁ (1 − w)/w = {mdot_w:.3g} kg/s at w = 1 %.")
        rows_e, e_abr, e_w = [], None, None
        if _n(0.0, 30.0) in by:
            er_w = water_erosion_ratio(by, 30.0)
            er_a = (m["eroded_mass_kg_per_m"] - er_w * m["water_mass_kg_per_m"]) / m["abrasive_mass_kg_per_m"]
            e_abr = [er_a * mdot * t for t in cfg.exposure_times_s]
            e_w = [er_w * mdot_w * t for t in cfg.exposure_times_s]
            rows_e = [[t, a, b, a + b, er * mdot * t] for t, a, b in zip(cfg.exposure_times_s, e_abr, e_w)]
            jet_note = (" The jet's abrasive share is not resolved (its grains add no erosion, see series G): "
                        "series G gives the split used for the exposure series." if er_a <= 0.0 else "")
            page.table("Eroded mass against exposure time, split from the jet runs" + jet_note,
                       ["exposure (s)", "abrasive share (kg)", "water share (kg)", "total (kg)", "unsplit ER ṁ t (kg)"],
                       rows_e, csv_name="exposure.csv")
        else:
            page.table("Eroded mass against exposure time (unsplit ER ṁ t)", ["exposure (s)", "eroded mass (kg)"],
                       [[t, er * mdot * t] for t in cfg.exposure_times_s], csv_name="exposure.csv")
        metrics["exposure"] = dict(ER_kg_per_kg=er, times_s=list(cfg.exposure_times_s),
                                   eroded_unsplit_kg=[er * mdot * t for t in cfg.exposure_times_s],
                                   eroded_abrasive_share_kg=e_abr, eroded_water_share_kg=e_w)
    res = sorted([o for o in outcomes if o.spec.name.startswith("res-")] +
                 ([by[_n(1.0, 30.0)]] if _n(1.0, 30.0) in by else []), key=lambda o: -o.metrics["dx_m"])
    if len(res) > 1:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        er = [o.metrics["eroded_mass_kg_per_m"] / o.metrics["abrasive_mass_kg_per_m"] for o in res]
        w = [o.metrics["engine_wall_s"] for o in res]
        ax.plot(w, er, "o-")
        for o, x, y in zip(res, w, er):
            ax.annotate(f"dx {o.metrics['dx_m'] * 1e6:g} µm", (x, y), fontsize=7)
        ax.set_xscale("log"); ax.set_xlabel("wall time (s, 1 thread)"); ax.set_ylabel("ER (kg/kg)")
        page.heading("Speed against accuracy")
        page.figure(fig, "speed_accuracy", "Erosion ratio at 1 wt %, 30° against wall time, one point per resolution.")
        plt.close(fig)
        page.text("Chosen: quick dx = 10 µm (20 particles across the jet, 4 across the 40 µm grain: pipeline "
                  "and trends, ~20–40 s a run), full dx = 5 µm (40 across the jet, 5 across a 25 µm grain); "
                  "dx = 2.5 µm (full series) is the accuracy reference.")
        page.table("Resolution series (1 wt %, 30°)", ["dx (µm)", "particles", "eroded (kg/m)", "ER (kg/kg)",
                                                       "pit depth (µm)", "pit depth / dx", "wall (s, 1 thread)"],
                   [[o.metrics["dx_m"] * 1e6, o.metrics["n_particles"], o.metrics["eroded_mass_kg_per_m"], e,
                     o.metrics["pit_depth_m"] * 1e6, o.metrics["pit_depth_m"] / o.metrics["dx_m"], x]
                    for o, e, x in zip(res, er, w)], csv_name="resolution.csv")
        m2, m1 = (o.metrics["eroded_mass_kg_per_m"] for o in res[-2:])
        if abs(m1 - m2) > 0.2 * abs(m2):
            depth = [o.metrics["pit_depth_m"] / o.metrics["dx_m"] for o in res]
            page.note(f"The eroded mass is not converged in dx: {m2:.3g} → {m1:.3g} kg/m "
                      f"({m1 / m2 - 1:+.0%}) from dx {res[-2].metrics['dx_m'] * 1e6:g} to "
                      f"{res[-1].metrics['dx_m'] * 1e6:g} µm, and the pit is {min(depth):.1f}–{max(depth):.1f} "
                      "particle spacings deep at every resolution: the eroded layer is set by the particle size, "
                      "so the eroded masses, rates and the fitted C of this page scale with dx.")
        metrics["resolution"] = [dict(dx_m=o.metrics["dx_m"], ER=e, wall_s=x,
                                      eroded_kg_per_m=o.metrics["eroded_mass_kg_per_m"],
                                      pit_depth_m=o.metrics["pit_depth_m"]) for o, e, x in zip(res, er, w)]


def _jet_layer_report(cfg: AWJStudyConfig, layer_runs, by, page, metrics) -> None:
    """The jet's boundary check: jet runs on the fixed-face target against the same runs on a target
    with an absorbing layer outside its sides and bottom, and the water's share with either."""
    rows, out = [], {}
    for o in sorted(layer_runs, key=lambda o: o.spec.config.angle_deg):
        ref = by.get(o.spec.name.split("-layer")[0])
        for r in ([ref] if ref else []) + [o]:
            m = r.metrics
            L = r.spec.config.absorbing_layer_m
            rows.append([r.spec.name, "fixed faces" if L == 0 else f"absorbing {L * 1e6:g} µm", m["angle_deg"],
                         m["n_particles"], m["eroded_mass_kg_per_m"], m["eroded_mass_cumulative_kg_per_m"],
                         m["damaged_mass_kg_per_m"], m["pit_depth_m"] * 1e6, m["pit_width_m"] * 1e6,
                         m.get("eroded_in_layer_share", 0.0),
                         max(0.0, m.get("absorbed_energy_J_per_m", 0.0)) / m["kinetic_energy_0_J_per_m"],
                         m["energy_balance_rel"], r.wall_time_s])
        if ref:
            a, b = ref.metrics, o.metrics
            out[ref.spec.name] = dict(
                layer_m=o.spec.config.absorbing_layer_m,
                eroded_fixed_kg_per_m=a["eroded_mass_kg_per_m"], eroded_absorbing_kg_per_m=b["eroded_mass_kg_per_m"],
                eroded_ratio_absorbing_over_fixed=b["eroded_mass_kg_per_m"] / a["eroded_mass_kg_per_m"]
                if a["eroded_mass_kg_per_m"] > 0 else None,
                damaged_ratio_absorbing_over_fixed=b["damaged_mass_kg_per_m"] / a["damaged_mass_kg_per_m"]
                if a["damaged_mass_kg_per_m"] > 0 else None,
                eroded_in_layer_share=b.get("eroded_in_layer_share", 0.0))
    # the water's share of the jet's erosion (water-only run over the abrasive run) with either boundary
    shares = []
    for a in cfg.jet_layer_check_angles_deg:
        for wt in (wt for wt in cfg.jet_layer_check_wt_percent if wt > 0):
            w0, w1 = out.get(_n(0.0, a)), out.get(_n(wt, a))
            if w0 and w1 and w1["eroded_fixed_kg_per_m"] > 0 and w1["eroded_absorbing_kg_per_m"] > 0:
                sh = dict(angle_deg=a, wt_percent=wt,
                          fixed=w0["eroded_fixed_kg_per_m"] / w1["eroded_fixed_kg_per_m"],
                          absorbing=w0["eroded_absorbing_kg_per_m"] / w1["eroded_absorbing_kg_per_m"])
                shares.append(sh)
                out[f"water_share_{_n(wt, a)}"] = sh
    page.heading("Jet boundary check: fixed faces against an absorbing layer")
    page.text("The jet scene's target has fixed sides and bottom, as SPEC §5 states. Series G showed that the "
              "waves those faces reflect open damaged material that the density-drop rule then counts as "
              "eroded. This check runs the jet (water only, and with abrasive) on the same target with an "
              "absorbing layer "
              "(sph_ext.absorbing) added outside its sides and bottom. The pit profile is taken over the inner "
              "target in both cases.")
    page.table("Jet runs, fixed faces against an absorbing layer",
               ["run", "boundary", "angle (deg)", "particles", "eroded (kg/m)", "eroded, cumulative (kg/m)",
                "damaged D>0.99 (kg/m)", "pit depth (µm)", "pit width (µm)", "eroded share in the layer",
                "absorbed / KE0", "energy balance error", "wall (s)"], rows, csv_name="jet_layer_check.csv")
    if shares:
        page.table("The water's share of the jet's eroded mass (water-only run / abrasive run)",
                   ["angle (deg)", "abrasive (wt %)", "fixed faces", "absorbing layer"],
                   [[x["angle_deg"], x["wt_percent"], x["fixed"], x["absorbing"]] for x in shares])
    metrics["jet_layer_check"] = out


def _grain_target_report(cfg: AWJStudyConfig, target_runs, grain_by, page, metrics) -> None:
    """The boundary check: series G's target (absorbing layer outside its sides and bottom) against
    the same target with fixed faces and the SPEC §5 target (fixed faces), the same grain and dx;
    then the absorbing layer's own thickness and strength check at 90°."""
    from tbc_analysis.analytic.erosion import fit_zeng_kim_efficiency

    g, dx = cfg.grain, cfg.grain_target_check_dx_m
    tb = {o.spec.name: o.metrics for o in target_runs}
    rows, out = [], {}
    for a in cfg.grain_target_check_angles_deg:
        ref, fx, sp = _grain_at(grain_by, g, a, dx), tb.get(_g(a, dx) + "-fixed"), tb.get(_g(a, dx) + "-spec-target")
        if ref is None or fx is None or sp is None:
            continue
        r = ref.metrics
        rf, rs = _er_ratios(fx, r), _er_ratios(sp, r)
        rows.append([a, r["ER_eroded"], fx["ER_eroded"], sp["ER_eroded"], rf["ER_eroded"], rs["ER_eroded"],
                     r["ER_damaged"], fx["ER_damaged"], sp["ER_damaged"], r["ER_detached"], fx["ER_detached"],
                     sp["ER_detached"], r["absorbed_energy_share"], r["engine_wall_s"], fx["engine_wall_s"],
                     sp["engine_wall_s"]])
        out[f"{a:g}"] = dict(dx_m=dx, **{k: dict(ER_eroded=m["ER_eroded"], ER_damaged=m["ER_damaged"],
                                                 ER_detached=m["ER_detached"], wall_s=m["engine_wall_s"])
                                         for k, m in (("absorbing", r), ("fixed", fx), ("spec_target", sp))},
                             ratio_fixed_over_absorbing=rf, ratio_spec_over_absorbing=rs)
    if rows:
        page.heading("Boundary check: absorbing layer, fixed faces, SPEC target")
        page.text(f"The same grain at dx {dx * 1e6:g} µm on series G's target ({g.target_width_m * 1e6:g} × "
                  f"{g.target_depth_m * 1e6:g} µm with a {g.absorbing_layer_m * 1e6:g} µm absorbing layer outside its "
                  "sides and bottom, strength ζ_max L / c = "
                  f"{g.absorbing_strength:g}), on the same target with its sides and bottom fixed, and on the SPEC §5 "
                  f"target ({cfg.spec_target_m[0] * 1e6:g} × {cfg.spec_target_m[1] * 1e6:g} µm, all faces but the top "
                  "fixed). Fixed faces send the impact's stress wave back within the window; the reflected tension "
                  "opens damaged material, which the density-drop rule counts as eroded. The fully damaged mass, set "
                  "mostly in the first ~100 ns, changes less than the eroded mass. A real coating sends the "
                  "wave on into a substrate of nearly the same impedance (ρc: zirconia 3.9e7, a nickel superalloy "
                  "about 4.6e7 kg/(m² s)), which the absorbing layer stands for.")
        page.table("Boundary check (ER in kg per kg of grain)",
                   ["angle (°)", "ER eroded, absorbing", "ER eroded, fixed", "ER eroded, SPEC target", "fixed / absorbing",
                    "SPEC / absorbing", "ER damaged, absorbing", "ER damaged, fixed", "ER damaged, SPEC",
                    "ER detached, absorbing", "ER detached, fixed", "ER detached, SPEC", "energy absorbed (share)",
                    "wall absorbing (s)", "wall fixed (s)", "wall SPEC (s)"], rows, csv_name="grain_boundary.csv")
        ang = [row[0] for row in rows]
        if len(ang) > 1:
            mdot = cfg.abrasive_flow_kg_per_s
            zk = np.array([zeng_kim_ratio(cfg, a, g.grain_diameter_m, g.speed_m_per_s) for a in ang]) * mdot
            fits = {}
            for key in ("absorbing", "fixed", "spec_target"):
                r_abr = np.array([out[f"{a:g}"][key]["ER_eroded"] for a in ang]) * mdot
                fits[key] = fit_zeng_kim_efficiency(r_abr, zk) if np.any(zk > 0) and np.any(r_abr > 0) else float("nan")
            label = {"absorbing": "absorbing layer (series G's target)", "fixed": "the same target, fixed faces",
                     "spec_target": "SPEC target, fixed faces"}
            page.table(f"Zeng–Kim C fitted per boundary at dx {dx * 1e6:g} µm over "
                       f"{', '.join(f'{a:g}' for a in ang)}° (the same rule as series G's fit)",
                       ["boundary", "C"], [[label[k], v] for k, v in fits.items()])
            out["C_fitted"] = fits
        metrics["grain_target_check"] = out
    base = _grain_at(grain_by, g, 90.0, dx)
    layer = [o for o in target_runs if "-layer" in o.spec.name] + ([base] if base else [])
    layer = sorted((o for o in layer if o.metrics["absorbing_layer_m"] > 0),
                   key=lambda o: (o.metrics["absorbing_layer_m"], o.metrics["absorbing_strength"]))
    if len(layer) > 1:
        page.table("Absorbing-layer check (90°, dx %g µm): thickness and strength" % (dx * 1e6),
                   ["run", "layer (µm)", "strength ζ_max L / c", "particles", "ER eroded", "ER damaged", "ER detached",
                    "energy absorbed (share)", "wall (s)"],
                   [[o.spec.name, m["absorbing_layer_m"] * 1e6, m["absorbing_strength"], m["n_particles"], m["ER_eroded"],
                     m["ER_damaged"], m["ER_detached"], m["absorbed_energy_share"], m["engine_wall_s"]]
                    for o, m in ((o, o.metrics) for o in layer)],
                   csv_name="grain_layer_check.csv")
        er = [o.metrics["ER_eroded"] for o in layer if o.metrics["absorbing_layer_m"] >= g.absorbing_layer_m]
        metrics["grain_layer_check"] = dict(ER_eroded_min=min(er), ER_eroded_max=max(er),
                                            runs={o.spec.name: o.metrics["ER_eroded"] for o in layer})


def _grain_at(grain_by: dict, g: GrainImpactConfig, angle_deg: float, dx_m: float):
    """Series G's run at this angle and dx (its own run where dx is series G's), or None."""
    return grain_by.get(_g(angle_deg) if math.isclose(dx_m, g.dx_m) else _g(angle_deg, dx_m))


def _er_ratios(num: dict, den: dict) -> dict:
    """Eroded, fully damaged and detached ratios of one grain run over another's (NaN where the
    other's is 0)."""
    return {k: (num[k] / den[k] if den[k] > 0 else float("nan")) for k in ("ER_eroded", "ER_damaged", "ER_detached")}


def _lattice_share(m: dict) -> float:
    """Grain mass carried by the lattice particles over the exact grain mass (2D or 3D metrics)."""
    kg = "kg_per_m" if m.get("dim", 2) == 2 else "kg"
    return m[f"grain_mass_lattice_{kg}"] / m[f"grain_mass_{kg}"]


def _grain_pair_report(cfg: AWJStudyConfig, pair_runs, page, metrics) -> None:
    """The 2D cylinder against the 3D sphere of the same diameter, speed and angle, on the same
    target section, at the pair's dx: what the plane-strain reduction of series G changes."""
    by = {o.spec.name: o.metrics for o in pair_runs}
    p = cfg.grain_pair
    rows, out = [], {}
    for a in cfg.grain_pair_angles_deg:
        m2, m3 = by.get(_pair(a, 2)), by.get(_pair(a, 3))
        if m2 is None or m3 is None:
            continue
        ratio = _er_ratios(m3, m2)
        lat2, lat3 = _lattice_share(m2), _lattice_share(m3)
        # per unit of the grain mass the lattice carries (the energy delivered): the ratio at equal input
        ratio["ER_eroded_per_lattice_mass"] = ratio["ER_eroded"] * lat2 / lat3
        rows.append([a, m2["ER_eroded"], m3["ER_eroded"], ratio["ER_eroded"], lat2, lat3,
                     ratio["ER_eroded_per_lattice_mass"], m2["ER_damaged"], m3["ER_damaged"], ratio["ER_damaged"],
                     m2["ER_detached"], m3["ER_detached"], m2["grain_energy_kept"], m3["grain_energy_kept"],
                     m2["engine_wall_s"], m3["engine_wall_s"]])
        out[f"{a:g}"] = dict(ER_eroded_2d=m2["ER_eroded"], ER_eroded_3d=m3["ER_eroded"], ratio_3d_over_2d=ratio,
                             lattice_mass_share_2d=lat2, lattice_mass_share_3d=lat3,
                             wall_s_2d=m2["engine_wall_s"], wall_s_3d=m3["engine_wall_s"])
    if not rows:
        return
    page.heading("Series G in 2D and 3D: cylinder against sphere")
    page.text(f"The same grain ({p.grain_diameter_m * 1e6:g} µm, {p.speed_m_per_s:g} m/s) as a cylinder (2D, per metre "
              f"of depth) and as a sphere (3D) on the target section {p.target_width_m * 1e6:g} × "
              f"{p.target_depth_m * 1e6:g} µm ({p.target_width_m * 1e6:g} µm square in 3D), dx {p.dx_m * 1e6:g} µm, "
              f"{p.t_window_s * 1e9:g} ns after contact. Each ratio is per unit grain mass, so the 3D/2D ratio is the "
              "factor by which series G's plane-strain erosion ratios stand in for a spherical grain. The coarse dx "
              "under-resolves both (series G's resolution table); the ratio, not the values, is the result.")
    page.table("2D cylinder against 3D sphere (ER per exact grain mass; the lattice share is the grain mass "
               "the particles carry over the exact one)",
               ["angle (°)", "ER eroded 2D", "ER eroded 3D", "3D / 2D", "lattice share 2D", "lattice share 3D",
                "3D / 2D per lattice mass", "ER damaged 2D", "ER damaged 3D", "3D / 2D", "ER detached 2D",
                                                 "ER detached 3D", "grain energy kept 2D", "grain energy kept 3D",
                                                 "wall 2D (s)", "wall 3D (s)"], rows, csv_name="grain_2d_3d.csv")
    metrics["grain_2d_vs_3d"] = out


def water_flow_kg_per_s(cfg: AWJStudyConfig, wt_percent: float = 1.0) -> float:
    """Water flow ṁ (1 − w)/w [kg/s] that carries the abrasive flow ṁ at w = ``wt_percent``."""
    w = wt_percent / 100.0
    return cfg.abrasive_flow_kg_per_s * (1.0 - w) / w


def water_erosion_ratio(jet_by, angle_deg: float) -> float:
    """ER_w = eroded mass / water mass of the water-only jet run at ``angle_deg`` [kg/kg] (NaN if absent)."""
    o = jet_by.get(_n(0.0, angle_deg))
    return o.metrics["eroded_mass_kg_per_m"] / o.metrics["water_mass_kg_per_m"] if o else float("nan")


def grains_in_jet(outcomes) -> list[dict]:
    """Where the jet runs' grains end: the gap between the lowest abrasive particle's surface
    (centre − dx/2) and the original coating surface (z = 0) [m], and the abrasive's kinetic energy
    at the end over its initial one."""
    rows = []
    for o in outcomes:
        if o.metrics.get("n_grains", 0) < 1:
            continue
        f = np.load(o.folder.path / "fields.npz")
        za = f["final_x_m"][f["body"] == 2, 1]
        ke = f["h_kinetic_abrasive_J"]
        rows.append(dict(run=o.spec.name, angle_deg=o.metrics["angle_deg"], dx_m=o.metrics["dx_m"],
                         gap_m=float(za.min()) - 0.5 * o.metrics["dx_m"], energy_kept=float(ke[-1] / ke[0])))
    return rows


GRAIN_CONVERGENCE_QUANTITIES = (ConvergenceQuantity("ER_eroded", "ER eroded", 1.0, "kg/kg"),
                                ConvergenceQuantity("ER_damaged", "ER damaged", 1.0, "kg/kg"),
                                ConvergenceQuantity("ER_dilated", "ER dilated (crack volume x rho)", 1.0, "kg/kg"),
                                ConvergenceQuantity("ER_damage_integral", "ER damage integral (sum m D)", 1.0,
                                                    "kg/kg"),
                                ConvergenceQuantity("ER_detached", "ER detached", 1.0, "kg/kg"))


def _grain_convergence(cfg: AWJStudyConfig, grains, res: dict, page, metrics) -> None:
    """Series G's grain-convergence table and chart (shared helpers of studies/_speed_accuracy.py):
    ER per angle of the grain resolution series, and the Zeng–Kim C fitted at each dx where every
    series-G angle has a run there (make ch4-convergence)."""
    from tbc_analysis.analytic.erosion import fit_zeng_kim_efficiency

    g, mdot = cfg.grain, cfg.abrasive_flow_kg_per_s
    recs = convergence_records({f"{a:g}°": v for a, v in sorted(res.items())}, GRAIN_CONVERGENCE_QUANTITIES,
                               g.dx_m, cfg.gci_goal)
    by = {(o.metrics["angle_deg"], o.metrics["dx_m"]): o for o in grains}
    ang = list(cfg.grain_angles_deg)
    full = sorted(d for d in {k[1] for k in by} if all((a, d) in by for a in ang))
    if len(full) >= 2 and ang:
        zk = np.array([zeng_kim_ratio(cfg, a, g.grain_diameter_m, g.speed_m_per_s) for a in ang]) * mdot
        wall = [sum(by[(a, d)].metrics["engine_wall_s"] for a in ang) for d in full]
        # C fitted to each erosion measure (the SPEC rule's ER eroded first: the headline)
        for q in GRAIN_CONVERGENCE_QUANTITIES:
            if not q.key.startswith("ER_") or any(by[(a, d)].metrics.get(q.key) is None for a in ang for d in full):
                continue
            C = [fit_zeng_kim_efficiency(np.array([by[(a, d)].metrics[q.key] for a in ang]) * mdot, zk) for d in full]
            key, label = ("zeng_kim_C", "Zeng–Kim C") if q.key == "ER_eroded" else \
                (f"zeng_kim_C_{q.key}", f"Zeng–Kim C of {q.label}")
            recs.append(convergence_record("all series-G angles", ConvergenceQuantity(key, label, 1.0, "-"),
                                           full, C, wall, [f"dx {d * 1e6:g} µm" for d in full], g.dx_m, cfg.gci_goal))
    convergence_table(page, recs, "Series G grid convergence (three finest dx; Zeng–Kim C where every series-G "
                      "angle has a run at each dx: make ch4-convergence)", "grain_convergence.csv")
    convergence_chart(page, recs, "grain_speed_accuracy",
                      "Series G: error against the Richardson value (else the finest run, marked) against wall time "
                      "(for C: the sum over the angles), one point per dx (µm); large ring: the series dx "
                      f"{g.dx_m * 1e6:g} µm.")
    metrics["grain_convergence"] = dict(records=recs)


def _grain_report(cfg: AWJStudyConfig, grains, jet_by, page, metrics, plt) -> None:
    """Series G: one grain on the dry coating per angle, its erosion ratio scaled by the abrasive
    flow, beside Zeng–Kim with C fitted to it; the water's share from the water-only jet runs."""
    g, mdot = cfg.grain, cfg.abrasive_flow_kg_per_s
    gb = {o.spec.name: o for o in grains}
    page.heading("Series G: one grain on the dry coating (the abrasive's share)")
    held = grains_in_jet(list(jet_by.values()))
    if held:
        gaps = [r["gap_m"] / r["dx_m"] for r in held]
        pairs = [(jet_by[_n(0.0, a)].metrics["eroded_mass_kg_per_m"], jet_by[_n(1.0, a)].metrics["eroded_mass_kg_per_m"])
                 for a in cfg.angles_deg if _n(0.0, a) in jet_by and _n(1.0, a) in jet_by]
        ratio = (f"the water-only runs erode {min(w / t for w, t in pairs):.0%}–{max(w / t for w, t in pairs):.0%} of "
                 "what the 1 wt % runs erode, and " if pairs else "")
        page.text(f"In the jet runs the grains add no erosion: {ratio}at the end of the window the lowest grain "
                  f"surface is {min(r['gap_m'] for r in held) * 1e6:.1f}–{max(r['gap_m'] for r in held) * 1e6:.1f} µm "
                  f"({min(gaps):.1f}–{max(gaps):.1f} particle spacings) above the coating, the grains having kept "
                  f"{min(r['energy_kept'] for r in held):.1%}–{max(r['energy_kept'] for r in held):.1%} of their kinetic "
                  "energy: at shallow angles they ride the wall jet, at normal incidence they stop on a cushion of "
                  "water particles (SPH bodies interact over the kernel range, and the water between grain and "
                  "coating cannot be squeezed thinner than a few spacings). This series gives the abrasive's share: "
                  "one grain at the jet speed on the dry coating, the water film under it neglected "
                  "(`sph_scenes/awj_grain.py`).")
        page.table("Grains at the end of the jet runs", ["run", "angle (°)", "dx (µm)", "gap to the surface (µm)",
                                                         "gap / dx", "kinetic energy kept"],
                   [[r["run"], r["angle_deg"], r["dx_m"] * 1e6, r["gap_m"] * 1e6, r["gap_m"] / r["dx_m"],
                     r["energy_kept"]] for r in held], csv_name="grains_in_jet.csv")
        metrics["grains_in_jet"] = held
    page.table("Grain impacts", ["run", "angle (°)", "dx (µm)", "particles", "eroded (kg/m)", "ER eroded (kg/kg)",
                                 "damaged D>0.99 (kg/m)", "ER damaged (kg/kg)", "ER detached (kg/kg)", "damage depth (µm)",
                                 "pit depth (µm)", "pit width (µm)", "rebound v_z (m/s)", "grain energy kept",
                                 "energy balance",
                                 "wall (s)"],
               [[o.spec.name, o.metrics["angle_deg"], o.metrics["dx_m"] * 1e6, o.metrics["n_particles"],
                 o.metrics["eroded_mass_kg_per_m"], o.metrics["ER_eroded"], o.metrics["damaged_mass_kg_per_m"],
                 o.metrics["ER_damaged"], o.metrics["ER_detached"], o.metrics["damaged_depth_m"] * 1e6, o.metrics["pit_depth_m"] * 1e6,
                 o.metrics["pit_width_m"] * 1e6,
                 o.metrics["rebound_vz_m_per_s"], o.metrics["grain_energy_kept"], o.metrics["energy_balance_rel"],
                 o.wall_time_s] for o in sorted(grains, key=lambda o: (o.metrics["angle_deg"], -o.metrics["dx_m"]))],
               csv_name="grain_runs.csv")
    # resolution
    res = {}
    for o in grains:
        res.setdefault(o.metrics["angle_deg"], []).append(o)
    res = {a: sorted(v, key=lambda o: -o.metrics["dx_m"]) for a, v in res.items() if len(v) > 1}
    if res:
        fig, ax = plt.subplots(1, 2, figsize=(13, 4))
        for a, v in sorted(res.items()):
            dxs = [o.metrics["dx_m"] * 1e6 for o in v]
            l, = ax[0].plot(dxs, [o.metrics["ER_eroded"] for o in v], "o-", label=f"{a:g}°, eroded")
            ax[0].plot(dxs, [o.metrics["ER_damaged"] for o in v], "s--", color=l.get_color(), label=f"{a:g}°, damaged")
            ax[1].plot([o.metrics["engine_wall_s"] for o in v], [o.metrics["ER_eroded"] for o in v], "o-",
                       color=l.get_color(), label=f"{a:g}°")
            for o in v:
                ax[1].annotate(f"{o.metrics['dx_m'] * 1e6:g} µm", (o.metrics["engine_wall_s"], o.metrics["ER_eroded"]),
                               fontsize=7)
        ticks = sorted({o.metrics["dx_m"] * 1e6 for v in res.values() for o in v})
        ax[0].set_xscale("log"); ax[0].set_xticks(ticks, [f"{t:g}" for t in ticks]); ax[0].minorticks_off()
        ax[0].invert_xaxis(); ax[0].set_xlabel("dx (µm)"); ax[0].set_ylabel("kg per kg of grain")
        ax[0].legend(fontsize=7)
        ax[1].set_xscale("log"); ax[1].set_xlabel("wall time (s)"); ax[1].set_ylabel("ER eroded (kg/kg)")
        ax[1].legend(fontsize=7)
        page.figure(fig, "grain_resolution", "One grain: eroded and fully damaged mass per grain mass against dx, "
                    "and the eroded ratio against wall time (speed against accuracy).")
        plt.close(fig)
        conv = {}
        for a, v in sorted(res.items()):
            e2, e1 = v[-2].metrics["ER_eroded"], v[-1].metrics["ER_eroded"]
            conv[f"{a:g}"] = dict(dx_m=[o.metrics["dx_m"] for o in v], ER_eroded=[o.metrics["ER_eroded"] for o in v],
                                  ER_damaged=[o.metrics["ER_damaged"] for o in v],
                                  last_change=(e1 / e2 - 1.0) if e2 > 0 else float("nan"))
        metrics["grain_resolution"] = conv
        page.table("Grain resolution series: change of ER eroded over the last halving of dx",
                   ["angle (°)", "dx (µm)", "ER eroded", "ER damaged", "change"],
                   [[a, ", ".join(f"{d * 1e6:g}" for d in c["dx_m"]), ", ".join(f"{e:.3g}" for e in c["ER_eroded"]),
                     ", ".join(f"{e:.3g}" for e in c["ER_damaged"]), c["last_change"]] for a, c in conv.items()])
        _grain_convergence(cfg, grains, res, page, metrics)
    # rate against angle: abrasive share from the grain at the series dx, water share from the jet
    ang = [a for a in cfg.grain_angles_deg if _g(a) in gb]
    if not ang:
        return
    from tbc_analysis.analytic.erosion import fit_zeng_kim_efficiency

    er_g = np.array([gb[_g(a)].metrics["ER_eroded"] for a in ang])
    r_abr = er_g * mdot
    zk = np.array([zeng_kim_ratio(cfg, a, g.grain_diameter_m, g.speed_m_per_s) for a in ang]) * mdot
    C = fit_zeng_kim_efficiency(r_abr, zk) if np.any(zk > 0) and np.any(r_abr > 0) else float("nan")
    mdot_w = water_flow_kg_per_s(cfg)
    r_w = np.array([water_erosion_ratio(jet_by, a) * mdot_w for a in ang])
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(ang, r_abr, "o-", label=f"SPH, one grain (dx {g.dx_m * 1e6:g} µm), R = ER ṁ")
    ax.plot(ang, C * zk, "k--", label=f"Zeng–Kim, C = {C:.3g} (fitted)")
    if np.any(np.isfinite(r_w)):
        ax.plot(ang, r_w, "^:", label="water share (water-only jet runs, scales with dx)")
    ax.set_xlabel("impact angle from the surface (°)"); ax.set_ylabel("erosion rate at ṁ = 12.9 g/s (kg/s)")
    ax.legend(fontsize=7)
    page.figure(fig, "rate_vs_angle_grain", "Abrasive erosion rate against angle from single-grain impacts "
                "(time scaling R = ER ṁ: the grain flux is ṁ / m_grain and each grain erodes ER m_grain) beside "
                "Zeng–Kim with its efficiency C fitted; the water-only jet runs' rate at the water flow that carries "
                "1 wt % abrasive.")
    plt.close(fig)
    page.table("Erosion rate against angle (series G)", ["angle (°)", "ER eroded (kg/kg)", "R abrasive (kg/s)",
                                                         "Zeng–Kim C=1 (kg/s)", "Zeng–Kim fitted (kg/s)",
                                                         "R water share (kg/s)"],
               [[a, e, r, z, C * z, w] for a, e, r, z, w in zip(ang, er_g, r_abr, zk, r_w)], csv_name="rate_vs_angle_grain.csv")
    if 30.0 in ang:
        e_a = er_g[ang.index(30.0)] * mdot
        e_w = r_w[ang.index(30.0)]
        rows = [[t, e_a * t, e_w * t, e_a * t + e_w * t] for t in cfg.exposure_times_s]
        page.table("Eroded mass against exposure time (series C, 1 wt %, 30°; abrasive share from series G, "
                   "water share from the water-only jet run)", ["exposure (s)", "abrasive share (kg)",
                                                               "water share (kg)", "total (kg)"], rows,
                   csv_name="exposure_grain.csv")
        metrics["exposure_grain"] = dict(times_s=list(cfg.exposure_times_s), abrasive_share_kg=[r[1] for r in rows],
                                         water_share_kg=[r[2] for r in rows], total_kg=[r[3] for r in rows])
    metrics["erosion_vs_angle_grain"] = dict(angles_deg=ang, ER_eroded=er_g.tolist(), rate_abrasive_kg_per_s=r_abr.tolist(),
                                             zeng_kim_C1_kg_per_s=zk.tolist(), C_fitted=C,
                                             rate_water_share_kg_per_s=r_w.tolist(), water_flow_kg_per_s=mdot_w)


STUDY = Study(
    name="ch4",
    title="SPH abrasive water jet on a ZrO2 coating (SPEC §5)",
    config_cls=AWJStudyConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"scene": {"dx_m": 10e-6, "target_width_m": 500e-6, "target_depth_m": 100e-6, "jet_length_m": 300e-6,
                     "abrasive_diameter_m": 40e-6, "frames": 3, "t_after_s": 0.2e-6},
           "concentrations_wt_percent": (1.0,), "resolution_dx_m": (10e-6,), "grain": {"frames": 2, "dx_m": 2.5e-6, "t_window_s": 300e-9,
                                                                                       "absorbing_layer_m": 50e-6},
           "grain_resolution_dx_m": (5e-6,),
           "grain_pair": {"target_width_m": 100e-6, "target_depth_m": 50e-6, "t_window_s": 300e-9},
           "grain_pair_angles_deg": (90.0,), "grain_target_check_angles_deg": (),
           "grain_layer_check_thickness_m": (), "grain_layer_check_strength": (), "jet_layer_check_m": 100e-6},
    description=__doc__,
)
