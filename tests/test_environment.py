"""One interpreter for everything: YADE, the pinned PyPI stack and our extension; LAMMPS
(MPICH) as its own process in .venv-lammps, and OpenMPI's mpirun on the project's PATH."""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _pins(name: str = "pins.txt") -> dict[str, str]:
    pins = {}
    for line in (ROOT / "requirements" / name).read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9_.\-]+)==(\S+)", line.strip())
        if m:
            pins[m.group(1).lower()] = m.group(2)
    return pins


def test_interpreter_is_debian_python_in_venv():
    assert Path(sys.base_prefix) == Path("/usr"), "the venv must sit on Debian's /usr/bin/python3"
    assert sys.prefix != sys.base_prefix


def test_installed_versions_match_pins():
    wrong = {name: (want, metadata.version(name)) for name, want in _pins().items()
             if metadata.version(name) != want}
    assert not wrong, f"installed versions differ from requirements/pins.txt: {wrong}"


def test_everything_imports_in_one_process_and_yade_runs_a_scene():
    import cv2
    import matplotlib
    import meshio
    import numpy as np
    import scipy
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (see Makefile: mpl_toolkits)

    import sph_ext._core  # noqa: F401
    import yade
    from yade import O, utils
    from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, ForceResetter, FrictMat,
                              Ig2_Sphere_Sphere_ScGeom, Ig2_Wall_Sphere_ScGeom,
                              InsertionSortCollider, InteractionLoop,
                              Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                              NewtonIntegrator)

    assert np.__version__ == _pins()["numpy"] and yade.config.version == "2023.02a"
    assert matplotlib.__version__ and scipy.__version__ and meshio.__version__ and cv2.__version__
    # A sphere falling freely under gravity for a few steps: z(t) = z0 - g t^2 / 2 with the
    # leapfrog integrator (exact for constant acceleration up to one half step).
    O.reset()
    O.materials.append(FrictMat(young=1e8, poisson=0.3, density=2000, frictionAngle=0.3))
    O.bodies.append(utils.wall(0, axis=2))
    sid = O.bodies.append(utils.sphere((0, 0, 1.0), 0.01))
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                                 [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.0)]
    O.dt = 1e-4
    O.run(100, True)
    t = O.time
    z = O.bodies[sid].state.pos[2]
    assert O.iter == 100
    # leapfrog: v_{n+1/2} = v_{n-1/2} - g dt, so z_n = z0 - g dt^2 n(n+1)/2
    assert z == pytest.approx(1.0 - 9.81 * 1e-4**2 * 100 * 101 / 2, rel=1e-12)
    assert t == pytest.approx(100 * 1e-4)
    # numpy arrays cross into YADE's compiled code (minieigen/boost.python converters)
    pos = np.array([list(b.state.pos) for b in O.bodies if isinstance(b.shape, yade.wrapper.Sphere)])
    assert pos.shape == (1, 3) and np.isfinite(pos).all()


def test_engines_on_path():
    assert shutil.which("liggghts"), "Debian package liggghts missing: run make setup"
    assert Path("/usr/bin/yade").exists(), "Debian package yade missing: run make setup"


# --- LAMMPS: its own environment and process (issue #26, item 1; bad input, item 7) ---------

from lammps_inputs.runner import LAMMPS_VENV, LammpsError, find_install, run_deck  # noqa: E402

# Two Lennard-Jones atoms at r = 1.2 sigma in a box far larger than the cut-off, so there are
# no images: E = 4 eps ((s/r)^12 - (s/r)^6), force on atom 1 along x (atom 2 at larger x)
# F1x = -24 eps / r (2 (s/r)^12 - (s/r)^6).
LJ_PAIR_R = 1.2
LJ_PAIR_DECK = f"""units lj
atom_style atomic
atom_modify map array
boundary f f f
region box block 0 10 0 10 0 10
create_box 1 box
create_atoms 1 single 4.0 5 5
create_atoms 1 single {4.0 + LJ_PAIR_R} 5 5
mass 1 1.0
pair_style lj/cut 3.0
pair_coeff 1 1 1.0 1.0
pair_modify shift no
variable f1x equal fx[1]
thermo_style custom step pe v_f1x
thermo_modify norm no format float %.15g
run 0
"""


def _write(tmp_path: Path, name: str, text: str) -> Path:
    deck = tmp_path / name
    deck.write_text(text)
    return deck


def _lj_pair_values(run) -> tuple[float, float]:
    (table,) = run.thermo()
    return table["PotEng"][0], table["v_f1x"][0]


