// The planner's stages on their own (planner/src): the refiner finds its way back to a better
// grasp from 1 cm away, and the local search only ever returns improvements.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "candidate_sampler.h"
#include "evaluator.h"
#include "local_search.h"
#include "problem.h"
#include "refiner.h"
#include "run_clock.h"
#include "scene.h"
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

// The ball problem with its placement library and one batch of sampled candidates.
struct SampledBall {
  BallProblem b;
  GraspProblem p = MakeProblem(b.hand, b.ball, b.lift, b.options);
  RunClock clock{60.0};
  LibraryBuild lib = BuildLibrary(p, 2, clock);
  SampleSet set = SampleCandidates(p, &lib.library, 2, clock);
};

// The planned grasp as the stages see it: contacts in the object's frame, followed along the
// trajectory.
Followed AsFollowed(Evaluator& ev, const PlanResult& r) {
  Followed g;
  g.grasp.q = r.q;
  g.grasp.base = r.base;
  for (const PlannedContact& c : r.contacts) {
    if (c.environment) continue;
    g.grasp.contacts.push_back(
        {r.object_pose.inverse() * c.position, -(r.object_pose.linear().transpose() * c.normal)});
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
  const geometry::IkResult ik = ev.Touch(c.base, points, inward, {}, c.q);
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
  EXPECT_GE(x.after, value - 0.01 * value)
      << "from " << x.before << " it reached " << x.after << ", the better grasp has " << value;
  EXPECT_EQ(x.after, MinOf(x.best.profile));
}

TEST(LocalSearch, ReturnsOnlyValidImprovementsOfItsStarts) {
  SampledBall sb;
  const GraspProblem& p = sb.p;
  const RunClock& clock = sb.clock;
  LibraryBuild& lib = sb.lib;
  const SampleSet& s = sb.set;
  std::vector<const Candidate*> ranked;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    if (s.done[i] && !s.candidates[i].reject) ranked.push_back(&s.candidates[i]);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const Candidate* x, const Candidate* y) { return SortKey(x->tvmmp) > SortKey(y->tvmmp); });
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

// The gradient of the minimum TVMMP along the lift with respect to the contact offsets (the
// binding LP's duals chained through the surface, IK and kinematics) against central finite
// differences of TVMMP itself (every LP re-solved) on sampled grasps of the ball, where the
// binding pair and the one-sided slopes do not change.
TEST(Gradient, EqualsFiniteDifferencesOfTvmmpOnSampledGrasps) {
  SampledBall sb;
  const SampleSet& set = sb.set;
  Evaluator ev(sb.p);
  MeasureWorkspace ws;
  int grasps = 0, compared = 0, skipped = 0;
  double worst = 0.0;
  for (size_t n = 0; n < set.candidates.size() && grasps < 12; ++n) {
    const Candidate& c = set.candidates[n];
    if (!set.done[n] || c.reject) continue;
    std::vector<ProfilePoint> profile;
    if (ev.Profile(c, &profile)) continue;
    std::vector<Eigen::VectorXd> pieces;
    if (!ev.Gradients(c, profile, 0.0, &pieces)) continue;
    const Eigen::VectorXd& g = pieces[0];
    ++grasps;
    size_t w = 0;
    for (size_t k = 1; k < profile.size(); ++k) {
      if (profile[k].tvmmp < profile[w].tvmmp) w = k;
    }
    // TVMMP at the lowest waypoint with contact offset i set to t, and its binding pair.
    auto tvmmp_at = [&](int i, double t, int* pair) {
      std::vector<LocalContact> contacts = c.contacts;
      contacts[i / 2] = ev.Moved(i / 2, c.contacts[i / 2], i % 2 == 0 ? t : 0.0, i % 2 == 1 ? t : 0.0);
      std::vector<GraspSystem> s;
      if (!ev.SystemsAt(c, contacts, {static_cast<int>(w)}, 1e-11, &s)) return std::nan("");
      const MeasureResult r = ws.Evaluate(s[0]);
      *pair = r.binding_refs * 1000 + r.binding_rvds;
      return r.status == LpStatus::kOptimal ? r.tvmmp : std::nan("");
    };
    for (int i = 0; i < g.size(); ++i) {
      const double h = 3e-5;
      int p0 = 0, pp = 0, pm = 0;
      const double f0 = tvmmp_at(i, 0.0, &p0), fp = tvmmp_at(i, h, &pp), fm = tvmmp_at(i, -h, &pm);
      const double fd = (fp - fm) / (2 * h), forward = (fp - f0) / h, backward = (f0 - fm) / h;
      // Slopes in TVMMP per metre: `scale` is a change of the whole TVMMP over 1 cm.
      const double scale = f0 / 0.01;
      if (!std::isfinite(fd) || pp != p0 || pm != p0 ||
          std::abs(forward - backward) > 1e-2 * std::abs(fd) + 1e-5 * scale) {
        ++skipped;  // a kink: the LP's optimal basis changes at the grasp
        continue;
      }
      const double err = std::abs(g[i] - fd) / std::max(std::abs(fd), 1e-4 * scale);
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-4) << "grasp " << n << ", offset " << i << ": gradient " << g[i] << ", finite difference " << fd
                           << " (forward " << forward << ", backward " << backward << ", f0 " << f0 << ")";
      ++compared;
    }
  }
  std::printf("%d grasps, %d derivatives compared, %d skipped, worst relative error %.3g\n", grasps, compared, skipped,
              worst);
  EXPECT_GE(grasps, 5);
  EXPECT_GE(compared, 3 * grasps);
}

