# locoman - the one entry point. `make run` runs the default scenario in
# simulation, `make test` builds and runs the test suite.

# What running a mission needs (`make run`): the compiler, the libraries the
# program links, libjs-three for its viewer page. liblapack-dev and
# libblas-dev: Debian's ipopt.pc links -llapack -lblas, whose link names only
# the -dev packages install (coinor-libipopt-dev pulls the runtime libraries
# only): without them a new machine's `make run` failed at the link
# (tests/make/fresh-machine-timing.sh).
RUN_PACKAGES := g++ make cmake pkg-config libeigen3-dev coinor-libipopt-dev libode-dev \
                libyaml-cpp-dev libalglib-dev libedit-dev libjs-three liblapack-dev libblas-dev
# What testing adds (`make test`, `make bench`, `make experiments`, `make fuzz`):
# GoogleTest and Benchmark, can-utils and user-mode Linux for the vcan tests,
# Python for the experiment claims and the campaign plots, Chromium for the
# viewer test, clang for the fuzz targets, GNU parallel and a single-node Slurm
# (slurm-wlm, munge) for the campaign engines' tests, ccache for rebuilds (the
# build does not need it). `make deps` also installs the MCAP test's reader
# with the machine's npm (deps-npm).
TEST_PACKAGES := libgtest-dev libgmock-dev libbenchmark-dev can-utils user-mode-linux kmod iproute2 \
                 python3 python3-matplotlib python3-yaml chromium clang libclang-rt-14-dev ccache \
                 parallel slurm-wlm munge

JOBS  ?= 2
SAN   ?= 0
ifeq ($(SAN),1)
BUILD := build-san
CMAKE_FLAGS := -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMAN_SANITIZE=ON
else
BUILD := build
CMAKE_FLAGS := -DCMAKE_BUILD_TYPE=Release
endif

RUN_OUT ?= out/run

# Fuzzing (libFuzzer, clang; docs/fuzzing.md). `make fuzz` runs each target
# of the UBSan-only build until FUZZ_RUNS executions (at most FUZZ_SECONDS),
# FUZZ_JOBS at a time, then each target of the ASan + UBSan build for
# FUZZ_ASAN_SECONDS on the corpus that grew (every input of it runs under
# ASan). `make test` runs the ASan build's targets FUZZ_SMOKE_SECONDS each.
# `make test SAN=1` runs the unit and
# integration tests only (no vcan: UML cannot run ASan binaries; no fuzz: the
# fuzz build has its own sanitizers). CTEST_FLAGS="-LE slow" would leave out
# the whole-walk tests (label slow); under ASan they take about 12 s, so they run.
FUZZ_BUILD := build-fuzz
FUZZ_VOLUME_BUILD := build-fuzz-ubsan
FUZZ_RUNS ?= 10000000
FUZZ_SECONDS ?= 7200
FUZZ_ASAN_SECONDS ?= 300
FUZZ_JOBS ?= $(JOBS)
FUZZ_SMOKE_SECONDS ?= 10
CTEST_FLAGS ?=

# ccache speeds up rebuilds where it is installed; the build does not need it.
CCACHE := $(shell command -v ccache 2>/dev/null)
ifneq ($(CCACHE),)
CMAKE_FLAGS += -DCMAKE_CXX_COMPILER_LAUNCHER=$(CCACHE)
endif
# ccache caches files built with a precompiled header only with this sloppiness.
export CCACHE_SLOPPINESS := pch_defines,time_macros,include_file_mtime,include_file_ctime

.PHONY: all deps deps-run deps-npm configure configure-tests build build-tests run test test-unit test-vcan test-slurm bench clean help fuzz fuzz-build fuzz-build-volume fuzz-smoke experiments

all: build

