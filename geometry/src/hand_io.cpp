// Hand files: URDF through liburdfdom, and the project's `tvmmp-hand/1` YAML (inline links and
// joints, or a URDF plus the actuators of its joints).
#include <console_bridge/console.h>
#include <fnmatch.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include "tvmmp/error.h"
#include "tvmmp/geometry/actuator.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/mesh.h"
#include "tvmmp/utf8.h"
#include "tvmmp/yaml_fields.h"
#include "xml_depth.h"

namespace tvmmp::geometry {

namespace fs = std::filesystem;

namespace {

std::string Resolve(const std::string& base_file, const std::string& relative) {
  const fs::path p(relative);
  if (p.is_absolute()) return p.string();
  return (fs::path(base_file).parent_path() / p).lexically_normal().string();
}

Eigen::Isometry3d Pose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  // URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

// Error "<what>: mesh scale [sx, sy, sz] ..." unless every component is finite and non-zero (a
// zero flattens the mesh into a plane; a negative one mirrors it, which is allowed).
void CheckMeshScale(const Eigen::Vector3d& scale, const std::string& what) {
  static const char* const kAxis[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(scale[a]) || std::abs(scale[a]) < 1e-9) {
      std::ostringstream s;
      s << what << ": mesh scale [" << scale[0] << ", " << scale[1] << ", " << scale[2] << "] is " << scale[a]
        << " along " << kAxis[a] << (std::isfinite(scale[a]) ? " (a flat shape)" : "")
        << "; every component must be a finite, non-zero factor";
      throw Error(s.str());
    }
  }
}

// A collision mesh in link units; `scale` per axis (URDF's mesh scale). A mirroring scale (an
// odd number of negative factors) reverses the triangles so that they still face outwards.
TriangleMesh LoadLinkMesh(const std::string& path, const Eigen::Vector3d& scale, const std::string& what) {
  CheckMeshScale(scale, what);
  if (!fs::exists(path)) throw Error(what + ": mesh '" + path + "' does not exist");
  MeshLoadOptions o;
  o.min_size = 1e-9;
  o.max_size = 1e9;
  TriangleMesh m;
  try {
    m = LoadMesh(path, o);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  m.vertices = scale.asDiagonal() * m.vertices;
  if (scale.prod() < 0) {
    for (Eigen::Vector3i& t : m.triangles) std::swap(t[1], t[2]);
  }
  return m;
}

// The joint's operating range: its actuator's, or the box of its effort and velocity limits.
void AssignRange(HandJoint* j, const std::map<std::string, std::pair<Actuator, bool>>& actuators,
                 const std::string& where, std::vector<std::string>* notes) {
  if (j->type == JointType::kFixed || !j->mimic.empty()) return;  // a coupled joint's range is its actuator's
  if (!j->actuator.empty()) {
    const auto it = actuators.find(j->actuator);
    if (it == actuators.end()) {
      std::string known;
      for (const auto& kv : actuators) known += (known.empty() ? "" : ", ") + kv.first;
      throw Error(where + ": joint '" + j->name + "' names the unknown actuator '" + j->actuator +
                  "' (known: " + (known.empty() ? "none" : known) + ")");
    }
    const bool short_term = it->second.second;
    j->range = short_term ? it->second.first.ShortTerm() : it->second.first.Continuous();
    j->range_source = "actuator " + j->actuator + (short_term ? " (short-term range)" : " (continuous range)");
    return;
  }
  if (!(j->effort > 0.0) || !(j->velocity > 0.0) || !std::isfinite(j->effort) || !std::isfinite(j->velocity)) {
    std::ostringstream s;
    s << where << ": joint '" << j->name << "' has no actuator and no usable limits (effort " << j->effort
      << ", velocity " << j->velocity << "); supply them in a tvmmp-hand/1 file wrapping the URDF: joint_actuators: {\""
      << j->name
      << "\": {effort: N_m, velocity: rad_per_s}} or an actuator from configs/actuators/ (configs/hands/README.md)";
    throw Error(s.str());
  }
  j->range = OperatingRange::Uniform({{0, 0}, {j->effort, 0}, {j->effort, j->velocity}, {0, j->velocity}});
  std::ostringstream s;
  s << "joint '" << j->name << "' has no actuator: box range |tau| <= " << j->effort << ", |qdot| <= " << j->velocity
    << " from its effort and velocity limits";
  j->range_source = s.str();
  notes->push_back(s.str());
}

// ---------------------------------------------------------------- URDF

// Collects liburdfdom's messages (it reports through console_bridge, not exceptions).
class UrdfLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) {
      first_error = text;
      for (char& c : first_error) {
        if (c == '\n' || c == '\r') c = ' ';
      }
    }
  }
  std::string first_error;
};

