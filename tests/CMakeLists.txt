find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module; every case registered in CTest.
function(clothsim_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE clothsim_scenes GTest::gtest GTest::gtest_main ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE CLOTHSIM_TEST_DATA_DIR="${CLOTHSIM_DATA_DIR}")
  clothsim_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

clothsim_test(test_allocation)
if(TARGET TBB::tbb)
  target_link_libraries(test_allocation PRIVATE TBB::tbb)
  target_compile_definitions(test_allocation PRIVATE CLOTHSIM_HAVE_TBB)
endif()
clothsim_test(test_animation)
clothsim_test(test_asset)
clothsim_test(test_colliders)
clothsim_test(test_ease_in)
clothsim_test(test_engine_seams)
clothsim_test(test_fitting)
clothsim_test(test_garment_api)
clothsim_test(test_golden)
target_compile_definitions(test_golden PRIVATE CLOTHSIM_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
clothsim_test(test_import)
clothsim_test(test_jobs)
if(TARGET TBB::tbb)  # the TBB job system in the determinism and allocation tests
  target_link_libraries(test_jobs PRIVATE TBB::tbb)
  target_compile_definitions(test_jobs PRIVATE CLOTHSIM_HAVE_TBB)
endif()
clothsim_test(test_makehuman)
clothsim_test(test_mesh)
clothsim_test(test_regions)
clothsim_test(test_render_detail)
clothsim_test(test_render_mesh)
clothsim_test(test_reliability)
clothsim_test(test_retarget)
clothsim_test(test_scenes)
clothsim_test(test_self_collision)
clothsim_test(test_skinning)
clothsim_test(test_solvers)
clothsim_test(test_spring_network)
clothsim_test(test_state)
clothsim_test(test_world_colliders)
clothsim_test(test_body_collider)
clothsim_test(test_outfit)

# The examples run as tests.
if(TARGET hello_clothsim)
  add_test(NAME example.hello_clothsim COMMAND hello_clothsim)
endif()
if(TARGET clothsim-demo)
  add_test(NAME demo.default_scene_exits_0 COMMAND clothsim-demo --frames 30)
  # The command-line contract: exit codes and one-line reasons (runs the real program).
  clothsim_test(test_demo_cli)
  target_compile_definitions(test_demo_cli PRIVATE CLOTHSIM_DEMO="$<TARGET_FILE:clothsim-demo>")
  add_dependencies(test_demo_cli clothsim-demo)
endif()

# The viewer's offscreen screenshot, under Xvfb.
find_program(XVFB_RUN xvfb-run)
if(TARGET clothsim-viewer AND XVFB_RUN)
  clothsim_test(test_viewer)
  target_compile_definitions(test_viewer PRIVATE CLOTHSIM_VIEWER="$<TARGET_FILE:clothsim-viewer>"
                                                $<$<BOOL:${CLOTHSIM_SANITIZE}>:CLOTHSIM_SANITIZED>)
  target_link_libraries(test_viewer PRIVATE stb)
  target_include_directories(test_viewer PRIVATE /usr/include/stb)
  add_dependencies(test_viewer clothsim-viewer)
endif()

# The installed package works from a separate project (find_package(clothsim CONFIG)), and so do
# hello_clothsim.cpp and the README's example.
add_test(NAME consumer.find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DCONFIG=$<CONFIG>
                 -DREADME=${PROJECT_SOURCE_DIR}/README.md -DHELLO=${PROJECT_SOURCE_DIR}/examples/hello_clothsim.cpp
                 -DCONSUMER_ARGS=-DEXPECT_IMPORT=1
                 "-DLINK_FLAGS=$<$<BOOL:${CLOTHSIM_SANITIZE}>:-fsanitize=address,undefined>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer.find_package PROPERTIES TIMEOUT 600)
