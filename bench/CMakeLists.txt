find_package(benchmark REQUIRED)
add_executable(dexelmill_bench bench_update.cpp)
target_compile_options(dexelmill_bench PRIVATE ${DEXELMILL_WARNINGS})
target_link_libraries(dexelmill_bench PRIVATE dexelmill_analysis benchmark::benchmark)
