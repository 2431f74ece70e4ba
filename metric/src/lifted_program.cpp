#include "tvmmp/metric/lifted_program.h"

#include <cmath>
#include <limits>

#include "tvmmp/error.h"

namespace tvmmp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A half-plane whose normal has a component below this (|a| = 1) is a pure torque or speed
// limit and becomes a column bound instead of a row.
constexpr double kAxisTol = 1e-12;

struct QuadrantVars {
  int torque;  // 0: tau_max, 1: tau_min
  int speed;   // 0: qdot_max, 1: qdot_min
  double st, sw;
};
// eq. (2): (tau_max, qdot_max) in S++, (tau_max, -qdot_min) in S+-, (-tau_min, qdot_max) in
// S-+, (-tau_min, -qdot_min) in S--.
constexpr QuadrantVars kQuadrants[4] = {{0, 0, 1.0, 1.0}, {0, 1, 1.0, -1.0}, {1, 0, -1.0, 1.0}, {1, 1, -1.0, -1.0}};

int ForceSize(const Contact& c, int d) {
  switch (c.state) {
    case ContactState::kF:
      return d;
    case ContactState::kN:
    case ContactState::kS:
      return 1;
    case ContactState::kD:
      return 0;
  }
  return 0;
}

}  // namespace

void LiftedProgram::AddCoef(int row, int col, double value) {
  if (value == 0.0) return;
  tr_row_.push_back(row);
  tr_col_.push_back(col);
  tr_val_.push_back(value);
}

bool LiftedProgram::Load(const GraspSystem& s, Mode mode, int blocks) {
  const std::vector<int> sig = Assemble(s, mode, blocks);
  const int nrows = static_cast<int>(row_lo_.size()), ncols = static_cast<int>(col_lo_.size());
  const bool rebuild = sig != signature_ || lp_.rows() != nrows || lp_.cols() != ncols;
  if (rebuild) {
    lp_.Reset(nrows, ncols);
    signature_ = sig;
    lp_.SetMaximize(true);
    if (col_alpha_ >= 0) lp_.SetObjective(col_alpha_, 1.0);
  }
  for (int c = 0; c < ncols; ++c) lp_.SetColBounds(c, col_lo_[c], col_hi_[c]);
  for (int i = 0; i < nrows; ++i) lp_.SetRowBounds(i, row_lo_[i], row_hi_[i]);
  lp_.LoadMatrix(tr_row_, tr_col_, tr_val_);
  if (col_ray_ >= 0) lp_.SetObjective(col_ray_, 0.0);
  return rebuild;
}

struct LiftedProgram::ContactFrames {
  std::vector<MatrixXd> G, T;  // grasp blocks and tangent bases
  std::vector<VectorXd> u;     // force direction of N and S points
  VectorXd phat;               // the S points' slip directions, stacked and normalised (eq. (12))
};

int LiftedProgram::NewRow(double lo, double hi) {
  row_lo_.push_back(lo);
  row_hi_.push_back(hi);
  return static_cast<int>(row_lo_.size()) - 1;
}

std::vector<int> LiftedProgram::Assemble(const GraspSystem& s, Mode mode, int blocks) {
  if (blocks < 1 || blocks > static_cast<int>(s.refs.size())) {
    throw Error("LiftedProgram: " + std::to_string(blocks) + " blocks for " + std::to_string(s.refs.size()) +
                " REFS vertices");
  }
  mode_ = mode;
  D_ = s.twist_dim();
  // With the same polygon in every quadrant, eq. (2) is equivalent to |tau| <= T, |qdot| <= W,
  // (T, W) in S: given T = max(tau_max, -tau_min) and W = max(qdot_max, -qdot_min), (T, W) is
  // one of the four points eq. (2) puts in S; conversely tau_max = -tau_min = T and
  // qdot_max = -qdot_min = W satisfy eq. (2). Half the bound variables, a quarter of the
  // polygon rows.
  bool uniform = true;
  for (const Joint& j : s.joints) uniform &= s.ranges[j.range].uniform();
  std::vector<int> sig = {static_cast<int>(mode),
                          blocks,
                          s.dimension,
                          s.num_joints(),
                          static_cast<int>(s.contacts.size()),
                          s.friction_cone_sides,
                          static_cast<int>(s.rvds_cone.size()),
                          uniform};
  // An F-point without friction has one row more (AddBlockRows).
  for (const Contact& c : s.contacts) {
    sig.push_back((static_cast<int>(c.state) * 2 + c.environment) * 2 + (c.state == ContactState::kF && c.mu == 0.0));
  }
  LayOutColumns(s, blocks, uniform);
  const ContactFrames frames = Frames(s);
  force_direction_ = frames.u;
  tr_row_.clear();
  tr_col_.clear();
  tr_val_.clear();
  row_lo_.clear();
  row_hi_.clear();
  AddVelocityRows(s, frames);
  if (mode == Mode::kPolytope) AddTwistRows(s);
  gauge_ = false;
  AddSpeedRows(s.num_joints());
  AddRangeRows(s, uniform, &sig);
  row_equilibrium_.assign(blocks, 0);
  for (int b = 0; b < blocks; ++b) AddBlockRows(s, b, frames);
  return sig;
}

