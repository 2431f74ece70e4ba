// The paper's hand as metric/spec.md section 7 reads it, for tests and benchmarks of the metric: 4 fingers
// x 4 joints (abduction about world z, then three parallel flexion joints), links 0.1 m and
// 0.051 kg as segments, RE 25 + 1:40 at every joint. Kinematics here are the minimum the metric's
// tests need; the hand-model library in geometry/ is the general implementation.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <string>

#include "tvmmp/metric/grasp_system.h"

namespace tvmmp::testing {

struct PaperFinger {
  Eigen::Vector3d base;
  Eigen::Vector3d heading;  // direction at q = 0 (horizontal)
  static constexpr double kLink = 0.1, kMass = 0.051, kG = 9.81;

  // Joint origins and flexion axis for angles q; link k runs from joint k+1 to k+2 (k = 0..2).
  void Frames(const Eigen::Vector4d& q, Eigen::Vector3d o[4], Eigen::Vector3d dir[3], Eigen::Vector3d* flex) const {
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d h = Eigen::AngleAxisd(q[0], z) * heading;
    *flex = h.cross(z);  // positive flexion turns h towards +z
    double a = 0.0;
    o[0] = o[1] = base;
    for (int k = 0; k < 3; ++k) {
      a += q[k + 1];
      dir[k] = std::cos(a) * h + std::sin(a) * z;
      if (k < 2) o[k + 2] = o[k + 1] + kLink * dir[k];
    }
  }
  // Point at distance s along link k.
  Eigen::Vector3d Point(const Eigen::Vector4d& q, int k, double s) const {
    Eigen::Vector3d o[4], dir[3], flex;
    Frames(q, o, dir, &flex);
    return o[k + 1] + s * dir[k];
  }
  // 3 x 4 Jacobian of that material point.
  Eigen::Matrix<double, 3, 4> Jacobian(const Eigen::Vector4d& q, int k, double s) const {
    Eigen::Vector3d o[4], dir[3], flex;
    Frames(q, o, dir, &flex);
    const Eigen::Vector3d p = o[k + 1] + s * dir[k];
    Eigen::Matrix<double, 3, 4> J = Eigen::Matrix<double, 3, 4>::Zero();
    J.col(0) = Eigen::Vector3d::UnitZ().cross(p - o[0]);
    for (int j = 1; j <= k + 1; ++j) J.col(j) = flex.cross(p - o[j]);
    return J;
  }
  // g_f: joint torques holding the three links (centre of mass at mid-link) against gravity.
  Eigen::Vector4d GravityTorque(const Eigen::Vector4d& q) const {
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    for (int k = 0; k < 3; ++k) g += Jacobian(q, k, kLink / 2).transpose() * Eigen::Vector3d(0, 0, kMass * kG);
    return g;
  }
  // Damped least squares on the point (k, s) reaching `target`.
  Eigen::Vector4d Solve(const Eigen::Vector3d& target, int k, double s, Eigen::Vector4d q) const {
    for (int it = 0; it < 500; ++it) {
      const Eigen::Vector3d e = target - Point(q, k, s);
      if (e.norm() < 1e-12) break;
      const Eigen::Matrix<double, 3, 4> J = Jacobian(q, k, s);
      q += J.transpose() * (J * J.transpose() + 1e-6 * Eigen::Matrix3d::Identity()).ldlt().solve(e);
    }
    return q;
  }
};

inline std::array<PaperFinger, 4> PaperHand() {
  return {PaperFinger{{-0.1, 0, 0}, {1, 0, 0}}, PaperFinger{{0.05, 0.1, 0}, {0, -1, 0}},
          PaperFinger{{0.05, 0, 0}, {1, 0, 0}}, PaperFinger{{0.05, -0.1, 0}, {0, 1, 0}}};
}

/// Case 2's initial grasp (metric/spec.md section 7) with the ball lifted by `lift` m: F1 and F3 hold the
/// ball by their fingertips (F-points), F2 and F4 touch it at the end of their second links
/// (`side_state`: S with the paper's slip rule, or N), the ball-base D-point while lift == 0.
inline GraspSystem PaperCase2(ContactState side_state, double lift = 0.0, double mu = 0.3, double mg = 1.0) {
  const auto hand = PaperHand();
  const Eigen::Vector3d center(0, 0, 0.1 + lift);
  const Eigen::Vector3d contacts[4] = {
      {-0.077, 0, 0.036}, {0.033, 0.083, 0.14}, {0.097, 0, 0.074}, {0.033, -0.083, 0.14}};
  const int link[4] = {2, 1, 2, 1};
  const Eigen::Vector4d start[4] = {{0, 0.3, 2.0, 1.5}, {0, 1.2, 1.0, 0.5}, {0, 0.6, 1.8, 1.2}, {0, 1.2, 1.0, 0.5}};
  GraspSystem s;
  s.dimension = 3;
  s.object_origin = center;
  s.friction_cone_sides = 16;
  s.ranges = {OperatingRange::Uniform({{0, 0}, {1.052, 0}, {1.052, 22.25}, {0, 25.03}})};
  s.range_names = {"re25_g40"};
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d p = contacts[f] + Eigen::Vector3d(0, 0, lift);
    const Eigen::Vector4d q = hand[f].Solve(p, link[f], PaperFinger::kLink, start[f]);
    const Eigen::Vector4d g = hand[f].GravityTorque(q);
    for (int j = 0; j < 4; ++j) {
      s.joints.push_back({"f" + std::to_string(f + 1) + "_j" + std::to_string(j + 1), 0, g[j]});
    }
    Contact c;
    c.name = "f" + std::to_string(f + 1);
    c.state = (f == 1 || f == 3) ? side_state : ContactState::kF;
    c.mu = mu;
    c.position = hand[f].Point(q, link[f], PaperFinger::kLink);
    c.normal = (center - c.position).normalized();
    c.jacobian = MatrixXd::Zero(3, 16);
    c.jacobian.block<3, 4>(0, 4 * f) = hand[f].Jacobian(q, link[f], PaperFinger::kLink);
    s.contacts.push_back(c);
  }
  if (lift == 0.0) {
    Contact base;
    base.name = "base";
    base.state = ContactState::kD;
    base.position = VectorXd::Zero(3);
    base.normal = Eigen::Vector3d::UnitZ();
    base.environment = true;
    s.contacts.push_back(base);
  }
  VectorXd w = VectorXd::Zero(6);
  w[2] = -mg;
  s.refs = {w};
  VectorXd r(6);
  for (auto [x, y] : {std::pair{1, 1}, {1, -1}, {-1, 1}, {-1, -1}}) {
    r << x, y, 1, 0, 0, 0;
    s.rvds.push_back(r);
  }
  s.rvds.push_back(VectorXd::Zero(6));
  if (side_state == ContactState::kS) {
    VectorXd up = VectorXd::Zero(6);
    up[2] = 1.0;
    SetSlipFromIntendedTwist(&s, up);
  }
  s.Finalize();
  return s;
}

