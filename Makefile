# handeye_ata: the two commands of the README, and their parts.
#   make demo   install system packages, build the private workspace .ws/, run the demo
#   make test   install, build, run every test; exits non-zero when any test fails
#   make test-fast  the unit tests only, one gtest binary per layer (LAYER=core|solvers|pipeline|io|detection|ros|bench
#               for one), without the tools, the fuzzing, the rostests and the Python tests
#   make demo-auto  the simulated ECM driven through the next-best poses by auto_collect
#   make bench  (see docs/benchmarks.md); make bench-guided: guided vs random vs easy_handeye's poses;
#               make bench-guided-node: the same through the live node, on an arm simulated only there;
#               make bench-mistakes: setup mistakes named or refused
#   make bench-detection  the detector node's time per stereo pair and its pose errors (docs/detection.md)
#   make bench-time-offset  the camera-robot time offset on simulated bags (docs/benchmarks.md)
#   make screenshot  the rviz (docs/simulation.md) and rqt_handeye (README) screenshots from the demo (after make demo)
#   make bench-scale time and memory against the number of samples; make fuzz  a long fuzzing campaign
#   make lint   flake8 on the Python (settings in .flake8), clang-format on the C++ (.clang-format) and the functions'
#               length and cyclomatic complexity (scripts/check_complexity, allow list .complexity-allow);
#               make lint-python, make lint-cpp and make lint-complexity are its parts; make format rewrites the C++
SHELL := /bin/bash
# Debian's python3 (where rospy lives) must win over any other python3 on PATH.
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
ROOT := $(abspath .)
WS := $(ROOT)/.ws
JOBS ?= 2
# ccache (scripts/install_deps.sh installs it) keeps every object compiled: a clean clone, or a change of one file,
# recompiles only what changed. CCACHE_BASEDIR makes the paths of this checkout relative, so the objects of one clone
# serve another. CCACHE=0 builds without it. Read when a workspace is first configured (.ws/build is new).
CCACHE ?= 1
ifeq ($(CCACHE),1)
export CMAKE_CXX_COMPILER_LAUNCHER := ccache
export CMAKE_C_COMPILER_LAUNCHER := ccache
export CCACHE_BASEDIR := $(ROOT)
endif
CATKIN_ARGS := -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON

.PHONY: all deps link-src build test test-fast lint-complexity demo demo-auto bench-guided bench-guided-node bench bench-mistakes bench-node bench-images bench-detection bench-scale \
  bench-time-offset fuzz screenshot lint lint-python lint-cpp format clean

all: build

deps:
	@$(ROOT)/scripts/install_deps.sh

