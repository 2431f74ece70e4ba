// plan-grasp: plan a grasp that keeps the object movable along a task's trajectory.
//   plan-grasp [--object FILE] [--task NAME|FILE] [--hand NAME|FILE] [--seed N] [--out FILE]
//              [--export-instance FILE] [--time-limit S] [--max-candidates N] [--threads N]
//              [--refine-evaluations N]
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "json_writer.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/planner/planner.h"

namespace {

using namespace tvmmp;
using apps::JsonArray;
using apps::JsonNumber;
using apps::JsonString;
namespace fs = std::filesystem;

const char* kUsage =
    "usage: plan-grasp [--object FILE] [--task NAME|FILE] [--hand NAME|FILE] [--seed N]\n"
    "                  [--out FILE] [--export-instance FILE] [--time-limit S]\n"
    "                  [--max-candidates N] [--threads N] [--refine-evaluations N]\n"
    "\n"
    "Plans a grasp of an object by TVMMP: samples hand configurations touching the object's\n"
    "surface (OMPL + IK), rejects penetrating ones (FCL), scores the rest by TVMMP on all cores,\n"
    "follows the best along the task's trajectory, plans the approach from the hand's open pose\n"
    "(OMPL RRT-Connect), and refines the contacts on the surface (NLopt BOBYQA) to raise the\n"
    "minimum TVMMP along the trajectory. With no arguments: the ball, the lift task, the\n"
    "paper's hand.\n"
    "  --object FILE   tvmmp-object/1 YAML or a mesh (default meshes/ball.obj with its config)\n"
    "  --task T        a name in configs/tasks (lift, hold, turn) or a file (default lift)\n"
    "  --hand H        a name in configs/hands or a file (.yaml, .urdf) (default paper_hand)\n"
    "  --seed N        random seed (default 1); printed in the output\n"
    "  --out FILE      write the JSON there instead of stdout (atomically)\n"
    "  --export-instance FILE   the start-pose grasp as a tvmmp-instance/1 file\n"
    "  --time-limit S  stop sampling after S seconds (default 60)\n"
    "  --max-candidates N   candidates to sample (default 1500)\n"
    "  --threads N     worker threads (default: all cores)\n"
    "  --refine-evaluations N   NLopt evaluations (default 60; 0: no refinement)\n"
    "Progress goes to stderr when it runs over a second and stderr is a terminal.\n"
    "\n"
    "Output: JSON with status (\"ok\" or \"no_grasp\" with the reason), seed, hand, object, task,\n"
    "tvmmp (start pose), min_tvmmp and profile along the trajectory, joint_angles [rad],\n"
    "wrist_pose, contacts (world frame, start pose, normals into the object), approach_path,\n"
    "candidates (sampled, rejected by reason, scored), refinement, timings [s], notes.\n"
    "Exit status: 0 with a result (ok or no_grasp), 2 on invalid input or an object the hand\n"
    "cannot reach (one line on stderr, nothing written), 1 on an internal error.\n";

std::string DataDir() {
  const char* env = std::getenv("TVMMP_DATA_DIR");
  return env && *env ? std::string(env) : std::string(TVMMP_DATA_DIR);
}

std::string PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  Eigen::Vector4d xyzw(q.x(), q.y(), q.z(), q.w());
  return "{\"position\": " + JsonArray(T.translation()) + ", \"quaternion_xyzw\": " + JsonArray(xyzw) + "}";
}

std::string ResultJson(const planner::PlanResult& r, const geometry::Hand& hand, const planner::ObjectModel& object,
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

void WriteAtomically(const std::string& path, const std::string& text) {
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

int Run(const std::vector<std::string>& args) {
  const std::string data = DataDir();
  std::string object_arg = data + "/meshes/ball.obj", task_arg = "lift", hand_arg = "paper_hand", out, instance;
  planner::PlannerOptions opt;
  bool help = false;
  const auto pos = apps::ParseOptions(
      args, "plan-grasp", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--object") object_arg = value();
        else if (a == "--task") task_arg = value();
        else if (a == "--hand") hand_arg = value();
        else if (a == "--out") out = value();
        else if (a == "--export-instance") instance = value();
        else if (a == "--seed") opt.seed = static_cast<std::uint64_t>(apps::NumberIn("plan-grasp", a, value(), -1, 1.8e19));
        else if (a == "--time-limit") opt.time_limit = apps::NumberIn("plan-grasp", a, value(), 0, 1e6);
        else if (a == "--max-candidates") opt.max_candidates = static_cast<int>(apps::NumberIn("plan-grasp", a, value(), 0, 1e8));
        else if (a == "--threads") opt.threads = static_cast<int>(apps::NumberIn("plan-grasp", a, value(), 0, 1025));
        else if (a == "--refine-evaluations") opt.refine_evaluations = static_cast<int>(apps::NumberIn("plan-grasp", a, value(), -1, 1e6));
        else return false;
        return true;
      },
      &help);
  if (help) return 0;
  if (!pos.empty()) throw Error("plan-grasp: unexpected argument '" + pos[0] + "' (see plan-grasp --help)");
  const geometry::Hand hand = geometry::LoadHand(planner::ResolveNamed(hand_arg, data + "/configs/hands", "hand"));
  const planner::Task task = planner::LoadTask(planner::ResolveNamed(task_arg, data + "/configs/tasks", "task"));
  const planner::ObjectModel object =
      planner::LoadObject(planner::ResolveNamed(object_arg, data + "/configs/objects", "object"), data + "/configs/objects");
  if (::isatty(2)) opt.progress = &std::cerr;
  const planner::PlanResult r = planner::PlanGrasp(hand, object, task, opt);
  if (r.unreachable) throw Error(r.reason);
  const std::string json = ResultJson(r, hand, object, task);
  if (!instance.empty()) {
    if (!r.ok) throw Error("plan-grasp: --export-instance: no grasp to export (" + r.reason + ")");
  }
  // Everything is computed: now write, instance first (both or neither on a write error).
  if (!instance.empty()) SaveInstance(r.system, instance);
  if (!out.empty()) {
    try {
      WriteAtomically(out, json);
    } catch (...) {
      if (!instance.empty()) std::remove(instance.c_str());
      throw;
    }
  } else {
    std::cout << json << std::flush;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tvmmp::apps::RunMain([&] { return Run(std::vector<std::string>(argv + 1, argv + argc)); });
}
