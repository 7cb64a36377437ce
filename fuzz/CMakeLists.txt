# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DCLOTHSIM_FUZZ=ON.
# The whole build is instrumented (coverage + ASan + UBSan) by the option in the top-level file.
foreach(target fuzz_import fuzz_step)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE clothsim::clothsim)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(make_corpus make_corpus.cpp)
target_compile_features(make_corpus PRIVATE cxx_std_17)
