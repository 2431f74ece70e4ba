// reproduce-paper: the paper's numerical examples (Sec. V, Figs. 6, 8, 9) on the paper's hand,
// written as JSON, CSV and PNG plots (gnuplot). See apps/reproduce_paper.md for what comes out
// and how it compares with the paper.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "gnuplot.h"
#include "json_writer.h"
#include "paper_cases.h"
#include "report_json.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/convex_hull.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/metric/polytope.h"

namespace {

using namespace tvmmp;
namespace fs = std::filesystem;

const char* kUsage =
    "usage: reproduce-paper --out DIR [--hand FILE] [--no-plots]\n"
    "\n"
    "Reproduces the numerical examples of Watanabe, IROS 2008 (Sec. V) on the paper's hand\n"
    "(configs/hands/paper_hand.yaml) and writes into DIR:\n"
    "  case1.json   Case 1a (all F-points) and 1b (S-point on F3): TVMP affine dimension,\n"
    "               basis, vertices, facets, D-dimensional and relative volumes\n"
    "  fig8.csv     z,tvmmp_N,tvmmp_S: TVMMP along the lift, N- or S-points at F2/F4\n"
    "  fig9a.csv    mu,tvmmp at mg = 2 N;  fig9b.csv  mg,tvmmp at mu = 0.3 (Case 2 start, N)\n"
    "  fig8_vz.csv, fig9a_vz.csv, fig9b_vz.csv: the same with the single RVDS direction +z\n"
    "  fig8.png, fig9a.png, fig9b.png, case1a.png, case1b.png (gnuplot; not with --no-plots)\n"
    "A summary goes to stdout. Files appear only when everything succeeded.\n"
    "\n"
    "Exit status: 0 on success, 2 on invalid input (one line on stderr), 1 on an internal error.\n";

const char* kAxisNames[6] = {"v_x [m/s]", "v_y [m/s]", "v_z [m/s]", "w_x [rad/s]", "w_y [rad/s]", "w_z [rad/s]"};

std::string Num(double v) { return apps::JsonNumber(v); }

double Tvmmp(const GraspSystem& s, MeasureWorkspace* ws) {
  const MeasureResult r = ws->Evaluate(s);
  if (r.status != LpStatus::kOptimal) throw Error("TVMMP is " + std::string(ToString(r.status)) + ": " + r.reason);
  return r.tvmmp;
}

// Projection of the polytope on its three widest twist axes as gnuplot polygons.
struct View {
  int axes[3] = {0, 1, 2};
  std::string data;
};
View HullView(const PolytopeResult& r) {
  View v;
  const int n = static_cast<int>(r.vertices.size());
  if (n == 0) return v;
  MatrixXd V(6, n);
  for (int i = 0; i < n; ++i) V.col(i) = r.vertices[i];
  const VectorXd extent = V.rowwise().maxCoeff() - V.rowwise().minCoeff();
  std::vector<int> order = {0, 1, 2, 3, 4, 5};
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return extent[a] > extent[b]; });
  std::sort(order.begin(), order.begin() + 3);
  Matrix3Xd P(3, n);
  for (int k = 0; k < 3; ++k) {
    v.axes[k] = order[k];
    P.row(k) = V.row(order[k]);
  }
  std::ostringstream o;
  try {
    const TriangleMesh3 m = HullMesh(P, 1e-6);
    for (const Vector3i& t : m.triangles) {
      for (int c : {0, 1, 2, 0}) {
        const Eigen::Vector3d x = m.vertices.col(t[c]);
        o << x[0] << " " << x[1] << " " << x[2] << "\n";
      }
      o << "\n";
    }
  } catch (const Error&) {  // a segment or a point: show the vertices
    for (int i = 0; i < n; ++i) o << P(0, i) << " " << P(1, i) << " " << P(2, i) << "\n\n";
  }
  v.data = o.str();
  return v;
}