/// A grasp for benchmarks and tests: `fingers` copies of the paper's finger (4 joints, RE 25)
/// standing evenly around the z axis at 0.15 m, each holding a ball of radius 0.1 m centred at
/// (0, 0, 0.12) by its fingertip (F-point, mu) 0.2 rad below the equator; the weight mg is the
/// one REFS vertex; pyramids of `sides` sides.
inline GraspSystem RingGrasp(int fingers, int sides, double mu = 0.3, double mg = 1.0) {
  const Eigen::Vector3d center(0, 0, 0.12);
  GraspSystem s;
  s.dimension = 3;
  s.object_origin = center;
  s.friction_cone_sides = sides;
  s.ranges = {OperatingRange::Uniform({{0, 0}, {1.052, 0}, {1.052, 22.25}, {0, 25.03}})};
  s.range_names = {"re25_g40"};
  const int M = 4 * fingers;
  for (int f = 0; f < fingers; ++f) {
    const double az = 2.0 * M_PI * f / fingers;
    const Eigen::Vector3d radial(std::cos(az), std::sin(az), 0.0);
    const PaperFinger finger{0.15 * radial, -radial};
    const double el = -0.2;
    const Eigen::Vector3d target = center + 0.1 * (std::cos(el) * radial + std::sin(el) * Eigen::Vector3d::UnitZ());
    const Eigen::Vector4d q = finger.Solve(target, 2, PaperFinger::kLink, Eigen::Vector4d(0, 0.9, 1.6, 1.4));
    const Eigen::Vector4d g = finger.GravityTorque(q);
    for (int j = 0; j < 4; ++j) {
      s.joints.push_back({"f" + std::to_string(f + 1) + "_j" + std::to_string(j + 1), 0, g[j]});
    }
    Contact c;
    c.name = "f" + std::to_string(f + 1);
    c.state = ContactState::kF;
    c.mu = mu;
    c.position = finger.Point(q, 2, PaperFinger::kLink);
    c.normal = (center - c.position).normalized();
    c.jacobian = MatrixXd::Zero(3, M);
    c.jacobian.block<3, 4>(0, 4 * f) = finger.Jacobian(q, 2, PaperFinger::kLink);
    s.contacts.push_back(c);
  }
  VectorXd w = VectorXd::Zero(6);
  w[2] = -mg;
  s.refs = {w};
  VectorXd up = VectorXd::Zero(6);
  up[2] = 1.0;
  s.rvds = {up};
  s.Finalize();
  return s;
}

}  // namespace tvmmp::testing