def test_lammps_environment_is_its_own_and_matches_pins():
    install = find_install()
    assert install.venv == ROOT / ".venv-lammps"
    want = _pins("lammps-pins.txt")
    assert set(want) == {"lammps", "mpich"}
    got = {}
    for dist in install.venv.glob("lib/python3*/site-packages/*.dist-info"):
        m = re.match(r"^(.+)-([^-]+)\.dist-info$", dist.name)
        if m and m.group(1).lower() in want:
            got[m.group(1).lower()] = m.group(2)
    assert got == want, f".venv-lammps differs from requirements/lammps-pins.txt: {got} vs {want}"
    # its own interpreter, not .venv's: no system site packages (no YADE, no OpenMPI stack)
    cfg = (install.venv / "pyvenv.cfg").read_text()
    assert re.search(r"^include-system-site-packages\s*=\s*false", cfg, re.M)
    # the wheel's binary needs MPICH's library, which the runner finds in .venv-lammps/lib
    assert (install.mpi_lib_dir / "libmpi.so.12").exists()


def test_lammps_runs_an_lj_pair_in_its_own_process(tmp_path):
    run = run_deck(_write(tmp_path, "lj_pair.in", LJ_PAIR_DECK))
    log = run.log_text()
    assert log.startswith("LAMMPS (22 Jul 2025 - Update 4)")
    assert "1 by 1 by 1 MPI processor grid" in log
    pe, f1x = _lj_pair_values(run)
    sr6 = (1.0 / LJ_PAIR_R) ** 6
    assert pe == pytest.approx(4.0 * (sr6 * sr6 - sr6), rel=1e-12)   # -0.890965...
    assert f1x == pytest.approx(-24.0 / LJ_PAIR_R * (2.0 * sr6 * sr6 - sr6), rel=1e-12)
    assert run.log == tmp_path / "lj_pair.log"
    assert run.warnings == ["WARNING: No fixes with time integration, atoms won't move"]


def test_lammps_runs_on_two_ranks_with_mpichs_mpiexec(tmp_path):
    two = run_deck(_write(tmp_path, "lj_pair.in", LJ_PAIR_DECK), ranks=2)
    assert "1 by 1 by 2 MPI processor grid" in two.log_text()
    one = run_deck(_write(tmp_path, "lj_pair_1.in", LJ_PAIR_DECK), ranks=1)
    assert _lj_pair_values(two) == pytest.approx(_lj_pair_values(one), rel=1e-12)


def test_lammps_has_bpm_rotational_bond_with_its_normal_stiffness(tmp_path):
    # Two bpm/sphere particles 1 apart, bonded; the first run stores the bond's reference
    # length, then atom 2 moves +0.01 along x: the normal bond force is Kr * dr (no damping
    # at rest, no smoothing, far from breaking), pulling atom 1 toward +x.
    kr, dr = 100.0, 0.01
    deck = f"""units lj
newton on off
atom_style bpm/sphere
comm_modify vel yes
atom_modify map array
boundary f f f
region box block 0 10 0 10 0 10
create_box 1 box bond/types 1 extra/bond/per/atom 1 extra/special/per/atom 1
create_atoms 1 single 4.0 5 5
create_atoms 1 single 5.0 5 5
set type 1 diameter 1.0
set type 1 density 1.0
pair_style zero 1.5
pair_coeff * *
special_bonds lj 0 1 1 coul 0 1 1
create_bonds single/bond 1 1 2
special_bonds lj 0 1 1 coul 1 1 1
bond_style bpm/rotational smooth no
bond_coeff 1 {kr} 50.0 20.0 20.0 1e6 1e6 1e6 1e6 0.0 0.0 0.0 0.0
fix 1 all nve/bpm/sphere
variable f1x equal fx[1]
variable f2x equal fx[2]
thermo_style custom step v_f1x v_f2x
thermo_modify norm no format float %.15g
run 0
group right id 2
displace_atoms right move {dr} 0 0 units box
run 0
"""
    rest, stretched = run_deck(_write(tmp_path, "bpm_pair.in", deck)).thermo()
    assert rest["v_f1x"] == [0.0] and rest["v_f2x"] == [0.0]
    assert stretched["v_f1x"][0] == pytest.approx(kr * dr, rel=1e-9)
    assert stretched["v_f2x"][0] == pytest.approx(-kr * dr, rel=1e-9)


def test_interpreter_that_imports_yade_never_loads_lammps_or_mpich(tmp_path):
    # A fresh .venv interpreter imports YADE (OpenMPI), runs a deck through the runner and
    # reports what it holds: no lammps module (none is importable in .venv) and no MPICH
    # library mapped, while OpenMPI's is.
    deck = _write(tmp_path, "lj_pair.in", LJ_PAIR_DECK)
    probe = (
        "import importlib.util, json, sys\n"
        "import yade\n"
        "from lammps_inputs.runner import run_deck\n"
        f"run = run_deck({str(deck)!r})\n"
        "maps = open('/proc/self/maps').read()\n"
        "print(json.dumps({'lammps_imported': 'lammps' in sys.modules,\n"
        "                  'lammps_importable': importlib.util.find_spec('lammps') is not None,\n"
        "                  'mpich': 'libmpi.so.12' in maps, 'openmpi': 'libmpi.so.40' in maps,\n"
        "                  'log': str(run.log)}))\n")
    proc = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-c", probe], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    seen = json.loads(proc.stdout.strip().splitlines()[-1])
    assert seen == {"lammps_imported": False, "lammps_importable": False, "mpich": False,
                    "openmpi": True, "log": str(tmp_path / "lj_pair.log")}
    assert "lammps" not in sys.modules   # nor in this test process


