#include "tvmmp/metric/linear_program.h"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace tvmmp {

const char* ToString(LpStatus s) {
  switch (s) {
    case LpStatus::kOptimal:
      return "optimal";
    case LpStatus::kInfeasible:
      return "infeasible";
    case LpStatus::kUnbounded:
      return "unbounded";
    case LpStatus::kFailed:
      return "failed";
  }
  return "?";
}

namespace {

// GLPK's terminal output goes nowhere: a library must not write what the user did not ask for.
int SilentTerminal(void*, const char*) { return 1; }

// GLPK keeps one environment per thread (thread-local storage in Debian's build) and never
// frees it on its own: a planner's worker threads would each leak it. This per-thread guard
// silences the environment when the thread's first problem is made and frees it when the thread
// ends, unless a problem of that thread is still alive then (it is left as it is).
struct GlpkThreadEnvironment {
  int live = 0;
  GlpkThreadEnvironment() {
    glp_term_out(GLP_OFF);
    glp_term_hook(SilentTerminal, nullptr);
  }
  ~GlpkThreadEnvironment() {
    if (live == 0) {
      glp_free_env();
    }
  }
};

GlpkThreadEnvironment& ThreadEnvironment() {
  thread_local GlpkThreadEnvironment env;
  return env;
}

const char* SimplexCode(int ret) {
  switch (ret) {
    case 0:
      return "ok";
    case GLP_EBADB:
      return "invalid initial basis (GLP_EBADB)";
    case GLP_ESING:
      return "singular basis matrix (GLP_ESING)";
    case GLP_ECOND:
      return "ill-conditioned basis matrix (GLP_ECOND)";
    case GLP_EBOUND:
      return "incorrect bounds (GLP_EBOUND)";
    case GLP_EFAIL:
      return "solver failure (GLP_EFAIL)";
    case GLP_EOBJLL:
      return "objective lower limit reached (GLP_EOBJLL)";
    case GLP_EOBJUL:
      return "objective upper limit reached (GLP_EOBJUL)";
    case GLP_EITLIM:
      return "iteration limit exceeded (GLP_EITLIM)";
    case GLP_ETMLIM:
      return "time limit exceeded (GLP_ETMLIM)";
    case GLP_ENOPFS:
      return "no primal feasible solution (GLP_ENOPFS)";
    case GLP_ENODFS:
      return "no dual feasible solution (GLP_ENODFS)";
    default:
      return "unknown GLPK error";
  }
}

// An "optimal" basis is believed only when its solution meets the optimality conditions on the
// original data: primal equalities and bounds, dual equalities and bounds (relative errors as
// glp_check_kkt defines them). GLPK's simplex has been seen ending on a wrong "optimum" of a
// scaled problem (a dual bound off by 1) and on a wrong "no feasible solution" after a warm
// start; the problem is therefore never scaled, and both verdicts are re-checked.
constexpr double kKktTol = 1e-6;

double KktError(glp_prob* lp) {
  double worst = 0.0;
  for (int cond : {GLP_KKT_PE, GLP_KKT_PB, GLP_KKT_DE, GLP_KKT_DB}) {
    double ae_max, re_max;
    int ae_ind, re_ind;
    glp_check_kkt(lp, GLP_SOL, cond, &ae_max, &ae_ind, &re_max, &re_ind);
    worst = std::max(worst, re_max);
  }
  return worst;
}

void SetBounds(glp_prob* lp, bool row, int k, double lo, double hi) {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  int type;
  if (has_lo && has_hi) {
    type = lo == hi ? GLP_FX : GLP_DB;
  } else if (has_lo) {
    type = GLP_LO;
  } else if (has_hi) {
    type = GLP_UP;
  } else {
    type = GLP_FR;
  }
  const double l = has_lo ? lo : 0.0, u = has_hi ? hi : 0.0;
  if (row) {
    glp_set_row_bnds(lp, k, type, l, u);
  } else {
    glp_set_col_bnds(lp, k, type, l, u);
  }
}

}  // namespace

