// hand-info: what a hand file loads to (joints, limits, operating ranges and where they come
// from, fingers and their tips at a joint vector, mass), and what the loader assumed.
//   hand-info [--json] [--q v1,v2,...] [--png FILE] FILE
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "gnuplot.h"
#include "json_writer.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/shape_mesh.h"
#include "tvmmp/geometry/tip.h"

namespace {

using namespace tvmmp;
using apps::GnuplotPng;
using apps::GnuplotTriangles;
using apps::JsonArray;
using apps::JsonNumber;
using apps::JsonString;
using apps::RequireGnuplot;

const char* kUsage =
    "usage: hand-info [--json] [--q v1,v2,...] [--png FILE] FILE\n"
    "\n"
    "Loads a hand (.urdf, or tvmmp-hand/1 YAML) and prints its actuated joints in q order with\n"
    "type, limits [rad or m] and operating range (with where it comes from), the coupled joints\n"
    "(q = m q_master + c), its fingers with their tip spheres (link, point in the link frame [m],\n"
    "radius [m], position in the world at the base pose [m]), the palm (link, facing direction,\n"
    "the fingers' direction, root frame), gravity torques [N m] at q, its mass, and the loader's\n"
    "notes: what it assumed or inferred (box ranges, fingertips of a bare URDF, couplings).\n"
    "  --q     joint values, comma-separated (default: 0 clamped into the limits)\n"
    "  --png   draw the hand at q (gnuplot): links blue, tip spheres red, each tip's contact frame\n"
    "          (the finger's end direction) as a red rod, the palm's facing direction green\n"
    "  --json  one JSON object instead of a table\n"
    "\n"
    "Exit status: 0 on success, 2 on invalid input (one line on stderr), 1 on an internal error.\n";

std::string Polygon(const OperatingRange& r) {
  std::ostringstream o;
  const auto& p = r.polygon(Quadrant::kPP);
  for (size_t i = 0; i < p.size(); ++i) o << (i ? " " : "") << "(" << p[i].x() << ", " << p[i].y() << ")";
  return o.str();
}

// The hand at q in its root frame: links, tip spheres and their end directions, the palm's normal.
void HandPng(const geometry::Hand& hand, const geometry::PalmFrame& palm, const Eigen::VectorXd& q,
             const std::string& png) {
  const geometry::HandState s = geometry::ForwardKinematics(hand, q, Eigen::Isometry3d::Identity());
  auto along = [](const Eigen::Vector3d& axis, const Eigen::Vector3d& origin) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized()).toRotationMatrix();
    T.translation() = origin;
    return T;
  };
  geometry::TriangleMesh links, tips, frames, palm_mesh;
  double size = 0.0;
  for (size_t l = 0; l < hand.links.size(); ++l) {
    for (const geometry::LinkCollision& c : hand.links[l].collision) {
      geometry::AppendMesh(geometry::ShapeMesh(c.shape, 16), s.link_pose[l] * c.origin, &links);
    }
  }
  if (links.vertices.cols() > 0)
    size = (links.vertices.rowwise().maxCoeff() - links.vertices.rowwise().minCoeff()).norm();
  const double rod_length = std::max(0.01, 0.15 * size);
  geometry::LinkShape rod;
  rod.type = geometry::LinkShape::Type::kCylinder;
  rod.radius = 0.05 * rod_length;
  rod.length = rod_length;
  for (const geometry::Finger& f : hand.fingers) {
    const Eigen::Vector3d c = s.link_pose[f.tip_link] * f.tip_point;
    geometry::LinkShape ball;
    ball.type = geometry::LinkShape::Type::kSphere;
    ball.radius = std::max(f.tip_radius, 0.002);
    geometry::AppendMesh(geometry::ShapeMesh(ball, 12), along(Eigen::Vector3d::UnitZ(), c), &tips);
    // The finger's end direction: from its last own joint to the tip centre.
    const Eigen::Vector3d d = c - s.joint_origin[hand.dof_joint[f.own_dofs.back()]];
    if (d.norm() > 1e-9)
      geometry::AppendMesh(geometry::ShapeMesh(rod, 8), along(d, c + 0.5 * rod_length * d.normalized()), &frames);
  }
  geometry::AppendMesh(geometry::ShapeMesh(rod, 8), along(palm.normal, palm.face + 0.5 * rod_length * palm.normal),
                       &palm_mesh);
  const geometry::NamedMesh L{"links", links.vertices, links.triangles}, T{"tips", tips.vertices, tips.triangles},
      F{"frames", frames.vertices, frames.triangles}, P{"palm", palm_mesh.vertices, palm_mesh.triangles};
  std::vector<std::pair<std::string, std::string>> data = {{"links.dat", GnuplotTriangles({&L})},
                                                           {"tips.dat", GnuplotTriangles({&T, &F})},
                                                           {"palm.dat", GnuplotTriangles({&P})}};
  std::ostringstream gp;
  gp << "set title \"" << hand.name << " (" << hand.fingers.size() << " fingers, " << hand.num_dofs()
     << " actuated joints), root frame\\nlinks blue, tip spheres and the fingers' end directions red, palm normal "
        "green\" noenhanced\n"
     << "set view equal xyz\nset view 60, 30\nset pm3d depthorder\nset pm3d lighting primary 0.5 specular 0.1\nunset "
        "colorbox\n"
     << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]' rotate parallel\nset key off\n"
     << "splot 'links.dat' with polygons fs solid 1.0 fc rgb '#4f7cac', 'tips.dat' with polygons fs solid 1.0 fc rgb "
        "'#d62728', "
     << "'palm.dat' with polygons fs solid 1.0 fc rgb '#2ca02c'\n";
  GnuplotPng("hand-info", png, data, gp.str());
}

