#include "tvmmp/metric/measure.h"

#include <algorithm>
#include <cmath>

#include "tvmmp/error.h"

namespace tvmmp {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void MeasureWorkspace::Evaluate(const GraspSystem& s, const MeasureOptions& options, MeasureResult* out) {
  const int K = static_cast<int>(s.refs.size());
  const int R = static_cast<int>(s.rvds.size());
  bool any_direction = false;
  for (const VectorXd& r : s.rvds) any_direction |= !r.isZero(0.0);
  if (!any_direction) {
    throw Error("rvds: the measure needs at least one non-zero RVDS vertex");
  }
  out->robust = options.robust;
  out->pairs.clear();
  out->failed_refs = -1;
  out->binding_refs = out->binding_rvds = -1;
  out->reason.clear();
  out->lp_count = 0;

  const int blocks = options.robust ? K : 1;
  if (program_.Load(s, LiftedProgram::Mode::kMeasure, blocks)) {
    ++rebuilds_;
    bases_.clear();
  }
  bases_.resize(static_cast<size_t>(K) * R);
  LpSolveOptions lp_options;
  lp_options.exact = options.exact;
  lp_options.iteration_limit = options.iteration_limit;

  const int outer = options.robust ? 1 : K;
  for (int k = 0; k < outer; ++k) {
    if (!options.robust) program_.SetRefs(0, s.refs[k]);
    bool held = true;
    for (int l = 0; l < R; ++l) {
      if (s.rvds[l].isZero(0.0)) continue;  // Remark 3
      if (!held) {
        // Whether w_k can be held does not depend on the direction (alpha = 0 with any joint
        // speed bound is always admissible), so the remaining pairs of k are infeasible too.
        PairResult p;
        p.refs = options.robust ? -1 : k;
        p.rvds = l;
        p.status = LpStatus::kInfeasible;
        p.reason = out->pairs.back().reason;
        out->pairs.push_back(p);
        continue;
      }
      program_.SetDirection(s.rvds[l]);
      Basis& basis = bases_[static_cast<size_t>(k) * R + l];
      if (!basis.empty()) program_.lp().SetBasis(basis);
      const LpOutcome o = program_.Solve(lp_options);
      if (o.status == LpStatus::kOptimal) program_.lp().GetBasis(&basis);
      ++out->lp_count;
      PairResult p;
      p.refs = options.robust ? -1 : k;
      p.rvds = l;
      p.status = o.status;
      if (o.status == LpStatus::kOptimal) {
        // alpha >= 0 is a constraint of eq. (28); the simplex may return -1e-15 for 0.
        p.alpha = std::max(0.0, o.objective);
      } else if (o.status == LpStatus::kUnbounded) {
        p.alpha = kInf;
      } else if (o.status == LpStatus::kInfeasible) {
        p.reason = options.robust
                       ? "some REFS vertex cannot be held within the joint torque limits"
                       : "REFS vertex " + std::to_string(k) + " cannot be held within the joint torque limits";
      } else {
        p.reason = o.reason;
      }
      held = p.status != LpStatus::kInfeasible;
      out->pairs.push_back(p);
    }
  }

