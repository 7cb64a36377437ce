find_package(CLI11 REQUIRED)

# The scene runner; Bullet's btSoftBody rows when Debian's libbullet-dev is installed.
add_executable(clothsim-bench clothsim-bench.cpp)
target_link_libraries(clothsim-bench PRIVATE clothsim_scenes CLI11::CLI11)
clothsim_warnings(clothsim-bench)
install(TARGETS clothsim-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET TBB::tbb)  # --job-system tbb
  target_link_libraries(clothsim-bench PRIVATE TBB::tbb)
  target_compile_definitions(clothsim-bench PRIVATE CLOTHSIM_HAVE_TBB)
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(BULLET QUIET IMPORTED_TARGET bullet)
endif()
if(BULLET_FOUND)
  target_sources(clothsim-bench PRIVATE bullet_scenes.cpp)
  target_link_libraries(clothsim-bench PRIVATE PkgConfig::BULLET)
  message(STATUS "clothsim-bench: Bullet ${BULLET_VERSION} rows enabled")
else()
  target_sources(clothsim-bench PRIVATE bullet_unavailable.cpp)
  message(STATUS "clothsim-bench: libbullet-dev not found, no Bullet rows")
endif()

# Kernel micro-benchmarks (Google Benchmark; --benchmark_format=json).
find_package(benchmark REQUIRED)
add_executable(clothsim-micro micro_benchmarks.cpp)
target_link_libraries(clothsim-micro PRIVATE clothsim_scenes benchmark::benchmark fcl)
target_include_directories(clothsim-micro PRIVATE ${PROJECT_SOURCE_DIR}/src)
clothsim_warnings(clothsim-micro)

# A long run of the character scene with teleports (memory, NaN, energy).
add_executable(clothsim-soak clothsim-soak.cpp)
target_link_libraries(clothsim-soak PRIVATE clothsim_scenes CLI11::CLI11)
clothsim_warnings(clothsim-soak)

# The thread rows run as tests: the same hash on 1 and 2 threads (exit 4 otherwise), for a crowd
# and for one garment whose pass is in parts.
if(CLOTHSIM_BUILD_TESTS)
  add_test(NAME bench.crowd_same_bits_on_1_and_2_threads
           COMMAND clothsim-bench --crowd 3 --threads 2 --frames 12 --warmup 2 --repeats 1)
  add_test(NAME bench.parts_same_bits_on_1_and_2_threads
           COMMAND clothsim-bench --scene s1-flag-128 --engine clothsim --integrator xpbd --substeps 2 --iterations 1
                   --solver-parts 4 --threads 2 --reference-substeps 4 --frames 12 --warmup 2 --repeats 1)
endif()
