// Joint actuators: a DC motor from its datasheet values plus a gear gives the joint's operating
// range polygons in (|tau| N m, |qdot| rad/s) (metric/spec.md section 3). Loaded from configs/actuators/.
#pragma once

#include <string>

#include "tvmmp/metric/operating_range.h"

namespace tvmmp::geometry {

/// Datasheet values at the motor shaft, in the datasheet's units.
struct DcMotor {
  std::string name;
  double no_load_speed_rpm = 0.0;
  double nominal_torque_mNm = 0.0;  ///< max. continuous torque
  double stall_torque_mNm = 0.0;
  double gradient_rpm_per_mNm = 0.0;  ///< speed/torque gradient
  double max_speed_rpm = 0.0;         ///< max. permissible speed
};

struct Actuator {
  DcMotor motor;
  double gear_ratio = 1.0;  ///< motor turns per joint turn
  double efficiency = 1.0;  ///< in (0, 1]: joint torque = ratio x efficiency x motor torque
  /// Continuous range: torque up to the nominal torque, speed below the speed-torque line and
  /// the max. permissible speed. RE 25 118752 with 1:40: (0,0), (1.052,0), (1.052,22.25),
  /// (0,25.03).
  OperatingRange Continuous() const;
  /// Short-term range: the speed-torque line out to the stall torque, below the max. speed.
  OperatingRange ShortTerm() const;
};

/// Reads `format: tvmmp-actuator/1` YAML. Throws tvmmp::Error naming the file and field on a
/// missing, non-numeric or non-positive value, or an efficiency outside (0, 1].
Actuator LoadActuator(const std::string& path);

}  // namespace tvmmp::geometry
