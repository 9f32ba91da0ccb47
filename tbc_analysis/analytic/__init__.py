"""Analytic models from fracture mechanics, contact and wave theory (SI units).

One module per topic; everything public is re-exported here::

    from tbc_analysis.analytic import griffith_critical_depth, critical_wheel_speed

griffith   -- ductile/brittle critical depth of cut (Bifano et al. 1991)
grinding   -- maximum undeformed chip thickness, critical wheel speed (Malkin)
cutting    -- Liu et al. and Williams et al. cutting forces; HEL yield stress
erosion    -- Zeng & Kim AWJ erosion volumes and rate
toughness  -- SENB three-point-bend toughness (ASTM E399)
size_effect-- Bažant's size-effect law fit (K_∞, G_f), RILEM work of fracture
hertz      -- Hertz contact and impact
heat       -- 1D slab transient conduction, Fourier series
impact     -- elastic bar on a rigid wall (1D waves)
spec_report-- the numbers the SPEC inputs give (``python -m tbc_analysis.analytic.spec_report``)
"""

from .cutting import (LIU_DEFAULTS, LIU_SYMBOL_CHOICES, SIGMA_Y_ZRO2_FROM_HEL_PA, WILLIAMS_NOTE,
                      LiuForce, liu_cutting_force, liu_friction_coefficient,
                      williams_cutting_force_per_width, yield_stress_from_hel)
from .erosion import (ZENG_KIM_BETA_NOTE, ZENG_KIM_DIMENSION_NOTE, ZENG_KIM_SPEC, ZengKimVolumes,
                      fit_zeng_kim_efficiency, sphere_mass, zeng_kim_beta, zeng_kim_rate,
                      zeng_kim_volumes)
from .griffith import griffith_critical_depth
from .grinding import SPEC_GRINDING, critical_wheel_speed, grinding_max_chip_thickness
from .heat import HEAT_BCS, heat_1d_series, thermal_diffusivity
from .hertz import (HERTZ_CONTACT_TIME_CONSTANT, effective_mass, effective_modulus,
                    effective_radius, hertz_contact_radius, hertz_contact_time, hertz_force,
                    hertz_max_force, hertz_max_overlap, hertz_max_pressure)
from .impact import BarImpact, bar_wall_impact, p_wave_modulus
from .size_effect import (SizeEffectFit, WorkOfFracture, fit_size_effect, senb_nominal_strength,
                          senb_size_effect_g, size_effect_strength, work_of_fracture)
from .toughness import SENBValidityWarning, senb_geometry_factor, senb_toughness

__all__ = [
    "griffith_critical_depth",
    "SPEC_GRINDING", "grinding_max_chip_thickness", "critical_wheel_speed",
    "LIU_SYMBOL_CHOICES", "LIU_DEFAULTS", "LiuForce", "liu_friction_coefficient", "liu_cutting_force",
    "WILLIAMS_NOTE", "williams_cutting_force_per_width", "yield_stress_from_hel",
    "SIGMA_Y_ZRO2_FROM_HEL_PA",
    "ZENG_KIM_BETA_NOTE", "ZENG_KIM_DIMENSION_NOTE", "ZENG_KIM_SPEC", "ZengKimVolumes",
    "zeng_kim_beta", "zeng_kim_volumes", "zeng_kim_rate", "fit_zeng_kim_efficiency", "sphere_mass",
    "SENBValidityWarning", "senb_geometry_factor", "senb_toughness",
    "SizeEffectFit", "WorkOfFracture", "fit_size_effect", "senb_nominal_strength",
    "senb_size_effect_g", "size_effect_strength", "work_of_fracture",
    "HERTZ_CONTACT_TIME_CONSTANT", "effective_modulus", "effective_radius", "effective_mass",
    "hertz_force", "hertz_contact_radius", "hertz_max_overlap", "hertz_max_force",
    "hertz_max_pressure", "hertz_contact_time",
    "HEAT_BCS", "heat_1d_series", "thermal_diffusivity",
    "BarImpact", "bar_wall_impact", "p_wave_modulus",
]
