#include "tvmmp/planner/servo.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tvmmp/error.h"
#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/metric/linear_program.h"
#include "tvmmp/planner/task.h"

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

namespace {

// [I; [r]x] per contact: the 6 x 3F map of contact forces to the wrench about p_O.
Eigen::MatrixXd GraspMap(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(6, 3 * static_cast<int>(contacts.size()));
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Vector3d r = contacts[i].point - p_O;
    G.block<3, 3>(0, 3 * i).setIdentity();
    G.block<3, 3>(3, 3 * i) << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  }
  return G;
}

// The contacts' Jacobians stacked, 3F x n.
Eigen::MatrixXd Stacked(const std::vector<HoldingContact>& contacts, int n) {
  Eigen::MatrixXd J(3 * static_cast<int>(contacts.size()), n);
  for (size_t i = 0; i < contacts.size(); ++i) J.middleRows(3 * i, 3) = contacts[i].jacobian;
  return J;
}

// One set of pyramid, normal and torque rows of the holding LP, for forces M f + b.
struct Scenario {
  Eigen::MatrixXd M;  // empty: the identity (and b = 0)
  Eigen::VectorXd b;
  Eigen::VectorXd lower, upper;  // torque bounds
};

}  // namespace

ScaledForces ForcesAtServoScale(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                                const Eigen::Matrix<double, 6, 1>& load, const Eigen::VectorXd& g,
                                const Eigen::VectorXd& stiffness, double alpha, double pad_compliance) {
  const int n = static_cast<int>(g.size()), m = 3 * static_cast<int>(contacts.size());
  if (stiffness.size() != n || !(stiffness.array() > 0).all() || !(alpha > 0) || !(pad_compliance > 0))
    throw Error(
        "servo model: the stiffness must be positive, one per joint, and the scale and pad compliance positive");
  // With the targets set for f at K, at stiffness alpha K the joints settle where
  //   alpha K (K^-1 (J^T f + g) - dq) = J^T f' + g,
  // the fingertips move with the object (J dq = G^T dx + c (f' - f), c the pads' compliance),
  // and the object is in equilibrium again (G f' = -load). With C = J K^-1 J^T, e = J K^-1 g:
  //   (C + alpha c) f' = alpha (C + c) f + (alpha - 1) e - alpha G^T dx.
  const Eigen::MatrixXd J = Stacked(contacts, n), G = GraspMap(contacts, p_O);
  const Eigen::VectorXd Kinv = stiffness.cwiseInverse();
  const Eigen::MatrixXd C = J * Kinv.asDiagonal() * J.transpose();
  const Eigen::VectorXd e = J * Kinv.cwiseProduct(g);
  const double c = pad_compliance * std::max(C.trace() / m, 1e-12);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m, m);
  const Eigen::LDLT<Eigen::MatrixXd> A((C + alpha * c * I).eval());
  const Eigen::MatrixXd B = A.solve(I);
  // Equilibrium fixes dx: f' = (I - P G) B u - P load, P = B G^T (G B G^T)^+; the pseudo-inverse
  // leaves motions the contacts do not resist (two contacts turning about their line) free.
  const Eigen::MatrixXd GBG = G * B * G.transpose();
  const Eigen::MatrixXd GBGinv = GBG.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::MatrixXd P = B * G.transpose() * GBGinv;
  const Eigen::MatrixXd Q = (I - P * G) * B;
  // dx = (alpha G B G^T)^+ (G B u + load), u = alpha (C + c) f + (alpha - 1) e.
  const Eigen::MatrixXd S = GBGinv * G * B / alpha;
  return {alpha * Q * (C + c * I), (alpha - 1.0) * Q * e - P * load, alpha * S * (C + c * I),
          (alpha - 1.0) * S * e + GBGinv * load / alpha};
}

