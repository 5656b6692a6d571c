# dexelmill: the two commands that do everything on a fresh Debian 12 machine.
#   make demo   set up, build, run the built-in default, write plots to out/demo
#   make test   set up, build, run the whole test suite (CTest)
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DDEXELMILL_WERROR=$(if $(CI),ON,OFF)

.PHONY: all setup configure build demo test bench clean

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

demo: setup build
	bash scripts/demo.sh $(BUILD)/bin/dexelmill out/demo

test: setup build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: setup build
	$(BUILD)/bin/dexelmill_bench --benchmark_min_time=0.2

clean:
	rm -rf $(BUILD) out
