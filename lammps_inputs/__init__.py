"""LAMMPS decks and the runner that executes them in ``.venv-lammps``, a process of its own
(never in the interpreter that imports YADE: the wheel's MPICH and YADE's OpenMPI abort
together in one process).

``runner``  :func:`~lammps_inputs.runner.run_deck`, :class:`~lammps_inputs.runner.LammpsError`
``bpm``     the bonded material on ``bond_style bpm/rotational``: the parameter mapping, the
            uniaxial tension deck written from a ``TensionConfig`` and its parsers
"""
