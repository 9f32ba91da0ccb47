"""Study definitions: each module declares ``STUDY`` (a tbcrun.Study).

Studies live outside the library packages; ``python -m tbcrun run NAME`` (and
the Makefile targets) choose one by the name registered here.
"""
REGISTRY = {
    "analytic": "studies.analytic_models",
    "crosscheck": "studies.crosscheck",
    "ch3": "studies.ch3_impact",
    "ch4": "studies.ch4_awj",
    "ch5": "studies.ch5_sph_cutting",
    "ch6": "studies.ch6_cutting",
    "ch6-fidelity": "studies.ch6_fidelity",
    "ch7": "studies.ch7_indentation",
    "ch7-fidelity": "studies.ch7_fidelity",
    "ch8": "studies.ch8_fracture_map",
}
