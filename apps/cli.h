// Shared by the command-line tools: one error convention (bad input: exit 2 and one line on
// stderr, nothing on stdout; internal error: exit 1) and one option loop.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "tvmmp/error.h"

namespace tvmmp::apps {

/// Runs `body`, turning tvmmp::Error into exit 2 and any other exception into exit 1.
template <typename Body>
int RunMain(Body&& body) {
  try {
    return body();
  } catch (const tvmmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
}

/// Reads `args`: "-h"/"--help" prints `usage` and sets *help; an option the handler accepts
/// may take its value through the `value` callback; an unknown option is an Error naming
/// `tool`; everything else is returned as a positional argument.
using OptionHandler = std::function<bool(const std::string& option, const std::function<std::string()>& value)>;
inline std::vector<std::string> ParseOptions(const std::vector<std::string>& args, const std::string& tool,
                                             const char* usage, const OptionHandler& handler, bool* help) {
  std::vector<std::string> positional;
  *help = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const std::function<std::string()> value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw Error(tool + ": " + a + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << usage;
      *help = true;
      return positional;
    }
    if (handler(a, value)) continue;
    if (!a.empty() && a[0] == '-') {
      throw Error(tool + ": unknown option '" + a + "' (see " + tool.substr(0, tool.find(' ')) + " --help)");
    }
    positional.push_back(a);
  }
  return positional;
}

/// Where an output path writes. An existing symlink is followed to its final target (the link
/// stays a link); a character device, FIFO or socket (`/dev/null`, `/dev/stdout`, a pipe) is
/// written straight through, never replaced; anything else gets a temporary file beside it and
/// an atomic rename.
struct OutputTarget {
  std::filesystem::path path;  ///< the file written (the symlink's target)
  bool direct = false;         ///< a device or pipe: write into it, no temporary file
};

inline OutputTarget ResolveOutput(const std::string& target) {
  namespace fs = std::filesystem;
  OutputTarget t;
  t.path = target;
  std::error_code ec;
  // A device or pipe, also through links (/dev/stdout -> /proc/self/fd/1 -> pipe:[...]): written
  // through the path as given.
  const fs::file_status through = fs::status(t.path, ec);
  if (fs::is_character_file(through) || fs::is_fifo(through) || fs::is_socket(through) || fs::is_block_file(through)) {
    t.direct = true;
    return t;
  }
  for (int hops = 0; fs::is_symlink(fs::symlink_status(t.path, ec)); ++hops) {
    if (hops == 40) throw Error(target + ": too many levels of symbolic links");
    const fs::path next = fs::read_symlink(t.path, ec);
    if (ec) throw Error(target + ": cannot read the symbolic link: " + ec.message());
    t.path = next.is_absolute() ? next : t.path.parent_path() / next;
  }
  if (fs::is_directory(fs::status(t.path, ec))) throw Error(target + ": is a directory, not a file to write");
  // The folder must exist and be writable: the temporary file beside the target goes there.
  const fs::path dir = t.path.parent_path().empty() ? fs::path(".") : t.path.parent_path();
  if (!fs::is_directory(fs::status(dir, ec))) throw Error(target + ": the folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw Error(target + ": the folder " + dir.string() + " is not writable");
  return t;
}

/// Error when an output (option, path) is the same file as an input or as another output: by
/// identity (device and inode, so another spelling, a hard link or a symlink is caught too),
/// for outputs that exist; by their resolved paths otherwise. Devices and pipes may repeat.
inline void RefuseOverlaps(const std::string& tool, const std::vector<std::pair<std::string, std::string>>& outputs,
                           const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].second.empty() || outputs[i].second == "-") continue;
    const OutputTarget t = ResolveOutput(outputs[i].second);
    if (t.direct) continue;
    for (const std::string& in : inputs) {
      if (!in.empty() && fs::exists(t.path, ec) && fs::equivalent(t.path, in, ec)) {
        throw Error(tool + ": " + outputs[i].first + " " + outputs[i].second + " is the input file " + in +
                    "; refusing to overwrite an input");
      }
    }
    for (size_t j = 0; j < i; ++j) {
      if (outputs[j].second.empty() || outputs[j].second == "-") continue;
      const OutputTarget u = ResolveOutput(outputs[j].second);
      const bool same =
          fs::exists(t.path, ec) && fs::exists(u.path, ec)
              ? fs::equivalent(t.path, u.path, ec)
              : fs::weakly_canonical(fs::absolute(t.path), ec) == fs::weakly_canonical(fs::absolute(u.path), ec);
      if (same) {
        throw Error(tool + ": " + outputs[j].first + " and " + outputs[i].first + " name the same file (" +
                    outputs[i].second + "); give each output its own path");
      }
    }
  }
}

