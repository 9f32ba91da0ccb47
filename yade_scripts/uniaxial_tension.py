"""Uniaxial tension, end layers pulled apart (SPEC §1 b), on YADE.

The same bonded specimen W × W × 2W as the compression test
(``uniaxial_driver``); the particle layers at both ends stay bonded to the
specimen and are pulled apart at a constant strain rate, free laterally.
Result: the tensile strength = peak σ_zz (and E, ν of the loading branch).

Open in a session (runs the test with the calibrated material of
``calibration/params/tbc.json``; the scene stays in ``O``)::

    bin/yade yade_scripts/uniaxial_tension.py
"""
from __future__ import annotations

from dataclasses import dataclass

from tbcrun.config import param
from yade_scripts.uniaxial_driver import UniaxialConfig, build_uniaxial, run_uniaxial, summary_line


@dataclass(frozen=True)
class TensionConfig(UniaxialConfig):
    """Uniaxial tension: :class:`UniaxialConfig` with the mode fixed."""

    mode: str = param("tension", doc="loading direction", choices=("tension",))
    stop_drop: float = param(0.5, doc="stop when sigma < stop_drop peak after the peak",
                             gt=0.0, lt=1.0)


def build(cfg: TensionConfig):
    """Create the specimen and end layers in ``O`` (ends at their final speed)."""
    return build_uniaxial(cfg)


def run(cfg: TensionConfig, progress=None, **checkpoints) -> dict[str, object]:
    """Run the test; returns history, tensile strength (``peak_stress_Pa``) and cracks."""
    return run_uniaxial(cfg, progress, **checkpoints)  # workdir, checkpoint_every_s, ...


if __name__ == "__main__":
    from yade_scripts.bonded_material import session_material

    res = run(TensionConfig(material=session_material(TensionConfig().material)))
    print("uniaxial_tension:", summary_line(res))
