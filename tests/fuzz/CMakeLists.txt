# libFuzzer targets (clang only): configure with -DCMAKE_CXX_COMPILER=clang++ -DDEMMAT_FUZZ=ON.
foreach(target fuzz_scenario fuzz_stl)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE demmat_engine_internal)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
