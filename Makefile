# doa-slam: the two set-up commands are `make demo` and `make test`; the rest are helpers.
# CI=true turns warnings into errors.
SHELL := /bin/bash
.DEFAULT_GOAL := help
JOBS ?= $(shell nproc)
WERROR := $(if $(filter true 1 yes,$(CI)),ON,OFF)
STAGE := ./toolchain/stage
FUZZ_SECONDS ?= 12
# ccache: rewrite absolute paths under the checkout so a fresh clone elsewhere reuses the cache.
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := true

.PHONY: help deps demo test test-native test-aarch64 test-fuzz test-board board-budgets test-asan test-tsan \
        fuzz-long soak-long test-board-corridor \
        test-sanitizers test-package build cross bench fuzz format format-check tidy package train clean

help:
	@echo "make demo          install deps, build, run the demo (simulated corridor + office, ATE table)"
	@echo "make test          install deps, build native + aarch64, run every test (native, qemu, fuzz smoke, board)"
	@echo "make cross         install deps, cross-build for the Cortex-A72 (build/aarch64)"
	@echo "make bench         run the benchmarks (native release build)"
	@echo "make board-budgets instruction counts per call on the emulated Cortex-A72 (qemu -icount)"
	@echo "make test-asan     tests under AddressSanitizer + UBSan;  make test-tsan: under ThreadSanitizer"
	@echo "make fuzz          run every fuzzer longer (FUZZ_SECONDS=$(FUZZ_SECONDS) each by default x10)"
	@echo "make fuzz-long     every fuzzer to 10 M executions or 1 h"
	@echo "make soak-long     30 min of driving through doa-slamd under ASan, then TSan (RSS, p99)"
	@echo "make format        clang-format the tree;  make format-check: fail on unformatted files"
	@echo "make tidy          clang-tidy over the native build"
	@echo "make package       .deb for arm64 (cross) and amd64 under build/packages, lintian, install check"
	@echo "make train         retrain the DOA agent with PPO and export nn/models/"

deps:
	@$(STAGE) deps ./toolchain/install-deps

# --- builds -----------------------------------------------------------------------------------
configure-%:
	@cmake --preset $* -DDOA_WERROR=$(WERROR) > build-$*.configure.log 2>&1 || \
	  { cat build-$*.configure.log; rm -f build-$*.configure.log; exit 1; }; rm -f build-$*.configure.log

build-%: configure-%
	@cmake --build --preset $* -j $(JOBS)

build: deps
	@$(STAGE) build-release $(MAKE) --no-print-directory build-release

cross: deps
	@$(STAGE) build-aarch64 $(MAKE) --no-print-directory build-aarch64

# --- the two set-up commands ------------------------------------------------------------------
demo: build
	@$(STAGE) demo ./tools/demo/run-demo build/release

test: deps
	@$(STAGE) format-check $(MAKE) --no-print-directory format-check
	@$(STAGE) build-release $(MAKE) --no-print-directory build-release
	@$(STAGE) test-native $(MAKE) --no-print-directory test-native
	@$(STAGE) build-aarch64 $(MAKE) --no-print-directory build-aarch64
	@$(STAGE) test-aarch64 $(MAKE) --no-print-directory test-aarch64
	@$(STAGE) test-fuzz $(MAKE) --no-print-directory test-fuzz
	@if [ -x tests/board/run-board-test ]; then \
	  $(STAGE) test-board $(MAKE) --no-print-directory test-board; fi
	@$(STAGE) test-package $(MAKE) --no-print-directory test-package
	@./toolchain/test-summary build/release build/aarch64

test-native:
	@rm -rf build/release/test-results
	@ctest --preset release
	@./toolchain/test-summary build/release

test-aarch64:
	@rm -rf build/aarch64/test-results
	@ctest --preset aarch64
	@./toolchain/test-summary build/aarch64

