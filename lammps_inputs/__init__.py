"""LAMMPS decks and the runner that executes them in ``.venv-lammps``, a process of its own
(never in the interpreter that imports YADE: the wheel's MPICH and YADE's OpenMPI abort
together in one process).

``runner``         :func:`~lammps_inputs.runner.run_deck`, :class:`~lammps_inputs.runner.LammpsError`
``bpm``            the bonded material on ``bond_style bpm/rotational``: the parameter mapping,
                   the uniaxial tension and compression and the notched-bend decks written from
                   the YADE configurations, on YADE's cached packings, and their parsers
``calibrate_bpm``  the calibration of the bpm bonds to the SPEC §1 targets with the YADE
                   harness's specs and optimiser, and the side-by-side report
                   (``python -m lammps_inputs.calibrate_bpm [--quick]``)
"""