help:
	@echo "make deps       install every Debian package (root) or print the apt-get line; deps-run: only the run's"
	@echo "                (deps also runs deps-npm: npm ci in tests/mcap, the MCAP test's reader @mcap/core)"
	@echo "make            build build/locoman and the libraries it links (nothing else)"
	@echo "make build-tests  build everything: the program, the test programs, the benchmarks"
	@echo "make run        run the default scenario in simulation (writes $(RUN_OUT)/, prints the viewer page)"
	@echo "make test       build and run the test suite, then the vcan tests (SAN=1: ASan+UBSan)"
	@echo "make test-vcan  run the SocketCAN tests on a real kernel vcan (UML fallback)"
	@echo "make test-slurm start a single-node Slurm, run a campaign on it as a job array, stop it (SKIPPED where it cannot)"
	@echo "make bench      build and run build/locoman-bench"
	@echo "make experiments  run the paper's experiments E1-E6, write docs/results.md"
	@echo "make fuzz       build the libFuzzer targets, run each to FUZZ_RUNS ($(FUZZ_RUNS)) executions (UBSan build),"
	@echo "                then FUZZ_ASAN_SECONDS ($(FUZZ_ASAN_SECONDS) s) under ASan + UBSan; report in $(FUZZ_BUILD)/fuzz-report.txt"

# `make deps` installs every package; `make deps-run` only the run's.
deps: PACKAGES = $(RUN_PACKAGES) $(TEST_PACKAGES)
deps-run: PACKAGES = $(RUN_PACKAGES)
deps deps-run:
	@installed=" $$(dpkg-query -W -f='$${db:Status-Abbrev} $${Package}\n' $(PACKAGES) 2>/dev/null \
	  | awk '$$1 == "ii" { printf "%s ", $$2 }') "; missing=""; for p in $(PACKAGES); do \
	  case "$$installed" in *" $$p "*) ;; *) missing="$$missing $$p";; esac; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = "0" ]; then \
	    echo "make deps: installing$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null || exit 1; \
	  else \
	    echo "make deps: missing packages. Run as root:"; \
	    echo "  apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi
	@if [ "$@" = deps ]; then $(MAKE) --no-print-directory deps-npm; fi

# The MCAP test's reader, @mcap/core from the npm registry (tests/mcap/package-lock.json pins it),
# with the machine's node and npm, into tests/mcap/node_modules (not committed). Installed again only
# when the lock file is newer than the installation. Offline it fails here, and the test fails too.
deps-npm:
	@command -v npm >/dev/null || { echo "make deps: installing Debian's nodejs and npm (the MCAP test's reader runs under node)"; \
	  [ "$$(id -u)" = "0" ] && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq nodejs npm >/dev/null || \
	  { echo "make deps: npm (with node) is needed for the MCAP test's reader: install nodejs and npm"; exit 1; }; }
	@[ tests/mcap/node_modules/.package-lock.json -nt tests/mcap/package-lock.json ] || \
	  { echo "make deps: npm ci in tests/mcap (@mcap/core for the MCAP test)"; \
	    npm ci --prefix tests/mcap --no-audit --no-fund --loglevel=error >/dev/null || exit 1; }

# The build folder is configured once (cmake --build re-runs CMake itself when
# a CMakeLists.txt changes). Configuring on every make with other flags (a
# compiler launcher that appeared, say) would change every compile line and
# rebuild the world; tests/make/check-no-rebuild.sh checks that it does not.
configure: deps-run
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) $(CMAKE_FLAGS) >/dev/null

# The tests need GoogleTest and Benchmark: a folder configured by `make run`
# before they were installed is configured once more, with the tests required.
configure-tests: deps
	@grep -qx 'LOCOMAN_TESTS:STRING=ON' $(BUILD)/CMakeCache.txt 2>/dev/null || \
	  cmake -S . -B $(BUILD) $(CMAKE_FLAGS) -DLOCOMAN_TESTS=ON >/dev/null

# `make` and `make run` build the program and the libraries it links, nothing else.
build: configure
	cmake --build $(BUILD) -j$(JOBS) --target locoman

# Everything: the program, the test programs, the benchmarks, the UML shim.
build-tests: configure-tests
	cmake --build $(BUILD) -j$(JOBS)

run: build
	$(BUILD)/locoman run config/missions/default.yaml --out $(RUN_OUT)
	@cat $(RUN_OUT)/summary.json
	@$(BUILD)/locoman view $(RUN_OUT) >/dev/null
	@echo "viewer page: file://$(abspath $(RUN_OUT))/view.html"

