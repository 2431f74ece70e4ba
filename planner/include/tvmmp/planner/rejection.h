// Why a candidate grasp was rejected, and how a run ended: enums in the library, strings only
// where results are written (ToString gives the JSON keys).
#pragma once

#include <string>

namespace tvmmp::planner {

/// Why a candidate grasp was dropped. The first group is decided before the grasp is scored
/// (IsBeforeScoring), the rest after.
enum class Rejection {
  // Before scoring: the candidate is not a valid grasp.
  kNoReachableSurface,  ///< no finger pose brought the tip near the surface
  kIkUnreachable,       ///< IK could not put a fingertip on its contact
  kFingerCannotTouch,   ///< a fixed hand's finger has no placement in its library
  kTablePenetration,
  kObjectPenetration,
  kFingerCollision,
  kContactOutOfBand,  ///< a fingertip not within the contact band of the surface
  kLinkClearance,     ///< a link other than a touching tip too close to the object
  kNearSharpEdge,     ///< a contact within the sharp-edge margin
  kOutOfBounds,       ///< a free wrist outside the configuration space's bounds
  // Scored: the grasp system's LP.
  kCannotHold,  ///< a REFS vertex cannot be held within the operating ranges
  kUnbounded,
  kLpFailed,
  // Along the trajectory (the same checks at a later waypoint).
  kTrajectoryUnreachable,
  kTrajectoryTablePenetration,
  kTrajectoryObjectPenetration,
  kTrajectoryFingerCollision,
  kTrajectoryContactOutOfBand,
  kTrajectoryLinkClearance,
  kTrajectoryCannotHold,
  kTrajectoryUnbounded,
  kTrajectoryLpFailed,
  // After the trajectory.
  kNoApproachPath,
  kSimulationFailed,
};

/// The JSON key: "object_penetration", "trajectory_cannot_hold", ...
const char* ToString(Rejection r);
/// Whether the reason is decided before the grasp is scored (the candidate never got a TVMMP).
bool IsBeforeScoring(Rejection r);
/// The same check failing at a later waypoint of the trajectory (kTrajectory...); reasons with
/// no trajectory form map to kTrajectoryUnreachable.
Rejection AlongTrajectory(Rejection r);

/// How a run ended.
enum class PlanStatus {
  kOk,           ///< a grasp
  kNoGrasp,      ///< nothing valid within the budget (a result; `reason` says why)
  kUnreachable,  ///< no candidate could touch the object with every fingertip (an input problem)
};
const char* ToString(PlanStatus s);  ///< "ok", "no_grasp", "unreachable"

/// What stopped the sampling.
enum class StopReason { kMaxCandidates, kTimeLimit };
const char* ToString(StopReason s);  ///< "max_candidates", "time_limit"

}  // namespace tvmmp::planner
