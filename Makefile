# seeplan: `make demo` and `make test` do all set-up themselves.
SHELL  := /bin/bash
# Python writes each module's bytecode the first time any process imports it (the default; some
# environments switch it off, and then every test process compiles every module it imports again)
unexport PYTHONDONTWRITEBYTECODE
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
# mypy's incremental cache lives with the user's other caches (uv's wheels, the model database), so
# a fresh clone re-checks only what changed; a file's content, not its path or age, decides a hit
MYPY_CACHE := $(or $(XDG_CACHE_HOME),$(HOME)/.cache)/seeplan/mypy
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: reach setup system-deps models test demo bench physics scale loop loop-shallow loop-reach experiment clean

setup: system-deps $(STAMP)

# open3d needs libusb-1.0; install it only when it is missing.
system-deps:
	@if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then \
	  echo "installing libusb-1.0-0 (needed by open3d)"; \
	  $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq libusb-1.0-0; \
	fi

# uv installs the package and every extra in seconds (pip takes about a minute); modules are
# compiled when first imported, not all of them up front
$(STAMP): pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	@test -x $(VENV)/bin/uv || $(PY) -m pip install -q uv
	$(VENV)/bin/uv pip install --python $(PY) -q -e '.[vision,test,cluster,ros,viewer,physics,peers]'
	@touch $@

# lint, the architecture's import contracts, then the suite on both cores (work-stealing) with
# mypy beside it (it runs while the test workers start up); both must pass. The output ends on
# what failed: mypy's report, then the failing tests again and one line naming what failed.
test: setup
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/lint-imports
	@$(VENV)/bin/mypy --cache-dir "$(MYPY_CACHE)" > .mypy.out 2>&1 & mypy=$$!; \
	$(PY) -m pytest -n 2 --dist worksteal --durations=15 -rfE $(PYTEST_ARGS) 2>&1 | tee .pytest.out; tests=$${PIPESTATUS[0]}; \
	wait $$mypy; types=$$?; cat .mypy.out; \
	if [ $$tests -ne 0 ]; then echo; sed -n '/short test summary info/,$$p' .pytest.out; fi; \
	rm -f .mypy.out .pytest.out; \
	if [ $$tests -ne 0 ] || [ $$types -ne 0 ]; then \
	  echo "make test FAILED:$$( [ $$tests -ne 0 ] && echo ' the tests (listed above)')$$( [ $$types -ne 0 ] && echo ' mypy (its report above)')"; \
	  exit 1; fi

# the recognition model database is part of the set-up (cached; fast when built)
models: setup
	@$(VENV)/bin/seeplan models build

demo: models
	$(VENV)/bin/seeplan demo
	@echo "seeplan is installed in .venv/bin: '. .venv/bin/activate' puts it on your PATH"

# the paper's Table 1 in full: 5 runs per cell, a 2000 s timeout, rendered scenes and real
# recognition, under the paper's stability rule (resumable); docs/experiment/
experiment: models
	$(VENV)/bin/seeplan experiment --out docs/experiment --runs 5 --timeout 2000

# the full scale study: clingo against Fast Downward and SymK, shallow and deep task families
# (2 workers, about 1-2 hours)
scale: setup
	$(VENV)/bin/seeplan scale --reach rule --out docs/scale --workers 2

# the robot's loop under faults on every task family (shallow, towers, two towers, a crowded
# tower, rearrangements) drawn in turn: 200 episodes per fault level, closed and open loop, in
# MuJoCo with rendered looks (about 2 hours on 2 cores; resumes docs/loop-families/);
# loop-shallow: the shallow tasks only, under both relations (about an hour; docs/loop/);
# loop-reach: every move carried out by the hand under the measured reach, no faults and the middle
# level, 30 episodes per cell (about 10 minutes; docs/loop-reach/), then the heavy level, 200
# episodes (about an hour; docs/loop-reach-heavy/)
loop: models
	$(VENV)/bin/seeplan run --episodes 200 --relations physics --reach rule --out docs/loop-families

loop-reach: models
	$(VENV)/bin/seeplan run --episodes 30 --fault-levels "none;recognition=0.05,placement=5,knock=1" \
		--relations physics --reach physics --out docs/loop-reach
	$(VENV)/bin/seeplan run --episodes 200 --fault-levels "recognition=0.2,placement=8,knock=2,drop=0.1" \
		--relations physics --reach physics --out docs/loop-reach-heavy

loop-shallow: models
	$(VENV)/bin/seeplan run --episodes 200 --tasks shallow --out docs/loop

bench: setup
	$(PY) benchmarks/bench_planner.py
	$(PY) benchmarks/bench_render.py
	$(PY) benchmarks/bench_perception.py
	$(PY) benchmarks/bench_recognition.py
	$(PY) benchmarks/bench_strategies.py --latency 0 --latency 0.5
	$(PY) benchmarks/bench_int.py
	$(PY) benchmarks/bench_depth.py --anytime
	$(PY) benchmarks/bench_replans.py
	$(VENV)/bin/seeplan physics table --out docs/physics
	$(PY) benchmarks/bench_physics.py

# the stability relation measured in MuJoCo (576 pairs x 20 trials; shipped for the packaged
# catalogue, so --force re-measures it), what each stack carries (411 stacks x loads 1-4 x 20
# towers, about 25 minutes), then the study: shortest plans under the rule and under the
# relation, replayed with placement error (323 instances, towers included); docs/physics/
physics: setup
	$(VENV)/bin/seeplan physics table --force --out docs/physics
	$(VENV)/bin/seeplan physics towers --out docs/physics
	$(VENV)/bin/seeplan physics study --side stability --out docs/physics
	$(PY) benchmarks/bench_physics.py

# the reach relation measured with the hand in MuJoCo (24 x 24 parts x 10 sides x 5 levels, axial and diagonal
# approaches, x 10 trials, about 13 minutes on 2 cores; shipped for the packaged catalogue), then the
# physics study's reach side (the relation against the rule; plans carried out by the hand on the
# paper's instances and the shallow and deep families) and the benchmark (planning time physics/rule)
reach: setup
	$(VENV)/bin/seeplan physics reach --out docs/reach
	$(VENV)/bin/seeplan physics study --side reach --out docs/reach
	$(PY) benchmarks/bench_reach.py

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
