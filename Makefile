# TBC removal modelling framework.
#   make demo   – the main job on built-in defaults (quick fidelities), reports/index.html
#   make test   – the test suite
# Every target runs `make setup` first; setup is idempotent (stamps in .setup/).

SHELL       := /bin/bash
ROOT        := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV        := $(ROOT)/.venv
LMP_VENV    := $(ROOT)/.venv-lammps
PY          := $(VENV)/bin/python
STAMPS      := $(ROOT)/.setup
APT_PKGS    := yade liggghts openmpi-bin python3-venv python3-dev g++ git
YADE_PYDIR  := /usr/lib/x86_64-linux-gnu/yade-double/py
EXT_SOURCES := $(shell find $(ROOT)/sph_ext -name '*.cpp' -o -name '*.hpp' -o -name '*.inc' -o -name 'CMakeLists.txt' 2>/dev/null)
STUDY_RUN   := cd $(ROOT) && $(PY) -m tbcrun run
WORKERS     ?= $(shell env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)

.PHONY: setup demo test test-slow ch3 ch3-convergence ch3-convergence-balsara ch3-convergence-crackband ch3-convergence-ensemble ch3-convergence-nonlocal ch3-convergence-nonlocal-ensemble ch3-convergence-nonlocal-contact ch3-reduction ch3-reduction-nonlocal-contact ch4 ch4-convergence ch4-convergence-nonlocal-contact ch5 ch5-convergence ch5-convergence-nonlocal ch6 ch6-fidelity ch7 ch7-fidelity ch8 crosscheck analytic calibrate calibrate-size calibrate-lammps studies-list clean-build help
.DEFAULT_GOAL := help

help:
	@sed -n '2,4p' $(ROOT)/Makefile | sed 's/^# *//'
	@echo "  make ch3      – SPH particle impact (SPEC §4)"
	@echo "  make ch3-convergence – ch3 plus its grid-convergence set (every V_z at dx 5/2.5/1.25/0.625 um; reuses ch3's runs)"
	@echo "  make ch3-convergence-balsara – the same set with Balsara's switch of the artificial viscosity (own runs, reports/ch3-balsara/)"
	@echo "  make ch3-convergence-crackband – the same set with Balsara's switch and the JH-2 damage as a crack band (own runs, reports/ch3-crackband/)"
	@echo "  make ch3-convergence-ensemble – the crackband set's 100 and 200 m/s as ensembles of 4 jittered lattices per point (reports/ch3-ensemble/)"
	@echo "  make ch3-convergence-nonlocal – the fast impacts' convergence set and the matrix with Balsara's switch and a nonlocal JH-2 damage (radius 5 um), plus the radius check (reports/ch3-nonlocal/)"
	@echo "  make ch3-convergence-nonlocal-contact – the normal impacts at every V_z with the nonlocal damage and surface contact between the bodies (reports/ch3-nonlocal-contact/)"
	@echo "  make ch3-reduction – ch3's 2D/3D pair alone at dx 5 and 2.5 um (reports/ch3-reduction/)"
	@echo "  make ch3-reduction-nonlocal-contact – the same pair with nonlocal damage, Balsara and surface contact (reports/ch3-reduction-nonlocal-contact/)"
	@echo "  make ch3-convergence-nonlocal-ensemble – the ensembles with the nonlocal damage instead of the crack band (reports/ch3-nonlocal-ensemble/)"
	@echo "  make ch4      – SPH abrasive water jet (SPEC §5)"
	@echo "  make ch4-convergence – ch4's convergence set alone: series G at every angle at dx 5/2.5/1.25 um (reports/ch4-convergence/)"
	@echo "  make ch4-convergence-nonlocal-contact – series G at 30/45/60/90 deg with nonlocal damage, Balsara and surface contact (reports/ch4-nonlocal-contact/)"
	@echo "  make ch5      – SPH cutting of columnar zirconia with heat (SPEC §6)"
	@echo "  make ch5-convergence – ch5's convergence set alone: three depths at dx 5/2.5/1.25 um on the smaller block (reports/ch5-convergence/)"
	@echo "  make ch5-convergence-nonlocal – the same set with a nonlocal JH-2 damage (radius 10 um) and Balsara's switch (reports/ch5-nonlocal/)"
	@echo "  make calibrate – tune the DEM bond parameters to the SPEC §1 targets"
	@echo "  make calibrate-size – size study of the calibrated material (K vs beam height, Bažant fit; resumable)"
	@echo "  make calibrate-lammps – the same calibration on LAMMPS bpm/rotational, YADE beside it (issue #26)"
	@echo "  make ch6      – DEM cutting of the columnar coating (SPEC §2; needs make calibrate)"
	@echo "  make ch6-fidelity – the periodic slab and rows of 2 and 6 against the full 8 x 6 model, 3 packings each (all archived: reports in seconds)"
	@echo "  make ch7      – image-based 2D indentation and impact (SPEC §3; needs make calibrate)"
	@echo "  make ch8      – fracture mechanism map for grinding (SPEC §7)"
	@echo "  make crosscheck – YADE and LIGGGHTS: Hertz impacts vs analytic, tool pushed through one packing"
	@echo "  make analytic – every analytic model on the SPEC inputs, with notes on the formulas"
	@echo "  make setup    – Debian packages, .venv, pinned Python packages, the C++ extension, LAMMPS in .venv-lammps"