// Columns: alpha (measure), rho (S points), rdot and t (polytope; the measure substitutes
// rdot = alpha rhat, its alpha column carrying -H G^T rhat), qdot, the operating-range bounds,
// then `blocks` blocks of contact forces; with their bounds.
void LiftedProgram::LayOutColumns(const GraspSystem& s, int blocks, bool uniform) {
  const int M = s.num_joints(), nc = static_cast<int>(s.contacts.size()), d = s.dimension;
  const bool explicit_twist = mode_ == Mode::kPolytope;
  int col = 0;
  col_alpha_ = mode_ == Mode::kMeasure ? col++ : -1;
  col_rho_ = s.num_slip_points() > 0 ? col++ : -1;
  col_rdot_ = explicit_twist ? col : -1;
  if (explicit_twist) col += D_;
  col_ray_ = explicit_twist ? col++ : -1;
  Layout& L = layout_;
  L.qdot = col;
  col += M;
  if (uniform) {
    L.bound[0][0] = L.bound[0][1] = col;
    L.bound[1][0] = L.bound[1][1] = col + M;
    L.min_sign = -1.0;
    col += 2 * M;
  } else {
    L.bound[0][0] = col;
    L.bound[0][1] = col + M;
    L.bound[1][0] = col + 2 * M;
    L.bound[1][1] = col + 3 * M;
    L.min_sign = 1.0;
    col += 4 * M;
  }
  force_offset_.assign(nc, 0);
  force_size_.resize(nc);
  int nf = 0;
  for (int i = 0; i < nc; ++i) {
    force_offset_[i] = nf;
    force_size_[i] = ForceSize(s.contacts[i], d);
    nf += force_size_[i];
  }
  col_force0_ = col;
  forces_per_block_ = nf;
  col += blocks * nf;
  const int ncols = col;
  col_lo_.assign(ncols, -kInf);
  col_hi_.assign(ncols, kInf);
  if (col_alpha_ >= 0) col_lo_[col_alpha_] = 0.0;
  if (col_rho_ >= 0) col_lo_[col_rho_] = 0.0;
  if (col_ray_ >= 0) col_lo_[col_ray_] = col_hi_[col_ray_] = 0.0;  // support LPs: t = 0
  for (int j = 0; j < M; ++j) {
    col_lo_[L.bound[0][0] + j] = 0.0;  // tau_max >= 0 (T >= 0)
    col_lo_[L.bound[1][0] + j] = 0.0;  // qdot_max >= 0 (W >= 0)
    if (!uniform) {
      col_hi_[L.bound[0][1] + j] = 0.0;  // tau_min <= 0
      col_hi_[L.bound[1][1] + j] = 0.0;  // qdot_min <= 0
    }
  }
  for (int b = 0; b < blocks; ++b) {
    for (int i = 0; i < nc; ++i) {
      if (s.contacts[i].state == ContactState::kN || s.contacts[i].state == ContactState::kS) {
        col_lo_[col_force0_ + b * nf + force_offset_[i]] = 0.0;  // lambda_i >= 0
      }
    }
  }
}

