// Reads plan-grasp's JSON result back (simulate-grasp replays it): the grasp, the trajectory and
// the files it was planned from. yaml-cpp parses the JSON (JSON is YAML's flow style).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp::apps {

/// A plan-grasp result file: the files it names and the grasp.
struct PlannedGrasp {
  std::string hand_file, object_file, task_file;
  double object_scale = 1.0;
  planner::PlanResult result;
  YAML::Node json;  ///< the whole document, to write back with additions
};

namespace detail {

inline YAML::Node Need(const YAML::Node& n, const std::string& key, const std::string& path) {
  if (!n[key]) throw Error(path + ": " + key + ": missing (is this a plan-grasp result with status ok?)");
  return n[key];
}

inline Eigen::Isometry3d ReadPose(const YAML::Node& n, const std::string& field) {
  if (!n.IsMap()) yaml::Fail(field, "expected {position, quaternion_xyzw}");
  const VectorXd p = yaml::Vector(n["position"], field + ".position", 3),
                 q = yaml::Vector(n["quaternion_xyzw"], field + ".quaternion_xyzw", 4);
  if (std::abs(q.norm() - 1.0) > 1e-6) yaml::Fail(field + ".quaternion_xyzw", "not a unit quaternion");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = p;
  T.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  return T;
}

// {name: value} in the hand's q order; every joint of the hand must be there.
inline Eigen::VectorXd ReadJoints(const YAML::Node& n, const geometry::Hand& hand, const std::string& field) {
  if (!n.IsMap()) yaml::Fail(field, "expected {joint name: value}");
  Eigen::VectorXd q(hand.num_dofs());
  for (int i = 0; i < hand.num_dofs(); ++i) {
    const std::string& name = hand.dof(i).name;
    if (!n[name]) yaml::Fail(field, "joint '" + name + "' of hand '" + hand.name + "' is missing");
    q[i] = yaml::Number(n[name], field + "." + name);
  }
  if (static_cast<int>(n.size()) != hand.num_dofs()) {
    yaml::Fail(field,
               std::to_string(n.size()) + " joints, hand '" + hand.name + "' has " + std::to_string(hand.num_dofs()));
  }
  return q;
}

// A field that is there and not null.
inline bool Given(const YAML::Node& n) { return n && !n.IsNull(); }

}  // namespace detail

/// The files a result names (resolved as written: relative to the working directory).
inline PlannedGrasp ReadPlanFiles(const std::string& path) {
  PlannedGrasp g;
  g.json = yaml::LoadJsonFile(path, "plan-grasp result");
  try {
    if (!g.json.IsMap()) yaml::Fail("(top level)", "expected a plan-grasp JSON result");
    const std::string status = yaml::String(detail::Need(g.json, "status", path), "status");
    if (status != "ok") {
      yaml::Fail("status", "'" + status + "': the result has no grasp to simulate" +
                               (g.json["reason"] ? " (" + yaml::Show(g.json["reason"]) + ")" : std::string()));
    }
    g.hand_file = yaml::String(detail::Need(g.json, "hand_file", path), "hand_file");
    g.object_file = yaml::String(detail::Need(g.json, "object_file", path), "object_file");
    g.task_file = yaml::String(detail::Need(g.json, "task_file", path), "task_file");
    if (g.json["object_scale"]) g.object_scale = yaml::Number(g.json["object_scale"], "object_scale");
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(path, 0) == 0) throw;
    throw Error(path + ": " + e.what());
  }
  return g;
}

