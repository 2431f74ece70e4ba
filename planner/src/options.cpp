// PlannerOptions::IsValid and its parts: every option's range, checked by the library (PlanGrasp
// and EvaluateGrasp throw with the message), not only by the command line.
#include <cmath>
#include <sstream>
#include <string>

#include "tvmmp/planner/planner.h"

namespace tvmmp::planner {
namespace {

// Records the first failure: "name = value: must be ...".
class Checker {
 public:
  explicit Checker(std::string prefix) : prefix_(std::move(prefix)) {}
  template <class T>
  void AtLeast(const char* name, T value, T low) {
    if (!failed() && !(value >= low)) Fail(name, value, "must be at least " + Str(low));
  }
  void Positive(const char* name, double value) {
    if (!failed() && !(value > 0.0 && std::isfinite(value))) Fail(name, value, "must be positive and finite");
  }
  void NonNegative(const char* name, double value) {
    if (!failed() && !(value >= 0.0 && std::isfinite(value))) Fail(name, value, "must be at least 0 and finite");
  }
  bool Done(std::string* why) const {
    if (failed() && why) *why = message_;
    return !failed();
  }

 private:
  template <class T>
  static std::string Str(T v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  template <class T>
  void Fail(const char* name, T value, const std::string& what) {
    message_ = prefix_ + name + " = " + Str(value) + ": " + what;
  }
  bool failed() const { return !message_.empty(); }
  std::string prefix_, message_;
};

}  // namespace

bool SearchOptions::IsValid(std::string* why) const {
  Checker c("search.");
  c.AtLeast("max_candidates", max_candidates, 0);
  c.AtLeast("min_valid", min_valid, 0);
  c.AtLeast("extra_batches", extra_batches, 0);
  c.AtLeast("profile_candidates", profile_candidates, 1);
  c.AtLeast("finger_poses", finger_poses, 1);
  c.AtLeast("place_attempts", place_attempts, 1);
  c.AtLeast("wrist_attempts", wrist_attempts, 1);
  c.AtLeast("whole_candidates", whole_candidates, 0);
  c.AtLeast("rescue_candidates", rescue_candidates, 0);
  c.AtLeast("library_round", library_round, 1);
  c.AtLeast("library_target", library_target, 1);
  c.AtLeast("library_rounds", library_rounds, 1);
  c.AtLeast("ascent_starts", ascent_starts, 0);
  c.AtLeast("ascent_sweeps", ascent_sweeps, 1);
  c.AtLeast("ascent_variants", ascent_variants, 1);
  return c.Done(why);
}

bool ContactOptions::IsValid(std::string* why) const {
  Checker c("contact.");
  c.NonNegative("band.gap_tol", band.gap_tol);
  c.NonNegative("band.penetration_tol", band.penetration_tol);
  c.NonNegative("sharp_edge_margin", sharp_edge_margin);
  c.NonNegative("link_clearance", link_clearance);
  if (friction_safety >= 0.0 || std::isnan(friction_safety)) c.AtLeast("friction_safety", friction_safety, 1.0);
  return c.Done(why);
}

bool ApproachOptions::IsValid(std::string* why) const {
  Checker c("approach.");
  c.AtLeast("iterations", iterations, 1);
  c.AtLeast("free_iterations", free_iterations, 1);
  c.AtLeast("library_iterations", library_iterations, 0);
  c.Positive("time_cap", time_cap);
  c.Positive("check_resolution", check_resolution);
  c.NonNegative("back_off", back_off);
  return c.Done(why);
}

bool RefineOptions::IsValid(std::string* why) const {
  Checker c("refine.");
  c.AtLeast("evaluations", evaluations, 0);
  c.AtLeast("rounds", rounds, 1);
  c.Positive("step", step);
  c.AtLeast("starts", starts, 1);
  c.NonNegative("distinct", distinct);
  c.AtLeast("ascent_steps", ascent_steps, 0);
  return c.Done(why);
}

bool PlannerOptions::IsValid(std::string* why) const {
  Checker c("");
  c.Positive("time_limit", time_limit);
  c.AtLeast("threads", threads, 0);
  c.AtLeast("verify_candidates", verify_candidates, 1);
  c.AtLeast("num_grasps", num_grasps, 1);
  c.NonNegative("grasp_distance", grasp_distance);
  return c.Done(why) && search.IsValid(why) && contact.IsValid(why) && approach.IsValid(why) && refine.IsValid(why);
}

}  // namespace tvmmp::planner
