"""Run a LAMMPS input deck as its own process, in the environment ``.venv-lammps``.

LAMMPS comes from the PyPI wheel ``lammps`` (LAMMPS 22 Jul 2025, pinned with ``mpich`` in
``requirements/lammps-pins.txt``), installed by ``make setup`` into ``.venv-lammps``, a
virtual environment of its own, never into ``.venv``. The wheel is linked against MPICH
(``libmpi.so.12``) and Debian's YADE against OpenMPI (``libmpi.so.40``): the two in one
process abort at the first LAMMPS call (``../shared/ENGINES.md``, section LAMMPS). So the
interpreter that imports YADE never imports ``lammps``; it runs the wheel's ``lmp`` binary
as a subprocess, as :mod:`liggghts_inputs.runner` runs LIGGGHTS.

How the pieces are found, with nothing set by the user:

* the binary: ``.venv-lammps/lib/python3.*/site-packages/lammps/lmp`` (the wheel's own
  executable; ``.venv-lammps/bin/lmp`` is only a Python wrapper that starts it);
* its MPI library: ``.venv-lammps/lib/libmpi.so.12`` from the ``mpich`` wheel, a folder the
  dynamic loader does not search by itself; it is put first on ``LD_LIBRARY_PATH`` of the
  child process only;
* the launcher for N > 1 ranks: MPICH's ``.venv-lammps/bin/mpiexec``, called by its full
  path. ``.venv-lammps/bin`` never goes on ``PATH``, so MPICH's ``mpirun``/``mpiexec``
  never shadow Debian's OpenMPI ``mpirun`` that LIGGGHTS uses.

A deck that LAMMPS rejects, or a run it stops (lost atoms, a missing bond partner), raises
:class:`LammpsError` carrying LAMMPS's own ``ERROR`` line and the input line it stopped
on, never only the exit status or MPI's abort line.

``python -m lammps_inputs.runner`` prints the version and packages of the installed
binary (``make setup`` runs it as its check).
"""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The environment ``make setup`` creates for LAMMPS (``$(STAMPS)/lammps`` in the Makefile).
LAMMPS_VENV = ROOT / ".venv-lammps"
#: The MPI library the wheel's binaries are linked against (MPICH's ABI).
MPI_SONAME = "libmpi.so.12"

# Variables an MPI launcher sets for its children. A child LAMMPS started from a process that
# runs under OpenMPI's mpirun must not read them as its own MPICH start-up information.
_MPI_ENV_PREFIXES = ("PMI_", "PMIX_", "OMPI_", "HYDRA_", "MPIR_", "MPICH_")


class LammpsError(RuntimeError):
    """LAMMPS refused the deck, stopped while running it, or is not installed."""

    def __init__(self, message: str, *, error_line: str | None = None,
                 log: Path | None = None, returncode: int | None = None):
        super().__init__(message)
        self.error_line = error_line
        self.log = log
        self.returncode = returncode


@dataclass(frozen=True)
class LammpsInstall:
    """Where the binary, its MPI library and MPICH's launcher lie in ``.venv-lammps``."""

    venv: Path
    lmp: Path
    mpi_lib_dir: Path
    mpiexec: Path

    def child_env(self, threads: int = 1) -> dict[str, str]:
        """Environment of a LAMMPS child: this process's, with MPICH's library folder first
        on ``LD_LIBRARY_PATH``, another launcher's variables removed, ``OMP_NUM_THREADS``."""
        env = {k: v for k, v in os.environ.items() if not k.startswith(_MPI_ENV_PREFIXES)}
        paths = [str(self.mpi_lib_dir)] + [p for p in env.get("LD_LIBRARY_PATH", "").split(":") if p]
        env["LD_LIBRARY_PATH"] = ":".join(paths)
        env["OMP_NUM_THREADS"] = str(threads)
        return env


def find_install(venv: str | Path = LAMMPS_VENV) -> LammpsInstall:
    """The LAMMPS installation in ``venv``; :class:`LammpsError` saying what is missing."""
    venv = Path(venv)
    hint = "run `make setup` (it installs requirements/lammps-pins.txt into .venv-lammps)"
    if not (venv / "bin" / "python").exists():
        raise LammpsError(f"no LAMMPS environment at {venv}: {hint}")
    found = sorted(venv.glob("lib/python3*/site-packages/lammps/lmp"))
    if not found:
        raise LammpsError(f"the lammps wheel is not installed in {venv}: {hint}")
    mpi_lib_dir = venv / "lib"
    if not (mpi_lib_dir / MPI_SONAME).exists():
        raise LammpsError(f"{MPI_SONAME} (PyPI package mpich) is missing from {mpi_lib_dir}: {hint}")
    return LammpsInstall(venv=venv, lmp=found[-1], mpi_lib_dir=mpi_lib_dir,
                         mpiexec=venv / "bin" / "mpiexec")


@dataclass(frozen=True)
class LammpsRun:
    """A finished LAMMPS run: its deck, log file, screen output and wall time."""

    deck: Path
    log: Path
    screen: str
    wall_s: float
    warnings: list[str] = field(default_factory=list)

    def log_text(self) -> str:
        return self.log.read_text(errors="replace")

    def thermo(self) -> list[dict[str, list[float]]]:
        """The thermo table of each ``run``/``minimize`` in the log (see :func:`thermo_tables`)."""
        return thermo_tables(self.log_text())


def error_lines(text: str) -> list[str]:
    """LAMMPS's error lines in ``text`` (``ERROR: ...`` from rank 0, ``ERROR on proc N: ...``
    from another rank), each joined with the ``Last input line:`` that follows it."""
    lines = text.splitlines()
    found = []
    for i, line in enumerate(lines):
        if line.startswith("ERROR"):
            nxt = lines[i + 1] if i + 1 < len(lines) else ""
            found.append(f"{line} | {nxt}" if nxt.startswith("Last input line:") else line)
    return found


