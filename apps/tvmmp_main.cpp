// tvmmp: the metric's command-line front end.
//   tvmmp measure [--robust] [--json] FILE...   TVMMP (Problem 2) of instance files
//   tvmmp polytope [--json] [--obj FILE] [--axes i,j,k] [--tolerance T] [--rounded] FILE
//                                                 TVMP and TVMM (Problem 1) of one instance
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "json_writer.h"
#include "report_json.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/mesh_export.h"
#include "tvmmp/metric/convex_hull.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/metric/polytope.h"

namespace {

using namespace tvmmp;
using apps::JsonArray;
using apps::JsonNumber;
using apps::JsonString;
using apps::MeasureJson;
using apps::PolytopeJson;

const char* kUsage =
    "usage: tvmmp measure [--robust] [--json] FILE...\n"
    "       tvmmp polytope [--json] [--obj FILE] [--axes i,j,k] [--tolerance T] [--rounded] FILE\n"
    "\n"
    "  measure   TVMMP (the joint torque-velocity pair based manipulability measure\n"
    "            parameter, Watanabe IROS 2008, Problem 2) of each instance file\n"
    "            (format: tvmmp-instance/1, SI units).\n"
    "  --robust  one shared joint motion for every REFS vertex\n"
    "  --json    one JSON object per file per line instead of a table\n"
    "\n"
    "  polytope  TVMP, the set of object twists the hand can generate while holding every\n"
    "            REFS vertex (Problem 1), and its volume TVMM: affine hull (dimension,\n"
    "            orthonormal basis), vertices, LP-verified facets, D-dim and relative volume.\n"
    "  --obj F   also write the hull of the vertices projected on three twist axes as a\n"
    "            triangle mesh (.obj, .stl, .ply, .glb) for any mesh viewer\n"
    "  --axes    the three axes for --obj, 0-based (default 0,1,2: vx, vy, vz; planar:\n"
    "            vx, vy, w)\n"
    "  --tolerance T  vertex tolerance in [0, 1) (default 1e-4), relative to the polytope's\n"
    "            radius: every vertex is within T * radius of S_ov, every facet supports it\n"
    "            exactly; 0: the exact polytope (to the LPs' round-off, 1e-10)\n"
    "  --rounded  measure the tolerance in rounded coordinates, where the polytope is about\n"
    "            as wide in every direction (thin directions resolved as finely as long ones;\n"
    "            more LPs), the affine dimension by a 1e-6 flatness; see metric/README.md\n"
    "\n"
    "Exit status: 0 when every file was evaluated (whatever its status), 2 on invalid input\n"
    "(one line on stderr, nothing on stdout), 1 on an internal error.\n";

std::string Fixed(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string MeasureTable(const std::string& file, const MeasureResult& r) {
  std::ostringstream o;
  o << file << "\n";
  o << "  status   " << ToString(r.status) << (r.robust ? " (robust)" : "") << "\n";
  o << "  TVMMP    " << Fixed(r.tvmmp);
  if (r.binding_rvds >= 0) {
    o << "   binding: ";
    if (!r.robust) o << "refs " << r.binding_refs << ", ";
    o << "rvds " << r.binding_rvds;
  }
  o << "\n";
  if (!r.reason.empty()) o << "  reason   " << r.reason << "\n";
  o << "  pairs\n";
  char buf[160];
  std::snprintf(buf, sizeof(buf), "    %5s %5s  %-10s  %s\n", "refs", "rvds", "status", "alpha");
  o << buf;
  for (const PairResult& p : r.pairs) {
    std::snprintf(buf, sizeof(buf), "    %5s %5d  %-10s  %s\n", r.robust ? "all" : std::to_string(p.refs).c_str(),
                  p.rvds, ToString(p.status), Fixed(p.alpha).c_str());
    o << buf;
  }
  if (!r.distribution.empty()) {
    o << "  velocity distribution (Remark 4; [v m/s, w rad/s] per RVDS vertex)\n";
    for (size_t l = 0; l < r.distribution.size(); ++l) {
      o << "    rvds " << l << ": [";
      for (int m = 0; m < r.distribution[l].size(); ++m) {
        o << (m ? ", " : "") << Fixed(r.distribution[l][m]);
      }
      o << "]\n";
    }
  }
  return o.str();
}

int Measure(const std::vector<std::string>& args) {
  MeasureOptions options;
  bool json = false, help = false;
  const std::vector<std::string> files = apps::ParseOptions(
      args, "tvmmp measure", kUsage,
      [&](const std::string& a, const std::function<std::string()>&) {
        if (a == "--robust") return options.robust = true;
        if (a == "--json") return json = true;
        return false;
      },
      &help);
  if (help) return 0;
  if (files.empty()) throw Error("tvmmp measure: no instance file given (see tvmmp --help)");
  // Validate every file before printing anything: invalid input prints nothing on stdout.
  std::vector<GraspSystem> systems;
  for (const std::string& f : files) {
    systems.push_back(LoadInstance(f));
    bool any = false;
    for (const VectorXd& r : systems.back().rvds) any |= !r.isZero(0.0);
    if (!any) throw Error(f + ": rvds: the measure needs at least one non-zero RVDS vertex");
  }
  MeasureWorkspace workspace;
  std::string out;
  for (size_t i = 0; i < systems.size(); ++i) {
    const MeasureResult r = workspace.Evaluate(systems[i], options);
    out += json ? MeasureJson(r) + "\n" : MeasureTable(files[i], r);
  }
  std::cout << out << std::flush;
  return 0;
}

std::string PolytopeTable(const std::string& file, const PolytopeResult& r) {
  std::ostringstream o;
  o << file << "\n";
  o << "  status            " << ToString(r.status) << "\n";
  if (!r.reason.empty()) o << "  reason            " << r.reason << "\n";
  if (r.affine_dimension >= 0) {
    o << "  affine dimension  " << r.affine_dimension << " of " << r.origin.size() << "\n";
  }
  if (r.status == PolytopeStatus::kOk || r.status == PolytopeStatus::kLimit) {
    o << "  volume (TVMM)     " << Fixed(r.volume) << "   (D-dimensional)\n";
    o << "  relative volume   " << Fixed(r.relative_volume) << "   (" << r.affine_dimension
      << "-dimensional, in the affine hull)\n";
    o << "  volume bound      " << Fixed(r.volume_error_bound) << "   (relative over-estimate at most)\n";
    o << "  vertices          " << r.vertices.size() << "\n";
    o << "  facets            " << r.facets.size() << "\n";
    if (r.basis.rows() > 0 && r.basis.rows() < r.basis.cols()) {
      o << "  basis (rows; [v m/s, w rad/s])\n";
      for (Eigen::Index i = 0; i < r.basis.rows(); ++i) {
        o << "    [";
        for (Eigen::Index m = 0; m < r.basis.cols(); ++m) o << (m ? ", " : "") << Fixed(r.basis(i, m));
        o << "]\n";
      }
    }
  }
  if (r.unbounded_direction.size() > 0) {
    o << "  unbounded along   [";
    for (Eigen::Index m = 0; m < r.unbounded_direction.size(); ++m) {
      o << (m ? ", " : "") << Fixed(r.unbounded_direction[m]);
    }
    o << "]\n";
  }
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "  LPs               %d in %d rounds; oracle %.3f s, hulls %.3f s, volume %.3f s, "
                "total %.3f s\n",
                r.stats.lp_count, r.stats.rounds, r.stats.oracle_seconds, r.stats.hull_seconds, r.stats.volume_seconds,
                r.stats.total_seconds);
  o << buf;
  return o.str();
}

std::vector<int> ParseAxes(const std::string& text, int D) {
  std::vector<int> axes;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 0 || v >= D) {
      throw Error("tvmmp polytope: --axes '" + text + "': expected three axes in 0.." + std::to_string(D - 1) +
                  ", e.g. 0,1,2");
    }
    axes.push_back(static_cast<int>(v));
  }
  if (axes.size() != 3 || axes[0] == axes[1] || axes[0] == axes[2] || axes[1] == axes[2]) {
    throw Error("tvmmp polytope: --axes '" + text + "': expected three distinct axes, e.g. 0,1,2");
  }
  return axes;
}

