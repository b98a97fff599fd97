# Example 1: use an installed mobimo from another CMake project.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/mobimo/prefix && cmake --build build
cmake_minimum_required(VERSION 3.22)
project(mobimo_example_forward_kinematics LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(mobimo REQUIRED)
add_executable(forward_kinematics main.cpp)
target_link_libraries(forward_kinematics PRIVATE mobimo::core)
target_compile_definitions(forward_kinematics PRIVATE MOBIMO_MODELS_DIR="${mobimo_MODELS_DIR}")
