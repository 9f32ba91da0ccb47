"""Test-session settings.

YADE sizes its OpenMP pool from OMP_NUM_THREADS when imported; small test scenes
run several times faster on one thread than on two (contention with the other
tests' processes makes OpenMP spin), so tests default to one thread.  Tests that
measure threading set it themselves.
"""
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")


import pytest  # noqa: E402


@pytest.fixture
def sph_serial():
    """The SPH core on one OpenMP thread for the test (small cases; the machine is shared)."""
    import sph_ext

    with sph_ext.num_threads(1):
        yield


@pytest.fixture
def brute_force_bonds():
    """The bonding rule by brute force, the independent reference of the periodic scenes'
    bonds: ``f(positions, radii, f, period_y)`` -> (direct, across), the sets of pairs
    (i < j) with d < f (R1 + R2) directly and to an image one period away in y."""
    import numpy as np

    def pairs(p, r, f, period_y):
        reach = f * (r[:, None] + r[None, :])
        iu = np.triu_indices(len(p), 1)
        direct = np.linalg.norm(p[:, None] - p[None, :], axis=2) < reach
        across = np.zeros_like(direct)
        for sign in (-1.0, 1.0):
            across |= np.linalg.norm(p[:, None] - p[None, :] + np.array([0, sign * period_y, 0]),
                                     axis=2) < reach
        return ({(a, b) for a, b in zip(*iu) if direct[a, b]},
                {(a, b) for a, b in zip(*iu) if across[a, b]})

    return pairs
