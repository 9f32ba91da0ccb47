"""SPH particle impact (SPEC §4): alumina sphere 60 µm on an alumina coating, MG + JH-2.

Design matrix: speed 100/200/300 m/s × angle from the normal 0/30/60°, plus V_z = 259.8 m/s
with V_x = 0/150/259.8 m/s (the point V_z 259.8, V_x 150 is the 300 m/s, 30° run and is run
once). Extra runs: a resolution series (speed against accuracy), a 2D-against-3D pair at
the same block size and dx (the plane-strain reduction, measured), and a 3D elastic impact
at low speed compared with the Hertz contact time.

Model: sphere MG + elastic; coating top 25 µm MG + JH-2 (SPEC constants, AD-85-like
alumina, see ENGINES.md), support below it SPH MG + elastic in the same body (the SPEC's
100 µm of finite elements), bottom fixed; see :mod:`sph_scenes.impact`. Physical seconds.
The main matrix is 2D plane strain (a cylinder of 60 µm diameter per unit depth): energies
are then J per metre of depth.

Boundary check (``boundary_check_layers_m``): SPEC §4 fixes the bottom of the 125 µm block, so
the compressive wave comes back within the contact (c_L ≈ 11 km/s, 23 ns down and back). The
same normal 200 m/s impact with an absorbing layer (:mod:`sph_ext.absorbing`) of 125, 250 and
500 µm added below and beside the block, measured 2026-12-17 at dx 2.5 µm (fixed / 125 / 250 /
500 µm): crater depth 4.97 / 4.75 / 4.74 / 4.71 µm (−4.5 to −5 %), crater area 77.6 / 73.7 /
73.3 / 72.8 µm² (−5 to −6 %), width 32.3 / 31.8 / 31.7 / 31.7 µm, peak penetration 3.09 /
3.16 / 3.21 / 3.24 µm, fully damaged share of the block's JH-2 layer (the SPEC footprint, so
the layer does not change the denominator) 0.37 / 0.33 / 0.33 / 0.33 (−10 %), rebound V_z 5.1 /
13.1 / 16.5 / 16.7 m/s. So the fixed bottom adds about 5 % to the crater depth and area and
10 % to the damaged share, and it takes two thirds of the sphere's rebound speed (whose energy
is under 0.7 % of KE0 either way). The layer converges from 250 µm. The layers take 3.4 /
4.0 / 4.2 % of the sphere's kinetic energy; the energy balance closes to 3.5e-5.

Grid convergence (issue 24; ``make ch3-convergence``: the normal impact at V_z 100 / 200 / 259.8 /
300 m/s at dx 5 / 2.5 / 1.25 / 0.625 µm, the same 120 ns window after the nominal contact, the
sphere one dx above the surface at the start; measured 2026-12-18 on the 2-core Intel Xeon VM with
1 worker and 1 thread while other jobs shared the machine: 29 runs in 47 min 40 s, the dx 0.625 µm
runs 8.0-10.2 min each, dx 1.25 µm about 1 min, 2.5 µm 7 s; with the AV check and the 300 ns
window series below, 35 runs in about 74 min). Crater depth at dx 2.5 / 1.25 /
0.625 µm and Roache's three-grid result: 100 m/s 1.85 / 1.71 / 1.52 µm, divergent (p = -0.36);
200 m/s 4.97 / 6.24 / 6.96 µm, p = 0.83, Richardson 7.88 µm, GCI of the finest 16.6 %; 259.8 m/s
7.72 / 7.52 / 10.49 µm, oscillatory; 300 m/s 9.22 / 10.87 / 11.95 µm, p = 0.61, Richardson
14.0 µm, GCI 21.5 %. The crater area behaves alike (200 m/s: p = 1.04, GCI 9.1 %). The 5 %
goal is not reached, and dx 5 µm lies outside the asymptotic range everywhere. Why:

* Not a single-particle artefact: ``crater_depth_smoothed_m`` (the top row's profile averaged
  over a fixed 5 µm, see :func:`sph_scenes.impact.crater`) moves the same way at 200 / 259.8 / 300
  m/s (GCI 5.0 %, oscillatory, 21.2 %); it converges at 100 m/s (p = 1.95, GCI 1.2 %).  It is
  kept beside the old depth, as ``crater_area_fixed_m2`` (threshold 0.1 µm, not dx/4) beside
  ``crater_area_m2``: defined by fixed lengths, they are the better measures, not the cure.
* The event is not over at the end of the window at the fine dx: the sphere still moves down at
  14.5 / 36.3 / 44.2 m/s at dx 0.625 µm (200 / 259.8 / 300 m/s), while at 100 m/s it has rebounded
  at every dx, and only there does the crater converge.
* What stops the sphere depends on h: the whole JH-2 layer under it is fully damaged (D = 1 down
  to 25 µm), and the Monaghan artificial viscosity, whose stress is proportional to alpha h,
  resists the flow of that comminuted layer.  At dx 2.5 µm, alpha 0.5 / 1 / 2 gives a depth of
  6.92 / 4.97 / 4.15 µm (the AV check on the page): halving alpha at dx 2.5 µm does what dividing
  dx by 4 does at alpha 1 (6.96 µm at 0.625 µm).  The crater can
  then converge at first order at best, slowly, and with the window cutting a still-moving event.
  A converged crater needs an AV switch that removes the viscosity away from shocks (Balsara;
  Cullen & Dehnen), or a much finer dx.  The solver now has Balsara's switch, opt-in
  (``scene.av_switch="balsara"``; verified in tests/test_sph_av_switch.py: it keeps the Sod and
  bar-on-wall numbers and removes 99.99 % of the AV loss of a 2D shear flow); its convergence
  set is ``make ch3-convergence-balsara``, measured below.
* A longer window does not cure it.  The window series (300 ns after contact, 200 m/s, measured
  the same day: 4 runs in 25 min 45 s, the 0.625 µm run 23.5 min) gives 3.90 / 4.42 / 7.09 /
  8.31 µm at dx 5 / 2.5 / 1.25 / 0.625 µm, with the sphere at rest or nearly so at the end (V_z
  14.8 / 7.7 / 0.6 / -3.2 m/s): p = 1.14, Richardson 9.32 µm, GCI 15.3 %, the first order of the
  AV.  The coarse craters recover a little after 120 ns, the fine ones keep growing.
* The fully damaged share of the JH-2 layer falls with dx (0.44 / 0.37 / 0.30 / 0.24 at 200 m/s):
  JH-2 damage has no length scale and localises as dx falls.

With Balsara's switch (``make ch3-convergence-balsara``: the same 35 runs with
``scene.av_switch="balsara"``; measured 2026-12-24 on the 2-core AVX2-only AMD EPYC, family 25
model 1, 2 workers of 1 thread, beside the test suite for 30 of its minutes: 47 min 04 s, the
dx 0.625 µm runs 674-782 s, the 300 ns one 1,853 s), crater depth at dx 5 / 2.5 / 1.25 / 0.625
µm, the sphere's V_z at the end of the window:

=====================  ==================================  ===========================================
V_z, window            crater depth (µm)                   three finest: order, Richardson, GCI
=====================  ==================================  ===========================================
100 m/s, 120 ns        2.39 / 2.59 / 2.42 / 2.24            falls 7 % a halving: divergent (p = -0.04)
200 m/s, 120 ns        7.58 / 7.95 / 7.95 / 8.54            oscillatory (+0.0 %, +7.5 %)
259.8 m/s, 120 ns      9.40 / 10.64 / 12.03 / 12.17         p = 3.35, 12.18 µm, GCI 0.15 %
300 m/s, 120 ns        10.25 / 12.78 / 14.28 / 14.40        p = 3.62, 14.41 µm, GCI 0.09 %
200 m/s, 300 ns        8.91 / 9.40 / 9.38 / 10.02           oscillatory (-0.2 %, +6.8 %)
=====================  ==================================  ===========================================

The switch changes the crater more than the resolution did: at the production dx 2.5 µm the
200 m/s depth is 7.95 µm against 4.97 without it (+60 %), and the alpha check gives 8.18 / 7.95
/ 6.30 µm at alpha 0.5 / 1 / 2 (without: 6.92 / 4.97 / 4.15), so the spurious viscosity of the
comminuted layer's shear was most of what stopped the sphere.  At 259.8 and 300 m/s the depth
at 120 ns now meets the 5 % goal from dx 1.25 µm; but the observed order 3.4-3.6 is far above the
scheme's (1-2), so the three finest are not yet in the asymptotic range by that test, and the
least-squares fit over all four (Eça & Hoekstra) gives the wider U of the finest 1.55 µm (13 %)
and 0.86 µm (6 %).  The depth is that at 120 ns after contact, not the final crater: there the
sphere still moves down at 48-60 m/s at the fine dx.  At 200 and 100 m/s it does not converge:
the finest step moves the depth by +7.5 % and -7 %, also with the sphere at rest (300 ns:
V_z -1.5 to +2.4 m/s at every dx, +6.8 %).  The cause first suspected: JH-2 damage has no
length scale and localises as dx falls (the damaged share above), so a converged slow impact
would need a regularised damage (the fracture strain scaled with h, as a crack band does); the
test of it (below) does not bear this out.  The crater
area converges at 200 m/s (123.96 / 111.16 / 111.01 µm², GCI 0.002 %) and at 259.8 m/s (GCI 1.6
%).  The production stays without the switch until its numbers (the matrix, the fits, 2D/3D)
are redone with it; adopting it is the next step of issue 24 for ch3.

With the crack band as well (``make ch3-convergence-crackband``: the Balsara set with
``scene.damage_reference_dx_m = 2.5e-6``, i.e. JH-2's D1 and EFMIN scaled by 2.5 µm / dx after
Bažant and Oh, ``sph_ext.materials.crack_band_scale``, so that the production dx keeps the SPEC
constants; measured 2026-12-25 on the same AVX2-only AMD EPYC, 2 workers of 1 thread, beside the
test suite for 23 of its minutes: 46 min 40 s, the dx 0.625 µm runs 625-796 s, the 300 ns one
1,862 s), crater depth at dx 5 / 2.5 / 1.25 / 0.625 µm:

=====================  ==================================  ===========================================
V_z, window            crater depth (µm)                   three finest: order, Richardson, GCI
=====================  ==================================  ===========================================
100 m/s, 120 ns        2.42 / 2.59 / 2.19 / 1.93            p = 0.59, 1.41 µm, GCI 33.6 % (monotonic)
200 m/s, 120 ns        7.66 / 7.95 / 7.15 / 7.59            oscillatory (-10 %, +6.2 %)
259.8 m/s, 120 ns      9.67 / 10.64 / 11.86 / 12.04         p = 2.76, 12.07 µm, GCI 0.32 %
300 m/s, 120 ns        10.29 / 12.78 / 13.85 / 14.16        p = 1.77, 14.29 µm, GCI 1.15 %
200 m/s, 300 ns        8.86 / 9.40 / 7.97 / 9.23            oscillatory (-15 %, +16 %)
=====================  ==================================  ===========================================

The crack band brings the fast impacts into the asymptotic range: the observed order 1.8-2.8 is now
the scheme's (3.3-3.6 without it), and at 300 m/s the four-grid least-squares fit agrees (p = 1.34,
U of the finest 0.41 µm, 2.9 %); the finest depths there move by -1.1 % and -1.7 % from the Balsara
set's, at 100 and 200 m/s by -14 % and -11 %.  It does not make the slow impacts converge: 100 m/s
now falls monotonically but by 12-15 % a halving (GCI 34 %), and 200 m/s still oscillates, with the
300 ns window too, so damage localisation is not what keeps them apart.  The damaged share of the
JH-2 layer still falls with dx (200 m/s: 0.38 / 0.43 / 0.29 / 0.21), as it must for a crack band,
whose damaged volume scales with the band width.  The crater area at 200 m/s, converged with the
switch alone, now oscillates (103.8 / 124.0 / 93.9 / 101.8 µm²); at 259.8 and 300 m/s it grows over
the three finest (141.8 / 147.0 / 159.7 and 154.9 / 172.0 / 189.2 µm²: divergent).  At 100 m/s the
crater is 0.5 / 1.0 / 1.8 / 3.1 dx deep, so the two coarse levels barely resolve it; its depth
smoothed over 5 µm gives 1.87 / 2.10 / 1.64 / 1.62 µm (GCI 0.10 %, but p = 4.3, again far above the
scheme's).  The measure is not the cause either: the crater's cross-section area below the original
surface (its 2D volume, which no single particle sets) oscillates at 200 m/s as the depth does.
Nor is the top row: the top row lies dx/2 deep and is one particle thick, a layer that moves with
dx, so the table now also follows the material initially 2.5 and 5 µm below the surface
(:func:`sph_scenes.impact.displacement_at_depth`, interpolated between the rows that bracket it,
taken from each run's final positions, so cached runs have it too; at dx 5 µm, 2.5 µm deep is the
top row itself).  It does not converge either: 2.5 µm deep at dx 2.5 / 1.25 / 0.625 µm, 100 m/s
2.14 / 1.45 / 1.06 µm (falls 30 % a halving), 200 m/s 6.99 / 6.29 / 6.99 µm (oscillatory; 300 ns:
8.26 / 6.89 / 8.45), 259.8 m/s 9.74 / 10.47 / 11.18 µm (grows 7 % a halving, p = 0.03); only at 300
m/s does it converge (12.72 / 12.87 µm at the two finest, p = 3.1, GCI 0.19 %; 5 µm deep: p = 2.3,
GCI 0.97 %).  At 100 m/s the displacement 5 µm deep falls from 1.68 to 0.29 µm over the four dx:
the finer the particles, the closer to the surface the deformation stays.  The contact is a
first-order error of its own: with an elastic coating (``scene.coating_strength = "elastic"``, no
JH-2, no AV switch, 2026-12-25, the same machine, 25 runs in 11 min 09 s on 2 workers, report not
kept) the peak surface depression at dx 5 / 2.5 / 1.25 / 0.625 µm is 0.52 / 0.92 / 1.12 / 1.25 µm
at 200 m/s (p = 0.72, Richardson 1.44 µm, GCI 19 %) and 0.17 / 0.36 / 0.52 / 0.61 µm at 100 m/s (p
= 0.85, GCI 23 %), while the contact time converges (38.0 ns at 200 m/s, p = 1.4, GCI 4.6 %).  The
sphere and the coating are different bodies, so only pressure and viscosity act across the
interface, at the kernel's reach: at 200 m/s the peak surface depression less the sphere's peak
penetration (a gap across the interface) is 1.40 / 0.53 / 0.20 / 0.05 µm (0.28 / 0.21 / 0.16 / 0.08
dx), and the depression grows as it closes.  An error of this kind weighs less against the 12-14 µm
craters of the fast impacts than against the 2-8 µm ones of the slow ones, likely why only the
former converge (not shown).  The production therefore stays without the crack band and without
the switch; neither set meets the 5 % goal at 100 and 200 m/s.

A contact at the particles' surfaces was tried next (``scene.interbody = "contact"``, 2026-12-25, the
same machine, 2 workers of 1 thread: a frictionless penalty where the particles' surfaces overlap,
with the materials' own stiffness, no continuity or viscosity across; ``sph_ext/README.md``).  It
does what it is for, and it is not the cause.  With the elastic coating (9 runs, 9 min 04 s), at
200 m/s and dx 5 / 2.5 / 1.25 / 0.625 µm: the contact time is 33.0 / 33.0 / 33.0 ns (the pressure
rule: 57.2 / 46.9 / 40.4 / 38.0 ns), the peak surface depression 1.18 / 1.25 / 1.32 µm (0.52 / 0.92
/ 1.12 / 1.25 µm), the gap gone (depression less penetration -0.03 to -0.08 dx); at 100 m/s 0.59 /
0.62 / 0.64 / 0.68 µm (0.17 / 0.36 / 0.52 / 0.61 µm), contact time 33.2 / 33.2 / 32.8 / 34.5 ns.
So the coarse resolutions come much closer to the finest, but the depression still does not
converge in order (its increments 0.07 / 0.07 / 0.06 µm hardly shrink).  At 200 m/s and 0.625 µm
the pair penalty fails: the sphere's square lattice stands on the coating's site on site, a
frictionless stack that SPH (no stiffness against particle-scale lateral modes) lets slip, and a
sphere particle is driven 0.72 dx into the coating and left there for 30 ns after the rebound
starts (rebound 0.49 of the impact speed, 0.74 at 1.25 µm).  The 3D Hertz check (20 m/s, dx 5 µm,
a Hertz contact radius of 3.9 µm, under one dx) is worse with it: contact time 37.9 ns against
Hertz's 75.9 (the pressure rule: 82.0), the contact resting on one particle pair.  With JH-2
(Balsara + crack band, 8 runs, 11 min 28 s) the crater depth is 3.27 / 2.54 / 1.87 / 1.50 µm at
100 m/s and 7.39 / 8.25 / 6.44 / 7.77 µm at 200 m/s: the same non-convergence as with the
pressure rule (2.42 / 2.59 / 2.19 / 1.93 and 7.66 / 7.95 / 7.15 / 7.59).  The contact is therefore
not what keeps the slow impacts from converging; it stays an option, not the production.

What the perfect lattice hides (``make ch3-convergence-ensemble``: the crackband set's 100 and 200
m/s, every point run on 4 lattices jittered by a uniform ±0.01 dx, seeds 1-4, the grid convergence
taken on the means; 2026-12-25, the same machine, 34 runs in 41 min 27 s on 2 workers of 1 thread,
the dx 0.625 µm runs 528-566 s).  A displacement of the sites by a hundredth of dx moves the
crater by several standard deviations of the ensemble: at 200 m/s and dx 1.25 µm the perfect
lattice gives 7.15 µm and the four jittered ones 7.95 ± 0.10 (mean ± sd), at 2.5 µm 7.95 against
7.75 ± 0.10.  The perfect lattice is a special case (its symmetry fixes where the damage runs),
not a sample, so single perfect-lattice runs are no basis for a convergence order.  Means (mean ±
sd of 4) at dx 5 / 2.5 / 1.25 / 0.625 µm, with each refinement's change over its combined
standard error (z):

=====================  =========================================================  ==================
quantity               mean ± sd                                                  z of each halving
=====================  =========================================================  ==================
depth, 100 m/s (µm)    2.45 ± 0.11 / 2.55 ± 0.12 / 2.29 ± 0.04 / 1.77 ± 0.08        +1.2 / -4.1 / -11.6
depth, 200 m/s (µm)    7.53 ± 0.38 / 7.75 ± 0.10 / 7.95 ± 0.10 / 8.40 ± 0.67        +1.1 / +2.8 / +1.3
area, 200 m/s (µm²)    102.2 ± 5.8 / 120.3 ± 2.2 / 108.6 ± 2.5 / 107.0 ± 7.2        +5.8 / -7.0 / -0.4
=====================  =========================================================  ==================

At 200 m/s the perfect lattice's oscillation (7.95 / 7.15 / 7.59) is gone: the means rise
monotonically, by 0.22 / 0.20 / 0.45 µm, the last change within 1.3 standard errors; the scatter
at the finest dx is 8 % of the mean (fracture there is the most sensitive), so a GCI below 5 % needs
more members at 0.625 µm (about 16 for an SE of 2 %), not a finer dx; the crater area converges on
the means (p = 2.9, Richardson 106.8 µm², GCI 0.27 %).  At 100 m/s the fall is resolved (z = -4
and -12) and accelerates: no order.  There the damaged share of the layer nearly halves with each
halving of dx (0.26 / 0.19 / 0.11 / 0.06, ensemble means), and the crater follows.  The crack band
is not what shrinks it: the same ensembles without it (Balsara's switch only, 100 m/s, 16 runs in
24 min 46 s on 2 workers, report ``reports/ch3-ensemble-balsara/``, not a make target) give
2.59 ± 0.13 / 2.55 ± 0.12 / 2.45 ± 0.09 / 2.08 ± 0.18 µm (z = -0.4 / -1.3 / -3.7) with the damaged
share 0.27 / 0.19 / 0.11 / 0.08: a slower fall, resolved only at the finest halving (-15 %), and
the same shrinking damage.  The slow impact's damage is a distributed zone under the contact that
SPH's JH-2 localises into bands a particle or two wide, with or without the crack band, so its
volume falls with dx.  The next step for the slow impacts is a damage regularised over a physical
length (a nonlocal strain or damage average over a fixed radius); the ensembles stay the way to
measure it.  (These ensembles and the contact runs were computed by c27fcc7, whose two-body rows
summed the continuity without fused multiply-adds; the code since gives the bits of af897f5 again,
a round-off difference that moves each member within the ensemble's scatter.)

The nonlocal damage was tried next (``scene.damage_radius_m``: each particle's damage increment is the
average of the local JH-2 increments d eps_p / eps_f within a radius R, bell weight (1 - r²/R²)²,
normalised by the particles present, after Pijaudier-Cabot and Bažant, ``sph/nonlocal.hpp``; R = 5 µm,
so the damage is local at dx 5 µm and spans 2 / 4 / 8 spacings at 2.5 / 1.25 / 0.625 µm; with Balsara's
switch, without the crack band).  Measured 2026-12-25 on the same AVX2-only EPYC, 2 workers of 1
thread: ``make ch3-convergence-nonlocal-ensemble`` (the ensembles above, 34 runs in 58 min 15 s, the
dx 0.625 µm runs 690-718 s of engine time at 100 m/s and 851-867 s at 200 m/s, 1.3 and 1.6 x the
local crack-band runs' 528-566 s: the average over ~200 neighbours in the yielding zone) and ``make
ch3-convergence-nonlocal`` (the fast impacts on the perfect lattice, the matrix and the radius check,
23 runs in 21 min 13 s).  Crater depth at dx 5 / 2.5 / 1.25 / 0.625 µm (means ± sd of 4 at 100 and
200 m/s):

=====================  ==============================================  =================================
V_z                    crater depth (µm)                               three finest: p, Richardson, GCI
=====================  ==============================================  =================================
100 m/s                2.61 ± 0.05 / 3.71 ± 0.05 / 4.25 ± 0.03 / 4.66 ± 0.01   p = 0.42, 5.87 µm, GCI 32 %
200 m/s                7.53 ± 0.03 / 9.14 ± 0.04 / 10.06 ± 0.04 / 10.80 ± 0.01  p = 0.33, 13.6 µm, GCI 33 %
259.8 m/s              9.40 / 12.06 / 13.03 / 13.97                     p = 0.05, no limit (GCI 222 %)
300 m/s                10.23 / 13.59 / 15.11 / 15.85                    p = 1.03, 16.57 µm, GCI 5.7 %
=====================  ==============================================  =================================

What it does: the lattice no longer matters (the sd at 0.625 µm falls from 0.08 / 0.67 µm to 0.01 /
0.01 µm, so single perfect-lattice runs now stand for their ensembles) and the 100 m/s fall turns into
a monotone rise.  What it does not: converge.  Every depth now grows with refinement at an order of
0.3-0.4 at the slow impacts, and the fast impacts, which converged with the local damage (GCI 0.15 % and
0.09 % with the switch alone), no longer do.  The damage spreads to R around every yielding particle
(the damaged share of the layer at 200 m/s and dx 1.25 µm is 0.79 / 0.94 / 0.98 for R = 2.5 / 5 / 10
µm), so the crater depends on the radius too: at dx 1.25 µm, R = 2.5 / 5 / 10 µm gives 3.64 / 4.29 /
4.46 µm at 100 m/s and 9.61 / 10.02 / 10.27 µm at 200 m/s (the radius check on the page).  What is left
of the dx dependence is not the damage: with the nonlocal damage at dx 2.5 µm and 200 m/s, the
viscosity's alpha 0.5 / 1 / 2 gives 9.67 / 9.15 / 8.29 µm, so halving the AV stress (∝ alpha h) adds
0.52 µm where halving dx adds 0.92 µm: about half of each refinement's change is the artificial
viscosity's h in the comminuted layer, the rest the contact's first-order error (the elastic
depression above).

With the bodies meeting by surface contact as well (``make ch3-convergence-nonlocal-contact``:
Balsara's switch, nonlocal damage R = 5 µm, ``scene.interbody = "contact"``, the perfect lattice,
whose scatter the nonlocal damage has removed; 2026-12-25, the same machine, 1-2 workers beside the
test suite), crater depth at dx 5 / 2.5 / 1.25 / 0.625 µm: 100 m/s 3.24 / 4.20 / 4.21 / 4.28 µm (the
last two halvings +0.1 % and +1.7 %: within 2 %, but the changes grow, so no order); 200 m/s 7.26 /
9.69 / 10.12 / 10.17 µm (p = 3.1, Richardson 10.17 µm, GCI 0.08 %; the material 2.5 and 5 µm deep:
GCI 0.37 % and 0.38 %); 259.8 m/s 9.77 / 12.44 / 12.91 / 13.27 µm (p = 0.41, GCI 10 %); 300 m/s
10.81 / 14.15 / 14.54 / 15.21 µm (the changes grow: divergent).  So the two first-order errors named above, the local damage's localisation and the
pressure rule's gap at the interface, were what kept the slow impacts apart: removed together, the
200 m/s depth converges and the 100 m/s one stays within 2 %.  Not converged with them: the crater
area (200 m/s 201 / 225 / 242 µm², p = 0.45, GCI 25 %; it grows with the damaged zone that the
contact lets the sphere open) and the fast impacts (259.8 m/s GCI 10 %, 300 m/s divergent, where the
local damage with the pressure rule gave 0.15 % and 0.09 %).  The production is unchanged until the matrix, the fits and the 2D/3D
pair are redone with all three and the area and the fast impacts are understood.

The depth-against-V_z line, fitted at each dx over the four speeds of that set (the page's "Crater
depth against V_z fitted at each dx"; the grid convergence of the line's own numbers, where the
depths at single speeds need not converge): slope 38.7 / 50.0 / 52.1 / 54.9 nm/(m/s) at dx 5 / 2.5 /
1.25 / 0.625 µm, intercept -0.54 / -0.62 / -0.74 / -1.07 µm, R² 0.996 / 0.997 / 0.994 / 0.998.  The
slope's last two changes (+2.1, +2.8 nm/(m/s)) do not shrink, so the three finest give no order
(divergent); the least-squares fit over all four gives p 1.6, a limit of 54.9 nm/(m/s) and U of the
finest 3.7 nm/(m/s) (6.8 %), outside the 5 % goal, for the same reason as the fast impacts' depths.

2D against 3D under refinement (issue #24 item 4; ``make ch3-reduction`` and ``make
ch3-reduction-nonlocal-contact``: the pair's block, 200 × 75 µm, 200 m/s, at dx 5 and 2.5 µm;
2026-12-25, the same AVX2-only EPYC, 1 worker beside other runs; the 3D run at dx 2.5 µm is 199,208
particles, 719 s and 862 s of engine time).  Crater depth 2D / 3D and their ratio at dx 5 and 2.5 µm:
production model 5.38 / 6.27 µm (3D/2D 1.165) and 6.22 / 8.50 µm (1.366, +17 %); with nonlocal
damage R = 5 µm, Balsara and surface contact 8.16 / 11.50 µm (1.410) and 10.28 / 12.43 µm (1.209,
-14 %).  The ratio is not stable under refinement in either model, so no 3D depth follows from a
converged 2D one by a fixed factor yet; the 3D sphere's crater is 17-41 % deeper than the plane-strain
cylinder's at these dx.  With the combination the dx 5 µm level is the local law (R is one spacing),
and the sphere still moves down at 31-42 m/s at the end of the 120 ns window (the production model's:
-8 to +21 m/s), so the pair needs dx 1.25 µm in 3D (about 1.6 million particles, 16 × 860 s = 3.8
h on one thread) and a longer window before a ratio can be called converged.

Before the ensembles: the next refinement, dx 0.3125 µm, costs 8 times a 0.625 µm run: about 65-80 min per V_z on one
thread, 4-5 h for the four, beyond the 2 h budget.  The production dx stays 2.5 µm (the matrix
within minutes); no dx within the budget meets the goal, and the depth-against-V_z fit is not
redone on extrapolated values because the depths have none (the page says so).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sph_scenes.impact import FIXED_DEPTHS_M, ImpactConfig, fixed_depth_key, fixed_depth_metrics
from studies._speed_accuracy import (ConvergenceQuantity, convergence_chart, convergence_record, convergence_records,
                                     convergence_table, ensemble_means, ensemble_table,
                                     layer_cost, resolution_cost)
from tbcrun import Config, RunSpec, Study, param
from tbcrun.config import replace


@dataclass(frozen=True)
class ImpactStudyConfig(Config):
    scene: ImpactConfig = param(ImpactConfig())
    speeds_m_per_s: tuple[float, ...] = param((100.0, 200.0, 300.0), unit="m/s", doc="impact speeds", gt=0.0)
    angles_deg: tuple[float, ...] = param((0.0, 30.0, 60.0), unit="deg", doc="angle from the surface normal",
                                          ge=0.0, lt=90.0)
    vz_series_m_per_s: float = param(259.8, unit="m/s", doc="V_z of the tangential-speed series", gt=0.0)
    vx_series_m_per_s: tuple[float, ...] = param((0.0, 150.0, 259.8), unit="m/s", doc="V_x of the series", ge=0.0)
    resolution_dx_m: tuple[float, ...] = param((5e-6, 2.5e-6, 1.25e-6), unit="m",
                                               doc="dx of the resolution (grid-convergence) series, refined by "
                                                   "a constant ratio", gt=0.0)
    resolution_vz_m_per_s: tuple[float, ...] = param((200.0,), unit="m/s",
                                                     doc="V_z of the resolution series (normal incidence; "
                                                         "make ch3-convergence: every V_z of the design)", gt=0.0)
    resolution_seeds: tuple[int, ...] = param((), doc="seeds of the resolution series: each point runs once per seed "
                                                  "on a lattice jittered by resolution_jitter dx, and the grid "
                                                  "convergence takes the means (empty: one run on the perfect lattice; "
                                                  "make ch3-convergence-ensemble)", ge=0)
    resolution_jitter: float = param(0.01, doc="lattice jitter of the seeded resolution runs (fraction of dx; "
                                               "scene.lattice_jitter)", gt=0.0, lt=0.5)
    gci_goal: float = param(0.05, doc="goal for the GCI of the finest run (fraction)", gt=0.0, lt=1.0)
    window_check_s: float = param(0.0, unit="s", doc="a longer window after contact for the 200 m/s normal impact "
                                                     "at every dx of the resolution series (0: none; make "
                                                     "ch3-convergence: 300 ns)", ge=0.0)
    av_check_alphas: tuple[float, ...] = param((0.5, 2.0), doc="artificial-viscosity alphas of the AV check (the "
                                                               "normal 200 m/s impact at the main dx; empty: none)",
                                               gt=0.0)
    damage_radius_check_m: tuple[float, ...] = param((), unit="m", doc="radii of the nonlocal-damage check: the "
                                                     "normal impacts at damage_radius_check_vz_m_per_s at "
                                                     "damage_radius_check_dx_m with each nonlocal radius (the "
                                                     "material length's weight in the crater; empty: none)", gt=0.0)
    damage_radius_check_dx_m: float = param(1.25e-6, unit="m", doc="dx of the nonlocal-damage check", gt=0.0)
    damage_radius_check_vz_m_per_s: tuple[float, ...] = param((100.0, 200.0), unit="m/s",
                                                              doc="V_z of the nonlocal-damage check", gt=0.0)
    ref3d: bool = param(True, doc="run the 2D-against-3D pair")
    ref3d_width_m: float = param(200e-6, unit="m", doc="block width of the 2D/3D pair", gt=0.0)
    ref3d_depth_m: float = param(75e-6, unit="m", doc="block depth of the 2D/3D pair", gt=0.0)
    ref3d_dx_m: float = param(5e-6, unit="m", doc="dx of the 2D/3D pair", gt=0.0)
    ref3d_speed_m_per_s: float = param(200.0, unit="m/s", doc="speed of the 2D/3D pair", gt=0.0)
    ref3d_extra_dx_m: tuple[float, ...] = param((), unit="m", doc="further dx of the 2D/3D pair: the pair at each, "
                                                "so that the 2D/3D ratio is shown stable under refinement (issue "
                                                "#24 item 4)", gt=0.0)
    hertz: bool = param(True, doc="run the 3D elastic low-speed impact against Hertz")
    hertz_speed_m_per_s: float = param(20.0, unit="m/s", doc="speed of the elastic Hertz check", gt=0.0)
    hertz_dx_m: float = param(5e-6, unit="m", doc="dx of the Hertz check", gt=0.0)
    # the boundary check: the SPEC block's fixed bottom against an absorbing layer below and beside it
    boundary_check_layers_m: tuple[float, ...] = param((125e-6, 250e-6, 500e-6), unit="m",
                                                       doc="absorbing-layer thicknesses of the boundary check "
                                                           "(normal incidence at boundary_check_speed_m_per_s; "
                                                           "empty: no check)", gt=0.0)
    boundary_check_speed_m_per_s: float = param(200.0, unit="m/s", doc="speed of the boundary check", gt=0.0)


# finished runs kept whole in the repository (config, meta, metrics; tbcrun.runs.RunArchive), restored
# when their folders are missing: the seeded resolution runs of make ch3-convergence-ensemble (32 runs,
# 41 min on 2 workers) and of make ch3-convergence-nonlocal-ensemble (32 runs, 58 min), whose reports
# read only their metrics
RUN_ARCHIVE = Path(__file__).with_name("archive") / "ch3-runs.json"


def _vel(speed, angle_deg):
    a = math.radians(angle_deg)
    return round(speed * math.sin(a), 6), round(speed * math.cos(a), 6)


def design(cfg: ImpactStudyConfig) -> list[RunSpec]:
    runs, seen = [], {}
    for v in cfg.speeds_m_per_s:
        for a in cfg.angles_deg:
            vx, vz = _vel(v, a)
            seen[(round(vx, 1), round(vz, 1))] = True
            runs.append(RunSpec(f"v{v:g}-a{a:g}", replace(cfg.scene, vx_m_per_s=vx, vz_m_per_s=vz)))
    for vx in cfg.vx_series_m_per_s:
        key = (round(vx, 1), round(cfg.vz_series_m_per_s, 1))
        if key in seen:
            continue
        runs.append(RunSpec(f"vz{cfg.vz_series_m_per_s:g}-vx{vx:g}",
                            replace(cfg.scene, vx_m_per_s=vx, vz_m_per_s=cfg.vz_series_m_per_s)))
    normal_vz = [r.config.vz_m_per_s for r in runs if r.config.vx_m_per_s == 0.0]
    for vz in cfg.resolution_vz_m_per_s:
        for dx in cfg.resolution_dx_m:
            for seed in cfg.resolution_seeds:   # an ensemble per point: the main dx too (the matrix has no jitter)
                runs.append(RunSpec(f"{_res_name(vz, dx)}-s{seed}",
                                    replace(cfg.scene, dx_m=dx, vx_m_per_s=0.0, vz_m_per_s=vz, frames=0,
                                            lattice_jitter=cfg.resolution_jitter, seed=seed),
                                    cost=resolution_cost(cfg.scene.dx_m, dx)))
            if cfg.resolution_seeds:
                continue
            if math.isclose(dx, cfg.scene.dx_m) and any(math.isclose(vz, v) for v in normal_vz):
                continue   # the matrix run is the point at the main resolution
            runs.append(RunSpec(_res_name(vz, dx), replace(cfg.scene, dx_m=dx, vx_m_per_s=0.0, vz_m_per_s=vz, frames=0),
                                cost=resolution_cost(cfg.scene.dx_m, dx)))
    if cfg.ref3d:
        for k, dx in enumerate((cfg.ref3d_dx_m,) + tuple(cfg.ref3d_extra_dx_m)):
            tag = "" if k == 0 else f"-dx{dx * 1e6:g}um"   # the first pair keeps its name (finished runs reused)
            for d in (2, 3):
                runs.append(RunSpec(f"ref{d}d-v{cfg.ref3d_speed_m_per_s:g}{tag}",
                                    replace(cfg.scene, dim=d, dx_m=dx, width_m=cfg.ref3d_width_m,
                                            depth_m=cfg.ref3d_depth_m, vx_m_per_s=0.0,
                                            vz_m_per_s=cfg.ref3d_speed_m_per_s, frames=3 if k == 0 else 0),
                                    cost=(5.0 if d == 3 else 1.0) * resolution_cost(cfg.ref3d_dx_m, dx, d)))
    if cfg.hertz:
        runs.append(RunSpec(f"hertz3d-v{cfg.hertz_speed_m_per_s:g}",
                            replace(cfg.scene, dim=3, dx_m=cfg.hertz_dx_m, width_m=cfg.ref3d_width_m,
                                    depth_m=cfg.ref3d_depth_m, coating_strength="elastic",
                                    vx_m_per_s=0.0, vz_m_per_s=cfg.hertz_speed_m_per_s,
                                    gap_m=0.05 * cfg.hertz_dx_m, t_contact_window_s=200e-9,
                                    record_every=4, frames=3), cost=5.0))
    if cfg.window_check_s > 0:
        for dx in cfg.resolution_dx_m:
            runs.append(RunSpec(_window_name(cfg, dx), replace(cfg.scene, dx_m=dx, vx_m_per_s=0.0, vz_m_per_s=200.0,
                                                              frames=0, t_contact_window_s=cfg.window_check_s),
                                cost=resolution_cost(cfg.scene.dx_m, dx) * cfg.window_check_s
                                / cfg.scene.t_contact_window_s))
    for alpha in cfg.av_check_alphas:
        if not math.isclose(alpha, cfg.scene.av_alpha):
            runs.append(RunSpec(f"av{alpha:g}-v200", replace(cfg.scene, vx_m_per_s=0.0, vz_m_per_s=200.0, frames=0,
                                                             av_alpha=alpha)))
    for R in cfg.damage_radius_check_m:
        for vz in cfg.damage_radius_check_vz_m_per_s:
            runs.append(RunSpec(f"dr{R * 1e6:g}um-v{vz:g}",
                                replace(cfg.scene, dx_m=cfg.damage_radius_check_dx_m, vx_m_per_s=0.0, vz_m_per_s=vz,
                                        frames=0, damage_reference_dx_m=0.0, damage_radius_m=R),
                                cost=resolution_cost(cfg.scene.dx_m, cfg.damage_radius_check_dx_m)))
    for L in cfg.boundary_check_layers_m:
        runs.append(RunSpec(_layer_name(cfg, L),
                            replace(cfg.scene, vx_m_per_s=0.0, vz_m_per_s=cfg.boundary_check_speed_m_per_s, frames=0,
                                    absorbing_layer_m=L),
                            cost=layer_cost(cfg.scene.width_m, cfg.scene.depth_m, L)))
    return runs


def _res_name(vz: float, dx: float) -> str:
    return f"res-v{vz:g}-dx{dx * 1e6:g}um"


def _window_name(cfg: ImpactStudyConfig, dx: float) -> str:
    return f"win{cfg.window_check_s * 1e9:g}ns-v200-dx{dx * 1e6:g}um"


def _layer_name(cfg: ImpactStudyConfig, L: float) -> str:
    return f"v{cfg.boundary_check_speed_m_per_s:g}-a0-layer{L * 1e6:g}um"


def execute(run_cfg: ImpactConfig, ctx) -> dict:
    from sph_scenes.impact import run

    return run(run_cfg, ctx.outdir, progress=ctx.progress)


def hertz_reference(run_cfg: ImpactConfig) -> dict:
    """Hertz contact time and peak overlap of the elastic sphere on an elastic half-space [s, m]."""
    from sph_scenes.impact import G_ALUMINA, NU_ALUMINA, sphere_mass
    from tbc_analysis.analytic.hertz import effective_modulus, hertz_contact_time, hertz_max_overlap

    E = 2.0 * G_ALUMINA * (1.0 + NU_ALUMINA)
    Ee = effective_modulus(E, NU_ALUMINA, E, NU_ALUMINA)
    m = sphere_mass(replace(run_cfg, dim=3))
    R = 0.5 * run_cfg.sphere_diameter_m
    v = run_cfg.vz_m_per_s
    return dict(contact_time_s=float(hertz_contact_time(m, R, Ee, v)),
                max_overlap_m=float(hertz_max_overlap(m, R, Ee, v)), E_eff_Pa=float(Ee))


def fit_line(x, y):
    """Least-squares y = a + b x; returns (a, b, R²)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    ss = np.sum((y - y.mean()) ** 2)
    return float(a), float(b), float(1.0 - np.sum(res**2) / ss) if ss > 0 else 1.0


