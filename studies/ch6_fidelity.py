"""Speed against accuracy of the DEM cutting model (SPEC §2), judged by packing ensembles.

One cut (25 µm deep at 2 m/s, calibrated material, over a stroke shortened to 100 µm
past first contact) at several fidelities, each a legitimate reduction of the full
8 x 6-column, 5 µm-particle model, and each on several packings (``packings``):

* ``reference``   the full model (SPEC §2 scene);
* ``slab``        one row of columns across y (ny = 1) with free side faces;
* ``slab-walls``  the same row between two frictionless walls: each wall is a mirror
  plane, so the row stands for the inside of a wide cut (``CuttingConfig.side_walls``),
  but no bond crosses a wall;
* ``slab-periodic``  the same row periodic across y (``CuttingConfig.periodic_y``): its
  +y face is bonded to its own -y face's image by interface bonds, as the rows of the
  full model are bonded to each other, and the tool is a band of strips a quarter column
  wide (YADE's periodic collider refuses a body longer than half the period);
* ``rowN-periodic``  N columns across y, periodic (``row6-periodic``: the full model less its
  two free side faces, the inside of a wide cut);
* ``slab-walls-massN``  the walled row with density scaling by N (time step x sqrt N;
  inertia of the chips x N);
* ``rowN-walls``  N columns across y between the same walls (N = 2, 3): the row has the
  bonds across its inner y faces that the one-column slab lacks, and neighbouring columns
  that break against each other, at N x the slab's cost;
* ``short``       fewer columns ahead of the tool (nx / 2), the same stroke;
* ``coarse``      particles 1.5 x larger (3.4 x fewer; solid fraction 0.48, since a
  column only 3.3 diameters wide jams earlier).

Chip formation is chaotic: one run per fidelity cannot tell a bias from scatter (single
runs moved the mean force by +27 % to +271 % with no trend).  So each fidelity is an
ensemble, reported as mean ± sample standard deviation over its packings, and a
reduction is accepted where its mean lies within the reference's scatter (one standard
deviation of the reference runs) or within ``tolerance`` of the reference mean,
whichever is larger (:func:`studies._ensembles.compare_ensembles`).  Forces, broken bonds
and removed mass are compared per unit width of the cut (the slab is a sixth as wide).
The chart of wall time against the change of the mean is what the production
fidelity of ``make ch6`` is chosen from.

Where it stands (2026-12-24, the tables below): the periodic slab (``slab-periodic``) is the
production fidelity of ``make ch6``.  Against the six rows of the full model periodic across y
(``row6-periodic``) it is inside the band on 14 of 16 quantities at 1/9 of their wall time (out:
the steady-window means of the debris, 0.1-0.3 % of the first peak).  Against the full model
(``reference``, free side faces) it is refused on its tensile breaks (-19 %, -30 % in the
columns) and cutting energy (-26 %), and so is every reduction measured (free, walled or
periodic rows of one or two columns); the full model's own periodic rows miss them by as much
(-22 %, -29 %), so what the reductions lack is the block's free sides, not its rows.

Measured (2026-12-18, Intel Xeon VM shared with other jobs, load 3-5; calibrated material,
8 x 1 columns between walls, 25 µm at 2 m/s, 50 µm past contact, dt 1.2 sqrt(m/Σk),
packings 0, 1, 3; judged against the walled slab without scaling):

=====================  ==================  ==================  ==================
per unit width         slab-walls          mass x10            mass x100
=====================  ==================  ==================  ==================
peak F_x (N/m)         5,222 ± 3,300       7,393 (+42 %)       16,350 (+213 %)
mean F_z (N/m)         158 ± 229           543 (+243 %)        531 (+236 %)
tensile breaks (1/m)   3.9e7 ± 2.4e7       7.1e7 (+82 %)       1.6e8 (+307 %)
shear breaks (1/m)     1.2e7 ± 0.6e7       2.2e7 (+83 %)       4.5e7 (+284 %)
removed mass (kg/m)    1.70e-4 ± 0.13e-4   +3 %                +5 %
mean wall of a run     1,500 s             385 s               92 s
=====================  ==================  ==================  ==================

Density scaling is refused: x10 moves four of the eight quantities out of the walled
slab's band, x100 six (the chips' inertia x N holds them to the coating, so more bonds
break and the tool pushes harder), although the removed mass barely changes.  The
walled slab at mass 1 scatters widely over one column width of travel: two packings
shed the first column's top as one chunk of about 370 particles at a first peak of
0.16 N, the third broke it up (0.45 N, 3,317 tensile breaks).

With lateral bonds (``interface="weak"``, 0.1), the production scene, over 100 µm past contact:
the reference ensemble, measured 2026-12-24 (2-core AMD EPYC, Zen 5; packings 0, 1, 3 of the
full 8 x 6 model, 18,480-18,514 particles, 77,062-78,733 steps; packings 0, 1, 3, 4, 5, 6 of the
walled slab (``make ch6-fidelity``, then ``--set 'fidelities=["reference","slab-walls"]' --set
'reduced_packings=[4,5,6]'``) and 0, 1, 3 of the walled row of two), per unit
width, mean ± sd, the change against the reference's mean:

==========================  ==================  ==================  ==================
per unit width              reference (3)       slab-walls (6)      row2-walls (3)
==========================  ==================  ==================  ==================
peak F_x (N/m)              13,330 ± 430        -9 %, ok            -0 %, ok
peak abs F_z (N/m)          2,888 ± 150         -3 %, ok            +4 %, ok
removed mass (kg/m)         1.748e-4 ± 0.06e-4  +0 %, ok            -3 %, ok
chunk mass share            0.977 ± 0.010       +1 %, ok            +1 %, ok
cutting energy (J/m)        0.069 ± 0.014       -25 %, out          -37 %, out
mean F_x (N/m)              49 ± 28             -89 %, out          -97 %, out
mean F_z (N/m)              38 ± 30             -97 %, out          -99 %, out
tensile breaks (1/m)        7.80e7 ± 1.2e7      -33 %, out          -30 %, out
shear breaks (1/m)          8.43e7 ± 0.34e7     -34 %, out          -18 %, out
 in columns, x faces: t     6.97e7 ± 1.2e7      -25 %, out          -29 % (1 run)
 in columns, x faces: s     5.59e7 ± 0.35e7     +0 %, ok            -1 % (1 run)
y-face bonds broken         0.9957 ± 0.0005     none (one row)      0.991 (1 run)
failure mode                3 brittle           6 brittle           3 brittle
engine wall of a run        6,266 s             451 s               1,139 s
==========================  ==================  ==================  ==================

The breaks are split by site (:func:`yade_scripts.cutting.broken_by_site`; the three reference
runs and row2's packing 3 from checkpoints at 29, 33, 99 and 84 µm past contact, which hold
98-100 % of the breaks and all but 20-54 of each run's y-face bonds broken; row2's packings 0
and 1 finished before the split was recorded and left no checkpoint).  That split explains
most of the deficit in the totals: the y faces between rows break entirely in the full model
(99.6 % of its 37 y-face bonds per µm of width: 2.8e7 shear and 0.8e7 tensile breaks per m, a
third of all its shear breaks) and in the walled row of two (99.1 %), and the one-row slab has
no y faces at all.  In the columns and on the x faces, the slab's shear breaks agree (+0 %) and
its tensile breaks are 25 % fewer, outside the band (17 %) and 2.1 combined standard errors
from the reference's mean (with 3 slab packings they were -21 %, 1.4 standard errors: the three
further packings made the deficit firmer, not smaller); its cutting energy is 25 % lower (-16 %
on 3 packings).  So the walled slab is refused as the production fidelity by the issue's rule,
on the tensile breaks in the columns, the cutting energy, the y faces it does not have and the
steady-window means, and accepted on the first peak (the only force peak of the stroke), peak
F_z, the removed mass (all of the layer, in every model) and the share of it in chunks, the
shear breaks in columns and x faces and the failure mode.  What the mirror planes leave out, by
this reading: neighbouring rows of the full model move apart differently as the layer breaks
up, and the bonds between them, which all break, load the columns across y; the walls give no
traction (not tested further).  The steady-window means (travel beyond a
quarter of the stroke) average the debris left in the tool's path after the layer has gone,
0.4 % of the peak in the reference, whose debris stays longer (F_x above 1 % of its peak until
51 µm, the slab's until 26-34 µm).  The row of two is no better than the slab at 1.9 x its
cost (its energy -37 %, its column tensile breaks -29 % on one run), so a wider walled row is
not the way on; the slab stays the production candidate of ``make ch6``, with the y-face
breaks of the full model quoted beside its totals.  The slab runs on packings 4-6 took 5 min
each on an idle core; the walls in the table include runs shared with other jobs.  Both models fail the same way: the first
push takes the whole layer off its base (99 % of the breaks by 25 µm of travel in the
reference, 14-33 µm in the slab).  Speed: the reference ran at 16-18 steps/s (3.0-3.3e5
particle-steps/s) on one core beside one other job, the slab at about 143 steps/s (4.4e5),
10 x less wall time a run.  The earlier 8-column runs (2026-12-18, Intel Xeon VM) gave first
peaks of 3.85 and 4.13 N on packings 0 and 1, against 3.87 and 4.13 N here: the first push
repeats across machines to 0.5 %, the debris does not.

The reference ensemble above is archived (``studies/archive/ch6-fidelity-reference.json``,
:data:`ARCHIVE`): run folders are not committed and its three runs cost 5 h of a core on that
machine, 2.5 x that on the AVX2-only EPYC, so ``make ch6-fidelity`` judges the reductions
against the archived means and standard deviations wherever its design's reference runs have
the archived run ids (the hash of configuration, seed and calibrated material), and reruns
them only with ``rerun_archived``.

Periodic across y (``slab-periodic``), measured 2026-12-24 on the 2-core AVX2-only AMD EPYC
(family 25 model 1, Zen 3; 1,033-1,126 s a run on one core, beside one other run), packings 0,
1, 3, against the archived reference, per unit width, the change of the mean:

==========================  ==================  ==================  ==================
per unit width              reference (3)       slab-walls (6)      slab-periodic (3)
==========================  ==================  ==================  ==================
peak F_x                    13,330 ± 430 N/m    -9 %, ok            -3 %, ok
peak abs F_z                2,888 ± 150 N/m     -3 %, ok            +3 %, ok
removed mass, chunk share   1.748e-4 kg/m       +0 %, +1 %, ok      +3 %, +1 %, ok
mean F_x, mean F_z          49, 38 N/m          -89 %, -97 %, out   -19 %, -17 %, ok
shear breaks                8.43e7 ± 0.34e7 /m  -34 %, out          -6 %, ok
 in columns, x faces        5.59e7 ± 0.35e7 /m  +0 %, ok            -8 %, ok
tensile breaks              7.80e7 ± 1.2e7 /m   -33 %, out          -19 %, out
 in columns, x faces        6.97e7 ± 1.2e7 /m   -25 %, out          -30 %, out (2.9 SE)
y-face bonds broken         0.9957              none, out           0.960 ± 0.039, ok
cutting energy              0.069 ± 0.014 J/m   -25 %, out          -26 %, out (1.9 SE)
==========================  ==================  ==================  ==================

The periodic row bonds its +y face to its own -y face's image (44.6 interface bonds per µm of
width, the full model's 37 with its free sides) and breaks them as the full model breaks its
y faces, so its total shear breaks, its y faces and its steady-window means now agree, and it
costs what the walled slab costs (``benchmarks/dem_throughput.py --boundaries``: 2.28e5
against 2.34e5 particle-steps/s, 0.98 x, on one idle core of the same CPU).  Its tensile breaks
in the columns stay 30 % short (the total 19 %) and its cutting energy 26 %: refused by the
rule, on three of the twelve quantities where the walled slab is refused on seven.  Where the tensile deficit comes from, measured:
the full model's rows split at 31 µm past contact (packing 0 rerun on the same machine and
stopped there; 99.5 % of the breaks it had by then had happened by 17.5 µm) give 5.97e7 /m tensile breaks in
the columns of its two edge rows and 5.33e7 /m in its four inner ones, so the free side faces
add 12 %, not 30 %; and its row 0, which holds exactly the particles of the one-row models of
seed 0 (21,459 bonds in both), breaks 3,271 bonds in tension and 2,782 in shear there, against
2,316 and 2,496 in the periodic row alone: the same row breaks 29 % fewer bonds in tension
when its neighbours are its own images.  A row of two periodic across y (``row2-periodic``,
packings 0, 1, 3; 2,331-2,460 s a run) does not close the gap: its rows are the full
model's rows 0 and 1 of the same seed (21,459 and 21,624 bonds in both), and on packing 0 they
break 2,287 and 2,113 bonds in tension against the full model's 3,271 and 2,807 (-30 %, -25 %),
2,575 and 2,514 in shear against 2,782 and 2,535 (-7 %, -1 %); over its three packings its
column tensile breaks are -25 %, its total tensile -16 %, its energy -24 % and its steady
means -72 % and -93 % (all out), its shear breaks -1 %, first peak -0 %, peak F_z +4 % and
y faces (98.5 % broken) in: refused on five quantities at 2.2 x the slab's cost.  So it is not the neighbour's difference that the
reductions lack.  Nor is it the lateral constraint of a period or a mirror plane (plane strain
across y against the block's free sides): the same row with both sides free (``slab``, packing
0, 1,005 s) breaks 2,426 bonds in tension and 2,537 in shear, 5 % and 2 % more than periodic and
still 26 % fewer in tension than as row 0 of the full model; its cutting energy, 0.050 J/m, is
as short as the bounded rows' (the reference's 0.069 ± 0.014).  Every model of one or two rows
measured so far, free, walled or periodic, breaks 20-30 % fewer bonds in tension in its columns
and takes 25-28 % less energy per width than the 8 x 6 block; what in the six rows together
loads the columns in tension is not found yet.

Where the deficit is made, and by what (``benchmarks/dem_first_push.py``, 2026-12-24, AVX2-only
AMD EPYC, ``benchmarks/results/dem_first_push-20261224T142605Z.json``): tensile breaks per
unit width (1e7 /m) at 1, 2 and 3 µm past first contact (the first peak lies at 1 µm):

===============================================  ==================  ==================
variant                                          packing 0           packing 1
===============================================  ==================  ==================
full 8 x 6 model (free side faces)               3.22, 4.73, 5.01    3.15, 5.68, 6.40
its six rows periodic across y (row6-periodic)   2.94, 4.03, 4.17    2.80, 4.67, 4.93
periodic slab, dt 1.2 sqrt(m/Σk)                 2.86, 3.74, --      2.36, 4.76, 5.27
periodic slab, dt 1.145 (the full model's step)  3.01, 3.95, --
periodic slab, dt 0.6                            2.84, 3.89, --
===============================================  ==================  ==================

(Packing 0's full model from the record of its ch6-fidelity run's checkpoint; the slab's runs
on packing 0 went 10 µm past contact and were read at 1, 2, 5 and 10 µm.)  Most of the deficit
is made in the first push: by 2 µm the full model has broken 74 % of its tensile total on
packing 0 and the periodic slab 61 % of its.  The time step is not the cause: halving it moves
the slab's count at 2 µm by +4 %, the 5 % smaller step of the full model by +6 %, the scatter of
a perturbed run (the sampled first peak, a spiky force, moves by +3 % and +5 % with them).  The
six rows are not the cause: the full model's own particles at its own step, made periodic
across y, break 17 % (packing 0) and 23 % (packing 1) fewer bonds in tension by 3 µm, and the
periodic slab breaks within -7 % to +7 % of them (+2 % on packing 1 at 2 µm).  What the
reductions lack is the full model's two free side faces: a block 300 µm wide with free sides
breaks more in its first push, in its inner rows too (a single free row does not: the free slab
breaks 5 % more than the periodic one).  So the reference is a narrow block cut across its
whole width, and a periodic row is the inside of a wide cut, where there are no side faces.
Judged over the whole stroke against the six rows periodic across y (``--set
'fidelities=["row6-periodic","slab-periodic","reference"]' --set 'judge_against="row6-periodic"'``,
measured 2026-12-24 on the 2-core AVX2-only AMD EPYC, family 25 model 1: the row6 runs 9,602-
10,492 s of engine wall each on one core beside one other run, 7-9 steps/s, 18,480-18,514
particles; the three are archived whole in ``RUN_ARCHIVE``, so a fresh checkout reports them
without rerunning), per unit width, mean ± sd, the change of the mean against row6-periodic:

==========================  ==================  ==================  ==================
per unit width              row6-periodic (3)   slab-periodic (3)   reference (3)
==========================  ==================  ==================  ==================
peak F_x                    13,460 ± 420 N/m    -4 %, ok            -1 %, ok
peak abs F_z                2,882 ± 110 N/m     +3 %, ok            +0 %, ok
cutting energy              0.049 ± 0.015 J/m   +5 %, ok            +41 %, out
tensile breaks              6.12e7 ± 0.66e7 /m  +3 %, ok            +28 %, out
 in columns, x faces        4.93e7 ± 0.67e7 /m  -1 %, ok            +41 %, out
shear breaks                8.29e7 ± 0.40e7 /m  -4 %, ok            +2 %, ok
 in columns, x faces        5.06e7 ± 0.35e7 /m  +2 %, ok            +10 %, out
y-face bonds broken         0.9955 ± 0.0009     -4 %, ok            +0 %, ok
removed mass                1.715e-4 kg/m       +5 %, ok            +2 %, ok
chunk mass share            0.995 ± 0.004       -1 %, ok            -2 %, ok
mean F_x (steady window)    12.5 ± 19 N/m       +216 %, out         +292 %, out
mean F_z (steady window)    4.8 ± 6.7 N/m       +551 %, out         +685 %, out
failure mode                3 brittle           3 brittle           3 brittle
engine wall of a run        9,961 s             1,065 s             6,266 s (Zen 5)
==========================  ==================  ==================  ==================

(Every row of the periodic models is an inner row, so the inner-row breaks equal those in the
columns and on x faces.)  The periodic slab gives the six periodic rows' answer on fourteen of
the sixteen quantities, at a ninth of their wall time (9.4 x less on the same CPU); the two it
misses are the steady-window means, the debris pushed after the layer has gone (0.1-0.3 % of
the first peak, scattering by more than their mean in every model: the slab's +27 N/m on F_x
is 0.7 combined standard errors), which the issue's rule refuses since row6's own sd (19 N/m)
is the band.  The mean force over the whole stroke, the cutting energy / 100 µm, agrees (+5 %).  The chip
size distributions (per mm of the cut's width, the page's figure): chunks of 100 particles or
more, which carry the layer, 193 ± 31 a run in the slab against 184 ± 19 in row6 (+5 %); single
particles 667 ± 983 against 164 ± 131 (one slab packing sheds most of them; 0.9 combined
standard errors apart).
The full model differs from the periodic rows by its free side faces: 28 % more tensile breaks
(41 % in the columns and on x faces), 10 % more shear breaks there and 41 % more energy, with the
same first peak, peak F_z, y faces, removed mass and chunk share.  So, by this measurement: the
periodic slab is the inside of a wide cut at the slab's cost; the SPEC scene, a block 300 µm
wide cut across its whole width with free sides, breaks 28 % more bonds in tension and takes 41 %
more energy per width than that inside, and no reduction measured here (free, walled or
periodic rows of one or two columns) reproduces those sides.  ``make ch6`` cuts the periodic
row, and its page gives these figures beside its totals as what the row leaves out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tbcrun import Config, ConfigError, RunSpec, Study, param
from tbcrun.config import replace
from yade_scripts.cutting import CuttingConfig

FIDELITIES = ("reference", "slab", "slab-walls", "slab-walls-mass10", "slab-walls-mass100",
              "row2-walls", "row3-walls", "slab-periodic", "row2-periodic", "row6-periodic", "short",
              "coarse")


@dataclass(frozen=True)
class FidelityConfig(Config):
    # lateral bonds at a tenth of the column strength: with none the row falls like dominoes
    # (see studies/ch6_cutting.py)
    reference: CuttingConfig = param(CuttingConfig(nx=8, ny=6, travel_m=100e-6, vtk_every_m=0.0,
                                                   interface="weak", interface_factor=0.1))
    # every default fidelity is archived (ARCHIVE, RUN_ARCHIVE): on a fresh checkout the set
    # reports without a run; the walled models of the tables are a --set away
    fidelities: tuple[str, ...] = param(("reference", "slab-periodic", "row2-periodic",
                                         "row6-periodic"),
                                        doc="fidelities to run; judge_against must be one")
    # seed 2 is left out: its column (7, 0) does not pack at the solid fraction 0.55 (largest
    # overlap 0.0052 of R against the packer's 0.005, in the 8 x 1 and the 8 x 6 layout alike)
    packings: tuple[int, ...] = param((0, 1, 3), doc="packing seeds of every fidelity (>= 3 "
                                      "for a standard deviation worth the name)")
    reduced_packings: tuple[int, ...] = param((), doc="further packing seeds run for the "
                                              "reductions only, not the reference (a reference "
                                              "run costs ~10 slab runs): a tighter mean of the "
                                              "reductions against the same reference")
    tolerance: float = param(0.10, doc="accepted change of a mean against the reference's, "
                             "where the reference's scatter is smaller", ge=0.0, lt=1.0)
    rerun_archived: bool = param(False, doc="run the fidelities whose ensembles are archived "
                                 "(ARCHIVE: the same run ids) all the same; their runs then show "
                                 "as '<name>-rerun' beside the archived ensembles")
    judge_against: str = param("reference", doc="the fidelity the others are judged against "
                               "('reference', the full model, for the production decision; "
                               "another to compare reductions among themselves)")

    def validate(self) -> None:
        bad = [f for f in self.fidelities if f not in FIDELITIES]
        if bad:
            raise ConfigError(f"FidelityConfig.fidelities: unknown {bad}; allowed {FIDELITIES}")
        if self.judge_against not in self.fidelities:
            raise ConfigError(f"FidelityConfig.fidelities: must include judge_against = "
                              f"{self.judge_against!r} (every fidelity is judged against it)")
        if len(set(self.packings)) != len(self.packings) or not self.packings:
            raise ConfigError(f"FidelityConfig.packings = {self.packings}: distinct seeds, at "
                              "least one")
        both = set(self.packings) & set(self.reduced_packings)
        if both or len(set(self.reduced_packings)) != len(self.reduced_packings):
            raise ConfigError(f"FidelityConfig.reduced_packings = {self.reduced_packings}: "
                              f"distinct seeds not in packings (repeated: {sorted(both)})")


def variant(ref: CuttingConfig, name: str) -> CuttingConfig:
    if name == "reference":
        return ref
    if name == "slab":
        return replace(ref, ny=1)
    if name.startswith("slab-walls"):
        slab = replace(ref, ny=1, side_walls=True)
        rest = name[len("slab-walls"):]
        return replace(slab, mass_scale=ref.mass_scale * float(rest[len("-mass"):])) if rest \
            else slab
    if name.startswith("row") and name.endswith("-walls"):
        return replace(ref, ny=int(name[3:-len("-walls")]), side_walls=True)
    if name == "slab-periodic":
        return replace(ref, ny=1, periodic_y=True)
    if name.startswith("row") and name.endswith("-periodic"):
        return replace(ref, ny=int(name[3:-len("-periodic")]), periodic_y=True)
    if name == "short":
        return replace(ref, nx=max(1, ref.nx // 2))
    if name == "coarse":
        return replace(ref, radius_m=1.5 * ref.radius_m, fixed_layer_m=1.5 * ref.fixed_layer_m,
                       solid_fraction=min(ref.solid_fraction, 0.48))
    raise ValueError(name)


def run_cost(cfg: CuttingConfig, ref: CuttingConfig) -> float:
    """Particle-steps against the reference's: particles ∝ nx ny / r³, steps ∝ 1 / (r sqrt(mass))."""
    size = (ref.radius_m / cfg.radius_m) ** 4
    return cfg.nx * cfg.ny / (ref.nx * ref.ny) * size * math.sqrt(ref.mass_scale / cfg.mass_scale)