def _mpirun_on(path: str) -> tuple[str, str]:
    exe = shutil.which("mpirun", path=path)
    assert exe, f"no mpirun on PATH={path}"
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    return exe, out.stdout + out.stderr


def test_mpirun_on_the_project_path_is_openmpi():
    # LIGGGHTS runs under Debian's OpenMPI mpirun; MPICH's launchers from the lammps/mpich
    # wheels live only in .venv-lammps/bin, which neither PATH nor .venv/bin holds.
    venv_bin = ROOT / ".venv" / "bin"
    for name in ("mpirun", "mpiexec", "mpichversion", "lmp"):
        assert not (venv_bin / name).exists(), f"{venv_bin / name} would shadow Debian's launcher"
    path = os.environ.get("PATH", "")
    assert str(LAMMPS_VENV / "bin") not in path.split(":")
    for search in (path, f"{venv_bin}:{path}"):      # as run, and with .venv activated
        exe, version = _mpirun_on(search)
        assert "Open MPI" in version, f"{exe} is not OpenMPI's mpirun: {version[:300]}"
    # and MPICH's launcher is there, kept apart, for the LAMMPS runner
    assert "HYDRA" in _mpirun_on(str(LAMMPS_VENV / "bin"))[1]


@pytest.mark.parametrize("ranks", [1, 2])
def test_lammps_rejected_deck_raises_with_its_error_line(tmp_path, ranks):
    deck = _write(tmp_path, "bad.in", "units lj\natom_style atomic\npair_style nosuch/style 2.5\n")
    with pytest.raises(LammpsError) as err:
        run_deck(deck, ranks=ranks)
    msg = str(err.value)
    assert "ERROR: Unrecognized pair style 'nosuch/style'" in msg
    assert "Last input line: pair_style nosuch/style 2.5" in msg
    assert "MPI_Abort" not in msg and err.value.returncode != 0
    assert err.value.error_line.startswith("ERROR: Unrecognized pair style")


@pytest.mark.parametrize("ranks", [1, 2])
def test_lammps_lost_atom_and_lost_bond_partner_raise_with_its_error_line(tmp_path, ranks):
    # atom 2 starts 0.5 from the fixed wall at x = 10 with v = 10 and leaves the box
    box = """units lj
atom_style {style}
boundary f f f
region box block 0 10 0 10 0 10
create_box 1 box{extra}
create_atoms 1 single 8.5 5 5
create_atoms 1 single 9.5 5 5
mass 1 1.0
"""
    lost = box.format(style="atomic", extra="") + """pair_style zero 2.5
pair_coeff * *
group right id 2
velocity right set 10.0 0 0
fix 1 all nve
run 100
"""
    with pytest.raises(LammpsError, match=r"ERROR: Lost atoms: original 2 current 1"):
        run_deck(_write(tmp_path, "lost_atom.in", lost), ranks=ranks)
    # lost atoms ignored, but the bond to the atom that left cannot be built
    bond = box.format(style="bond", extra=" bond/types 1 extra/bond/per/atom 1") + """pair_style zero 2.5
pair_coeff * *
bond_style zero
bond_coeff 1 1.0
create_bonds single/bond 1 1 2
group right id 2
velocity right set 10.0 0 0
fix 1 right nve
thermo_modify lost ignore
run 100
"""
    with pytest.raises(LammpsError, match=r"ERROR on proc \d: Bond atoms 1 2 missing") as err:
        run_deck(_write(tmp_path, "lost_bond.in", bond), ranks=ranks)
    assert "MPI_Abort" not in str(err.value)


def test_lammps_crash_without_error_line_raises_with_its_last_logged_command(tmp_path):
    # the deck makes its own process segfault: LAMMPS prints no ERROR line, the runner says
    # so, names the signal and gives the end of the log as far as LAMMPS flushed it
    deck = _write(tmp_path, "crash.in", 'units lj\natom_style atomic\nshell "kill -SEGV $PPID"\n'
                                         'print "not reached"\n')
    with pytest.raises(LammpsError) as err:
        run_deck(deck)
    msg = str(err.value)
    assert "no ERROR line from LAMMPS, killed by SIGSEGV" in msg
    assert "last lines of its log: LAMMPS (22 Jul 2025 - Update 4)" in msg
    assert err.value.returncode == -signal.SIGSEGV and err.value.error_line is None


def test_lammps_run_past_its_timeout_is_stopped(tmp_path):
    deck = _write(tmp_path, "long.in", LJ_PAIR_DECK.replace("run 0", "fix 1 all nve\nrun 100000000"))
    with pytest.raises(LammpsError, match=r"ran past 2.0 s"):
        run_deck(deck, timeout_s=2.0)
