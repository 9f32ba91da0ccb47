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
