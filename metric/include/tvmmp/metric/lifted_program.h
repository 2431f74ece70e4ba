// The lifted polyhedron of eqs. (25), (28) and (30) as one GLPK linear program.
//
// Variables (columns): alpha (measure only), rho (only with S-points), rdot (D, polytope only:
// the measure substitutes rdot = alpha rhat), qdot (M), tau_max, tau_min, qdot_max, qdot_min
// (M each, sec. 3; with one polygon for all quadrants these collapse exactly to T and W with
// |tau| <= T, |qdot| <= W), and per REFS block b the contact force variables (F: f_i in R^d;
// N and S: lambda_i >= 0; D: none).
// Rows: contact velocity rows (eqs. (10)-(12)), A_rvd rdot <= 0 (polytope), the joint speed
// bounds, the TVS polygons (eq. (2)), and per block the equilibrium (eq. (19)), torque bounds
// with tau = J^T f + g_f substituted (eq. (18)) and friction pyramids (eq. (23)).
//
// Blocks: the plain measure uses one block whose REFS vertex changes between LPs; the robust
// measure and the polytope use one block per REFS vertex with shared motion and torque bounds.
#pragma once

#include <vector>

#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/metric/linear_program.h"

namespace tvmmp {

/// A point of the LP: primal columns x and row duals pi (d objective / d row bound).
struct LpPoint {
  VectorXd x, pi;
};

class LiftedProgram {
 public:
  enum class Mode { kMeasure, kPolytope };

  /// Builds the LP for `system` (already Finalize()d) with `blocks` REFS blocks; block b holds
  /// REFS vertex b until SetRefs() changes it. When the structure (sizes, states, polygon row
  /// counts, mode) is the one loaded before, only coefficients and bounds are replaced and the
  /// previous simplex basis is kept. Returns true when the LP was rebuilt from scratch.
  bool Load(const GraspSystem& system, Mode mode, int blocks);

  /// Right-hand side of block b's equilibrium: sum_i G_i f_i = -w.
  void SetRefs(int block, const VectorXd& w);
  /// Measure mode: rdot = alpha * rhat, objective max alpha.
  void SetDirection(const VectorXd& rhat);
  /// Polytope mode, support LP: objective max c . rdot.
  void SetTwistObjective(const VectorXd& c);
  /// Polytope mode, gauge LP: max t s.t. rdot = x0 + t d, t >= 0 (back to support LPs with
  /// SetTwistObjective). At the optimum, RayDual() is d t* / d x0, whose opposite is the outer
  /// normal of a hyperplane supporting S_ov at x0 + t* d.
  void SetGauge(const VectorXd& x0, const VectorXd& d);
  double RayLength() const { return lp_.col_value(col_ray_); }
  VectorXd RayDual() const;
  /// Polytope mode: switches to the recession cone of the lifted polyhedron (every finite bound
  /// replaced by 0) with the twist boxed to [-1, 1]^D, and back. A positive optimum of c . rdot
  /// there is a ray of S_ov along which c grows without bound.
  void SetRecession(bool on);

  LpOutcome Solve(const LpSolveOptions& options = {}) { return lp_.Solve(options); }
  /// Twist part of the last solution.
  VectorXd Twist() const;
  double Alpha() const { return lp_.col_value(col_alpha_); }

  /// Primal and row duals of the last optimal Solve().
  LpPoint Point() const;
  /// Measure mode: the contact forces f_i on the object [N] of REFS block b in the last optimal
  /// Solve(), one d-vector per contact of the loaded system (F: f_i; N and S: lambda_i times
  /// their force direction; D: zero).
  std::vector<VectorXd> ContactForces(int block = 0) const;
  /// Measure mode, sensitivity: the Lagrangian  c.x + sum_i pi_i (b_i - a_i(system) . x)  of the
  /// LP that Load(system, kMeasure, blocks), SetRefs(0, *w) (when w is given) and
  /// SetDirection(rhat) would pose, at the fixed point `at`; b_i is the bound of row i that the
  /// sign of pi_i says is active. At the system whose optimum `at` is, it equals the optimum
  /// alpha, and its derivative along a smooth change of the data (contacts, Jacobians, gravity
  /// torques, REFS) is alpha's (the envelope theorem, where the optimal basis is unique and
  /// stays optimal). Assembles only: the GLPK problem is not touched, so use a second program
  /// (the structure must be the one of `at`).
  double Lagrangian(const GraspSystem& system, int blocks, const VectorXd* w, const VectorXd& rhat, const LpPoint& at);

  int twist_dim() const { return D_; }
  LinearProgram& lp() { return lp_; }

 private:
  void AddCoef(int row, int col, double value);
  // Builds the triplets, bounds and column layout for `system` without touching GLPK; returns
  // the structure's signature. Its steps: the columns, each contact's frames, then the rows in
  // order (velocity, the polytope's twist rows, joint speeds, operating ranges, REFS blocks).
  std::vector<int> Assemble(const GraspSystem& system, Mode mode, int blocks);
  struct ContactFrames;
  int NewRow(double lo, double hi);  // its index
  void LayOutColumns(const GraspSystem& system, int blocks, bool uniform);
  ContactFrames Frames(const GraspSystem& system) const;
  void AddVelocityRows(const GraspSystem& system, const ContactFrames& frames);
  void AddTwistRows(const GraspSystem& system);
  void AddSpeedRows(int joints);
  void AddRangeRows(const GraspSystem& system, bool uniform, std::vector<int>* signature);
  void AddBlockRows(const GraspSystem& system, int block, const ContactFrames& frames);

  LinearProgram lp_;
  std::vector<int> signature_;
  Mode mode_ = Mode::kMeasure;
  int D_ = 0;
  int col_alpha_ = -1, col_rho_ = -1, col_rdot_ = 0;
  // The first column of qdot and of each operating-range bound, [tau|qdot][max|min] (with one
  // polygon for all quadrants, max and min share T and W); a min bound is min_sign x its column.
  struct Layout {
    int qdot = 0;
    int bound[2][2] = {{0, 0}, {0, 0}};
    double min_sign = 1.0;
  };
  Layout layout_;
  int row_velocity_ = 0;              // first contact velocity row
  int col_ray_ = -1, row_ray_ = -1;   // polytope: t and the rows rdot - t d = x0
  bool gauge_ = false;                // polytope: gauge LP loaded (else support LP)
  MatrixXd velocity_twist_;           // their rdot coefficients, -H G^T (one row per velocity row)
  VectorXd direction_;                // measure mode: the current rhat
  std::vector<int> row_equilibrium_;  // first equilibrium row per block
  // Force columns: the first of block 0, per-block stride, each contact's offset, its size (d,
  // 1 or 0) and, for N and S points, its force direction.
  int col_force0_ = 0, forces_per_block_ = 0;
  std::vector<int> force_offset_, force_size_;
  std::vector<VectorXd> force_direction_;
  // Triplet scratch, reused between loads.
  std::vector<int> tr_row_, tr_col_;
  std::vector<double> tr_val_;
  std::vector<double> row_lo_, row_hi_, col_lo_, col_hi_;
  std::vector<int> idx_;
  std::vector<double> val_;
};

}  // namespace tvmmp