/// The grasp of a result, for the hand it was planned with.
inline void ReadPlanGrasp(const std::string& path, const geometry::Hand& hand, PlannedGrasp* g) {
  const YAML::Node& j = g->json;
  planner::PlanResult& r = g->result;
  try {
    r.status = planner::PlanStatus::kOk;
    r.seed = static_cast<std::uint64_t>(yaml::Number(detail::Need(j, "seed", path), "seed"));
    r.object_mass = yaml::Number(detail::Need(j, "object_mass", path), "object_mass");
    r.friction = yaml::Number(detail::Need(j, "friction", path), "friction");
    r.table_height = yaml::Number(detail::Need(j, "table_height", path), "table_height");
    r.object_pose = detail::ReadPose(detail::Need(j, "object_pose", path), "object_pose");
    r.q = detail::ReadJoints(detail::Need(j, "joint_angles", path), hand, "joint_angles");
    r.base = hand.mount == geometry::Mount::kFree ? detail::ReadPose(detail::Need(j, "wrist_pose", path), "wrist_pose")
                                                  : hand.base_pose;
    r.tvmmp = yaml::Number(detail::Need(j, "tvmmp", path), "tvmmp");
    r.min_tvmmp = yaml::Number(detail::Need(j, "min_tvmmp", path), "min_tvmmp");
    const YAML::Node contacts = detail::Need(j, "contacts", path);
    if (!contacts.IsSequence()) yaml::Fail("contacts", "expected a list");
    for (size_t i = 0; i < contacts.size(); ++i) {
      const std::string f = "contacts[" + std::to_string(i) + "]";
      const YAML::Node& c = contacts[i];
      planner::PlannedContact pc;
      pc.environment = !c["finger"] || c["finger"].IsNull();
      if (!pc.environment) {
        pc.finger = yaml::String(c["finger"], f + ".finger");
        if (hand.FindFinger(pc.finger) < 0)
          yaml::Fail(f + ".finger", "hand '" + hand.name + "' has no finger '" + pc.finger + "'");
      }
      pc.position = yaml::Vector(c["position"], f + ".position", 3);
      pc.normal = yaml::Vector(c["normal"], f + ".normal", 3);
      if (std::abs(pc.normal.norm() - 1.0) > 1e-6) yaml::Fail(f + ".normal", "not a unit vector");
      if (c["state"]) pc.state = ParseContactState(yaml::String(c["state"], f + ".state"));
      r.contacts.push_back(pc);
    }
    const YAML::Node traj = detail::Need(j, "trajectory", path);
    if (!traj.IsSequence() || traj.size() == 0) yaml::Fail("trajectory", "expected a list of waypoints");
    for (size_t i = 0; i < traj.size(); ++i) {
      const std::string f = "trajectory[" + std::to_string(i) + "]";
      planner::ProfilePoint p;
      p.s = yaml::Number(traj[i]["s"], f + ".s");
      p.tvmmp = yaml::Number(traj[i]["tvmmp"], f + ".tvmmp");
      p.object_pose = detail::ReadPose(traj[i]["object_pose"], f + ".object_pose");
      p.base = hand.mount == geometry::Mount::kFree ? detail::ReadPose(traj[i]["wrist_pose"], f + ".wrist_pose")
                                                    : hand.base_pose;
      p.q = detail::ReadJoints(traj[i]["joint_angles"], hand, f + ".joint_angles");
      if (detail::Given(traj[i]["squeeze_joint_angles"]))
        p.squeeze = detail::ReadJoints(traj[i]["squeeze_joint_angles"], hand, f + ".squeeze_joint_angles");
      r.profile.push_back(p);
    }
    // What a position-controlled hand executes (results before these fields have none: the
    // simulation then computes the squeeze targets itself).
    if (detail::Given(j["squeeze"])) {
      r.squeeze = detail::ReadJoints(detail::Need(j["squeeze"], "joint_angles", path), hand, "squeeze.joint_angles");
    }
    if (detail::Given(j["servo_stiffness"])) {
      r.servo_stiffness = detail::ReadJoints(j["servo_stiffness"], hand, "servo_stiffness");
      for (int i = 0; i < r.servo_stiffness.size(); ++i) {
        if (!(r.servo_stiffness[i] > 0) || !std::isfinite(r.servo_stiffness[i]))
          yaml::Fail("servo_stiffness." + hand.dof(i).name, "must be positive and finite");
      }
    }
    if (detail::Given(j["approach_path"])) {
      const YAML::Node a = j["approach_path"];
      if (!a.IsSequence()) yaml::Fail("approach_path", "expected a list of joint vectors");
      for (size_t i = 0; i < a.size(); ++i)
        r.approach_path.push_back(yaml::Vector(a[i], "approach_path[" + std::to_string(i) + "]", hand.num_dofs()));
      if (hand.mount == geometry::Mount::kFree && detail::Given(j["approach_wrist"])) {
        const YAML::Node w = j["approach_wrist"];
        if (!w.IsSequence() || w.size() != a.size())
          yaml::Fail("approach_wrist", "expected one wrist pose per approach_path waypoint");
        for (size_t i = 0; i < w.size(); ++i)
          r.approach_base.push_back(detail::ReadPose(w[i], "approach_wrist[" + std::to_string(i) + "]"));
      }
    }
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(path, 0) == 0) throw;
    throw Error(path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw Error(path + ": " + yaml::Describe(e));
  }
}

}  // namespace tvmmp::apps