test-unit: build-tests
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) $(CTEST_FLAGS)

ifeq ($(SAN),1)
test: test-unit
else
test: test-unit
	$(MAKE) --no-print-directory test-vcan
	$(MAKE) --no-print-directory test-slurm
	$(MAKE) --no-print-directory fuzz-smoke
endif

test-vcan: build-tests
	bash hil/run-vcan-tests.sh $(BUILD)

# The campaign's slurm engine on a real single-node cluster (tests/campaigns/run-slurm-test.sh:
# munged, slurmctld, slurmd started and stopped by it; SKIPPED where Slurm cannot start).
test-slurm: build
	bash tests/campaigns/run-slurm-test.sh $(BUILD)

fuzz-build: deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMAN_FUZZ=ON \
	  $(if $(CCACHE),-DCMAKE_CXX_COMPILER_LAUNCHER=$(CCACHE)) >/dev/null
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target fuzz_all

fuzz-build-volume: deps
	cmake -S . -B $(FUZZ_VOLUME_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMAN_FUZZ=ON \
	  -DLOCOMAN_FUZZ_ASAN=OFF $(if $(CCACHE),-DCMAKE_CXX_COMPILER_LAUNCHER=$(CCACHE)) >/dev/null
	cmake --build $(FUZZ_VOLUME_BUILD) -j$(JOBS) --target fuzz_all

# The report gets the volume pass's lines, then the ASan pass's.
fuzz: fuzz-build fuzz-build-volume
	@echo "== $$(date -u +%FT%TZ) volume pass (UBSan): each target until $(FUZZ_RUNS) executions, at most $(FUZZ_SECONDS) s" \
	  | tee -a $(FUZZ_BUILD)/fuzz-report.txt
	FUZZ_RUNS=$(FUZZ_RUNS) FUZZ_JOBS=$(FUZZ_JOBS) FUZZ_CORPUS=$(FUZZ_BUILD)/corpus \
	  bash tests/fuzz/run-fuzzers.sh $(FUZZ_VOLUME_BUILD) $(FUZZ_SECONDS) $(FUZZ_BUILD)/fuzz-report.txt
	@echo "== $$(date -u +%FT%TZ) ASan pass (ASan + UBSan): each target $(FUZZ_ASAN_SECONDS) s on the grown corpus" \
	  | tee -a $(FUZZ_BUILD)/fuzz-report.txt
	FUZZ_JOBS=$(FUZZ_JOBS) bash tests/fuzz/run-fuzzers.sh $(FUZZ_BUILD) $(FUZZ_ASAN_SECONDS) $(FUZZ_BUILD)/fuzz-report.txt

fuzz-smoke: fuzz-build
	FUZZ_JOBS=$(FUZZ_JOBS) bash tests/fuzz/run-fuzzers.sh $(FUZZ_BUILD) $(FUZZ_SMOKE_SECONDS)

bench: configure-tests
	cmake --build $(BUILD) -j$(JOBS) --target locoman-bench
	$(BUILD)/locoman-bench --benchmark_min_time=0.2

# The paper's experiments E1-E6 (config/missions/experiments/plan.yaml) as
# campaigns (`locoman campaign`, engine ENGINE: local, parallel or slurm, JOBS
# runs at a time); writes docs/results.md and docs/results/*.png.
# The missions' own sensors (realistic) into docs/results.md, then the same with ideal sensors beside it.
ENGINE ?= local
experiments: build deps
	/usr/bin/python3 tests/experiments/run_experiments.py --binary $(BUILD)/locoman --jobs $(JOBS) --engine $(ENGINE)
	/usr/bin/python3 tests/experiments/run_experiments.py --binary $(BUILD)/locoman --jobs $(JOBS) --engine $(ENGINE) \
	  --sensors ideal --out out/experiments-ideal --doc docs/results_ideal.md

clean:
	rm -rf build build-san $(FUZZ_BUILD) $(FUZZ_VOLUME_BUILD) out
