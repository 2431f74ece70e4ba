// MuJoCo's contacts on the project's shapes against the exact ones: a fingertip sphere placed at
// a known depth in the object's surface (object meshes as simulate.cpp models them).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>

#include "tvmmp/planner/object.h"
#include "tvmmp/sim/mjcf.h"

namespace tvmmp::sim {
namespace {

const std::string kRoot = TVMMP_SOURCE_DIR;

// A hand of one free capsule of `length` (0: a sphere) whose end cap is the fingertip (at the
// root's origin, the capsule along +z from it), driven nowhere: only its contacts are read.
geometry::Hand TipHand(double radius, double length) {
  geometry::Hand h;
  h.name = "sphere";
  h.mount = geometry::Mount::kFree;
  geometry::HandLink root;
  root.name = "palm";
  root.mass = 0.01;
  root.inertia = Eigen::Matrix3d::Identity() * 1e-6;
  geometry::LinkCollision c;
  c.shape.type = length > 0 ? geometry::LinkShape::Type::kCapsule : geometry::LinkShape::Type::kSphere;
  c.shape.radius = radius;
  c.shape.length = length;
  c.origin.translation() = Eigen::Vector3d(0, 0, 0.5 * length);
  root.collision.push_back(c);
  h.links.push_back(root);
  h.Finalize();
  return h;
}

struct Measured {
  double worst_depth_error = 0.0, worst_normal_angle = 0.0;
  std::vector<double> depth_errors, angles;
  int missed = 0, samples = 0, pieces = 0;
  double Percentile(const std::vector<double>& v, double p) const {
    if (v.empty()) return 0.0;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s[static_cast<size_t>(p * (s.size() - 1))];
  }
};

// `tilt` [rad]: the capsule's axis from the contact normal.
Measured Probe(const planner::ObjectModel& object, const ObjectGeometry& geometry, double radius, double length,
               double tilt, double depth, int samples) {
  const MjcfModel mjcf = BuildMjcf(TipHand(radius, length), object, object.mass, object.friction, -1.0, {}, &geometry);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "m.xml", static_cast<int>(mjcf.xml.size()));
  std::memcpy(vfs.filedata[0], mjcf.xml.data(), mjcf.xml.size());
  char error[500];
  mjModel* m = mj_loadXML("m.xml", &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  EXPECT_NE(m, nullptr) << error;
  Measured out;
  if (!m) return out;
  out.pieces = mjcf.object_pieces;
  mjData* d = mj_makeData(m);
  std::mt19937_64 rng(7);
  const std::vector<geometry::SurfacePoint> points = object.surface->Sample(samples, rng);
  const int wrist = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "wrist")];
  const int obj = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "object")];
  for (const geometry::SurfacePoint& sp : points) {
    // Where a sphere touching there from outside sits, pushed `depth` in along the physical normal.
    const geometry::SphereContact sc = object.surface->Touch(sp.position + radius * sp.face_normal, radius);
    if (sc.distance < -1e-9 || sc.distance > 1e-9) continue;  // a concave spot: the sphere touches elsewhere
    const Eigen::Vector3d c = sc.point + (radius - depth) * sc.normal;
    mj_resetData(m, d);
    // The capsule's axis (its +z, pointing back from the tip) tilted from the normal; samples
    // where the rest of the capsule comes near the object are left out (not a tip contact).
    const Eigen::Vector3d side = sc.normal.unitOrthogonal();
    const Eigen::Vector3d axis = std::cos(tilt) * sc.normal + std::sin(tilt) * side;
    bool clear = true;
    for (double u = 1.5 * radius; u <= length && clear; u += 0.5 * radius) {
      clear = !object.surface->Within(c + u * axis, radius + 5e-4) && !object.surface->Inside(c + u * axis);
    }
    if (!clear) continue;
    for (int k = 0; k < 3; ++k) d->qpos[wrist + k] = c[k];
    const Eigen::Quaterniond qa = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis);
    d->qpos[wrist + 3] = qa.w();
    d->qpos[wrist + 4] = qa.x();
    d->qpos[wrist + 5] = qa.y();
    d->qpos[wrist + 6] = qa.z();
    d->qpos[obj + 3] = 1.0;
    mj_forward(m, d);
    ++out.samples;
    double best = 1e9;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int i = 0; i < d->ncon; ++i) {
      if (d->contact[i].dist < best) {
        best = d->contact[i].dist;
        n = Eigen::Vector3d(d->contact[i].frame[0], d->contact[i].frame[1], d->contact[i].frame[2]);
      }
    }
    if (d->ncon == 0) {
      ++out.missed;
      continue;
    }
    out.worst_depth_error = std::max(out.worst_depth_error, std::abs(best + depth));
    const double angle = std::acos(std::clamp(std::abs(n.dot(sc.normal)), 0.0, 1.0));
    out.depth_errors.push_back(std::abs(best + depth));
    if (false) {
      const Eigen::Vector3d big = object.surface->Closest(c).position;
      std::printf(
          "  bad at %.4f %.4f %.4f normal %.3f %.3f %.3f mj n %.3f %.3f %.3f depth %.5f ncon %d "
          "(closest %.5f)\n",
          sc.point.x(), sc.point.y(), sc.point.z(), sc.normal.x(), sc.normal.y(), sc.normal.z(), n.x(), n.y(), n.z(),
          -best, d->ncon, (c - big).norm());
    }
    out.angles.push_back(angle * 180 / M_PI);
    out.worst_normal_angle = std::max(out.worst_normal_angle, angle);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return out;
}

// A fingertip sphere, and a capsule whose end is the fingertip (end-on, tilted 1 and 1.4 rad),
// pushed 0.3 mm into the surface at random points. Convex objects (one mesh geom): MuJoCo's depth
// within 0.5 mm and its normal within 8 degrees of the exact ones everywhere (measured: 0.33 mm
// and 6.0 degrees at worst, on the box's edges). The mug (convex pieces): 95 % of the contacts
// within 1 mm and 12 degrees (measured: 0.7 mm and 10 degrees), its pieces reaching at most 1 mm
// out of the mesh.
TEST(ContactAccuracy, FingertipsOnTheShippedObjects) {
  for (const char* name : {"box", "cylinder", "mug"}) {
    const planner::ObjectModel object = planner::LoadObject(kRoot + "/configs/objects/" + name + ".yaml");
    const ObjectGeometry geometry = MakeObjectGeometry(object);
    const bool convex = std::string(name) != "mug";
    EXPECT_EQ(geometry.convex, convex) << name;
    if (!convex) {
      EXPECT_LT(geometry.excess, 1e-3) << name;
    }
    for (double L : {0.0, 0.1}) {
      for (double tilt : {0.0, 1.0, 1.4}) {
        if (L == 0.0 && tilt > 0) continue;
        const Measured x = Probe(object, geometry, 0.005, L, tilt, 3e-4, 150);
        const std::string what = std::string(name) + (L > 0 ? " capsule tilted " + std::to_string(tilt) : " sphere");
        EXPECT_GT(x.samples, 50) << what;
        EXPECT_EQ(x.missed, 0) << what;
        if (convex) {
          EXPECT_LT(x.worst_depth_error, 5e-4) << what;
          EXPECT_LT(x.worst_normal_angle * 180 / M_PI, 8.0) << what;
        } else {
          EXPECT_LT(x.Percentile(x.depth_errors, 0.95), 1e-3) << what;
          EXPECT_LT(x.Percentile(x.angles, 0.95), 12.0) << what;
        }
      }
    }
  }
}

}  // namespace
}  // namespace tvmmp::sim
