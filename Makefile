# scan2grasp: `make run` runs the default experiment, `make test` the test suite, `make bench` the benchmarks.
# `make test SANITIZE=address,undefined`: the suite built with clang, ASan+UBSan (fatal) and
# libFuzzer's coverage instrumentation in its own dir; that one build also holds the fuzz targets
# (`make fuzz`). README: "Sanitizers and fuzzing".
# ccache (CMakeLists.txt) keys on paths relative to the checkout, so a fresh clone anywhere reuses the
# objects an earlier one compiled; room for the three build dirs (build, build-release, build-sanitize).
export CCACHE_BASEDIR ?= $(CURDIR)
export CCACHE_NOHASHDIR ?= 1
export CCACHE_MAXSIZE ?= 20G
SANITIZE ?=
SANITIZE_DIR ?= build-sanitize
BUILD_DIR ?= $(if $(SANITIZE),$(SANITIZE_DIR),build)
RELEASE_DIR ?= build-release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
# Extra ctest arguments, e.g. CTEST_FLAGS='-R ^core_'.
CTEST_FLAGS ?=
# SANITIZE_PART=fast: the part of the sanitizer suite that CI runs (README "Sanitizers and fuzzing"):
# the core_, sim_, scenes_, grasp_ and modeling_ tests and the fuzz corpus replays, but the modeling
# tests that take over a minute each under ASan here (measured 2026-12-25).
SANITIZE_PART ?=
SANITIZE_FAST_TESTS := -R '^(core_|sim_|Sim|scenes_|grasp_|fuzz_)|modeling_' \
  -E 'IssueSixGoals|UnorganizedCopiesAreModeledToo|EveryRealScanIsModeledWithoutUp|MosdSegmentsAgainstTheirLabels|modeling_Lathes\.|CornerPipesPiecesJoin|modeling_SupervisedRealScans'
ifeq ($(SANITIZE_PART),fast)
CTEST_FLAGS += $(SANITIZE_FAST_TESTS)
endif
ifneq ($(SANITIZE),)
CMAKE_FLAGS += -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DS2G_SANITIZE=$(SANITIZE) \
  -DS2G_FUZZ=ON -DS2G_BUILD_BENCH=OFF
endif

.PHONY: deps build run test bench release clean fuzz

deps:
	@bash scripts/install-deps.sh

$(BUILD_DIR)/build.ninja: | deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_FLAGS)

build: deps $(BUILD_DIR)/build.ninja
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) $(CTEST_FLAGS)

# Every fuzz target for FUZZ_SECONDS each (CI: 20), from the sanitizer build; findings and new inputs
# under $(SANITIZE_DIR)/fuzz-out/ (tests/fuzz/run.sh).
FUZZ_SECONDS ?= 300
# libFuzzer's -seed: 0 draws a new one each run; CI's is 1.
FUZZ_SEED ?= 0
# libFuzzer's -runs, inputs per target (empty: FUZZ_SECONDS alone ends a run); CI's is 20000.
FUZZ_RUNS ?=
fuzz:
	$(MAKE) build SANITIZE=address,undefined
	FUZZ_SEED=$(FUZZ_SEED) FUZZ_RUNS=$(FUZZ_RUNS) bash tests/fuzz/run.sh $(SANITIZE_DIR) $(FUZZ_SECONDS)

$(RELEASE_DIR)/build.ninja: | deps
	cmake -S . -B $(RELEASE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release -DS2G_BUILD_TESTS=OFF -DS2G_BUILD_BENCH=OFF $(CMAKE_FLAGS)

release: deps $(RELEASE_DIR)/build.ninja
	cmake --build $(RELEASE_DIR) -j $(JOBS) --target s2g

run: release
	$(RELEASE_DIR)/s2g run -o out

bench: deps $(RELEASE_DIR)/build.ninja
	cmake -S . -B $(RELEASE_DIR) -DS2G_BUILD_BENCH=ON
	cmake --build $(RELEASE_DIR) -j $(JOBS) --target s2g_bench s2g
	$(RELEASE_DIR)/bench/s2g_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	$(RELEASE_DIR)/s2g bench scan sphere160k tabletop/mixed
	$(RELEASE_DIR)/s2g bench fit-cylinder
	$(RELEASE_DIR)/s2g bench grasp
	$(RELEASE_DIR)/s2g bench grasp $(wildcard ../shared/data/ycb/tomato_soup_can.obj)
	$(RELEASE_DIR)/s2g bench grasp-transfer tabletop/mixed --seeds 3
	$(RELEASE_DIR)/s2g bench chamfer $(wildcard ../shared/data/ycb/tomato_soup_can.obj)
	$(RELEASE_DIR)/s2g bench sweep --trials 100
	$(RELEASE_DIR)/s2g bench sweep --trials 1000 --sensor sr4000
	$(RELEASE_DIR)/s2g bench model-scale

clean:
	rm -rf $(BUILD_DIR) $(RELEASE_DIR) $(SANITIZE_DIR)