def _ratio(a, b):
    return a / b if a is not None and b not in (None, 0.0) else None


def _reduction_report(ref, page) -> dict:
    """The 2D/3D pair at each of its dx (``ref``: dx -> {2: outcome, 3: outcome}, coarse first):
    the plane-strain reduction's ratios, and whether they hold under refinement."""
    rows, by_dx = [], []
    for dx, pair in ref.items():
        m2, m3 = pair[2].metrics, pair[3].metrics
        by_dx.append(dict(dx_m=dx, crater_depth_2d_m=m2["crater_depth_m"], crater_depth_3d_m=m3["crater_depth_m"],
                          depth_ratio_3d_over_2d=_ratio(m3["crater_depth_m"], m2["crater_depth_m"]),
                          peak_penetration_2d_m=m2["peak_penetration_m"], peak_penetration_3d_m=m3["peak_penetration_m"],
                          penetration_ratio_3d_over_2d=_ratio(m3["peak_penetration_m"], m2["peak_penetration_m"]),
                          wall_2d_s=m2["engine_wall_s"], wall_3d_s=m3["engine_wall_s"]))
        for d in (2, 3):
            m = pair[d].metrics
            rows.append([f"{d}D", dx * 1e6, m["n_particles"], m["crater_depth_m"] * 1e6, m["peak_penetration_m"] * 1e6,
                         m["rebound_vz_m_per_s"], m["internal_coating_final_J"] / m["kinetic_energy_0_J"],
                         by_dx[-1]["depth_ratio_3d_over_2d"] if d == 3 else None, m["engine_wall_s"]])
    page.heading("Reduction: plane strain against 3D")
    page.table("Same block and speed (normal incidence) at each dx; 2D models a cylinder, 3D the sphere",
               ["model", "dx (µm)", "particles", "crater depth (µm)", "peak penetration (µm)", "rebound V_z (m/s)",
                "coating internal / KE0 (-)", "depth 3D / 2D", "wall (s)"], rows, csv_name="reduction_2d_3d.csv")
    out = {"reduction_2d_vs_3d": by_dx[0]}
    if len(by_dx) > 1:
        out["reduction_2d_vs_3d_by_dx"] = by_dx
        r = [b["depth_ratio_3d_over_2d"] for b in by_dx]
        if None not in r:
            dxs = " / ".join(f"{b['dx_m'] * 1e6:g}" for b in by_dx)
            page.text(f"3D / 2D crater depth at dx {dxs} µm: "
                      f"{' / '.join(f'{x:.3f}' for x in r)}; the last refinement moves it by "
                      f"{100 * (r[-1] / r[-2] - 1):+.1f} %.")
    return out


