#include "tvmmp/planner/task.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp::planner {

namespace fs = std::filesystem;
using yaml::CheckKeys;
using yaml::Fail;
using yaml::Number;
using yaml::Vector;

Eigen::Matrix<double, 6, 1> WeightWrench(double m, const Eigen::Vector3d& arm) {
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  w[2] = -m * geometry::kGravity;
  w.tail<3>() = arm.cross(Eigen::Vector3d(w.head<3>()));
  return w;
}

std::vector<VectorXd> Task::Refs(double m, const Eigen::Vector3d& com) const {
  const VectorXd w = weight ? VectorXd(WeightWrench(m, com)) : VectorXd::Zero(6);
  if (disturbances.empty()) return {w};
  std::vector<VectorXd> out;
  for (const VectorXd& d : disturbances) out.push_back(w + d);
  return out;
}

Eigen::Isometry3d Task::PoseAt(const Eigen::Isometry3d& start, double s) const {
  Eigen::Isometry3d T = start;
  T.linear() = Eigen::AngleAxisd(s * rotation_z, Eigen::Vector3d::UnitZ()) * start.linear();
  T.translation() = start.translation() + s * translation;
  return T;
}

VectorXd Task::IntendedTwist() const {
  VectorXd v = VectorXd::Zero(6);
  v.head<3>() = translation;
  v[5] = rotation_z;
  return v;
}

ContactState Task::StateOf(const std::string& finger) const {
  const auto it = finger_states.find(finger);
  return it == finger_states.end() ? default_state : it->second;
}

