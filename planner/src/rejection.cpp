#include "tvmmp/planner/rejection.h"

namespace tvmmp::planner {

const char* ToString(Rejection r) {
  switch (r) {
    case Rejection::kNoReachableSurface:
      return "no_reachable_surface";
    case Rejection::kIkUnreachable:
      return "ik_unreachable";
    case Rejection::kFingerCannotTouch:
      return "finger_cannot_touch";
    case Rejection::kTablePenetration:
      return "table_penetration";
    case Rejection::kObjectPenetration:
      return "object_penetration";
    case Rejection::kFingerCollision:
      return "finger_collision";
    case Rejection::kContactOutOfBand:
      return "contact_out_of_band";
    case Rejection::kLinkClearance:
      return "link_clearance";
    case Rejection::kNearSharpEdge:
      return "near_sharp_edge";
    case Rejection::kOutOfBounds:
      return "out_of_bounds";
    case Rejection::kCannotHold:
      return "cannot_hold";
    case Rejection::kUnbounded:
      return "unbounded";
    case Rejection::kLpFailed:
      return "lp_failed";
    case Rejection::kTrajectoryUnreachable:
      return "trajectory_unreachable";
    case Rejection::kTrajectoryTablePenetration:
      return "trajectory_table_penetration";
    case Rejection::kTrajectoryObjectPenetration:
      return "trajectory_object_penetration";
    case Rejection::kTrajectoryFingerCollision:
      return "trajectory_finger_collision";
    case Rejection::kTrajectoryContactOutOfBand:
      return "trajectory_contact_out_of_band";
    case Rejection::kTrajectoryLinkClearance:
      return "trajectory_link_clearance";
    case Rejection::kTrajectoryCannotHold:
      return "trajectory_cannot_hold";
    case Rejection::kTrajectoryUnbounded:
      return "trajectory_unbounded";
    case Rejection::kTrajectoryLpFailed:
      return "trajectory_lp_failed";
    case Rejection::kNoApproachPath:
      return "no_approach_path";
    case Rejection::kSimulationFailed:
      return "simulation_failed";
  }
  return "unknown";
}

bool IsBeforeScoring(Rejection r) { return static_cast<int>(r) <= static_cast<int>(Rejection::kOutOfBounds); }

Rejection AlongTrajectory(Rejection r) {
  switch (r) {
    case Rejection::kTablePenetration:
      return Rejection::kTrajectoryTablePenetration;
    case Rejection::kObjectPenetration:
      return Rejection::kTrajectoryObjectPenetration;
    case Rejection::kFingerCollision:
      return Rejection::kTrajectoryFingerCollision;
    case Rejection::kContactOutOfBand:
      return Rejection::kTrajectoryContactOutOfBand;
    case Rejection::kLinkClearance:
      return Rejection::kTrajectoryLinkClearance;
    case Rejection::kCannotHold:
      return Rejection::kTrajectoryCannotHold;
    case Rejection::kUnbounded:
      return Rejection::kTrajectoryUnbounded;
    case Rejection::kLpFailed:
      return Rejection::kTrajectoryLpFailed;
    default:
      return Rejection::kTrajectoryUnreachable;
  }
}

const char* ToString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kNoGrasp:
      return "no_grasp";
    case PlanStatus::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

const char* ToString(StopReason s) { return s == StopReason::kTimeLimit ? "time_limit" : "max_candidates"; }

}  // namespace tvmmp::planner
