#include "tvmmp/metric/instance_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "tvmmp/error.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp {

namespace {

using yaml::Bool;
using yaml::CheckKeys;
using yaml::Fail;
using yaml::Integer;
using yaml::Key;
using yaml::Number;
using yaml::Show;
using yaml::String;
using yaml::Vector;

MatrixXd Matrix(const YAML::Node& n, const std::string& field, int rows, int cols, const std::string& shape) {
  if (!n.IsSequence() || static_cast<int>(n.size()) != rows) {
    Fail(field, "expected " + std::to_string(rows) + " rows (" + shape + "), got " +
                    (n.IsSequence() ? std::to_string(n.size()) + " rows" : Show(n)));
  }
  MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (!n[i].IsSequence() || static_cast<int>(n[i].size()) != cols) {
      Fail(f, "expected " + std::to_string(cols) + " numbers (" + shape + "), got " +
                  (n[i].IsSequence() ? std::to_string(n[i].size()) : Show(n[i])));
    }
    for (int j = 0; j < cols; ++j) m(i, j) = Number(n[i][j], f + "[" + std::to_string(j) + "]");
  }
  return m;
}

std::vector<VectorXd> VectorList(const YAML::Node& n, const std::string& field, int size) {
  std::vector<VectorXd> out;
  if (!n) return out;
  if (!n.IsSequence()) Fail(field, "expected a list of vectors, got " + Show(n));
  for (size_t k = 0; k < n.size(); ++k) out.push_back(Vector(n[k], field + "[" + std::to_string(k) + "]", size));
  return out;
}

OperatingRange::Polygon Polygon(const YAML::Node& n, const std::string& field) {
  if (!n.IsSequence()) Fail(field, "expected a list of [|tau|, |qdot|] vertices, got " + Show(n));
  OperatingRange::Polygon p;
  for (size_t i = 0; i < n.size(); ++i) {
    const VectorXd v = Vector(n[i], field + "[" + std::to_string(i) + "]", 2);
    p.emplace_back(v[0], v[1]);
  }
  return p;
}

OperatingRange Range(const YAML::Node& n, const std::string& field) {
  if (!n.IsMap()) Fail(field, "expected {vertices: [...]} or {quadrants: {pp, pm, mp, mm}}");
  CheckKeys(n, field, {"vertices", "quadrants"});
  if (n["vertices"] && n["quadrants"]) Fail(field, "give either vertices or quadrants, not both");
  try {
    if (n["vertices"]) return OperatingRange::Uniform(Polygon(n["vertices"], field + ".vertices"));
    if (!n["quadrants"]) Fail(field, "missing vertices (or quadrants)");
    const YAML::Node q = n["quadrants"];
    if (!q.IsMap()) Fail(field + ".quadrants", "expected a map with pp, pm, mp, mm");
    CheckKeys(q, field + ".quadrants", {"pp", "pm", "mp", "mm"});
    std::array<OperatingRange::Polygon, 4> polys;
    const char* names[4] = {"pp", "pm", "mp", "mm"};
    for (int k = 0; k < 4; ++k) {
      if (!q[names[k]]) Fail(field + ".quadrants." + names[k], "missing (all four quadrants are needed)");
      polys[k] = Polygon(q[names[k]], field + ".quadrants." + names[k]);
    }
    return OperatingRange::PerQuadrant(polys);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(field, 0) == 0) throw;
    Fail(field, what);
  }
}

