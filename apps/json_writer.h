// Minimal JSON emission for the command-line tools (numbers with 17 significant digits so other
// implementations can be compared number by number; non-finite numbers become null).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <string>

#include "tvmmp/utf8.h"

namespace tvmmp::apps {

inline std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

/// A JSON string: escaped, and valid UTF-8 whatever the input (an invalid byte, e.g. from a file
/// name in another encoding, becomes U+FFFD).
inline std::string JsonString(const std::string& s) {
  std::string o = "\"";
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (static_cast<unsigned char>(c) >= 0x80) {
      const size_t n = utf8::SequenceLength(s, i);
      if (n == 0) {
        o += "\\ufffd";
      } else {
        o.append(s, i, n);
        i += n - 1;
      }
      continue;
    }
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

template <typename Derived>
std::string JsonArray(const Eigen::MatrixBase<Derived>& v) {
  std::string o = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) o += (i ? ", " : "") + JsonNumber(v(i));
  return o + "]";
}

}  // namespace tvmmp::apps