def _groups(outcomes):
    layer = [o for o in outcomes if "-layer" in o.spec.name]
    main = [o for o in outcomes if o.spec.name.startswith(("v", "vz")) and "-layer" not in o.spec.name]
    res = [o for o in outcomes if o.spec.name.startswith(("res-", "win"))]
    ref = {}   # dx -> {dim: outcome}: the 2D/3D pair at each of its dx
    for o in outcomes:
        if o.spec.name.startswith("ref"):
            ref.setdefault(o.spec.config.dx_m, {})[o.spec.config.dim] = o
    ref = {dx: pair for dx, pair in sorted(ref.items(), reverse=True) if len(pair) == 2}
    hz = [o for o in outcomes if o.spec.name.startswith("hertz")]
    return main, res, ref, hz, layer


def report(cfg: ImpactStudyConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    main, res, ref, hz, layer = _groups(outcomes)
    unit_e = "J/m" if cfg.scene.dim == 2 else "J"
    page.text(f"Main matrix: {cfg.scene.dim}D, dx = {cfg.scene.dx_m * 1e6:g} µm, block "
              f"{cfg.scene.width_m * 1e6:g} × {cfg.scene.depth_m * 1e6:g} µm (JH-2 top "
              f"{cfg.scene.jh2_layer_m * 1e6:g} µm, elastic SPH support, bottom fixed). "
              f"Energies in {unit_e} (2D: per metre of depth). ParaView: each run folder's `vtu/series.pvd` "
              "(fields von_mises, damage, pressure, velocity).")
    metrics = {}
    if main:
        rows = []
        for o in main:
            m = o.metrics
            rows.append([o.spec.name, m["vx_m_per_s"], m["vz_m_per_s"], m["crater_depth_m"] * 1e6,
                         m["crater_width_m"] * 1e6, m["crater_area_m2"] * (1e12 if True else 1),
                         m["peak_surface_depression_m"] * 1e6, m["peak_penetration_m"] * 1e6, m["internal_coating_final_J"], m["kinetic_sphere_final_J"],
                         m["rebound_vz_m_per_s"], m["sphere_flattening_max"], m["vm_max_coating_Pa"] / 1e9,
                         m["damaged_fraction_top"], m["energy_balance_rel"], o.wall_time_s])
        page.heading("Craters, energies, sphere")
        page.table("Runs of the design matrix (crater depth = permanent downward displacement of the original surface)",
                   ["run", "V_x (m/s)", "V_z (m/s)", "crater depth (µm)", "crater width (µm)",
                    "crater area (µm², 2D: cross-section)", "peak surface depression (µm)", "peak penetration (µm)",
                    f"coating internal energy ({unit_e})", f"sphere kinetic, end ({unit_e})",
                    "rebound V_z (m/s)", "sphere max flattening (-)", "max von Mises coating (GPa)",
                    "damaged fraction (D>0.99) of JH-2 layer", "energy balance error (-)", "wall (s)"],
                   rows, csv_name="impact_runs.csv")
        vz = np.array([o.metrics["vz_m_per_s"] for o in main])
        dep = np.array([o.metrics["crater_depth_m"] for o in main])
        ie = np.array([o.metrics["internal_coating_final_J"] for o in main])
        a, b, r2 = fit_line(vz, dep)
        a2, b2, r22 = fit_line(vz**2, ie)
        metrics.update(depth_vs_vz=dict(intercept_m=a, slope_s=b, r2=r2),
                       internal_vs_vz2=dict(intercept_J=a2, slope=b2, r2=r22))
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        ax[0].scatter(vz, dep * 1e6, c=[o.metrics["vx_m_per_s"] for o in main], cmap="viridis")
        xx = np.linspace(0, vz.max() * 1.05, 50)
        ax[0].plot(xx, (a + b * xx) * 1e6, "k--", label=f"fit: {a * 1e6:.2f} µm + {b * 1e9:.3f} nm/(m/s) V_z, R² = {r2:.3f}")
        ax[0].set_xlabel("V_z (m/s)"); ax[0].set_ylabel("crater depth (µm)"); ax[0].legend(fontsize=8)
        ax[0].set_title("colour: V_x")
        ax[1].scatter(vz**2, ie)
        xx2 = np.linspace(0, (vz**2).max() * 1.05, 50)
        ax[1].plot(xx2, a2 + b2 * xx2, "k--", label=f"fit R² = {r22:.3f}")
        ax[1].set_xlabel("V_z² (m²/s²)"); ax[1].set_ylabel(f"coating internal energy at the end ({unit_e})")
        ax[1].legend(fontsize=8)
        page.figure(fig, "depth_energy_vs_vz", "Crater depth against V_z with a fitted line; coating internal "
                    "energy against V_z².")
        plt.close(fig)
        # energy histories and penetration
        fig, axes = plt.subplots(1, 3, figsize=(15, 4))
        for o in main:
            f = np.load(o.folder.path / "fields.npz")
            t = f["h_time_s"] * 1e9
            l, = axes[0].plot(t, f["h_total_coating_J"], label=o.spec.name)
            axes[0].plot(t, f["h_total_sphere_J"], "--", color=l.get_color())
            axes[1].plot(t, f["h_internal_coating_J"], color=l.get_color())
            axes[1].plot(t, f["h_kinetic_coating_J"], ":", color=l.get_color())
            axes[2].plot(t, f["h_penetration_m"] * 1e6, color=l.get_color())
        axes[0].set_title("total energy: coating (solid), sphere (dashed)")
        axes[1].set_title("coating internal (solid), kinetic (dotted)")
        axes[2].set_title("sphere penetration below the surface (µm)")
        for x in axes:
            x.set_xlabel("time (ns)")
        axes[0].set_ylabel(unit_e)
        axes[0].legend(fontsize=6)
        page.figure(fig, "energy_histories", "Energy histories of coating and sphere (total, internal, kinetic) "
                    "and the sphere's penetration against physical time.")
        plt.close(fig)
        # sphere kinetic/internal
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for o in main:
            f = np.load(o.folder.path / "fields.npz")
            t = f["h_time_s"] * 1e9
            l, = ax.plot(t, f["h_kinetic_sphere_J"], label=o.spec.name)
            ax.plot(t, f["h_internal_sphere_J"], ":", color=l.get_color())
        ax.set_xlabel("time (ns)"); ax.set_ylabel(unit_e); ax.set_yscale("symlog", linthresh=1e-4)
        ax.set_title("sphere kinetic (solid) and internal (dotted) energy"); ax.legend(fontsize=6)
        page.figure(fig, "sphere_energy", "Sphere energies against time.")
        plt.close(fig)
        # von Mises fields at peak penetration
        sel = [o for o in main if o.spec.name in ("v100-a0", "v300-a0", "v300-a60")] or main[:3]
        fig, axes = plt.subplots(1, len(sel), figsize=(5 * len(sel), 3.6), squeeze=False)
        for ax, o in zip(axes[0], sel):
            f = np.load(o.folder.path / "fields.npz")
            x = f["peak_x_m"] * 1e6
            win = (np.abs(x[:, 0]) < 80) & (x[:, -1] > -70)
            if o.spec.config.dim == 3:
                win &= np.abs(x[:, 1]) < 0.6 * o.spec.config.dx_m * 1e6
            sc = ax.scatter(x[win, 0], x[win, -1], c=f["peak_von_mises_Pa"][win] / 1e9, s=4, cmap="inferno")
            fig.colorbar(sc, ax=ax, label="von Mises (GPa)")
            ax.set_aspect("equal"); ax.set_title(f"{o.spec.name}, t = {float(f['peak_t_s']) * 1e9:.0f} ns")
            ax.set_xlabel("x (µm)")
        page.figure(fig, "von_mises", "von Mises stress at peak penetration (sphere and coating).")
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(6.5, 3.5))
        for o in main:
            f = np.load(o.folder.path / "fields.npz")
            ax.plot(f["profile_x_m"] * 1e6, -f["profile_depth_m"] * 1e6, label=o.spec.name)
        ax.set_xlim(-80, 80); ax.set_xlabel("x (µm)"); ax.set_ylabel("surface displacement (µm)")
        ax.legend(fontsize=6)
        page.figure(fig, "crater_profiles", "Crater profiles (original surface particles, end of the window).")
        plt.close(fig)
    if res:
        metrics["grid_convergence"] = _convergence_report(cfg, main, res, page)
    if ref:
        metrics.update(_reduction_report(ref, page))
    if hz:
        o = hz[0]
        ref_h = hertz_reference(o.spec.config)
        metrics["hertz"] = dict(sph_contact_time_s=o.metrics["contact_time_s"],
                                hertz_contact_time_s=ref_h["contact_time_s"],
                                sph_peak_penetration_m=o.metrics["peak_penetration_m"],
                                hertz_max_overlap_m=ref_h["max_overlap_m"],
                                rebound_vz_m_per_s=o.metrics["rebound_vz_m_per_s"])
        page.heading("Verification: elastic impact against Hertz")
        page.table("3D elastic sphere on the elastic block", ["quantity", "SPH", "Hertz"],
                   [["contact time (ns)", (o.metrics["contact_time_s"] or float("nan")) * 1e9,
                     ref_h["contact_time_s"] * 1e9],
                    ["peak overlap (µm)", o.metrics["peak_penetration_m"] * 1e6, ref_h["max_overlap_m"] * 1e6],
                    ["rebound speed / impact speed", o.metrics["rebound_vz_m_per_s"] / o.metrics["vz_m_per_s"], 1.0]])
    av = [o for o in outcomes if o.spec.name.startswith("av")]
    if av:
        metrics["av_check"] = _av_report(cfg, main, av, page)
    if layer:
        metrics["boundary_check"] = _boundary_report(cfg, main, layer, page)
    dr = [o for o in outcomes if o.spec.name.startswith("dr")]
    if dr:
        metrics["damage_radius_check"] = _damage_radius_report(dr, page)
    page.metrics.update(metrics)
    page.metrics["runs"] = {o.spec.name: o.metrics for o in outcomes}