Eigen::Vector3d V(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

Eigen::Isometry3d Pose(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  T.translation() = V(p.position);
  return T;
}

std::string MeshPath(const std::string& urdf_path, std::string filename, const std::string& what) {
  if (filename.rfind("package://", 0) == 0) {
    throw Error(what + ": mesh '" + filename + "' uses a package:// URI; give a path relative to the URDF");
  }
  if (filename.rfind("file://", 0) == 0) filename = filename.substr(7);
  return Resolve(urdf_path, filename);
}

Hand LoadUrdf(const std::string& path) {
  yaml::RequireRegularFile(path, "URDF file");
  // Real hands are a few hundred kilobytes (the Shadow hand's URDF: 80 kB) and nest a few levels.
  constexpr std::uintmax_t kMaxBytes = 64u << 20;
  constexpr int kMaxDepth = 100;
  std::error_code size_error;
  const std::uintmax_t bytes = fs::file_size(path, size_error);
  if (!size_error && bytes > kMaxBytes) {
    throw Error(path + ": " + std::to_string(bytes) + " bytes, more than a URDF may have (" +
                std::to_string(kMaxBytes >> 20) + " MiB)");
  }
  const std::string text = yaml::ReadText(path, "URDF file");
  if (const std::string bad = utf8::Describe(text); !bad.empty())
    throw Error(path + ": " + bad + " (a URDF is UTF-8 XML)");
  const int depth = XmlDepth(text);
  if (depth < 0) throw Error(path + ": not a valid URDF: a tag is not closed");
  if (depth > kMaxDepth) {
    throw Error(path + ": not a valid URDF: elements nested " + std::to_string(depth) +
                " deep (a URDF nests a few levels; at most " + std::to_string(kMaxDepth) + ")");
  }
  static std::mutex mutex;  // console_bridge's handler is global
  urdf::ModelInterfaceSharedPtr model;
  std::string error;
  {
    std::lock_guard<std::mutex> lock(mutex);
    UrdfLog log;
    console_bridge::useOutputHandler(&log);
    model = urdf::parseURDF(text);
    console_bridge::restorePreviousOutputHandler();
    error = log.first_error;
  }
  if (!model) throw Error(path + ": not a valid URDF: " + (error.empty() ? "liburdfdom could not parse it" : error));
  // liburdfdom logs some errors and still returns a model without the part it could not read
  // (a collision whose mesh scale is "nan 1 1" is dropped): refused rather than planned without.
  if (!error.empty()) throw Error(path + ": not a valid URDF: " + error);
  Hand hand;
  hand.name = model->getName();
  hand.source = path;
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw Error(path + ": the URDF has no root link");
  std::map<std::string, int> index;
  // Links depth first from the root, so links[0] is the root, parents come first and each
  // finger's joints are consecutive dofs.
  std::vector<urdf::LinkConstSharedPtr> todo = {root};
  while (!todo.empty()) {
    const urdf::LinkConstSharedPtr l = todo.back();
    todo.pop_back();
    const std::string what = path + ": link '" + l->name + "'";
    HandLink hl;
    hl.name = l->name;
    if (l->inertial) {
      hl.mass = l->inertial->mass;
      // liburdfdom reads "nan" as a number; a mass that is not a positive finite number (or one
      // beyond 1000 kg for a hand's link) is refused instead of weighing nothing.
      if (!std::isfinite(hl.mass) || !(hl.mass > 0.0) || hl.mass > 1000.0) {
        std::ostringstream m;
        m << hl.mass;
        throw Error(what + ": inertial mass read as " + m.str() +
                    " kg: expected a positive finite mass, at most 1000 kg (liburdfdom reads 'nan' as 0)");
      }
      const auto& inertia = *l->inertial;
      for (const double v : {inertia.ixx, inertia.ixy, inertia.ixz, inertia.iyy, inertia.iyz, inertia.izz,
                             inertia.origin.position.x, inertia.origin.position.y, inertia.origin.position.z}) {
        if (!std::isfinite(v)) throw Error(what + ": inertial: an inertia or origin value is not finite");
      }
      const Eigen::Isometry3d T = Pose(l->inertial->origin);
      hl.com = T.translation();
      Eigen::Matrix3d I;
      const auto& in = *l->inertial;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      hl.inertia = T.linear() * I * T.linear().transpose();
    }
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry) continue;
      LinkCollision lc;
      lc.origin = Pose(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::SPHERE:
          lc.shape.type = LinkShape::Type::kSphere;
          lc.shape.radius = std::static_pointer_cast<urdf::Sphere>(c->geometry)->radius;
          break;
        case urdf::Geometry::BOX:
          lc.shape.type = LinkShape::Type::kBox;
          lc.shape.size = V(std::static_pointer_cast<urdf::Box>(c->geometry)->dim);
          break;
        case urdf::Geometry::CYLINDER: {
          const auto cy = std::static_pointer_cast<urdf::Cylinder>(c->geometry);
          lc.shape.type = LinkShape::Type::kCylinder;
          lc.shape.radius = cy->radius;
          lc.shape.length = cy->length;
          break;
        }
        case urdf::Geometry::MESH: {
          const auto me = std::static_pointer_cast<urdf::Mesh>(c->geometry);
          lc.shape.type = LinkShape::Type::kMesh;
          lc.shape.mesh =
              LoadLinkMesh(MeshPath(path, me->filename, what + " collision"), V(me->scale), what + " collision");
          break;
        }
      }
      hl.collision.push_back(std::move(lc));
    }
    for (const auto& v : l->visual_array) {
      if (!v || !v->geometry || v->geometry->type != urdf::Geometry::MESH) continue;
      const auto me = std::static_pointer_cast<urdf::Mesh>(v->geometry);
      LinkVisual lv;
      lv.mesh_path = MeshPath(path, me->filename, what + " visual");
      if (!fs::exists(lv.mesh_path)) throw Error(what + " visual: mesh '" + lv.mesh_path + "' does not exist");
      lv.scale = V(me->scale);
      CheckMeshScale(lv.scale, what + " visual");
      lv.origin = Pose(v->origin);
      hl.visual.push_back(lv);
    }
    index[l->name] = static_cast<int>(hand.links.size());
    hand.links.push_back(std::move(hl));
    for (auto it = l->child_links.rbegin(); it != l->child_links.rend(); ++it) todo.push_back(*it);
  }
  for (const HandLink& hl : hand.links) {
    const urdf::LinkConstSharedPtr l = model->getLink(hl.name);
    const urdf::JointSharedPtr uj = l->parent_joint;
    if (!uj) continue;
    const std::string what = path + ": joint '" + uj->name + "'";
    HandJoint j;
    j.name = uj->name;
    j.parent_link = index.at(uj->parent_link_name);
    j.child_link = index.at(uj->child_link_name);
    j.origin = Pose(uj->parent_to_joint_origin_transform);
    j.axis = V(uj->axis);
    switch (uj->type) {
      case urdf::Joint::REVOLUTE:
        j.type = JointType::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        j.type = JointType::kPrismatic;
        break;
      case urdf::Joint::FIXED:
        j.type = JointType::kFixed;
        break;
      case urdf::Joint::CONTINUOUS:
        throw Error(what + " is continuous (no limits); a hand joint needs lower and upper limits");
      default:
        throw Error(what + ": type floating/planar is not a hand joint (revolute, prismatic or fixed)");
    }
    if (j.type != JointType::kFixed && uj->mimic) {
      // q = multiplier q_master + offset (metric/spec.md section 8); its own limits, if given, also hold.
      j.mimic = uj->mimic->joint_name;
      j.mimic_multiplier = uj->mimic->multiplier;
      j.mimic_offset = uj->mimic->offset;
      j.lower = -std::numeric_limits<double>::infinity();
      j.upper = std::numeric_limits<double>::infinity();
      if (uj->limits && uj->limits->lower < uj->limits->upper) {
        j.lower = uj->limits->lower;
        j.upper = uj->limits->upper;
      }
    } else if (j.type != JointType::kFixed) {
      if (!uj->limits) throw Error(what + " has no <limit> (lower, upper, effort, velocity)");
      j.lower = uj->limits->lower;
      j.upper = uj->limits->upper;
      j.effort = uj->limits->effort;
      j.velocity = uj->limits->velocity;
      if (!(j.lower < j.upper)) {
        std::ostringstream s;
        s << what << ": limits lower " << j.lower << " and upper " << j.upper
          << " leave no motion (missing <limit lower upper>?)";
        throw Error(s.str());
      }
    }
    hand.joints.push_back(j);
  }
  // Fingers: inferred by LoadHand from the finished tree when the file names none.
  return hand;
}

