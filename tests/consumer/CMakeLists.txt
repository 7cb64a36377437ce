# A tiny project that uses an installed clothsim through find_package: its own program, the
# repository's hello_clothsim.cpp and the example extracted from the README (run_consumer_test.cmake).
cmake_minimum_required(VERSION 3.22)
project(clothsim_consumer LANGUAGES CXX)
find_package(clothsim 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE clothsim::clothsim)
if(DEFINED EXPECT_IMPORT)
  target_compile_definitions(consumer PRIVATE EXPECT_IMPORT=${EXPECT_IMPORT})
endif()
add_executable(hello_clothsim ${HELLO_SOURCE})
target_link_libraries(hello_clothsim PRIVATE clothsim::clothsim)
add_executable(readme_example ${README_EXAMPLE})
target_link_libraries(readme_example PRIVATE clothsim::clothsim)