CONVERGENCE_QUANTITIES = (
    ConvergenceQuantity("crater_depth_m", "crater depth", 1e6, "µm"),
    ConvergenceQuantity("crater_depth_smoothed_m", "crater depth, smoothed over 5 µm", 1e6, "µm"),
    ConvergenceQuantity("crater_area_m2", "crater area (2D: cross-section)", 1e12, "µm²"),
    ConvergenceQuantity("crater_area_fixed_m2", "crater area, fixed 0.1 µm threshold", 1e12, "µm²"),
) + tuple(ConvergenceQuantity(fixed_depth_key(d0, sm), f"displacement of the material {d0 * 1e6:g} µm deep"
                              + (", smoothed over 5 µm" if sm else ""), 1e6, "µm")
          for d0 in FIXED_DEPTHS_M for sm in (False, True))


def _add_fixed_depths(outcome) -> None:
    """The displacements at the fixed material depths (:func:`sph_scenes.impact.fixed_depth_metrics`)
    into a run's metrics, from the final positions in its ``fields.npz`` (so that runs from before the
    measure have it too); a run without the file keeps them missing, and the table says so."""
    if fixed_depth_key(FIXED_DEPTHS_M[0]) in outcome.metrics:
        return
    f = outcome.folder.path / "fields.npz"
    if f.is_file():
        with np.load(f) as z:
            outcome.metrics.update(fixed_depth_metrics(outcome.spec.config, z["final_x_m"]))


