#include "tvmmp/planner/servo.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tvmmp/error.h"
#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/metric/linear_program.h"

namespace tvmmp::planner {

namespace {

// Coefficients collected for LinearProgram::LoadMatrix.
struct Triplets {
  std::vector<int> row, col;
  std::vector<double> value;
  void Add(int r, int c, double x) {
    if (x == 0.0) return;
    row.push_back(r);
    col.push_back(c);
    value.push_back(x);
  }
};

}  // namespace

HoldingForces SolveHoldingForces(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                                 const Eigen::Matrix<double, 6, 1>& load, const Eigen::VectorXd& g,
                                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int sides) {
  const int F = static_cast<int>(contacts.size()), n = static_cast<int>(g.size());
  if (lower.size() != n || upper.size() != n) throw Error("holding forces: torque bounds do not match the joints");
  HoldingForces out;
  out.forces.assign(contacts.size(), Eigen::Vector3d::Zero());
  out.torque = g;
  if (F == 0) return out;
  // Rows: 6 of equilibrium; per contact its pyramid's faces and its normal row (frictionless:
  // two tangent rows and the normal row); one torque row per joint.
  int rows = 6;
  for (const HoldingContact& c : contacts) {
    if (c.jacobian.rows() != 3 || c.jacobian.cols() != n) throw Error("holding forces: a contact Jacobian is not 3 x joints");
    rows += c.mu > 0 ? sides + 1 : 3;
  }
  const int torque_row = rows, margin = 3 * F;  // columns: f_1..f_F, then s
  rows += n;
  LinearProgram lp;
  lp.Reset(rows, 3 * F + 1);
  Triplets a;
  int r = 6;
  for (int i = 0; i < F; ++i) {
    const HoldingContact& c = contacts[i];
    const Eigen::Vector3d arm = c.point - p_O;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k), moment = arm.cross(e);
      a.Add(k, 3 * i + k, 1.0);
      for (int m = 0; m < 3; ++m) a.Add(3 + m, 3 * i + k, moment[m]);
    }
    Contact frame;
    frame.normal = c.normal;
    const MatrixXd T = ContactTangents(frame, 3);
    if (c.mu > 0) {
      const MatrixXd V = FrictionPyramid(c.normal, T, c.mu, sides, FrictionCone::kInscribed);
      for (int k = 0; k < sides; ++k, ++r) {  // V_k f + s <= 0
        for (int m = 0; m < 3; ++m) a.Add(r, 3 * i + m, V(k, m));
        a.Add(r, margin, 1.0);
        lp.SetRowBounds(r, -INFINITY, 0.0);
      }
    } else {
      for (int k = 0; k < 2; ++k, ++r) {  // no tangential force
        for (int m = 0; m < 3; ++m) a.Add(r, 3 * i + m, T(k, m));
        lp.SetRowBounds(r, 0.0, 0.0);
      }
    }
    for (int m = 0; m < 3; ++m) a.Add(r, 3 * i + m, -c.normal[m]);  // s - n.f <= 0
    a.Add(r, margin, 1.0);
    lp.SetRowBounds(r++, -INFINITY, 0.0);
    for (int j = 0; j < n; ++j) {
      for (int m = 0; m < 3; ++m) a.Add(torque_row + j, 3 * i + m, c.jacobian(m, j));
    }
  }
  for (int k = 0; k < 6; ++k) lp.SetRowBounds(k, -load[k], -load[k]);
  for (int j = 0; j < n; ++j) lp.SetRowBounds(torque_row + j, lower[j] - g[j], upper[j] - g[j]);
  for (int c = 0; c < 3 * F; ++c) lp.SetColBounds(c, -INFINITY, INFINITY);
  lp.SetColBounds(margin, 0.0, 1e3);
  lp.SetObjective(margin, 1.0);
  lp.SetMaximize(true);
  lp.LoadMatrix(a.row, a.col, a.value);
  if (lp.Solve().status != LpStatus::kOptimal) return out;
  for (int i = 0; i < F; ++i) {
    out.forces[i] = Eigen::Vector3d(lp.col_value(3 * i), lp.col_value(3 * i + 1), lp.col_value(3 * i + 2));
    out.torque += contacts[i].jacobian.transpose() * out.forces[i];
  }
  out.margin = lp.col_value(margin);
  out.ok = true;
  return out;
}

std::vector<HoldingContact> FingerContacts(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                                           const std::vector<int>& links, const std::vector<Eigen::Vector3d>& points,
                                           const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& mu) {
  const geometry::HandState s = geometry::ForwardKinematics(hand, q, base);
  std::vector<HoldingContact> out;
  for (size_t i = 0; i < links.size(); ++i) {
    out.push_back({points[i], normals[i], geometry::PointJacobian(hand, s, links[i], points[i]), mu[i]});
  }
  return out;
}

SqueezeTarget Squeeze(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                      const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                      const Eigen::Vector3d& com_world, double mass, bool weight, const SqueezeOptions& options) {
  const int n = hand.num_dofs();
  const Eigen::VectorXd g = geometry::GravityTorque(hand, geometry::ForwardKinematics(hand, q, base));
  Eigen::VectorXd lower(n), upper(n);
  for (int j = 0; j < n; ++j) {
    lower[j] = -geometry::TorqueLimit(hand.dof(j).range, false, 0.0);
    upper[j] = geometry::TorqueLimit(hand.dof(j).range, true, 0.0);
  }
  Eigen::Matrix<double, 6, 1> load = Eigen::Matrix<double, 6, 1>::Zero();
  if (weight) {
    load[2] = -mass * geometry::kGravity;
    load.tail<3>() = (com_world - p_O).cross(Eigen::Vector3d(load.head<3>()));
  }
  SqueezeTarget t;
  t.holding = SolveHoldingForces(contacts, p_O, load, g, options.budget * lower, options.budget * upper, options.sides);
  if (!t.holding.ok) t.holding = SolveHoldingForces(contacts, p_O, load, g, lower, upper, options.sides);
  if (!t.holding.ok && !contacts.empty()) {
    t.notes.push_back("no contact forces hold the object's weight within the torque limits at rest: the squeeze targets hold "
                      "the fingers' own links only");
  }
  const Eigen::VectorXd K = hand.ServoStiffnesses(), qlo = hand.LowerLimits(), qhi = hand.UpperLimits();
  t.q = q + t.holding.torque.cwiseQuotient(K);
  for (int j = 0; j < n; ++j) {
    const double past = t.q[j] > qhi[j] ? t.q[j] - qhi[j] : t.q[j] < qlo[j] ? qlo[j] - t.q[j] : 0.0;
    if (past <= 0.0) continue;
    char buf[300];
    std::snprintf(buf, sizeof(buf),
                  "joint '%s': the squeeze target is %.3g past its %s limit (the servo presses the joint into its stop "
                  "there; a servo that clamps its goal to the limit presses up to %.3g N m less)",
                  hand.dof(j).name.c_str(), past, t.q[j] > qhi[j] ? "upper" : "lower", past * K[j]);
    t.notes.push_back(buf);
  }
  return t;
}

}  // namespace tvmmp::planner
