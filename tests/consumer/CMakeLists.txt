# A project outside tvmmp's tree that uses the installed package, as a user's would:
#   cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<tvmmp's install prefix>
cmake_minimum_required(VERSION 3.22)
project(tvmmp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(tvmmp 0.1 REQUIRED)
add_executable(lift_ball lift_ball.cpp)
target_link_libraries(lift_ball PRIVATE tvmmp::planner)
target_compile_definitions(lift_ball PRIVATE TVMMP_DATA_DIR="${tvmmp_DATA_DIR}")