def _resolution_series(cfg: ImpactStudyConfig, main, res) -> dict:
    """Per V_z of the resolution series: its runs at every dx, the matrix run at the main dx included
    (with seeds: the jittered runs only, averaged later)."""
    series = {}
    for vz in cfg.resolution_vz_m_per_s:
        runs = [o for o in res if o.spec.name.startswith("res-") and math.isclose(o.spec.config.vz_m_per_s, vz)]
        if not cfg.resolution_seeds:
            runs += [o for o in main if o.spec.config.vx_m_per_s == 0.0
                     and math.isclose(o.spec.config.vz_m_per_s, vz)
                     and math.isclose(o.spec.config.dx_m, cfg.scene.dx_m)][:1]
        if runs:
            series[f"V_z {vz:g} m/s"] = runs
    win = [o for o in res if o.spec.name.startswith("win")]
    if win:
        series[f"V_z 200 m/s, window {cfg.window_check_s * 1e9:g} ns"] = win
    return series


def _convergence_report(cfg: ImpactStudyConfig, main, res, page) -> dict:
    """Grid-convergence table (observed order, Richardson value, GCI of the finest run) per V_z and
    the speed-against-accuracy chart from the same runs."""
    series = _resolution_series(cfg, main, res)
    for runs in series.values():
        for o in runs:
            _add_fixed_depths(o)
    ensemble = None
    if cfg.resolution_seeds:   # the grid convergence of the ensemble means
        series = {case: ensemble_means(runs) for case, runs in series.items()}
    recs = convergence_records(series, CONVERGENCE_QUANTITIES, cfg.scene.dx_m, cfg.gci_goal)
    dxs = sorted({o.metrics["dx_m"] for runs in series.values() for o in runs})
    page.heading("Grid convergence and speed against accuracy")
    page.text(f"The same normal impact at every dx ({', '.join(f'{d * 1e6:g}' for d in dxs)} µm), the same block, "
              f"the same measurement window ({cfg.scene.t_contact_window_s * 1e9:g} ns after the nominal contact, "
              "the sphere starting one dx above the surface). Observed order p = ln((f3 - f2)/(f2 - f1))/ln r, "
              "Richardson value and Roache's GCI of the finest run (safety factor 1.25) from the three finest "
              "runs; with four or more runs also the next coarser triple's order and a least-squares fit over all "
              "(Eça & Hoekstra 2014). A sequence that oscillates or diverges has no order or Richardson value and "
              f"says so in the last column. Goal: GCI of the finest run below {100 * cfg.gci_goal:g} %. "
              "The crater depth is that of the top particle row, a layer dx/2 deep and one particle thick; the "
              f"displacement of the material {' and '.join(f'{d * 1e6:g}' for d in FIXED_DEPTHS_M)} µm deep follows the "
              "same material at every dx (interpolated between the rows that bracket it; missing at a dx whose top "
              "row's centre lies below it)."
              + (f" The last series repeats 200 m/s with a {cfg.window_check_s * 1e9:g} ns window, to see whether the "
                 "crater converges once the sphere has stopped." if cfg.window_check_s > 0 else ""))
    if cfg.resolution_seeds:
        page.text(f"Ensembles: every point of the series is run {len(cfg.resolution_seeds)} times, the block's "
                  f"particles displaced from their lattice sites by a uniform ±{cfg.resolution_jitter:g} dx along each "
                  "axis (seeds " + ", ".join(str(s) for s in cfg.resolution_seeds) + "), and the grid convergence "
                  "below takes the means. A perturbation this small changes nothing physical; what it changes is "
                  "what the perfect lattice's symmetry sets. The table of the means gives each refinement's change "
                  "over its combined standard error (|z| < 2: a change the ensemble does not resolve).")
        keys = ("crater_depth_m", "crater_depth_smoothed_m", "crater_area_m2", fixed_depth_key(FIXED_DEPTHS_M[0]))
        ensemble = ensemble_table(page, series, [q for q in CONVERGENCE_QUANTITIES if q.key in keys],
                                  "Ensemble means per dx (mean ± sd, runs)", "ensemble.csv")
    convergence_table(page, recs, "Grid convergence per V_z (values in the quantity's unit)", "grid_convergence.csv")
    convergence_chart(page, recs, "speed_accuracy",
                      "Error against the Richardson value of the three finest runs (else against the finest run, "
                      "marked) against the run's wall time, one point per dx (µm, labels); large ring: the "
                      f"production dx {cfg.scene.dx_m * 1e6:g} µm.")
    page.table("Runs of the resolution series", ["run", "dx (µm)", "V_z (m/s)", "particles", "steps", "wall (s)"],
               [[o.spec.name, o.metrics["dx_m"] * 1e6, o.metrics["vz_m_per_s"], o.metrics["n_particles"],
                 o.metrics["steps"], o.metrics["engine_wall_s"]]
                for runs in series.values() for o in sorted(runs, key=lambda o: o.metrics["dx_m"])],
               csv_name="resolution.csv")
    out = dict(records=recs)
    if ensemble is not None:
        out["ensemble"] = dict(seeds=list(cfg.resolution_seeds), jitter=cfg.resolution_jitter, means=ensemble)
    depth = [r for r in recs if r["quantity"] == "crater_depth_m"]
    ok = [r for r in depth if r["three_grid"] and r["three_grid"]["kind"] == "monotonic"]
    if len(ok) >= 2 and len(ok) == len(depth):
        vz = [series[r["case"]][0].metrics["vz_m_per_s"] for r in ok]
        a, b, r2 = fit_line(vz, [r["f_reference"] for r in ok])
        out["depth_vs_vz_extrapolated"] = dict(intercept_m=a, slope_s=b, r2=r2, n=len(ok))
        page.text(f"Richardson-extrapolated crater depth against V_z (normal incidence, {len(ok)} speeds): "
                  f"{a * 1e6:.2f} µm + {b * 1e9:.3f} nm/(m/s) V_z, R² = {r2:.3f}.")
    elif depth:
        bad = ", ".join(f"{r['case']} ({r['three_grid']['kind'] if r['three_grid'] else 'fewer than 3 runs'})"
                        for r in depth if r not in ok)
        page.text(f"The depth-against-V_z fit is not redone on extrapolated depths: no Richardson value at {bad}; "
                  "the fit above stays on the production runs.")
    fit = _depth_fit_convergence(cfg, series, page)
    if fit:
        out["depth_vs_vz_fit_by_dx"] = fit
    return out


