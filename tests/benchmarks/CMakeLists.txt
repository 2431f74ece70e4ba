add_executable(measure_benchmark measure_benchmark.cpp)
target_include_directories(measure_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(measure_benchmark PRIVATE tvmmp::metric benchmark::benchmark tvmmp_warnings)

add_executable(polytope_benchmark polytope_benchmark.cpp)
target_include_directories(polytope_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(polytope_benchmark PRIVATE tvmmp::metric benchmark::benchmark tvmmp_warnings)