// ---------------------------------------------------------------- YAML

using yaml::CheckKeys;
using yaml::Fail;
using yaml::Number;
using yaml::Vector;

Eigen::Isometry3d YamlPose(const YAML::Node& n, const std::string& field) {
  const Eigen::Vector3d xyz = n["xyz"] ? Eigen::Vector3d(Vector(n["xyz"], field + ".xyz", 3)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d rpy = n["rpy"] ? Eigen::Vector3d(Vector(n["rpy"], field + ".rpy", 3)) : Eigen::Vector3d::Zero();
  return Pose(xyz, rpy);
}

double Positive(const YAML::Node& n, const std::string& field) {
  if (!n) Fail(field, "missing");
  const double v = Number(n, field);
  if (!(v > 0.0)) Fail(field, n.Scalar() + " must be positive");
  return v;
}

std::string Text(const YAML::Node& n, const std::string& field) {
  if (!n) Fail(field, "missing");
  if (!n.IsScalar()) Fail(field, "expected a name");
  return n.Scalar();
}

LinkCollision YamlCollision(const YAML::Node& n, const std::string& field, const std::string& file) {
  if (!n.IsMap()) Fail(field, "expected {capsule|cylinder|sphere|box|mesh: {...}, xyz, rpy}");
  CheckKeys(n, field, {"capsule", "cylinder", "sphere", "box", "mesh", "xyz", "rpy"});
  LinkCollision c;
  c.origin = YamlPose(n, field);
  int kinds = 0;
  if (const YAML::Node s = n["capsule"]) {
    CheckKeys(s, field + ".capsule", {"radius", "length"});
    c.shape.type = LinkShape::Type::kCapsule;
    c.shape.radius = Positive(s["radius"], field + ".capsule.radius");
    c.shape.length = Positive(s["length"], field + ".capsule.length");
    ++kinds;
  }
  if (const YAML::Node s = n["cylinder"]) {
    CheckKeys(s, field + ".cylinder", {"radius", "length"});
    c.shape.type = LinkShape::Type::kCylinder;
    c.shape.radius = Positive(s["radius"], field + ".cylinder.radius");
    c.shape.length = Positive(s["length"], field + ".cylinder.length");
    ++kinds;
  }
  if (const YAML::Node s = n["sphere"]) {
    CheckKeys(s, field + ".sphere", {"radius"});
    c.shape.type = LinkShape::Type::kSphere;
    c.shape.radius = Positive(s["radius"], field + ".sphere.radius");
    ++kinds;
  }
  if (const YAML::Node s = n["box"]) {
    CheckKeys(s, field + ".box", {"size"});
    c.shape.type = LinkShape::Type::kBox;
    c.shape.size = Vector(s["size"], field + ".box.size", 3);
    if (!(c.shape.size.minCoeff() > 0.0)) Fail(field + ".box.size", "edge lengths must be positive");
    ++kinds;
  }
  if (const YAML::Node s = n["mesh"]) {
    CheckKeys(s, field + ".mesh", {"file", "scale"});
    c.shape.type = LinkShape::Type::kMesh;
    const Eigen::Vector3d scale =
        s["scale"] ? Eigen::Vector3d(Vector(s["scale"], field + ".mesh.scale", 3)) : Eigen::Vector3d::Ones();
    c.shape.mesh = LoadLinkMesh(Resolve(file, Text(s["file"], field + ".mesh.file")), scale, field + ".mesh");
    ++kinds;
  }
  if (kinds != 1) Fail(field, "give exactly one of capsule, cylinder, sphere, box, mesh");
  return c;
}

// A coupling {joint: MASTER, multiplier: m, offset: c} (metric/spec.md section 8): q = m q_MASTER + c.
void YamlMimic(const YAML::Node& n, const std::string& field, HandJoint* j) {
  CheckKeys(n, field, {"joint", "multiplier", "offset"});
  j->mimic = Text(n["joint"], field + ".joint");
  j->mimic_multiplier = n["multiplier"] ? Number(n["multiplier"], field + ".multiplier") : 1.0;
  j->mimic_offset = n["offset"] ? Number(n["offset"], field + ".offset") : 0.0;
}

std::map<std::string, std::pair<Actuator, bool>> YamlActuators(const YAML::Node& n, const std::string& file) {
  std::map<std::string, std::pair<Actuator, bool>> out;
  if (!n) return out;
  if (!n.IsMap()) Fail("actuators", "expected a map name: {file: PATH, range: continuous|short_term}");
  for (const auto& kv : n) {
    const std::string name = yaml::Key(kv.first, "actuators");
    const std::string field = "actuators." + name;
    CheckKeys(kv.second, field, {"file", "range"});
    const std::string range = kv.second["range"] ? Text(kv.second["range"], field + ".range") : "continuous";
    if (range != "continuous" && range != "short_term")
      Fail(field + ".range", "'" + range + "': expected continuous or short_term");
    out[name] = {LoadActuator(Resolve(file, Text(kv.second["file"], field + ".file"))), range == "short_term"};
  }
  return out;
}

std::vector<Finger> YamlFingers(const YAML::Node& n, const Hand& hand) {
  std::vector<Finger> out;
  if (!n.IsSequence()) Fail("fingers", "expected a list of {name, link, point}");
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string field = "fingers[" + std::to_string(i) + "]";
    CheckKeys(n[i], field, {"name", "link", "point", "radius"});
    Finger f;
    f.name = Text(n[i]["name"], field + ".name");
    const std::string link = Text(n[i]["link"], field + ".link");
    f.tip_link = hand.FindLink(link);
    if (f.tip_link < 0) Fail(field + ".link", "'" + link + "' is not a link of the hand");
    if (n[i]["point"]) f.tip_point = Vector(n[i]["point"], field + ".point", 3);
    if (n[i]["radius"]) f.tip_radius = Number(n[i]["radius"], field + ".radius");
    out.push_back(f);
  }
  return out;
}