std::string CaseJson(const paper::Case1& c, const PolytopeResult& r) {
  std::ostringstream o;
  o << "{\"f1_contact_on_link2_from_elbow\": " << Num(c.f1_s) << ", \"joint_angles\": " << apps::JsonArray(c.q)
    << ", \"contacts\": [";
  for (size_t i = 0; i < c.system.contacts.size(); ++i) {
    const Contact& k = c.system.contacts[i];
    o << (i ? ", " : "") << "{\"name\": " << apps::JsonString(k.name)
      << ", \"state\": " << apps::JsonString(ToString(k.state)) << ", \"position\": " << apps::JsonArray(k.position)
      << ", \"normal\": " << apps::JsonArray(k.normal) << "}";
  }
  o << "], \"tvmp\": " << apps::PolytopeJson(r) << "}";
  return o.str();
}

// What reproduce-paper computes: Case 1's two polytopes (JSON and hull views), Fig. 8's and
// Fig. 9's CSV tables, and the summary printed at the end.
struct Outputs {
  std::string case_json[2];
  View views[2];
  std::ostringstream summary, fig8, fig8vz, fig9a, fig9b, fig9avz, fig9bvz;
};

// Case 1 (Problem 1): TVMP with every contact an F-point (a) and with an S-point on F3 (b).
void Case1(const geometry::Hand& hand, Outputs* out) {
  PolytopeOptions po;
  for (int b = 0; b < 2; ++b) {
    const paper::Case1 c = paper::BuildCase1(hand, b == 1);
    const PolytopeResult r = ComputeTvmp(c.system, po);
    out->case_json[b] = CaseJson(c, r);
    out->views[b] = HullView(r);
    out->summary << "Case 1" << (b ? "b (S-point on F3, rotations held)" : "a (all F-points)") << ": "
                 << ToString(r.status) << ", affine dimension " << r.affine_dimension << ", " << r.vertices.size()
                 << " vertices, " << r.facets.size() << " facets, volume " << r.volume << ", relative volume "
                 << r.relative_volume;
    if (b == 1 && !r.vertices.empty()) {
      double vx_min = 1e300;
      for (const VectorXd& v : r.vertices) vx_min = std::min(vx_min, v[0]);
      out->summary << ", min v_x " << vx_min;
    }
    out->summary << "\n";
  }
}

// Case 2 (Problem 2), Fig. 8: TVMMP along the lift, N- and S-points on F2 and F4, with the RVDS
// pyramid and with +z only, from z = 0.1 m in 5 mm steps while every finger reaches.
void Fig8(const geometry::Hand& hand, MeasureWorkspace* ws, Outputs* out) {
  out->fig8 << "z,tvmmp_N,tvmmp_S\n";
  out->fig8vz << "z,tvmmp_N,tvmmp_S\n";
  Eigen::VectorXd q = paper::Case2StartPose();
  double z_last = 0.1;
  std::string stop;
  const int kSteps = 50;  // lift 0 .. 0.25 m
  for (int i = 0; i <= kSteps; ++i) {
    paper::Case2Options o;
    o.lift = 0.005 * i;
    double t[2][2];
    bool ok = true;
    for (int st = 0; st < 2 && ok; ++st) {
      o.side = st ? ContactState::kS : ContactState::kN;
      for (int pyr = 0; pyr < 2 && ok; ++pyr) {
        o.pyramid_rvds = pyr == 0;
        const paper::Case2 c = paper::BuildCase2(hand, o, q);
        if (!c.reachable) {
          ok = false;
          stop = c.reason;
          break;
        }
        t[st][pyr] = Tvmmp(c.system, ws);
        if (st == 1 && pyr == 1) q = c.q;
      }
    }
    if (!ok) break;
    z_last = 0.1 + o.lift;
    out->fig8 << Num(z_last) << "," << Num(t[0][0]) << "," << Num(t[1][0]) << "\n";
    out->fig8vz << Num(z_last) << "," << Num(t[0][1]) << "," << Num(t[1][1]) << "\n";
  }
  out->summary << "Fig. 8: lift from z = 0.1 to " << z_last << " m"
               << (stop.empty() ? "" : " (the next step is out of reach: " + stop + ")") << "\n";
}

