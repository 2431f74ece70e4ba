// plan-grasp's pieces shared by the single run and the batch: loading an entry's hand, task and
// object, the result as JSON, and atomic writes.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "gnuplot.h"
#include "json_writer.h"
#include "sim_report_json.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"
#include "tvmmp/planner/scene_export.h"
#include "tvmmp/sim/simulate.h"

namespace tvmmp::apps {

/// One planning job: names or paths of the hand, task and object, resolved against the data
/// folder (configs/hands, configs/tasks, configs/objects), and the object's extra scale.
struct PlanJob {
  std::string hand = "paper_hand", task = "lift", object;
  double scale = 1.0;
  /// > 0: simulate the best this many grasps in MuJoCo and return the best that passes.
  int simulate = 0;
};

/// The loaded inputs of a job and its result.
struct PlanOutcome {
  geometry::Hand hand;
  planner::Task task;
  planner::ObjectModel object;
  planner::PlanResult result;
  std::vector<sim::SimReport> simulations;  ///< one per result.checks entry
};

/// Loads the job's inputs (Error on bad input) and plans.
inline PlanOutcome RunJob(const PlanJob& job, const std::string& data, const planner::PlannerOptions& options) {
  PlanOutcome o;
  o.hand = geometry::LoadHand(planner::ResolveNamed(job.hand, data + "/configs/hands", "hand"));
  o.task = planner::LoadTask(planner::ResolveNamed(job.task, data + "/configs/tasks", "task"));
  o.object = planner::LoadObject(planner::ResolveNamed(job.object, data + "/configs/objects", "object"),
                                 data + "/configs/objects", job.scale);
  planner::PlannerOptions opt = options;
  if (job.simulate > 0) {
    sim::SimOptions so;
    so.object_geometry = std::make_shared<const sim::ObjectGeometry>(sim::MakeObjectGeometry(o.object, so.model));
    opt.verify_candidates = job.simulate;
    opt.verify = [&o, so](const planner::PlanResult& grasp) {
      o.simulations.push_back(sim::SimulateGrasp(o.hand, o.object, o.task, grasp, so));
      const sim::SimReport& rep = o.simulations.back();
      return planner::GraspCheck{rep.passed, rep.passed ? "held in MuJoCo" : "MuJoCo: " + rep.reason};
    };
  }
  o.result = planner::PlanGrasp(o.hand, o.object, o.task, opt);
  return o;
}

inline std::string PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  Eigen::Vector4d xyzw(q.x(), q.y(), q.z(), q.w());
  return "{\"position\": " + JsonArray(T.translation()) + ", \"quaternion_xyzw\": " + JsonArray(xyzw) + "}";
}

/// Joint values as {name: value} in the hand's q order [rad or m].
inline std::string JointsJson(const geometry::Hand& hand, const Eigen::VectorXd& q) {
  std::string o = "{";
  for (int i = 0; i < hand.num_dofs() && i < q.size(); ++i)
    o += (i ? ", " : "") + JsonString(hand.dof(i).name) + ": " + JsonNumber(q[i]);
  return o + "}";
}

inline std::string ContactsJson(const std::vector<planner::PlannedContact>& contacts) {
  std::string o = "[";
  for (size_t i = 0; i < contacts.size(); ++i) {
    const planner::PlannedContact& c = contacts[i];
    o += std::string(i ? ", " : "") + "{\"finger\": " + (c.environment ? "null" : JsonString(c.finger)) +
         ", \"link\": " + (c.environment ? JsonString("table") : JsonString(c.link)) +
         ", \"position\": " + JsonArray(c.position) + ", \"normal\": " + JsonArray(c.normal) +
         ", \"state\": " + JsonString(ToString(c.state)) + ", \"holding_force\": " + JsonArray(c.holding_force) +
         (c.environment ? std::string()
                        : ", \"link_point\": " + JsonArray(c.link_point) +
                              ", \"on_tip_sphere\": " + (c.on_tip_sphere ? "true" : "false")) +
         "}";
  }
  return o + "]";
}