// servo: joint name or glob -> {stiffness: N m/rad} or {saturation: rad} (the error at which the
// servo reaches the joint's largest torque); later entries win.
void YamlServo(const YAML::Node& n, Hand* hand) {
  if (!n.IsMap()) Fail("servo", "expected a map joint-or-glob: {stiffness: N_m_per_rad} or {saturation: rad}");
  for (const auto& kv : n) {
    const std::string pattern = yaml::Key(kv.first, "servo"), field = "servo." + pattern;
    if (!kv.second.IsMap()) Fail(field, "expected {stiffness: N_m_per_rad} or {saturation: rad}");
    CheckKeys(kv.second, field, {"stiffness", "saturation"});
    const bool by_stiffness = static_cast<bool>(kv.second["stiffness"]);
    if (by_stiffness == static_cast<bool>(kv.second["saturation"])) Fail(field, "give one of stiffness and saturation");
    const double value = by_stiffness ? Positive(kv.second["stiffness"], field + ".stiffness")
                                      : Positive(kv.second["saturation"], field + ".saturation");
    bool found = false;
    for (HandJoint& j : hand->joints) {
      if (j.type == JointType::kFixed || !j.mimic.empty()) continue;
      if (fnmatch(pattern.c_str(), j.name.c_str(), 0) != 0) continue;
      found = true;
      j.servo_stiffness = by_stiffness ? value : LargestTorque(j.range) / value;
    }
    if (!found) Fail(field, "matches no actuated joint of the hand");
  }
}