// Fig. 9: TVMMP at the start against mu (mg = 2 N) and against mg (mu = 0.3), N-points.
void Fig9(const geometry::Hand& hand, MeasureWorkspace* ws, Outputs* out) {
  out->fig9a << "mu,tvmmp\n";
  out->fig9b << "mg,tvmmp\n";
  out->fig9avz << "mu,tvmmp\n";
  out->fig9bvz << "mg,tvmmp\n";
  for (int pyr = 0; pyr < 2; ++pyr) {
    paper::Case2Options o;
    o.pyramid_rvds = pyr == 0;
    o.mg = 2.0;
    for (double mu : {0.1, 0.2, 0.3, 0.4, 0.5}) {
      o.mu = mu;
      const paper::Case2 c = paper::BuildCase2(hand, o, paper::Case2StartPose());
      if (!c.reachable) throw Error("Case 2 start: " + c.reason);
      (pyr ? out->fig9avz : out->fig9a) << Num(mu) << "," << Num(Tvmmp(c.system, ws)) << "\n";
    }
    o.mu = 0.3;
    for (double mg : {0.0, 1.0, 2.0, 3.0}) {
      o.mg = mg;
      const paper::Case2 c = paper::BuildCase2(hand, o, paper::Case2StartPose());
      (pyr ? out->fig9bvz : out->fig9b) << Num(mg) << "," << Num(Tvmmp(c.system, ws)) << "\n";
    }
  }
}

// The gnuplot script of every figure (its hull data files are written beside it).
std::string PlotScript(const View views[2]) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 800,600 font ',11'\nset datafile separator ','\nset key top right\nset grid\n"
     << "set output 'fig8.png'\nset title 'Fig. 8: TVMMP along the lift (paper hand, RE 25 1:40)'\n"
     << "set xlabel 'z of the ball centre [m]'\nset ylabel 'TVMMP alpha [m/s]'\n"
     << "plot 'fig8.csv' using 1:2 with linespoints title 'N-points at F2, F4 (RVDS pyramid)', "
     << "'' using 1:3 with linespoints dt 2 title 'S-points at F2, F4 (RVDS pyramid)', "
     << "'fig8_vz.csv' using 1:2 with lines lw 2 title 'N, RVDS +z only', '' using 1:3 with lines dt 3 lw 2 title "
        "'S, RVDS +z only'\n"
     << "set output 'fig9a.png'\nset title 'Fig. 9a: TVMMP against mu (mg = 2 N, N-points)'\nset xlabel 'mu'\n"
     << "plot 'fig9a.csv' using 1:2 with linespoints title 'RVDS pyramid', 'fig9a_vz.csv' using 1:2 with "
        "linespoints title 'RVDS +z only'\n"
     << "set output 'fig9b.png'\nset title 'Fig. 9b: TVMMP against mg (mu = 0.3, N-points)'\nset xlabel 'mg [N]'\n"
     << "plot 'fig9b.csv' using 1:2 with linespoints title 'RVDS pyramid', 'fig9b_vz.csv' using 1:2 with "
        "linespoints title 'RVDS +z only'\n"
     << "set datafile separator whitespace\nunset key\nset view 60,30\n";
  for (int b = 0; b < 2; ++b) {
    const std::string name = b ? "case1b" : "case1a";
    gp << "set output '" << name << ".png'\nset title 'Case 1"
       << (b ? "b: TVMP with the S-point" : "a: TVMP, all F-points") << " (projected on its three widest twist axes)'\n"
       << "set xlabel '" << kAxisNames[views[b].axes[0]] << "'\nset ylabel '" << kAxisNames[views[b].axes[1]]
       << "'\nset zlabel '" << kAxisNames[views[b].axes[2]] << "' rotate parallel\n"
       << "splot '" << name
       << "_hull.dat' with polygons fs transparent solid 0.35 fc 'skyblue', '' with lines lc 'navy'\n";
  }
  return gp.str();
}