# Ensembles measured once and kept, since run folders are not (a reference run costs 1.5-2 h
# on one core): studies._ensembles.archived_ensemble reads them by their run ids.
ARCHIVE = Path(__file__).with_name("archive") / "ch6-fidelity-reference.json"
# Finished runs kept whole (their config, meta and metrics: tbcrun.runs.RunArchive), restored
# into a results root that lacks them: `python -m tbcrun archive ch6-fidelity RUN_ID ...`
RUN_ARCHIVE = Path(__file__).with_name("archive") / "ch6-fidelity-runs.json"


def _specs(cfg: FidelityConfig, name: str) -> list[RunSpec]:
    v = variant(cfg.reference, name)
    seeds = cfg.packings + (cfg.reduced_packings if name != cfg.judge_against else ())
    return [RunSpec(f"{name}-p{seed}", replace(v, packing_seed=seed), seed=seed,
                    cost=run_cost(v, cfg.reference)) for seed in seeds]


def archived_fidelities(cfg: FidelityConfig) -> dict[str, dict]:
    """The archived ensembles (ARCHIVE) of this design's fidelities whose runs are exactly the
    design's runs of that fidelity (the same run ids): they stand for those runs."""
    from studies._ensembles import archived_ensemble

    out = {}
    for name in cfg.fidelities:
        arch = archived_ensemble(ARCHIVE, name, [s.run_id for s in _specs(cfg, name)])
        if arch is not None:
            out[name] = arch
    return out


