add_executable(measure_benchmark measure_benchmark.cpp)
target_include_directories(measure_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(measure_benchmark PRIVATE tvmmp::metric tvmmp::metric_io benchmark::benchmark tvmmp_warnings)
target_compile_definitions(measure_benchmark PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(polytope_benchmark polytope_benchmark.cpp)
target_include_directories(polytope_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(polytope_benchmark PRIVATE tvmmp::metric benchmark::benchmark tvmmp_warnings)

add_executable(collision_benchmark collision_benchmark.cpp)
target_link_libraries(collision_benchmark PRIVATE tvmmp::geometry benchmark::benchmark tvmmp_warnings)
target_compile_definitions(collision_benchmark PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(plan_grasp_benchmark plan_grasp_benchmark.cpp)
target_link_libraries(plan_grasp_benchmark PRIVATE tvmmp::planner benchmark::benchmark tvmmp_warnings)
target_compile_definitions(plan_grasp_benchmark PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sim_benchmark sim_benchmark.cpp)
target_link_libraries(sim_benchmark PRIVATE tvmmp::sim benchmark::benchmark tvmmp_warnings)
target_compile_definitions(sim_benchmark PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(polytope_suite_benchmark polytope_suite_benchmark.cpp)
target_include_directories(polytope_suite_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(polytope_suite_benchmark PRIVATE tvmmp::metric tvmmp::metric_io benchmark::benchmark tvmmp_warnings)
