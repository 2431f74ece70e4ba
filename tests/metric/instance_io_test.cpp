// The instance loader: every validation error gives one line naming the file, the field and the
// value; a valid file round-trips through FormatInstance to the same TVMMP.
#include "tvmmp/metric/instance_io.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "support/temp_dir.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

// A valid planar instance; each test breaks one line of it.
const std::string kValid = R"(format: tvmmp-instance/1
dimension: 2
object_origin: [0.0, 0.05]
operating_ranges:
  re25_g40:
    vertices: [[0, 0], [1.052, 0], [1.052, 22.25], [0, 25.03]]
joints:
  - {name: a1, range: re25_g40, gravity_torque: 0.01}
  - {name: a2, range: re25_g40}
  - {name: b1, range: re25_g40}
contacts:
  - name: left
    position: [-0.05, 0.05]
    normal: [1.0, 0.0]
    state: F
    mu: 0.5
    jacobian: [[0.0, 0.1, 0.0], [0.12, 0.05, 0.0]]
  - name: right
    position: [0.05, 0.05]
    normal: [-1.0, 0.0]
    state: S
    mu: 0.3
    slip: [0.0, -1.0]
    jacobian: [[0.0, 0.0, -0.1], [0.0, 0.0, 0.0]]
  - name: table
    position: [0.0, 0.0]
    normal: [0.0, 1.0]
    state: D
    environment: true
refs:
  - [0, -1.0, 0]
rvds:
  - [0, 1, 0]
  - [0.5, 1, 0]
  - [0, 0, 0]
)";

class InstanceIo : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) { return tmp_.File("instance.yaml", text); }
  test::TempDir tmp_;
  // Replaces `from` (which must occur) by `to` in the valid text and expects an Error whose
  // message names the file and contains every fragment.
  void ExpectError(const std::string& from, const std::string& to, std::initializer_list<std::string> fragments) {
    std::string text = kValid;
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string path = Write(text);
    try {
      LoadInstance(path);
      FAIL() << "accepted: " << to;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
      for (const std::string& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg;
    }
  }
};

TEST_F(InstanceIo, ValidFileLoads) {
  const GraspSystem s = LoadInstance(Write(kValid));
  EXPECT_EQ(s.dimension, 2);
  EXPECT_EQ(s.num_joints(), 3);
  ASSERT_EQ(s.contacts.size(), 3u);
  EXPECT_EQ(s.contacts[1].state, ContactState::kS);
  EXPECT_TRUE(s.contacts[2].environment);
  EXPECT_TRUE(s.contacts[2].jacobian.isZero(0.0));
  EXPECT_DOUBLE_EQ(s.joints[0].gravity_torque, 0.01);
  EXPECT_EQ(s.friction_cone_sides, 16);
}

TEST_F(InstanceIo, RoundTripGivesTheSameMeasure) {
  GraspSystem s = LoadInstance(Write(kValid));
  s.contacts[0].name = "left: tip \"1\" \\ #";  // YAML-special characters survive
  const GraspSystem t = ParseInstance(FormatInstance(s), "round-trip");
  EXPECT_EQ(t.contacts[0].name, s.contacts[0].name);
  const MeasureResult a = ComputeTvmmp(s), b = ComputeTvmmp(t);
  ASSERT_EQ(a.status, LpStatus::kOptimal) << a.reason;
  EXPECT_EQ(a.tvmmp, b.tvmmp);
  EXPECT_EQ(a.pairs.size(), b.pairs.size());
}

TEST_F(InstanceIo, NormalWithinToleranceIsNormalised) {
  std::string text = kValid;
  text.replace(text.find("normal: [1.0, 0.0]"), 18, "normal: [1.0000005, 0.0]");
  const GraspSystem s = LoadInstance(Write(text));
  EXPECT_DOUBLE_EQ(s.contacts[0].normal.norm(), 1.0);
}

TEST_F(InstanceIo, MissingFile) {
  try {
    LoadInstance("/nonexistent/grasp.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/grasp.yaml: cannot open"), std::string::npos);
  }
}