def design(cfg: FidelityConfig) -> list[RunSpec]:
    skip = set() if cfg.rerun_archived else set(archived_fidelities(cfg))
    return [s for name in cfg.fidelities if name not in skip for s in _specs(cfg, name)]


def execute(run_cfg: CuttingConfig, ctx) -> dict:
    from studies.ch6_cutting import execute as cut

    return _per_width(cut(run_cfg, ctx), run_cfg)


def _per_width(metrics: dict, cfg: CuttingConfig) -> dict:
    """Forces, broken bonds and removed mass per unit width, so that runs of different widths
    compare."""
    w = cfg.ny * cfg.column_width_m
    out = dict(metrics, width_m=w)
    for k in ("mean_force_x", "peak_force_x", "mean_force_z", "peak_force_z"):
        if f"{k}_N" in metrics:
            out[f"{k}_N_per_m"] = metrics[f"{k}_N"] / w
    for k in ("broken_tensile", "broken_shear"):
        if k in metrics:
            out[f"{k}_per_m"] = metrics[k] / w
    site = metrics.get("broken_by_site")
    if site is None and cfg.ny == 1 and "broken_tensile" in metrics:
        site = {"y_face": {"bonds": 0, "tensile": 0, "shear": 0}}   # one row has no y faces
    if site is not None:
        y = site["y_face"]
        for k in ("tensile", "shear"):
            out[f"broken_{k}_columns_x_faces_per_m"] = (metrics[f"broken_{k}"] - y[k]) / w
        out["y_face_broken_fraction"] = ((y["tensile"] + y["shear"]) / y["bonds"] if y["bonds"]
                                         else float("nan"))
    rows = rows_of(metrics, cfg)
    bounded = cfg.periodic_y or cfg.side_walls
    if rows is not None:
        # the rows away from a free side face: all of a periodic or walled row, the inner
        # rows (not iy = 0, ny - 1) of a model with free sides (the full model)
        split = row_split_per_m(rows, cfg.column_width_m, bounded)
        for k in ("tensile", "shear"):
            if math.isfinite(split[f"inner_{k}"]):
                out[f"broken_{k}_inner_rows_per_m"] = split[f"inner_{k}"]
    if "cutting_energy_J" in metrics:
        out["cutting_energy_J_per_m"] = metrics["cutting_energy_J"] / w
    if "chips" in metrics:
        out["removed_mass_kg_per_m"] = metrics["chips"]["removed_mass_kg"] / w
    return out