# --- set-up ---------------------------------------------------------------
setup: $(STAMPS)/build $(STAMPS)/lammps

$(STAMPS)/apt:
	@mkdir -p $(STAMPS)
	@if dpkg -s $(APT_PKGS) >/dev/null 2>&1; then \
	  echo "setup: Debian packages present ($(APT_PKGS))"; \
	else \
	  if [ "$$(id -u)" != 0 ]; then echo "setup: need root to apt-get install $(APT_PKGS)" >&2; exit 1; fi; \
	  echo "setup: installing Debian packages $(APT_PKGS) (several minutes)"; \
	  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(APT_PKGS); \
	fi
	@touch $@

$(STAMPS)/venv: $(STAMPS)/apt
	@test -x $(PY) || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	@touch $@

# .pth files: Debian's YADE modules and the repository root (studies/, yade_scripts/,
# liggghts_inputs/ importable in every worker), and mpl_toolkits: Debian's
# python3-matplotlib (a YADE dependency) has an nspkg .pth that binds mpl_toolkits to its
# own 3.6 copy at start-up and breaks mplot3d of the pinned matplotlib; importing the
# venv's namespace package first (a .pth in the venv, read before Debian's) avoids it.
$(STAMPS)/pins: $(STAMPS)/venv $(ROOT)/requirements/pins.txt
	$(PY) -m pip install -q --disable-pip-version-check -r $(ROOT)/requirements/pins.txt
	@site=$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])'); \
	  echo "$(YADE_PYDIR)" > $$site/yade_debian.pth; \
	  echo "$(ROOT)" > $$site/tbc_repo_root.pth; \
	  echo "import mpl_toolkits" > $$site/mpl_toolkits_venv_first.pth
	@touch $@

$(STAMPS)/build: $(STAMPS)/pins $(ROOT)/pyproject.toml $(EXT_SOURCES)
	cd $(ROOT) && $(PY) -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps -e .
	@$(PY) -c "import yade, numpy, scipy, cv2, meshio, matplotlib, pytest, distributed, sph_ext._core; \
	  print('setup: yade', yade.config.version, '| numpy', numpy.__version__, '| sph_ext built')" 2>&1 \
	  | grep -v '^Using python version'
	@touch $@

# LAMMPS (PyPI wheel, linked against MPICH) in an environment of its own, not in .venv: YADE
# links Debian's OpenMPI and the two abort in one process (../shared/ENGINES.md, LAMMPS).
# No --system-site-packages, and .venv-lammps/bin (MPICH's mpirun/mpiexec) never goes on
# PATH; lammps_inputs/runner.py calls lmp and mpiexec there by full path and finds
# libmpi.so.12 in .venv-lammps/lib. The check runs the binary through the runner.
$(STAMPS)/lammps: $(STAMPS)/apt $(ROOT)/requirements/lammps-pins.txt
	@test -x $(LMP_VENV)/bin/python || /usr/bin/python3 -m venv $(LMP_VENV)
	$(LMP_VENV)/bin/python -m pip install -q --disable-pip-version-check -r $(ROOT)/requirements/lammps-pins.txt
	cd $(ROOT) && /usr/bin/python3 -m lammps_inputs.runner
	@touch $@