// Everything into a temporary folder inside out_dir, then moved into place: nothing partial on
// failure.
void WriteOutputs(const std::string& out_dir, const Outputs& r, bool plots) {
  {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir)) {
      throw Error("reproduce-paper: --out " + out_dir + ": cannot make it a folder (" +
                  (ec ? ec.message() : std::string("a file of that name exists")) + ")");
    }
  }
  const fs::path tmp = fs::path(out_dir) / (".reproduce-paper." + std::to_string(::getpid()));
  fs::create_directories(tmp);
  try {
    apps::WriteTextFile(tmp / "case1.json",
                        "{\"case1a\": " + r.case_json[0] + ",\n \"case1b\": " + r.case_json[1] +
                            ",\n \"paper\": {\"case1a_affine_dimension\": 4, \"case1a_relative_volume\": 84.2}}\n");
    apps::WriteTextFile(tmp / "fig8.csv", r.fig8.str());
    apps::WriteTextFile(tmp / "fig8_vz.csv", r.fig8vz.str());
    apps::WriteTextFile(tmp / "fig9a.csv", r.fig9a.str());
    apps::WriteTextFile(tmp / "fig9b.csv", r.fig9b.str());
    apps::WriteTextFile(tmp / "fig9a_vz.csv", r.fig9avz.str());
    apps::WriteTextFile(tmp / "fig9b_vz.csv", r.fig9bvz.str());
    if (plots) {
      for (int b = 0; b < 2; ++b)
        apps::WriteTextFile(tmp / (std::string(b ? "case1b" : "case1a") + "_hull.dat"), r.views[b].data);
      apps::RunGnuplot("reproduce-paper", tmp, PlotScript(r.views), "plots.gp", /*keep_script=*/true);
    }
    for (const auto& entry : fs::directory_iterator(tmp))
      fs::rename(entry.path(), fs::path(out_dir) / entry.path().filename());
    fs::remove_all(tmp);
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
}

int Run(const std::vector<std::string>& args) {
  std::string out_dir, hand_path = apps::DataDir(TVMMP_DATA_DIR) + "/configs/hands/paper_hand.yaml";
  bool plots = true, help = false;
  const auto pos = apps::ParseOptions(
      args, "reproduce-paper", kUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--out")
          out_dir = value();
        else if (a == "--hand")
          hand_path = value();
        else if (a == "--no-plots")
          plots = false;
        else
          return false;
        return true;
      },
      &help);
  if (help) return 0;
  if (!pos.empty()) throw Error("reproduce-paper: unexpected argument '" + pos[0] + "'");
  if (out_dir.empty()) throw Error("reproduce-paper: --out DIR is required");
  {
    std::error_code ec;
    if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
      throw Error("reproduce-paper: --out " + out_dir + ": not a folder (a file of that name exists)");
    }
  }
  if (plots) apps::RequireGnuplot("reproduce-paper (or use --no-plots)");
  const geometry::Hand hand = geometry::LoadHand(hand_path);
  if (hand.num_dofs() != 16 || hand.FindLink("f1_link2") < 0) {
    throw Error(hand_path + ": not the paper's hand (16 joints, links f1_link1..f4_link3)");
  }
  Outputs r;
  MeasureWorkspace ws;
  Case1(hand, &r);
  Fig8(hand, &ws, &r);
  Fig9(hand, &ws, &r);
  WriteOutputs(out_dir, r, plots);
  std::cout << r.summary.str() << "Fig. 8, 9 data and plots: " << out_dir << "\n";
  std::cout << "fig8.csv:\n"
            << r.fig8.str() << "fig9a.csv:\n"
            << r.fig9a.str() << "fig9b.csv:\n"
            << r.fig9b.str() << "fig9a_vz.csv:\n"
            << r.fig9avz.str() << "fig9b_vz.csv:\n"
            << r.fig9bvz.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tvmmp::apps::RunMain([&] { return Run(std::vector<std::string>(argv + 1, argv + argc)); });
}