/// A pose a position-controlled hand is sent to: {"joint_angles": {name: rad}} and, for a free
/// hand, "wrist_pose".
inline std::string TargetJson(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& wrist) {
  return "{\"joint_angles\": " + JointsJson(hand, q) +
         (hand.mount == geometry::Mount::kFree ? ", \"wrist_pose\": " + PoseJson(wrist) : std::string()) + "}";
}

/// ", pregrasp: ..., grasp: ..., squeeze: ..." of a grasp (pregrasp: the approach's first
/// waypoint; null without an approach).
inline std::string TargetsJson(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                               const Eigen::VectorXd& squeeze, const std::vector<Eigen::VectorXd>& path,
                               const std::vector<Eigen::Isometry3d>& wrist) {
  const std::string pre = path.empty() ? "null" : TargetJson(hand, path.front(), wrist.empty() ? base : wrist.front());
  return ", \"pregrasp\": " + pre + ", \"grasp\": " + TargetJson(hand, q, base) +
         ", \"squeeze\": " + (squeeze.size() == q.size() ? TargetJson(hand, squeeze, base) : "null");
}

/// The trajectory's waypoints: object and wrist poses, joint angles, squeeze targets, TVMMP.
inline std::string TrajectoryJson(const geometry::Hand& hand, const std::vector<planner::ProfilePoint>& profile) {
  std::string o = "[";
  for (size_t i = 0; i < profile.size(); ++i) {
    const planner::ProfilePoint& p = profile[i];
    o += std::string(i ? ", " : "") + "{\"s\": " + JsonNumber(p.s) + ", \"object_pose\": " + PoseJson(p.object_pose) +
         ", \"wrist_pose\": " + PoseJson(p.base) + ", \"joint_angles\": " + JointsJson(hand, p.q) +
         ", \"squeeze_joint_angles\": " + (p.squeeze.size() == p.q.size() ? JointsJson(hand, p.squeeze) : "null") +
         ", \"tvmmp\": " + JsonNumber(p.tvmmp) + "}";
  }
  return o + "]";
}

/// ", approach_path: [...]" and for a free hand ", approach_wrist: [...]".
inline std::string ApproachJson(const geometry::Hand& hand, const std::vector<Eigen::VectorXd>& path,
                                const std::vector<Eigen::Isometry3d>& wrist) {
  std::string o = ", \"approach_path\": [";
  for (size_t i = 0; i < path.size(); ++i) o += (i ? ", " : "") + JsonArray(path[i]);
  o += "]";
  if (hand.mount == geometry::Mount::kFree) {
    o += ", \"approach_wrist\": [";
    for (size_t i = 0; i < wrist.size(); ++i) o += (i ? ", " : "") + PoseJson(wrist[i]);
    o += "]";
  }
  return o;
}

// The fingertips the contact model uses (given in the hand file or inferred from a URDF's
// geometry): finger, link, the sphere's centre in the link frame [m] and its radius [m], so that
// others can rebuild the contacts.
inline std::string FingertipsJson(const geometry::Hand& hand) {
  std::string o = "[";
  for (size_t f = 0; f < hand.fingers.size(); ++f) {
    const geometry::Finger& fi = hand.fingers[f];
    o += (f ? ", " : "") + std::string("{\"finger\": ") + JsonString(fi.name) +
         ", \"link\": " + JsonString(hand.links[fi.tip_link].name) + ", \"centre\": " + JsonArray(fi.tip_point) +
         ", \"radius\": " + JsonNumber(fi.tip_radius) + "}";
  }
  return o + "]";
}

// A file named in a result, absolute and normalised, so that the result can be read from another
// folder (simulate-grasp, a later analysis). Empty stays empty.
inline std::string AbsoluteFile(const std::string& file) {
  if (file.empty()) return file;
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(file, ec);
  return ec ? file : p.lexically_normal().string();
}