def _with_site_split(outcome) -> dict:
    """A run's metrics with ``broken_by_site``: its own, or that of ``broken_by_site.json`` in its
    folder (:func:`site_split_from_checkpoint`, for runs that finished before the split was
    recorded)."""
    import json

    m = outcome.metrics
    f = outcome.folder.path / "broken_by_site.json"
    if "broken_by_site" not in m and f.exists():
        rec = json.loads(f.read_text())
        m = dict(m, **{k: rec[k] for k in ("broken_by_site", "broken_by_row") if k in rec})
    return m


def site_split_from_checkpoint(run_dir, checkpoint_dir) -> dict:
    """``broken_by_site`` and ``broken_by_row`` of a finished run, from a checkpoint that one of its attempts left
    (``<run>/attempts/*/checkpoint``) or a copy of one, written to ``<run>/broken_by_site.json``
    with its source and step.  The split is that of the checkpoint's step: bonds broken after
    it are missing (the report takes the y-face breaks from it and the rest from the run's
    final totals, so only y-face bonds that broke later are lost; the file records how many
    y-face bonds were still intact)."""
    import json
    import pickle
    from pathlib import Path

    from tbcrun.config import from_mapping
    from yade_scripts.cutting import broken_by_row, broken_by_site

    run_dir, checkpoint_dir = Path(run_dir), Path(checkpoint_dir)
    cfg = from_mapping(CuttingConfig, json.loads((run_dir / "config.json").read_text())["config"])
    if cfg.periodic_y:
        raise ConfigError(f"{run_dir}: a periodic row records its split itself (its bonds to "
                          "images are not in the checkpoint's pairs)")
    st = pickle.loads((checkpoint_dir / "state.pkl").read_bytes())
    tracker = st["tracker"]
    # the layer's particles are the first bodies, in the layer's order (cutting.build)
    column_of = {k: int(c) for k, c in enumerate(cfg.layer().column_id)}
    split = broken_by_site(tracker.initial, tracker.broken, column_of, cfg.nx)
    y = split["y_face"]
    rec = {"broken_by_site": split, "source": str(checkpoint_dir), "step": st["step"],
           "broken_by_row": broken_by_row(tracker.initial, tracker.broken, column_of, cfg.nx,
                                          cfg.ny),
           "n_steps": st["n_steps"], "y_face_bonds_intact_at_step": y["bonds"] - y["tensile"]
           - y["shear"]}
    (run_dir / "broken_by_site.json").write_text(json.dumps(rec, indent=1))
    return rec


