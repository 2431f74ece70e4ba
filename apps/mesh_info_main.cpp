// mesh-info: what the planner will see of an object mesh.
//   mesh-info [--scale S] [--up y|z] [--json] FILE
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "json_writer.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/mesh.h"
#include "tvmmp/geometry/simplify.h"
#include "tvmmp/geometry/surface.h"

namespace {

using namespace tvmmp;
using apps::JsonArray;
using apps::JsonNumber;

const char* kUsage =
    "usage: mesh-info [--scale S] [--up y|z] [--sharp-edge-margin M] [--contact-patch R] [--json] FILE\n"
    "\n"
    "Loads a mesh (any format assimp reads: OBJ, STL, PLY, OFF, glTF/GLB, COLLADA, ...),\n"
    "merges its meshes with their node transforms, welds duplicate vertices, drops degenerate\n"
    "triangles, and prints vertex and triangle counts, area [m^2], whether it is closed\n"
    "(watertight) and consistently oriented, volume [m^3], centre of mass [m] (closed meshes\n"
    "only) and bounding box [m]; for a closed mesh also its sharp edges as the planner judges\n"
    "them and the share of its area within the sharp-edge margin of one (out of a fingertip's\n"
    "reach).\n"
    "  --scale S              multiply coordinates by S (0.001 for millimetre files; default 1)\n"
    "  --up y|z               the file's up axis (default z; y turns the file's +y into +z)\n"
    "  --sharp-edge-margin M  [m] the margin around sharp edges (default 0.004, as plan-grasp)\n"
    "  --contact-patch R      [m] the contact patch radius edges are judged at (default 0.003)\n"
    "  --json                 one JSON object instead of a table\n"
    "\n"
    "Exit status: 0 on success, 2 on unusable input (one line on stderr), 1 on an internal error.\n";

int Run(const std::vector<std::string>& args) {
  geometry::MeshLoadOptions options;
  bool json = false, help = false;
  double margin = 0.004, patch = geometry::kContactPatchRadius;
  const std::vector<std::string> files = apps::ParseOptions(
      args, "mesh-info", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--json") return json = true;
        if (a == "--scale") {
          options.scale = apps::NumberIn("mesh-info", a, value(), 0.0, 1e9);
        } else if (a == "--sharp-edge-margin") {  // [0, 1) m, as plan-grasp's [0, 0.05)
          margin = std::max(0.0, apps::NumberIn("mesh-info", a, value(), -1e-12, 1.0));
        } else if (a == "--contact-patch") {  // 0: every edge judged by its two triangles alone
          patch = std::max(0.0, apps::NumberIn("mesh-info", a, value(), -1e-12, 1.0));
        } else if (a == "--up") {
          const std::string v = value();
          if (v != "y" && v != "z") throw Error("mesh-info: --up '" + v + "': expected y or z");
          options.up = v == "y" ? geometry::UpAxis::kY : geometry::UpAxis::kZ;
        } else {
          return false;
        }
        return true;
      },
      &help);
  if (help) return 0;
  if (files.size() != 1) throw Error("mesh-info: expected one mesh file (see mesh-info --help)");
  geometry::MeshLoadReport report;
  const geometry::TriangleMesh mesh = geometry::LoadMesh(files[0], options, &report);
  const geometry::MeshProperties p = geometry::Analyze(mesh);
  // Sharp edges and the area near them need a closed, oriented mesh (a surface with an inside).
  int sharp_edges = -1;
  double near_sharp = 0.0;
  std::optional<geometry::ClusteredMesh> copy;
  if (p.oriented && !mesh.triangles.empty()) {
    const geometry::Surface surface(mesh, patch);
    sharp_edges = static_cast<int>(surface.sharp_edges().size());
    near_sharp = surface.AreaNearSharpEdges(margin);
    copy = geometry::CollisionCopy(mesh, surface);  // none at or below kCollisionCopyAbove triangles
  }
  // What plan-grasp's collision queries use: the mesh, or a clustered copy of a dense one.
  const int collision_triangles = copy ? static_cast<int>(copy->mesh.triangles.size()) : p.triangles;
  const double collision_deviation = copy ? copy->deviation : 0.0;
  std::ostringstream o;
  if (json) {
    o << "{\"vertices\": " << p.vertices << ", \"triangles\": " << p.triangles
      << ", \"degenerate_dropped\": " << report.degenerate_dropped << ", \"area\": " << JsonNumber(p.area)
      << ", \"closed\": " << (p.closed ? "true" : "false") << ", \"volume\": " << JsonNumber(p.volume)
      << ", \"center_of_mass\": " << (p.oriented ? JsonArray(p.center_of_mass) : "null")
      << ", \"bbox_min\": " << JsonArray(p.bbox_min) << ", \"bbox_max\": " << JsonArray(p.bbox_max)
      << ", \"oriented\": " << (p.oriented ? "true" : "false") << ", \"welded_vertices\": " << report.welded_vertices
      << ", \"source_meshes\": " << report.source_meshes
      << ", \"sharp_edges\": " << (sharp_edges >= 0 ? std::to_string(sharp_edges) : "null")
      << ", \"near_sharp_edge_area_fraction\": " << (sharp_edges >= 0 ? JsonNumber(near_sharp) : "null")
      << ", \"sharp_edge_margin\": " << JsonNumber(margin) << ", \"contact_patch_radius\": " << JsonNumber(patch)
      << ", \"collision_triangles\": " << collision_triangles
      << ", \"collision_deviation\": " << JsonNumber(collision_deviation) << "}\n";
  } else {
    auto vec = [](const Eigen::Vector3d& v) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), "[%.6g, %.6g, %.6g]", v.x(), v.y(), v.z());
      return std::string(buf);
    };
    char buf[64];
    o << files[0] << "\n";
    o << "  vertices            " << p.vertices << " (" << report.welded_vertices << " duplicates welded)\n";
    o << "  triangles           " << p.triangles << " (" << report.degenerate_dropped << " degenerate dropped)\n";
    std::snprintf(buf, sizeof(buf), "%.6g", p.area);
    o << "  area                " << buf << " m^2\n";
    o << "  closed              " << (p.closed ? "yes" : "no")
      << (p.closed && !p.oriented ? " (but not consistently oriented)" : "") << "\n";
    if (p.oriented) {
      std::snprintf(buf, sizeof(buf), "%.6g", p.volume);
      o << "  volume              " << buf << " m^3\n";
      o << "  centre of mass      " << vec(p.center_of_mass) << " m\n";
    } else {
      o << "  volume              not closed: no volume or centre of mass\n";
    }
    o << "  bounding box        " << vec(p.bbox_min) << " .. " << vec(p.bbox_max) << " m\n";
    if (sharp_edges >= 0) {
      std::snprintf(buf, sizeof(buf), "%.1f %%", 100.0 * near_sharp);
      o << "  sharp edges         " << sharp_edges << " (judged over a " << 1e3 * patch << " mm contact patch); " << buf
        << " of the area within " << 1e3 * margin << " mm of one\n";
    }
    if (copy) {
      std::snprintf(buf, sizeof(buf), "%.3g", 1e3 * copy->deviation);
      o << "  collision copy      " << collision_triangles << " triangles (vertices clustered on a " << 1e3 * copy->cell
        << " mm grid, within " << buf << " mm of the surface)\n";
    } else if (p.triangles > geometry::kCollisionCopyAbove) {
      o << "  collision copy      none within " << 1e3 * geometry::kCollisionCopyDeviation
        << " mm: collision queries use all " << p.triangles << " triangles\n";
    }
  }
  std::cout << o.str() << std::flush;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tvmmp::apps::RunMain([&]() { return Run(std::vector<std::string>(argv + 1, argv + argc)); });
}
