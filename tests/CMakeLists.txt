find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(dexelmill_tests
  geometry_test.cpp
  dexel_field_test.cpp
  force_law_test.cpp
  simulator_test.cpp
  scenario_test.cpp
  keys_test.cpp
  chatter_test.cpp
  static_validation_test.cpp
  cli_test.cpp
  structure_test.cpp
  lobes_test.cpp
  realtime_test.cpp
  reliability_test.cpp
  path_test.cpp
  general_test.cpp
  tool_test.cpp
  state_test.cpp
  control_test.cpp
  process_test.cpp
)
target_compile_options(dexelmill_tests PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_tests PRIVATE dexelmill_validation GTest::gtest GTest::gtest_main)
target_compile_definitions(dexelmill_tests PRIVATE
  DEXELMILL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  DEXELMILL_CLI="$<TARGET_FILE:dexelmill_cli>"
  DEXELMILL_EXAMPLES="${CMAKE_SOURCE_DIR}/examples")
add_dependencies(dexelmill_tests dexelmill_cli)
gtest_discover_tests(dexelmill_tests DISCOVERY_TIMEOUT 60)

# A binary of its own: it replaces the global allocation functions.
add_executable(dexelmill_alloc_tests alloc_test.cpp ${CMAKE_SOURCE_DIR}/adapters/fmu/fmu.cpp)
target_include_directories(dexelmill_alloc_tests PRIVATE ${CMAKE_SOURCE_DIR}/adapters/fmu)
# The replaced operator new/delete are malloc/free by design; g++ 12 sees through them once the
# FMU's headers are included and warns about the (correct) pairing.
target_compile_options(dexelmill_alloc_tests PRIVATE ${DEXELMILL_WARNINGS} -Wno-mismatched-new-delete)
target_link_libraries(dexelmill_alloc_tests PRIVATE dexelmill_c dexelmill_validation GTest::gtest GTest::gtest_main)
target_compile_definitions(dexelmill_alloc_tests PRIVATE DEXELMILL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(dexelmill_alloc_tests DISCOVERY_TIMEOUT 60)

# The adapters' promises beyond their importers: the FMU's result/flags descriptions from the code's
# tables, the C API's automatic substeps within a tooth pitch and its stability table beside the loop.
add_executable(dexelmill_adapters_tests adapters_test.cpp ${CMAKE_SOURCE_DIR}/adapters/fmu/fmu.cpp
  ${CMAKE_SOURCE_DIR}/adapters/fmu/model_description.cpp)
target_include_directories(dexelmill_adapters_tests PRIVATE ${CMAKE_SOURCE_DIR}/adapters/fmu)
target_compile_options(dexelmill_adapters_tests PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_adapters_tests PRIVATE dexelmill_c dexelmill_validation GTest::gtest GTest::gtest_main)
target_compile_definitions(dexelmill_adapters_tests PRIVATE DEXELMILL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(dexelmill_adapters_tests DISCOVERY_TIMEOUT 60)

# Hardware-in-the-loop with LinuxCNC: needs the HAL component and root (the module is linked into
# LinuxCNC's module directory). One test process runs the cases one after another: one LinuxCNC per
# machine at a time.
if(DEXELMILL_HAVE_LINUXCNC)
  add_test(NAME hil.linuxcnc COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/hil_test.py ${CMAKE_BINARY_DIR})
  set_tests_properties(hil.linuxcnc PROPERTIES TIMEOUT 600 RESOURCE_LOCK linuxcnc)
endif()

# `cmake --install` into a prefix of its own: the installed program runs outside the checkout (its
# validations, plots and programmes from <prefix>/share/dexelmill) and holds no path of it. Not
# for the sanitizer build, which is no install (its instrumentation records the source files).
if(NOT DEXELMILL_SANITIZE)
  add_test(NAME install.outside_the_checkout COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install_test.sh
    ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(install.outside_the_checkout PROPERTIES TIMEOUT 300)
endif()

# The C++ example gives the paper's Table 2 force: Fx = -300 N at a = 10 mm (Fig. 13), within 1 %.
# The libraries' direction: the core needs only Eigen, config only the core (tests/layers_test.sh).
add_test(NAME build.layers COMMAND bash ${CMAKE_SOURCE_DIR}/tests/layers_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME examples.cpp_01_table2 COMMAND example_01_table2 ${CMAKE_SOURCE_DIR}/examples/table2.toml 0.01)
set_tests_properties(examples.cpp_01_table2 PROPERTIES PASS_REGULAR_EXPRESSION "mean Fx -(29[7-9]|30[0-3])\\.[0-9] N")

# The golden set (scripts/golden.py, tests/golden/manifest.json): forces, positions, material, the
# control's twin and lobes of 20 cases, bit for bit as recorded (a refactoring changes none of them;
# a change of behaviour records them again and says so). Not under the sanitizers (another build).
if(NOT DEXELMILL_SANITIZE)
  add_test(NAME golden.bit_identical COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/golden.py compare ${CMAKE_BINARY_DIR})
  set_tests_properties(golden.bit_identical PROPERTIES TIMEOUT 600)
endif()

# CAM-style programmes on the solid block: no halt, and the energy balance (their volumes: validate paths)
# (tests/solid_test.py). Not under the sanitizers (the end edges run there in EndMill.*).
find_program(DEXELMILL_RS274 rs274 PATHS /usr/bin)
if(NOT DEXELMILL_SANITIZE AND DEXELMILL_RS274)
  add_test(NAME solid.cam_programmes COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/solid_test.py ${CMAKE_BINARY_DIR})
  set_tests_properties(solid.cam_programmes PROPERTIES TIMEOUT 600)
endif()

# The Makefile heals a failed or interrupted configure (configures a scratch directory, ~10 s).
add_test(NAME build.make_recovers_from_a_failed_configure COMMAND bash ${CMAKE_SOURCE_DIR}/tests/make_recovery_test.sh)
set_tests_properties(build.make_recovers_from_a_failed_configure PROPERTIES TIMEOUT 300 LABELS slow)

# The Python module, with Debian's pytest.
if(DEXELMILL_HAVE_PYTHON)
  add_test(NAME python.pytest COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/python/tests)
  # The studies' Dask clusters use both cores: not beside the LinuxCNC test either.
  set_tests_properties(python.pytest PROPERTIES RESOURCE_LOCK linuxcnc ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DEXELMILL_SOURCE_DIR=${CMAKE_SOURCE_DIR};DEXELMILL_CLI=$<TARGET_FILE:dexelmill_cli>")
  # pip install --no-build-isolation . into a fresh venv (builds the module once more, ~1.5 min).
  add_test(NAME python.pip_install COMMAND bash ${CMAKE_SOURCE_DIR}/tests/pip_install_test.sh ${CMAKE_SOURCE_DIR})
  # Not beside the LinuxCNC test: its full build on both cores would load the realtime loop.
  set_tests_properties(python.pip_install PROPERTIES TIMEOUT 600 LABELS slow RESOURCE_LOCK linuxcnc)
endif()

# The FMUs through a C importer (tests/fmu_importer.c): layout, the parameters against the key
# table, Table 2 against dexelmill run bit for bit, the FMU state, bad input, the independent
# variable, zero steps, multi-cycle steps against the CLI, both input timings, the placement, a
# spindle too fast for one step per cycle, sources/ complete, and the binary rebuilt from the FMU's
# sources/ (about a minute of compiling each; the FMI 2 and 3 sources differ in the entry points
# only): FMI 2 by sources/build.sh, FMI 3 by an importer's generic build (every .cpp, -I sources).
if(DEXELMILL_HAVE_FMU)
  add_executable(fmu_importer fmu_importer.c)
  target_include_directories(fmu_importer PRIVATE ${CMAKE_SOURCE_DIR}/adapters/fmu)
  target_compile_options(fmu_importer PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${DEXELMILL_WERROR}>:-Werror>)
  target_link_libraries(fmu_importer PRIVATE ${CMAKE_DL_LIBS} m)
  add_dependencies(fmu_importer fmu dexelmill_cli)
  foreach(v 2 3)
    add_test(NAME fmu.fmi${v} COMMAND fmu_importer ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi${v}.fmu ${v}
      $<TARGET_FILE:dexelmill_cli> ${CMAKE_SOURCE_DIR}/examples ${CMAKE_BINARY_DIR}/fmu_test${v}
      $<IF:$<EQUAL:${v},3>,--generic,--rebuild>)
    # Not beside the LinuxCNC test: a minute of compiling on both cores starves LinuxCNC's task and
    # interpreter (not realtime), and a programme then outlasts the runner's timeout.
    set_tests_properties(fmu.fmi${v} PROPERTIES TIMEOUT 900 LABELS slow RESOURCE_LOCK linuxcnc)
  endforeach()
  add_test(NAME fmu.docs_variables COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fmu_readme_test.sh
    $<TARGET_FILE:dexelmill_fmu_describe> ${CMAKE_SOURCE_DIR}/docs/fmu.md)
  # The model descriptions against the FMI 2.0 / 3.0 rules (unique names and value references,
  # causality / variability / initial, start values, units, the independent variable, the structure).
  add_test(NAME fmu.validate COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/fmu_validate.py
    ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi2.fmu ${CMAKE_BINARY_DIR}/fmu/dexelmill-fmi3.fmu)
endif()