def rows_of(metrics: dict, cfg: CuttingConfig) -> list[dict] | None:
    """A run's ``broken_by_row``; for one row between walls or periodic, from ``broken_by_site``
    where the run was stored before the split by row was recorded (its bonds are those of its
    columns and x faces)."""
    rows = metrics.get("broken_by_row")
    site = metrics.get("broken_by_site")
    if rows is None and site and "column" in site and cfg.ny == 1 and (cfg.periodic_y
                                                                       or cfg.side_walls):
        rows = [{k: site["column"][k] + site["x_face"][k] for k in ("bonds", "tensile", "shear")}]
    return rows


def row_split_per_m(rows: list[dict], column_width_m: float, bounded: bool) -> dict:
    """Tensile and shear breaks per unit width in the rows along a free side face ("edge":
    iy = 0 and ny - 1 of a model with free sides) and in the others ("inner"; every row of a
    periodic or walled model), from a ``broken_by_row`` list."""
    edge = [] if bounded else [rows[0], rows[-1]] if len(rows) > 1 else rows
    inner = rows if bounded else rows[1:-1]
    out = {}
    for name, group in (("edge", edge), ("inner", inner), ("row_0", rows[:1])):
        for k in ("tensile", "shear"):
            out[f"{name}_{k}"] = (sum(r[k] for r in group) / (len(group) * column_width_m)
                                  if group else float("nan"))
    return out


