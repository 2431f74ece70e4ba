#include "tvmmp/metric/grasp_system.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <cmath>
#include <set>
#include <sstream>

#include "tvmmp/error.h"

namespace tvmmp {

const char* ToString(ContactState s) {
  switch (s) {
    case ContactState::kF:
      return "F";
    case ContactState::kN:
      return "N";
    case ContactState::kS:
      return "S";
    case ContactState::kD:
      return "D";
  }
  return "?";
}

ContactState ParseContactState(const std::string& s) {
  if (s == "F") return ContactState::kF;
  if (s == "N") return ContactState::kN;
  if (s == "S") return ContactState::kS;
  if (s == "D") return ContactState::kD;
  throw Error("unknown contact state '" + s + "' (expected F, N, S or D)");
}

const char* ToString(FrictionCone c) { return c == FrictionCone::kCircumscribed ? "circumscribed" : "inscribed"; }

int GraspSystem::num_slip_points() const {
  int n = 0;
  for (const Contact& c : contacts) n += c.state == ContactState::kS;
  return n;
}

namespace {

// Tolerance for unit normals and orthonormal tangents, as the spec fixes it.
constexpr double kUnitTol = 1e-6;
// The largest magnitude of any number of an instance. In SI units no grasp quantity comes near
// it (positions in m, Jacobians in m/rad, torques in N m, speeds in rad/s); beyond it GLPK's
// scaling overflows (a Jacobian entry of 1e308 aborts glp_simplex).
constexpr double kMaxMagnitude = 1e9;

std::string Vec(const VectorXd& v) {
  std::ostringstream s;
  s.precision(10);
  s << "[";
  for (int i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]";
  return s.str();
}

// A number GLPK can take: finite, not subnormal, within +-kMaxMagnitude.
bool Usable(double x) { return std::isfinite(x) && std::fpclassify(x) != FP_SUBNORMAL && std::abs(x) <= kMaxMagnitude; }

void CheckFinite(const std::string& field, const MatrixXd& m) {
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) {
      if (!std::isfinite(m(i, j))) {
        std::ostringstream s;
        s << field << ": entry (" << i << ", " << j << ") is " << m(i, j) << "; every number must be finite";
        throw Error(s.str());
      }
      if (std::fpclassify(m(i, j)) == FP_SUBNORMAL) {
        std::ostringstream s;
        s << field << ": entry (" << i << ", " << j << ") is " << m(i, j)
          << ", a subnormal number (GLPK aborts on them); write 0";
        throw Error(s.str());
      }
      if (std::abs(m(i, j)) > kMaxMagnitude) {
        std::ostringstream s;
        s << field << ": entry (" << i << ", " << j << ") is " << m(i, j) << ", beyond +-" << kMaxMagnitude
          << " (SI units; the LPs would overflow)";
        throw Error(s.str());
      }
    }
  }
}

void CheckSize(const std::string& field, const VectorXd& v, int n) {
  if (v.size() != n) {
    throw Error(field + ": expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  }
  CheckFinite(field, v);
}

}  // namespace

MatrixXd ContactTangents(const Contact& c, int dimension) {
  if (c.tangents.size() > 0) return c.tangents;
  if (dimension == 2) {
    MatrixXd t(1, 2);
    t << -c.normal[1], c.normal[0];
    return t;
  }
  const Vector3d n = c.normal.head<3>();
  // The world axis with the smallest |n.e| (x, y, z in that order, first on ties).
  int axis = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(n[k]) < std::abs(n[axis])) axis = k;
  }
  const Vector3d e = Vector3d::Unit(axis);
  const Vector3d t1 = (e - n.dot(e) * n).normalized();
  const Vector3d t2 = n.cross(t1);
  MatrixXd t(2, 3);
  t.row(0) = t1.transpose();
  t.row(1) = t2.transpose();
  return t;
}

MatrixXd GraspBlock(const VectorXd& p_i, const VectorXd& p_O) {
  const int d = static_cast<int>(p_i.size());
  const VectorXd r = p_i - p_O;
  if (d == 2) {
    MatrixXd g(3, 2);
    g << 1, 0, 0, 1, -r[1], r[0];
    return g;
  }
  MatrixXd g(6, 3);
  g.topRows<3>().setIdentity();
  g.bottomRows<3>() << 0, -r[2], r[1], r[2], 0, -r[0], -r[1], r[0], 0;
  return g;
}

