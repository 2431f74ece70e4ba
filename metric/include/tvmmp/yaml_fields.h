// Field readers for the project's YAML files (instances, hands, tasks): every failure is one
// tvmmp::Error line "<field>: <what is wrong>", the caller prefixes the file name. Internal to
// the project's loaders; needs yaml-cpp.
#pragma once

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tvmmp/error.h"
#include "tvmmp/metric/types.h"
#include "tvmmp/utf8.h"

namespace tvmmp::yaml {

/// Error "line N: key 'k' repeated (first at line M)" for a map with a key twice, anywhere in
/// `n` (yaml-cpp keeps one of them silently; other parsers keep the other).
inline void CheckUniqueKeys(const YAML::Node& n) {
  if (n.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
      const int line = kv.first.Mark().line + 1;
      if (kv.first.IsScalar()) {
        const auto [it, fresh] = seen.emplace(key, line);
        if (!fresh) {
          throw Error("line " + std::to_string(line) + ": key '" + key + "' repeated (first at line " +
                      std::to_string(it->second) + ")");
        }
      }
      CheckUniqueKeys(kv.second);
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n) CheckUniqueKeys(e);
  }
}

/// The most nodes that aliases may add to a file when expanded: far above any hand, task or
/// instance the project reads (the largest shipped file has about 3,000 nodes), far below what a
/// "billion laughs" file of a few hundred bytes expands to.
inline constexpr unsigned long long kMaxAliasExpansion = 1000000;

/// Counts the nodes of a YAML stream with every alias expanded, from the parser's events (no
/// node is built), and throws at the first alias that takes the count of nodes added by aliases
/// past kMaxAliasExpansion. yaml-cpp shares an aliased node rather than copying it, but every
/// walk over the tree (the repeated-key check, the typed readers) visits it once per use.
class AliasExpansionCounter : public YAML::EventHandler {
 public:
  explicit AliasExpansionCounter(const std::string& text) : text_(text) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t anchor) override { Leaf(anchor); }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    Leaf(anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const unsigned long long size = anchor < sizes_.size() ? sizes_[anchor] : 1;
    added_ += size;
    count_ += size;
    if (added_ > kMaxAliasExpansion) {
      throw Error("line " + std::to_string(mark.line + 1) + ": alias '" + AliasAt(mark.pos) +
                  "' expands the file past " + std::to_string(kMaxAliasExpansion) +
                  " nodes (an alias bomb?); write the values out or use fewer aliases");
    }
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Open(anchor);
  }
  void OnSequenceEnd() override { Close(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    Open(anchor);
  }
  void OnMapEnd() override { Close(); }

 private:
  void Record(YAML::anchor_t anchor, unsigned long long size) {
    if (anchor == YAML::NullAnchor) return;
    if (sizes_.size() <= anchor) sizes_.resize(anchor + 1, 1);
    sizes_[anchor] = size;
  }
  void Leaf(YAML::anchor_t anchor) {
    ++count_;
    Record(anchor, 1);
  }
  void Open(YAML::anchor_t anchor) {
    open_.push_back({count_, anchor});
    ++count_;
  }
  void Close() {
    if (open_.empty()) return;
    Record(open_.back().anchor, count_ - open_.back().start);
    open_.pop_back();
  }
  /// "*name" as written at byte `pos` of the text (the alias token), or "*" if it is not there.
  std::string AliasAt(int pos) const {
    std::string name = "*";
    for (std::size_t i = pos >= 0 ? static_cast<std::size_t>(pos) + 1 : text_.size();
         i < text_.size() && name.size() < 40; ++i) {
      const char c = text_[i];
      if (c == ' ' || c == ',' || c == ']' || c == '}' || c == '\n' || c == '\r' || c == '\t') break;
      name += c;
    }
    return name;
  }

  struct OpenCollection {
    unsigned long long start;
    YAML::anchor_t anchor;
  };
  const std::string& text_;
  std::vector<unsigned long long> sizes_;
  std::vector<OpenCollection> open_;
  unsigned long long count_ = 0;
  unsigned long long added_ = 0;
};

/// Parses YAML text: Error "line N: ..." for bytes that are not UTF-8, a tab in an
/// indentation, aliases that expand past kMaxAliasExpansion nodes, a repeated key or malformed
/// YAML.
inline YAML::Node Parse(const std::string& text) {
  if (const std::string bad = utf8::Describe(text); !bad.empty()) throw Error(bad + " (YAML files are UTF-8 text)");
  int line = 1;
  bool indent = true;
  for (const char c : text) {
    if (c == '\n') {
      ++line;
      indent = true;
    } else if (indent && c == '\t') {
      throw Error("line " + std::to_string(line) + ": a tab in the indentation (YAML indents with spaces)");
    } else if (c != ' ') {
      indent = false;
    }
  }
  YAML::Node n;
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    AliasExpansionCounter counter(text);
    while (parser.HandleNextDocument(counter)) {
    }
    n = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw Error("line " + std::to_string(e.mark.line + 1) + ": lists or maps nested more than " +
                std::to_string(e.depth()) + " deep (yaml-cpp's limit; the project's files nest a few levels)");
  } catch (const YAML::Exception& e) {
    throw Error("malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  CheckUniqueKeys(n);
  return n;
}

/// Error "<path>: cannot open the <what> (...)" unless `path` names a regular file (through any
/// symlinks): missing, a symlink loop, a folder, a FIFO or a device are refused before reading.
inline void RequireRegularFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(path + ": cannot open the " + what + " (" + ec.message() + ")");
  if (!std::filesystem::exists(st)) throw Error(path + ": cannot open the " + what + " (no such file)");
  if (!std::filesystem::is_regular_file(st))
    throw Error(path + ": not a regular file (the " + what + " must be a file)");
}

