# tvmmp::planner: tasks, objects, candidate sampling (OMPL), validity (FCL through geometry),
# TVMMP scoring on all cores, trajectory profiles, approach paths (OMPL) and NLopt refinement.
add_library(tvmmp_planner src/object.cpp src/task.cpp src/scene.cpp src/scene_export.cpp src/rejection.cpp src/options.cpp
  src/problem.cpp src/candidate.cpp src/evaluator.cpp src/ompl_space.cpp src/candidate_sampler.cpp src/approach.cpp src/selection.cpp
  src/refiner.cpp src/result.cpp src/servo.cpp src/local_search.cpp src/planner.cpp)
target_include_directories(tvmmp_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(tvmmp_planner PUBLIC tvmmp::geometry tvmmp::metric
  PRIVATE tvmmp::ompl NLopt::nlopt yaml-cpp Threads::Threads $<BUILD_INTERFACE:tvmmp_warnings>)
add_library(tvmmp::planner ALIAS tvmmp_planner)
set_target_properties(tvmmp_planner PROPERTIES EXPORT_NAME planner)
add_subdirectory(sim)