# The workspace's copy of the package is a folder of links to the repository's top-level entries (all but
# .ws and .git), not a link to the repository: that would put .ws inside its own source tree, and rospack,
# rosrun and roslaunch would crawl the loop and see every executable several times.
link-src:
	@if [ -L $(WS)/src/handeye_ata ]; then rm $(WS)/src/handeye_ata; fi
	@mkdir -p $(WS)/src/handeye_ata
	@find $(WS)/src/handeye_ata -mindepth 1 -maxdepth 1 -type l -delete
	@for f in $(ROOT)/*; do ln -s "$$f" $(WS)/src/handeye_ata/; done
	@# catkin snapshots the tests' environment (build/catkin_generated/setup_cached.sh) when it configures, with
	@# only the devel folders that exist then: the generated Python messages' folder must exist before the first
	@# configure, or the rostests cannot import them.
	@mkdir -p $(WS)/devel/lib/python3/dist-packages

build: deps link-src
	cd $(WS) && catkin_make $(CATKIN_ARGS) -j$(JOBS)

# catkin_make run_tests exits 0 even when tests fail: build everything and the tests in one catkin_make (one
# configure, one make schedule), then gate on ctest (JOBS tests at once) and catkin_test_results.
test: deps link-src
	cd $(WS) && catkin_make $(CATKIN_ARGS) -j$(JOBS) all tests
	rm -rf $(WS)/build/test_results/handeye_ata
	cd $(WS)/build && ctest -j$(JOBS) --output-on-failure
	cd $(WS) && catkin_test_results build/test_results

# The unit tests of one layer (LAYER=...) or of every layer: builds only their binaries (and the libraries they
# link), then runs them.
UNIT_LAYERS := core solvers pipeline io detection ros bench
LAYER ?=
test-fast: deps link-src
	@if [ -n "$(LAYER)" ] && ! echo " $(UNIT_LAYERS) " | grep -q " $(LAYER) "; then \
	  echo "make test-fast: LAYER must be one of: $(UNIT_LAYERS)"; exit 2; fi
	cd $(WS) && catkin_make $(CATKIN_ARGS) -j$(JOBS) $(addprefix unit_,$(or $(LAYER),$(UNIT_LAYERS)))
	@status=0; for layer in $(or $(LAYER),$(UNIT_LAYERS)); do \
	  echo "== unit_$$layer"; $(WS)/devel/lib/handeye_ata/unit_$$layer --gtest_brief=1 || status=1; done; exit $$status

demo: build
	$(ROOT)/scripts/demo.sh

# Guided, automatic collection on the simulated ECM: auto_collect drives the arm through the next-best poses.
demo-auto: build
	source $(WS)/devel/setup.bash && $(ROOT)/scripts/handeye_demo_auto --out-dir $(WS)/demo_auto

# Guided against random poses and easy_handeye's pattern on the simulated ECM (docs/benchmarks.md, a measurement).
GUIDED_ARGS ?=
# GUIDED_ERRORS=systematic: a fixed workspace of 500 poses, each visit of a pose repeating its first visit's errors
# (50 seeds, 20 poses); iid (the default): fresh candidates and fresh errors at every pose.
GUIDED_ERRORS ?= iid
GUIDED_PROFILE_ARGS_iid :=
GUIDED_PROFILE_ARGS_systematic := --workspace-poses 500 --systematic --seeds 50 --max-poses 20
GUIDED_OUT_iid = $(BENCH_OUT)
GUIDED_OUT_systematic = $(BENCH_OUT)/guided_systematic
bench-guided: build
	@if [ -z "$(filter $(GUIDED_ERRORS),iid systematic)" ]; then \
	  echo "make bench-guided: GUIDED_ERRORS must be iid or systematic"; exit 2; fi
	source $(WS)/devel/setup.bash && $(WS)/devel/lib/handeye_ata/handeye_bench_guided --profile $(ROOT)/config/simulation/ecm.yaml \
	  --out-dir $(GUIDED_OUT_$(GUIDED_ERRORS)) $(GUIDED_PROFILE_ARGS_$(GUIDED_ERRORS)) $(GUIDED_ARGS)
	gzip -f $(GUIDED_OUT_$(GUIDED_ERRORS))/guided_trials.csv
	/usr/bin/python3 $(ROOT)/scripts/plot_guided.py $(GUIDED_OUT_$(GUIDED_ERRORS))

# Benchmarks are measurements, not tests: not part of `make test` (docs/benchmarks.md).
#   make bench                       the full run (100 trials per point) into docs/benchmarks/
#   make bench BENCH_ARGS=--fast     a quick run for iterations
#   make bench DATASETS=/path        with the real data sets in /path (docs/benchmarks.md says where each comes
#                                    from); without DATASETS the real-data section is skipped with a message
DATASETS ?=
BENCH_OUT ?= $(ROOT)/docs/benchmarks
BENCH_ARGS ?=
bench: build
	$(WS)/devel/lib/handeye_ata/handeye_bench --out-dir $(BENCH_OUT) $(if $(DATASETS),--datasets $(DATASETS)) $(BENCH_ARGS)
	gzip -f $(BENCH_OUT)/synthetic_trials.csv
	if [ -f $(BENCH_OUT)/real_subsets.csv ]; then gzip -f $(BENCH_OUT)/real_subsets.csv; fi
	/usr/bin/python3 $(ROOT)/scripts/plot_benchmarks.py $(BENCH_OUT)

# Setup mistakes named or refused (README, "When the result is wrong"; docs/benchmarks.md): every mistake on seeded
# sessions of three scenarios, the confusion table; MISTAKES_ARGS for more (--trials N, --seed-offset K).
MISTAKES_ARGS ?=
bench-mistakes: build
	rm -rf $(WS)/bench_mistakes
	$(WS)/devel/lib/handeye_ata/handeye_bench --sections mistakes --out-dir $(WS)/bench_mistakes $(MISTAKES_ARGS)
	cp $(WS)/bench_mistakes/summary.md $(BENCH_OUT)/mistakes_summary.md
	gzip -c $(WS)/bench_mistakes/mistakes_trials.csv > $(BENCH_OUT)/mistakes_trials.csv.gz

# The held-out reprojection error on real images with robot poses, the default against every OpenCV method on
# the same detections (docs/benchmarks.md, "Images"): DATASETS=DIR for DIR/rct_charuco, VISP=DIR for ViSP's
# apps/calibration/hand-eye folder (lagadic/visp), BENCH_IMAGES_ARGS for more (--samples FILE).
VISP ?=
BENCH_IMAGES_ARGS ?=
bench-images: build
	source $(WS)/devel/setup.bash && /usr/bin/python3 $(ROOT)/scripts/bench_images $(if $(DATASETS),--datasets $(DATASETS)) \
	  $(if $(VISP),--visp $(VISP)) --out-dir $(BENCH_OUT)/images $(BENCH_IMAGES_ARGS)

# CPU use of the calibration node while it receives 1 kHz TF (starts and stops its own master).
# Guided collection through the live node on an arm simulated only there (docs/benchmarks.md, "Guided collection").
GUIDED_NODE_ARGS ?= --seeds 10 --max-poses 20
bench-guided-node: build
	source $(WS)/devel/setup.bash && $(ROOT)/scripts/bench_guided_node $(GUIDED_NODE_ARGS) --out $(WS)/guided_node.csv

bench-node: build
	source $(WS)/devel/setup.bash && $(ROOT)/test/ros/bench_tf_cpu.py

# Time and peak memory of handeye_calibrate against the number of samples (docs/tools.md, "Long recordings").
SCALE_SIZES ?= 1000,3000,10000,100000
bench-scale: build
	/usr/bin/python3 $(ROOT)/test/bench_scale.py --bin-dir $(WS)/devel/lib/handeye_ata --sizes $(SCALE_SIZES)

# A longer fuzzing campaign than the one in `make test` (test/fuzz/fuzz_tools.py): FUZZ_CASES per kind.
FUZZ_CASES ?= 2000
FUZZ_SEED ?= 2
fuzz: build
	/usr/bin/python3 $(ROOT)/test/fuzz/fuzz_tools.py --bin-dir $(WS)/devel/lib/handeye_ata --package-dir $(ROOT) \
	  --cases $(FUZZ_CASES) --seed $(FUZZ_SEED) --keep-dir $(WS)/fuzz_failures

# Target detection time per image (docs/detection.md, "Measured accuracy and speed"); a measurement, not a test.
bench-detection: build
	$(WS)/devel/lib/handeye_ata/handeye_bench_detection

# The camera-robot time offset on simulated bags against their truth (docs/benchmarks.md, "Time offset"); a
# measurement, not a test (about 15 min per bag on 2 shared cores). BENCH_TIME_OFFSET_ARGS: e.g. --runs 1:50.
BENCH_TIME_OFFSET_ARGS ?=
bench-time-offset: build
	source $(WS)/devel/setup.bash && /usr/bin/python3 $(ROOT)/scripts/bench_time_offset --compensate --reuse $(BENCH_TIME_OFFSET_ARGS)

# The screenshots of docs/simulation.md and the README from the demo's bag (run `make demo` first): rviz on its result
# (docs/images/rviz_handeye.png) and rqt_handeye on a live session of it (docs/images/rqt_handeye.png).
screenshot: build
	source $(WS)/devel/setup.bash && $(ROOT)/scripts/view_screenshot --bag $(WS)/demo/ecm_session.bag \
	  --calibration-file $(WS)/demo/run/result.yaml --out $(ROOT)/docs/images/rviz_handeye.png
	source $(WS)/devel/setup.bash && $(ROOT)/scripts/rqt_screenshot --bag $(WS)/demo/ecm_session.bag \
	  --out $(ROOT)/docs/images/rqt_handeye.png

# The Python package, every Python script in scripts/ (found by its shebang) and the tests.
lint-python: deps
	cd $(ROOT) && /usr/bin/python3 -m flake8 setup.py src/handeye_ata test $$(grep -l '^#!/usr/bin/python3' scripts/*)

# Every C++ file of the repository (git ls-files: not the workspace, not generated code).
CPP_FILES = $(shell cd $(ROOT) && git ls-files '*.cpp' '*.h')
lint-cpp: deps
	cd $(ROOT) && clang-format --dry-run -Werror $(CPP_FILES)

format: deps
	cd $(ROOT) && clang-format -i $(CPP_FILES)

# lizard (PyPI; Debian does not package it) measures the functions; it lives in a virtual environment of the
# workspace, installed once.
LINT_VENV := $(WS)/lint-venv
LIZARD_VERSION := 1.26.2
$(LINT_VENV)/lizard-$(LIZARD_VERSION):
	rm -rf $(LINT_VENV)
	/usr/bin/python3 -m venv $(LINT_VENV)
	$(LINT_VENV)/bin/pip install --quiet --disable-pip-version-check lizard==$(LIZARD_VERSION)
	touch $@

# No function over about 100 lines or cyclomatic complexity 25 in src/ and scripts/, except the tables of the allow
# list (one row per setting).
lint-complexity: deps $(LINT_VENV)/lizard-$(LIZARD_VERSION)
	cd $(ROOT) && $(LINT_VENV)/bin/python scripts/check_complexity

lint: lint-python lint-cpp lint-complexity

clean:
	rm -rf $(WS)
