cmake_minimum_required(VERSION 3.22)
project(dexelmill VERSION 0.1.0 LANGUAGES CXX)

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
)
target_include_directories(dexelmill PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)

# Everything offline: scenario files, analytic references, error metrics, validations.
add_library(dexelmill_analysis
  src/scenario.cpp
  src/analysis/exact.cpp
  src/analysis/error_metrics.cpp
  src/analysis/run.cpp
  src/analysis/static_validation.cpp
  src/analysis/chatter.cpp
  src/analysis/lobes.cpp
  src/analysis/dynamic_validation.cpp
  src/analysis/baseline.cpp
  src/analysis/realtime.cpp
)
target_include_directories(dexelmill_analysis PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(dexelmill_analysis PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_analysis PUBLIC dexelmill tomlplusplus::tomlplusplus fmt::fmt
  nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(dexelmill_analysis PUBLIC
  DEXELMILL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(dexelmill_cli
  apps/dexelmill/main.cpp
  apps/dexelmill/common.cpp
  apps/dexelmill/cmd_run.cpp
  apps/dexelmill/cmd_validate.cpp
  apps/dexelmill/cmd_lobes.cpp
  apps/dexelmill/cmd_realtime.cpp
)
set_target_properties(dexelmill_cli PROPERTIES OUTPUT_NAME dexelmill)
target_compile_options(dexelmill_cli PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_cli PRIVATE dexelmill_analysis CLI11::CLI11)

if(DEXELMILL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEXELMILL_BENCH)
  add_subdirectory(bench)
endif()
