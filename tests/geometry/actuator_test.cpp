// Actuators: datasheet DC motor + gear -> joint operating range polygons (metric/spec.md section 3).
#include "tvmmp/geometry/actuator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tvmmp/error.h"

namespace tvmmp::geometry {
namespace {

const std::string kConfigs = std::string(TVMMP_SOURCE_DIR) + "/configs/actuators/";

void ExpectPolygon(const OperatingRange::Polygon& got, const OperatingRange::Polygon& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].x(), want[i].x(), tol) << "vertex " << i;
    EXPECT_NEAR(got[i].y(), want[i].y(), tol) << "vertex " << i;
  }
}

TEST(Actuator, Re25WithGear40GivesTheSpecPolygons) {
  const Actuator a = LoadActuator(kConfigs + "re25_118752_g40.yaml");
  // Spec section 3, printed to 4 significant digits.
  ExpectPolygon(a.Continuous().polygon(Quadrant::kPP), {{0, 0}, {1.052, 0}, {1.052, 22.25}, {0, 25.03}}, 5e-3);
  ExpectPolygon(a.ShortTerm().polygon(Quadrant::kPP), {{0, 0}, {9.72, 0}, {0, 25.03}}, 5e-3);
  // Exactly: w(T) = (9560 - 40.3 * 26.3) / 40 rpm.
  EXPECT_NEAR(a.Continuous().polygon(Quadrant::kPP)[2].y(), (9560 - 40.3 * 26.3) / 40 * 2 * M_PI / 60, 1e-12);
}

TEST(Actuator, MaxSpeedCapsTheLine) {
  Actuator a = LoadActuator(kConfigs + "re25_118752_g40.yaml");
  a.motor.max_speed_rpm = 9000;  // below the no-load speed: the cap cuts the corner
  const OperatingRange::Polygon p = a.Continuous().polygon(Quadrant::kPP);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_NEAR(p[4].y(), 9000.0 / 40 * 2 * M_PI / 60, 1e-12);
  EXPECT_NEAR(p[3].y(), p[4].y(), 1e-12);
  // Efficiency scales the torque axis.
  a = LoadActuator(kConfigs + "re25_118752_g40.yaml");
  a.efficiency = 0.8;
  EXPECT_NEAR(a.Continuous().polygon(Quadrant::kPP)[1].x(), 0.8 * 1.052, 1e-12);
}

TEST(Actuator, BadFilesGiveOneLineErrors) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "tvmmp_actuator_test";
  std::filesystem::create_directories(dir);
  const std::string good = R"(format: tvmmp-actuator/1
motor: {no_load_speed_rpm: 9560, nominal_torque_mNm: 26.3, stall_torque_mNm: 243, speed_torque_gradient_rpm_per_mNm: 40.3, max_permissible_speed_rpm: 14000}
gear_ratio: 40
)";
  auto error_of = [&](const std::string& name, const std::string& text) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    try {
      LoadActuator(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("good.yaml", good), "");
  std::string bad = good;
  bad.replace(bad.find("40.3"), 4, "fast");
  EXPECT_NE(error_of("nan.yaml", bad).find("motor.speed_torque_gradient_rpm_per_mNm: expected a number, got 'fast'"),
            std::string::npos);
  bad = good;
  bad.replace(bad.find("gear_ratio: 40"), 14, "gear_ratio: -4");
  EXPECT_NE(error_of("neg.yaml", bad).find("gear_ratio: -4 must be a positive number"), std::string::npos);
  EXPECT_NE(error_of("eff.yaml", good + "efficiency: 1.5\n").find("efficiency"), std::string::npos);
  EXPECT_NE(error_of("yaml.yaml", "format: [\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(error_of("fmt.yaml", "format: other\n").find("tvmmp-actuator/1"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tvmmp::geometry