def _rows_table(page, groups, archs) -> None:
    """Breaks per unit width in edge and inner rows, for every run that has the split by row,
    and the archived splits of the archived fidelities (checkpoints of their runs)."""
    table = []
    for name, runs in groups.items():
        for o in runs:
            c = o.spec.config
            rows = rows_of(_with_site_split(o), c)
            if rows is None:
                continue
            r = row_split_per_m(rows, c.column_width_m, c.periodic_y or c.side_walls)
            table.append([o.spec.name, "end of the stroke"] + [r[k] for k in ROW_KEYS])
    for e in (e for a in archs.values() for e in a.get("row_splits", [])):
        r = row_split_per_m(e["broken_by_row"], e["column_width_m"], False)
        table.append([e["run_id"], f"checkpoint at {e['travel_past_contact_m'] * 1e6:.0f} µm "
                      "past contact"] + [r[k] for k in ROW_KEYS])
    if table:
        page.table("Breaks in the rows along a free side face ('edge': the first and last row of "
                   "a model with free sides) and in the others ('inner'; every row of a periodic "
                   "or walled model), in columns and on x faces, per metre of width.  'row 0' is "
                   "the row at y = 0, which in the full model holds the same particles as the "
                   "one-row models of the same packing seed (paired comparison)",
                   ["run", "when"] + [k.replace("_", " ") + " (1/m)" for k in ROW_KEYS], table,
                   csv_name="breaks_by_row.csv")


