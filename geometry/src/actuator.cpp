#include "tvmmp/geometry/actuator.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tvmmp/error.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp::geometry {

namespace {

constexpr double kRpm = 2.0 * M_PI / 60.0;  // rad/s per rpm

// The polygon under the joint's speed-torque line w(tau) = (n0 - g tau / (N eta)) / N, capped
// by the max. permissible speed, for torques up to t_max.
OperatingRange::Polygon UnderLine(const Actuator& a, double t_max_joint) {
  const DcMotor& m = a.motor;
  const double N = a.gear_ratio, k = N * a.efficiency;
  auto speed = [&](double tau) { return (m.no_load_speed_rpm - m.gradient_rpm_per_mNm * 1e3 * tau / k) / N * kRpm; };
  const double w_cap = m.max_speed_rpm / N * kRpm;
  const double w0 = speed(0.0), w_end = std::max(speed(t_max_joint), 0.0);
  OperatingRange::Polygon p = {{0.0, 0.0}, {t_max_joint, 0.0}};
  if (w_end > 0.0) p.push_back({t_max_joint, std::min(w_end, w_cap)});
  if (w0 > w_cap) {
    // Where the line crosses the cap: tau* with speed(tau*) = w_cap.
    const double tau_star = (m.no_load_speed_rpm - w_cap / kRpm * N) * k / (m.gradient_rpm_per_mNm * 1e3);
    if (tau_star < t_max_joint) p.push_back({tau_star, w_cap});
    p.push_back({0.0, w_cap});
  } else {
    p.push_back({0.0, w0});
  }
  return p;
}

}  // namespace

OperatingRange Actuator::Continuous() const {
  return OperatingRange::Uniform(UnderLine(*this, motor.nominal_torque_mNm * 1e-3 * gear_ratio * efficiency));
}

OperatingRange Actuator::ShortTerm() const {
  return OperatingRange::Uniform(UnderLine(*this, motor.stall_torque_mNm * 1e-3 * gear_ratio * efficiency));
}

namespace {

Actuator ReadActuator(const std::string& path) {
  const YAML::Node root = yaml::LoadFile(path, "actuator file");
  if (!root.IsMap() || !root["format"] || !root["format"].IsScalar() || root["format"].Scalar() != "tvmmp-actuator/1") {
    throw Error(path + ": format: expected 'tvmmp-actuator/1'");
  }
  auto number = [&](const YAML::Node& parent, const std::string& field, const std::string& where) {
    const YAML::Node n = parent[field];
    if (!n) throw Error(path + ": " + where + field + ": missing");
    try {
      const double v = yaml::Number(n, where + field);
      if (!(v > 0.0)) yaml::Fail(where + field, n.Scalar() + " must be a positive number");
      return v;
    } catch (const Error& e) {
      throw Error(path + ": " + e.what());
    }
  };
  Actuator a;
  const YAML::Node m = root["motor"];
  if (!m || !m.IsMap()) throw Error(path + ": motor: missing (a map of datasheet values)");
  try {
    yaml::CheckKeys(root, "", {"format", "motor", "gear_ratio", "efficiency"});
    yaml::CheckKeys(m, "motor",
                    {"name", "no_load_speed_rpm", "nominal_torque_mNm", "stall_torque_mNm",
                     "speed_torque_gradient_rpm_per_mNm", "max_permissible_speed_rpm"});
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  try {
    a.motor.name = m["name"] ? yaml::String(m["name"], "motor.name") : "";
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  a.motor.no_load_speed_rpm = number(m, "no_load_speed_rpm", "motor.");
  a.motor.nominal_torque_mNm = number(m, "nominal_torque_mNm", "motor.");
  a.motor.stall_torque_mNm = number(m, "stall_torque_mNm", "motor.");
  a.motor.gradient_rpm_per_mNm = number(m, "speed_torque_gradient_rpm_per_mNm", "motor.");
  a.motor.max_speed_rpm = number(m, "max_permissible_speed_rpm", "motor.");
  a.gear_ratio = number(root, "gear_ratio", "");
  a.efficiency = root["efficiency"] ? number(root, "efficiency", "") : 1.0;
  if (a.efficiency > 1.0) throw Error(path + ": efficiency: " + std::to_string(a.efficiency) + " must be in (0, 1]");
  if (a.motor.stall_torque_mNm < a.motor.nominal_torque_mNm) {
    throw Error(path + ": motor.stall_torque_mNm is below the nominal torque");
  }
  // A DC motor's speed-torque line falls from the no-load speed to zero at the stall torque:
  // the datasheet's gradient is close to their ratio (within a few per cent for maxon's; friction
  // and rounding make up the rest). One far from it is a typo in one of the three.
  const double line_gradient = a.motor.no_load_speed_rpm / a.motor.stall_torque_mNm;
  if (std::abs(a.motor.gradient_rpm_per_mNm / line_gradient - 1.0) > 0.2) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  ": motor.speed_torque_gradient_rpm_per_mNm: %g contradicts no_load_speed_rpm / stall_torque_mNm = %g "
                  "(more than 20%% apart)",
                  a.motor.gradient_rpm_per_mNm, line_gradient);
    throw Error(path + msg);
  }
  return a;
}

}  // namespace

Actuator LoadActuator(const std::string& path) {
  try {
    return ReadActuator(path);
  } catch (const YAML::Exception& e) {
    throw Error(path + ": " + yaml::Describe(e));
  }
}

}  // namespace tvmmp::geometry
