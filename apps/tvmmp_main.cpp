// tvmmp: the metric's command-line front end.
//   tvmmp measure [--robust] [--json] FILE...   TVMMP (Problem 2) of instance files
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "json_writer.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"

namespace {

using namespace tvmmp;
using apps::JsonArray;
using apps::JsonNumber;
using apps::JsonString;

const char* kUsage =
    "usage: tvmmp measure [--robust] [--json] FILE...\n"
    "\n"
    "  measure   TVMMP (the joint torque-velocity pair based manipulability measure\n"
    "            parameter, Watanabe IROS 2008, Problem 2) of each instance file\n"
    "            (format: tvmmp-instance/1, SI units).\n"
    "  --robust  one shared joint motion for every REFS vertex\n"
    "  --json    one JSON object per file per line instead of a table\n"
    "\n"
    "Exit status: 0 when every file was evaluated (whatever its status), 2 on invalid input\n"
    "(one line on stderr, nothing on stdout), 1 on an internal error.\n";

std::string MeasureJson(const MeasureResult& r) {
  std::ostringstream o;
  o << "{\"status\": " << JsonString(ToString(r.status));
  o << ", \"tvmmp\": " << JsonNumber(r.tvmmp);
  o << ", \"binding\": ";
  if (r.binding_rvds >= 0) {
    o << "{";
    if (!r.robust) o << "\"refs\": " << r.binding_refs << ", ";
    o << "\"rvds\": " << r.binding_rvds << "}";
  } else {
    o << "null";
  }
  o << ", \"pairs\": [";
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    const PairResult& p = r.pairs[i];
    o << (i ? ", " : "") << "{";
    if (!r.robust) o << "\"refs\": " << p.refs << ", ";
    o << "\"rvds\": " << p.rvds << ", \"status\": " << JsonString(ToString(p.status))
      << ", \"alpha\": " << JsonNumber(p.alpha) << "}";
  }
  o << "], \"distribution\": [";
  for (size_t l = 0; l < r.distribution.size(); ++l) {
    o << (l ? ", " : "") << JsonArray(r.distribution[l]);
  }
  o << "]";
  o << ", \"failed_refs\": " << (r.failed_refs >= 0 ? std::to_string(r.failed_refs) : "null");
  o << ", \"reason\": " << (r.reason.empty() ? "null" : JsonString(r.reason));
  o << ", \"lp_count\": " << r.lp_count << "}";
  return o.str();
}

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
    std::snprintf(buf, sizeof(buf), "    %5s %5d  %-10s  %s\n",
                  r.robust ? "all" : std::to_string(p.refs).c_str(), p.rvds, ToString(p.status),
                  Fixed(p.alpha).c_str());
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
  bool json = false;
  std::vector<std::string> files;
  for (const std::string& a : args) {
    if (a == "--robust") {
      options.robust = true;
    } else if (a == "--json") {
      json = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      throw Error("tvmmp measure: unknown option '" + a + "' (see tvmmp --help)");
    } else {
      files.push_back(a);
    }
  }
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

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty() || args[0] == "-h" || args[0] == "--help") {
      std::cout << kUsage;
      return args.empty() ? 2 : 0;
    }
    const std::string command = args[0];
    args.erase(args.begin());
    if (command == "measure") return Measure(args);
    throw Error("tvmmp: unknown command '" + command + "' (expected measure; see tvmmp --help)");
  } catch (const tvmmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
}