// A hand whose fingers stand on its palm starts a whole grasp pre-shaped around the object
// (CandidateSampler::Straddle): the coupled hand (tips up to 0.11 m from the palm's axis) over
// the box (0.10 x 0.06 x 0.04 m) and the cylinder (r 0.04 m, 0.12 m): the palm on the axis
// through the object's centre and clear of the object, every tip beyond the object's
// silhouette about that axis (by its radius and 3 mm), the hand above the table, each aim on
// the axis within the object's extent along it.
TEST(CandidateSampler, StraddlePreShapesTheFingersAroundTheObject) {
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/coupled_hand.yaml");
  const Task lift = LoadTask(kData + "/configs/tasks/lift.yaml");
  const PlannerOptions options;
  for (const std::string name : {"box", "cylinder"}) {
    const ObjectModel object = LoadObject(kData + "/configs/objects/" + name + ".yaml", kData + "/configs/objects");
    const GraspProblem p = MakeProblem(hand, object, lift, options);
    CandidateSampler sampler(p, nullptr);
    const Eigen::Vector3d centre = p.start * p.object_center_local;
    const Eigen::Matrix3Xd V = (p.start * object.mesh.vertices).colwise() - centre;
    for (int i = 0; i < 40; ++i) {
      std::mt19937_64 rng(static_cast<std::uint64_t>(i));
      Candidate c;
      std::vector<Eigen::Vector3d> aims;
      ASSERT_TRUE(sampler.Straddle(rng, &c, &aims)) << name << " draw " << i;
      const Eigen::Vector3d a = -(c.base.linear() * p.palm_normal);
      const Eigen::RowVectorXd along = a.transpose() * V;
      const double hi = along.maxCoeff(), lo = -along.minCoeff();
      const double silhouette = std::sqrt((V.colwise().squaredNorm() - along.cwiseAbs2()).maxCoeff());
      const auto off_axis = [&](const Eigen::Vector3d& x) { return ((x - centre) - (x - centre).dot(a) * a).norm(); };
      const Eigen::Vector3d face = c.base * p.palm_face;
      EXPECT_LT(off_axis(face), 1e-9) << name << " draw " << i;
      EXPECT_GE((face - centre).dot(a), hi + 0.005 - 1e-9) << name << " draw " << i;
      const geometry::HandState s = geometry::ForwardKinematics(hand, c.q, c.base);
      EXPECT_GE(sampler.evaluator().FloorClearance(s), 0.0) << name << " draw " << i;
      ASSERT_EQ(aims.size(), hand.fingers.size());
      for (size_t f = 0; f < hand.fingers.size(); ++f) {
        const Eigen::Vector3d tip = s.link_pose[hand.fingers[f].tip_link] * hand.fingers[f].tip_point;
        EXPECT_GE(off_axis(tip), silhouette + hand.fingers[f].tip_radius + 0.003 - 1e-9)
            << name << " draw " << i << " finger " << f;
        EXPECT_LT(off_axis(aims[f]), 1e-9);
        const double level = (aims[f] - centre).dot(a);
        EXPECT_GE(level, -lo);
        EXPECT_LE(level, hi);
      }
    }
  }
}

