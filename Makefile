# Two commands on a fresh machine:  `make demo` (the main job) and `make test`.
# Both create .venv and install the project into it on first use.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.sigframe-installed
OUT ?= out

.PHONY: demo test lint install clean paper-table3 paper-table4 paper-caserne soak open-world-suite open-world-report open-world-table4

# Debian packages: software OpenGL for MuJoCo's headless rendering (MUJOCO_GL=osmesa).
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

$(STAMP): pyproject.toml constraints.txt
	@ldconfig -p | grep -q libOSMesa.so || { $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq libosmesa6; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet torch==2.13.0  # the CPU build; an unpinned torch pulls CUDA
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[test,ml,ray,rerun,gym]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/sigframe venue parse examples/venues/scene2.png --out $(OUT)/scene2/venue.json
	$(BIN)/sigframe sim render examples/sim-scene2.yaml --out $(OUT)/scene2/frames --frames 4
	$(BIN)/sigframe run examples/explore-scene2.yaml --out $(OUT)/scene2/episode

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# Section V-C of the paper, simulated (README "Reproducing the paper"). Methods are the presets of
# `sigframe methods`. Table IV's beta=9 row reuses Table III's trials of "ours" (same OUT, same trial folders).
SWEEP := $(BIN)/sigframe bench explore --out $(OUT)/paper --workers 2
paper-table3: $(STAMP)
	$(SWEEP) examples/explore-scene1.yaml examples/explore-scene2.yaml --starts 2 --trials 3 \
	  --method ours --method rrt-exploration \
	  --title "Table III" --report $(OUT)/paper/table3
paper-table4: $(STAMP)
	$(SWEEP) examples/explore-scene2.yaml --starts 1 --trials 3 \
	  --method beta3 --method ours --method beta15 \
	  --title "Table IV (scene2, start 0)" --report $(OUT)/paper/table4
paper-caserne: $(STAMP)
	$(BIN)/sigframe run examples/explore-caserne.yaml --out $(OUT)/paper/caserne

# The open-world suite (examples/open-world/): the venue map shows some shops of a mall full of others.
# 44 methods x 7 venues x 2 start points x 3 seeds = 1848 episodes: hours on 2 cores; resumable, or on Ray
# (add --executor ray --address ADDR). `make open-world-report` reports the trials finished so far, runs none.
SUITE := $(BIN)/sigframe bench explore examples/open-world/*.yaml --out $(OUT)/open-world --starts 2 --trials 3 \
	--method ours --method rrt-exploration --method nearest-frontier --method ours-open-world \
	--method ours-open-world-facade --method ours-open-world-judge3 --method ours-open-world-straight \
	--method ours-open-world-walls --method ours-open-world-anchor --method ours-open-world-arcs \
	--method ours-open-world-paths --method ours-open-world-surplus --method ours-open-world-escape \
	--method ours-open-world-lookout --method ours-open-world-reroute --method ours-open-world-calibrated \
	--method ours-open-world-rectified --method ours-open-world-ranged --method ours-open-world-whole \
	--method ours-open-world-apart --method ours-open-world-onward --method ours-open-world-widen --method ours-open-world-retrace --method ours-open-world-budget --method ours-open-world-centred --method ours-open-world-bend --method ours-open-world-fov --method ours-open-world-disagree --method ours-open-world-confirm --method ours-open-world-unfound --method ours-open-world-nearby --method ours-open-world-search --method ours-open-world-sought --method ours-open-world-sought-fov --method ours-open-world-sought-beta3 --method ours-open-world-sought-beta15 --method ours-open-world-from-robot --method ours-open-world-again --method ours-open-world-enclosed --method ours-open-world-approach --method ours-open-world-beta3 --method ours-open-world-beta15 --method rrt-open-world \
	--method rrt-open-world-walls \
	--title "Open-world suite" --report $(OUT)/open-world/report
open-world-suite: $(STAMP)
	$(SUITE) --workers 2
open-world-report: $(STAMP)
	$(SUITE) --measured-only
# Table IV on the line's method in the open-world scene2 mall (start 0, 3 seeds); its trials are the suite's.
open-world-table4: $(STAMP)
	$(BIN)/sigframe bench explore examples/open-world/scene2-mall.yaml --out $(OUT)/open-world --starts 1 --trials 3 \
	  --method ours-open-world-sought-beta3 --method ours-open-world-sought --method ours-open-world-sought-beta15 \
	  --workers 2 --title "Table IV (open-world scene2 mall, start 0)" --report $(OUT)/open-world/table4

# One hour simulated on Grand'Place level 1: RSS and wall time per simulated minute (README, "Soak").
soak: $(STAMP)
	$(BIN)/python benchmarks/soak_episode.py --json $(OUT)/soak.json

clean:
	rm -rf $(OUT) .pytest_cache
