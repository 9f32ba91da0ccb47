"""LAMMPS decks and the runner that executes them in ``.venv-lammps``, a process of its own
(never in the interpreter that imports YADE: the wheel's MPICH and YADE's OpenMPI abort
together in one process)."""
