// The servo targets of a simulated grasp (simulate.cpp): what the hand's servos aim for at each
// waypoint of the plan, from the fingertips that touch the object at the start.
#pragma once

#include <string>
#include <vector>

#include "tvmmp/geometry/tip.h"
#include "tvmmp/planner/planner.h"
#include "tvmmp/sim/simulate.h"

namespace tvmmp::sim {

// What the servos aim for at each waypoint of the plan (the start is waypoint 0): the joint
// references and the holding torques.
struct ServoTargets {
  std::vector<planner::ProfilePoint> waypoints;
  std::vector<Eigen::VectorXd> q, tau;
};

// The targets from the fingertips that touch the object at the start (within the planner's
// contact band): kForce, references pressing 0.2 mm past MuJoCo's gap with the holding torques
// of the planned friction; kPosition, the plan's squeeze targets (computed the same way for a
// plan without them). Notes go to *notes.
ServoTargets Targets(const geometry::Hand& hand, const planner::ObjectModel& object, const planner::Task& task,
                     const planner::PlanResult& plan, const SimOptions& o, const std::vector<geometry::TipModel>& tips,
                     const std::vector<double>& mj_gap, const std::vector<double>& tau_max, const Eigen::VectorXd& g0,
                     std::vector<std::string>* notes);

}  // namespace tvmmp::sim
