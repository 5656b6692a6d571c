# libFuzzer targets (clang, with ASan and UBSan): scripts/fuzz.sh runs each on its seed corpus in
# fuzz/corpus/<target>. A finding stops the run; every crash found becomes a test.
foreach(target scenario update c_api servo_csv canonical)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE dexelmill_c dexelmill_analysis)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${target} PRIVATE DEXELMILL_EXAMPLES="${CMAKE_SOURCE_DIR}/examples")
endforeach()