LinearProgram::LinearProgram() {
  ++ThreadEnvironment().live;
  lp_ = glp_create_prob();
}

LinearProgram::~LinearProgram() {
  if (lp_ != nullptr) {
    glp_delete_prob(lp_);
    --ThreadEnvironment().live;
  }
}

LinearProgram::LinearProgram(LinearProgram&& o) noexcept
    : lp_(std::exchange(o.lp_, nullptr)),
      rows_(o.rows_),
      cols_(o.cols_),
      ia_(std::move(o.ia_)),
      ja_(std::move(o.ja_)),
      ar_(std::move(o.ar_)) {}

LinearProgram& LinearProgram::operator=(LinearProgram&& o) noexcept {
  std::swap(lp_, o.lp_);
  std::swap(rows_, o.rows_);
  std::swap(cols_, o.cols_);
  ia_.swap(o.ia_);
  ja_.swap(o.ja_);
  ar_.swap(o.ar_);
  return *this;
}

void LinearProgram::Reset(int rows, int cols) {
  glp_erase_prob(lp_);
  rows_ = rows;
  cols_ = cols;
  if (rows > 0) glp_add_rows(lp_, rows);
  if (cols > 0) glp_add_cols(lp_, cols);
}

void LinearProgram::SetColBounds(int j, double lo, double hi) { SetBounds(lp_, false, j + 1, lo, hi); }
void LinearProgram::SetRowBounds(int i, double lo, double hi) { SetBounds(lp_, true, i + 1, lo, hi); }
void LinearProgram::SetObjective(int j, double c) { glp_set_obj_coef(lp_, j + 1, c); }
void LinearProgram::SetMaximize(bool maximize) { glp_set_obj_dir(lp_, maximize ? GLP_MAX : GLP_MIN); }

void LinearProgram::LoadMatrix(const std::vector<int>& row, const std::vector<int>& col,
                               const std::vector<double>& value) {
  const size_t n = value.size();
  ia_.resize(n + 1);
  ja_.resize(n + 1);
  ar_.resize(n + 1);
  for (size_t k = 0; k < n; ++k) {
    ia_[k + 1] = row[k] + 1;
    ja_[k + 1] = col[k] + 1;
    ar_[k + 1] = value[k];
  }
  glp_load_matrix(lp_, static_cast<int>(n), ia_.data(), ja_.data(), ar_.data());
}

void LinearProgram::SetColumn(int j, int n, const int* rows, const double* values) {
  ia_.resize(std::max<size_t>(ia_.size(), n + 1));
  ar_.resize(std::max<size_t>(ar_.size(), n + 1));
  for (int k = 0; k < n; ++k) {
    ia_[k + 1] = rows[k] + 1;
    ar_[k + 1] = values[k];
  }
  glp_set_mat_col(lp_, j + 1, n, ia_.data(), ar_.data());
}

void LinearProgram::GetBasis(Basis* b) const {
  b->row.resize(rows_);
  b->col.resize(cols_);
  for (int i = 0; i < rows_; ++i) b->row[i] = static_cast<signed char>(glp_get_row_stat(lp_, i + 1));
  for (int j = 0; j < cols_; ++j) b->col[j] = static_cast<signed char>(glp_get_col_stat(lp_, j + 1));
}

void LinearProgram::SetBasis(const Basis& b) {
  if (static_cast<int>(b.row.size()) != rows_ || static_cast<int>(b.col.size()) != cols_) return;
  for (int i = 0; i < rows_; ++i) glp_set_row_stat(lp_, i + 1, b.row[i]);
  for (int j = 0; j < cols_; ++j) glp_set_col_stat(lp_, j + 1, b.col[j]);
}

double LinearProgram::col_value(int j) const { return glp_get_col_prim(lp_, j + 1); }
double LinearProgram::row_dual(int i) const { return glp_get_row_dual(lp_, i + 1); }

