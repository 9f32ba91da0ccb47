"""Python front of the C++ SPH extension (compiled module ``sph_ext._core``).

* :mod:`sph_ext.kernels`    cubic B-spline and Wendland C2 kernels (support 2h), vectorised
* :mod:`sph_ext.neighbors`  OpenMP cell-list neighbour search (CSR lists, unique pairs, periodic box)
* :mod:`sph_ext.materials`  EOS / strength / thermal parameter structs and the SPEC material sets
* :mod:`sph_ext.simulation` scene builder and runner (:class:`Simulation`), :class:`StabilityError`
* :mod:`sph_ext.io`         VTU time series (meshio) and CSV output
* :mod:`sph_ext.mesh`       STL reader and box meshes for rigid triangle-mesh tools

See ``sph_ext/README.md`` for the architecture and how to add a kernel, EOS or strength model.
"""
import os as _os

# Idle OpenMP threads sleep instead of spinning: on a shared machine (more runnable jobs than
# cores) spinning threads halve the throughput (measured: 2 threads 6.7e4 -> 9.7e4 particle-steps/s
# at load 7 on 2 cores).  Set OMP_WAIT_POLICY=ACTIVE before importing to override.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from . import _core  # noqa: E402,F401
from . import kernels, materials, mesh, neighbors  # noqa: F401
from .neighbors import neighbor_lists, neighbor_pairs  # noqa: F401
from .simulation import Simulation, StabilityError, lattice  # noqa: F401


class num_threads:  # noqa: N801 - used like a function: ``with sph_ext.num_threads(2):``
    """Run the block with ``n`` OpenMP threads in the SPH core, then restore the count."""

    def __init__(self, n: int):
        self.n = int(n)

    def __enter__(self):
        self.previous = _core.get_num_threads()
        _core.set_num_threads(self.n)
        return self

    def __exit__(self, *exc):
        _core.set_num_threads(self.previous)
        return False


__all__ = ["kernels", "neighbors", "materials", "mesh", "neighbor_lists", "neighbor_pairs", "Simulation",
           "StabilityError", "lattice", "num_threads"]