build-fuzz: configure-fuzz
	@cmake --build --preset fuzz -j $(JOBS) --target fuzzers

# Each fuzzer runs for a bounded time on its seed corpus; any crash, hang or sanitizer report fails.
test-fuzz: build-fuzz
	@./toolchain/run-fuzzers build/fuzz $(FUZZ_SECONDS)

fuzz: build-fuzz
	@./toolchain/run-fuzzers build/fuzz $$(( $(FUZZ_SECONDS) * 10 ))

# Every target until 10 M executions or 1 h, whichever comes first (daemon/README.md quotes the
# counts reached).
fuzz-long: build-fuzz
	@./toolchain/run-fuzzers build/fuzz 3600 10000000

# The daemon's soak (tests/soak/soak.py): 30 min of simulated driving through doa-slamd with DOA
# on, under ASan+UBSan, then under TSan; RSS slope, p99 update latency per 5-min window, drops.
soak-long: deps
	@$(MAKE) --no-print-directory configure-asan configure-tsan
	@cmake --build --preset asan -j $(JOBS) --target doa-slamd doa-sim
	@cmake --build --preset tsan -j $(JOBS) --target doa-slamd
	@python3 tests/soak/soak.py --build build/asan --minutes 30 --work build/soak-asan
	@python3 tests/soak/soak.py --build build/tsan --sim-build build/asan --minutes 30 --work build/soak-tsan

# One retry: the emulated board's real time depends on the host's load (late CAN frames shift the
# odometry under every scan: tests/board/README.md "Measured"). The failure that made session 12
# allow three attempts (8 updates instead of 9, yaw ~1 rad off) was a backlog of lidar bytes
# stamped on receipt; the daemon now restores their sample times (drivers/m10p "Backlogs",
# tests/board/README.md "Limits"). Every failure stays in the log.
test-board: build-aarch64 build-release
	@./tests/board/run-board-test || { echo "test-board: attempt 1 FAILED; one retry (the failure above is real: read it)"; \
	  ./tests/board/run-board-test; }

# The HIL stage with the featureless corridor as a second daemon run (issue 22); not yet part of
# make test: on the emulator its comparison misses 0.05 m in about half the runs
# (tests/board/README.md "Measured").
test-board-corridor: build-aarch64 build-release
	@./tests/board/run-board-test --corridor-duration-s 20

# Instruction counts per call on the emulated Cortex-A72 (-icount shift=0): tests/board/README.md.
board-budgets: build-aarch64 build-release
	@./tests/board/run-budgets --scenario eval-office --work build/board-budgets/office
	@./tests/board/run-budgets --scenario eval-corridor-featureless-60m --work build/board-budgets/corridor

test-asan: deps build-asan
	@ctest --preset asan

test-tsan: deps build-tsan
	@ctest --preset tsan

test-sanitizers: test-asan test-tsan

bench: build
	@./toolchain/run-benchmarks build/release

# --- housekeeping -----------------------------------------------------------------------------
SOURCES = $(shell git ls-files '*.h' '*.cc' '*.cpp' '*.hpp')

format:
	@clang-format -i $(SOURCES)

format-check:
	@clang-format --dry-run -Werror $(SOURCES)

tidy: build-release
	@run-clang-tidy -quiet -p build/release $(filter %.cc,$(SOURCES)) > build/tidy.log 2>&1; \
	  status=$$?; grep -E 'warning:|error:' build/tidy.log | sort -u | head -50; exit $$status

# Both .deb (+ -dbgsym .ddeb) under build/packages, each lintian-clean; `make package` then
# installs the arm64 one in a Debian arm64 root (debootstrap'ed once into build/debroot-arm64).
package: deps
	@./toolchain/make-packages
	@./tests/daemon/check-deb-install build/packages/doa-slamd_*_arm64.deb

test-package:
	@./toolchain/make-packages

train: build
	@./nn/train/reproduce-shipped-weights build/release

clean:
	@rm -rf build