  // Overall status: failed > infeasible > optimal (finite minimum) > unbounded.
  const PairResult* failed = nullptr;
  const PairResult* infeasible = nullptr;
  const PairResult* best = nullptr;
  for (const PairResult& p : out->pairs) {
    if (p.status == LpStatus::kFailed && failed == nullptr) failed = &p;
    if (p.status == LpStatus::kInfeasible && infeasible == nullptr) infeasible = &p;
    if (p.status == LpStatus::kOptimal || p.status == LpStatus::kUnbounded) {
      if (best == nullptr || p.alpha < best->alpha) best = &p;
    }
  }
  if (options.robust && infeasible != nullptr) {
    // Say which REFS vertex fails: the first one that cannot be held on its own.
    if (program_.Load(s, LiftedProgram::Mode::kMeasure, 1)) {
      ++rebuilds_;
      bases_.clear();
    }
    int first_rvds = 0;
    while (s.rvds[first_rvds].isZero(0.0)) ++first_rvds;
    program_.SetDirection(s.rvds[first_rvds]);
    for (int k = 0; k < K && out->failed_refs < 0; ++k) {
      program_.SetRefs(0, s.refs[k]);
      ++out->lp_count;
      if (program_.Solve(lp_options).status == LpStatus::kInfeasible) out->failed_refs = k;
    }
  }
  out->distribution.clear();
  out->tvmmp = std::numeric_limits<double>::quiet_NaN();
  if (failed != nullptr) {
    out->status = LpStatus::kFailed;
    out->reason = "GLPK could not solve pair (refs " + std::to_string(failed->refs) + ", rvds " +
                  std::to_string(failed->rvds) + "): " + failed->reason;
    return;
  }
  if (infeasible != nullptr) {
    out->status = LpStatus::kInfeasible;
    if (!options.robust) out->failed_refs = infeasible->refs;
    out->reason = out->failed_refs >= 0 ? "REFS vertex " + std::to_string(out->failed_refs) +
                                              " cannot be held within the joint torque limits"
                                        : "the REFS vertices cannot be held together by one joint motion";
    return;
  }
  out->tvmmp = best->alpha;
  out->status = std::isinf(best->alpha) ? LpStatus::kUnbounded : LpStatus::kOptimal;
  if (out->status == LpStatus::kUnbounded) {
    out->reason = "the hand does not limit the object's velocity along any RVDS vertex";
  } else {
    out->binding_refs = best->refs;
    out->binding_rvds = best->rvds;
  }
  out->distribution.assign(R, VectorXd::Zero(s.twist_dim()));
  std::vector<double> min_alpha(R, kInf);
  for (const PairResult& p : out->pairs) min_alpha[p.rvds] = std::min(min_alpha[p.rvds], p.alpha);
  for (int l = 0; l < R; ++l) {
    if (s.rvds[l].isZero(0.0)) continue;
    for (int m = 0; m < s.twist_dim(); ++m) {
      const double v = s.rvds[l][m];
      out->distribution[l][m] = v == 0.0 ? 0.0 : min_alpha[l] * v;  // Remark 4
    }
  }
}

MeasureSensitivity MeasureWorkspace::Sensitivity(const GraspSystem& s, const MeasureOptions& options,
                                                 const MeasureResult& result) {
  if (result.status != LpStatus::kOptimal || result.binding_rvds < 0) {
    throw Error(std::string("TVMMP sensitivity: the measure is ") + ToString(result.status) + ", not optimal");
  }
  return Sensitivity(s, options, result.binding_refs, result.binding_rvds);
}

MeasureSensitivity MeasureWorkspace::Sensitivity(const GraspSystem& s, const MeasureOptions& options, int refs,
                                                 int rvds) {
  MeasureSensitivity out;
  out.robust = options.robust;
  out.refs = options.robust ? -1 : refs;
  out.rvds = rvds;
  if (rvds < 0 || rvds >= static_cast<int>(s.rvds.size()) ||
      (!options.robust && (refs < 0 || refs >= static_cast<int>(s.refs.size())))) {
    throw Error("TVMMP sensitivity: (refs " + std::to_string(refs) + ", rvds " + std::to_string(rvds) +
                ") is not a pair of the system");
  }
  const int K = static_cast<int>(s.refs.size()), R = static_cast<int>(s.rvds.size());
  if (program_.Load(s, LiftedProgram::Mode::kMeasure, options.robust ? K : 1)) {
    ++rebuilds_;
    bases_.assign(static_cast<size_t>(K) * R, Basis{});
  }
  if (!options.robust) program_.SetRefs(0, s.refs[out.refs]);
  program_.SetDirection(s.rvds[out.rvds]);
  const Basis& basis = bases_[static_cast<size_t>(options.robust ? 0 : out.refs) * R + out.rvds];
  if (!basis.empty()) program_.lp().SetBasis(basis);
  LpSolveOptions lp_options;
  lp_options.exact = options.exact;
  lp_options.iteration_limit = options.iteration_limit;
  const LpOutcome o = program_.Solve(lp_options);
  if (o.status != LpStatus::kOptimal) {
    throw Error(std::string("TVMMP sensitivity: the pair's LP re-solved as ") + ToString(o.status) + ": " + o.reason);
  }
  out.point = program_.Point();
  out.forces = program_.ContactForces(0);
  return out;
}

double MeasureWorkspace::Lagrangian(const GraspSystem& s, const MeasureSensitivity& at) {
  const int K = static_cast<int>(s.refs.size()), R = static_cast<int>(s.rvds.size());
  if (at.rvds < 0 || at.rvds >= R || (!at.robust && (at.refs < 0 || at.refs >= K))) {
    throw Error("TVMMP sensitivity: pair (refs " + std::to_string(at.refs) + ", rvds " + std::to_string(at.rvds) +
                ") is not a pair of a system with " + std::to_string(K) + " REFS and " + std::to_string(R) +
                " RVDS vertices");
  }
  return scratch_.Lagrangian(s, at.robust ? K : 1, at.robust ? nullptr : &s.refs[at.refs], s.rvds[at.rvds], at.point);
}

MeasureResult MeasureWorkspace::Evaluate(const GraspSystem& system, const MeasureOptions& options) {
  MeasureResult r;
  Evaluate(system, options, &r);
  return r;
}

MeasureResult ComputeTvmmp(const GraspSystem& system, const MeasureOptions& options) {
  MeasureWorkspace ws;
  return ws.Evaluate(system, options);
}

}  // namespace tvmmp