int Run(const std::vector<std::string>& args) {
  bool json = false, help = false;
  std::string q_text, png;
  bool q_given = false;
  const auto files = apps::ParseOptions(
      args, "hand-info", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--json") return json = true;
        if (a == "--png") {
          png = value();
          return true;
        }
        if (a != "--q") return false;
        q_text = value();
        q_given = true;
        return true;
      },
      &help);
  if (help) return 0;
  if (files.size() != 1) throw Error("hand-info: expected one hand file (see hand-info --help)");
  const geometry::Hand hand = geometry::LoadHand(files[0]);
  Eigen::VectorXd q = hand.Clamp(Eigen::VectorXd::Zero(hand.num_dofs()));
  if (q_given) {
    if (q_text.find_first_not_of(" \t") == std::string::npos) {
      throw Error("hand-info: --q '" + q_text + "' is empty; give the hand's " + std::to_string(hand.num_dofs()) +
                  " joint values, comma-separated (or leave --q out for the open pose)");
    }
    std::vector<double> v;
    std::stringstream ss(q_text);
    for (std::string item; std::getline(ss, item, ',');)
      v.push_back(apps::NumberIn("hand-info", "--q", item, -1e3, 1e3));
    if (static_cast<int>(v.size()) != hand.num_dofs()) {
      throw Error("hand-info: --q has " + std::to_string(v.size()) + " values, the hand has " +
                  std::to_string(hand.num_dofs()) + " joints");
    }
    q = Eigen::Map<Eigen::VectorXd>(v.data(), hand.num_dofs());
  }
  // A hand without fingers (kinematics only, said in its notes) has no palm to show.
  const bool has_palm = !hand.fingers.empty();
  const geometry::PalmFrame palm = has_palm ? geometry::InferPalm(hand) : geometry::PalmFrame();
  if (!png.empty()) {
    if (!has_palm) throw Error("hand-info: --png: hand '" + hand.name + "' has no fingers to draw");
    RequireGnuplot("hand-info");
    HandPng(hand, palm, q, png);  // gnuplot writes beside it and the image is renamed into place
  }
  const geometry::HandState s = geometry::ForwardKinematics(hand, q);
  std::vector<const geometry::HandJoint*> coupled;
  for (const auto& j : hand.joints) {
    if (!j.mimic.empty()) coupled.push_back(&j);
  }
  const Eigen::VectorXd g = geometry::GravityTorque(hand, s);
  double mass = 0.0;
  for (const auto& l : hand.links) mass += l.mass;
  std::ostringstream o;
  if (json) {
    o << "{\"name\": " << JsonString(hand.name)
      << ", \"mount\": " << JsonString(hand.mount == geometry::Mount::kFree ? "free" : "fixed")
      << ", \"links\": " << hand.links.size() << ", \"mass\": " << JsonNumber(mass) << ", \"joints\": [";
    for (int i = 0; i < hand.num_dofs(); ++i) {
      const auto& j = hand.dof(i);
      o << (i ? ", " : "") << "{\"name\": " << JsonString(j.name)
        << ", \"type\": " << JsonString(geometry::ToString(j.type)) << ", \"lower\": " << JsonNumber(j.lower)
        << ", \"upper\": " << JsonNumber(j.upper) << ", \"range\": " << JsonString(j.range_source)
        << ", \"q\": " << JsonNumber(q[i]) << ", \"gravity_torque\": " << JsonNumber(g[i])
        << ", \"servo_stiffness\": " << JsonNumber(hand.ServoStiffness(i)) << "}";
    }
    o << "], \"fingers\": [";
    for (size_t f = 0; f < hand.fingers.size(); ++f) {
      const auto& fi = hand.fingers[f];
      o << (f ? ", " : "") << "{\"name\": " << JsonString(fi.name)
        << ", \"link\": " << JsonString(hand.links[fi.tip_link].name) << ", \"joints\": " << fi.dofs.size()
        << ", \"own_joints\": " << fi.own_dofs.size() << ", \"point\": " << JsonArray(fi.tip_point)
        << ", \"radius\": " << JsonNumber(fi.tip_radius)
        << ", \"tip\": " << JsonArray(s.link_pose[fi.tip_link] * fi.tip_point) << "}";
    }
    o << "], \"coupled_joints\": [";
    for (size_t k = 0; k < coupled.size(); ++k) {
      const auto& j = *coupled[k];
      o << (k ? ", " : "") << "{\"name\": " << JsonString(j.name)
        << ", \"actuator_joint\": " << JsonString(hand.dof(j.dof).name)
        << ", \"multiplier\": " << JsonNumber(j.multiplier) << ", \"offset\": " << JsonNumber(j.offset) << "}";
    }
    o << "], \"palm\": ";
    if (has_palm) {
      o << "{\"link\": " << JsonString(hand.links[palm.link].name) << ", \"normal\": " << JsonArray(palm.normal)
        << ", \"finger_direction\": " << JsonArray(palm.finger_dir) << ", \"face\": " << JsonArray(palm.face) << "}";
    } else {
      o << "null";
    }
    o << ", \"notes\": [";
    for (size_t i = 0; i < hand.notes.size(); ++i) o << (i ? ", " : "") << JsonString(hand.notes[i]);
    o << "]}\n";
  } else {
    o << "hand     " << hand.name << " (" << (hand.mount == geometry::Mount::kFree ? "free" : "fixed") << " mount), "
      << hand.links.size() << " links, " << hand.num_dofs() << " joints, mass " << mass << " kg\n";
    for (int i = 0; i < hand.num_dofs(); ++i) {
      const auto& j = hand.dof(i);
      o << "joint    " << j.name << "  " << geometry::ToString(j.type) << " [" << j.lower << ", " << j.upper << "]  q "
        << q[i] << "  g_f " << g[i] << "  range " << Polygon(j.range) << "  (" << j.range_source << ")  servo K "
        << hand.ServoStiffness(i) << "\n";
    }
    for (const auto* j : coupled) {
      o << "coupled  " << j->name << "  q = " << j->multiplier << " q_" << hand.dof(j->dof).name
        << (j->offset < 0 ? " - " : " + ") << std::abs(j->offset) << "\n";
    }
    const std::vector<geometry::TipModel> tips = geometry::TipModels(hand);
    for (size_t f = 0; f < hand.fingers.size(); ++f) {
      const geometry::Finger& fi = hand.fingers[f];
      const Eigen::Vector3d tip = s.link_pose[fi.tip_link] * fi.tip_point;
      o << "finger   " << fi.name << "  tip on " << hand.links[fi.tip_link].name << " point (" << fi.tip_point.x()
        << ", " << fi.tip_point.y() << ", " << fi.tip_point.z() << ") radius " << fi.tip_radius << ", at (" << tip.x()
        << ", " << tip.y() << ", " << tip.z() << ")  " << fi.dofs.size() << " joints (" << fi.own_dofs.size()
        << " its own)  " << tips[f].parts.size() - 1 << " points of its tip link outside the sphere\n";
    }
    if (has_palm)
      o << "palm     " << hand.links[palm.link].name << "  faces (" << palm.normal.x() << ", " << palm.normal.y()
        << ", " << palm.normal.z() << "), fingers along (" << palm.finger_dir.x() << ", " << palm.finger_dir.y() << ", "
        << palm.finger_dir.z() << ") in the root frame (parallel " << palm.parallel << ")\n";
    for (const auto& n : hand.notes) o << "note     " << n << "\n";
  }
  std::cout << o.str();
  if (!json && !hand.notes.empty()) {
    std::cerr << "hand-info: " << hand.notes.size() << " note(s) on what the loader assumed or inferred\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tvmmp::apps::RunMain([&] { return Run(std::vector<std::string>(argv + 1, argv + argc)); });
}
