"""Uniaxial compression between rigid platens (SPEC §1 a), on YADE.

A bonded specimen W × W × 2W (``uniaxial_driver``) is squeezed by two rigid,
laterally frictionless platens at a constant strain rate.  Results: Young's
modulus E = dσ/dε_zz and Poisson's ratio ν = −dε_lat/dε_zz from the linear part
(10–50 % of the peak, gauge strains over the middle half of the height), and
the unconfined compressive strength UCS = peak |σ_zz|.

Open in a session (runs the test with the calibrated material of
``calibration/params/tbc.json``; the scene stays in ``O``)::

    bin/yade yade_scripts/uniaxial_compression.py
"""
from __future__ import annotations

from dataclasses import dataclass

from tbcrun.config import param
from yade_scripts.uniaxial_driver import UniaxialConfig, build_uniaxial, run_uniaxial, summary_line


@dataclass(frozen=True)
class CompressionConfig(UniaxialConfig):
    """Uniaxial compression: :class:`UniaxialConfig` with the mode fixed."""

    mode: str = param("compression", doc="loading direction", choices=("compression",))


def build(cfg: CompressionConfig):
    """Create the specimen and platens in ``O`` (platens at their final speed)."""
    return build_uniaxial(cfg)


def run(cfg: CompressionConfig, progress=None, **checkpoints) -> dict[str, object]:
    """Run the test; returns history, E, ν, UCS (``peak_stress_Pa``) and crack counts."""
    return run_uniaxial(cfg, progress, **checkpoints)  # workdir, checkpoint_every_s, ...


if __name__ == "__main__":
    from yade_scripts.bonded_material import session_material

    res = run(CompressionConfig(material=session_material(CompressionConfig().material)))
    print("uniaxial_compression:", summary_line(res))
