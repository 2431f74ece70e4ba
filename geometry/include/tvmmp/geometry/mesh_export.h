// Writing triangle meshes through assimp's exporter: the format follows the file extension
// (.obj without a material file, .stl binary, .ply, .glb, .gltf). The file appears complete or
// not at all (written next to the target, then renamed).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace tvmmp::geometry {

struct NamedMesh {
  std::string name;                        ///< node and mesh name in the file
  Eigen::Matrix3Xd vertices;               ///< [m] or whatever unit the caller uses
  std::vector<Eigen::Vector3i> triangles;  ///< counter-clockwise seen from outside
};

/// Throws tvmmp::Error naming the file on an unknown extension, an empty mesh, an index out of
/// range, or a failed export (assimp's message included).
void WriteMeshes(const std::string& path, const std::vector<NamedMesh>& meshes);

}  // namespace tvmmp::geometry
