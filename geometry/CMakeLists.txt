# tvmmp::geometry: meshes (assimp), collision (FCL), actuators and hand models (URDF through
# liburdfdom, or the project's YAML), kinematics and the grasp-system builder.
add_library(tvmmp_geometry src/mesh_export.cpp src/mesh.cpp src/surface.cpp src/collision.cpp src/shape_mesh.cpp
  src/actuator.cpp src/hand.cpp src/hand_infer.cpp src/hand_io.cpp
  src/grasp_builder.cpp src/convex_decomposition.cpp src/simplify.cpp src/tip.cpp)
target_include_directories(tvmmp_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(tvmmp_geometry PUBLIC tvmmp::metric Eigen3::Eigen PRIVATE assimp::assimp fcl ccd yaml-cpp urdfdom::urdfdom_model ${console_bridge_LIBRARIES} $<BUILD_INTERFACE:tvmmp_warnings>)
add_library(tvmmp::geometry ALIAS tvmmp_geometry)
set_target_properties(tvmmp_geometry PROPERTIES EXPORT_NAME geometry)
