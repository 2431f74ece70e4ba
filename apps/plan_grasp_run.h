// plan-grasp's pieces shared by the single run and the batch: loading an entry's hand, task and
// object, the result as JSON, and atomic writes.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "json_writer.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"

namespace tvmmp::apps {

/// One planning job: names or paths of the hand, task and object, resolved against the data
/// folder (configs/hands, configs/tasks, configs/objects), and the object's extra scale.
struct PlanJob {
  std::string hand = "paper_hand", task = "lift", object;
  double scale = 1.0;
};

/// The loaded inputs of a job and its result.
struct PlanOutcome {
  geometry::Hand hand;
  planner::Task task;
  planner::ObjectModel object;
  planner::PlanResult result;
};

/// Loads the job's inputs (Error on bad input) and plans.
inline PlanOutcome RunJob(const PlanJob& job, const std::string& data, const planner::PlannerOptions& options) {
  PlanOutcome o;
  o.hand = geometry::LoadHand(planner::ResolveNamed(job.hand, data + "/configs/hands", "hand"));
  o.task = planner::LoadTask(planner::ResolveNamed(job.task, data + "/configs/tasks", "task"));
  o.object = planner::LoadObject(planner::ResolveNamed(job.object, data + "/configs/objects", "object"), data + "/configs/objects",
                                 job.scale);
  o.result = planner::PlanGrasp(o.hand, o.object, o.task, options);
  return o;
}

inline std::string PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  Eigen::Vector4d xyzw(q.x(), q.y(), q.z(), q.w());
  return "{\"position\": " + JsonArray(T.translation()) + ", \"quaternion_xyzw\": " + JsonArray(xyzw) + "}";
}

inline std::string ResultJson(const planner::PlanResult& r, const geometry::Hand& hand, const planner::ObjectModel& object,
                       const planner::Task& task) {
  std::ostringstream o;
  o << "{\"status\": " << JsonString(r.ok ? "ok" : "no_grasp") << ", \"reason\": " << (r.ok ? "null" : JsonString(r.reason))
    << ", \"seed\": " << r.seed << ", \"hand\": " << JsonString(hand.name) << ", \"hand_file\": " << JsonString(hand.source)
    << ", \"object\": " << JsonString(object.name) << ", \"object_file\": " << JsonString(object.source)
    << ", \"object_mass\": " << JsonNumber(r.object_mass) << ", \"task\": " << JsonString(task.name)
    << ", \"table_height\": " << JsonNumber(r.table_height) << ", \"object_pose\": " << PoseJson(r.object_pose);
  o << ", \"tvmmp\": " << (r.ok ? JsonNumber(r.tvmmp) : "null") << ", \"min_tvmmp\": " << (r.ok ? JsonNumber(r.min_tvmmp) : "null");
  o << ", \"profile\": [";
  for (size_t i = 0; i < r.profile.size(); ++i) {
    o << (i ? ", " : "") << "{\"s\": " << JsonNumber(r.profile[i].s) << ", \"tvmmp\": " << JsonNumber(r.profile[i].tvmmp) << "}";
  }
  o << "], \"joint_angles\": {";
  for (int i = 0; r.ok && i < hand.num_dofs(); ++i) o << (i ? ", " : "") << JsonString(hand.dof(i).name) << ": " << JsonNumber(r.q[i]);
  o << "}, \"wrist_pose\": " << (r.ok ? PoseJson(r.base) : "null") << ", \"contacts\": [";
  for (size_t i = 0; i < r.contacts.size(); ++i) {
    const planner::PlannedContact& c = r.contacts[i];
    o << (i ? ", " : "") << "{\"finger\": " << (c.environment ? "null" : JsonString(c.finger))
      << ", \"link\": " << (c.environment ? JsonString("table") : JsonString(c.link)) << ", \"position\": " << JsonArray(c.position)
      << ", \"normal\": " << JsonArray(c.normal) << ", \"state\": " << JsonString(ToString(c.state)) << "}";
  }
  o << "], \"approach_path\": [";
  for (size_t i = 0; i < r.approach_path.size(); ++i) o << (i ? ", " : "") << JsonArray(r.approach_path[i]);
  o << "]";
  if (hand.mount == geometry::Mount::kFree) {
    o << ", \"approach_wrist\": [";
    for (size_t i = 0; i < r.approach_base.size(); ++i) o << (i ? ", " : "") << PoseJson(r.approach_base[i]);
    o << "]";
  }
  o << ", \"candidates\": {\"sampled\": " << r.sampled << ", \"scored\": " << r.scored << ", \"rejected\": {";
  size_t k = 0;
  for (const auto& kv : r.rejected) o << (k++ ? ", " : "") << JsonString(kv.first) << ": " << kv.second;
  o << "}, \"stopped_by\": " << JsonString(r.stopped_by) << "}";
  o << ", \"refinement\": {\"before\": " << JsonNumber(r.refine_before) << ", \"after\": " << JsonNumber(r.refine_after)
    << ", \"evaluations\": " << r.refine_evaluations << "}";
  o << ", \"timings\": {\"first_valid\": " << JsonNumber(r.seconds_to_first_valid);
  for (const auto& kv : r.timings) o << ", " << JsonString(kv.first) << ": " << JsonNumber(kv.second);
  o << "}, \"notes\": [";
  for (size_t i = 0; i < r.notes.size(); ++i) o << (i ? ", " : "") << JsonString(r.notes[i]);
  o << "]}\n";
  return o.str();
}

inline void WriteAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) {
      std::remove(tmp.c_str());
      throw Error(path + ": cannot write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write");
  }
}


}  // namespace tvmmp::apps
