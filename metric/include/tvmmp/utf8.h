// UTF-8 validation for the text the project reads (YAML, URDF) and writes (JSON).
#pragma once

#include <cstddef>
#include <string>

namespace tvmmp::utf8 {

// The length of the valid UTF-8 sequence starting at s[i] (1-4), or 0 when it is not one
// (a stray continuation byte, a truncated, overlong or surrogate sequence, or beyond U+10FFFF).
inline size_t SequenceLength(const std::string& s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t n;
  unsigned cp;
  if ((c & 0xE0) == 0xC0) {
    n = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  static constexpr unsigned kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

/// The offset of the first byte of `s` that does not start a valid UTF-8 sequence, or
/// std::string::npos when all of `s` is valid UTF-8.
inline size_t FirstInvalid(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = SequenceLength(s, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string::npos;
}

/// "" when `s` is valid UTF-8; otherwise "line L: byte 0xNN at column C is not UTF-8", for
/// an error message (lines and columns from 1, columns in bytes).
inline std::string Describe(const std::string& s) {
  const size_t bad = FirstInvalid(s);
  if (bad == std::string::npos) return "";
  size_t line = 1, line_start = 0;
  for (size_t i = 0; i < bad; ++i) {
    if (s[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  static const char* kHex = "0123456789abcdef";
  const unsigned char c = static_cast<unsigned char>(s[bad]);
  return "line " + std::to_string(line) + ": byte 0x" + kHex[c >> 4] + kHex[c & 15] + " at column " +
         std::to_string(bad - line_start + 1) + " is not UTF-8";
}

}  // namespace tvmmp::utf8