/// The text of the regular file at `path` (RequireRegularFile's errors, or "<path>: cannot open
/// the <what>").
inline std::string ReadText(const std::string& path, const std::string& what) {
  RequireRegularFile(path, what);
  std::ifstream f(path, std::ios::binary);
  std::stringstream text;
  text << f.rdbuf();
  if (!f) throw Error(path + ": cannot open the " + what);
  return text.str();
}

/// Parses the YAML file at `path`; Error "<path>: cannot open the <what>", "<path>: not a
/// regular file", "<path>: malformed YAML at line N: ...", or Parse()'s otherwise.
inline YAML::Node LoadFile(const std::string& path, const std::string& what) {
  const std::string text = ReadText(path, what);
  try {
    return Parse(text);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

/// Parses the JSON file at `path` as LoadFile does YAML (JSON is YAML's flow style). Tabs are
/// JSON whitespace (a raw tab inside a JSON string is invalid JSON), so they become spaces first:
/// a result pretty-printed with tabs reads like one printed with spaces.
inline YAML::Node LoadJsonFile(const std::string& path, const std::string& what) {
  std::string text = ReadText(path, what);
  for (char& c : text) {
    if (c == '\t') c = ' ';
  }
  try {
    return Parse(text);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

[[noreturn]] inline void Fail(const std::string& field, const std::string& what) { throw Error(field + ": " + what); }

inline std::string Show(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  std::string s = e.c_str();
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

/// A map key: Error "<field>: a key must be a plain name, got ..." for a list or map as a key.
inline std::string Key(const YAML::Node& key, const std::string& field) {
  if (!key.IsScalar()) Fail(field, "a key must be a plain name, got " + Show(key));
  return key.Scalar();
}

/// A text value (a name, a path): Error "<field>: expected a text value, got ..." for a list, a
/// map or a missing value.
inline std::string String(const YAML::Node& n, const std::string& field) {
  if (!n.IsDefined() || !n.IsScalar())
    Fail(field, "expected a text value, got " + (n.IsDefined() ? Show(n) : std::string("nothing")));
  return n.Scalar();
}

/// true or false (also yes/no, on/off as YAML 1.1 has them): Error "<field>: expected true or
/// false, got ...".
inline bool Bool(const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) Fail(field, "expected true or false, got " + Show(n));
  bool v = false;
  if (!YAML::convert<bool>::decode(n, v)) Fail(field, "expected true or false, got '" + n.Scalar() + "'");
  return v;
}

/// One line for a yaml-cpp exception that escaped the typed readers: "line N, column C:
/// unexpected YAML structure (...)".
inline std::string Describe(const YAML::Exception& e) {
  const std::string at = e.mark.is_null() ? std::string()
                                          : "line " + std::to_string(e.mark.line + 1) + ", column " +
                                                std::to_string(e.mark.column + 1) + ": ";
  std::string msg = e.msg;
  for (char& c : msg) {
    if (c == '\n') c = ' ';
  }
  return at + "unexpected YAML structure (" + msg + ")";
}

/// Error "<field>: expected a map ..." unless `map` is one, then "<field>.<key>: unknown key"
/// for a key not in `known`.
inline void CheckKeys(const YAML::Node& map, const std::string& field, const std::set<std::string>& known) {
  if (!map.IsMap()) {
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    Fail(field.empty() ? "(top level)" : field,
         "expected a map with keys among " + list + ", got " + (map.IsDefined() ? Show(map) : std::string("nothing")));
  }
  for (const auto& kv : map) {
    const std::string key = Key(kv.first, field.empty() ? "key" : field);
    if (!known.count(key)) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(field.empty() ? key : field + "." + key, "unknown key (expected one of: " + list + ")");
    }
  }
}

inline double Number(const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) Fail(field, "expected a number, got " + Show(n));
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) Fail(field, "expected a number, got '" + n.Scalar() + "'");
  if (!std::isfinite(v)) Fail(field, "'" + n.Scalar() + "' is not a finite number");
  if (std::fpclassify(v) == FP_SUBNORMAL)
    Fail(field, "'" + n.Scalar() + "' is subnormal (below 2.2e-308 in magnitude); write 0");
  return v;
}

/// A whole number in [lo, hi]: Error "<field>: expected a whole number in lo..hi, got ...".
inline long long Integer(const YAML::Node& n, const std::string& field, long long lo, long long hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  if (!n.IsScalar()) Fail(field, "expected a whole number in " + range + ", got " + Show(n));
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v) || v != std::floor(v) || v < static_cast<double>(lo) ||
      v > static_cast<double>(hi)) {
    Fail(field, "expected a whole number in " + range + ", got '" + n.Scalar() + "'");
  }
  return static_cast<long long>(v);
}

inline VectorXd Vector(const YAML::Node& n, const std::string& field, int size) {
  if (!n.IsSequence()) Fail(field, "expected a list of " + std::to_string(size) + " numbers, got " + Show(n));
  if (size >= 0 && static_cast<int>(n.size()) != size) {
    Fail(field,
         "expected " + std::to_string(size) + " numbers, got " + std::to_string(n.size()) + " (" + Show(n) + ")");
  }
  VectorXd v(n.size());
  for (size_t i = 0; i < n.size(); ++i) v[i] = Number(n[i], field + "[" + std::to_string(i) + "]");
  return v;
}

}  // namespace tvmmp::yaml
