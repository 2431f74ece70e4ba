// What a bare URDF does not say: where the fingertips are and which way the palm faces. The
// rules are in configs/hands/README.md ("A bare URDF"); each inference leaves one line in the
// hand's notes saying what was found and why.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/shape_mesh.h"

namespace tvmmp::geometry {

namespace {

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

// The rounded end of one collision shape along unit `d` (link frame): the centre and radius of
// the sphere that fits the shape's surface at its farthest point along d.
struct TipSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double support = -std::numeric_limits<double>::infinity();  // farthest extent along d
};

TipSphere FitTip(const LinkCollision& c, const Eigen::Vector3d& d) {
  TipSphere t;
  const LinkShape& sh = c.shape;
  if (sh.type == LinkShape::Type::kSphere) {
    t.centre = c.origin.translation();
    t.radius = sh.radius;
    t.support = t.centre.dot(d) + t.radius;
    return t;
  }
  if (sh.type == LinkShape::Type::kCapsule) {
    const Eigen::Vector3d z = c.origin.linear().col(2);
    const Eigen::Vector3d end = c.origin.translation() + (z.dot(d) >= 0 ? 0.5 : -0.5) * sh.length * z;
    t.centre = end;
    t.radius = sh.radius;
    t.support = end.dot(d) + sh.radius;
    return t;
  }
  // Boxes, cylinders and meshes through their surface points (link frame).
  const TriangleMesh m = ShapeMesh(sh, 32);
  const Eigen::Matrix3Xd P = c.origin * m.vertices;
  if (P.cols() == 0) return t;
  const Eigen::VectorXd along = P.transpose() * d;
  Eigen::Index top = 0;
  t.support = along.maxCoeff(&top);
  // Two directions across the finger.
  const Eigen::Vector3d e = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (e - e.dot(d) * d).normalized(), e2 = d.cross(e1);
  const Eigen::VectorXd a1 = P.transpose() * e1, a2 = P.transpose() * e2;
  const double half_width = 0.5 * std::min(a1.maxCoeff() - a1.minCoeff(), a2.maxCoeff() - a2.minCoeff());
  const double length = t.support - along.minCoeff();
  double radius = std::min(half_width, 0.5 * length);
  Eigen::Vector3d axis_point = 0.5 * (a1.maxCoeff() + a1.minCoeff()) * e1 + 0.5 * (a2.maxCoeff() + a2.minCoeff()) * e2;
  if (sh.type == LinkShape::Type::kMesh) {
    // The osculating sphere at the farthest vertex: a surface point at depth delta below it and
    // distance rho from the finger's axis lies on a sphere of radius (rho^2 + delta^2) / (2 delta).
    const Eigen::Vector3d apex = P.col(top);
    std::vector<double> fits;
    for (Eigen::Index i = 0; i < P.cols(); ++i) {
      const double delta = t.support - along[i];
      if (delta < 1e-5 || delta > radius) continue;
      const Eigen::Vector3d off = P.col(i) - apex;
      const double rho = (off - off.dot(d) * d).norm();
      fits.push_back((rho * rho + delta * delta) / (2 * delta));
    }
    if (!fits.empty()) {
      std::nth_element(fits.begin(), fits.begin() + fits.size() / 2, fits.end());
      radius = std::min(radius, fits[fits.size() / 2]);
    }
    axis_point = apex - apex.dot(d) * d;
  }
  t.radius = std::max(radius, 0.0);
  t.centre = axis_point + (t.support - t.radius) * d;
  return t;
}

}  // namespace

std::vector<Finger> InferFingers(const Hand& hand, std::vector<std::string>* why) {
  std::vector<Finger> out;
  const HandState s = ForwardKinematics(hand, hand.open_pose, Eigen::Isometry3d::Identity());
  std::vector<int> children(hand.links.size(), 0);  // child joints per link
  for (const HandJoint& j : hand.joints) ++children[j.parent_link];
  for (size_t leaf = 1; leaf < hand.links.size(); ++leaf) {
    if (children[leaf] > 0) continue;
    const std::string leaf_name = hand.links[leaf].name;
    // Up from the leaf to where the tree branches: a finger has a movable joint of its own there.
    int geometry_link = -1, distal_joint = -1;
    bool own_motion = false;
    for (int l = static_cast<int>(leaf); l > 0;) {
      if (geometry_link < 0 && !hand.links[l].collision.empty()) geometry_link = l;
      const int j = hand.links[l].parent_joint;
      if (hand.joints[j].type != JointType::kFixed) {
        own_motion = true;
        if (distal_joint < 0 && geometry_link >= 0) distal_joint = j;
      }
      l = hand.joints[j].parent_link;
      if (children[l] > 1) break;
    }
    if (!own_motion) {
      if (why) why->push_back("link '" + leaf_name + "' is not a fingertip: no movable joint between it and the palm");
      continue;
    }
    if (geometry_link < 0 || distal_joint < 0) {
      if (why)
        why->push_back("link '" + leaf_name +
                       "' is not a fingertip: its finger has no collision geometry below its last joint");
      continue;
    }
    // The finger's direction at its end: from the distal joint to the tip link's geometry.
    const Eigen::Isometry3d T = s.link_pose[geometry_link];
    const Eigen::Vector3d joint_local = T.inverse() * s.joint_origin[distal_joint];
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    int count = 0;
    for (const LinkCollision& c : hand.links[geometry_link].collision) {
      const TriangleMesh m = ShapeMesh(c.shape, 16);
      for (Eigen::Index i = 0; i < m.vertices.cols(); ++i, ++count) centroid += c.origin * m.vertices.col(i);
    }
    centroid /= std::max(count, 1);
    Eigen::Vector3d d = centroid - joint_local;
    if (d.norm() < 1e-6) {
      // Geometry centred on the joint: the direction the chain runs in at the open pose.
      d = T.inverse().linear() *
          (s.joint_origin[distal_joint] - s.link_pose[hand.joints[distal_joint].parent_link].translation());
    }
    if (d.norm() < 1e-9) {
      if (why)
        why->push_back("link '" + leaf_name + "' is not a fingertip: no direction from joint '" +
                       hand.joints[distal_joint].name + "'");
      continue;
    }
    d.normalize();
    TipSphere best;
    for (const LinkCollision& c : hand.links[geometry_link].collision) {
      const TipSphere t = FitTip(c, d);
      if (t.support > best.support) best = t;
    }
    Finger f;
    f.name = leaf_name;
    f.tip_link = geometry_link;
    f.tip_point = best.centre;
    f.tip_radius = best.radius;
    out.push_back(f);
    if (why) {
      std::ostringstream m;
      m << "finger '" << f.name << "': tip on link '" << hand.links[geometry_link].name << "'"
        << (geometry_link != static_cast<int>(leaf) ? " (the leaf has no collision geometry)" : "") << ", point "
        << Vec(f.tip_point) << ", radius " << f.tip_radius
        << " m: the end of its collision geometry farthest from joint '" << hand.joints[distal_joint].name << "'";
      why->push_back(m.str());
    }
  }
  return out;
}

