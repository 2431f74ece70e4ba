add_executable(tvmmp tvmmp_main.cpp)
target_link_libraries(tvmmp PRIVATE tvmmp::metric_io tvmmp::geometry tvmmp_warnings)

add_executable(mesh-info mesh_info_main.cpp)
target_link_libraries(mesh-info PRIVATE tvmmp::geometry tvmmp_warnings)
