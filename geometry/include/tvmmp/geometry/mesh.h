// Object meshes: loading any format assimp reads into one welded triangle mesh, and the
// properties a grasp planner needs (area, closedness, volume, centre of mass, inertia).
// Units: metres (after `scale`), z up (after `up`).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace tvmmp::geometry {

struct TriangleMesh {
  Eigen::Matrix3Xd vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< counter-clockwise seen from outside when oriented
};

enum class UpAxis { kZ, kY };

struct MeshLoadOptions {
  double scale = 1.0;      ///< applied after the up-axis change (0.001 for millimetre files)
  UpAxis up = UpAxis::kZ;  ///< kY: the file is Y-up, turned so that its +y becomes +z
  /// Vertices closer than this (relative to the bounding-box diagonal) are welded.
  double weld_tolerance = 1e-9;
  /// Accepted bounding-box diagonal after scaling [m]: outside, the file is rejected with a
  /// hint to use `scale`.
  double min_size = 1e-4, max_size = 50.0;
  /// The most triangles a file may bring (over all its meshes and instances): the planner needs
  /// about 300 MB per million (4 million: 1.17 GB), so 5 million stays under 2 GB.
  long long max_triangles = 5000000;
};

struct MeshLoadReport {
  int source_meshes = 0;       ///< meshes merged from the scene
  int welded_vertices = 0;     ///< duplicates removed
  int degenerate_dropped = 0;  ///< zero-area or repeated-vertex triangles removed
};

/// Loads, merges (node transforms applied), triangulates, welds and cleans a mesh file. Throws
/// tvmmp::Error with a one-line message naming the file: missing or unreadable file (assimp's
/// message included), no triangles, more than options.max_triangles, NaN or infinite
/// coordinates, absurd size.
TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& options = {}, MeshLoadReport* report = nullptr);

struct MeshProperties {
  int vertices = 0, triangles = 0;
  double area = 0.0;      ///< [m^2]
  bool closed = false;    ///< every edge shared by exactly two triangles (watertight)
  bool oriented = false;  ///< every shared edge traversed in opposite directions by its two
  bool outward = false;   ///< closed, oriented and enclosing positive volume as stored
  /// Only for closed, oriented meshes (divergence theorem); NaN otherwise.
  double volume = std::numeric_limits<double>::quiet_NaN();  ///< [m^3]
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Inertia about the centre of mass per unit density [m^5] (times density in kg/m^3: kg m^2).
  Eigen::Matrix3d inertia_per_density = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
};

MeshProperties Analyze(const TriangleMesh& mesh);

/// Turns every closed shell (connected component) of `mesh` outward: a shell encloses positive
/// volume unless it lies inside another shell (a cavity), which encloses negative volume. A
/// file with one shell inside out (a handle modelled as its own shell, wound the other way)
/// otherwise has a solid with a hole where the handle is. Returns how many shells were turned.
/// Nesting is tested for meshes of up to 16 shells; with more, every shell is turned outward.
int OrientShells(TriangleMesh* mesh);

}  // namespace tvmmp::geometry