HoldingForces SolveHoldingForces(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                                 const Eigen::Matrix<double, 6, 1>& load, const Eigen::VectorXd& g,
                                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int sides,
                                 const ServoModel* servo) {
  const int F = static_cast<int>(contacts.size()), n = static_cast<int>(g.size());
  if (lower.size() != n || upper.size() != n) throw Error("holding forces: torque bounds do not match the joints");
  HoldingForces out;
  out.forces.assign(contacts.size(), Eigen::Vector3d::Zero());
  out.torque = g;
  if (F == 0) return out;
  for (const HoldingContact& c : contacts) {
    if (c.jacobian.rows() != 3 || c.jacobian.cols() != n)
      throw Error("holding forces: a contact Jacobian is not 3 x joints");
  }
  std::vector<Scenario> scenarios = {{Eigen::MatrixXd(), Eigen::VectorXd(), lower, upper}};
  if (servo != nullptr) {
    if (servo->lower.size() != n || servo->upper.size() != n)
      throw Error("holding forces: servo torque bounds do not match the joints");
    for (const HoldingContact& c : contacts) {
      if (!(c.mu > 0)) throw Error("holding forces: the servo model needs frictional contacts (they stick)");
    }
    for (double alpha : servo->scales) {
      ScaledForces s = ForcesAtServoScale(contacts, p_O, load, g, servo->stiffness, alpha, servo->pad_compliance);
      scenarios.push_back({std::move(s.M), std::move(s.b), servo->lower, servo->upper});
    }
  }
  // Columns: f_1..f_F, then the margin s. Rows: 6 of equilibrium; per scenario and contact its
  // pyramid's faces and its normal row (frictionless: two tangent rows and the normal row); per
  // scenario a torque row per joint.
  int per_scenario = n;
  for (const HoldingContact& c : contacts) per_scenario += c.mu > 0 ? sides + 1 : 3;
  const int margin = 3 * F;
  LinearProgram lp;
  lp.Reset(6 + per_scenario * static_cast<int>(scenarios.size()), 3 * F + 1);
  Triplets a;
  for (int i = 0; i < F; ++i) {
    const Eigen::Vector3d arm = contacts[i].point - p_O;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d moment = arm.cross(Eigen::Vector3d::Unit(k));
      a.Add(k, 3 * i + k, 1.0);
      for (int m = 0; m < 3; ++m) a.Add(3 + m, 3 * i + k, moment[m]);
    }
  }
  for (int k = 0; k < 6; ++k) lp.SetRowBounds(k, -load[k], -load[k]);
  const Eigen::MatrixXd J = Stacked(contacts, n);
  int r = 6;
  for (const Scenario& sc : scenarios) {
    const bool nominal = sc.M.size() == 0;
    const Eigen::MatrixXd M = nominal ? Eigen::MatrixXd::Identity(3 * F, 3 * F) : sc.M;
    const Eigen::VectorXd b = nominal ? Eigen::VectorXd::Zero(3 * F) : sc.b;
    // A row w^T f_i (+ s) of the forces M f + b: coefficients w^T M_i, bounds shifted by -w^T b_i.
    auto row = [&](int i, const Eigen::Vector3d& w, bool with_margin, double lo, double hi) {
      const Eigen::RowVectorXd coef = w.transpose() * M.middleRows(3 * i, 3);
      for (int col = 0; col < 3 * F; ++col) a.Add(r, col, coef[col]);
      if (with_margin) a.Add(r, margin, 1.0);
      const double shift = w.dot(b.segment<3>(3 * i));
      lp.SetRowBounds(r++, lo - shift, hi - shift);
    };
    for (int i = 0; i < F; ++i) {
      const HoldingContact& c = contacts[i];
      Contact frame;
      frame.normal = c.normal;
      const MatrixXd T = ContactTangents(frame, 3);
      if (c.mu > 0) {
        const MatrixXd V = FrictionPyramid(c.normal, T, c.mu, sides, FrictionCone::kInscribed);
        for (int k = 0; k < sides; ++k) row(i, V.row(k).transpose(), true, -INFINITY, 0.0);  // V_k f + s <= 0
      } else {
        for (int k = 0; k < 2; ++k) row(i, T.row(k).transpose(), false, 0.0, 0.0);  // no tangential force
      }
      row(i, -c.normal, true, -INFINITY, 0.0);  // s - n.f <= 0
    }
    const Eigen::MatrixXd coef = J.transpose() * M;  // torques J^T (M f + b) + g
    const Eigen::VectorXd shift = g + J.transpose() * b;
    for (int j = 0; j < n; ++j, ++r) {
      for (int col = 0; col < 3 * F; ++col) a.Add(r, col, coef(j, col));
      lp.SetRowBounds(r, sc.lower[j] - shift[j], sc.upper[j] - shift[j]);
    }
  }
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
  if (servo != nullptr) out.robust_scales = servo->scales;
  return out;
}