ROW_KEYS = ("edge_tensile", "edge_shear", "inner_tensile", "inner_shear", "row_0_tensile",
            "row_0_shear")


def mode_counts(outcomes) -> dict[str, int]:
    """Failure mode -> number of runs, in the order of the modes' names (as archived)."""
    modes = [o.metrics["failure_mode"] for o in outcomes]
    return {m: modes.count(m) for m in sorted(set(modes))}


def _utc_date() -> str:
    import datetime

    return datetime.datetime.now(datetime.timezone.utc).date().isoformat()


QUANTITIES = {
    "mean F_x (N/m)": lambda m: m["mean_force_x_N_per_m"],
    "peak F_x (N/m)": lambda m: m["peak_force_x_N_per_m"],
    "mean F_z (N/m)": lambda m: m["mean_force_z_N_per_m"],
    "peak |F_z| (N/m)": lambda m: m["peak_force_z_N_per_m"],
    "tensile breaks (1/m)": lambda m: m["broken_tensile_per_m"],
    "shear breaks (1/m)": lambda m: m["broken_shear_per_m"],
    "cutting energy (J/m)": lambda m: m["cutting_energy_J_per_m"],
    "tensile breaks in columns, x faces (1/m)":
        lambda m: m["broken_tensile_columns_x_faces_per_m"],
    "shear breaks in columns, x faces (1/m)": lambda m: m["broken_shear_columns_x_faces_per_m"],
    "tensile breaks in inner rows (1/m)": lambda m: m["broken_tensile_inner_rows_per_m"],
    "shear breaks in inner rows (1/m)": lambda m: m["broken_shear_inner_rows_per_m"],
    "y-face bonds broken (fraction)": lambda m: m["y_face_broken_fraction"],
    "removed mass (kg/m)": lambda m: m["removed_mass_kg_per_m"],
    "chunk mass share": lambda m: m["chips"]["chunk_mass_share"],
}


