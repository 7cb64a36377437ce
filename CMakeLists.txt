cmake_minimum_required(VERSION 3.22)
project(clothsim VERSION 0.1.0 DESCRIPTION "Real-time garments on skinned characters" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLOTHSIM_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(CLOTHSIM_BUILD_EXAMPLES "Build the demo, the viewer and the examples" ${PROJECT_IS_TOP_LEVEL})
option(CLOTHSIM_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(CLOTHSIM_WITH_IMPORT "Import bodies and garments through assimp (OFF: a core without assimp; io::load_body etc. return kUnsupported)" ON)
option(CLOTHSIM_ENABLE_ASSERTS "Check contracts (CLOTHSIM_ASSERT) in every build type" OFF)
set(CLOTHSIM_SANITIZE OFF CACHE STRING "ON: build everything with AddressSanitizer + UndefinedBehaviorSanitizer; thread: with ThreadSanitizer")
option(CLOTHSIM_WERROR "Treat warnings as errors" OFF)
option(CLOTHSIM_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments everything with ASan + UBSan)" OFF)
# ASan cannot reuse large blocks: assimp's OBJ reader takes a fresh 16 MB buffer per file, so
# fuzz_import runs ~6x faster with "undefined" alone (the long throughput runs use that).
set(CLOTHSIM_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz build")
set(CLOTHSIM_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Shared test data (overridable at run time with the CLOTHSIM_DATA_DIR environment variable)")

set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.6 REQUIRED)
find_package(Threads REQUIRED)  # ThreadPool (job_system.h)
if(CLOTHSIM_WITH_IMPORT)
  find_package(assimp 5 REQUIRED)
endif()
find_package(nlohmann_json 3 REQUIRED)
# oneTBB (optional): only the programs and tests use it, through the header-only TbbJobSystem.
find_package(TBB QUIET CONFIG)  # header-only, private to the MakeHuman readers

# Warnings for our own targets only (dependencies' headers are system includes).
function(clothsim_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${CLOTHSIM_WERROR}>:-Werror>)
endfunction()
set(clothsim_sanitizers "")
if(CLOTHSIM_FUZZ)
  set(clothsim_sanitizers "${CLOTHSIM_FUZZ_SANITIZERS}")
elseif(CLOTHSIM_SANITIZE STREQUAL "thread")
  set(clothsim_sanitizers "thread")
elseif(CLOTHSIM_SANITIZE)
  set(clothsim_sanitizers "address,undefined")
endif()
if(clothsim_sanitizers)
  add_compile_options(-fsanitize=${clothsim_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${clothsim_sanitizers})
endif()
if(CLOTHSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CLOTHSIM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_library(clothsim
  src/animation.cpp
  src/asset_io.cpp
  src/asset_validation.cpp
  src/build.cpp
  src/builtin_garments.cpp
  src/core.cpp
  src/crowd.cpp
  src/debug_draw.cpp
  src/forces.cpp
  src/garment.cpp
  src/job_system.cpp
  src/fitting.cpp
  src/landmarks.cpp
  src/lod.cpp
  src/mannequin.cpp
  src/mesh.cpp
  src/metrics.cpp
  src/offset_surface.cpp
  src/remesh.cpp
  src/render_detail.cpp
  src/render_keep_out.cpp
  src/render_mesh.cpp
  src/pipeline.cpp
  src/regions.cpp
  src/retarget.cpp
  src/serialize.cpp
  src/settings.cpp
  src/simulation_asset.cpp
  src/simulation_state.cpp
  src/skin_transfer.cpp
  src/simplify.cpp
  src/skinning.cpp
  src/spatial_index.cpp
  src/winding_number.cpp
  src/world_colliders.cpp
  src/body_collider.cpp
  src/outfit.cpp
  src/spring_network.cpp
  src/state_io.cpp
  src/collision/collision_stage.cpp
  src/collision/edge_filter.cpp
  src/collision/self_collision.cpp
  src/collision/world_contacts.cpp
  src/collision/surface_contacts.cpp
  src/collision/fcl_backend.cpp
  src/collision/fitting.cpp
  src/collision/shapes.cpp
  src/io/makehuman.cpp
  src/io/obj.cpp
  src/io/units.cpp
  src/solvers/explicit.cpp
  src/solvers/fast_mass_spring.cpp
  src/solvers/implicit.cpp
  src/solvers/kernels.cpp
  src/solvers/registry.cpp
  src/solvers/sparse_ldlt.cpp
  src/solvers/xpbd.cpp
  src/stages/forces.cpp
  src/stages/limits.cpp
  src/stages/output.cpp
  src/stages/proxies.cpp
  src/stages/skin.cpp
  src/stages/substep.cpp
)
add_library(clothsim::clothsim ALIAS clothsim)
target_compile_features(clothsim PUBLIC cxx_std_17)
target_include_directories(clothsim
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(clothsim PUBLIC Eigen3::Eigen Threads::Threads PRIVATE fcl $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
if(CLOTHSIM_WITH_IMPORT)
  target_sources(clothsim PRIVATE src/io/assimp_import.cpp)
  target_link_libraries(clothsim PRIVATE assimp::assimp)
else()
  target_sources(clothsim PRIVATE src/io/no_import.cpp)
endif()
clothsim_warnings(clothsim)
if(CLOTHSIM_ENABLE_ASSERTS)
  target_compile_definitions(clothsim PUBLIC CLOTHSIM_ENABLE_ASSERTS)
endif()
set_target_properties(clothsim PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                          EXPORT_NAME clothsim)

# --- install / export: find_package(clothsim CONFIG) ------------------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS clothsim EXPORT clothsimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/clothsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT clothsimTargets NAMESPACE clothsim:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clothsim)
export(EXPORT clothsimTargets NAMESPACE clothsim:: FILE ${PROJECT_BINARY_DIR}/clothsimTargets.cmake)
if(BUILD_SHARED_LIBS)
  set(CLOTHSIM_IS_SHARED ON)
else()
  set(CLOTHSIM_IS_SHARED OFF)
endif()
configure_package_config_file(cmake/clothsimConfig.cmake.in ${PROJECT_BINARY_DIR}/clothsimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clothsim)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/clothsimConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/clothsimConfig.cmake ${PROJECT_BINARY_DIR}/clothsimConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clothsim)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/clothsim)

# The API reference (Debian doxygen): cmake --build build --target docs, warning-free or it fails.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/docs)
  configure_file(docs/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs COMMAND Doxygen::doxygen ${PROJECT_BINARY_DIR}/Doxyfile
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} COMMENT "API reference in ${DOXYGEN_OUTPUT_DIR}/html" VERBATIM)
endif()

if(NOT CLOTHSIM_WITH_IMPORT)
  # The programs, tests and benchmarks load real assets: a core without assimp is the library alone.
  foreach(part TESTS EXAMPLES BENCHMARKS)
    if(CLOTHSIM_BUILD_${part})
      message(STATUS "clothsim: CLOTHSIM_WITH_IMPORT=OFF builds the library only (CLOTHSIM_BUILD_${part} ignored)")
      set(CLOTHSIM_BUILD_${part} OFF)
    endif()
  endforeach()
endif()
if(CLOTHSIM_BUILD_EXAMPLES OR CLOTHSIM_BUILD_TESTS OR CLOTHSIM_BUILD_BENCHMARKS)
  add_subdirectory(examples/scenes)
endif()
if(CLOTHSIM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(CLOTHSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CLOTHSIM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(CLOTHSIM_FUZZ)
  add_subdirectory(fuzz)
endif()