# --- the two commands -----------------------------------------------------
test: setup
	cd $(ROOT) && $(PY) -m pytest -q

test-slow: setup
	cd $(ROOT) && $(PY) -m pytest -q -m slow

demo: setup
	$(STUDY_RUN) analytic --workers $(WORKERS)
	$(STUDY_RUN) ch8 --workers $(WORKERS)
	$(STUDY_RUN) crosscheck --quick --workers $(WORKERS)
	$(STUDY_RUN) ch6 --quick --workers $(WORKERS)
	$(STUDY_RUN) ch7 --quick --workers $(WORKERS)
	$(STUDY_RUN) ch3 --quick --workers $(WORKERS)
	$(STUDY_RUN) ch4 --quick --workers $(WORKERS)
	$(STUDY_RUN) ch5 --quick --workers $(WORKERS)
	@echo "demo: open $(ROOT)/reports/index.html"

# --- studies --------------------------------------------------------------
ch3: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS)

# ch3 with its grid-convergence set: the normal impact at every V_z of the design at dx 5, 2.5, 1.25
# and 0.625 um (ratio 2, the same window after contact), and the 200 m/s impact with a 300 ns window at
# the same dx; GCI table and speed-accuracy chart on the ch3 page (reuses ch3's runs; resumable)
CH3_CONVERGENCE := --set 'resolution_dx_m=[5e-6, 2.5e-6, 1.25e-6, 0.625e-6]' \
  --set 'resolution_vz_m_per_s=[100.0, 200.0, 259.8, 300.0]' --set 'window_check_s=300e-9'
ch3-convergence: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_CONVERGENCE)

# the same set with Balsara's switch of the artificial viscosity (its own runs; 47 min on the 2-core
# AVX2-only EPYC, 2026-12-24); report under reports/ch3-balsara/
ch3-convergence-balsara: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_CONVERGENCE) --set 'scene.av_switch="balsara"' \
	  --reports $(ROOT)/reports/ch3-balsara

# the same set with Balsara's switch and the JH-2 damage as a crack band (its fracture strain scaled by
# 2.5 um / dx, the production dx unchanged; 47 min on the 2-core AVX2-only EPYC, 2026-12-25); report
# under reports/ch3-crackband/
ch3-convergence-crackband: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_CONVERGENCE) --set 'scene.av_switch="balsara"' \
	  --set 'scene.damage_reference_dx_m=2.5e-6' --reports $(ROOT)/reports/ch3-crackband

# the slow impacts (100 and 200 m/s) of the crackband set as ensembles: each point run on 4 lattices
# jittered by +-0.01 dx (seeds 1-4), the grid convergence of the means and each refinement's change
# over its standard error; report under reports/ch3-ensemble/
# (CH3_NO_CHECKS: none of the matrix's side runs; CH3_SLOW_SEEDED: the slow impacts' seeded set with
# Balsara's switch, the damage model left to each target)
CH3_NO_CHECKS := --set ref3d=false --set hertz=false --set 'av_check_alphas=[]' --set 'boundary_check_layers_m=[]'
CH3_SLOW_SEEDED := --set 'resolution_dx_m=[5e-6, 2.5e-6, 1.25e-6, 0.625e-6]' --set 'resolution_vz_m_per_s=[100.0, 200.0]' \
  --set 'resolution_seeds=[1, 2, 3, 4]' --set 'speeds_m_per_s=[100.0, 200.0]' --set 'angles_deg=[0.0]' \
  --set 'vx_series_m_per_s=[]' $(CH3_NO_CHECKS) --set 'scene.av_switch="balsara"'
ch3-convergence-ensemble: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_SLOW_SEEDED) --set 'scene.damage_reference_dx_m=2.5e-6' \
	  --reports $(ROOT)/reports/ch3-ensemble

