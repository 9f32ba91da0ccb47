"""The five calibration targets of SPEC §1 and their tolerances (issue #3).

Targets (EB-PVD top coat, from experiments, SPEC §1): Young's modulus 40 GPa,
Poisson's ratio 0.2, unconfined compressive strength 510 MPa, tensile strength
22.3 MPa, fracture toughness 2.05 MPa m^0.5.  Tolerances on the mean over
packings: 3 % on E, UCS and tensile strength, ±0.02 absolute on ν, 5 % on K_Ic.

K_Ic is measured and reported, not tuned (SPEC §1, issue #23): with T = 22.3 MPa its
material length (K_Ic/T)² is 8.45 mm, far beyond any beam a DEM run holds, so the
notched-beam toughness at R = 5 µm is fixed by T and R, not by a free bond parameter.  It
stays in the table beside its target (``tuned=False``), and the size study
(``make calibrate-size``) gives its size effect and the large-beam limit K_∞.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Target:
    key: str          # name of the achieved property
    label: str        # for tables
    value: float      # SI
    unit: str
    tol: float        # relative (kind "rel") or absolute (kind "abs")
    kind: str = "rel"
    display_scale: float = 1.0
    display_unit: str = ""
    tuned: bool = True  # False: measured and reported beside the target, not calibrated to it

    def error(self, achieved: float) -> float:
        """Relative error (kind rel) or absolute difference (kind abs)."""
        if self.kind == "rel":
            return (achieved - self.value) / self.value
        return achieved - self.value

    def within(self, achieved: float) -> bool:
        return abs(self.error(achieved)) <= self.tol

    def error_text(self, achieved: float) -> str:
        e = self.error(achieved)
        return f"{100 * e:+.1f} %" if self.kind == "rel" else f"{e:+.3f}"

    def tol_text(self) -> str:
        return f"±{100 * self.tol:g} %" if self.kind == "rel" else f"±{self.tol:g}"


TARGETS: tuple[Target, ...] = (
    Target("young_Pa", "Young's modulus E", 40e9, "Pa", 0.03, "rel", 1e-9, "GPa"),
    Target("poisson", "Poisson's ratio ν", 0.2, "-", 0.02, "abs", 1.0, "-"),
    Target("ucs_Pa", "Unconfined compressive strength", 510e6, "Pa", 0.03, "rel", 1e-6, "MPa"),
    Target("tensile_strength_Pa", "Tensile strength", 22.3e6, "Pa", 0.03, "rel", 1e-6, "MPa"),
    Target("toughness_Pa_sqrt_m", "Fracture toughness K_Ic", 2.05e6, "Pa m^0.5", 0.05, "rel",
           1e-6, "MPa m^0.5", tuned=False),
)
#: the targets the calibration tunes to (all_targets_met is judged on these)
TUNED = tuple(t for t in TARGETS if t.tuned)
TARGET = {t.key: t for t in TARGETS}
