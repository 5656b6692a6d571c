cmake_minimum_required(VERSION 3.22)
project(dexelmill VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DEXELMILL_WERROR "Treat warnings as errors" OFF)
option(DEXELMILL_TESTS "Build the tests" ON)
option(DEXELMILL_BENCH "Build the benchmarks" ON)

option(DEXELMILL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEXELMILL_FUZZ "Build the libFuzzer targets (clang only; implies the sanitizers)" OFF)
if(DEXELMILL_SANITIZE OR DEXELMILL_FUZZ)
  # Any finding stops the program (no recovery), so a test or a fuzz run fails on it.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DEXELMILL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DEXELMILL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

set(DEXELMILL_WARNINGS -Wall -Wextra -Wpedantic -Wshadow)
if(DEXELMILL_WERROR)
  list(APPEND DEXELMILL_WARNINGS -Werror)
endif()

find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# The real-time core: model, dexel field, force law, structure, simulator. No I/O.
add_library(dexelmill
  src/geometry.cpp
  src/dexel_field.cpp
  src/tool.cpp
  src/structure.cpp
  src/model.cpp
  src/simulator.cpp
  src/parallel_dexels.cpp
  src/dexel_grid_sweep.cpp
  src/process.cpp
  src/dexel_grid.cpp
  src/height_field.cpp
  src/outline.cpp
  src/chatter_monitor.cpp
  src/control.cpp
  src/engagement.cpp
  src/keys.cpp
)
target_include_directories(dexelmill PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill PRIVATE ${DEXELMILL_WARNINGS})
# The core never reads errno: without it, a square root is one instruction rather than one plus a
# test and a branch to the library for negative arguments. Results are unchanged (IEEE sqrt).
target_compile_options(dexelmill PRIVATE -fno-math-errno)
# It links nothing but Eigen: the set-up's messages are formatted by src/text.hpp.
target_link_libraries(dexelmill PUBLIC Eigen3::Eigen)

# Configuration: the scenario reader (TOML), the programmes (paths) and the G-code import
# (LinuxCNC's interpreter) - everything that turns files into a Model and its inputs.
add_library(dexelmill_config
  src/config/scenario.cpp
  src/config/path.cpp
  src/config/gcode.cpp
)
target_include_directories(dexelmill_config PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill_config PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_config PUBLIC dexelmill PRIVATE tomlplusplus::tomlplusplus fmt::fmt)

# The frequency-domain stability solvers (zoa, sdm) and the chatter control's stability table, on
# a StabilityProblem: the core and nothing of the configuration (the CNC adapters link it).
add_library(dexelmill_stability src/analysis/stability.cpp src/analysis/sdm.cpp src/analysis/engagement_tables.cpp)
target_include_directories(dexelmill_stability PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill_stability PRIVATE ${DEXELMILL_WARNINGS})
# sdm's split form sums the modes' displacements in its vectorised loops (`omp simd reduction`,
# no OpenMP runtime): a fixed order for one build, like any other loop.
set_source_files_properties(src/analysis/sdm.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)
target_link_libraries(dexelmill_stability PUBLIC dexelmill PRIVATE fmt::fmt Threads::Threads)

# Offline analysis: runs and their summaries and files, the chatter criterion, the time-domain
# lobes, replay.
add_library(dexelmill_analysis
  src/analysis/run.cpp
  src/analysis/chatter.cpp
  src/analysis/lobes.cpp
  src/analysis/replay.cpp
  src/analysis/output.cpp
)
target_include_directories(dexelmill_analysis PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill_analysis PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_analysis PUBLIC dexelmill dexelmill_config dexelmill_stability tomlplusplus::tomlplusplus fmt::fmt
  nlohmann_json::nlohmann_json Threads::Threads)

# Validation against the paper, closed forms and independent references: analytic forces, error
# metrics, the validate commands' cases, the real-time benchmark (bench rtf) and its baseline.
add_library(dexelmill_validation
  src/validation/exact.cpp
  src/validation/error_metrics.cpp
  src/validation/static_validation.cpp
  src/validation/dynamic_validation.cpp
  src/validation/path_validation.cpp
  src/validation/tool_validation.cpp
  src/validation/validation_cases.cpp
  src/validation/baseline.cpp
  src/validation/realtime.cpp
  src/validation/control_validation.cpp
)
target_include_directories(dexelmill_validation PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill_validation PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_validation PUBLIC dexelmill_analysis PRIVATE fmt::fmt nlohmann_json::nlohmann_json
  Threads::Threads)

# The C interface for adapters (LinuxCNC HAL component, FMU).
add_library(dexelmill_c STATIC src/c_api.cpp)
target_compile_options(dexelmill_c PRIVATE ${DEXELMILL_WARNINGS})
# The scenario reader and the stability table: no offline analysis, no validation.
target_link_libraries(dexelmill_c PUBLIC dexelmill_config dexelmill_stability PRIVATE fmt::fmt)

