// An object to grasp: its mesh (assimp), surface queries, mass and friction, from
// `format: tvmmp-object/1` YAML (configs/objects/) or straight from a mesh file.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/mesh.h"
#include "tvmmp/geometry/surface.h"

namespace tvmmp::planner {

/// The density an object given only as a mesh gets [kg/m^3] (the tools say so).
constexpr double kDefaultDensity = 500.0;
/// Its friction coefficient against the fingers.
constexpr double kDefaultFriction = 0.5;

struct ObjectModel {
  std::string name;    ///< file stem
  std::string source;  ///< the file given (config or mesh)
  std::string mesh_path;
  geometry::TriangleMesh mesh;  ///< object frame [m]
  geometry::MeshProperties properties;
  std::shared_ptr<const geometry::Surface> surface;
  /// The BVH that collision queries use, built once: of the mesh, or of a clustered copy of a
  /// mesh of more than geometry::kCollisionCopyTriangles triangles (noted).
  std::shared_ptr<const geometry::MeshModel> collision;
  /// That copy (null when the BVH is the mesh's own): a triangle soup for collision queries and
  /// the simulator's hull, not for volume or normals.
  std::shared_ptr<const geometry::TriangleMesh> collision_mesh;
  /// How far that copy's surface may lie from the mesh's [m] (0 without a copy).
  double collision_deviation = 0.0;
  double mass = 0.0;               ///< [kg]
  double friction = 0.0;           ///< mu against the fingers
  double scale = 1.0;              ///< the extra scale LoadObject was given (a batch entry's), on top of the config's
  std::vector<std::string> notes;  ///< defaults the loader used
};

/// Loads `path`: a tvmmp-object/1 YAML (mesh relative to it; mass, or density; friction; scale),
/// or any mesh assimp reads. A mesh named by a config in `objects_dir` (its mesh resolves to the
/// same file) takes that config; otherwise the default density and friction, noted. Throws
/// Error "<file>: ..." for a missing or broken file, an open mesh (no volume, no surface
/// normals), a non-positive mass or friction. `scale` multiplies the config's own scale (a
/// batch entry's); a given mass then scales with its cube (the same density).
ObjectModel LoadObject(const std::string& path, const std::string& objects_dir = "", double scale = 1.0);

}  // namespace tvmmp::planner
