// The planner's configuration space in OMPL (joints; SE(3) x joints for a free hand), the
// conversions to and from it, a seeded state sampler, and the validity checker that runs the
// collision scene's checks on OMPL states. Used by the candidate sampler and the approach.
#pragma once

#include <ompl/base/StateSampler.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/StateValidityChecker.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "problem.h"
#include "scene.h"

namespace tvmmp::planner {

// The space, with the free wrist's position within [lo, hi] (world) [m]; a fixed hand's space
// is its joints only.
ompl::base::StateSpacePtr MakeSpace(const GraspProblem& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
void ToState(const GraspProblem& p, const Eigen::Isometry3d& base, const Eigen::VectorXd& q, ompl::base::State* s);
void FromState(const GraspProblem& p, const ompl::base::State* s, Eigen::Isometry3d* base, Eigen::VectorXd* q);

// OMPL's default samplers draw from process-wide seeds; this one draws from its own generator
// so that every query is reproducible from the run's seed: uniform within the joint bounds, and
// for SE(3) uniform in the position bounds with a uniform rotation.
std::shared_ptr<ompl::base::StateSampler> MakeSeededSampler(const ompl::base::StateSpace* space, std::uint64_t seed);

// The scene's checks on OMPL states; it owns its scene (OMPL calls isValid from the planner's
// thread only here: RRT-Connect and the sampling loop are single-threaded per checker).
//  - kGrasp: every fingertip touching (in the band), the rest clear (Scene::Check);
//  - kFree: nothing touching, nothing penetrating (the free hand's approach);
//  - kFinger: one finger moving among the others at rest, its own joints being the state
//    (Scene::CheckMoving), the rest of the hand at `rest`.
class HandValidityChecker : public ompl::base::StateValidityChecker {
 public:
  enum class Mode { kGrasp, kFree, kFinger };
  HandValidityChecker(const ompl::base::SpaceInformationPtr& si, const GraspProblem& p, Mode mode);

  bool isValid(const ompl::base::State* s) const override;

  // kFinger: which finger moves, and the hand's joints and base otherwise.
  void SetFinger(int f, const Eigen::VectorXd& rest, const Eigen::Isometry3d& base);
  // The verdict and detail of the last isValid call.
  const Verdict& last() const { return last_; }
  const std::string& detail() const { return detail_; }

 private:
  const GraspProblem& p_;
  Mode mode_;
  std::unique_ptr<Scene> scene_;
  int finger_ = -1;
  Eigen::VectorXd rest_;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  mutable Verdict last_;
  mutable std::string detail_;
};

}  // namespace tvmmp::planner
