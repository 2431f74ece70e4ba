// hand-info: what a hand file loads to (joints, limits, operating ranges and where they come
// from, fingers and their tips at a joint vector, mass), and what the loader assumed.
//   hand-info [--json] [--q v1,v2,...] FILE
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "json_writer.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"

namespace {

using namespace tvmmp;
using apps::JsonArray;
using apps::JsonNumber;
using apps::JsonString;

const char* kUsage =
    "usage: hand-info [--json] [--q v1,v2,...] FILE\n"
    "\n"
    "Loads a hand (.urdf, or tvmmp-hand/1 YAML) and prints its joints in q order with type,\n"
    "limits [rad or m] and operating range (with where it comes from), its fingers with their\n"
    "tip positions [m, world frame at the base pose] and gravity torques [N m] at q, its mass,\n"
    "and the loader's notes (e.g. box ranges for URDF joints without an actuator).\n"
    "  --q     joint values, comma-separated (default: 0 clamped into the limits)\n"
    "  --json  one JSON object instead of a table\n"
    "\n"
    "Exit status: 0 on success, 2 on invalid input (one line on stderr), 1 on an internal error.\n";

std::string Polygon(const OperatingRange& r) {
  std::ostringstream o;
  const auto& p = r.polygon(Quadrant::kPP);
  for (size_t i = 0; i < p.size(); ++i) o << (i ? " " : "") << "(" << p[i].x() << ", " << p[i].y() << ")";
  return o.str();
}

int Run(const std::vector<std::string>& args) {
  bool json = false, help = false;
  std::string q_text;
  const auto files = apps::ParseOptions(
      args, "hand-info", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--json") return json = true;
        if (a != "--q") return false;
        q_text = value();
        return true;
      },
      &help);
  if (help) return 0;
  if (files.size() != 1) throw Error("hand-info: expected one hand file (see hand-info --help)");
  const geometry::Hand hand = geometry::LoadHand(files[0]);
  Eigen::VectorXd q = hand.Clamp(Eigen::VectorXd::Zero(hand.num_dofs()));
  if (!q_text.empty()) {
    std::vector<double> v;
    std::stringstream ss(q_text);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(apps::NumberIn("hand-info", "--q", item, -1e3, 1e3));
    if (static_cast<int>(v.size()) != hand.num_dofs()) {
      throw Error("hand-info: --q has " + std::to_string(v.size()) + " values, the hand has " +
                  std::to_string(hand.num_dofs()) + " joints");
    }
    q = Eigen::Map<Eigen::VectorXd>(v.data(), hand.num_dofs());
  }
  const geometry::HandState s = geometry::ForwardKinematics(hand, q);
  const Eigen::VectorXd g = geometry::GravityTorque(hand, s);
  double mass = 0.0;
  for (const auto& l : hand.links) mass += l.mass;
  std::ostringstream o;
  if (json) {
    o << "{\"name\": " << JsonString(hand.name) << ", \"mount\": " << JsonString(hand.mount == geometry::Mount::kFree ? "free" : "fixed")
      << ", \"links\": " << hand.links.size() << ", \"mass\": " << JsonNumber(mass) << ", \"joints\": [";
    for (int i = 0; i < hand.num_dofs(); ++i) {
      const auto& j = hand.dof(i);
      o << (i ? ", " : "") << "{\"name\": " << JsonString(j.name) << ", \"type\": " << JsonString(geometry::ToString(j.type))
        << ", \"lower\": " << JsonNumber(j.lower) << ", \"upper\": " << JsonNumber(j.upper)
        << ", \"range\": " << JsonString(j.range_source) << ", \"q\": " << JsonNumber(q[i])
        << ", \"gravity_torque\": " << JsonNumber(g[i]) << "}";
    }
    o << "], \"fingers\": [";
    for (size_t f = 0; f < hand.fingers.size(); ++f) {
      const auto& fi = hand.fingers[f];
      o << (f ? ", " : "") << "{\"name\": " << JsonString(fi.name) << ", \"link\": " << JsonString(hand.links[fi.tip_link].name)
        << ", \"joints\": " << fi.dofs.size() << ", \"tip\": " << JsonArray(s.link_pose[fi.tip_link] * fi.tip_point) << "}";
    }
    o << "], \"notes\": [";
    for (size_t i = 0; i < hand.notes.size(); ++i) o << (i ? ", " : "") << JsonString(hand.notes[i]);
    o << "]}\n";
  } else {
    o << "hand     " << hand.name << " (" << (hand.mount == geometry::Mount::kFree ? "free" : "fixed") << " mount), "
      << hand.links.size() << " links, " << hand.num_dofs() << " joints, mass " << mass << " kg\n";
    for (int i = 0; i < hand.num_dofs(); ++i) {
      const auto& j = hand.dof(i);
      o << "joint    " << j.name << "  " << geometry::ToString(j.type) << " [" << j.lower << ", " << j.upper << "]  q "
        << q[i] << "  g_f " << g[i] << "  range " << Polygon(j.range) << "  (" << j.range_source << ")\n";
    }
    for (const auto& fi : hand.fingers) {
      const Eigen::Vector3d tip = s.link_pose[fi.tip_link] * fi.tip_point;
      o << "finger   " << fi.name << "  tip on " << hand.links[fi.tip_link].name << " at (" << tip.x() << ", " << tip.y()
        << ", " << tip.z() << ")  " << fi.dofs.size() << " joints\n";
    }
    for (const auto& n : hand.notes) o << "note     " << n << "\n";
  }
  std::cout << o.str();
  if (!json && !hand.notes.empty()) {
    std::cerr << "hand-info: " << hand.notes.size() << " joint(s) without an actuator use the box of their URDF effort and velocity\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tvmmp::apps::RunMain([&] { return Run(std::vector<std::string>(argv + 1, argv + argc)); });
}
