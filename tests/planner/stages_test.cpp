// The planner's stages on their own (planner/src): the refiner finds its way back to a better
// grasp from 1 cm away, and the local search only ever returns improvements.
#include <gtest/gtest.h>

#include <cmath>

#include "candidate_sampler.h"
#include "evaluator.h"
#include "local_search.h"
#include "problem.h"
#include "refiner.h"
#include "run_clock.h"
#include "tvmmp/planner/planner.h"

namespace tvmmp::planner {
namespace {

const std::string kData = TVMMP_SOURCE_DIR;

struct BallProblem {
  geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/paper_hand.yaml");
  ObjectModel ball = LoadObject(kData + "/configs/objects/ball.yaml", kData + "/configs/objects");
  Task lift = LoadTask(kData + "/configs/tasks/lift.yaml");
  PlannerOptions options;
  BallProblem() {
    options.search.max_candidates = 300;
    options.search.library_target = 20;
    options.threads = 2;
  }
};

// The planned grasp as the stages see it: contacts in the object's frame, followed along the
// trajectory.
Followed AsFollowed(Evaluator& ev, const PlanResult& r) {
  Followed g;
  g.grasp.q = r.q;
  g.grasp.base = r.base;
  for (const PlannedContact& c : r.contacts) {
    if (c.environment) continue;
    g.grasp.contacts.push_back({r.object_pose.inverse() * c.position, -(r.object_pose.linear().transpose() * c.normal)});
  }
  EXPECT_FALSE(ev.Profile(g.grasp, &g.profile));
  return g;
}

// Finger f's contact moved by (a, b) in its tangent plane, the hand by IK onto the contacts;
// false when that is not a valid grasp.
bool Moved(Evaluator& ev, const Followed& from, int f, double a, double b, Followed* out) {
  const GraspProblem& p = ev.problem();
  Candidate c = from.grasp;
  c.contacts[f] = ev.Moved(f, from.grasp.contacts[f], a, b);
  std::vector<Eigen::Vector3d> points, inward;
  for (const LocalContact& lc : c.contacts) {
    points.push_back(p.start * lc.point);
    inward.push_back(-(p.start.linear() * lc.outward));
  }
  const geometry::IkResult ik = ev.Touch(c.base, points, inward, c.q);
  if (!ik.reached) return false;
  c.q = ik.q;
  const geometry::HandState s = geometry::ForwardKinematics(p.hand, c.q, c.base);
  ev.scene().SetHand(s);
  if (ev.scene().Check(std::vector<bool>(p.hand.fingers.size(), true))) return false;
  for (size_t k = 0; k < c.contacts.size(); ++k) {
    if (ev.Physical(static_cast<int>(k), s, &c.contacts[k])) return false;
  }
  out->grasp = c;
  return !ev.Profile(c, &out->profile);
}

TEST(Refiner, FindsTheBetterGraspFromOneCentimetreAway) {
  BallProblem b;
  const PlanResult r = PlanGrasp(b.hand, b.ball, b.lift, b.options);
  ASSERT_TRUE(r.ok()) << r.reason;
  const GraspProblem p = MakeProblem(b.hand, b.ball, b.lift, b.options);
  Evaluator ev(p);
  const Followed best = AsFollowed(ev, r);
  const double value = MinOf(best.profile);
  ASSERT_NEAR(value, r.min_tvmmp, 1e-9);
  // A start 1 cm away (the first finger and direction that give a valid, worse grasp).
  Followed start;
  bool found = false;
  for (int f = 0; f < 4 && !found; ++f) {
    for (const auto& [a, c] : std::vector<std::pair<double, double>>{{0.01, 0}, {-0.01, 0}, {0, 0.01}, {0, -0.01}}) {
      if (Moved(ev, best, f, a, c, &start) && MinOf(start.profile) < value - 0.02 * value) {
        found = true;
        break;
      }
    }
  }
  ASSERT_TRUE(found) << "no valid start 1 cm from the planned grasp";
  const RunClock clock(60.0);
  const Refinement x = Refine(ev, start, clock);
  EXPECT_GT(x.evaluations, 0);
  EXPECT_EQ(x.before, MinOf(start.profile));
  EXPECT_GE(x.after, value - 0.01 * value) << "from " << x.before << " it reached " << x.after << ", the better grasp has " << value;
  EXPECT_EQ(x.after, MinOf(x.best.profile));
}

TEST(LocalSearch, ReturnsOnlyValidImprovementsOfItsStarts) {
  BallProblem b;
  const GraspProblem p = MakeProblem(b.hand, b.ball, b.lift, b.options);
  const RunClock clock(60.0);
  const LibraryBuild lib = BuildLibrary(p, 2, clock);
  const SampleSet s = SampleCandidates(p, &lib.library, 2, clock);
  std::vector<const Candidate*> ranked;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    if (s.done[i] && !s.candidates[i].reject) ranked.push_back(&s.candidates[i]);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Candidate* x, const Candidate* y) { return SortKey(x->tvmmp) > SortKey(y->tvmmp); });
  ASSERT_FALSE(ranked.empty());
  const std::vector<Candidate> improved = ImproveCandidates(p, &lib.library, ranked, 2, clock);
  ASSERT_FALSE(improved.empty()) << "coordinate ascent improves on random combinations of placements";
  CandidateSampler check(p, &lib.library);
  for (const Candidate& c : improved) {
    EXPECT_FALSE(c.reject);
    EXPECT_GT(c.tvmmp, ranked.back()->tvmmp);
    // Re-scored from its library entries, the candidate has the TVMMP it reports.
    Candidate again = check.Variant(c, 0, c.placement[0], 0);
    EXPECT_FALSE(again.reject);
    EXPECT_NEAR(again.tvmmp, c.tvmmp, 1e-9 * std::max(1.0, c.tvmmp));
  }
  // The same for one thread.
  EXPECT_EQ(ImproveCandidates(p, &lib.library, ranked, 1, clock).size(), improved.size());
}

}  // namespace
}  // namespace tvmmp::planner
