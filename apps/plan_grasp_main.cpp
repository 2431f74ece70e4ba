// plan-grasp: plan a grasp that keeps the object movable along a task's trajectory.
//   plan-grasp [options]                      one object, task and hand (see kUsage)
//   plan-grasp batch MANIFEST --out FILE ...  many (plan_grasp_batch.cpp)
#include <unistd.h>

#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "plan_grasp_batch.h"
#include "plan_grasp_run.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/planner/planner.h"

namespace {

using namespace tvmmp;

const char* kUsage =
    "usage: plan-grasp [--object FILE] [--task NAME|FILE] [--hand NAME|FILE] [--seed N]\n"
    "                  [--out FILE] [--export-instance FILE] [--scene FILE] [--scene-png FILE]\n"
    "                  [--profile-png FILE] [--time-limit S] [--max-candidates N] [--threads N]\n"
    "                  [--refine-evaluations N] [--ascent-steps N] [--simulate [K]] [--friction-safety K]\n"
    "                  [--sharp-edge-margin M] [--link-clearance C]\n"
    "       plan-grasp batch MANIFEST --out FILE [--jobs N] [--shard i/n] ...  (see batch --help)\n"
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
    "  --scene FILE    the hand at the grasp, the object, the table and the contacts as a mesh\n"
    "                  scene (.glb, .gltf, .obj, .ply, .stl; one named node per link)\n"
    "  --scene-png FILE     a rendering of that scene (gnuplot)\n"
    "  --profile-png FILE   TVMMP along the trajectory (gnuplot)\n"
    "  --time-limit S  the whole run's budget in seconds (default 60): every stage stops at it,\n"
    "                  the best grasp found so far is returned (candidates.stopped_by: time_limit)\n"
    "  --max-candidates N   candidates to sample (default 1500)\n"
    "  --whole-candidates N   a free hand's whole-grasp proposals after those (fingers closed\n"
    "                  onto the object from the wrist's pose; default 300; 0: none)\n"
    "  --rescue-candidates N   whole proposals more when none was valid, for a free hand whose\n"
    "                  fingers stand on the palm (default 6000; 0: none)\n"
    "  --threads N     worker threads (default: all cores)\n"
    "  --refine-evaluations N   NLopt evaluations per start (default 60; 0: no refinement)\n"
    "  --ascent-steps N   gradient-ascent steps of the refinement after NLopt (default 40; 0:\n"
    "                  none)\n"
    "  --refine-starts K   refine from the best grasp and the next K-1 distinct ones (contacts\n"
    "                  more than 1 cm apart) of its batch (default 1)\n"
    "  --profile-candidates N   best-scored grasps followed along the trajectory per batch\n"
    "                  (default 128)\n"
    "  --approach-iterations N   RRT-Connect iterations per approach query (default 300 per\n"
    "                  finger of a fixed hand, 3000 for a free hand's wrist and joints)\n"
    "  --library-iterations N   a fixed hand's placements must be reachable from the open pose\n"
    "                  in N RRT-Connect iterations (default 60; 0: no such check)\n"
    "  --num-grasps K  return the best grasp and up to K-1 alternatives (\"alternatives\"), ranked,\n"
    "                  each with its approach, contacts more than 1 cm apart (default 1)\n"
    "  --simulate [K]  simulate the best K grasps (default 8) in MuJoCo (simulate-grasp's hold,\n"
    "                  disturbances and task) and return the best that passes; the JSON gets\n"
    "                  \"simulation\" (its report) and \"simulated\" (every grasp tried)\n"
    "  --friction-safety K   plan with mu / K (K >= 1; default: the task's, 1)\n"
    "  --sharp-edge-margin M [m]: fingertip contacts keep this far from sharp edges (default 0.004)\n"
    "  --link-clearance C    [m]: links other than the touching tips keep this far from the object\n"
    "                  (default 0.002)\n"
    "Progress goes to stderr when it runs over a second and stderr is a terminal.\n"
    "\n"
    "Output: JSON with status (\"ok\" or \"no_grasp\" with the reason), seed, hand, object, task,\n"
    "tvmmp (start pose), min_tvmmp and profile along the trajectory, joint_angles [rad],\n"
    "wrist_pose, contacts (world frame, start pose, normals into the object), approach_path,\n"
    "candidates (sampled, rejected by reason, scored), refinement, timings [s], notes.\n"
    "Exit status: 0 with a result (ok or no_grasp), 2 on invalid input or an object the hand\n"
    "cannot reach (one line on stderr, nothing written), 1 on an internal error.\n";

std::string DataDir() { return apps::DataDir(TVMMP_DATA_DIR); }

// `--simulate [K]`: the count is optional; a following positive integer is taken as K.
std::vector<std::string> JoinOptionalCounts(std::vector<std::string> args) {
  for (size_t i = 0; i + 1 < args.size(); ++i) {
    const std::string& n = args[i + 1];
    if (args[i] == "--simulate" && !n.empty() && n.find_first_not_of("0123456789") == std::string::npos) {
      args[i] += "=" + n;
      args.erase(args.begin() + static_cast<long>(i) + 1);
    }
  }
  return args;
}

int Run(const std::vector<std::string>& raw) {
  const std::vector<std::string> args = JoinOptionalCounts(raw);
  const std::string data = DataDir();
  std::string object_arg = data + "/meshes/ball.obj", task_arg = "lift", hand_arg = "paper_hand", out, instance, scene,
              scene_png, profile_png;
  planner::PlannerOptions opt;
  int simulate = 0;
  bool help = false;
  const auto pos = apps::ParseOptions(
      args, "plan-grasp", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--object")
          object_arg = value();
        else if (a == "--task")
          task_arg = value();
        else if (a == "--hand")
          hand_arg = value();
        else if (a == "--out")
          out = value();
        else if (a == "--export-instance")
          instance = value();
        else if (a == "--scene")
          scene = value();
        else if (a == "--scene-png")
          scene_png = value();
        else if (a == "--profile-png")
          profile_png = value();
        else if (a == "--seed")
          opt.seed = apps::SeedIn("plan-grasp", value());
        else if (a == "--time-limit")
          opt.time_limit = apps::NumberIn("plan-grasp", a, value(), 0, 1e6);
        else if (a == "--max-candidates")
          opt.search.max_candidates = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 1, 100000000));
        else if (a == "--whole-candidates")
          opt.search.whole_candidates = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 0, 100000000));
        else if (a == "--rescue-candidates")
          opt.search.rescue_candidates = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 0, 100000000));
        else if (a == "--threads")
          opt.threads = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 1, 1024));
        else if (a == "--refine-evaluations")
          opt.refine.evaluations = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 0, 1000000));
        else if (a == "--ascent-steps")
          opt.refine.ascent_steps = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 0, 1000000));
        else if (a == "--refine-starts")
          opt.refine.starts = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 1, 1000));
        else if (a == "--profile-candidates")
          opt.search.profile_candidates = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 1, 100000000));
        else if (a == "--approach-iterations")
          opt.approach.iterations = opt.approach.free_iterations =
              static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 1, 100000000));
        else if (a == "--library-iterations")
          opt.approach.library_iterations = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 0, 100000000));
        else if (a == "--num-grasps")
          opt.num_grasps = static_cast<int>(apps::IntegerIn("plan-grasp", a, value(), 1, 1000));
        else if (a == "--simulate")
          simulate = 8;
        else if (a.rfind("--simulate=", 0) == 0)
          simulate = static_cast<int>(apps::IntegerIn("plan-grasp", "--simulate", a.substr(11), 1, 1000));
        else if (a == "--friction-safety")
          opt.contact.friction_safety = apps::NumberIn("plan-grasp", a, value(), 0.999999, 100.000001);
        else if (a == "--sharp-edge-margin")
          opt.contact.sharp_edge_margin = apps::NumberIn("plan-grasp", a, value(), -1e-12, 0.05);
        else if (a == "--link-clearance")
          opt.contact.link_clearance = apps::NumberIn("plan-grasp", a, value(), -1e-12, 0.05);
        else
          return false;
        return true;
      },
      &help);
  if (help) return 0;
  if (!pos.empty()) throw Error("plan-grasp: unexpected argument '" + pos[0] + "' (see plan-grasp --help)");
  if (::isatty(2)) opt.progress = &std::cerr;
  if (out == "-") out.clear();  // stdout
  // Inputs are never outputs, and no two outputs share a file: refused before planning.
  const std::vector<std::pair<std::string, std::string>> outputs = {{"--out", out},
                                                                    {"--export-instance", instance},
                                                                    {"--scene", scene},
                                                                    {"--scene-png", scene_png},
                                                                    {"--profile-png", profile_png}};
  apps::RefuseOverlaps("plan-grasp", outputs,
                       {planner::ResolveNamed(object_arg, data + "/configs/objects", "object"),
                        planner::ResolveNamed(task_arg, data + "/configs/tasks", "task"),
                        planner::ResolveNamed(hand_arg, data + "/configs/hands", "hand")});
  apps::PlanJob job;
  job.hand = hand_arg;
  job.task = task_arg;
  job.object = object_arg;
  job.simulate = simulate;
  const apps::PlanOutcome outcome = apps::RunJob(job, data, opt);
  const planner::PlanResult& r = outcome.result;
  if (r.status == planner::PlanStatus::kUnreachable) throw Error(r.reason);
  const std::string json =
      apps::ResultJson(r, outcome.hand, outcome.object, outcome.task, simulate > 0 ? &outcome.simulations : nullptr);
  // No grasp is a result: its JSON (status, reason, candidate counts) is written; the files that
  // need a grasp (instance, scene, PNGs) are not, and stderr says so.
  if (!r.ok() && (!instance.empty() || !scene.empty() || !scene_png.empty() || !profile_png.empty())) {
    std::cerr << "plan-grasp: no grasp (" << r.reason
              << "): the JSON result is written; the instance, scene and PNGs asked for are not\n";
    instance.clear();
    scene.clear();
    scene_png.clear();
    profile_png.clear();
  }
  if (!scene_png.empty() || !profile_png.empty()) apps::RequireGnuplot("plan-grasp");
  // Everything is computed: write every file beside its target, then move them all into place
  // (all of them or none on an error).
  apps::StagedFiles files;
  for (const std::string& in :
       {outcome.object.source, outcome.object.mesh_path, outcome.task.source, outcome.hand.source})
    files.Protect(in);
  if (!instance.empty()) SaveInstance(r.system, files.Stage(instance));
  if (!scene.empty() || !scene_png.empty()) {
    const std::vector<geometry::NamedMesh> meshes = planner::GraspScene(outcome.hand, outcome.object, r);
    if (!scene.empty()) {
      const std::string tmp = files.Stage(scene);
      try {
        geometry::WriteMeshes(tmp, meshes);
      } catch (const Error& e) {
        throw Error(scene + ": " + e.what());
      }
    }
    if (!scene_png.empty()) apps::ScenePng("plan-grasp", files.Stage(scene_png), outcome, meshes);
  }
  if (!profile_png.empty()) apps::ProfilePng("plan-grasp", files.Stage(profile_png), outcome);
  if (!out.empty()) apps::WriteTextFile(files.Stage(out), json);
  files.Commit();
  if (out.empty()) std::cout << json << std::flush;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "batch") {
    return tvmmp::apps::RunMain([&] {
      return tvmmp::apps::RunBatch(JoinOptionalCounts(std::vector<std::string>(args.begin() + 1, args.end())),
                                   DataDir());
    });
  }
  return tvmmp::apps::RunMain([&] { return Run(args); });
}