add_executable(dexelmill_cli
  apps/dexelmill/main.cpp
  apps/dexelmill/common.cpp
  apps/dexelmill/cmd_run.cpp
  apps/dexelmill/cmd_validate.cpp
  apps/dexelmill/cmd_lobes.cpp
  apps/dexelmill/cmd_realtime.cpp
  apps/dexelmill/cmd_replay.cpp
  apps/dexelmill/cmd_keys.cpp
  apps/dexelmill/cmd_study.cpp
)
set_target_properties(dexelmill_cli PROPERTIES OUTPUT_NAME dexelmill)

target_compile_options(dexelmill_cli PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_cli PRIVATE dexelmill_validation CLI11::CLI11)

# The data the program reads beside itself (apps/dexelmill/common.hpp, data_dir()):
# <bin>/../share/dexelmill. In the build tree, links into the checkout; `cmake --install` copies.
set(DEXELMILL_SHARE ${CMAKE_BINARY_DIR}/share/dexelmill)
file(MAKE_DIRECTORY ${DEXELMILL_SHARE}/adapters)
foreach(d tools scripts examples adapters/linuxcnc)
  file(REMOVE ${DEXELMILL_SHARE}/${d})
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${d} ${DEXELMILL_SHARE}/${d} SYMBOLIC)
endforeach()
install(TARGETS dexelmill_cli RUNTIME DESTINATION bin)
install(DIRECTORY tools/ DESTINATION share/dexelmill/tools)
install(PROGRAMS scripts/dexelmill-hil DESTINATION share/dexelmill/scripts)
install(DIRECTORY examples/ DESTINATION share/dexelmill/examples)
install(DIRECTORY adapters/linuxcnc/ DESTINATION share/dexelmill/adapters/linuxcnc)