inline std::string ResultJson(const planner::PlanResult& r, const geometry::Hand& hand,
                              const planner::ObjectModel& object, const planner::Task& task,
                              const std::vector<sim::SimReport>* simulations = nullptr) {
  std::ostringstream o;
  o << "{\"status\": " << JsonString(r.ok() ? "ok" : "no_grasp")
    << ", \"reason\": " << (r.ok() ? "null" : JsonString(r.reason)) << ", \"seed\": " << r.seed
    << ", \"hand\": " << JsonString(hand.name) << ", \"hand_file\": " << JsonString(AbsoluteFile(hand.source))
    << ", \"object\": " << JsonString(object.name) << ", \"object_file\": " << JsonString(AbsoluteFile(object.source))
    << ", \"object_scale\": " << JsonNumber(object.scale) << ", \"object_mass\": " << JsonNumber(r.object_mass)
    << ", \"friction\": " << JsonNumber(r.friction) << ", \"task\": " << JsonString(task.name)
    << ", \"task_file\": " << JsonString(AbsoluteFile(task.source))
    << ", \"table_height\": " << JsonNumber(r.table_height) << ", \"object_pose\": " << PoseJson(r.object_pose);
  o << ", \"friction_safety\": " << JsonNumber(r.friction_safety) << ", \"friction_margin\": ";
  if (r.ok()) {
    o << "{\"required_mu\": " << JsonNumber(r.required_friction) << ", \"available_mu\": " << JsonNumber(r.friction)
      << ", \"ratio\": " << JsonNumber(r.required_friction > 0 ? r.friction / r.required_friction : INFINITY) << "}";
  } else {
    o << "null";
  }
  o << ", \"tvmmp\": " << (r.ok() ? JsonNumber(r.tvmmp) : "null")
    << ", \"min_tvmmp\": " << (r.ok() ? JsonNumber(r.min_tvmmp) : "null")
    << ", \"ranked_by\": " << (r.ok() ? JsonString(r.ranked_by) : "null");
  o << ", \"profile\": [";
  for (size_t i = 0; i < r.profile.size(); ++i) {
    o << (i ? ", " : "") << "{\"s\": " << JsonNumber(r.profile[i].s)
      << ", \"tvmmp\": " << JsonNumber(r.profile[i].tvmmp) << "}";
  }
  o << "], \"trajectory\": " << TrajectoryJson(hand, r.profile);
  o << ", \"joint_angles\": " << (r.ok() ? JointsJson(hand, r.q) : "{}")
    << ", \"wrist_pose\": " << (r.ok() ? PoseJson(r.base) : "null");
  if (r.ok()) {
    o << TargetsJson(hand, r.q, r.base, r.squeeze, r.approach_path, r.approach_base)
      << ", \"servo_stiffness\": " << JointsJson(hand, r.servo_stiffness);
    o << ", \"servo_scales\": [";
    for (size_t i = 0; i < r.servo_scales.size(); ++i) {
      const planner::ServoScaleCheck& c = r.servo_scales[i];
      o << (i ? ", " : "") << "{\"stiffness_scale\": " << JsonNumber(c.scale)
        << ", \"holds\": " << (c.holds ? "true" : "false") << ", \"displacement\": " << JsonNumber(c.displacement)
        << ", \"rotation\": " << JsonNumber(c.rotation) << "}";
    }
    o << "]";
  } else {
    o << ", \"pregrasp\": null, \"grasp\": null, \"squeeze\": null, \"servo_stiffness\": null, \"servo_scales\": null";
  }
  o << ", \"contacts\": " << ContactsJson(r.contacts) << ", \"fingertips\": " << FingertipsJson(hand)
    << ApproachJson(hand, r.approach_path, r.approach_base);
  o << ", \"alternatives\": [";
  for (size_t i = 0; i < r.alternatives.size(); ++i) {
    const planner::PlanResult::Alternative& a = r.alternatives[i];
    o << (i ? ", " : "") << "{\"tvmmp\": " << JsonNumber(a.tvmmp) << ", \"min_tvmmp\": " << JsonNumber(a.min_tvmmp)
      << ", \"profile\": [";
    for (size_t k = 0; k < a.profile.size(); ++k) {
      o << (k ? ", " : "") << "{\"s\": " << JsonNumber(a.profile[k].s)
        << ", \"tvmmp\": " << JsonNumber(a.profile[k].tvmmp) << "}";
    }
    o << "], \"trajectory\": " << TrajectoryJson(hand, a.profile) << ", \"joint_angles\": " << JointsJson(hand, a.q)
      << ", \"wrist_pose\": " << PoseJson(a.base)
      << TargetsJson(hand, a.q, a.base, a.squeeze, a.approach_path, a.approach_base)
      << ", \"contacts\": " << ContactsJson(a.contacts) << ApproachJson(hand, a.approach_path, a.approach_base) << "}";
  }
  o << "]";
  o << ", \"candidates\": {\"sampled\": " << r.sampled << ", \"scored\": " << r.scored << ", \"rejected\": {";
  size_t k = 0;
  for (const auto& kv : r.rejected)
    o << (k++ ? ", " : "") << JsonString(planner::ToString(kv.first)) << ": " << kv.second;
  o << "}, \"whole_grasp\": {\"sampled\": " << r.whole_sampled << ", \"valid\": " << r.whole_valid << "}";
  o << ", \"stopped_by\": " << JsonString(planner::ToString(r.stopped_by)) << "}";
  o << ", \"refinement\": {\"before\": " << JsonNumber(r.refine_before) << ", \"after\": " << JsonNumber(r.refine_after)
    << ", \"evaluations\": " << r.refine_evaluations << ", \"gradients\": " << r.refine_gradients
    << ", \"starts\": " << r.refine_starts << "}";
  if (simulations) {
    // plan-grasp --simulate: the returned grasp's simulation, and every grasp simulated.
    o << ", \"simulation\": "
      << (r.check >= 0 && r.check < static_cast<int>(simulations->size()) ? SimReportJson((*simulations)[r.check])
                                                                          : "null")
      << ", \"simulated\": [";
    for (size_t i = 0; i < r.checks.size(); ++i) {
      o << (i ? ", " : "") << "{\"min_tvmmp\": " << JsonNumber(r.checks[i].min_tvmmp)
        << ", \"refined\": " << (r.checks[i].refined ? "true" : "false")
        << ", \"passed\": " << (r.checks[i].verdict.passed ? "true" : "false")
        << ", \"summary\": " << JsonString(r.checks[i].verdict.summary) << "}";
    }
    o << "]";
  }
  // Stage durations (they add up to the total) and when the first valid candidate was found.
  o << ", \"timings\": {\"stages\": {";
  size_t t = 0;
  for (const auto& kv : r.timings) {
    if (kv.first != "total") o << (t++ ? ", " : "") << JsonString(kv.first) << ": " << JsonNumber(kv.second);
  }
  o << "}, \"total\": " << JsonNumber(r.timings.count("total") ? r.timings.at("total") : 0.0)
    << ", \"first_valid_at\": " << (r.seconds_to_first_valid >= 0 ? JsonNumber(r.seconds_to_first_valid) : "null");
  o << "}, \"notes\": [";
  for (size_t i = 0; i < r.notes.size(); ++i) o << (i ? ", " : "") << JsonString(r.notes[i]);
  o << "]}\n";
  return o.str();
}

