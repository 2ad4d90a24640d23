# A user's project: builds against an installed Hormodular with find_package.
cmake_minimum_required(VERSION 3.25)
project(hormodular_consumer LANGUAGES CXX)
find_package(hormodular 0.1 REQUIRED)
add_executable(walk walk.cpp)
target_link_libraries(walk PRIVATE hormodular::hormodular)
target_compile_definitions(walk PRIVATE HORMODULAR_DATA_DIR="${HORMODULAR_DATA_DIR}")
