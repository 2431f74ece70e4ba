// Grasp systems for the metric tests: hand-made analytic cases and seeded random spatial grasps.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <random>

#include "tvmmp/metric/grasp_system.h"

namespace tvmmp::testing {

/// The RE 25 + 1:40 continuous operating range of metric/spec.md section 3.
inline OperatingRange Re25Range() { return OperatingRange::Uniform({{0, 0}, {1.052, 0}, {1.052, 22.25}, {0, 25.03}}); }

inline OperatingRange BoxRange(double torque, double speed) {
  return OperatingRange::Uniform({{0, 0}, {torque, 0}, {torque, speed}, {0, speed}});
}

inline VectorXd Vec(std::initializer_list<double> v) {
  VectorXd x(v.size());
  int i = 0;
  for (double e : v) x[i++] = e;
  return x;
}

/// Seeded random spatial grasp: `fingers` fingers of 3 joints, each touching a ball of radius
/// 0.05 m at a point of its upper hemisphere-ish band with an F-point whose normal points to
/// the centre; RE 25-like ranges; one REFS vertex (the weight, 1 N) and 4 RVDS vertices.
/// Contacts are spread around the ball so that most instances hold the load.
struct RandomGraspOptions {
  int fingers = 3;
  int joints_per_finger = 3;
  double mu = 0.5;
  bool gravity_torque = true;
  bool explicit_tangents = false;
};

inline GraspSystem RandomSpatialGrasp(std::mt19937& rng, const RandomGraspOptions& o = {}) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GraspSystem s;
  s.dimension = 3;
  s.object_origin = Vec({0.1 * u(rng), 0.1 * u(rng), 0.1 + 0.05 * u(rng)});
  s.ranges = {Re25Range()};
  s.range_names = {"re25_g40"};
  const int M = o.fingers * o.joints_per_finger;
  for (int j = 0; j < M; ++j) {
    s.joints.push_back({"j" + std::to_string(j), 0, o.gravity_torque ? 0.05 * u(rng) : 0.0});
  }
  for (int f = 0; f < o.fingers; ++f) {
    // Azimuth spread evenly with jitter, elevation between -30 and +30 degrees.
    const double az = 2.0 * M_PI * (f + 0.3 * u(rng)) / o.fingers;
    const double el = 0.5 * u(rng);
    const Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    Contact c;
    c.name = "c" + std::to_string(f);
    c.state = ContactState::kF;
    c.position = s.object_origin + 0.05 * dir;
    c.normal = -dir;
    c.mu = o.mu;
    c.jacobian = MatrixXd::Zero(3, M);
    for (int j = 0; j < o.joints_per_finger; ++j) {
      for (int r = 0; r < 3; ++r) c.jacobian(r, f * o.joints_per_finger + j) = 0.1 * u(rng);
    }
    if (o.explicit_tangents) c.tangents = ContactTangents(c, 3);
    s.contacts.push_back(c);
  }
  s.refs = {Vec({0, 0, -1.0, 0, 0, 0})};
  for (int l = 0; l < 4; ++l) {
    s.rvds.push_back(Vec({u(rng), u(rng), u(rng), 0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)}));
  }
  s.Finalize();
  return s;
}

/// The whole scene moved rigidly by (R, t): positions, normals, tangents, Jacobians, slips,
/// wrenches and twists all rotate; positions and the origin translate.
inline GraspSystem Transformed(const GraspSystem& s, const Matrix3d& R, const Vector3d& t) {
  GraspSystem m = s;
  m.object_origin = R * s.object_origin + t;
  for (Contact& c : m.contacts) {
    c.position = R * c.position + t;
    c.normal = R * c.normal;
    if (c.tangents.size() > 0) c.tangents = c.tangents * R.transpose();
    c.jacobian = R * c.jacobian;
    if (c.slip.size() > 0) c.slip = R * c.slip;
  }
  auto rotate6 = [&](VectorXd& v) {
    v.head<3>() = R * v.head<3>();
    v.tail<3>() = R * v.tail<3>();
  };
  for (VectorXd& w : m.refs) rotate6(w);
  for (VectorXd& r : m.rvds) rotate6(r);
  for (VectorXd& a : m.rvds_cone) rotate6(a);  // A R^T as rows: (R a) for orthonormal R
  m.Finalize();
  return m;
}

/// Seeded random grasp for the velocity polytope: 3 fingers touching a ball (radius 0.02 to
/// 0.1 m) with F-points, finger f with joints[f] joints (1 to 3). A finger with fewer than 3
/// joints keeps its contact point on a curve or surface, so S_ov spans k = 6 - sum(3 - joints)
/// dimensions (generically; ExpectedDimension computes it). Every joint has its own RE 25-like
/// range, its torque and speed scaled by 10^u, u uniform in [-spread/2, spread/2]: S_ov is then
/// up to 10^spread longer in some direction than in another. One REFS vertex (the weight, 1 N).
inline GraspSystem RandomPolytopeGrasp(std::mt19937& rng, const std::array<int, 3>& joints, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GraspSystem s;
  s.dimension = 3;
  s.friction_cone_sides = 8;
  s.object_origin = Vec({0.05 * u(rng), 0.05 * u(rng), 0.1 + 0.02 * u(rng)});
  const double radius = 0.06 + 0.04 * u(rng);
  int M = 0;
  for (int n : joints) M += n;
  for (int j = 0; j < M; ++j) {
    const double ts = std::pow(10.0, 0.5 * spread * u(rng)), ws = std::pow(10.0, 0.5 * spread * u(rng));
    s.ranges.push_back(OperatingRange::Uniform({{0, 0}, {1.052 * ts, 0}, {1.052 * ts, 22.25 * ws}, {0, 25.03 * ws}}));
    s.range_names.push_back("r" + std::to_string(j));
    s.joints.push_back({"j" + std::to_string(j), j, 0.02 * u(rng)});
  }
  int col = 0;
  for (int f = 0; f < 3; ++f) {
    const double az = 2.0 * M_PI * (f + 0.25 * u(rng)) / 3.0, el = -0.3 + 0.3 * u(rng);
    const Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    Contact c;
    c.name = "c" + std::to_string(f);
    c.state = ContactState::kF;
    c.position = s.object_origin + radius * dir;
    c.normal = -dir;
    c.mu = 0.6;
    c.jacobian = MatrixXd::Zero(3, M);
    for (int j = 0; j < joints[f]; ++j, ++col) {
      for (int r = 0; r < 3; ++r) c.jacobian(r, col) = 0.1 * u(rng);
    }
    s.contacts.push_back(c);
  }
  s.refs = {Vec({0, 0, -1.0, 0, 0, 0})};
  s.rvds = {Vec({0, 0, 1, 0, 0, 0})};
  s.Finalize();
  return s;
}