GraspSystem Parse(const YAML::Node& root) {
  if (!root.IsMap()) Fail("(top level)", "expected a map with format, dimension, joints, contacts, ...");
  CheckKeys(root, "",
            {"format", "dimension", "object_origin", "friction_cone_sides", "friction_cone", "operating_ranges",
             "joints", "contacts", "refs", "rvds", "rvds_cone"});
  for (const char* key : {"format", "dimension", "object_origin", "operating_ranges", "joints", "contacts", "refs"}) {
    if (!root[key]) Fail(key, "missing");
  }
  const std::string format = root["format"].IsScalar() ? root["format"].Scalar() : Show(root["format"]);
  if (format != "tvmmp-instance/1") Fail("format", "expected 'tvmmp-instance/1', got '" + format + "'");

  GraspSystem s;
  s.dimension = static_cast<int>(Integer(root["dimension"], "dimension", 2, 3));
  const int d = s.dimension, D = s.twist_dim();
  s.object_origin = Vector(root["object_origin"], "object_origin", d);
  if (root["friction_cone_sides"]) {
    s.friction_cone_sides =
        static_cast<int>(Integer(root["friction_cone_sides"], "friction_cone_sides", 3, kMaxFrictionConeSides));
  }
  if (root["friction_cone"]) {
    const std::string c = String(root["friction_cone"], "friction_cone");
    if (c == "circumscribed") {
      s.friction_cone = FrictionCone::kCircumscribed;
    } else if (c == "inscribed") {
      s.friction_cone = FrictionCone::kInscribed;
    } else {
      Fail("friction_cone", "expected circumscribed or inscribed, got '" + c + "'");
    }
  }

  const YAML::Node ranges = root["operating_ranges"];
  if (!ranges.IsMap() || ranges.size() == 0) Fail("operating_ranges", "expected a map of named ranges");
  std::map<std::string, int> range_index;
  for (const auto& kv : ranges) {
    const std::string name = Key(kv.first, "operating_ranges");
    range_index[name] = static_cast<int>(s.ranges.size());
    s.range_names.push_back(name);
    s.ranges.push_back(Range(kv.second, "operating_ranges." + name));
  }

  const YAML::Node joints = root["joints"];
  if (!joints.IsSequence()) Fail("joints", "expected a list of {name, range, gravity_torque}");
  for (size_t j = 0; j < joints.size(); ++j) {
    const std::string field = "joints[" + std::to_string(j) + "]";
    const YAML::Node n = joints[j];
    if (!n.IsMap()) Fail(field, "expected {name, range, gravity_torque}, got " + Show(n));
    CheckKeys(n, field, {"name", "range", "gravity_torque"});
    Joint jt;
    if (!n["name"]) Fail(field + ".name", "missing");
    jt.name = String(n["name"], field + ".name");
    if (!n["range"]) Fail(field + ".range", "missing");
    const std::string range = String(n["range"], field + ".range");
    auto it = range_index.find(range);
    if (it == range_index.end()) {
      std::string list;
      for (const auto& r : range_index) list += (list.empty() ? "" : ", ") + r.first;
      Fail(field + ".range", "unknown operating range '" + range + "' (defined: " + list + ")");
    }
    jt.range = it->second;
    if (n["gravity_torque"]) jt.gravity_torque = Number(n["gravity_torque"], field + ".gravity_torque");
    s.joints.push_back(jt);
  }
  const int M = s.num_joints();

  const YAML::Node contacts = root["contacts"];
  if (!contacts.IsSequence()) Fail("contacts", "expected a list of contacts");
  for (size_t i = 0; i < contacts.size(); ++i) {
    const YAML::Node n = contacts[i];
    std::string field = "contacts[" + std::to_string(i) + "]";
    if (!n.IsMap()) Fail(field, "expected a map, got " + Show(n));
    if (n["name"]) field += " (" + Show(n["name"]) + ")";
    CheckKeys(n, field, {"name", "position", "normal", "state", "mu", "jacobian", "tangents", "slip", "environment"});
    Contact c;
    if (!n["name"]) Fail(field + ".name", "missing");
    c.name = String(n["name"], field + ".name");
    for (const char* key : {"position", "normal", "state"}) {
      if (!n[key]) Fail(field + "." + key, "missing");
    }
    c.position = Vector(n["position"], field + ".position", d);
    c.normal = Vector(n["normal"], field + ".normal", d);
    const std::string state = String(n["state"], field + ".state");
    try {
      c.state = ParseContactState(state);
    } catch (const Error& e) {
      Fail(field + ".state", e.what());
    }
    if (n["environment"]) {
      c.environment = Bool(n["environment"], field + ".environment");
    }
    const bool needs_mu = c.state == ContactState::kF || c.state == ContactState::kS;
    if (n["mu"]) {
      c.mu = Number(n["mu"], field + ".mu");
    } else if (needs_mu) {
      Fail(field + ".mu",
           std::string("missing: a contact in state ") + ToString(c.state) + " needs a friction coefficient");
    }
    if (c.environment) {
      if (n["jacobian"]) Fail(field + ".jacobian", "an environment contact has no jacobian");
    } else {
      if (!n["jacobian"]) Fail(field + ".jacobian", "missing (or set environment: true)");
      c.jacobian = Matrix(n["jacobian"], field + ".jacobian", d, M,
                          std::to_string(d) + " rows of " + std::to_string(M) + " joints");
    }
    if (n["tangents"]) {
      c.tangents = Matrix(n["tangents"], field + ".tangents", d - 1, d,
                          std::to_string(d - 1) + " rows of " + std::to_string(d) + " numbers");
    }
    if (n["slip"]) c.slip = Vector(n["slip"], field + ".slip", d);
    s.contacts.push_back(c);
  }

  s.refs = VectorList(root["refs"], "refs", D);
  s.rvds = VectorList(root["rvds"], "rvds", D);
  s.rvds_cone = VectorList(root["rvds_cone"], "rvds_cone", D);
  s.Finalize();
  return s;
}