FIT_QUANTITIES = (ConvergenceQuantity("depth_vs_vz_slope_s", "slope of crater depth against V_z", 1e9, "nm/(m/s)"),
                  ConvergenceQuantity("depth_vs_vz_intercept_m", "intercept of that line", 1e6, "µm"),
                  ConvergenceQuantity("depth_vs_vz_r2", "R² of that line", 1.0, "-"))


def _depth_fit_convergence(cfg: ImpactStudyConfig, series, page) -> dict | None:
    """The depth-against-V_z line fitted at each dx of the resolution series (normal incidence, every
    V_z present at that dx), and the grid convergence of its slope and intercept over dx: the fit's
    own numbers converge where the depths at single speeds need not (issue #24 item 4). None with
    fewer than two speeds or three dx."""
    by_dx: dict[float, list] = {}
    for case, runs in series.items():
        if "window" in case:
            continue
        for o in runs:
            by_dx.setdefault(round(float(o.metrics["dx_m"]), 15), []).append(o)
    n_vz = max((len(v) for v in by_dx.values()), default=0)
    levels = {dx: runs for dx, runs in by_dx.items() if len(runs) == n_vz and n_vz >= 2}
    if len(levels) < 3:
        return None
    rows, fits = [], []
    for dx in sorted(levels, reverse=True):
        runs = levels[dx]
        vz = [o.spec.config.vz_m_per_s for o in runs]
        a, b, r2 = fit_line(vz, [o.metrics["crater_depth_m"] for o in runs])
        wall = sum(float(o.metrics.get("engine_wall_s", 0.0)) for o in runs)
        fits.append(dict(dx_m=dx, intercept_m=a, slope_s=b, r2=r2, n=len(runs), wall_s=wall))
        rows.append([dx * 1e6, len(runs), a * 1e6, b * 1e9, r2, wall])
    page.table(f"Crater depth against V_z fitted at each dx (normal incidence, {n_vz} speeds): a line per "
               "resolution", ["dx (µm)", "speeds", "intercept (µm)", "slope (nm/(m/s))", "R²", "wall of its runs (s)"],
               rows, csv_name="depth_fit_by_dx.csv")
    dx = [f["dx_m"] for f in fits]
    wall = [f["wall_s"] for f in fits]
    names = [f"fit at dx {d * 1e6:g} µm" for d in dx]
    recs = [convergence_record("depth against V_z", q, dx, [f[k] for f in fits], wall, names, cfg.scene.dx_m,
                               cfg.gci_goal)
            for q, k in zip(FIT_QUANTITIES, ("slope_s", "intercept_m", "r2"))]
    convergence_table(page, recs, "Grid convergence of the fitted line (the line over the speeds at each dx)",
                      csv_name="depth_fit_convergence.csv")
    return dict(levels=fits, records=recs)