Hand ParseHandYaml(const YAML::Node& root, const std::string& file, std::vector<std::string>* notes) {
  if (!root.IsMap()) Fail("(top level)", "expected a map with format, name, links, joints (or urdf)");
  CheckKeys(root, "",
            {"format", "name", "mount", "base", "actuators", "links", "joints", "fingers", "urdf", "joint_actuators",
             "couplings", "open_pose", "table_height", "servo"});
  if (!root["format"] || !root["format"].IsScalar() || root["format"].Scalar() != "tvmmp-hand/1")
    Fail("format", "expected 'tvmmp-hand/1'");
  const auto actuators = YamlActuators(root["actuators"], file);
  Hand hand;
  if (root["urdf"]) {
    if (root["links"] || root["joints"]) Fail("urdf", "give either urdf or links and joints, not both");
    hand = LoadUrdf(Resolve(file, Text(root["urdf"], "urdf")));
    // Couplings the URDF does not state: joint: {joint: master, multiplier, offset}.
    if (const YAML::Node cp = root["couplings"]) {
      if (!cp.IsMap()) Fail("couplings", "expected a map joint: {joint: MASTER, multiplier: m, offset: c}");
      for (const auto& kv : cp) {
        const std::string name = yaml::Key(kv.first, "couplings"), field = "couplings." + name;
        HandJoint* j = nullptr;
        for (HandJoint& x : hand.joints) {
          if (x.name == name && x.type != JointType::kFixed) j = &x;
        }
        if (!j) Fail(field, "the URDF has no movable joint of that name");
        YamlMimic(kv.second, field, j);
      }
    }
    // Operating ranges: joint name or glob -> actuator name, or an explicit box.
    const YAML::Node ja = root["joint_actuators"];
    if (ja) {
      if (!ja.IsMap()) Fail("joint_actuators", "expected a map joint-or-glob: actuator name or {effort, velocity}");
      for (const auto& kv : ja) {
        const std::string pattern = yaml::Key(kv.first, "joint_actuators"), field = "joint_actuators." + pattern;
        std::string actuator;
        double effort = 0.0, velocity = 0.0;
        if (kv.second.IsScalar()) {
          actuator = kv.second.Scalar();
        } else if (kv.second.IsMap()) {
          CheckKeys(kv.second, field, {"effort", "velocity"});
          effort = Positive(kv.second["effort"], field + ".effort");
          velocity = Positive(kv.second["velocity"], field + ".velocity");
        } else {
          Fail(field, "expected an actuator name or {effort: N_m, velocity: rad_per_s}");
        }
        bool found = false;
        for (HandJoint& j : hand.joints) {
          if (j.type == JointType::kFixed || !j.mimic.empty()) continue;
          if (fnmatch(pattern.c_str(), j.name.c_str(), 0) != 0) continue;
          found = true;
          j.actuator = actuator;
          if (actuator.empty()) {
            j.effort = effort;
            j.velocity = velocity;
          }
        }
        if (!found) Fail(field, "matches no actuated joint of the URDF");
      }
    }
  } else {
    if (root["joint_actuators"]) Fail("joint_actuators", "only with urdf (inline joints name their actuator)");
    if (root["couplings"]) Fail("couplings", "only with urdf (inline joints state their mimic)");
    const YAML::Node links = root["links"], joints = root["joints"];
    if (!links || !links.IsSequence() || links.size() == 0)
      Fail("links", "expected a non-empty list (the first is the root)");
    if (!joints || !joints.IsSequence()) Fail("joints", "expected a list");
    for (size_t i = 0; i < links.size(); ++i) {
      const std::string field = "links[" + std::to_string(i) + "]";
      const YAML::Node l = links[i];
      CheckKeys(l, field, {"name", "mass", "com", "inertia", "collision"});
      HandLink hl;
      hl.name = Text(l["name"], field + ".name");
      const std::string f = field + " (" + hl.name + ")";
      if (l["mass"]) hl.mass = Number(l["mass"], f + ".mass");
      if (hl.mass < 0.0) Fail(f + ".mass", l["mass"].Scalar() + " must be >= 0");
      if (l["com"]) hl.com = Vector(l["com"], f + ".com", 3);
      if (l["inertia"]) {
        const VectorXd v = Vector(l["inertia"], f + ".inertia", 6);  // ixx ixy ixz iyy iyz izz
        hl.inertia << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      }
      if (const YAML::Node c = l["collision"]) {
        if (!c.IsSequence()) Fail(f + ".collision", "expected a list");
        for (size_t k = 0; k < c.size(); ++k)
          hl.collision.push_back(YamlCollision(c[k], f + ".collision[" + std::to_string(k) + "]", file));
      }
      if (hand.FindLink(hl.name) >= 0) Fail(f + ".name", "'" + hl.name + "' is defined twice");
      hand.links.push_back(std::move(hl));
    }
    for (size_t i = 0; i < joints.size(); ++i) {
      const std::string field = "joints[" + std::to_string(i) + "]";
      const YAML::Node n = joints[i];
      CheckKeys(n, field,
                {"name", "type", "parent", "child", "xyz", "rpy", "axis", "lower", "upper", "effort", "velocity",
                 "actuator", "mimic"});
      HandJoint j;
      j.name = Text(n["name"], field + ".name");
      const std::string f = field + " (" + j.name + ")";
      const std::string type = Text(n["type"], f + ".type");
      if (type == "revolute")
        j.type = JointType::kRevolute;
      else if (type == "prismatic")
        j.type = JointType::kPrismatic;
      else if (type == "fixed")
        j.type = JointType::kFixed;
      else
        Fail(f + ".type", "'" + type + "': expected revolute, prismatic or fixed");
      for (const char* end : {"parent", "child"}) {
        const std::string link = Text(n[end], f + "." + end);
        const int l = hand.FindLink(link);
        if (l < 0) Fail(f + "." + end, "'" + link + "' is not in links");
        (std::string(end) == "parent" ? j.parent_link : j.child_link) = l;
      }
      j.origin = YamlPose(n, f);
      if (j.type != JointType::kFixed) {
        if (!n["axis"]) Fail(f + ".axis", "missing (a " + type + " joint needs its axis)");
        j.axis = Vector(n["axis"], f + ".axis", 3);
        if (!n["lower"] || !n["upper"]) Fail(f, "a " + type + " joint needs limits lower and upper");
        j.lower = Number(n["lower"], f + ".lower");
        j.upper = Number(n["upper"], f + ".upper");
        if (!(j.lower < j.upper))
          Fail(f, "lower " + n["lower"].Scalar() + " must be below upper " + n["upper"].Scalar());
        if (n["effort"]) j.effort = Positive(n["effort"], f + ".effort");
        if (n["velocity"]) j.velocity = Positive(n["velocity"], f + ".velocity");
        if (n["actuator"]) j.actuator = Text(n["actuator"], f + ".actuator");
        if (const YAML::Node m = n["mimic"]) {
          YamlMimic(m, f + ".mimic", &j);
          if (n["actuator"] || n["effort"] || n["velocity"])
            Fail(f + ".mimic", "a coupled joint has no actuator of its own");
        }
      }
      hand.joints.push_back(j);
    }
  }
  if (root["name"]) hand.name = Text(root["name"], "name");
  hand.source = file;
  hand.mount = root["urdf"] ? Mount::kFree : Mount::kFixed;  // a URDF hand is free unless told otherwise
  if (root["mount"]) {
    const std::string m = Text(root["mount"], "mount");
    if (m != "fixed" && m != "free") Fail("mount", "'" + m + "': expected fixed or free");
    hand.mount = m == "free" ? Mount::kFree : Mount::kFixed;
  }
  if (root["base"]) {
    CheckKeys(root["base"], "base", {"xyz", "rpy"});
    hand.base_pose = YamlPose(root["base"], "base");
  }
  if (root["fingers"]) hand.fingers = YamlFingers(root["fingers"], hand);
  if (root["table_height"]) hand.table_height = Number(root["table_height"], "table_height");
  if (root["open_pose"]) hand.open_pose = Vector(root["open_pose"], "open_pose", -1);
  for (HandJoint& j : hand.joints) AssignRange(&j, actuators, "hand '" + hand.name + "'", notes);
  if (root["servo"]) YamlServo(root["servo"], &hand);
  return hand;
}

}  // namespace