LiftedProgram::ContactFrames LiftedProgram::Frames(const GraspSystem& s) const {
  const int nc = static_cast<int>(s.contacts.size()), d = s.dimension;
  ContactFrames f;
  f.G.resize(nc);
  f.T.resize(nc);
  f.u.resize(nc);
  f.phat = VectorXd::Zero(s.num_slip_points() * (d - 1));
  int k = 0;
  for (int i = 0; i < nc; ++i) {
    const Contact& c = s.contacts[i];
    f.G[i] = GraspBlock(c.position, s.object_origin);
    f.T[i] = ContactTangents(c, d);
    if (c.state == ContactState::kN) f.u[i] = c.normal;
    if (c.state == ContactState::kS) {
      const VectorXd ts = f.T[i] * c.slip;
      f.phat.segment(k * (d - 1), d - 1) = ts;  // eq. (12): stacked, normalised as a whole
      // eq. (15): kinetic friction on the object opposes the object's slip.
      f.u[i] = c.normal - c.mu * f.T[i].transpose() * ts.normalized();
      ++k;
    }
  }
  if (s.num_slip_points() > 0) f.phat.normalize();
  return f;
}

// Eqs. (10)-(12): H (J qdot - G^T rdot) [= 0 | <= 0 | = -rho phat].
void LiftedProgram::AddVelocityRows(const GraspSystem& s, const ContactFrames& f) {
  const int d = s.dimension, M = s.num_joints();
  const bool explicit_twist = mode_ == Mode::kPolytope;
  row_velocity_ = static_cast<int>(row_lo_.size());
  int nvel = 0;
  for (const Contact& c : s.contacts) nvel += c.state == ContactState::kF || c.state == ContactState::kS ? d : 1;
  velocity_twist_.resize(nvel, D_);
  int k = 0;
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    const Contact& c = s.contacts[i];
    MatrixXd H;
    if (c.state == ContactState::kF) {
      H = MatrixXd::Identity(d, d);
    } else if (c.state == ContactState::kS) {
      H.resize(d, d);
      H.row(0) = c.normal.transpose();
      H.bottomRows(d - 1) = f.T[i];
    } else {
      H = c.normal.transpose();
    }
    const MatrixXd HJ = H * c.jacobian;
    const MatrixXd HGt = H * f.G[i].transpose();
    for (int h = 0; h < H.rows(); ++h) {
      const int row = c.state == ContactState::kD ? NewRow(-kInf, 0.0) : NewRow(0.0, 0.0);
      for (int j = 0; j < M; ++j) AddCoef(row, layout_.qdot + j, HJ(h, j));
      velocity_twist_.row(row - row_velocity_) = -HGt.row(h);
      if (explicit_twist) {
        for (int m = 0; m < D_; ++m) AddCoef(row, col_rdot_ + m, -HGt(h, m));
      }
      if (c.state == ContactState::kS && h > 0) {
        AddCoef(row, col_rho_, f.phat[k * (d - 1) + h - 1]);  // T (J qdot - G^T rdot) + rho phat = 0
      }
    }
    if (c.state == ContactState::kS) ++k;
  }
}

// Polytope: rdot - t d = x0 (free rows until a gauge LP is set), and A_rvd rdot <= 0 (eq. (4)).
void LiftedProgram::AddTwistRows(const GraspSystem& s) {
  row_ray_ = static_cast<int>(row_lo_.size());
  for (int m = 0; m < D_; ++m) AddCoef(NewRow(-kInf, kInf), col_rdot_ + m, 1.0);
  for (const VectorXd& a : s.rvds_cone) {
    const int row = NewRow(-kInf, 0.0);
    for (int m = 0; m < D_; ++m) AddCoef(row, col_rdot_ + m, a[m]);
  }
}

// qdot_min <= qdot <= qdot_max.
void LiftedProgram::AddSpeedRows(int M) {
  for (int j = 0; j < M; ++j) {
    const int up = NewRow(-kInf, 0.0);
    AddCoef(up, layout_.qdot + j, 1.0);
    AddCoef(up, layout_.bound[1][0] + j, -1.0);
    const int lo = NewRow(0.0, kInf);
    AddCoef(lo, layout_.qdot + j, 1.0);
    AddCoef(lo, layout_.bound[1][1] + j, -layout_.min_sign);
  }
}