// Which hands pre-shape their whole grasps (CandidateSampler::Straddle): those whose open tips
// stand in front of the palm by at least a quarter of the farthest a flexed tip gets
// (GraspProblem::palm_reach, finger_depth). The Allegro hand's fingers lie along its palm; the
// Barrett, coupled and paper hands' stand on it. A flexed tip gets at least as far in front of
// the palm as the open ones (within the 64-pose sample's reach, 1 mm).
// The scene's cheap overlap tests (a body's cover of spheres against the surface) only skip
// FCL queries that would find nothing: over random finger poses of a hand with mesh tips (LEAP)
// and one with cylinder-and-sphere tips (the coupled hand) around a YCB scan, many of them
// touching or inside it, every tip overlap and every finger's verdict is the same with them
// and without.
TEST(Scene, CheapOverlapTestsChangeNoVerdict) {
  const ObjectModel banana = LoadObject(kData + "/meshes/ycb/banana.obj", kData + "/configs/objects");
  for (const char* file : {"/configs/hands/leap_hand/leap_hand_right.urdf", "/configs/hands/coupled_hand.yaml"}) {
    const geometry::Hand hand = geometry::LoadHand(kData + file);
    const geometry::ContactBand band;
    Scene cheap(hand, banana, -1.0, band, 0.002), exhaustive(hand, banana, -1.0, band, 0.002);
    exhaustive.set_cheap_overlap_tests(false);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Eigen::Vector3d centre = 0.5 * (banana.mesh.vertices.rowwise().minCoeff().transpose() +
                                          banana.mesh.vertices.rowwise().maxCoeff().transpose());
    int overlapping = 0, poses = 0;
    for (int i = 0; i < 300; ++i) {
      Eigen::VectorXd q(hand.num_dofs());
      for (int d = 0; d < hand.num_dofs(); ++d)
        q[d] = hand.dof(d).lower + u(rng) * (hand.dof(d).upper - hand.dof(d).lower);
      // A finger's tip moved to a random point within 3 cm of the banana's box centre.
      const int f = static_cast<int>(u(rng) * static_cast<double>(hand.fingers.size())) % hand.fingers.size();
      Eigen::Isometry3d base = hand.base_pose;
      const Eigen::Vector3d tip =
          (geometry::ForwardKinematics(hand, q, base).link_pose[hand.fingers[f].tip_link] * hand.fingers[f].tip_point);
      base.pretranslate(centre + 0.03 * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) - tip);
      const geometry::HandState s = geometry::ForwardKinematics(hand, q, base);
      for (Scene* sc : {&cheap, &exhaustive}) sc->SetHand(s);
      ++poses;
      for (int g = 0; g < static_cast<int>(hand.fingers.size()); ++g) {
        const bool a = cheap.TipOverlaps(g), b = exhaustive.TipOverlaps(g);
        EXPECT_EQ(a, b) << file << " pose " << i << " finger " << g;
        overlapping += a;
        std::string da, db;
        const Verdict va = cheap.CheckFinger(g, true, &da), vb = exhaustive.CheckFinger(g, true, &db);
        EXPECT_EQ(va, vb) << file << " pose " << i << " finger " << g;
        EXPECT_EQ(da, db) << file << " pose " << i << " finger " << g;
      }
    }
    // The poses reach both answers.
    EXPECT_GT(overlapping, 20) << file;
    EXPECT_LT(overlapping, poses * static_cast<int>(hand.fingers.size()) - 20) << file;
  }
}

TEST(GraspProblem, FingersStandOnThePalmOfTheBarrettCoupledAndPaperHands) {
  const Task lift = LoadTask(kData + "/configs/tasks/lift.yaml");
  const ObjectModel ball = LoadObject(kData + "/configs/objects/ball.yaml", kData + "/configs/objects");
  const PlannerOptions options;
  for (const auto& [name, stands] : std::vector<std::pair<std::string, bool>>{
           {"allegro_right", false}, {"barrett_bh8", true}, {"coupled_hand", true}, {"paper_hand_free", true}}) {
    const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/" + name + ".yaml");
    const GraspProblem p = MakeProblem(hand, ball, lift, options);
    EXPECT_EQ(p.fingers_stand(), stands) << name << ": reach " << p.palm_reach << ", depth " << p.finger_depth;
    EXPECT_GE(p.finger_depth, p.palm_reach - 1e-3) << name;
  }
}

}  // namespace
}  // namespace tvmmp::planner