int Polytope(const std::vector<std::string>& args) {
  PolytopeOptions options;
  bool json = false, help = false;
  std::string obj, axes_text = "0,1,2";
  const std::vector<std::string> files = apps::ParseOptions(
      args, "tvmmp polytope", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--json") return json = true;
        if (a == "--rounded") return options.rounded = true;
        if (a == "--obj")
          obj = value();
        else if (a == "--axes")
          axes_text = value();
        else if (a == "--tolerance")
          options.tolerance = apps::NumberIn("tvmmp polytope", a, value(), 0.0, 1.0, true);
        else
          return false;
        return true;
      },
      &help);
  if (help) return 0;
  if (files.size() != 1) throw Error("tvmmp polytope: expected one instance file (see tvmmp --help)");
  const GraspSystem system = LoadInstance(files[0]);
  const std::vector<int> axes = ParseAxes(axes_text, system.twist_dim());
  const PolytopeResult r = ComputeTvmp(system, options);
  if (!obj.empty()) {
    if (r.vertices.empty()) {
      throw Error(obj + ": no vertices to mesh (polytope status " + ToString(r.status) + ")");
    }
    Matrix3Xd projected(3, static_cast<Eigen::Index>(r.vertices.size()));
    for (size_t i = 0; i < r.vertices.size(); ++i) {
      for (int a = 0; a < 3; ++a) projected(a, static_cast<Eigen::Index>(i)) = r.vertices[i][axes[a]];
    }
    TriangleMesh3 mesh;
    try {
      mesh = HullMesh(projected);
    } catch (const Error& e) {
      throw Error(obj + ": the polytope projected on axes " + axes_text + ": " + e.what() + "; choose other --axes");
    }
    apps::StagedFiles staged;
    staged.Protect(files[0]);
    geometry::WriteMeshes(staged.Stage(obj), {{"tvmp", mesh.vertices, mesh.triangles}});
    staged.Commit();
  }
  std::cout << (json ? PolytopeJson(r) + "\n" : PolytopeTable(files[0], r)) << std::flush;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return tvmmp::apps::RunMain([&]() {
    // No command is a usage error: one line on stderr, exit 2 (the usage itself on --help).
    if (args.empty()) throw Error("tvmmp: expected a command, measure or polytope (see tvmmp --help)");
    if (args[0] == "-h" || args[0] == "--help") {
      std::cout << kUsage;
      return 0;
    }
    const std::string command = args[0];
    args.erase(args.begin());
    if (command == "measure") return Measure(args);
    if (command == "polytope") return Polytope(args);
    throw Error("tvmmp: unknown command '" + command + "' (expected measure or polytope; see tvmmp --help)");
  });
}
