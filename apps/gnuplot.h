// PNG plots through gnuplot (Debian's gnuplot-nox): the tools write their data files and a
// script into a folder and run gnuplot there.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/mesh_export.h"

namespace tvmmp::apps {

/// Throws Error naming `tool` when gnuplot cannot be run.
inline void RequireGnuplot(const std::string& tool) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) {
    throw Error(tool + ": gnuplot is not installed (apt-get install gnuplot-nox); it draws the PNG plots");
  }
}

/// Runs `script` (saved as `script_name` in `dir`) in `dir`; Error with gnuplot's first message
/// line on failure. gnuplot's log is removed afterwards, and the script unless `keep_script`.
inline void RunGnuplot(const std::string& tool, const std::filesystem::path& dir, const std::string& script,
                       const std::string& script_name = "plot.gp", bool keep_script = false) {
  WriteTextFile(dir / script_name, script);
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot '" + script_name + "' > gnuplot.log 2>&1";
  const bool ok = std::system(cmd.c_str()) == 0;
  std::string line;
  if (!ok) {
    std::ifstream log(dir / "gnuplot.log");
    std::getline(log, line);
  }
  if (!keep_script) std::filesystem::remove(dir / script_name);
  std::filesystem::remove(dir / "gnuplot.log");
  if (!ok) throw Error(tool + ": gnuplot failed: " + line);
}

/// Triangles as gnuplot polygons (one block per triangle), for `splot ... with polygons`.
inline std::string GnuplotTriangles(const std::vector<const geometry::NamedMesh*>& meshes) {
  std::string out;
  char buf[96];
  for (const geometry::NamedMesh* m : meshes) {
    for (const Eigen::Vector3i& t : m->triangles) {
      for (int c : {0, 1, 2}) {
        const Eigen::Vector3d x = m->vertices.col(t[c]);
        std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g\n", x.x(), x.y(), x.z());
        out += buf;
      }
      out += "\n";
    }
  }
  return out;
}

/// Runs gnuplot in a scratch folder beside `png` with the data files given (name, text) and a
/// script that writes 'out.png', then moves the image to `png`.
inline void GnuplotPng(const std::string& tool, const std::string& png,
                       const std::vector<std::pair<std::string, std::string>>& data, const std::string& script,
                       const std::string& size = "900,700") {
  const std::filesystem::path dir =
      std::filesystem::path(png).parent_path() /
      ("." + std::filesystem::path(png).filename().string() + ".gnuplot" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  try {
    for (const auto& d : data) WriteTextFile(dir / d.first, d.second);
    RunGnuplot(tool, dir, "set terminal pngcairo size " + size + " font ',11'\nset output 'out.png'\n" + script);
    std::filesystem::rename(dir / "out.png", png);
    std::filesystem::remove_all(dir);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    throw;
  }
}

}  // namespace tvmmp::apps