PalmFrame InferPalm(const Hand& hand) {
  if (hand.fingers.empty()) throw Error("hand '" + hand.name + "': no fingers, so no palm to infer");
  PalmFrame p;
  p.link = hand.PalmLink();
  const int F = static_cast<int>(hand.fingers.size());
  // The mean fingertip with the fingers' own joints at mid-range (shared ones, a wrist or a
  // coupled spread, where the open pose has them): where flexing takes the tips.
  Eigen::VectorXd mid = hand.open_pose;
  for (const Finger& f : hand.fingers) {
    for (int d : f.own_dofs) mid[d] = 0.5 * (hand.dof(d).lower + hand.dof(d).upper);
  }
  const HandState sm = ForwardKinematics(hand, mid, Eigen::Isometry3d::Identity());
  const HandState so = ForwardKinematics(hand, hand.open_pose, Eigen::Isometry3d::Identity());
  Eigen::Vector3d grasp_center = Eigen::Vector3d::Zero(), bases = Eigen::Vector3d::Zero(),
                  tips = Eigen::Vector3d::Zero();
  for (const Finger& f : hand.fingers) {
    grasp_center += sm.link_pose[f.tip_link] * f.tip_point;
    bases += so.joint_origin[hand.dof_joint[f.own_dofs.front()]];
    tips += so.link_pose[f.tip_link] * f.tip_point;
  }
  grasp_center /= F;
  bases /= F;
  tips /= F;
  // The fingers' open direction, and the way flexing moves the tips across it.
  p.finger_dir = tips - bases;
  if (p.finger_dir.norm() < 1e-9) p.finger_dir = Eigen::Vector3d::UnitX();
  p.finger_dir.normalize();
  // How parallel the open fingers are: |mean of their unit directions|, 1 for parallel fingers.
  Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
  for (const Finger& f : hand.fingers) {
    const Eigen::Vector3d u =
        so.link_pose[f.tip_link] * f.tip_point - so.joint_origin[hand.dof_joint[f.own_dofs.front()]];
    if (u.norm() > 1e-9) mean_dir += u.normalized() / F;
  }
  p.parallel = mean_dir.norm();
  Eigen::Vector3d toward = grasp_center - tips;
  toward -= toward.dot(p.finger_dir) * p.finger_dir;
  if (p.parallel >= kParallelFingers && toward.norm() >= 0.25 * (grasp_center - tips).norm()) {
    // Parallel fingers flexing one way (a human-like hand): the palm faces the way flexing
    // moves the tips, across the fingers' direction.
  } else {
    // Fingers spread around the palm (opposed, radial): it faces where they meet when flexed.
    toward = grasp_center - bases;
  }
  p.normal = toward.norm() > 1e-9 ? toward.normalized() : Eigen::Vector3d(p.finger_dir.unitOrthogonal());
  p.finger_dir -= p.finger_dir.dot(p.normal) * p.normal;
  p.finger_dir = p.finger_dir.norm() > 1e-6 ? p.finger_dir.normalized() : Eigen::Vector3d(p.normal.unitOrthogonal());
  // The palm's face: the palm link's collision geometry as far as it reaches along the normal,
  // at the fingers' bases.
  double front = bases.dot(p.normal);
  for (const LinkCollision& c : hand.links[p.link].collision) {
    const TriangleMesh m = ShapeMesh(c.shape, 16);
    for (Eigen::Index i = 0; i < m.vertices.cols(); ++i) {
      front = std::max(front, (so.link_pose[p.link] * (c.origin * m.vertices.col(i))).dot(p.normal));
    }
  }
  p.face = bases + (front - bases.dot(p.normal)) * p.normal;
  for (const Finger& f : hand.fingers)
    p.reach = std::max(p.reach, (so.link_pose[f.tip_link] * f.tip_point - p.face).dot(p.normal));
  return p;
}

}  // namespace tvmmp::geometry
