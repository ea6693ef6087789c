# tipcast: `make run` and `make test` are all a new user needs on a fresh Debian 12 machine.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps build run test bench clean test-asan test-tsan asan-configure tsan-configure \
	test-asan-ctest test-tsan-ctest

# Sanitizer builds (docs/development.md): each in its own build dir, -O1 with
# frame pointers, benchmarks off. SAN_TARGETS limits what is built (default: everything),
# SAN_TESTS is passed to ctest (e.g. -R "Core|Cli"). The first error of either sanitizer
# fails the test.
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
SAN_TARGETS ?=
SAN_TESTS ?=
SAN_CMAKE = -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
	-DTIPCAST_BUILD_BENCHMARKS=OFF $(CMAKE_FLAGS)
SAN_BUILD_CMD = cmake --build $(1) -j$(JOBS) $(if $(SAN_TARGETS),--target $(SAN_TARGETS))
ASAN_ENV = ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0:strict_init_order=1 \
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 LSAN_OPTIONS=suppressions=$(CURDIR)/.ci/lsan.supp
TSAN_ENV = TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/.ci/tsan.supp

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(JOBS)

# Until Ctrl-C, on the repeating drive cycle, so that the dashboard has something to show
# whenever it is opened (docs/pipelines.md: --forever, drive).
run: build
	@echo "tipcast: dashboard on http://127.0.0.1:8765/ while it runs; Ctrl-C stops it"
	$(BUILD)/bin/tipcast run pipelines/default.yaml --forever --set args.drive=cycle

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

bench: build
	@for b in $(BUILD)/bin/tipcast_bench*; do echo "== $$b"; $$b --benchmark_min_time=0.5 || exit 1; done

asan-configure: deps
	cmake -S . -B $(ASAN_BUILD) $(SAN_CMAKE) -DTIPCAST_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS=-fno-sanitize-recover=all

test-asan: asan-configure
	$(call SAN_BUILD_CMD,$(ASAN_BUILD))
	@$(MAKE) --no-print-directory test-asan-ctest

test-asan-ctest:
	$(ASAN_ENV) ctest --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS) $(SAN_TESTS)

tsan-configure: deps
	cmake -S . -B $(TSAN_BUILD) $(SAN_CMAKE) -DTIPCAST_SANITIZE=thread

test-tsan: tsan-configure
	$(call SAN_BUILD_CMD,$(TSAN_BUILD))
	@$(MAKE) --no-print-directory test-tsan-ctest

test-tsan-ctest:
	$(TSAN_ENV) ctest --test-dir $(TSAN_BUILD) --output-on-failure -j$(JOBS) $(SAN_TESTS)

# libFuzzer targets (tests/fuzz, docs/development.md, docs/reliability.md): built by clang with ASan +
# UBSan in FUZZ_BUILD. `make fuzz` runs each for FUZZ_SECONDS on its seed corpus and kept
# regressions; new inputs and crash files go under FUZZ_WORK, never into the tree.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_WORK ?= $(FUZZ_BUILD)/fuzz-work
FUZZ_TARGETS ?= pipeline recording frame foxglove serial http
.PHONY: fuzz fuzz-build

fuzz-build: deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DTIPCAST_FUZZ=ON -DTIPCAST_BUILD_TESTS=OFF \
	  -DTIPCAST_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g"
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target tipcast_fuzzers

fuzz: fuzz-build
	bash tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_WORK) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD)
