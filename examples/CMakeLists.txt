find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(clothsim-demo clothsim-demo.cpp export.cpp scene_options.cpp)
target_link_libraries(clothsim-demo PRIVATE clothsim_scenes CLI11::CLI11 nlohmann_json::nlohmann_json)
clothsim_warnings(clothsim-demo)
if(TARGET TBB::tbb)  # --job-system tbb
  target_link_libraries(clothsim-demo PRIVATE TBB::tbb)
  target_compile_definitions(clothsim-demo PRIVATE CLOTHSIM_HAVE_TBB)
endif()
install(TARGETS clothsim-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(hello_clothsim hello_clothsim.cpp)
target_link_libraries(hello_clothsim PRIVATE clothsim::clothsim)  # the library alone, as installed
clothsim_warnings(hello_clothsim)

# The viewer, when Debian's GLFW, Dear ImGui (with its GLFW and OpenGL 3 backends) and OpenGL are found.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(VIEWER QUIET IMPORTED_TARGET imgui glfw3 gl)
endif()
if(VIEWER_FOUND)
  add_executable(clothsim-viewer viewer/clothsim-viewer.cpp scene_options.cpp)
  target_link_libraries(clothsim-viewer PRIVATE clothsim_scenes CLI11::CLI11 PkgConfig::VIEWER)
  target_include_directories(clothsim-viewer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  clothsim_warnings(clothsim-viewer)
  install(TARGETS clothsim-viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  message(STATUS "clothsim-viewer: enabled")
else()
  message(STATUS "clothsim-viewer: needs libglfw3-dev, libimgui-dev and OpenGL (pkg-config imgui glfw3 gl); not built")
endif()
