# dexelmill: the two commands that do everything on a fresh Debian 12 machine.
#   make demo   set up, build, run the built-in default, write plots to out/demo
#   make test   set up, build, run the whole test suite (CTest), then the sanitizer and fuzz jobs
# Every target that builds runs the set-up first (idempotent: a dpkg query when nothing is missing),
# and the build directory is configured again whenever it is incomplete (an earlier configure
# failed or was interrupted) or CMAKE_FLAGS changed, so a failed first attempt heals itself.
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DDEXELMILL_WERROR=$(if $(CI),ON,OFF)
# The sanitizer build (ASan + UBSan, unit tests) and the fuzzers (clang + libFuzzer).
SAN_BUILD  ?= build-asan
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60

.PHONY: all setup configure build fmu demo test test-unit test-sanitize fuzz bench clean

all: build

setup:
	@bash scripts/setup.sh

# configure DIR FLAGS...: unless DIR holds a complete configuration made with exactly FLAGS, throws
# away its CMake cache (what a failed or interrupted configure, or other flags, left there; the
# compiled objects stay) and configures afresh. The flags are remembered only on success.
define configure_dir
	@if [ ! -f $(1)/Makefile ] || [ ! -f $(1)/CMakeCache.txt ] || [ "$$(cat $(1)/.dexelmill-flags 2>/dev/null)" != "$(2)" ]; then \
	  echo "configure: cmake -S . -B $(1) $(2)"; \
	  rm -rf $(1)/.dexelmill-flags $(1)/CMakeCache.txt $(1)/CMakeFiles/CMakeError.log; \
	  cmake -S . -B $(1) $(2) && echo "$(2)" > $(1)/.dexelmill-flags; \
	fi
endef

configure: setup
	$(call configure_dir,$(BUILD),$(CMAKE_FLAGS))

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The FMUs (also built by `build`): build/fmu/dexelmill-fmi2.fmu and dexelmill-fmi3.fmu.
fmu: configure
	cmake --build $(BUILD) -j $(JOBS) --target fmu
	@ls -l $(BUILD)/fmu/*.fmu

demo: build
	bash scripts/demo.sh $(BUILD)/bin/dexelmill out/demo

# The whole suite: CTest (GoogleTest, the CLI end to end, LinuxCNC in the loop), then the unit tests
# under ASan + UBSan and every fuzz target for FUZZ_SECONDS under the sanitizers.
# One after another, also under make -j (each uses all cores itself).
test:
	$(MAKE) test-unit
	$(MAKE) test-sanitize
	$(MAKE) fuzz

test-unit: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-sanitize: setup
	$(call configure_dir,$(SAN_BUILD),-DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 -DDEXELMILL_SANITIZE=ON -DDEXELMILL_BENCH=OFF)
	cmake --build $(SAN_BUILD) -j $(JOBS)
	cd $(SAN_BUILD) && ctest --output-on-failure -j $(JOBS) -LE slow

fuzz: setup
	$(call configure_dir,$(FUZZ_BUILD),-DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDEXELMILL_FUZZ=ON -DDEXELMILL_TESTS=OFF -DDEXELMILL_BENCH=OFF)
	cmake --build $(FUZZ_BUILD) -j $(JOBS)
	bash scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

bench: build
	$(BUILD)/bin/dexelmill_bench --benchmark_min_time=0.2

clean:
	rm -rf $(BUILD) $(SAN_BUILD) $(FUZZ_BUILD) out
