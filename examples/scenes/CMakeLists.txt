# The scene library: linked by the examples, the tests and the benchmarks alike.
add_library(clothsim_scenes STATIC
  garments.cpp
  scenes.cpp
)
target_include_directories(clothsim_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(clothsim_scenes PUBLIC clothsim::clothsim)
clothsim_warnings(clothsim_scenes)