Hand LoadHand(const std::string& path) {
  yaml::RequireRegularFile(path, "hand file");
  const std::string ext = fs::path(path).extension().string();
  Hand hand;
  std::vector<std::string> notes;
  try {
    if (ext == ".urdf" || ext == ".URDF") {
      hand = LoadUrdf(path);
      hand.mount = Mount::kFree;
      notes.push_back("mounted free (a bare URDF): the planner chooses the pose of the root link '" +
                      hand.links[0].name + "'; a tvmmp-hand/1 file wrapping the URDF can say mount: fixed");
      for (HandJoint& j : hand.joints) AssignRange(&j, {}, "hand '" + hand.name + "'", &notes);
    } else {
      hand = ParseHandYaml(yaml::LoadFile(path, "hand file"), path, &notes);
    }
    hand.notes = notes;
    hand.Finalize();
    if (hand.fingers.empty()) {
      std::vector<std::string> why;
      hand.fingers = InferFingers(hand, &why);
      for (const std::string& w : why) hand.notes.push_back(w);
      if (hand.fingers.empty()) {
        hand.notes.push_back(
            "no fingertips found (no leaf link with a movable joint of its own and collision geometry): it loads for "
            "kinematics, but plans only with fingers: named in a tvmmp-hand/1 file");
      } else {
        hand.Finalize();
      }
    }
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(path, 0) == 0) throw;
    throw Error(path + ": " + what);
  } catch (const YAML::Exception& e) {
    throw Error(path + ": " + yaml::Describe(e));
  }
  return hand;
}

}  // namespace tvmmp::geometry