/// Seeded random grasp of the kind users bring to the polytope (issue 33's mix): 4 fingers of 3
/// or 4 joints (12 to 16) touching a ball (radius 0.03 to 0.08 m), each contact F (half of
/// them), N, S (a random tangential slip) or D, the first two always F; every joint its own
/// four-quadrant range (braking up to twice the motoring torque), torques and speeds spread
/// over 10^spread; REFS the weight (1 N) and, with `two_refs`, a 0.5 N side push too. Some draws
/// cannot hold their REFS or are unbounded: the caller draws again.
inline GraspSystem RandomMixedGrasp(std::mt19937& rng, double spread, bool two_refs) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> p(0.0, 1.0);
  GraspSystem s;
  s.dimension = 3;
  s.friction_cone_sides = 8;
  s.object_origin = Vec({0.05 * u(rng), 0.05 * u(rng), 0.1 + 0.02 * u(rng)});
  const double radius = 0.055 + 0.025 * u(rng);
  std::array<int, 4> joints;
  int M = 0;
  for (int& n : joints) M += n = p(rng) < 0.5 ? 3 : 4;
  for (int j = 0; j < M; ++j) {
    const double ts = std::pow(10.0, 0.5 * spread * u(rng)), ws = std::pow(10.0, 0.5 * spread * u(rng));
    const double brake = 1.0 + p(rng);
    const OperatingRange::Polygon drive = {{0, 0}, {1.052 * ts, 0}, {1.052 * ts, 22.25 * ws}, {0, 25.03 * ws}};
    const OperatingRange::Polygon braking = {{0, 0}, {1.052 * brake * ts, 0}, {0, 25.03 * ws}};
    s.ranges.push_back(OperatingRange::PerQuadrant({drive, braking, braking, drive}));
    s.range_names.push_back("r" + std::to_string(j));
    s.joints.push_back({"j" + std::to_string(j), j, 0.02 * u(rng)});
  }
  int col = 0;
  for (int f = 0; f < 4; ++f) {
    const double az = 2.0 * M_PI * (f + 0.25 * u(rng)) / 4.0, el = -0.3 + 0.4 * u(rng);
    const Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    Contact c;
    c.name = "c" + std::to_string(f);
    const double x = p(rng);
    c.state = f < 2 || x < 0.5 ? ContactState::kF
              : x < 0.7        ? ContactState::kN
              : x < 0.85       ? ContactState::kS
                               : ContactState::kD;
    c.position = s.object_origin + radius * dir;
    c.normal = -dir;
    c.mu = 0.3 + 0.4 * p(rng);
    c.jacobian = MatrixXd::Zero(3, M);
    for (int j = 0; j < joints[f]; ++j, ++col) {
      for (int r = 0; r < 3; ++r) c.jacobian(r, col) = 0.1 * u(rng);
    }
    if (c.state == ContactState::kS) {
      const Vector3d t = dir.cross(Vector3d(u(rng), u(rng), u(rng))).normalized();
      c.slip = t;
    }
    s.contacts.push_back(c);
  }
  s.refs = {Vec({0, 0, -1.0, 0, 0, 0})};
  if (two_refs) s.refs.push_back(Vec({0.5, 0, -1.0, 0, 0, 0}));
  s.rvds = {Vec({0, 0, 1, 0, 0, 0})};
  s.Finalize();
  return s;
}

/// The dimension of the twists F-points allow: rdot with G_i^T rdot in range(J_i) for every
/// F-point i (rank of the stacked constraints, relative threshold 1e-9).
inline int ExpectedDimension(const GraspSystem& s) {
  const int D = s.twist_dim();
  MatrixXd C(0, D);
  for (const Contact& c : s.contacts) {
    if (c.state != ContactState::kF) continue;
    const MatrixXd Gt = GraspBlock(c.position, s.object_origin).transpose();  // d x D
    const Eigen::JacobiSVD<MatrixXd> svd(c.jacobian, Eigen::ComputeFullU);
    int r = 0;
    for (int i = 0; i < svd.singularValues().size(); ++i) r += svd.singularValues()[i] > 1e-9 * svd.singularValues()[0];
    const MatrixXd perp = svd.matrixU().rightCols(c.jacobian.rows() - r);  // range(J)'s complement
    C.conservativeResize(C.rows() + perp.cols(), Eigen::NoChange);
    C.bottomRows(perp.cols()) = perp.transpose() * Gt;
  }
  if (C.rows() == 0) return D;
  const Eigen::JacobiSVD<MatrixXd> svd(C);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i)
    rank += svd.singularValues()[i] > 1e-9 * svd.singularValues()[0];
  return D - rank;
}

}  // namespace tvmmp::testing