namespace {

std::vector<VectorXd> List6(const YAML::Node& n, const std::string& field) {
  std::vector<VectorXd> out;
  if (!n.IsSequence()) Fail(field, "expected a list of 6-number vectors");
  // Each vertex is one LP per REFS vertex at every waypoint: 10^4 keep a run within minutes.
  constexpr size_t kMaxRows = 10000;
  if (n.size() > kMaxRows)
    Fail(field, std::to_string(n.size()) + " vectors, more than the " + std::to_string(kMaxRows) + " a task may have");
  for (size_t i = 0; i < n.size(); ++i) out.push_back(Vector(n[i], field + "[" + std::to_string(i) + "]", 6));
  return out;
}

Task Parse(const YAML::Node& root) {
  if (!root.IsMap()) Fail("(top level)", "expected a map with format, name, refs, rvds, trajectory");
  CheckKeys(root, "",
            {"format", "name", "object", "mass", "friction", "friction_safety", "table_height", "refs", "rvds",
             "trajectory", "contacts", "table_contact", "friction_cone_sides"});
  if (!root["format"] || !root["format"].IsScalar() || root["format"].Scalar() != "tvmmp-task/1")
    Fail("format", "expected 'tvmmp-task/1'");
  Task t;
  if (root["name"]) t.name = yaml::String(root["name"], "name");
  if (const YAML::Node o = root["object"]) {
    CheckKeys(o, "object", {"xy", "yaw"});
    if (o["xy"]) t.object_xy = Vector(o["xy"], "object.xy", 2);
    if (o["yaw"]) t.object_yaw = Number(o["yaw"], "object.yaw");
  }
  if (root["mass"]) {
    t.mass = Number(root["mass"], "mass");
    if (!(t.mass > 0) || t.mass > 1000.0) Fail("mass", root["mass"].Scalar() + ": expected a mass in (0, 1000] kg");
  }
  if (root["friction"]) {
    t.friction = Number(root["friction"], "friction");
    if (!(t.friction > 0)) Fail("friction", root["friction"].Scalar() + " must be positive");
  }
  if (root["friction_safety"]) {
    t.friction_safety = Number(root["friction_safety"], "friction_safety");
    if (!(t.friction_safety >= 1.0) || t.friction_safety > 100.0) {
      Fail("friction_safety",
           root["friction_safety"].Scalar() + ": expected a factor in [1, 100] (grasps are planned with mu / k)");
    }
  }
  if (root["table_height"]) {
    t.table_height = Number(root["table_height"], "table_height");
    t.table_height_given = true;
  }
  if (const YAML::Node r = root["refs"]) {
    CheckKeys(r, "refs", {"weight", "disturbances"});
    if (r["weight"]) t.weight = yaml::Bool(r["weight"], "refs.weight");
    if (r["disturbances"]) t.disturbances = List6(r["disturbances"], "refs.disturbances");
  }
  if (!root["rvds"]) Fail("rvds", "missing (the velocity directions to keep, 6 numbers each)");
  t.rvds = List6(root["rvds"], "rvds");
  bool nonzero = false;
  for (const VectorXd& r : t.rvds) nonzero = nonzero || r.norm() > 0;
  if (!nonzero) Fail("rvds", "needs one non-zero direction at least");
  if (const YAML::Node tr = root["trajectory"]) {
    CheckKeys(tr, "trajectory", {"translation", "rotation_z", "steps"});
    if (tr["translation"]) t.translation = Vector(tr["translation"], "trajectory.translation", 3);
    if (tr["rotation_z"]) t.rotation_z = Number(tr["rotation_z"], "trajectory.rotation_z");
    if (tr["steps"]) {
      t.steps = static_cast<int>(yaml::Integer(tr["steps"], "trajectory.steps", 0, 1000));
    }
    if ((t.translation.norm() > 0 || t.rotation_z != 0) && t.steps == 0)
      Fail("trajectory.steps", "a moving trajectory needs steps >= 1");
  }
  if (const YAML::Node c = root["contacts"]) {
    CheckKeys(c, "contacts", {"default", "fingers"});
    auto state = [&](const YAML::Node& n, const std::string& field) {
      try {
        const ContactState s = ParseContactState(yaml::String(n, field));
        if (s == ContactState::kD) Fail(field, "D: a finger that must not push is left out of the hand instead");
        if (s == ContactState::kS && t.translation.norm() == 0 && t.rotation_z == 0) {
          Fail(field,
               "S: a sliding finger slips along the trajectory's motion, and this task's trajectory does not move");
        }
        return s;
      } catch (const Error& e) {
        if (std::string(e.what()).rfind(field, 0) == 0) throw;
        Fail(field, e.what());
      }
    };
    if (c["default"]) t.default_state = state(c["default"], "contacts.default");
    if (const YAML::Node f = c["fingers"]) {
      if (!f.IsMap()) Fail("contacts.fingers", "expected a map of finger: state, got " + yaml::Show(f));
      for (const auto& kv : f) {
        const std::string finger = yaml::Key(kv.first, "contacts.fingers");
        t.finger_states[finger] = state(kv.second, "contacts.fingers." + finger);
      }
    }
  }
  if (root["table_contact"]) t.table_contact = yaml::Bool(root["table_contact"], "table_contact");
  if (root["friction_cone_sides"])
    t.friction_cone_sides = static_cast<int>(yaml::Integer(root["friction_cone_sides"], "friction_cone_sides", 3, 64));
  return t;
}

}  // namespace

Task LoadTask(const std::string& path) {
  const YAML::Node root = yaml::LoadFile(path, "task file");
  Task t;
  try {
    t = Parse(root);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw Error(path + ": " + yaml::Describe(e));
  }
  if (t.name.empty()) t.name = fs::path(path).stem().string();
  t.source = path;
  return t;
}

std::string ResolveNamed(const std::string& name_or_path, const std::string& dir, const std::string& kind) {
  const bool is_name = name_or_path.find('/') == std::string::npos && fs::path(name_or_path).extension().empty();
  if (!is_name) return name_or_path;
  const fs::path p = fs::path(dir) / (name_or_path + ".yaml");
  if (fs::exists(p)) return p.string();
  std::string known;
  if (fs::is_directory(dir)) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    }
    std::sort(names.begin(), names.end());
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  }
  throw Error("unknown " + kind + " '" + name_or_path + "' (known: " + (known.empty() ? "none" : known) + ")");
}

}  // namespace tvmmp::planner