/// Output files that appear together or not at all: each is written to a temporary path beside
/// its target (same extension), and Commit() renames them all; whatever was not committed is
/// removed when this goes out of scope.
class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles() {
    for (const auto& f : files_) {
      std::error_code ec;
      std::filesystem::remove_all(f.first, ec);
    }
  }
  /// Files that must never be written (the run's inputs).
  void Protect(const std::string& input) { inputs_.push_back(input); }
  /// A path to write `target` to: a temporary file beside it (beside a symlink's final target),
  /// or the target itself for a device or pipe (ResolveOutput). Error when the target is a
  /// protected input or was staged already.
  std::string Stage(const std::string& target) {
    staged_.emplace_back("output", target);
    RefuseOverlaps("output", staged_, inputs_);
    const OutputTarget out = ResolveOutput(target);
    const std::filesystem::path& t = out.path;
    // A device or pipe is written into at Commit(), from a temporary file elsewhere (the
    // writers may rename their own temporary files, which must never replace a device).
    const std::filesystem::path dir = out.direct ? std::filesystem::temp_directory_path() : t.parent_path();
    const std::filesystem::path tmp = dir / ("." + t.filename().string() + ".part" + std::to_string(::getpid()) + "_" +
                                             std::to_string(files_.size()) + t.extension().string());
    files_.emplace_back(tmp.string(), t.string());
    direct_.push_back(out.direct);
    return tmp.string();
  }
  /// Moves every staged file into place, each flushed to the disk first.
  void Commit() {
    for (size_t i = 0; i < files_.size(); ++i) {
      const auto& f = files_[i];
      if (direct_[i]) {
        std::ifstream in(f.first, std::ios::binary);
        std::ofstream dev(f.second, std::ios::binary);
        dev << in.rdbuf();
        if (!dev.flush()) throw Error(f.second + ": cannot write");
        continue;
      }
      const int fd = ::open(f.first.c_str(), O_RDONLY);
      if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
      }
      std::error_code ec;
      std::filesystem::rename(f.first, f.second, ec);
      if (ec) throw Error(f.second + ": cannot move into place: " + ec.message());
    }
    for (size_t i = 0; i < files_.size(); ++i) {
      std::error_code ec;
      if (direct_[i]) std::filesystem::remove(files_[i].first, ec);
    }
    files_.clear();
    direct_.clear();
  }

 private:
  std::vector<std::pair<std::string, std::string>> files_;   // (temporary, target)
  std::vector<bool> direct_;                                 // per staged file: a device or pipe
  std::vector<std::pair<std::string, std::string>> staged_;  // ("output", target) as given
  std::vector<std::string> inputs_;
};

/// Writes `text` to `path`; Error "<path>: cannot write" when it cannot.
inline void WriteTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw Error(path.string() + ": cannot write");
}

/// The folder with configs/ and meshes/: $TVMMP_DATA_DIR when set; else, for an installed tool,
/// <prefix>/share/tvmmp beside its bin/; else `built_in` (the source tree it was built from).
inline std::string DataDir(const std::string& built_in) {
  if (const char* env = std::getenv("TVMMP_DATA_DIR"); env && *env) return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "tvmmp";
    if (std::filesystem::is_directory(share / "configs", ec)) return share.string();
  }
  return built_in;
}

/// A number in (lo, hi) from an option's text, or an Error naming the tool and option. With
/// `closed_low`, in [lo, hi).
inline double NumberIn(const std::string& tool, const std::string& option, const std::string& text, double lo,
                       double hi, bool closed_low = false) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(closed_low ? v >= lo : v > lo) || !(v < hi)) {
    char range[96];
    std::snprintf(range, sizeof(range), "%s%g, %g)", closed_low ? "[" : "(", lo, hi);
    throw Error(tool + ": " + option + " '" + text + "': expected a number in " + range);
  }
  return v;
}

/// An option's value as a whole number in [lo, hi]: digits only (an optional leading '-' when
/// lo < 0), so "1.5", "1e3" and "0x10" are refused; Error "<tool>: <option> '<text>': expected a
/// whole number in [lo, hi]" otherwise.
inline long long IntegerIn(const std::string& tool, const std::string& option, const std::string& text, long long lo,
                           unsigned long long hi) {
  const bool negative = !text.empty() && text[0] == '-';
  const std::string digits = negative ? text.substr(1) : text;
  bool ok = !digits.empty() && digits.size() <= 20 && digits.find_first_not_of("0123456789") == std::string::npos;
  unsigned long long v = 0;
  if (ok) {
    errno = 0;
    v = std::strtoull(digits.c_str(), nullptr, 10);
    ok = errno == 0 &&
         (negative ? lo < 0 && v <= static_cast<unsigned long long>(-lo) : v <= hi && static_cast<long long>(v) >= lo);
  }
  if (!ok) {
    throw Error(tool + ": " + option + " '" + text + "': expected a whole number in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
  }
  return negative ? -static_cast<long long>(v) : static_cast<long long>(v);
}

/// The seed: any whole number in [0, 2^64 - 1].
inline std::uint64_t SeedIn(const std::string& tool, const std::string& text) {
  const std::string& digits = text;
  const bool ok = !digits.empty() && digits.size() <= 20 && digits.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long v = ok ? std::strtoull(digits.c_str(), nullptr, 10) : 0;
  if (!ok || errno != 0)
    throw Error(tool + ": --seed '" + text + "': expected a whole number in [0, 18446744073709551615]");
  return static_cast<std::uint64_t>(v);
}

}  // namespace tvmmp::apps
