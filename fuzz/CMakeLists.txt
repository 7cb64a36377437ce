# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DCLOTHSIM_FUZZ=ON.
# The whole build is instrumented (coverage + ASan + UBSan) by the option in the top-level file.
foreach(target fuzz_import fuzz_step fuzz_asset fuzz_makehuman)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE clothsim::clothsim)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_include_directories(fuzz_asset PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the container's checksum
# The seed corpora; the asset seeds are saved assets of small procedural cloths.
add_executable(make_corpus make_corpus.cpp)
target_link_libraries(make_corpus PRIVATE clothsim::clothsim)