# The numbered C++ examples (examples/cpp/): build/bin/example_01_table2, ...
add_executable(example_01_table2 examples/cpp/01_table2.cpp)
target_compile_options(example_01_table2 PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(example_01_table2 PRIVATE dexelmill_analysis)

# The LinuxCNC HAL component (realtime module for rtapi_app, uspace), when LinuxCNC's development
# files are installed: build/lib/dexelmill.so.
find_program(HALCOMPILE halcompile)
if(HALCOMPILE AND EXISTS /usr/include/linuxcnc/hal.h AND NOT DEXELMILL_SANITIZE AND NOT DEXELMILL_FUZZ)
  set(HAL_DIR ${CMAKE_BINARY_DIR}/hal)
  add_custom_command(OUTPUT ${HAL_DIR}/dexelmill.c
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HAL_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/adapters/linuxcnc/dexelmill.comp ${HAL_DIR}/dexelmill.comp
    COMMAND ${HALCOMPILE} --preprocess ${HAL_DIR}/dexelmill.comp
    DEPENDS ${CMAKE_SOURCE_DIR}/adapters/linuxcnc/dexelmill.comp
    COMMENT "halcompile --preprocess dexelmill.comp")
  add_library(dexelmill_hal MODULE ${HAL_DIR}/dexelmill.c)
  set_target_properties(dexelmill_hal PROPERTIES OUTPUT_NAME dexelmill PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib LINKER_LANGUAGE CXX)
  # The flags of LinuxCNC's Makefile.modinc for uspace modules (halcompile --print-modinc).
  target_compile_options(dexelmill_hal PRIVATE -Os -DUSPACE -fno-fast-math -mieee-fp
    -fno-unsafe-math-optimizations -DRTAPI -D_GNU_SOURCE -Drealtime -D__MODULE__ -DSIM
    -fno-builtin-sin -fno-builtin-cos -fno-builtin-sincos -Wno-unused-parameter -Wno-unused-variable)
  target_include_directories(dexelmill_hal PRIVATE /usr/include/linuxcnc ${HAL_DIR})
  target_link_libraries(dexelmill_hal PRIVATE dexelmill_c)
  target_link_options(dexelmill_hal PRIVATE -Wl,-Bsymbolic -Wl,--exclude-libs,ALL)
  set(DEXELMILL_HAVE_LINUXCNC ON)
  message(STATUS "LinuxCNC found: building the HAL component build/lib/dexelmill.so")
  # <prefix>/lib/dexelmill.so: the HIL runner finds <prefix>/bin/dexelmill from it.
  install(FILES ${CMAKE_BINARY_DIR}/lib/dexelmill.so DESTINATION lib)
else()
  message(STATUS "LinuxCNC development files not found: no HAL component")
endif()

# The Python module dexelmill (pybind11 from Debian), for Debian's /usr/bin/python3 (the first python3
# on PATH may be another build that does not see Debian's packages): build/python/dexelmill.
if(NOT DEXELMILL_SANITIZE AND NOT DEXELMILL_FUZZ)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    pybind11_add_module(dexelmill_python NO_EXTRAS python/core.cpp)
    set_target_properties(dexelmill_python PROPERTIES OUTPUT_NAME _core
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/dexelmill)
    target_compile_options(dexelmill_python PRIVATE ${DEXELMILL_WARNINGS})
    target_link_libraries(dexelmill_python PRIVATE dexelmill_analysis)
    # The package's Python files beside the module, at every build (they change without it).
    file(GLOB DEXELMILL_PY_FILES ${CMAKE_SOURCE_DIR}/python/dexelmill/*.py ${CMAKE_SOURCE_DIR}/python/dexelmill/*.pyi
      ${CMAKE_SOURCE_DIR}/python/dexelmill/py.typed)
    add_custom_target(dexelmill_python_files ALL
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/python/dexelmill
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${DEXELMILL_PY_FILES} ${CMAKE_BINARY_DIR}/python/dexelmill/
      DEPENDS dexelmill_python)
    set(DEXELMILL_HAVE_PYTHON ON)
    # Installed beside the data, for `dexelmill study` (pip install --no-build-isolation . puts it
    # where Python finds it on its own).
    install(DIRECTORY ${CMAKE_BINARY_DIR}/python/dexelmill DESTINATION share/dexelmill/python
      PATTERN "__pycache__" EXCLUDE)
    message(STATUS "pybind11 found: building the Python module build/python/dexelmill")
  else()
    message(STATUS "pybind11 not found: no Python module")
  endif()
endif()

# The FMUs (FMI 2.0 and 3.0 co-simulation): build/fmu/dexelmill-fmi2.fmu and dexelmill-fmi3.fmu
# (`make fmu`; also built by `make`). Self-contained binaries: fmt and toml++ header-only, libstdc++
# linked in, only the fmi2* / fmi3* functions exported. scripts/fmu.sh packs them with their
# sources/ (everything a C++ compiler needs to rebuild the binary), resources/ and documentation/.
if(NOT DEXELMILL_SANITIZE AND NOT DEXELMILL_FUZZ)
  set(DEXELMILL_FMU_SOURCES
    src/geometry.cpp src/dexel_field.cpp src/tool.cpp src/structure.cpp src/model.cpp src/simulator.cpp
    src/parallel_dexels.cpp src/dexel_grid_sweep.cpp src/process.cpp src/control.cpp src/engagement.cpp src/dexel_grid.cpp src/height_field.cpp src/outline.cpp src/chatter_monitor.cpp
    src/keys.cpp src/config/path.cpp src/config/scenario.cpp src/config/gcode.cpp adapters/fmu/fmu.cpp)
  set(DEXELMILL_FMU_FLAGS -fvisibility=hidden -fvisibility-inlines-hidden -fno-math-errno)
  add_library(dexelmill_fmu_core OBJECT ${DEXELMILL_FMU_SOURCES} adapters/fmu/model_description.cpp)
  target_include_directories(dexelmill_fmu_core PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/adapters/fmu
    ${EIGEN3_INCLUDE_DIR})
  target_compile_definitions(dexelmill_fmu_core PRIVATE FMT_HEADER_ONLY)
  target_compile_options(dexelmill_fmu_core PRIVATE ${DEXELMILL_WARNINGS} ${DEXELMILL_FMU_FLAGS})
  foreach(v 2 3)
    add_library(dexelmill_fmi${v} MODULE adapters/fmu/fmi${v}.cpp $<TARGET_OBJECTS:dexelmill_fmu_core>)
    target_include_directories(dexelmill_fmi${v} PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/adapters/fmu)
    target_compile_definitions(dexelmill_fmi${v} PRIVATE FMT_HEADER_ONLY)
    target_compile_options(dexelmill_fmi${v} PRIVATE ${DEXELMILL_WARNINGS} ${DEXELMILL_FMU_FLAGS})
    target_link_options(dexelmill_fmi${v} PRIVATE -static-libstdc++ -static-libgcc -Wl,--no-undefined
      -Wl,--version-script=${CMAKE_SOURCE_DIR}/adapters/fmu/exports.map)
    set_target_properties(dexelmill_fmi${v} PROPERTIES OUTPUT_NAME dexelmill PREFIX ""
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fmu/binaries-fmi${v})
  endforeach()
  add_executable(dexelmill_fmu_describe adapters/fmu/describe.cpp $<TARGET_OBJECTS:dexelmill_fmu_core>)
  target_include_directories(dexelmill_fmu_describe PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/adapters/fmu)
  target_compile_definitions(dexelmill_fmu_describe PRIVATE FMT_HEADER_ONLY)
  target_compile_options(dexelmill_fmu_describe PRIVATE ${DEXELMILL_WARNINGS})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi2.fmu ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi3.fmu
    COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/fmu.sh ${CMAKE_BINARY_DIR} ${DEXELMILL_FMU_SOURCES}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    DEPENDS dexelmill_fmi2 dexelmill_fmi3 dexelmill_fmu_describe ${CMAKE_SOURCE_DIR}/scripts/fmu.sh
            ${CMAKE_SOURCE_DIR}/scripts/fmu_documentation.py
    COMMENT "Packing build/fmu/dexelmill-fmi2.fmu and dexelmill-fmi3.fmu")
  add_custom_target(fmu ALL DEPENDS ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi2.fmu ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi3.fmu)
  set(DEXELMILL_HAVE_FMU ON)
  install(FILES ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi2.fmu ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi3.fmu
    DESTINATION share/dexelmill/fmu)
endif()

if(DEXELMILL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEXELMILL_BENCH)
  add_subdirectory(bench)
endif()
if(DEXELMILL_FUZZ)
  add_subdirectory(fuzz)
endif()