// Names as double-quoted YAML scalars, so any name reads back as itself.
std::string Quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string Row(const VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

std::string Rows(const MatrixXd& m) {
  std::string s = "[";
  for (int i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + Row(m.row(i).transpose());
  return s + "]";
}

std::string PolygonText(const OperatingRange::Polygon& p) {
  std::string s = "[";
  for (size_t i = 0; i < p.size(); ++i) s += (i ? ", " : "") + Row(p[i]);
  return s + "]";
}

}  // namespace

GraspSystem ParseInstance(const std::string& text, const std::string& source) {
  try {
    return Parse(yaml::Parse(text));
  } catch (const YAML::Exception& e) {
    throw Error(source + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
}

GraspSystem LoadInstance(const std::string& path) {
  yaml::RequireRegularFile(path, "instance file");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the instance file (missing or unreadable)");
  std::stringstream buf;
  buf << in.rdbuf();
  return ParseInstance(buf.str(), path);
}

std::string FormatInstance(const GraspSystem& s) {
  std::ostringstream o;
  o << "format: tvmmp-instance/1\n";
  o << "dimension: " << s.dimension << "\n";
  o << "object_origin: " << Row(s.object_origin) << "\n";
  o << "friction_cone_sides: " << s.friction_cone_sides << "\n";
  o << "friction_cone: " << ToString(s.friction_cone) << "\n";
  o << "operating_ranges:\n";
  for (size_t r = 0; r < s.ranges.size(); ++r) {
    const OperatingRange& range = s.ranges[r];
    o << "  " << Quote(s.range_names[r]) << ":\n";
    if (range.uniform()) {
      o << "    vertices: " << PolygonText(range.polygon(Quadrant::kPP)) << "\n";
    } else {
      o << "    quadrants:\n";
      for (int q = 0; q < 4; ++q) {
        o << "      " << ToString(static_cast<Quadrant>(q)) << ": "
          << PolygonText(range.polygon(static_cast<Quadrant>(q))) << "\n";
      }
    }
  }
  o << "joints:\n";
  for (const Joint& j : s.joints) {
    o << "  - {name: " << Quote(j.name) << ", range: " << Quote(s.range_names[j.range])
      << ", gravity_torque: " << Num(j.gravity_torque) << "}\n";
  }
  o << "contacts:\n";
  for (const Contact& c : s.contacts) {
    o << "  - name: " << Quote(c.name) << "\n";
    o << "    state: " << ToString(c.state) << "\n";
    o << "    position: " << Row(c.position) << "\n";
    o << "    normal: " << Row(c.normal) << "\n";
    if (c.state == ContactState::kF || c.state == ContactState::kS) o << "    mu: " << Num(c.mu) << "\n";
    if (c.environment) {
      o << "    environment: true\n";
    } else {
      o << "    jacobian: " << Rows(c.jacobian) << "\n";
    }
    if (c.tangents.size() > 0) o << "    tangents: " << Rows(c.tangents) << "\n";
    if (c.state == ContactState::kS) o << "    slip: " << Row(c.slip) << "\n";
  }
  auto list = [&](const char* key, const std::vector<VectorXd>& v) {
    if (v.empty()) return;
    o << key << ":\n";
    for (const VectorXd& x : v) o << "  - " << Row(x) << "\n";
  };
  list("refs", s.refs);
  list("rvds", s.rvds);
  list("rvds_cone", s.rvds_cone);
  return o.str();
}

void SaveInstance(const GraspSystem& system, const std::string& path) {
  const std::string text = FormatInstance(system);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error(path + ": cannot write the instance file");
    out << text;
    if (!out.flush()) throw Error(path + ": cannot write the instance file");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write the instance file");
  }
}

}  // namespace tvmmp
