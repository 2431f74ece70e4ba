// A planned grasp as a scene for viewers: named triangle meshes in the world frame [m] at the
// start pose, written through assimp (geometry/mesh_export.h: .obj, .glb, .gltf, ...).
#pragma once

#include <string>
#include <vector>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/mesh_export.h"
#include "tvmmp/planner/object.h"
#include "tvmmp/planner/planner.h"

namespace tvmmp::planner {

/// One mesh per hand link that has collision shapes (named as the link; its shapes tessellated),
/// "object" at its start pose, "table" (a 5 mm plate whose top is the table plane, three times
/// the object's size across), and per contact "contact_<finger>" (a 3 mm sphere at the point)
/// and "normal_<finger>" (a 1 mm rod, 2 cm long, ending at the point along the normal into the
/// object); table D-points are "contact_table_<k>". Needs an ok result.
std::vector<geometry::NamedMesh> GraspScene(const geometry::Hand& hand, const ObjectModel& object,
                                            const PlanResult& result);

/// Writes GraspScene to `path` (format from the extension); the file appears complete or not at
/// all. Throws Error naming the file.
void WriteGraspScene(const std::string& path, const geometry::Hand& hand, const ObjectModel& object,
                     const PlanResult& result);

}  // namespace tvmmp::planner
