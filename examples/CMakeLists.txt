find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(clothsim-demo clothsim-demo.cpp export.cpp file_scene.cpp)
target_link_libraries(clothsim-demo PRIVATE clothsim_scenes CLI11::CLI11 nlohmann_json::nlohmann_json)
clothsim_warnings(clothsim-demo)

add_executable(hello_clothsim hello_clothsim.cpp)
target_link_libraries(hello_clothsim PRIVATE clothsim_scenes)
clothsim_warnings(hello_clothsim)
