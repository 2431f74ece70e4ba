#include "tvmmp/planner/scene_export.h"

#include "tvmmp/error.h"
#include "tvmmp/geometry/shape_mesh.h"

namespace tvmmp::planner {

namespace {

geometry::NamedMesh Named(const std::string& name, const geometry::TriangleMesh& m) {
  return {name, m.vertices, m.triangles};
}

geometry::LinkShape Sphere(double r) {
  geometry::LinkShape s;
  s.type = geometry::LinkShape::Type::kSphere;
  s.radius = r;
  return s;
}

// A pose whose z axis is `axis` (unit), at `origin`.
Eigen::Isometry3d Along(const Eigen::Vector3d& axis, const Eigen::Vector3d& origin) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  T.translation() = origin;
  return T;
}

}  // namespace

std::vector<geometry::NamedMesh> GraspScene(const geometry::Hand& hand, const ObjectModel& object,
                                            const PlanResult& r) {
  if (!r.ok()) throw Error("grasp scene: no grasp to show (" + r.reason + ")");
  std::vector<geometry::NamedMesh> out;
  const geometry::HandState s = geometry::ForwardKinematics(hand, r.q, r.base);
  for (size_t l = 0; l < hand.links.size(); ++l) {
    geometry::TriangleMesh m;
    for (const geometry::LinkCollision& c : hand.links[l].collision) {
      geometry::AppendMesh(geometry::ShapeMesh(c.shape, 16), s.link_pose[l] * c.origin, &m);
    }
    if (!m.triangles.empty()) out.push_back(Named(hand.links[l].name, m));
  }
  geometry::TriangleMesh obj;
  geometry::AppendMesh(object.mesh, r.object_pose, &obj);
  out.push_back(Named("object", obj));

  const Eigen::Vector3d lo = obj.vertices.rowwise().minCoeff(), hi = obj.vertices.rowwise().maxCoeff();
  const double side = std::max(0.3, 3.0 * (hi - lo).head<2>().norm());
  geometry::LinkShape plate;
  plate.type = geometry::LinkShape::Type::kBox;
  plate.size = Eigen::Vector3d(side, side, 0.005);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), r.table_height - 0.0025);
  geometry::TriangleMesh table;
  geometry::AppendMesh(geometry::ShapeMesh(plate), T, &table);
  out.push_back(Named("table", table));

  geometry::LinkShape rod;
  rod.type = geometry::LinkShape::Type::kCylinder;
  rod.radius = 0.001;
  rod.length = 0.02;
  int table_k = 0;
  for (const PlannedContact& c : r.contacts) {
    const std::string name = c.environment ? "table_" + std::to_string(table_k++) : c.finger;
    geometry::TriangleMesh dot, arrow;
    geometry::AppendMesh(geometry::ShapeMesh(Sphere(0.003), 12), Along(c.normal, c.position), &dot);
    geometry::AppendMesh(geometry::ShapeMesh(rod, 8), Along(c.normal, c.position - 0.5 * rod.length * c.normal),
                         &arrow);
    out.push_back(Named("contact_" + name, dot));
    out.push_back(Named("normal_" + name, arrow));
  }
  return out;
}

void WriteGraspScene(const std::string& path, const geometry::Hand& hand, const ObjectModel& object,
                     const PlanResult& result) {
  try {
    geometry::WriteMeshes(path, GraspScene(hand, object, result));
  } catch (const Error& e) {
    const std::string m = e.what();
    throw Error(m.rfind(path, 0) == 0 ? m : path + ": " + m);
  }
}

}  // namespace tvmmp::planner
