#include "problem.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>

#include "tvmmp/error.h"

namespace tvmmp::planner {

using geometry::Hand;
using geometry::HandState;

Eigen::Isometry3d RestingPose(const ObjectModel& object, const Task& task, double table_height) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(task.object_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double z_min = (T.linear() * object.mesh.vertices).row(2).minCoeff();
  T.translation() << task.object_xy.x(), task.object_xy.y(), table_height - z_min;
  return T;
}

std::vector<Eigen::Vector3d> TableContacts(const ObjectModel& object, const Eigen::Isometry3d& pose,
                                           double table_height) {
  const Eigen::Matrix3Xd V = pose * object.mesh.vertices;
  const double z_min = V.row(2).minCoeff();
  const double tol = 1e-6 * std::max(1.0, (V.rowwise().maxCoeff() - V.rowwise().minCoeff()).norm());
  std::vector<Eigen::Vector2d> pts;
  for (Eigen::Index i = 0; i < V.cols(); ++i) {
    if (V(2, i) <= z_min + tol) pts.emplace_back(V(0, i), V(1, i));
  }
  // The support polygon: the 2-D convex hull of the lowest vertices (monotone chain).
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return (a - b).norm() <= tol; }),
            pts.end());
  std::vector<Eigen::Vector2d> hull;
  if (pts.size() <= 2) {
    hull = pts;
  } else {
    auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
    };
    std::vector<Eigen::Vector2d> h(2 * pts.size());
    size_t k = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= tol * tol) --k;
      h[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= tol * tol) --k;
      h[k++] = pts[i - 1];
    }
    h.resize(k - 1);
    hull = h;
  }
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector2d& p : hull) out.emplace_back(p.x(), p.y(), table_height);
  return out;
}

namespace {

// Per finger, 64 poses of its own joints drawn uniformly within their limits (the others open)
// from a generator seeded with `seed`, each with its tip's place relative to the palm.
std::vector<std::vector<FingerPose>> SampleFingerPoses(const Hand& hand, const geometry::PalmFrame& palm,
                                                       std::uint64_t seed) {
  constexpr int kPoses = 64;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<FingerPose>> out(hand.fingers.size());
  for (size_t f = 0; f < hand.fingers.size(); ++f) {
    const geometry::Finger& fi = hand.fingers[f];
    for (int k = 0; k < kPoses; ++k) {
      Eigen::VectorXd q = hand.open_pose;
      for (int d : fi.own_dofs) q[d] = hand.dof(d).lower + u(rng) * (hand.dof(d).upper - hand.dof(d).lower);
      const HandState s = geometry::ForwardKinematics(hand, q, Eigen::Isometry3d::Identity());
      const Eigen::Vector3d v = s.link_pose[fi.tip_link] * fi.tip_point - palm.face;
      FingerPose fp;
      fp.depth = v.dot(palm.normal);
      fp.lateral = (v - fp.depth * palm.normal).norm();
      fp.q.resize(static_cast<int>(fi.own_dofs.size()));
      for (size_t i = 0; i < fi.own_dofs.size(); ++i) fp.q[static_cast<int>(i)] = q[fi.own_dofs[i]];
      out[f].push_back(fp);
    }
  }
  return out;
}

}  // namespace

