// Problem 2: the joint torque-velocity pair based manipulability measure parameter (TVMMP),
// eqs. (27)-(29), metric/spec.md section 4.
//
//   alpha_kl = max alpha  s.t. rdot = alpha rhat_l, every constraint of eq. (28) with w_ex = w_k
//   TVMMP    = min_{k,l} alpha_kl over the non-zero RVDS vertices (Remark 3).
//
// Robust variant (beyond the paper): per RVDS vertex one LP with one force vector per REFS vertex
// and a shared joint motion and shared torque bounds (as in eq. (25)); never larger than TVMMP.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/metric/lifted_program.h"

namespace tvmmp {

struct MeasureOptions {
  bool robust = false;  ///< one shared joint motion for every REFS vertex
  bool exact = false;   ///< confirm every LP with GLPK's exact rational simplex (slow)
  int iteration_limit = 100000;
};

struct PairResult {
  int refs = -1;  ///< REFS vertex (0-based); -1 in the robust variant (all of them)
  int rvds = -1;  ///< RVDS vertex (0-based, file order)
  LpStatus status = LpStatus::kFailed;
  double alpha = std::numeric_limits<double>::quiet_NaN();  ///< valid when optimal
  std::string reason;                                       ///< why the pair is infeasible or failed
};

struct MeasureResult {
  /// optimal: a finite TVMMP; infeasible: some REFS vertex cannot be held within the torque
  /// limits (failed_refs says which); unbounded: no RVDS direction is limited; failed: GLPK
  /// could not solve a pair (see the pair's reason).
  LpStatus status = LpStatus::kFailed;
  double tvmmp = std::numeric_limits<double>::quiet_NaN();  ///< alpha*; +inf when unbounded
  int binding_refs = -1, binding_rvds = -1;                 ///< the first pair reaching the minimum
  int failed_refs = -1;                                     ///< first REFS vertex that cannot be held
  bool robust = false;
  std::vector<PairResult> pairs;  ///< refs-major, then RVDS order; zero RVDS vertices skipped
  /// Remark 4: (min_k alpha_kl) rhat_l for every RVDS vertex in file order (zeros for the zero
  /// vertex, +inf entries along an unbounded direction); empty unless optimal or unbounded.
  std::vector<VectorXd> distribution;
  std::string reason;  ///< one sentence on a non-optimal status
  int lp_count = 0;
};

/// The binding pair's LP solution, for first-order sensitivities of TVMMP (envelope theorem).
struct MeasureSensitivity {
  bool robust = false;
  int refs = -1, rvds = -1;  ///< the binding pair (refs -1 in the robust variant)
  LpPoint point;             ///< its optimal primal and row duals
  /// The contact forces on the object at that optimum [N], one d-vector per contact (F: f_i;
  /// N, S: lambda_i times the force direction; D and environment points as solved), for the
  /// pair's REFS vertex (robust: the first REFS block). One optimal distribution of possibly many.
  std::vector<VectorXd> forces;
};

/// Keeps the GLPK problem and its basis between the LPs of one grasp and between grasps of the
/// same structure (Pinocchio's Model/Data split: the GraspSystem is the model, this the data).
/// One workspace per thread.
class MeasureWorkspace {
 public:
  /// Evaluates TVMMP of a Finalize()d system. Throws Error when the system has no non-zero RVDS
  /// vertex. `result` is reused (no allocation once its vectors have grown).
  void Evaluate(const GraspSystem& system, const MeasureOptions& options, MeasureResult* result);
  MeasureResult Evaluate(const GraspSystem& system, const MeasureOptions& options = {});

  int rebuilds() const { return rebuilds_; }  ///< LP structures built from scratch so far

  /// After Evaluate(system, options, &result) returned an optimal TVMMP: the binding pair's
  /// optimal primal and dual solution (its LP re-solved from the basis kept for it). Throws Error
  /// when `result` is not optimal.
  MeasureSensitivity Sensitivity(const GraspSystem& system, const MeasureOptions& options, const MeasureResult& result);
  /// The same for any optimal pair (refs, rvds) of the last Evaluate() (refs -1 when robust):
  /// near-binding pairs give the pieces of TVMMP's subdifferential at a kink of the minimum.
  MeasureSensitivity Sensitivity(const GraspSystem& system, const MeasureOptions& options, int refs, int rvds);
  /// The binding LP's Lagrangian at `system`, a system of the structure Sensitivity() was taken
  /// at (the same contacts, states, joints and vertex counts; other positions, normals,
  /// Jacobians, gravity torques or REFS). It equals that TVMMP there, and its derivative along
  /// any smooth change of the data is d TVMMP, while the binding pair stays the minimum and its
  /// LP's optimal basis is unique (a kink of the min over pairs, or a degenerate LP, makes it a
  /// one-sided derivative). Costs one LP assembly and no solve: difference it for gradients.
  double Lagrangian(const GraspSystem& system, const MeasureSensitivity& at);

 private:
  LiftedProgram program_;
  LiftedProgram scratch_;  // Lagrangian(): assembled only
  int rebuilds_ = 0;
  // The optimal basis of every (REFS, RVDS) pair of the last grasp: the next grasp of the same
  // structure starts each pair from its own previous optimum.
  std::vector<Basis> bases_;
};

/// One-shot convenience: a fresh workspace.
MeasureResult ComputeTvmmp(const GraspSystem& system, const MeasureOptions& options = {});

}  // namespace tvmmp
