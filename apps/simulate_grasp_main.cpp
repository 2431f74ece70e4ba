// simulate-grasp: replay a plan-grasp result in MuJoCo (hold, disturbances, task) and say whether
// the grasp holds.
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "plan_grasp_run.h"
#include "plan_result_read.h"
#include "sim_report_json.h"
#include "tvmmp/error.h"
#include "tvmmp/planner/object.h"
#include "tvmmp/planner/task.h"
#include "tvmmp/sim/simulate.h"

namespace {

using namespace tvmmp;

const char* kUsage =
    "usage: simulate-grasp RESULT.json [--json] [--png FILE] [--mjcf FILE]\n"
    "\n"
    "Replays a plan-grasp result in MuJoCo: the hand at the planned joint angles (and wrist) "
    "closes on\n"
    "the object resting on the table; then the table is removed for the hold (2 s), each of the "
    "task's\n"
    "REFS wrenches is applied to the object, and the planned trajectory is executed. Passes when "
    "the\n"
    "object stays within 1 cm and 10 degrees in the hold and under the wrenches, and within 1 cm "
    "of\n"
    "its planned poses along the trajectory.\n"
    "  --json        the report as one JSON object\n"
    "  --png FILE    the object's displacement over time in every phase (gnuplot)\n"
    "  --mjcf FILE   the MuJoCo model of the scene (MJCF XML; open it in MuJoCo's viewer)\n"
    "Modelling parameters (defaults and why: planner/sim/include/tvmmp/sim/simulate.h, mjcf.h):\n"
    "  --controller force|position   holding torques J^T f with an impedance servo (default), or "
    "a\n"
    "                plain position servo executing the plan's targets: pre-grasp, approach, grasp, "
    "squeeze\n"
    "  --timestep S  [s] (default 0.001)   --contact-timeconst S  [s] (default 0.005)\n"
    "  --servo-scale F  the servos' stiffness is F x the plan's servo_stiffness (default 1)\n"
    "  --no-approach    position: start at the grasp, not at the pre-grasp\n"
    "  --noslip N    MuJoCo no-slip iterations (default 20)   --cone elliptic|pyramidal\n"
    "  --friction-scale F   simulate with F x the planned friction (F < 1: a lower real friction)\n"
    "Exit status: 0 with a report (passed or not), 2 on invalid input, 1 on an internal error.\n";

// The PNG: the object's displacement in every phase over time (left), the final state (right).
void SimPng(const std::string& png, const apps::PlanOutcome& final_state, const sim::SimReport& rep,
            const sim::SimOptions& o) {
  std::vector<std::pair<std::string, std::string>> data;
  std::ostringstream plot;
  plot << "set multiplot layout 1,2 title \"" << final_state.hand.name << " holding " << final_state.object.name
       << " for '" << final_state.task.name << "' in MuJoCo: " << (rep.passed ? "passed" : "FAILED: " + rep.reason)
       << "\" noenhanced\n"
       << "set title \"the object's distance from its reference (task: from its planned pose)\" "
          "noenhanced\n"
       << "set xlabel 'time in the phase [s]'\nset ylabel 'displacement [mm]'\nset grid\nset key "
          "top left\n"
       << "set yrange [0:"
       << 1e3 * std::max(
                    2.0 * o.max_displacement, 1.1 *
                                                  [&] {
                                                    double m = 0.0;
                                                    for (const sim::SimSample& x : rep.series)
                                                      m = std::max(m, x.displacement);
                                                    return m;
                                                  }())
       << "]\nplot ";
  for (size_t p = 0; p < rep.phases.size(); ++p) {
    std::ostringstream d;
    for (const sim::SimSample& x : rep.series) {
      if (x.phase == static_cast<int>(p)) d << x.t << " " << 1e3 * x.displacement << "\n";
    }
    const std::string file = "phase" + std::to_string(p) + ".dat";
    data.push_back({file, d.str()});
    plot << (p ? ", " : "") << "'" << file << "' using 1:2 with lines lw 2 title '" << rep.phases[p].name
         << (rep.phases[p].passed ? "" : " (failed)") << "'";
  }
  plot << ", " << 1e3 * o.max_displacement << " with lines dt 2 lc rgb 'black' title 'tolerance'\n";
  std::vector<geometry::NamedMesh> scene =
      planner::GraspScene(final_state.hand, final_state.object, final_state.result);
  plot << "set autoscale\nunset grid\nset title 'the final state' noenhanced\n"
       << apps::SceneSplot(final_state, scene, &data) << "unset multiplot\n";
  apps::GnuplotPng("simulate-grasp", png, data, plot.str(), "1600,700");
}

// A file a result names: as written (relative to the working directory), else beside the result.
std::string Locate(const std::string& file, const std::string& result) {
  if (file.empty() || std::filesystem::exists(file)) return file;
  const std::filesystem::path beside = std::filesystem::path(result).parent_path() / file;
  return std::filesystem::exists(beside) ? beside.string() : file;
}

int Run(const std::vector<std::string>& args) {
  bool json = false, help = false;
  std::string png, mjcf;
  sim::SimOptions options;
  const auto pos = apps::ParseOptions(
      args, "simulate-grasp", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--json")
          json = true;
        else if (a == "--png")
          png = value();
        else if (a == "--mjcf")
          mjcf = value();
        else if (a == "--controller") {
          const std::string c = value();
          if (c != "force" && c != "position")
            throw Error("simulate-grasp: --controller '" + c + "': expected force or position");
          options.controller = c == "force" ? sim::Controller::kForce : sim::Controller::kPosition;
        } else if (a == "--cone") {
          const std::string c = value();
          if (c != "elliptic" && c != "pyramidal")
            throw Error("simulate-grasp: --cone '" + c + "': expected elliptic or pyramidal");
          options.model.elliptic_cone = c == "elliptic";
        } else if (a == "--timestep")
          options.model.timestep = apps::NumberIn("simulate-grasp", a, value(), 0, 0.1);
        else if (a == "--contact-timeconst")
          options.model.contact_timeconst = apps::NumberIn("simulate-grasp", a, value(), 0, 1);
        else if (a == "--no-approach")
          options.approach = false;
        else if (a == "--servo-scale")
          options.servo_scale = apps::NumberIn("simulate-grasp", a, value(), 0, 100);
        else if (a == "--noslip")
          options.model.noslip_iterations = static_cast<int>(apps::IntegerIn("simulate-grasp", a, value(), 0, 1000));
        else if (a == "--friction-scale")
          options.friction_scale = apps::NumberIn("simulate-grasp", a, value(), 0, 100);
        else
          return false;
        return true;
      },
      &help);
  if (help) return 0;
  if (pos.size() != 1) throw Error("simulate-grasp: expected one plan-grasp result file (see simulate-grasp --help)");
  const std::string data = apps::DataDir(TVMMP_DATA_DIR);
  apps::PlannedGrasp g = apps::ReadPlanFiles(pos[0]);
  const geometry::Hand hand = geometry::LoadHand(Locate(g.hand_file, pos[0]));
  const planner::Task task = planner::LoadTask(Locate(g.task_file, pos[0]));
  const planner::ObjectModel object =
      planner::LoadObject(Locate(g.object_file, pos[0]), data + "/configs/objects", g.object_scale);
  apps::ReadPlanGrasp(pos[0], hand, &g);
  // Inputs are never outputs; the outputs appear together, after the simulation, or not at all.
  apps::StagedFiles files;
  for (const std::string& in : {pos[0], hand.source, task.source, object.source, object.mesh_path}) files.Protect(in);
  apps::RefuseOverlaps("simulate-grasp", {{"--mjcf", mjcf}, {"--png", png}},
                       {pos[0], hand.source, task.source, object.source, object.mesh_path});
  if (!mjcf.empty()) {
    const planner::PlanResult& r = g.result;
    apps::WriteTextFile(files.Stage(mjcf),
                        sim::BuildMjcf(hand, object, r.object_mass, r.friction, r.table_height, options.model).xml);
  }
  if (!png.empty()) apps::RequireGnuplot("simulate-grasp");
  const sim::SimReport rep = sim::SimulateGrasp(hand, object, task, g.result, options);
  if (!png.empty()) {
    apps::PlanOutcome final_state{hand, task, object, g.result, {}};
    final_state.result.q = rep.final_q;
    final_state.result.base = rep.final_base;
    final_state.result.object_pose = rep.final_object_pose;
    final_state.result.contacts.clear();
    SimPng(files.Stage(png), final_state, rep, options);
  }
  files.Commit();
  if (json) {
    std::cout << apps::SimReportJson(rep) << "\n";
  } else {
    std::cout << (rep.passed ? "PASSED" : "FAILED") << (rep.passed ? "" : ": " + rep.reason) << "\n";
    for (const sim::PhaseResult& p : rep.phases) {
      std::printf("  %-14s %-6s moved %.4f m (end %.4f m), turned %.3f rad, %.2f s%s%s\n", p.name.c_str(),
                  p.passed ? "ok" : "FAIL", p.displacement, p.final_displacement, p.rotation, p.duration,
                  p.why.empty() ? "" : ": ", p.why.c_str());
    }
    std::printf("  deepest hand-object contact %.5f m; fingertip contact model error %.5f m\n", rep.max_penetration,
                rep.contact_model_error);
    std::string f, l;
    for (const std::string& s : rep.fingers_in_contact) f += " " + s;
    for (const std::string& s : rep.other_links_in_contact) l += " " + s;
    std::printf("  touching at the end: fingers%s; other links%s\n", f.empty() ? " none" : f.c_str(),
                l.empty() ? " none" : l.c_str());
    std::printf("  %.2f s simulated in %.2f s\n", rep.simulated_seconds, rep.wall_seconds);
    for (const std::string& n : rep.notes) std::printf("  note: %s\n", n.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tvmmp::apps::RunMain([&] { return Run(std::vector<std::string>(argv + 1, argv + argc)); });
}
