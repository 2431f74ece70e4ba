// Triangle meshes of collision shapes, for scene export and rendering (not for collision: FCL
// uses the exact primitives). Shapes are centred on their frame, axes along z, as in
// collision.h; triangles counter-clockwise seen from outside.
#pragma once

#include <Eigen/Geometry>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/mesh.h"

namespace tvmmp::geometry {

/// The shape's surface: spheres, capsules and cylinders with `segments` around the axis
/// (>= 3), boxes with 12 triangles, meshes as they are.
TriangleMesh ShapeMesh(const LinkShape& shape, int segments = 16);

/// Appends `part`, moved by `pose`, to `*mesh`.
void AppendMesh(const TriangleMesh& part, const Eigen::Isometry3d& pose, TriangleMesh* mesh);

}  // namespace tvmmp::geometry
