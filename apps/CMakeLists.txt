add_executable(tvmmp tvmmp_main.cpp)
target_link_libraries(tvmmp PRIVATE tvmmp::metric_io tvmmp::geometry tvmmp_warnings)
