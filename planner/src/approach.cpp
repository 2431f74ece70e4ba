#include "approach.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace tvmmp::planner {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// One OMPL query in `si` (set up, with its validity checker) from `start` to `goal`: RRT-Connect
// with seeded sampling and the options' iteration budget (`seconds` only as a safety cap, and
// the run's time limit when `clock` is given), then
// shortcut greedily: from each waypoint straight to the farthest later one the motion validator
// accepts. The default budget: the approaches found take far fewer iterations, and a query that
// fails uses all of them (300 instead of 1500: the default ball run's approach stage 8.1 s ->
// 1.7 s with the same grasps on seeds 1-3).
bool Connect(const ob::SpaceInformationPtr& si, const ob::State* start, const ob::State* goal, int budget,
             double seconds, std::uint64_t seed, const RunClock* clock, og::PathGeometric* out) {
  if (!si->isValid(start) || !si->isValid(goal)) return false;
  // The straight motion first: it is what shortcutting would leave of any path it admits, and
  // one motion check instead of a tree (most reach checks of a finger closing on an object).
  if (si->checkMotion(start, goal)) {
    *out = og::PathGeometric(si, start, goal);
    return true;
  }
  si->getStateSpace()->setStateSamplerAllocator(
      [seed](const ob::StateSpace* sp) { return MakeSeededSampler(sp, seed); });
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto rrt = std::make_shared<og::RRTConnect>(si);
  rrt->setProblemDefinition(pdef);
  rrt->setup();
  int iterations = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerTerminationCondition ptc([&] {
    return ++iterations > budget ||
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > 8 * seconds ||
           (clock != nullptr && clock->OutOfTime());
  });
  if (rrt->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return false;
  const auto& g = *pdef->getSolutionPath()->as<og::PathGeometric>();
  og::PathGeometric shortcut(si);
  for (size_t i = 0; i < g.getStateCount();) {
    shortcut.append(g.getState(i));
    size_t j = g.getStateCount() - 1;
    while (j > i + 1 && !si->checkMotion(g.getState(i), g.getState(j))) --j;
    if (i == g.getStateCount() - 1) break;
    i = j;
  }
  *out = shortcut;
  return true;
}

}  // namespace

ApproachPlanner::~ApproachPlanner() = default;

ApproachPlanner::ApproachPlanner(const GraspProblem& p, const RunClock* clock) : p_(p), clock_(clock) {
  if (p.free_hand) return;
  for (size_t f = 0; f < p.hand.fingers.size(); ++f) {
    const std::vector<int>& dofs = p.hand.fingers[f].own_dofs;
    const int n = static_cast<int>(dofs.size());
    auto space = std::make_shared<ob::RealVectorStateSpace>(n);
    ob::RealVectorBounds jb(n);
    for (int k = 0; k < n; ++k) {
      jb.setLow(k, p.hand.dof(dofs[k]).lower);
      jb.setHigh(k, std::max(p.hand.dof(dofs[k]).upper, p.hand.dof(dofs[k]).lower + 1e-9));
    }
    space->setBounds(jb);
    FingerSpace fs;
    fs.si = std::make_shared<ob::SpaceInformation>(space);
    fs.checker = std::make_shared<HandValidityChecker>(fs.si, p, HandValidityChecker::Mode::kFinger);
    fs.si->setStateValidityChecker(fs.checker);
    fs.si->setStateValidityCheckingResolution(p.options.approach.check_resolution);
    fs.si->setup();
    fingers_.push_back(fs);
  }
}

bool ApproachPlanner::Plan(const Candidate& c, ApproachPath* out, int* failed_finger) {
  out->q.clear();
  out->base.clear();
  return p_.free_hand ? PlanFree(c, out) : PlanFixed(c, out, failed_finger);
}