// The TVS polygons, eq. (2); axis-parallel edges become column bounds. Each quadrant's row count
// goes to the signature.
void LiftedProgram::AddRangeRows(const GraspSystem& s, bool uniform, std::vector<int>* sig) {
  for (int j = 0; j < s.num_joints(); ++j) {
    const OperatingRange& range = s.ranges[s.joints[j].range];
    for (int q = 0; q < (uniform ? 1 : 4); ++q) {
      const QuadrantVars& qv = kQuadrants[q];
      const int ct = layout_.bound[0][qv.torque] + j, cw = layout_.bound[1][qv.speed] + j;
      int rows_here = 0;
      for (const HalfPlane& h : range.half_planes(static_cast<Quadrant>(q))) {
        const double at = h.a.x() * qv.st, aw = h.a.y() * qv.sw;
        if (std::abs(aw) <= kAxisTol || std::abs(at) <= kAxisTol) {
          const bool torque = std::abs(aw) <= kAxisTol;
          const int c = torque ? ct : cw;
          const double a = torque ? at : aw;
          if (a > 0) {
            col_hi_[c] = std::min(col_hi_[c], h.c / a);
          } else {
            col_lo_[c] = std::max(col_lo_[c], h.c / a);
          }
          continue;
        }
        const int row = NewRow(-kInf, h.c);
        AddCoef(row, ct, at);
        AddCoef(row, cw, aw);
        ++rows_here;
      }
      sig->push_back(rows_here);
    }
  }
  // Conflicting limits from different quadrants: keep the column feasible and let a row carry
  // the upper limit, so the LP reports infeasible instead of GLPK rejecting the bounds.
  for (int c = 0; c < static_cast<int>(col_lo_.size()); ++c) {
    if (col_lo_[c] > col_hi_[c]) {
      const int row = NewRow(-kInf, col_hi_[c]);
      AddCoef(row, c, 1.0);
      col_hi_[c] = kInf;
      sig->push_back(-c);
    }
  }
}

// REFS block b: equilibrium (eq. (19)), torque bounds with tau = J^T f + g_f (eq. (18)) and the
// friction pyramids (eq. (23)).
void LiftedProgram::AddBlockRows(const GraspSystem& s, int b, const ContactFrames& f) {
  const int d = s.dimension, M = s.num_joints(), nc = static_cast<int>(s.contacts.size());
  const int cf = col_force0_ + b * forces_per_block_;
  row_equilibrium_[b] = static_cast<int>(row_lo_.size());
  const VectorXd& w = s.refs[b];
  for (int m = 0; m < D_; ++m) {
    const int row = NewRow(-w[m], -w[m]);
    for (int i = 0; i < nc; ++i) {
      const Contact& c = s.contacts[i];
      const int f0 = cf + force_offset_[i];
      if (c.state == ContactState::kF) {
        for (int k = 0; k < d; ++k) AddCoef(row, f0 + k, f.G[i](m, k));
      } else if (c.state != ContactState::kD) {
        AddCoef(row, f0, f.G[i].row(m).dot(f.u[i]));
      }
    }
  }
  for (int j = 0; j < M; ++j) {
    const double g = s.joints[j].gravity_torque;
    const int up = NewRow(-kInf, -g);  // tau - tau_max <= 0
    const int lo = NewRow(-g, kInf);   // tau - tau_min >= 0
    for (int i = 0; i < nc; ++i) {
      const Contact& c = s.contacts[i];
      if (c.environment) continue;
      const int f0 = cf + force_offset_[i];
      if (c.state == ContactState::kF) {
        for (int k = 0; k < d; ++k) {
          AddCoef(up, f0 + k, c.jacobian(k, j));
          AddCoef(lo, f0 + k, c.jacobian(k, j));
        }
      } else if (c.state != ContactState::kD) {
        const double v = c.jacobian.col(j).dot(f.u[i]);
        AddCoef(up, f0, v);
        AddCoef(lo, f0, v);
      }
    }
    AddCoef(up, layout_.bound[0][0] + j, -1.0);
    AddCoef(lo, layout_.bound[0][1] + j, -layout_.min_sign);
  }
  for (int i = 0; i < nc; ++i) {
    const Contact& c = s.contacts[i];
    if (c.state != ContactState::kF) continue;
    const MatrixXd V = FrictionPyramid(c.normal, f.T[i], c.mu, s.friction_cone_sides, s.friction_cone);
    for (int h = 0; h < V.rows(); ++h) {
      const int row = NewRow(-kInf, 0.0);
      for (int k = 0; k < d; ++k) AddCoef(row, cf + force_offset_[i] + k, V(h, k));
    }
    // With mu = 0 the pyramid's rows only zero the tangential force and leave the normal
    // one free in sign: the cone |f_t| <= mu n.f is the ray n.f >= 0, which a positive mu's
    // rows imply and mu = 0's must state (a contact pushes, it does not pull).
    if (c.mu == 0.0) {
      const int row = NewRow(-kInf, 0.0);
      for (int k = 0; k < d; ++k) AddCoef(row, cf + force_offset_[i] + k, -c.normal[k]);
    }
  }
}

