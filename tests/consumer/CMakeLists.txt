# A tiny project that uses an installed clothsim through find_package.
cmake_minimum_required(VERSION 3.22)
project(clothsim_consumer LANGUAGES CXX)
find_package(clothsim 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE clothsim::clothsim)