MatrixXd FrictionPyramid(const VectorXd& normal, const MatrixXd& tangents, double mu, int sides, FrictionCone cone) {
  const int d = static_cast<int>(normal.size());
  if (d == 2) {  // exact in the plane: (+-t - mu n)^T f <= 0
    MatrixXd v(2, 2);
    v.row(0) = tangents.row(0) - mu * normal.transpose();
    v.row(1) = -tangents.row(0) - mu * normal.transpose();
    return v;
  }
  // eq. (23): (cos th_k t1 + sin th_k t2 - mu' n)^T f <= 0, th_k = 2 pi k / n.
  const double mu_eff = cone == FrictionCone::kCircumscribed ? mu : mu * std::cos(M_PI / sides);
  MatrixXd v(sides, 3);
  for (int k = 0; k < sides; ++k) {
    const double th = 2.0 * M_PI * k / sides;
    v.row(k) = std::cos(th) * tangents.row(0) + std::sin(th) * tangents.row(1) - mu_eff * normal.transpose();
  }
  return v;
}

void GraspSystem::Finalize() {
  if (dimension != 2 && dimension != 3) {
    throw Error("dimension: expected 2 or 3, got " + std::to_string(dimension));
  }
  const int d = dimension;
  const int D = twist_dim();
  const int M = num_joints();
  CheckSize("object_origin", object_origin, d);
  if (d == 3 && (friction_cone_sides < 3 || friction_cone_sides > kMaxFrictionConeSides)) {
    throw Error("friction_cone_sides: expected an integer in 3.." + std::to_string(kMaxFrictionConeSides) + ", got " +
                std::to_string(friction_cone_sides));
  }
  if (ranges.size() != range_names.size()) throw Error("operating_ranges: names and ranges differ");
  std::set<std::string> names;
  for (int j = 0; j < M; ++j) {
    const Joint& jt = joints[j];
    const std::string field = "joints[" + std::to_string(j) + "]";
    if (jt.name.empty()) throw Error(field + ".name: missing");
    if (!names.insert(jt.name).second) throw Error(field + ".name: '" + jt.name + "' repeated");
    if (jt.range < 0 || jt.range >= static_cast<int>(ranges.size())) {
      throw Error(field + ".range: index " + std::to_string(jt.range) + " out of range");
    }
    if (!Usable(jt.gravity_torque)) {
      throw Error(field + ".gravity_torque: " + std::to_string(jt.gravity_torque) +
                  " is not a finite torque within +-1e9 N m");
    }
  }
  if (contacts.empty()) throw Error("contacts: the grasp has no contact");
  names.clear();
  for (int i = 0; i < static_cast<int>(contacts.size()); ++i) {
    Contact& c = contacts[i];
    const std::string field = "contacts[" + std::to_string(i) + "] (" + c.name + ")";
    if (c.name.empty()) throw Error("contacts[" + std::to_string(i) + "].name: missing");
    if (!names.insert(c.name).second) throw Error(field + ".name: '" + c.name + "' repeated");
    CheckSize(field + ".position", c.position, d);
    CheckSize(field + ".normal", c.normal, d);
    const double norm = c.normal.norm();
    if (std::abs(norm - 1.0) > kUnitTol) {
      throw Error(field + ".normal: " + Vec(c.normal) + " has length " + std::to_string(norm) +
                  ", expected a unit vector (within 1e-6) pointing into the object");
    }
    c.normal /= norm;
    if (c.state == ContactState::kF || c.state == ContactState::kS) {
      if (!Usable(c.mu) || c.mu < 0.0) {
        throw Error(field + ".mu: " + std::to_string(c.mu) + " is not a friction coefficient >= 0 (state " +
                    ToString(c.state) + " needs one)");
      }
    }
    if (c.environment) {
      if (c.jacobian.size() != 0 && !c.jacobian.isZero(0.0)) {
        throw Error(field + ".jacobian: an environment contact has no jacobian");
      }
      c.jacobian = MatrixXd::Zero(d, M);
    }
    if (c.jacobian.rows() != d || c.jacobian.cols() != M) {
      throw Error(field + ".jacobian: expected " + std::to_string(d) + " x " + std::to_string(M) +
                  " (d rows, one column per joint), got " + std::to_string(c.jacobian.rows()) + " x " +
                  std::to_string(c.jacobian.cols()));
    }
    CheckFinite(field + ".jacobian", c.jacobian);
    if (c.tangents.size() != 0) {
      if (c.tangents.rows() != d - 1 || c.tangents.cols() != d) {
        throw Error(field + ".tangents: expected " + std::to_string(d - 1) + " rows of " + std::to_string(d) +
                    " numbers, got " + std::to_string(c.tangents.rows()) + " x " + std::to_string(c.tangents.cols()));
      }
      CheckFinite(field + ".tangents", c.tangents);
      MatrixXd basis(d, d);
      basis.topRows(d - 1) = c.tangents;
      basis.row(d - 1) = c.normal.transpose();
      const double err = (basis * basis.transpose() - MatrixXd::Identity(d, d)).cwiseAbs().maxCoeff();
      if (err > kUnitTol) {
        throw Error(field + ".tangents: not orthonormal with the normal (error " + std::to_string(err) + " > 1e-6)");
      }
    }
    if (c.state == ContactState::kS) {
      if (c.slip.size() == 0) throw Error(field + ".slip: an S-point needs a slip direction");
      CheckSize(field + ".slip", c.slip, d);
      const MatrixXd t = ContactTangents(c, d);
      const double tangential = (t * c.slip).norm();
      if (tangential <= kUnitTol * std::max(c.slip.norm(), 1e-300)) {
        throw Error(field + ".slip: " + Vec(c.slip) + " has no tangential component (it lies along the normal)");
      }
    } else if (c.slip.size() != 0) {
      throw Error(field + ".slip: only S-points have a slip direction (state " + ToString(c.state) + ")");
    }
  }
  if (refs.empty()) throw Error("refs: REFS needs at least one vertex (use [0, ...] for no load)");
  for (size_t k = 0; k < refs.size(); ++k) CheckSize("refs[" + std::to_string(k) + "]", refs[k], D);
  for (size_t l = 0; l < rvds.size(); ++l) CheckSize("rvds[" + std::to_string(l) + "]", rvds[l], D);
  for (size_t l = 0; l < rvds_cone.size(); ++l) {
    CheckSize("rvds_cone[" + std::to_string(l) + "]", rvds_cone[l], D);
  }
}

