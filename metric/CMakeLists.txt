# tvmmp::metric: TVMMP and TVMP (LPs and polytopes). Depends on Eigen, GLPK and qhull only.
add_library(tvmmp_metric
  src/operating_range.cpp
  src/grasp_system.cpp
  src/linear_program.cpp
  src/lifted_program.cpp
  src/measure.cpp
  src/convex_hull.cpp
  src/friction_margin.cpp
  src/polytope.cpp)
target_include_directories(tvmmp_metric PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(tvmmp_metric PUBLIC Eigen3::Eigen PRIVATE GLPK::glpk Qhull::qhull_r $<BUILD_INTERFACE:tvmmp_warnings>)
add_library(tvmmp::metric ALIAS tvmmp_metric)
set_target_properties(tvmmp_metric PROPERTIES EXPORT_NAME metric)

# tvmmp::metric_io: the instance file format (metric/spec.md section 6), YAML through yaml-cpp.
add_library(tvmmp_metric_io src/instance_io.cpp)
target_link_libraries(tvmmp_metric_io PUBLIC tvmmp::metric PRIVATE yaml-cpp $<BUILD_INTERFACE:tvmmp_warnings>)
add_library(tvmmp::metric_io ALIAS tvmmp_metric_io)
set_target_properties(tvmmp_metric_io PROPERTIES EXPORT_NAME metric_io)