def report(cfg: FidelityConfig, outcomes, page) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from studies._ensembles import chip_histogram, compare_ensembles, ensemble_chart

    groups: dict[str, list] = {}
    for o in outcomes:
        groups.setdefault(o.spec.name.rsplit("-p", 1)[0], []).append(o)
    ref_name = cfg.judge_against
    archs = archived_fidelities(cfg)
    for name, a in archs.items():
        # an archived ensemble stands for its fidelity's runs; runs of it made here are a check
        # that it repeats
        rerun = groups.pop(name, [])
        groups[name] = []   # placed first below if it is the reference
        if rerun:
            groups[f"{name}-rerun"] = rerun
        page.note(f"'{name}' is the ensemble archived in {ARCHIVE.name} (runs "
                  f"{', '.join(a['run_ids'])}; measured {a['measured']} on {a['cpu']}; "
                  f"{a['source']}), since its runs cost {a['engine_wall_s']:.0f} s each."
                  + (f" '{name}-rerun' are its runs made here, judged against "
                     f"'{ref_name}' like the others." if rerun else ""))
    if ref_name not in groups:
        page.fail(f"no finished '{ref_name}' run: nothing to judge the reductions against")
        return
    groups = {ref_name: groups[ref_name], **{k: v for k, v in groups.items() if k != ref_name}}
    if ref_name != "reference":
        page.note(f"Judged against '{ref_name}', not the full model ('reference'); where "
                  f"'reference' is shown too, its change against '{ref_name}' is what the full "
                  "model has that this one lacks (for 'row6-periodic': the two free side faces "
                  "of a 300 µm block).")
    names = [ref_name] + [f for f in groups if f != ref_name
                          and (f in cfg.fidelities or f.removesuffix("-rerun") in archs)]
    # per width from the raw metrics and each run's configuration, so that runs stored before a
    # quantity was added still give it
    per_width = {n: [_per_width(_with_site_split(o), o.spec.config) for o in groups[n]]
                 for n in names}
    rows = compare_ensembles(per_width, QUANTITIES, ref_name, cfg.tolerance,
                             archived={n: a["quantities"] for n, a in archs.items()})
    walls = {n: (archs[n]["engine_wall_s"] if n in archs else
                 float(np.mean([o.metrics["engine_wall_s"] for o in groups[n]]))) for n in names}
    if len(cfg.packings) < 3:
        page.note(f"{len(cfg.packings)} packing(s) per fidelity: the standard deviations are "
                  "not yet worth the name (the issue asks for at least 3).")
    table = []
    for r in rows:
        n = r["variant"]
        modes = archs[n]["failure_modes"] if n in archs else mode_counts(groups[n])
        cells = [n, r["runs"], walls[n]]
        for q in QUANTITIES:
            v = r["quantities"][q]
            cells.append(f"{v['mean']:.4g} ± {v['sd']:.2g}" if v["n"] else "—")
            cells.append("" if n == ref_name else "not judged (no reference value)"
                         if v["accepted"] is None else
                         f"{100 * v['change']:+.0f} % {'ok' if v['accepted'] else 'out'}")
        cells += [", ".join(f"{c} {m}" for m, c in sorted(modes.items())),
                  "reference" if n == ref_name else ("accepted" if r["accepted"] else "refused")]
        table.append(cells)
    header = ["fidelity", "runs", "mean wall (s)"]
    for q in QUANTITIES:
        header += [f"{q}, mean ± sd", "change"]
    header += ["failure modes", "verdict"]
    extra = (f" (the reductions also on {list(cfg.reduced_packings)})"
             if cfg.reduced_packings else "")
    page.table(f"Each fidelity over packings {list(cfg.packings)}{extra} against '{ref_name}' "
               f"(accepted: |Δmean| within max(sd of the reference, {100 * cfg.tolerance:g} % of "
               "its mean) for every quantity)", header, table, csv_name="fidelity.csv")
    ensemble_chart(page, rows, walls, "speed_accuracy",
                   "Speed against accuracy of the cutting model's reductions: mean wall time "
                   "of a run against the change of the ensemble mean, error bars one standard "
                   "deviation over packings."
                   + "".join(f"  The archived '{n}' ran on {a['cpu']}: its wall time compares "
                             "with the others' only where they ran on the same CPU."
                             for n, a in archs.items()),
                   ref_name)
    _rows_table(page, groups, archs)
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    chip_histogram(ax, per_width)
    page.figure(fig, "chip_sizes", "Chip size distributions, pooled over each fidelity's "
                "packings (per run and mm of the cut's width: the fidelities differ in width).")
    plt.close(fig)
    if ref_name not in archs and groups[ref_name]:
        # the judged-against ensemble as ARCHIVE keeps it: copy it there to judge later runs by it
        from studies._ensembles import ensemble_record
        from tbcrun.provenance import cpu_model

        page.metrics["reference_ensemble"] = ensemble_record(
            ref_name, [o.spec.run_id for o in groups[ref_name]], per_width[ref_name], QUANTITIES,
            engine_wall_s=walls[ref_name], measured=_utc_date(), cpu=cpu_model(),
            failure_modes=mode_counts(groups[ref_name]),
            source="the report of ch6-fidelity (full precision)")
    page.metrics["fidelity"] = {r["variant"]: dict(r, wall_s=walls[r["variant"]]) for r in rows}
    page.metrics["judged_against"] = ref_name
    page.metrics["accepted"] = [r["variant"] for r in rows
                                if r["accepted"] and r["variant"] != ref_name]


STUDY = Study(
    name="ch6-fidelity",
    title="DEM cutting: speed against accuracy of the model reductions, over packings",
    config_cls=FidelityConfig,
    design=design,
    execute=execute,
    report=report,
    quick={"reference": {"nx": 3, "ny": 2, "height_m": 60e-6, "depth_m": 15e-6, "solid_fraction": 0.52,
                         "travel_m": 20e-6, "mass_scale": 100.0},
           "fidelities": ("reference", "slab-walls"), "packings": (0, 1)},
    description=__doc__,
    archive=RUN_ARCHIVE,
)


if __name__ == "__main__":   # python -m studies.ch6_fidelity RUN_DIR CHECKPOINT_DIR
    import sys

    r = site_split_from_checkpoint(sys.argv[1], sys.argv[2])
    print({k: v for k, v in r.items() if k != "source"})
