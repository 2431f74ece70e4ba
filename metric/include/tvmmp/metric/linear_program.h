// A thin owner of one GLPK problem: the only place the metric talks to GLPK. Every GLPK return
// code is turned into an LpOutcome here; GLPK never prints to the terminal.
//
// Thread safety: one LinearProgram per thread, made and destroyed in that thread. Debian's
// GLPK 5.0 keeps its environment in thread-local storage, so distinct problems in distinct
// threads are independent; the environment is freed when its thread ends.
#pragma once

#include <string>
#include <vector>

struct glp_prob;

namespace tvmmp {

enum class LpStatus { kOptimal, kInfeasible, kUnbounded, kFailed };
/// "optimal", "infeasible", "unbounded", "failed".
const char* ToString(LpStatus s);

struct LpOutcome {
  LpStatus status = LpStatus::kFailed;
  double objective = 0.0;
  int attempts = 0;    ///< 1 when the warm start succeeded at once
  int iterations = 0;  ///< simplex iterations over all attempts
  std::string reason;  ///< set when status is kFailed: what GLPK reported
};

/// The simplex GLPK starts with. Primal suits a changed objective (the last basis stays primal
/// feasible); dual suits changed bounds or columns, where the last basis is rarely primal
/// feasible any more.
enum class LpMethod { kPrimal, kDual };

struct LpSolveOptions {
  int iteration_limit = 100000;  ///< simplex iterations per attempt
  LpMethod method = LpMethod::kPrimal;
  bool steepest_edge = false;  ///< projected steepest-edge pricing instead of textbook
  bool exact = false;          ///< re-solve with GLPK's exact rational simplex (glp_exact)
};

/// A simplex basis: GLPK's status (GLP_BS, GLP_NL, ...) of every row and column.
struct Basis {
  std::vector<signed char> row, col;
  bool empty() const { return row.empty(); }
};

class LinearProgram {
 public:
  LinearProgram();
  ~LinearProgram();
  LinearProgram(const LinearProgram&) = delete;
  LinearProgram& operator=(const LinearProgram&) = delete;
  LinearProgram(LinearProgram&& other) noexcept;
  LinearProgram& operator=(LinearProgram&& other) noexcept;

  /// Erases the problem and creates `rows` x `cols` empty constraints (0-based indices below).
  void Reset(int rows, int cols);
  int rows() const { return rows_; }
  int cols() const { return cols_; }

  /// Bounds may be +-infinity; lo == hi fixes the row or column.
  void SetColBounds(int j, double lo, double hi);
  void SetRowBounds(int i, double lo, double hi);
  void SetObjective(int j, double c);
  void SetMaximize(bool maximize);

  /// Replaces the whole constraint matrix by triplets (0-based, no duplicates), keeping the
  /// basis statuses so the next Solve() starts from the previous basis.
  void LoadMatrix(const std::vector<int>& row, const std::vector<int>& col, const std::vector<double>& value);
  /// Replaces column j's coefficients (0-based rows, no duplicates).
  void SetColumn(int j, int n, const int* rows, const double* values);

  /// Solves from the current basis. An "optimal" verdict must pass a KKT check; any other
  /// verdict or a GLPK failure is re-solved from an advanced basis, then with the dual simplex,
  /// then with the presolver. The problem is never scaled.
  LpOutcome Solve(const LpSolveOptions& options = {});
  double col_value(int j) const;
  /// Dual value of row i at the last optimum: d objective / d (row bound).
  double row_dual(int i) const;
  /// Saves / restores the basis (a basis of another size is ignored). A restored basis that
  /// no longer suits the data is repaired by Solve()'s retries.
  void GetBasis(Basis* basis) const;
  void SetBasis(const Basis& basis);

 private:
  glp_prob* lp_ = nullptr;
  int rows_ = 0;
  int cols_ = 0;
  // 1-based scratch arrays for GLPK calls, kept to avoid allocation between solves.
  std::vector<int> ia_, ja_;
  std::vector<double> ar_;
};

}  // namespace tvmmp