bool ApproachPlanner::PlanFinger(int f, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                                 const Eigen::VectorXd& goal_q, std::vector<Eigen::VectorXd>* path, int iterations,
                                 std::uint64_t salt) {
  const std::vector<int>& dofs = p_.hand.fingers[f].own_dofs;
  const FingerSpace& fs = fingers_[f];
  fs.checker->SetFinger(f, q, base);
  ob::ScopedState<> start(fs.si), goal(fs.si);
  for (size_t k = 0; k < dofs.size(); ++k) {
    start[k] = q[dofs[k]];
    goal[k] = goal_q[dofs[k]];
  }
  og::PathGeometric g(fs.si);
  if (!Connect(fs.si, start.get(), goal.get(), iterations > 0 ? iterations : p_.options.approach.iterations,
               p_.options.approach.time_cap,
               Mix(p_.options.seed + 977 * static_cast<std::uint64_t>(f)) ^ (salt == 0 ? 0 : Mix(salt)), clock_, &g)) {
    return false;
  }
  Eigen::VectorXd x = q;
  for (size_t i = 1; i < g.getStateCount(); ++i) {
    const auto* v = g.getState(i)->as<ob::RealVectorStateSpace::StateType>();
    for (size_t k = 0; k < dofs.size(); ++k) x[dofs[k]] = v->values[k];
    path->push_back(x);
  }
  return true;
}

bool ApproachPlanner::PlanFixed(const Candidate& c, ApproachPath* out, int* failed_finger) {
  Eigen::VectorXd q = p_.hand.open_pose;
  out->q.push_back(q);
  for (size_t f = 0; f < fingers_.size(); ++f) {
    if (!PlanFinger(static_cast<int>(f), q, c.base, c.q, &out->q)) {
      if (failed_finger) *failed_finger = static_cast<int>(f);
      return false;
    }
    for (int d : p_.hand.fingers[f].own_dofs) q[d] = c.q[d];
  }
  // The fingers together from the open pose, else one after the other most of their way and
  // together for the rest.
  for (double from : {0.0, 0.5, 0.8, 0.95}) {
    std::vector<Eigen::VectorXd> together = Together(p_.hand, out->q, from, kTogetherWaypoints);
    if (!TogetherIsFree(c.base, together)) continue;
    out->q = std::move(together);
    break;
  }
  out->base.assign(out->q.size(), c.base);
  return true;
}

namespace {

// A finger's own sub-path in a fixed hand's path (the waypoints where its joints change), by
// joint-space length: its joints at a fraction u of the length.
class SubPath {
 public:
  SubPath(const std::vector<int>& dofs, const std::vector<Eigen::VectorXd>& path) : dofs_(dofs) {
    points_.push_back(Own(path.front()));
    length_.push_back(0.0);
    for (size_t k = 1; k < path.size(); ++k) {
      const Eigen::VectorXd v = Own(path[k]);
      const double step = (v - points_.back()).norm();
      if (step == 0.0) continue;
      points_.push_back(v);
      length_.push_back(length_.back() + step);
    }
  }
  // q with the finger's joints at fraction u of its sub-path.
  void Set(double u, Eigen::VectorXd* q) const {
    const double at = length_.back() * u;
    size_t k = 0;
    while (k + 2 < points_.size() && at > length_[k + 1]) ++k;
    const double span = k + 1 < points_.size() ? length_[k + 1] - length_[k] : 0.0;
    const Eigen::VectorXd v = span > 0 ? Eigen::VectorXd(points_[k] + std::clamp((at - length_[k]) / span, 0.0, 1.0) *
                                                                          (points_[k + 1] - points_[k]))
                                       : points_[k];
    for (size_t d = 0; d < dofs_.size(); ++d) (*q)[dofs_[d]] = v[static_cast<Eigen::Index>(d)];
  }
  // The fractions of the sub-path's inner waypoints.
  std::vector<double> Corners() const {
    std::vector<double> u;
    for (size_t k = 1; k + 1 < length_.size(); ++k) u.push_back(length_[k] / length_.back());
    return u;
  }

 private:
  Eigen::VectorXd Own(const Eigen::VectorXd& q) const {
    Eigen::VectorXd v(dofs_.size());
    for (size_t k = 0; k < dofs_.size(); ++k) v[static_cast<Eigen::Index>(k)] = q[dofs_[k]];
    return v;
  }
  std::vector<int> dofs_;
  std::vector<Eigen::VectorXd> points_;
  std::vector<double> length_;
};

}  // namespace