# the fast impacts (259.8 and 300 m/s) of the convergence set with Balsara's switch and the JH-2 damage
# nonlocal: each particle's damage increment averaged over a radius of 5 um (a material length: local
# at dx 5 um, 2 to 8 spacings at 2.5 to 0.625 um; sph/nonlocal.hpp), the matrix with it, and the
# radius check (2.5 / 5 / 10 um at dx 1.25 um, 100 and 200 m/s); the slow impacts are the ensembles
# below; report under reports/ch3-nonlocal/
NONLOCAL_R := --set 'scene.damage_radius_m=5e-6'
CH3_NONLOCAL := --set 'scene.av_switch="balsara"' $(NONLOCAL_R)
ch3-convergence-nonlocal: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) --set 'resolution_dx_m=[5e-6, 2.5e-6, 1.25e-6, 0.625e-6]' \
	  --set 'resolution_vz_m_per_s=[259.8, 300.0]' $(CH3_NO_CHECKS) $(CH3_NONLOCAL) \
	  --set 'damage_radius_check_m=[2.5e-6, 5e-6, 10e-6]' --reports $(ROOT)/reports/ch3-nonlocal

# the normal impacts at every V_z of the design on the perfect lattice with Balsara's switch, the
# nonlocal damage and the bodies meeting by surface contact (scene.interbody="contact");
# report under reports/ch3-nonlocal-contact/
ch3-convergence-nonlocal-contact: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) --set 'resolution_dx_m=[5e-6, 2.5e-6, 1.25e-6, 0.625e-6]' \
	  --set 'resolution_vz_m_per_s=[100.0, 200.0, 259.8, 300.0]' --set 'speeds_m_per_s=[100.0, 200.0, 300.0]' \
	  --set 'angles_deg=[0.0]' --set 'vx_series_m_per_s=[0.0]' $(CH3_NO_CHECKS) $(CH3_NONLOCAL) \
	  --set 'scene.interbody="contact"' --reports $(ROOT)/reports/ch3-nonlocal-contact

# the 2D/3D pair of ch3 alone at dx 5 and 2.5 um (issue #24 item 4: the ratio under refinement),
# with the production model and with the converging combination of ch3-convergence-nonlocal-contact
CH3_PAIR_ONLY := --set hertz=false --set 'av_check_alphas=[]' --set 'boundary_check_layers_m=[]' \
  --set 'speeds_m_per_s=[]' --set 'vx_series_m_per_s=[]' --set 'resolution_dx_m=[]' --set 'ref3d_extra_dx_m=[2.5e-6]'
ch3-reduction: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_PAIR_ONLY) --reports $(ROOT)/reports/ch3-reduction
ch3-reduction-nonlocal-contact: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_PAIR_ONLY) $(CH3_NONLOCAL) --set 'scene.interbody="contact"' \
	  --reports $(ROOT)/reports/ch3-reduction-nonlocal-contact

# the ensembles of ch3-convergence-ensemble with the nonlocal damage instead of the crack band;
# report under reports/ch3-nonlocal-ensemble/
ch3-convergence-nonlocal-ensemble: setup
	$(STUDY_RUN) ch3 --workers $(WORKERS) $(CH3_SLOW_SEEDED) $(NONLOCAL_R) \
	  --reports $(ROOT)/reports/ch3-nonlocal-ensemble

ch4: setup
	$(STUDY_RUN) ch4 --workers $(WORKERS)

# ch4's grid-convergence set alone: series G (one grain) at every angle at dx 5, 2.5 and 1.25 um, so that
# the Zeng-Kim C is fitted at each dx; the jet runs and the checks are left out (GCI table and speed-accuracy
# chart in reports/ch4-convergence/; the runs are ch4's own, so `make ch4` reuses them and vice versa)
CH4_SERIES_G_ONLY := --set 'concentrations_wt_percent=[]' --set 'angles_deg=[]' --set water_only=false \
  --set 'resolution_dx_m=[]' --set 'jet_layer_check_angles_deg=[]' --set 'grain_target_check_angles_deg=[]' \
  --set 'grain_layer_check_thickness_m=[]' --set 'grain_layer_check_strength=[]' --set 'grain_pair_angles_deg=[]'
ch4-convergence: setup
	$(STUDY_RUN) ch4 --workers $(WORKERS) $(CH4_SERIES_G_ONLY) \
	  --set 'grain_resolution_angles_deg=[30.0, 45.0, 60.0, 90.0]' --reports $(ROOT)/reports/ch4-convergence

# the same set (30/45/60/90 deg) with the nonlocal JH-2 damage (radius 5 um), Balsara's switch and surface
# contact between grain and coating: the combination that converged ch3's 200 m/s crater (issue #24)
ch4-convergence-nonlocal-contact: setup
	$(STUDY_RUN) ch4 --workers $(WORKERS) $(CH4_SERIES_G_ONLY) --set 'grain_resolution_angles_deg=[30.0, 45.0, 60.0, 90.0]' \
	  --set grain.damage_radius_m=5e-6 \
	  --set 'grain.av_switch="balsara"' --set 'grain.interbody="contact"' \
	  --reports $(ROOT)/reports/ch4-nonlocal-contact