LpPoint LiftedProgram::Point() const {
  LpPoint p;
  p.x.resize(lp_.cols());
  p.pi.resize(lp_.rows());
  for (int c = 0; c < lp_.cols(); ++c) p.x[c] = lp_.col_value(c);
  for (int i = 0; i < lp_.rows(); ++i) p.pi[i] = lp_.row_dual(i);
  return p;
}

std::vector<VectorXd> LiftedProgram::ContactForces(int block) const {
  std::vector<VectorXd> f;
  const int d = D_ == 6 ? 3 : 2;
  for (size_t i = 0; i < force_size_.size(); ++i) {
    const int c0 = col_force0_ + block * forces_per_block_ + force_offset_[i];
    VectorXd v = VectorXd::Zero(d);
    if (force_size_[i] == d) {
      for (int k = 0; k < d; ++k) v[k] = lp_.col_value(c0 + k);
    } else if (force_size_[i] == 1) {
      v = lp_.col_value(c0) * force_direction_[i];
    }
    f.push_back(v);
  }
  return f;
}

double LiftedProgram::Lagrangian(const GraspSystem& s, int blocks, const VectorXd* w, const VectorXd& rhat,
                                 const LpPoint& at) {
  Assemble(s, Mode::kMeasure, blocks);
  const int nrows = static_cast<int>(row_lo_.size()), ncols = static_cast<int>(col_lo_.size());
  if (at.x.size() != ncols || at.pi.size() != nrows) {
    throw Error("LiftedProgram::Lagrangian: the system's LP has " + std::to_string(nrows) + " rows and " +
                std::to_string(ncols) + " columns, the point " + std::to_string(at.pi.size()) + " and " +
                std::to_string(at.x.size()));
  }
  if (w != nullptr) {
    for (int m = 0; m < D_; ++m) row_lo_[row_equilibrium_[0] + m] = row_hi_[row_equilibrium_[0] + m] = -(*w)[m];
  }
  // Row activities a_i . x at the fixed point, the alpha column included (rdot = alpha rhat).
  VectorXd activity = VectorXd::Zero(nrows);
  for (size_t k = 0; k < tr_val_.size(); ++k) activity[tr_row_[k]] += tr_val_[k] * at.x[tr_col_[k]];
  const VectorXd alpha_column = velocity_twist_ * rhat;
  for (int i = 0; i < alpha_column.size(); ++i) activity[row_velocity_ + i] += alpha_column[i] * at.x[col_alpha_];
  // c . x + sum_i pi_i (b_i - a_i . x), b_i the bound the dual's sign says is active (a
  // maximisation: pi_i > 0 at an upper bound, < 0 at a lower one). Column bounds do not depend
  // on a system's contacts, joints' gravity torques or REFS, so their terms are constant zeros.
  double value = at.x[col_alpha_];
  for (int i = 0; i < nrows; ++i) {
    const double pi = at.pi[i];
    if (pi == 0.0) continue;
    double b = pi > 0 ? row_hi_[i] : row_lo_[i];
    if (!std::isfinite(b)) b = pi > 0 ? row_lo_[i] : row_hi_[i];
    if (!std::isfinite(b)) continue;  // a free row: its dual is round-off
    value += pi * (b - activity[i]);
  }
  return value;
}