_AV_KEYS = (("crater_depth_m", "crater depth", 1e6, "µm"),
            ("crater_depth_smoothed_m", "crater depth, smoothed", 1e6, "µm"),
            ("crater_area_m2", "crater area", 1e12, "µm²"), ("rebound_vz_m_per_s", "V_z at the end", 1.0, "m/s"))


def _av_report(cfg: ImpactStudyConfig, main, av, page) -> dict:
    """The normal 200 m/s impact at the main dx with other artificial-viscosity alphas: the AV stress
    (∝ alpha rho c h |div v|) resists the flow of the fully damaged JH-2 layer, so a crater that
    depends on alpha at fixed dx depends on h for the same reason (the resolution series)."""
    ref = [o for o in main if o.spec.name == "v200-a0"]
    runs = sorted(ref + av, key=lambda o: o.spec.config.av_alpha)
    page.heading("Artificial-viscosity check")
    page.text("The normal 200 m/s impact at the main dx with the Monaghan viscosity's alpha changed (beta kept at "
              f"{cfg.scene.av_beta:g}): its stress is proportional to alpha h, so at a fixed alpha it falls with "
              "dx, and a crater that moves with alpha at a fixed dx moves with dx for the same reason.")
    page.table(f"AV check (dx {cfg.scene.dx_m * 1e6:g} µm)", ["run", "alpha"] + [f"{t} ({u})" for _, t, _, u in _AV_KEYS]
               + ["wall (s)"],
               [[o.spec.name, o.spec.config.av_alpha] + [o.metrics.get(k, 0.0) * f for k, _, f, _ in _AV_KEYS]
                + [o.metrics["engine_wall_s"]] for o in runs], csv_name="av_check.csv")
    return {f"{o.spec.config.av_alpha:g}": {k: o.metrics.get(k) for k, *_ in _AV_KEYS} for o in runs}