std::vector<Eigen::VectorXd> Together(const geometry::Hand& hand, const std::vector<Eigen::VectorXd>& path, double from,
                                      int samples) {
  if (path.size() < 2) return path;
  std::vector<SubPath> sub;
  for (const geometry::Finger& fi : hand.fingers) sub.emplace_back(fi.own_dofs, path);
  std::vector<Eigen::VectorXd> out = {path.front()};
  Eigen::VectorXd q = path.front();
  for (const SubPath& s : sub) {  // one after the other, each to `from` along its own path
    if (from <= 0.0) break;
    for (double u : s.Corners()) {
      if (u >= from) break;
      s.Set(u, &q);
      out.push_back(q);
    }
    s.Set(from, &q);
    out.push_back(q);
  }
  for (int i = 1; i <= samples; ++i) {  // then together
    for (const SubPath& s : sub) s.Set(from + (1.0 - from) * i / samples, &q);
    out.push_back(q);
  }
  out.back() = path.back();
  return out;
}

bool ApproachPlanner::TogetherIsFree(const Eigen::Isometry3d& base, const std::vector<Eigen::VectorXd>& path) {
  if (!together_scene_) {
    together_scene_ = std::make_unique<Scene>(p_.hand, p_.object, p_.table_height, p_.options.contact.band,
                                              p_.options.contact.link_clearance);
    together_scene_->SetObject(p_.start);
  }
  // The largest joint move between two checked states [rad or m]: as fine as the fingers' own
  // motion checks (OMPL's resolution times the finger space's extent).
  double step = INFINITY;
  for (const FingerSpace& fs : fingers_)
    step = std::min(step, p_.options.approach.check_resolution * fs.si->getMaximumExtent());
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const Eigen::VectorXd d = path[k + 1] - path[k];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int i = 1; i <= n; ++i) {
      if (k + 2 == path.size() && i == n) return true;  // the grasp itself, checked as such
      together_scene_->SetHand(geometry::ForwardKinematics(p_.hand, path[k] + (static_cast<double>(i) / n) * d, base));
      for (size_t f = 0; f < p_.hand.fingers.size(); ++f) {
        if (together_scene_->CheckMoving(static_cast<int>(f))) return false;
      }
    }
  }
  return true;
}

bool ApproachPlanner::PlanFree(const Candidate& c, ApproachPath* out) {
  Eigen::Isometry3d start_base = c.base;
  const Eigen::Vector3d away = (c.base.translation() - p_.start * p_.object_center_local).normalized();
  start_base.translation() += (p_.object_radius + p_.options.approach.back_off) * away;
  // The wrist moves within the box of its two ends, widened by 0.15 m.
  const Eigen::Vector3d lo = start_base.translation().cwiseMin(c.base.translation()) - Eigen::Vector3d::Constant(0.15);
  Eigen::Vector3d hi = start_base.translation().cwiseMax(c.base.translation()) + Eigen::Vector3d::Constant(0.15);
  Eigen::Vector3d low = lo;
  low.z() = std::max(low.z(), p_.table_height);
  auto si = std::make_shared<ob::SpaceInformation>(MakeSpace(p_, low, hi));
  si->setStateValidityChecker(std::make_shared<HandValidityChecker>(si, p_, HandValidityChecker::Mode::kFree));
  si->setStateValidityCheckingResolution(p_.options.approach.check_resolution);
  si->setup();
  ob::ScopedState<> start(si), goal(si);
  ToState(p_, start_base, p_.hand.open_pose, start.get());
  ToState(p_, c.base, c.q, goal.get());
  og::PathGeometric g(si);
  // Before a tree: the open hand straight in to the grasp's wrist pose, then the fingers closing
  // there (two motion checks; how a hand is usually brought to a grasp). A tree only if either
  // motion collides.
  ob::ScopedState<> via(si);
  ToState(p_, c.base, p_.hand.open_pose, via.get());
  if (si->isValid(start.get()) && si->isValid(via.get()) && si->isValid(goal.get()) &&
      si->checkMotion(start.get(), via.get()) && si->checkMotion(via.get(), goal.get())) {
    g = og::PathGeometric(si, start.get(), via.get());
    g.append(goal.get());
  } else if (!Connect(si, start.get(), goal.get(), p_.options.approach.free_iterations,
                      4 * p_.options.approach.time_cap, Mix(p_.options.seed + 31), clock_, &g)) {
    return false;
  }
  for (size_t i = 0; i < g.getStateCount(); ++i) {
    Eigen::Isometry3d b;
    Eigen::VectorXd q;
    FromState(p_, g.getState(i), &b, &q);
    out->q.push_back(q);
    out->base.push_back(b);
  }
  return true;
}

}  // namespace tvmmp::planner