/// The TVMMP profile along the trajectory as a PNG.
inline void ProfilePng(const std::string& tool, const std::string& png, const PlanOutcome& o) {
  std::ostringstream csv;
  for (const planner::ProfilePoint& p : o.result.profile) csv << JsonNumber(p.s) << " " << JsonNumber(p.tvmmp) << "\n";
  std::ostringstream gp;
  gp << "set title \"TVMMP along '" << o.task.name << "': " << o.hand.name << ", " << o.object.name << " (min "
     << o.result.min_tvmmp
     << ")\" noenhanced\nset xlabel 's (0: start, 1: end of the trajectory)'\nset ylabel 'TVMMP'\nset grid\nset key "
        "off\n"
     << "set yrange [0:*]\nplot 'profile.dat' using 1:2 with linespoints lw 2 pt 7\n";
  GnuplotPng(tool, png, {{"profile.dat", csv.str()}}, gp.str());
}

/// The gnuplot commands drawing a grasp scene (depth-sorted polygons: hand blue, object orange,
/// contacts red, table grey) after its title, and the data files they read.
inline std::string SceneSplot(const PlanOutcome& o, const std::vector<geometry::NamedMesh>& scene,
                              std::vector<std::pair<std::string, std::string>>* data) {
  std::vector<const geometry::NamedMesh*> hand, object, marks;
  for (const geometry::NamedMesh& m : scene) {
    if (m.name == "object") {
      object.push_back(&m);
    } else if (m.name == "table") {
      continue;  // drawn below as a patch under the rest
    } else if (m.name.rfind("contact_", 0) == 0 || m.name.rfind("normal_", 0) == 0) {
      marks.push_back(&m);
    } else {
      hand.push_back(&m);
    }
  }
  // The table as a patch under the hand and the object, 2 cm wider on every side.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto* group : {&hand, &object}) {
    for (const geometry::NamedMesh* m : *group) {
      lo = lo.cwiseMin(m->vertices.rowwise().minCoeff());
      hi = hi.cwiseMax(m->vertices.rowwise().maxCoeff());
    }
  }
  geometry::NamedMesh patch{"table", Eigen::Matrix3Xd(3, 4), {{0, 1, 2}, {0, 2, 3}}};
  const double z = o.result.table_height, m = 0.02;
  patch.vertices << lo.x() - m, hi.x() + m, hi.x() + m, lo.x() - m, lo.y() - m, lo.y() - m, hi.y() + m, hi.y() + m, z,
      z, z, z;
  const std::vector<const geometry::NamedMesh*> table = {&patch};
  data->push_back({"table.dat", GnuplotTriangles(table)});
  data->push_back({"object.dat", GnuplotTriangles(object)});
  data->push_back({"hand.dat", GnuplotTriangles(hand)});
  data->push_back({"marks.dat", GnuplotTriangles(marks)});
  return "set view equal xyz\nset view 58, 32\nset pm3d depthorder\nset pm3d lighting primary 0.5 specular 0.1\n"
         "unset colorbox\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]' rotate parallel\nset xyplane "
         "0\nset key off\n"
         "set xtics 0.05\nset ytics 0.05\nset ztics 0.05\n"
         "splot 'table.dat' with polygons fs solid 1.0 fc rgb '#eeeeee', "
         "'object.dat' with polygons fs solid 1.0 fc rgb '#e69f00', "
         "'hand.dat' with polygons fs solid 1.0 fc rgb '#4f7cac', "
         "'marks.dat' with polygons fs solid 1.0 fc rgb '#d62728'\n";
}

/// The grasp scene rendered by gnuplot (depth-sorted polygons): hand, object, table, contacts.
inline void ScenePng(const std::string& tool, const std::string& png, const PlanOutcome& o,
                     const std::vector<geometry::NamedMesh>& scene) {
  std::vector<std::pair<std::string, std::string>> data;
  std::ostringstream gp;
  gp << "set title \"" << o.hand.name << " grasping " << o.object.name << " for '" << o.task.name << "', TVMMP "
     << o.result.tvmmp << "\\nhand blue, object orange, contacts and normals red, table grey\" noenhanced\n"
     << SceneSplot(o, scene, &data);
  GnuplotPng(tool, png, data, gp.str());
}

}  // namespace tvmmp::apps
