// Internal to tvmmp::geometry: a bound on XML nesting before recursive parsers see the file.
#pragma once

#include <algorithm>
#include <string>

namespace tvmmp::geometry {

// The deepest element nesting of XML text (comments, CDATA, declarations and quoted attribute
// values skipped), or -1 when a tag is not closed. tinyxml and assimp parse recursively: a file nested
// deeper than any real robot is refused before it reaches the parser (URDF, COLLADA).
inline int XmlDepth(const std::string& s) {
  int depth = 0, deepest = 0;
  const auto skip_to = [&](size_t from, const char* end) {
    const size_t k = s.find(end, from);
    return k == std::string::npos ? k : k + std::char_traits<char>::length(end);
  };
  for (size_t i = s.find('<'); i != std::string::npos; i = i < s.size() ? s.find('<', i) : std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) {
      i = skip_to(i + 4, "-->");
    } else if (s.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_to(i + 9, "]]>");
    } else if (s.compare(i, 2, "<?") == 0) {
      i = skip_to(i + 2, "?>");
    } else if (s.compare(i, 2, "<!") == 0 || s.compare(i, 2, "</") == 0) {
      if (s[i + 1] == '/') --depth;
      i = skip_to(i + 2, ">");
    } else {
      size_t k = i + 1;
      char quote = 0;
      for (; k < s.size() && (quote || s[k] != '>'); ++k) {
        if (quote && s[k] == quote) {
          quote = 0;
        } else if (!quote && (s[k] == '"' || s[k] == '\'')) {
          quote = s[k];
        }
      }
      if (k >= s.size()) return -1;
      if (s[k - 1] != '/') deepest = std::max(deepest, ++depth);
      i = k + 1;
    }
    if (i == std::string::npos) return -1;
  }
  return deepest;
}

}  // namespace tvmmp::geometry