void LiftedProgram::SetRefs(int block, const VectorXd& w) {
  const int r0 = row_equilibrium_.at(block);
  for (int m = 0; m < D_; ++m) {
    row_lo_[r0 + m] = row_hi_[r0 + m] = -w[m];
    lp_.SetRowBounds(r0 + m, -w[m], -w[m]);
  }
}

void LiftedProgram::SetRecession(bool on) {
  if (mode_ != Mode::kPolytope) throw Error("LiftedProgram::SetRecession: polytope mode only");
  if (gauge_) SetTwistObjective(VectorXd::Zero(D_));
  auto homogeneous = [on](double v) { return on && std::isfinite(v) ? 0.0 : v; };
  for (int i = 0; i < lp_.rows(); ++i) {
    lp_.SetRowBounds(i, homogeneous(row_lo_[i]), homogeneous(row_hi_[i]));
  }
  for (int c = 0; c < lp_.cols(); ++c) {
    if (on && c >= col_rdot_ && c < col_rdot_ + D_) {
      lp_.SetColBounds(c, -1.0, 1.0);
    } else {
      lp_.SetColBounds(c, homogeneous(col_lo_[c]), homogeneous(col_hi_[c]));
    }
  }
}

void LiftedProgram::SetDirection(const VectorXd& rhat) {
  direction_ = rhat;
  idx_.clear();
  val_.clear();
  for (int i = 0; i < velocity_twist_.rows(); ++i) {
    const double v = velocity_twist_.row(i).dot(rhat);
    if (v != 0.0) {
      idx_.push_back(row_velocity_ + i);
      val_.push_back(v);
    }
  }
  lp_.SetColumn(col_alpha_, static_cast<int>(idx_.size()), idx_.data(), val_.data());
}

void LiftedProgram::SetTwistObjective(const VectorXd& c) {
  if (mode_ != Mode::kPolytope) throw Error("LiftedProgram::SetTwistObjective: polytope mode only");
  if (gauge_) {
    for (int m = 0; m < D_; ++m) lp_.SetRowBounds(row_ray_ + m, -kInf, kInf);
    lp_.SetColBounds(col_ray_, 0.0, 0.0);
    lp_.SetObjective(col_ray_, 0.0);
    gauge_ = false;
  }
  for (int m = 0; m < D_; ++m) lp_.SetObjective(col_rdot_ + m, c[m]);
}

void LiftedProgram::SetGauge(const VectorXd& x0, const VectorXd& d) {
  if (mode_ != Mode::kPolytope) throw Error("LiftedProgram::SetGauge: polytope mode only");
  if (!gauge_) {
    for (int m = 0; m < D_; ++m) lp_.SetObjective(col_rdot_ + m, 0.0);
    lp_.SetColBounds(col_ray_, 0.0, kInf);
    lp_.SetObjective(col_ray_, 1.0);
    gauge_ = true;
  }
  idx_.clear();
  val_.clear();
  for (int m = 0; m < D_; ++m) {
    lp_.SetRowBounds(row_ray_ + m, x0[m], x0[m]);
    if (d[m] != 0.0) {
      idx_.push_back(row_ray_ + m);
      val_.push_back(-d[m]);
    }
  }
  lp_.SetColumn(col_ray_, static_cast<int>(idx_.size()), idx_.data(), val_.data());
}

VectorXd LiftedProgram::RayDual() const {
  VectorXd pi(D_);
  for (int m = 0; m < D_; ++m) pi[m] = lp_.row_dual(row_ray_ + m);
  return pi;
}

VectorXd LiftedProgram::Twist() const {
  if (mode_ == Mode::kMeasure) return lp_.col_value(col_alpha_) * direction_;
  VectorXd t(D_);
  for (int m = 0; m < D_; ++m) t[m] = lp_.col_value(col_rdot_ + m);
  return t;
}

}  // namespace tvmmp