TEST_F(InstanceIo, MalformedYaml) { ExpectError("dimension: 2\n", "dimension: [2\n", {"malformed YAML", "line"}); }
TEST_F(InstanceIo, WrongFormat) { ExpectError("tvmmp-instance/1", "tvmmp-instance/9", {"format", "tvmmp-instance/9"}); }
TEST_F(InstanceIo, RepeatedKey) {
  ExpectError("dimension: 2\n", "dimension: 2\ndimension: 3\n", {"key 'dimension' repeated", "line"});
}
TEST_F(InstanceIo, TabIndentation) { ExpectError("    mu: 0.3\n", "\tmu: 0.3\n", {"a tab in the indentation"}); }
TEST_F(InstanceIo, FrictionConeSidesBounded) {
  ExpectError("dimension: 2\n", "dimension: 2\nfriction_cone_sides: 10000000\n",
              {"friction_cone_sides", "3..1024", "10000000"});
  ExpectError("dimension: 2\n", "dimension: 2\nfriction_cone_sides: 3000000000\n",
              {"friction_cone_sides", "3000000000"});
}
TEST_F(InstanceIo, NotUtf8) {
  ExpectError("name: left",
              "name: l\xe9"
              "ft",
              {"line", "byte 0xe9", "not UTF-8"});
  ExpectError("name: left", "name: \xc0\xafleft", {"byte 0xc0", "not UTF-8"});  // overlong '/'
}
TEST_F(InstanceIo, FractionalOrHugeInteger) {
  ExpectError("dimension: 2\n", "dimension: 2.5\n", {"dimension", "whole number", "2.5"});
  ExpectError("dimension: 2\n", "dimension: 1e400\n", {"dimension", "1e400"});
  ExpectError("dimension: 2\n", "dimension: 2\nfriction_cone_sides: 8.5\n", {"friction_cone_sides", "8.5"});
}
TEST_F(InstanceIo, WrongYamlTypesNameTheField) {
  ExpectError("name: left", "name: [l, eft]", {"contacts[0]", ".name", "expected a text value", "[l, eft]"});
  ExpectError("state: F", "state: {F: 1}", {".state", "expected a text value"});
  ExpectError("{name: a2, range: re25_g40}", "{name: a2, range: [re25_g40]}",
              {"joints[1].range", "expected a text value"});
  ExpectError("environment: true", "environment: maybe", {".environment", "true or false", "maybe"});
}
TEST_F(InstanceIo, BadDimension) { ExpectError("dimension: 2", "dimension: 4", {"dimension", "4"}); }
TEST_F(InstanceIo, NaN) {
  ExpectError("position: [-0.05, 0.05]", "position: [.nan, 0.05]",
              {"contacts[0] (left).position[0]", ".nan", "finite"});
}
TEST_F(InstanceIo, Infinity) { ExpectError("[0, -1.0, 0]", "[0, -.inf, 0]", {"refs[0][1]", "finite"}); }
TEST_F(InstanceIo, NotANumber) { ExpectError("mu: 0.5", "mu: lots", {"contacts[0] (left).mu", "lots"}); }
TEST_F(InstanceIo, JacobianWrongColumns) {
  ExpectError("[[0.0, 0.1, 0.0], [0.12, 0.05, 0.0]]", "[[0.0, 0.1], [0.12, 0.05]]",
              {"contacts[0] (left).jacobian[0]", "expected 3 numbers", "got 2"});
}
TEST_F(InstanceIo, JacobianWrongRows) {
  ExpectError("[[0.0, 0.1, 0.0], [0.12, 0.05, 0.0]]", "[[0.0, 0.1, 0.0]]",
              {"contacts[0] (left).jacobian", "expected 2 rows", "got 1 rows"});
}
TEST_F(InstanceIo, ZeroNormal) {
  ExpectError("normal: [1.0, 0.0]", "normal: [0.0, 0.0]", {"contacts[0] (left).normal", "length 0"});
}
TEST_F(InstanceIo, NonUnitNormal) {
  ExpectError("normal: [1.0, 0.0]", "normal: [1.1, 0.0]", {"contacts[0] (left).normal", "[1.1, 0]", "unit"});
}
TEST_F(InstanceIo, UnknownState) {
  ExpectError("state: F", "state: X", {"contacts[0] (left).state", "'X'", "F, N, S or D"});
}
TEST_F(InstanceIo, FWithoutMu) { ExpectError("    mu: 0.5\n", "", {"contacts[0] (left).mu", "missing", "state F"}); }
TEST_F(InstanceIo, SWithoutMu) { ExpectError("    mu: 0.3\n", "", {"contacts[1] (right).mu", "missing", "state S"}); }
TEST_F(InstanceIo, SWithoutSlip) {
  ExpectError("    slip: [0.0, -1.0]\n", "", {"contacts[1] (right).slip", "needs a slip"});
}
TEST_F(InstanceIo, SlipAlongTheNormal) {
  ExpectError("slip: [0.0, -1.0]", "slip: [-1.0, 0.0]", {"contacts[1] (right).slip", "along the normal"});
}
TEST_F(InstanceIo, NegativeRangeCoordinate) {
  ExpectError("[1.052, 0], [1.052, 22.25]", "[1.052, -1], [1.052, 22.25]", {"operating_ranges.re25_g40", "negative"});
}
TEST_F(InstanceIo, NonConvexRange) {
  ExpectError("[1.052, 22.25], [0, 25.03]", "[0.2, 1.0], [0, 25.03]", {"operating_ranges.re25_g40", "not convex"});
}
TEST_F(InstanceIo, UnknownRangeName) {
  ExpectError("{name: a2, range: re25_g40}", "{name: a2, range: re35}", {"joints[1].range", "'re35'", "re25_g40"});
}
TEST_F(InstanceIo, RefsWrongLength) {
  ExpectError("[0, -1.0, 0]", "[0, -1.0]", {"refs[0]", "expected 3 numbers", "got 2"});
}
TEST_F(InstanceIo, RvdsWrongLength) {
  ExpectError("[0.5, 1, 0]", "[0.5, 1, 0, 0]", {"rvds[1]", "expected 3 numbers", "got 4"});
}
TEST_F(InstanceIo, EmptyRefs) { ExpectError("refs:\n  - [0, -1.0, 0]\n", "refs: []\n", {"refs", "at least one"}); }
TEST_F(InstanceIo, UnknownKey) { ExpectError("object_origin:", "object_orgin:", {"object_orgin", "unknown key"}); }
TEST_F(InstanceIo, TangentsNotOrthonormal) {
  ExpectError("    mu: 0.5\n", "    mu: 0.5\n    tangents: [[0.6, 0.8]]\n",
              {"contacts[0] (left).tangents", "orthonormal"});
}
TEST_F(InstanceIo, EnvironmentWithJacobian) {
  ExpectError("    environment: true\n", "    environment: true\n    jacobian: [[0,0,0],[0,0,0]]\n",
              {"contacts[2] (table).jacobian", "environment"});
}

}  // namespace
}  // namespace tvmmp