_RADIUS_KEYS = (("crater_depth_m", "crater depth", 1e6, "µm"),
                ("crater_depth_smoothed_m", "crater depth, smoothed", 1e6, "µm"),
                ("crater_area_m2", "crater area", 1e12, "µm²"),
                ("damaged_fraction_top", "damaged fraction of the JH-2 layer", 1.0, "-"),
                ("rebound_vz_m_per_s", "V_z at the end", 1.0, "m/s"))


def _damage_radius_report(runs, page) -> dict:
    """The normal impacts at one dx with the nonlocal damage over several radii: how much of the
    crater the material length sets (a radius of a spacing or less is the local law)."""
    runs = sorted(runs, key=lambda o: (o.spec.config.vz_m_per_s, o.spec.config.damage_radius_m))
    page.heading("Nonlocal-damage check: the radius")
    page.text("The nonlocal JH-2 damage averages each step's damage increments over a radius R (sph/nonlocal.hpp): "
              "a material length, so the crater converges to a value that depends on R. The same impacts at one "
              "dx with several R say by how much.")
    page.table("Nonlocal radius check", ["run", "V_z (m/s)", "dx (µm)", "R (µm)", "R / dx"]
               + [f"{t} ({u})" for _, t, _, u in _RADIUS_KEYS] + ["wall (s)"],
               [[o.spec.name, o.spec.config.vz_m_per_s, o.spec.config.dx_m * 1e6, o.spec.config.damage_radius_m * 1e6,
                 o.spec.config.damage_radius_m / o.spec.config.dx_m]
                + [(o.metrics.get(k) if o.metrics.get(k) is not None else float("nan")) * f for k, _, f, _ in _RADIUS_KEYS]
                + [o.metrics["engine_wall_s"]] for o in runs], csv_name="damage_radius_check.csv")
    return {o.spec.name: dict(vz_m_per_s=o.spec.config.vz_m_per_s, dx_m=o.spec.config.dx_m,
                              damage_radius_m=o.spec.config.damage_radius_m,
                              **{k: o.metrics.get(k) for k, *_ in _RADIUS_KEYS}) for o in runs}


_BOUNDARY_KEYS = (("crater_depth_m", "crater depth", 1e6, "µm"), ("crater_width_m", "crater width", 1e6, "µm"),
                  ("crater_area_m2", "crater area", 1e12, "µm²"),
                  ("peak_penetration_m", "peak penetration", 1e6, "µm"),
                  ("rebound_vz_m_per_s", "rebound V_z", 1.0, "m/s"),
                  ("damaged_fraction_top", "damaged fraction of the JH-2 layer", 1.0, "-"))


def _boundary_report(cfg: ImpactStudyConfig, main, layer, page) -> dict:
    """The SPEC block (fixed bottom, free sides) against the same block with an absorbing layer below
    and beside it (a coating on a substrate thick enough that nothing returns within the window)."""
    ref = next((o for o in main if o.spec.name == f"v{cfg.boundary_check_speed_m_per_s:g}-a0"), None)
    layer = sorted(layer, key=lambda o: o.spec.config.absorbing_layer_m)
    rows, out = [], dict(reference=ref.spec.name if ref else None, layers={})
    for o in ([ref] if ref else []) + layer:
        m = o.metrics
        ke0 = m["kinetic_energy_0_J"]
        L = o.spec.config.absorbing_layer_m
        rows.append([o.spec.name, "SPEC: fixed bottom" if L == 0 else f"absorbing {L * 1e6:g} µm", m["n_particles"]]
                    + [m[k] * f for k, _, f, _ in _BOUNDARY_KEYS]
                    + [m["internal_coating_final_J"] / ke0, max(0.0, m.get("absorbed_energy_J", 0.0)) / ke0,
                       m["energy_balance_rel"], m["engine_wall_s"]])
        if L > 0:
            rec = {k: m[k] for k, *_ in _BOUNDARY_KEYS}
            rec["absorbed_over_ke0"] = m.get("absorbed_energy_J", 0.0) / ke0
            if ref:
                rec["change_vs_fixed"] = {k: (m[k] - ref.metrics[k]) / ref.metrics[k] if ref.metrics[k] else None
                                          for k, *_ in _BOUNDARY_KEYS}
            out["layers"][f"{L * 1e6:g}um"] = rec
    page.heading("Boundary check: the fixed bottom against an absorbing substrate")
    page.text("SPEC §4 fixes the bottom of the 125 µm block, so the compressive wave (c_L ≈ 11 km/s: 23 ns "
              "down and back) returns several times within the contact. A coating on a thick substrate sends "
              "it on. The check runs the same impact with an absorbing layer (sph_ext.absorbing, strength "
              f"{cfg.scene.absorbing_strength:g}) added below the block and at its sides; the block itself, "
              "the JH-2 layer and the sphere are unchanged.")
    page.table(f"Normal impact at {cfg.boundary_check_speed_m_per_s:g} m/s, dx {cfg.scene.dx_m * 1e6:g} µm",
               ["run", "boundary", "particles"] + [f"{t} ({u})" for _, t, _, u in _BOUNDARY_KEYS]
               + ["coating internal / KE0", "absorbed / KE0", "energy balance error", "wall (s)"],
               rows, csv_name="boundary_check.csv")
    return out


STUDY = Study(
    name="ch3",
    title="SPH particle impact: alumina sphere on an alumina coating (SPEC §4)",
    config_cls=ImpactStudyConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"scene": {"dim": 2, "dx_m": 5e-6, "width_m": 300e-6, "depth_m": 100e-6, "frames": 3,
                     "t_contact_window_s": 100e-9},
           "resolution_dx_m": (10e-6, 5e-6, 2.5e-6),
           "ref3d_width_m": 120e-6, "ref3d_depth_m": 45e-6, "ref3d_dx_m": 7.5e-6,
           "hertz_dx_m": 7.5e-6, "boundary_check_layers_m": (100e-6,), "av_check_alphas": ()},
    description=__doc__,
    archive=RUN_ARCHIVE,
)