def thermo_tables(log_text: str) -> list[dict[str, list[float]]]:
    """Each thermo table of a LAMMPS log as {column name: values}, in the order of the runs.

    A table starts at the header line after ``Per MPI rank memory ...`` and ends at the
    ``Loop time of ...`` line; lines that are not all numbers (warnings) are skipped."""
    tables = []
    lines = log_text.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("Per MPI rank memory") and i + 1 < len(lines):
            names = lines[i + 1].split()
            cols: dict[str, list[float]] = {name: [] for name in names}
            i += 2
            while i < len(lines) and not lines[i].startswith("Loop time of"):
                parts = lines[i].split()
                if len(parts) == len(names):
                    try:
                        values = [float(p) for p in parts]
                    except ValueError:
                        values = None
                    if values is not None:
                        for name, value in zip(names, values):
                            cols[name].append(value)
                i += 1
            tables.append(cols)
        i += 1
    return tables


def run_deck(deck: str | Path, *, ranks: int = 1, threads: int = 1, log: str | Path | None = None,
             timeout_s: float = 600.0, venv: str | Path = LAMMPS_VENV) -> LammpsRun:
    """Run the LAMMPS input file ``deck`` in its own folder (relative paths in the deck are
    read from there) and return the finished run.

    The log goes to ``log`` (default ``<deck stem>.log`` beside the deck), the screen output
    is captured. ``ranks`` > 1 runs under MPICH's ``mpiexec -n ranks`` from ``.venv-lammps``.
    Raises :class:`LammpsError` with LAMMPS's ``ERROR`` line when the run fails, and when it
    passes ``timeout_s`` (the whole process group is killed then)."""
    deck = Path(deck).resolve()
    if not deck.is_file():
        raise LammpsError(f"no LAMMPS deck at {deck}")
    if ranks < 1 or threads < 1:
        raise ValueError(f"ranks and threads must be >= 1, got ranks={ranks}, threads={threads}")
    install = find_install(venv)
    log_path = Path(log).resolve() if log is not None else deck.with_suffix(".log")
    cmd = [str(install.lmp), "-in", str(deck), "-log", str(log_path)]
    if ranks > 1:
        cmd = [str(install.mpiexec), "-n", str(ranks)] + cmd
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=deck.parent, env=install.child_env(threads), text=True,
                            errors="replace", stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        screen, stderr = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise LammpsError(f"LAMMPS ran past {timeout_s} s on {deck}", log=log_path) from None
    wall_s = time.perf_counter() - t0
    log_text = log_path.read_text(errors="replace") if log_path.exists() else ""
    errors = error_lines(log_text) or error_lines(screen + "\n" + stderr)
    if proc.returncode != 0 or errors:
        detail = errors[0] if errors else _crash_detail(proc.returncode, log_text, screen, stderr)
        raise LammpsError(f"LAMMPS failed on {deck} (exit {proc.returncode}): {detail}",
                          error_line=errors[0] if errors else None, log=log_path,
                          returncode=proc.returncode)
    warnings = [line for line in log_text.splitlines() if line.startswith("WARNING")]
    return LammpsRun(deck=deck, log=log_path, screen=screen, wall_s=wall_s, warnings=warnings)


def _crash_detail(returncode: int, log_text: str, screen: str, stderr: str) -> str:
    """What to say about a run that stopped without an ERROR line (a crash, a kill): the
    signal, the last lines of the log (LAMMPS buffers it, so a crash loses its unflushed
    end) and the rest of its screen and stderr (MPICH's report of a dead rank)."""
    how = "no ERROR line from LAMMPS"
    if returncode < 0:
        try:
            how += f", killed by {signal.Signals(-returncode).name}"
        except ValueError:
            how += f", killed by signal {-returncode}"
    log_lines = [line for line in log_text.splitlines() if line.strip()]
    logged = log_lines[-3:] or [line for line in screen.splitlines() if line.strip()][-3:]
    parts = [how, "last lines of its log: " + " | ".join(logged) if logged else "it logged nothing"]
    seen = set(log_lines)
    rest = [line for line in (screen + "\n" + stderr).splitlines()
             if line.strip() and line not in seen and not set(line.strip()) <= set("=")]
    if rest:
        parts.append("screen and stderr: " + " ".join(" ".join(rest).split())[-400:])
    return "; ".join(parts)


def describe(venv: str | Path = LAMMPS_VENV) -> str:
    """One line: the LAMMPS version of the binary, its MPI library, whether BPM is built in."""
    install = find_install(venv)
    proc = subprocess.run([str(install.lmp), "-h"], env=install.child_env(), capture_output=True,
                          text=True, errors="replace", timeout=120)
    if proc.returncode != 0:
        raise LammpsError(f"{install.lmp} -h failed (exit {proc.returncode}): "
                          f"{(proc.stderr.strip() or proc.stdout.strip())[-500:]}")
    version = re.search(r"^Large-scale Atomic/Molecular Massively Parallel Simulator - (.+?)\s*$",
                        proc.stdout, re.M)
    packages = re.search(r"^Installed packages:\s*\n\s*\n(.*?)\n\s*\n", proc.stdout, re.M | re.S)
    names = packages.group(1).split() if packages else []
    return (f"LAMMPS {version.group(1) if version else '(version not printed)'} | "
            f"MPI {install.mpi_lib_dir / MPI_SONAME} | {len(names)} packages, "
            f"BPM {'present' if 'BPM' in names else 'MISSING'}")


if __name__ == "__main__":
    try:
        print("setup: " + describe())
    except LammpsError as exc:
        sys.exit(f"setup: {exc}")
