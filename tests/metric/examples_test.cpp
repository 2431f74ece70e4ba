// The shipped example instances load and give the numbers of the code that wrote them.
#include <gtest/gtest.h>

#include "support/paper_hand.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

const std::string kInstances = std::string(TVMMP_SOURCE_DIR) + "/configs/instances/";

// configs/instances/paper_case2_s.yaml is written by tests/support/make_paper_instance.
TEST(Examples, PaperCase2FileMatchesItsGenerator) {
  const GraspSystem file = LoadInstance(kInstances + "paper_case2_s.yaml");
  const GraspSystem code = testing::PaperCase2(ContactState::kS);
  const MeasureResult a = ComputeTvmmp(file), b = ComputeTvmmp(code);
  ASSERT_EQ(a.status, LpStatus::kOptimal) << a.reason;
  EXPECT_NEAR(a.tvmmp, b.tvmmp, 1e-12);
  EXPECT_EQ(file.num_slip_points(), 2);
  EXPECT_EQ(file.num_joints(), 16);
}

// The planar example's fingers are 2R with tip contacts and no load torque limits binding
// except the weight: every RVDS direction has a finite, positive alpha.
TEST(Examples, PlanarTwoFingerIsBoundedEverywhere) {
  const GraspSystem s = LoadInstance(kInstances + "planar_two_finger.yaml");
  const MeasureResult r = ComputeTvmmp(s);
  ASSERT_EQ(r.status, LpStatus::kOptimal) << r.reason;
  for (const PairResult& p : r.pairs) {
    EXPECT_EQ(p.status, LpStatus::kOptimal);
    EXPECT_GT(p.alpha, 0.1);
  }
}

}  // namespace
}  // namespace tvmmp

namespace tvmmp {
namespace {

// GLPK's own failures are a status with GLPK's reason, never a crash or terminal output.
TEST(Examples, IterationLimitIsReportedAsFailedWithTheReason) {
  const GraspSystem s = testing::PaperCase2(ContactState::kS);
  MeasureOptions o;
  o.iteration_limit = 1;
  const MeasureResult r = ComputeTvmmp(s, o);
  EXPECT_EQ(r.status, LpStatus::kFailed);
  EXPECT_NE(r.reason.find("iteration limit exceeded (GLP_EITLIM)"), std::string::npos) << r.reason;
  EXPECT_TRUE(std::isnan(r.tvmmp));
}

}  // namespace
}  // namespace tvmmp