GraspProblem MakeProblem(const Hand& hand, const ObjectModel& object, const Task& task, const PlannerOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error("planner options: " + why);
  GraspProblem p(hand, object, task, options);

  if (hand.fingers.empty()) throw Error("hand '" + hand.name + "' has no fingers to grasp with");
  for (const auto& kv : task.finger_states) {
    if (hand.FindFinger(kv.first) < 0) {
      throw Error(task.source + ": contacts.fingers." + kv.first + ": hand '" + hand.name + "' has no finger '" +
                  kv.first + "'");
    }
  }

  p.free_hand = hand.mount == geometry::Mount::kFree;
  p.table_height = task.table_height_given ? task.table_height : (p.free_hand ? 0.0 : hand.table_height);
  p.start = RestingPose(object, task, p.table_height);
  p.mass = task.mass > 0 ? task.mass : object.mass;
  p.mu_true = task.friction > 0 ? task.friction : object.friction;
  p.safety = options.contact.friction_safety > 0 ? options.contact.friction_safety : task.friction_safety;
  if (!(p.safety >= 1.0)) throw Error("friction safety factor " + std::to_string(p.safety) + " must be at least 1");
  p.mu = p.mu_true / p.safety;
  p.table_points = TableContacts(object, p.start, p.table_height);
  // IK keeps the links' shapes above the table: capsule and cylinder ends and middles, sphere
  // centres with their radii; box and mesh bounding-box corners.
  for (size_t l = 0; l < hand.links.size(); ++l) {
    for (const geometry::LinkCollision& c : hand.links[l].collision) {
      const geometry::LinkShape& sh = c.shape;
      auto add = [&](const Eigen::Vector3d& local, double radius) {
        p.floor.push_back({static_cast<int>(l), c.origin * local, radius});
      };
      switch (sh.type) {
        case geometry::LinkShape::Type::kSphere:
          add(Eigen::Vector3d::Zero(), sh.radius);
          break;
        case geometry::LinkShape::Type::kCapsule:
        case geometry::LinkShape::Type::kCylinder:
          for (double z : {-0.5, 0.0, 0.5}) add(Eigen::Vector3d(0, 0, z * sh.length), sh.radius);
          break;
        case geometry::LinkShape::Type::kBox:
        case geometry::LinkShape::Type::kMesh: {
          Eigen::Vector3d lo_b = -0.5 * sh.size, hi_b = 0.5 * sh.size;
          if (sh.type == geometry::LinkShape::Type::kMesh) {
            lo_b = sh.mesh.vertices.rowwise().minCoeff();
            hi_b = sh.mesh.vertices.rowwise().maxCoeff();
          }
          for (int k = 0; k < 8; ++k) {
            add(Eigen::Vector3d(k & 1 ? hi_b.x() : lo_b.x(), k & 2 ? hi_b.y() : lo_b.y(), k & 4 ? hi_b.z() : lo_b.z()),
                0.0);
          }
          break;
        }
      }
    }
  }
  const Eigen::Vector3d lo = object.mesh.vertices.rowwise().minCoeff(), hi = object.mesh.vertices.rowwise().maxCoeff();
  p.object_center_local = 0.5 * (lo + hi);
  p.object_lo = lo;
  p.object_hi = hi;
  p.object_radius = 0.5 * (hi - lo).norm();
  p.object_vertices_world = p.start * object.mesh.vertices;
  p.object_vertices_centred = p.object_vertices_world.colwise() - p.start * p.object_center_local;
  p.object_vertices_centred_norm2 = p.object_vertices_centred.colwise().squaredNorm();
  {
    // The palm from the kinematics and the palm link's geometry (geometry::InferPalm).
    const geometry::PalmFrame palm = geometry::InferPalm(hand);
    p.tips = TipModels(hand);
    p.finger_dir = palm.finger_dir;
    p.palm_normal = palm.normal;
    p.palm_face = palm.face;
    p.palm_reach = palm.reach;
    for (const geometry::Finger& f : hand.fingers) {
      std::vector<bool> locked(hand.num_dofs(), true);
      for (int d : f.own_dofs) locked[d] = false;
      p.locked.push_back(locked);
    }
    // How far the fingertips get in front of the palm's face over their joint ranges (a
    // seeded sample of each finger's own joints, the others open).
    for (const std::vector<FingerPose>& poses : SampleFingerPoses(hand, palm, 1)) {
      for (const FingerPose& fp : poses) p.finger_depth = std::max(p.finger_depth, fp.depth);
    }
    // One list per finger, empty for a fixed hand (it proposes no whole grasps).
    p.preshapes.resize(hand.fingers.size());
    if (p.free_hand) {
      p.preshapes = SampleFingerPoses(hand, palm, 0x70726573ULL);
      for (std::vector<FingerPose>& poses : p.preshapes) {
        poses.erase(std::remove_if(poses.begin(), poses.end(), [](const FingerPose& fp) { return !(fp.depth > 0.0); }),
                    poses.end());
      }
    }
    const HandState so = geometry::ForwardKinematics(hand, hand.open_pose, Eigen::Isometry3d::Identity());
    for (const geometry::Finger& f : hand.fingers) {
      const Eigen::Vector3d tip = so.link_pose[f.tip_link] * f.tip_point;
      const Eigen::Vector3d axis = (tip - so.joint_origin[hand.dof_joint[f.own_dofs.back()]]).normalized();
      p.tip_axis.push_back(so.link_pose[f.tip_link].linear().transpose() * axis);
    }
  }
  for (const Eigen::Isometry3d& T :
       geometry::ForwardKinematics(hand, hand.open_pose, Eigen::Isometry3d::Identity()).link_pose) {
    p.hand_radius = std::max(p.hand_radius, T.translation().norm());
  }
  return p;
}

}  // namespace tvmmp::planner