std::vector<HoldingContact> FingerContacts(const geometry::Hand& hand, const Eigen::VectorXd& q,
                                           const Eigen::Isometry3d& base, const std::vector<int>& links,
                                           const std::vector<Eigen::Vector3d>& points,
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
  const Eigen::Matrix<double, 6, 1> load =
      weight ? WeightWrench(mass, com_world - p_O) : Eigen::Matrix<double, 6, 1>::Zero().eval();
  const Eigen::VectorXd K = hand.ServoStiffnesses(), qlo = hand.LowerLimits(), qhi = hand.UpperLimits();
  SqueezeTarget t;
  // Forces that hold at the servo's nominal stiffness and at every scale asked for, within the
  // budget (nominal) and the full limits (scaled); else at the nominal stiffness only.
  bool frictional = true;
  for (const HoldingContact& c : contacts) frictional = frictional && c.mu > 0;
  if (frictional && !options.stiffness_scales.empty() && !contacts.empty()) {
    const ServoModel servo{K, options.stiffness_scales, lower, upper};
    t.holding = SolveHoldingForces(contacts, p_O, load, g, options.budget * lower, options.budget * upper,
                                   options.sides, &servo);
    if (!t.holding.ok) t.holding = SolveHoldingForces(contacts, p_O, load, g, lower, upper, options.sides, &servo);
  }
  if (!t.holding.ok)
    t.holding =
        SolveHoldingForces(contacts, p_O, load, g, options.budget * lower, options.budget * upper, options.sides);
  if (!t.holding.ok) t.holding = SolveHoldingForces(contacts, p_O, load, g, lower, upper, options.sides);
  if (!t.holding.ok && !contacts.empty()) {
    t.notes.push_back(
        "no contact forces hold the object's weight within the torque limits at rest: the squeeze targets hold "
        "the fingers' own links only");
  } else if (t.holding.robust_scales.empty() && !options.stiffness_scales.empty() && !contacts.empty()) {
    t.notes.push_back(frictional
                          ? "no contact forces hold the object's weight at every servo stiffness scale asked for "
                            "within the torque limits: the targets hold at the nominal stiffness only"
                          : "a frictionless contact: the targets hold at the nominal stiffness only");
  }
  if (frictional && t.holding.ok && !contacts.empty()) {
    Eigen::VectorXd f(3 * contacts.size());
    for (size_t i = 0; i < contacts.size(); ++i) f.segment<3>(3 * i) = t.holding.forces[i];
    const Eigen::MatrixXd J = Stacked(contacts, n);
    const double pad = ServoModel().pad_compliance;
    for (double alpha : options.stiffness_scales) {
      const ScaledForces m = ForcesAtServoScale(contacts, p_O, load, g, K, alpha, pad);
      const Eigen::VectorXd fa = m.M * f + m.b, dx = m.D * f + m.d, tau = J.transpose() * fa + g;
      ServoScaleCheck c;
      c.scale = alpha;
      c.holds = ((tau - upper).array() <= 1e-9).all() && ((lower - tau).array() <= 1e-9).all();
      for (size_t i = 0; i < contacts.size(); ++i) {
        const Eigen::Vector3d fi = fa.segment<3>(3 * i);
        const double fn = fi.dot(contacts[i].normal);
        c.holds = c.holds && fn >= 0.0 && (fi - fn * contacts[i].normal).norm() <= contacts[i].mu * fn + 1e-9;
      }
      const Eigen::Vector3d v = dx.head<3>(), w = dx.tail<3>();
      c.displacement = (v + w.cross(com_world - p_O)).norm();
      c.rotation = w.norm();
      t.scales.push_back(c);
    }
  }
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