ch5: setup
	$(STUDY_RUN) ch5 --workers $(WORKERS)

# ch5's grid-convergence set alone: the reference cut (5 m/s, sharp, 26.6 deg, unscaled) at each depth of cut
# at dx 5, 2.5 and 1.25 um on ref3d_scene's smaller 2D block (12 columns, 80 um tall, 60 um of travel: at
# 1.25 um about a quarter of the main block's cost); the matrix and the checks are left out (GCI table and
# speed-accuracy chart in reports/ch5-convergence/)
ch5-convergence: setup
	$(STUDY_RUN) ch5 --workers $(WORKERS) --set 'speeds_m_per_s=[]' --set mass_scale_check_s=0 \
	  --set column_bodies_check=false --set ref3d=false --set 'resolution_block="ref3d"' \
	  --set 'resolution_dx_m=[5e-6, 2.5e-6, 1.25e-6]' --set 'resolution_depths_m=[20e-6, 30e-6, 40e-6]' \
	  --reports $(ROOT)/reports/ch5-convergence

# the same set with the nonlocal JH-2 damage (radius 10 um, one column diameter, so that dx 5 um
# resolves it by two spacings) and Balsara's switch of the artificial viscosity (issue #24); measured: the averaged
# damage runs through the whole block (studies/ch5_sph_cutting.py), a negative result kept to be rerun
ch5-convergence-nonlocal: setup
	$(STUDY_RUN) ch5 --workers $(WORKERS) --set 'speeds_m_per_s=[]' --set mass_scale_check_s=0 \
	  --set column_bodies_check=false --set ref3d=false --set 'resolution_block="ref3d"' \
	  --set 'resolution_dx_m=[5e-6, 2.5e-6, 1.25e-6]' --set 'resolution_depths_m=[20e-6, 30e-6, 40e-6]' \
	  --set scene.damage_radius_m=10e-6 --set 'scene.av_switch="balsara"' \
	  --reports $(ROOT)/reports/ch5-nonlocal

calibrate: setup
	cd $(ROOT) && $(PY) -m calibration run --workers $(WORKERS)

# notched bend at 60/120/240 um and E, nu, UCS, T at 60/120/240 um on 3 packings (issue #23);
# resumes from results/calibration-size/; `python -m calibration size --estimate` prices it first
calibrate-size: setup
	cd $(ROOT) && $(PY) -m calibration size --workers $(WORKERS)

# the bond calibration on LAMMPS bpm/rotational beside YADE's (issue #26): the same targets, specimens
# and packings, YADE's tests at tbc.json beside it; results/calibration-lammps/, report
# reports/calibration-lammps/ (17 min with nothing cached on the 2-core EPYC, 2026-12-25)
calibrate-lammps: setup
	cd $(ROOT) && OMP_NUM_THREADS=1 $(PY) -m lammps_inputs.calibrate_bpm --max-iterations 20

ch6: setup
	$(STUDY_RUN) ch6 --workers $(WORKERS)

# the full 8 x 6 model against the periodic slab and the periodic rows of 2 and 6, 3 packings each (issue #22); every
# run is archived in studies/archive/, so a fresh checkout reports without running; judged against the six periodic rows
# with --set judge_against='"row6-periodic"'; resumable
ch6-fidelity: setup
	$(STUDY_RUN) ch6-fidelity --workers $(WORKERS)

ch7: setup
	$(STUDY_RUN) ch7 --workers $(WORKERS)

ch7-fidelity: setup
	$(STUDY_RUN) ch7-fidelity --workers $(WORKERS)

ch8: setup
	$(STUDY_RUN) ch8 --workers $(WORKERS)

crosscheck: setup
	$(STUDY_RUN) crosscheck --workers $(WORKERS)

analytic: setup
	$(STUDY_RUN) analytic --workers $(WORKERS)

studies-list: setup
	cd $(ROOT) && $(PY) -m tbcrun list

clean-build:
	rm -rf $(ROOT)/build $(STAMPS)/build
