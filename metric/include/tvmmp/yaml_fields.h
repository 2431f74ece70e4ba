// Field readers for the project's YAML files (instances, hands, tasks): every failure is one
// tvmmp::Error line "<field>: <what is wrong>", the caller prefixes the file name. Internal to
// the project's loaders; needs yaml-cpp.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <string>

#include "tvmmp/error.h"
#include "tvmmp/metric/types.h"

namespace tvmmp::yaml {

/// Parses the YAML file at `path`; Error "<path>: cannot open the <what>" or "<path>: malformed
/// YAML at line N: ..." otherwise.
inline YAML::Node LoadFile(const std::string& path, const std::string& what) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(path + ": cannot open the " + what);
  } catch (const YAML::Exception& e) {
    throw Error(path + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

[[noreturn]] inline void Fail(const std::string& field, const std::string& what) {
  throw Error(field + ": " + what);
}

inline std::string Show(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  std::string s = e.c_str();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

inline void CheckKeys(const YAML::Node& map, const std::string& field, const std::set<std::string>& known) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(field.empty() ? key : field + "." + key, "unknown key (expected one of: " + list + ")");
    }
  }
}

inline double Number(const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) Fail(field, "expected a number, got " + Show(n));
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(field, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(field, "'" + n.Scalar() + "' is not a finite number");
  return v;
}

inline VectorXd Vector(const YAML::Node& n, const std::string& field, int size) {
  if (!n.IsSequence()) Fail(field, "expected a list of " + std::to_string(size) + " numbers, got " + Show(n));
  if (size >= 0 && static_cast<int>(n.size()) != size) {
    Fail(field, "expected " + std::to_string(size) + " numbers, got " + std::to_string(n.size()) +
                    " (" + Show(n) + ")");
  }
  VectorXd v(n.size());
  for (size_t i = 0; i < n.size(); ++i) v[i] = Number(n[i], field + "[" + std::to_string(i) + "]");
  return v;
}

}  // namespace tvmmp::yaml
