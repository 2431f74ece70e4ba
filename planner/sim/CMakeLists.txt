# tvmmp::sim: planned grasps executed in MuJoCo (Debian's libmujoco-dev, 2.2.2, C API): the
# scene as MJCF from the project's hand, object and table, joint servos within the operating
# ranges, and the hold, disturbance and task phases with their verdicts.
add_library(tvmmp_sim src/mjcf.cpp src/servo_targets.cpp src/simulate.cpp)
target_include_directories(tvmmp_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(tvmmp_sim PUBLIC tvmmp::planner PRIVATE mujoco::mujoco $<BUILD_INTERFACE:tvmmp_warnings>)
add_library(tvmmp::sim ALIAS tvmmp_sim)
set_target_properties(tvmmp_sim PROPERTIES EXPORT_NAME sim)