LpOutcome LinearProgram::Solve(const LpSolveOptions& options) {
  LpOutcome out;
  const int it0 = glp_get_it_cnt(lp_);
  struct ItGuard {
    glp_prob* lp;
    int it0;
    LpOutcome* out;
    ~ItGuard() { out->iterations = glp_get_it_cnt(lp) - it0; }
  } guard{lp_, it0, &out};
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;  // keeps the warm start
  parm.it_lim = options.iteration_limit;
  parm.meth = options.method == LpMethod::kDual ? GLP_DUALP : GLP_PRIMAL;
  // Textbook pricing by default: on the measure's small LPs (~130 x 60) it beats projected
  // steepest edge by ~15%; the iteration count is about the same.
  parm.pricing = options.steepest_edge ? GLP_PT_PSE : GLP_PT_STD;
  std::string reasons;
  auto classify = [&](int ret, bool presolved) -> bool {
    ++out.attempts;
    if (presolved && ret == GLP_ENOPFS) {
      out.status = LpStatus::kInfeasible;
      return true;
    }
    if (ret == 0) {
      switch (glp_get_status(lp_)) {
        case GLP_OPT: {
          const double kkt = KktError(lp_);
          if (kkt > kKktTol) {
            reasons += reasons.empty() ? "" : "; ";
            reasons += "optimality conditions violated (relative error " + std::to_string(kkt) + ")";
            return false;
          }
          out.status = LpStatus::kOptimal;
          out.objective = glp_get_obj_val(lp_);
          return true;
        }
        case GLP_NOFEAS:
          out.status = LpStatus::kInfeasible;
          return true;
        case GLP_UNBND:
          out.status = LpStatus::kUnbounded;
          return true;
        default:
          break;
      }
      reasons += reasons.empty() ? "" : "; ";
      reasons += "simplex ended without a definite status";
      return false;
    }
    reasons += reasons.empty() ? "" : "; ";
    reasons += SimplexCode(ret);
    return false;
  };
  bool done = classify(glp_simplex(lp_, &parm), false);
  if (!done || out.status != LpStatus::kOptimal) {
    // Numerical trouble, or a verdict other than optimal: GLPK's simplex can end a warm start
    // on a stale basis with a wrong "no feasible solution" (seen on the paper's Case 2: the
    // exact simplex then finds the optimum). Such a verdict is believed only when a cold start
    // from a fresh, well-conditioned basis repeats it.
    glp_adv_basis(lp_, 0);
    done = classify(glp_simplex(lp_, &parm), false);
  }
  if (!done) {
    glp_std_basis(lp_);
    parm.meth = GLP_DUALP;
    parm.it_lim = options.iteration_limit * 4;
    done = classify(glp_simplex(lp_, &parm), false);
  }
  if (!done) {
    parm.presolve = GLP_ON;
    parm.meth = GLP_PRIMAL;
    done = classify(glp_simplex(lp_, &parm), true);
  }
  if (!done) {
    out.status = LpStatus::kFailed;
    out.reason = "GLPK: " + reasons;
    return out;
  }
  if (options.exact) {
    glp_smcp eparm;
    glp_init_smcp(&eparm);
    eparm.msg_lev = GLP_MSG_OFF;
    const int ret = glp_exact(lp_, &eparm);
    if (ret != 0) {
      out.status = LpStatus::kFailed;
      out.reason = std::string("GLPK exact simplex: ") + SimplexCode(ret);
      return out;
    }
    out = LpOutcome{};
    out.attempts = 1;
    switch (glp_get_status(lp_)) {
      case GLP_OPT:
        out.status = LpStatus::kOptimal;
        out.objective = glp_get_obj_val(lp_);
        break;
      case GLP_NOFEAS:
        out.status = LpStatus::kInfeasible;
        break;
      case GLP_UNBND:
        out.status = LpStatus::kUnbounded;
        break;
      default:
        out.status = LpStatus::kFailed;
        out.reason = "GLPK exact simplex ended without a definite status";
    }
  }
  return out;
}

}  // namespace tvmmp
