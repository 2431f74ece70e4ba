// The fingertip contact model (tvmmp/geometry/tip.h): the parts of a tip link that stick out of
// its sphere, and the nearest part found with the clusters' bounds equal to the one found by
// looking at every part (a property over random poses of the LEAP hand's pad against a YCB scan).
#include "tvmmp/geometry/tip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/object.h"

namespace tvmmp::planner {
namespace {

using geometry::kTipDeep;
using geometry::kTipOutside;
using geometry::NearestPart;
using geometry::PartContact;
using geometry::TipModel;
using geometry::TipModels;

const std::string kData = TVMMP_SOURCE_DIR;

TEST(TipModel, PartsLieOutsideTheSphereAndInTheirClusters) {
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/leap_hand/leap_hand_right.urdf");
  const std::vector<TipModel> tips = TipModels(hand);
  ASSERT_EQ(tips.size(), hand.fingers.size());
  for (size_t f = 0; f < tips.size(); ++f) {
    const TipModel& m = tips[f];
    EXPECT_EQ(m.parts[0].centre, hand.fingers[f].tip_point);
    EXPECT_EQ(m.parts[0].radius, hand.fingers[f].tip_radius);
    // The pad behind the sphere: hundreds of points (the LEAP tip is 30 mm long, its sphere 21).
    EXPECT_GT(m.parts.size(), 100u);
    int covered = 1;
    for (const TipModel::Cluster& k : m.clusters) {
      ASSERT_EQ(k.first, covered);
      for (int i = k.first; i < k.end; ++i) {
        EXPECT_EQ(m.parts[i].radius, 0.0);
        EXPECT_GT((m.parts[i].centre - m.parts[0].centre).norm(), m.parts[0].radius + kTipOutside);
        EXPECT_LE((m.parts[i].centre - k.centre).norm(), k.radius + 1e-12);
      }
      covered = k.end;
    }
    EXPECT_EQ(covered, static_cast<int>(m.parts.size()));
  }
}

TEST(TipModel, ASphericalTipHasOnlyItsSphere) {
  // The paper hand's tips are capsules whose end cap is the tip sphere: the other parts are on
  // the capsule's shank and other end, none of them inside the sphere.
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/paper_hand.yaml");
  for (const TipModel& m : TipModels(hand)) {
    for (size_t i = 1; i < m.parts.size(); ++i) {
      EXPECT_GT((m.parts[i].centre - m.parts[0].centre).norm(), m.parts[0].radius + kTipOutside);
    }
  }
}

// Every part looked at: the reference the clusters' bounds must reproduce.
PartContact BruteForce(const TipModel& m, const geometry::Surface& s, const Eigen::Isometry3d& T) {
  PartContact best;
  best.contact.distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < m.parts.size(); ++i) {
    const geometry::SphereContact sc = s.Touch(T * m.parts[i].centre, m.parts[i].radius);
    if (sc.distance < best.contact.distance) {
      best.part = static_cast<int>(i);
      best.contact = sc;
    }
  }
  return best;
}

TEST(TipModel, NearestPartIsTheBruteForceOneOnAScan) {
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/leap_hand/leap_hand_right.urdf");
  const TipModel m = TipModels(hand)[0];
  const ObjectModel apple = LoadObject(kData + "/configs/objects/ycb_apple.yaml", kData + "/configs/objects");
  const geometry::Surface& s = *apple.surface;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // The tip sphere's centre near the surface (-6 to +8 mm off it), the link turned at random.
    const geometry::SurfacePoint sp = s.Sample(1, rng)[0];
    const double off = -0.006 + 0.014 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(n01(rng), n01(rng), n01(rng), n01(rng)).normalized().toRotationMatrix();
    T.translation() = sp.position + (m.parts[0].radius + off) * sp.face_normal - T.linear() * m.parts[0].centre;
    const PartContact ref = BruteForce(m, s, T);
    if (ref.contact.distance < -kTipDeep) continue;  // deeper than the model looks
    const PartContact got = NearestPart(m, s, T, true);
    EXPECT_NEAR(got.contact.distance, ref.contact.distance, 1e-12) << "trial " << trial;
    if (ref.contact.distance < 0) {
      ++inside;
    } else {
      ++outside;
      // Nothing inside the object: the cheap search gives the same part.
      const PartContact cheap = NearestPart(m, s, T, false);
      EXPECT_NEAR(cheap.contact.distance, ref.contact.distance, 1e-12) << "trial " << trial;
    }
    // The active clusters reproduce it too.
    std::vector<int> active;
    NearestPart(m, s, T, true, &active, 3e-3);
    const PartContact again = NearestPart(m, s, T, true, &active, 3e-3);
    EXPECT_NEAR(again.contact.distance, ref.contact.distance, 1e-12) << "trial " << trial;
  }
  EXPECT_GT(inside, 50);
  EXPECT_GT(outside, 50);
}

}  // namespace
}  // namespace tvmmp::planner