void SetSlipFromIntendedTwist(GraspSystem* s, const VectorXd& rdot) {
  const int d = s->dimension, M = s->num_joints();
  if (rdot.size() != s->twist_dim()) {
    throw Error("intended twist: expected " + std::to_string(s->twist_dim()) + " numbers, got " +
                std::to_string(rdot.size()));
  }
  int rows = 0;
  for (const Contact& c : s->contacts) {
    rows += c.state == ContactState::kF ? d : (c.state == ContactState::kD ? 0 : 1);
  }
  MatrixXd A(rows, M);
  VectorXd b(rows);
  int r = 0;
  for (const Contact& c : s->contacts) {
    if (c.state == ContactState::kD) continue;
    const MatrixXd Gt = GraspBlock(c.position, s->object_origin).transpose();
    const MatrixXd J = c.jacobian.size() ? c.jacobian : MatrixXd::Zero(d, M);
    if (c.state == ContactState::kF) {
      A.middleRows(r, d) = J;
      b.segment(r, d) = Gt * rdot;
      r += d;
    } else {
      A.row(r) = c.normal.transpose() * J;
      b[r] = c.normal.dot(Gt * rdot);
      ++r;
    }
  }
  const VectorXd qdot = A.completeOrthogonalDecomposition().solve(b);
  for (Contact& c : s->contacts) {
    if (c.state != ContactState::kS) continue;
    const MatrixXd J = c.jacobian.size() ? c.jacobian : MatrixXd::Zero(d, M);
    VectorXd slip = GraspBlock(c.position, s->object_origin).transpose() * rdot - J * qdot;
    slip -= c.normal.dot(slip) * c.normal;
    if (slip.norm() <= 1e-12 * std::max(1.0, rdot.norm())) {
      throw Error("contact " + c.name + ": the intended twist gives no slip at this S-point");
    }
    c.slip = slip;
  }
}

}  // namespace tvmmp
