# tvmmp::geometry: meshes (assimp), collision (FCL) and hand models. So far: mesh loading,
# analysis and export.
add_library(tvmmp_geometry src/mesh_export.cpp src/mesh.cpp src/surface.cpp src/collision.cpp
  src/actuator.cpp)
target_include_directories(tvmmp_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(tvmmp_geometry PUBLIC tvmmp::metric Eigen3::Eigen PRIVATE assimp::assimp fcl ccd yaml-cpp tvmmp_warnings)
add_library(tvmmp::geometry ALIAS tvmmp_geometry)
