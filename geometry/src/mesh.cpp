#include "tvmmp/geometry/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "ray_triangle.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/point_grid.h"
#include "xml_depth.h"

namespace tvmmp::geometry {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

// Every triangle of every mesh of the node tree, in world coordinates: an explicit stack, not
// recursion (a file may nest its nodes thousands deep). Throws Error naming the face that
// indexes a vertex its mesh does not have.
void Collect(const std::string& path, const aiScene* scene, long long max_triangles,
             std::vector<Eigen::Vector3d>* points, std::vector<Eigen::Vector3i>* triangles, int* meshes) {
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> todo = {{scene->mRootNode, aiMatrix4x4()}};
  while (!todo.empty()) {
    const auto [node, parent] = todo.back();
    todo.pop_back();
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      if (node->mMeshes[m] >= scene->mNumMeshes)
        throw Error(path + ": a node names mesh " + std::to_string(node->mMeshes[m]) + " of " +
                    std::to_string(scene->mNumMeshes));
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
      if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
      ++*meshes;
      if (static_cast<long long>(triangles->size()) + mesh->mNumFaces > max_triangles) {
        throw Error(path + ": more than " + std::to_string(max_triangles) +
                    " triangles, the most a mesh may have (planning takes about 300 MB per " +
                    "million); simplify the scan first");
      }
      const int base = static_cast<int>(points->size());
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = transform * mesh->mVertices[v];
        points->emplace_back(p.x, p.y, p.z);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines
        for (int k = 0; k < 3; ++k) {
          if (face.mIndices[k] >= mesh->mNumVertices) {
            throw Error(path + ": face " + std::to_string(f) + " indexes vertex " + std::to_string(face.mIndices[k]) +
                        " of a mesh with " + std::to_string(mesh->mNumVertices) + " vertices");
          }
        }
        triangles->emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2]));
      }
    }
    for (unsigned c = node->mNumChildren; c-- > 0;) todo.emplace_back(node->mChildren[c], transform);
  }
}

// Error "<path>: PLY ..." unless the file follows the PLY grammar: the header (format, comment,
// obj_info, element NAME COUNT, property TYPE NAME, property list TYPE TYPE NAME, a vertex
// element, end_header) and a body with every row of every element (lists of 1 or more). assimp
// 5.2's PLY reader loops forever on some malformed headers and aborts on short bodies.
void CheckPly(const std::string& path, std::istream& in) {
  static const std::map<std::string, int> kTypes = {{"char", 1},  {"uchar", 1},  {"short", 2},   {"ushort", 2},
                                                    {"int", 4},   {"uint", 4},   {"float", 4},   {"double", 8},
                                                    {"int8", 1},  {"uint8", 1},  {"int16", 2},   {"uint16", 2},
                                                    {"int32", 4}, {"uint32", 4}, {"float32", 4}, {"float64", 8}};
  struct Property {
    int size = 0, count_size = 0;  // count_size > 0: a list
    std::string count_type;
  };
  struct Element {
    std::string name;
    unsigned long long rows = 0;
    std::vector<Property> properties;
  };
  const auto fail = [&](const std::string& what) { throw Error(path + ": PLY " + what); };
  std::vector<Element> elements;
  std::string line, format;
  bool vertex = false, ended = false;
  for (int n = 1; n <= 10000 && !ended; ++n) {
    const std::string at = "header line " + std::to_string(n) + ": ";
    if (!std::getline(in, line)) fail(at + "the header ends before end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    std::string shown = line.size() > 60 ? line.substr(0, 57) + "..." : line;
    for (char& c : shown) {
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
    }
    shown = "'" + shown + "'";
    if (n == 1) {
      if (line != "ply") fail(at + "expected 'ply'");
    } else if (w.empty() || line.find_first_of(" \t") == 0) {
      fail(at + (w.empty() ? "an empty line" : shown + ": starts with a space or tab"));
    } else if (w[0] == "comment" || w[0] == "obj_info") {
      continue;
    } else if (line == "end_header") {
      ended = true;
    } else if (w[0] == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian") ||
          !format.empty()) {
        fail(at + shown + ": expected one 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      }
      format = w[1];
    } else if (w[0] == "element") {
      if (w.size() != 3 || w[2].empty() || w[2].size() > 10 ||
          w[2].find_first_not_of("0123456789") != std::string::npos) {
        fail(at + shown + ": expected 'element NAME COUNT' with a whole COUNT");
      }
      elements.push_back({w[1], std::stoull(w[2]), {}});
      vertex = vertex || w[1] == "vertex";
    } else if (w[0] == "property") {
      Property p;
      if (w.size() == 3 && kTypes.count(w[1])) {
        p.size = kTypes.at(w[1]);
      } else if (w.size() == 5 && w[1] == "list" && kTypes.count(w[2]) && kTypes.count(w[3])) {
        p.count_size = kTypes.at(w[2]);
        p.count_type = w[2];
        p.size = kTypes.at(w[3]);
      } else {
        fail(at + shown + ": expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      }
      if (elements.empty()) fail(at + "a property before any element");
      elements.back().properties.push_back(p);
    } else {
      fail(at + shown + ": not a PLY header line");
    }
  }
  if (!ended) fail("header: no end_header in the first 10000 lines");
  if (format.empty()) fail("header: no format line");
  if (!vertex) fail("header: no vertex element");
  // The body: every row of every element, in order.
  const bool ascii = format == "ascii", little = format == "binary_little_endian";
  unsigned long long pos = static_cast<unsigned long long>(in.tellg()), end = pos;
  if (!ascii) {
    in.seekg(0, std::ios::end);
    end = static_cast<unsigned long long>(in.tellg());
  }
  for (const Element& e : elements) {
    for (unsigned long long r = 0; r < e.rows; ++r) {
      // The row's name, for a message only: built when one is thrown, not for every row.
      const auto row = [&]() { return e.name + " row " + std::to_string(r + 1) + " of " + std::to_string(e.rows); };
      std::istringstream words;
      if (ascii) {
        if (!std::getline(in, line)) fail("body: the file ends before " + row());
        words.str(line);
      }
      for (const Property& p : e.properties) {
        unsigned long long items = 1;
        if (ascii) {
          std::string token;
          if (p.count_size > 0) {
            if (!(words >> token) || token.find_first_not_of("0123456789") != std::string::npos || token.size() > 6) {
              fail("body: " + row() + ": expected a list length");
            }
            items = std::stoull(token);
          }
          for (unsigned long long k = 0; k < items; ++k) {
            if (!(words >> token))
              fail("body: " + row() + ": fewer values than its properties need (one row per line)");
          }
        } else {
          if (p.count_size > 0) {
            unsigned char b[8] = {};
            in.seekg(static_cast<std::streamoff>(pos));
            if (!in.read(reinterpret_cast<char*>(b), p.count_size)) fail("body: the file ends in " + row());
            pos += static_cast<unsigned long long>(p.count_size);
            items = 0;
            for (int k = 0; k < p.count_size; ++k) items = (items << 8) | b[little ? p.count_size - 1 - k : k];
            if (p.count_type[0] != 'u' && (b[little ? p.count_size - 1 : 0] & 0x80))
              fail("body: " + row() + ": a negative list length");
          }
          pos += items * static_cast<unsigned long long>(p.size);
          if (pos > end) fail("body: the file ends in " + row());
        }
        if (p.count_size > 0 && items == 0) fail("body: " + row() + ": an empty list");
      }
      std::string extra;
      if (ascii && words >> extra) fail("body: " + row() + ": more values than its properties (one row per line)");
    }
  }
}

}  // namespace

TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& o, MeshLoadReport* report) {
  MeshLoadReport local;
  MeshLoadReport& rep = report ? *report : local;
  rep = MeshLoadReport();
  if (!(o.scale > 0.0) || !std::isfinite(o.scale)) {
    throw Error(path + ": scale " + Num(o.scale) + " must be a positive number");
  }
  {
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
      throw Error(path + ": not a regular file (a mesh must be a file, not a pipe, device or folder)");
    }
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error(path + ": cannot open the mesh file (missing or unreadable)");
    // assimp and the loader hold about 7 bytes per byte of OBJ (a 176 MB, 4-million-triangle
    // OBJ peaks at 1.23 GB): 256 MiB keeps a load under 2 GB and holds 5 million triangles as
    // OBJ or binary STL.
    constexpr std::uintmax_t kMaxBytes = std::uintmax_t{256} << 20;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (!ec && bytes > kMaxBytes) {
      throw Error(path + ": " + std::to_string(bytes >> 20) + " MiB, over the " + std::to_string(kMaxBytes >> 20) +
                  " MiB a mesh may have (simplify it first)");
    }
    // An XML mesh (COLLADA, X3D, ...): assimp parses its scene graph recursively, so the nesting
    // is bounded before it does (real files nest tens of levels).
    char head[64] = {};
    probe.read(head, sizeof head);
    const std::string start(head, static_cast<size_t>(probe.gcount()));
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (start.compare(0, 3, "ply") == 0 || ext == ".ply") {
      // Checked against the PLY grammar before assimp reads it (CheckPly).
      probe.clear();
      probe.seekg(0);
      CheckPly(path, probe);
    }
    const size_t first = start.find_first_not_of(" \t\r\n\xef\xbb\xbf");
    if (first != std::string::npos && start[first] == '<') {
      probe.clear();
      probe.seekg(0);
      std::ostringstream text;
      text << probe.rdbuf();
      constexpr int kMaxDepth = 256;
      const int depth = XmlDepth(text.str());
      if (depth > kMaxDepth) {
        throw Error(path + ": XML elements nested " + std::to_string(depth) + " deep, more than a mesh may have (" +
                    std::to_string(kMaxDepth) + ")");
      }
    }
  }
  Assimp::Importer importer;
  // assimp's own validation too: indices, counts and names checked before any use.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    const std::string why = importer.GetErrorString();
    if (why.find("contains no faces") != std::string::npos)
      throw Error(path + ": the file has no triangles (" + why + ")");
    throw Error(path + ": assimp cannot read the mesh: " + why);
  }
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3i> raw;
  Collect(path, scene, o.max_triangles, &points, &raw, &rep.source_meshes);
  if (raw.empty()) throw Error(path + ": the file has no triangles");
  for (Eigen::Vector3d& p : points) {
    if (!p.allFinite()) throw Error(path + ": a vertex has a NaN or infinite coordinate");
    if (o.up == UpAxis::kY) p = Eigen::Vector3d(p.x(), -p.z(), p.y());
    p *= o.scale;
  }
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double diag = (hi - lo).norm();
  if (diag > o.max_size || diag < o.min_size) {
    throw Error(path + ": bounding-box diagonal " + Num(diag) + " m after scale " + Num(o.scale) + " is outside [" +
                Num(o.min_size) + ", " + Num(o.max_size) + "] m; " +
                (diag > o.max_size ? "a millimetre file? try --scale 0.001"
                                   : "a file in kilometres or a speck? check --scale"));
  }
  // Weld by position: the first vertex within the tolerance keeps its place.
  const double h = std::max(o.weld_tolerance * diag, 1e-300);
  PointGrid3 grid(h);
  std::vector<int> remap(points.size());
  std::vector<Eigen::Vector3d> kept;
  for (size_t i = 0; i < points.size(); ++i) {
    int found = grid.Find(points[i]);
    if (found < 0) {
      found = static_cast<int>(kept.size());
      kept.push_back(points[i]);
      grid.Insert(points[i], found);
    }
    remap[i] = found;
  }
  rep.welded_vertices = static_cast<int>(points.size() - kept.size());
  TriangleMesh mesh;
  const double min_area = 1e-14 * diag * diag;
  for (const Eigen::Vector3i& t : raw) {
    const Eigen::Vector3i w(remap[t[0]], remap[t[1]], remap[t[2]]);
    const double area2 = (kept[w[1]] - kept[w[0]]).cross(kept[w[2]] - kept[w[0]]).norm();
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || area2 <= 2.0 * min_area) {
      ++rep.degenerate_dropped;
      continue;
    }
    mesh.triangles.push_back(w);
  }
  if (mesh.triangles.empty()) throw Error(path + ": every triangle is degenerate (zero area)");
  // Keep only referenced vertices.
  std::vector<int> index(kept.size(), -1);
  int n = 0;
  for (Eigen::Vector3i& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      if (index[t[c]] < 0) index[t[c]] = n++;
      t[c] = index[t[c]];
    }
  }
  mesh.vertices.resize(3, n);
  for (size_t i = 0; i < kept.size(); ++i) {
    if (index[i] >= 0) mesh.vertices.col(index[i]) = kept[i];
  }
  return mesh;
}

MeshProperties Analyze(const TriangleMesh& mesh) {
  MeshProperties p;
  p.vertices = static_cast<int>(mesh.vertices.cols());
  p.triangles = static_cast<int>(mesh.triangles.size());
  if (p.vertices > 0) {
    p.bbox_min = mesh.vertices.rowwise().minCoeff();
    p.bbox_max = mesh.vertices.rowwise().maxCoeff();
  }
  // Directed edge counts: closed when every undirected edge has two triangles, oriented when
  // they traverse it in opposite directions.
  // (Sorted 64-bit keys: a std::map of a million-triangle scan's 4 million edges took seconds.)
  const auto key = [](int a, int b) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32 | static_cast<std::uint32_t>(b);
  };
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices.col(t[0]), b = mesh.vertices.col(t[1]), c = mesh.vertices.col(t[2]);
    p.area += 0.5 * (b - a).cross(c - a).norm();
    for (int e = 0; e < 3; ++e) directed.push_back(key(t[e], t[(e + 1) % 3]));
  }
  std::sort(directed.begin(), directed.end());
  bool closed = true, oriented = true;
  for (std::size_t i = 0; i < directed.size() && (closed || oriented);) {
    std::size_t j = i;
    while (j < directed.size() && directed[j] == directed[i]) ++j;
    const std::uint64_t e = directed[i];
    const auto back = std::equal_range(directed.begin(), directed.end(),
                                       key(static_cast<int>(e & 0xffffffffu), static_cast<int>(e >> 32)));
    const std::size_t count = j - i, reverse = static_cast<std::size_t>(back.second - back.first);
    if (count + reverse != 2) closed = false;
    if (count != 1) oriented = false;
    i = j;
  }
  p.closed = closed;
  p.oriented = closed && oriented;
  if (!p.oriented) return p;
  // Divergence theorem over the tetrahedra (origin, a, b, c): volume, first and second moments.
  const Eigen::Vector3d o = 0.5 * (p.bbox_min + p.bbox_max);  // conditioning
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of x x^T
  Eigen::Matrix3d canonical;
  canonical << 2, 1, 1, 1, 2, 1, 1, 1, 2;
  canonical /= 120.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    Eigen::Matrix3d A;
    A << mesh.vertices.col(t[0]) - o, mesh.vertices.col(t[1]) - o, mesh.vertices.col(t[2]) - o;
    const double det = A.determinant();
    volume += det / 6.0;
    first += det / 24.0 * A.rowwise().sum();
    second += det * A * canonical * A.transpose();
  }
  p.outward = volume > 0.0;
  const double sign = p.outward ? 1.0 : -1.0;  // an inward-oriented mesh: same body
  volume *= sign;
  first *= sign;
  second *= sign;
  p.volume = volume;
  const Eigen::Vector3d com = first / volume;
  p.center_of_mass = com + o;
  const Eigen::Matrix3d C = second - volume * com * com.transpose();  // about the centre of mass
  p.inertia_per_density = C.trace() * Eigen::Matrix3d::Identity() - C;
  return p;
}

int OrientShells(TriangleMesh* mesh) {
  const int nv = static_cast<int>(mesh->vertices.cols());
  std::vector<int> parent(nv);
  for (int i = 0; i < nv; ++i) parent[i] = i;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Eigen::Vector3i& t : mesh->triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<int, std::vector<int>> shells;  // root -> triangles
  for (size_t i = 0; i < mesh->triangles.size(); ++i)
    shells[find(mesh->triangles[i][0])].push_back(static_cast<int>(i));
  if (shells.size() < 2) return 0;  // one shell: Analyze's and Surface's global rule applies
  const Eigen::Matrix3Xd& V = mesh->vertices;
  auto volume = [&](const std::vector<int>& tris) {
    double v = 0.0;
    for (int i : tris) {
      const Eigen::Vector3i& t = mesh->triangles[i];
      v += V.col(t[0]).dot(V.col(t[1]).cross(V.col(t[2]))) / 6.0;
    }
    return v;
  };
  // Whether p is inside the shell `tris` (ray crossing parity; the orientation does not matter).
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5773, 0.5919, 0.5626).normalized();
  auto inside = [&](const Eigen::Vector3d& p, const std::vector<int>& tris) {
    int crossings = 0;
    for (int i : tris) {
      const Eigen::Vector3i& t = mesh->triangles[i];
      double d = 0.0;
      crossings += RayCrossesTriangle(p, dir, V.col(t[0]), V.col(t[1]), V.col(t[2]), &d);
    }
    return crossings % 2 == 1;
  };
  const bool nesting = shells.size() <= 16;
  int turned = 0;
  for (const auto& [root, tris] : shells) {
    bool cavity = false;
    if (nesting) {
      // A cavity when most of the shell's vertices (up to 32 of them) are inside another shell.
      std::vector<int> verts;
      for (int i : tris) {
        for (int k = 0; k < 3; ++k) verts.push_back(mesh->triangles[i][k]);
      }
      std::sort(verts.begin(), verts.end());
      verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
      const size_t step = std::max<size_t>(1, verts.size() / 32);
      int in = 0, total = 0;
      for (size_t k = 0; k < verts.size(); k += step, ++total) {
        for (const auto& [other, other_tris] : shells) {
          if (other != root && inside(V.col(verts[k]), other_tris)) {
            ++in;
            break;
          }
        }
      }
      cavity = 2 * in > total;
    }
    const double v = volume(tris);
    if ((v < 0.0) != cavity) {
      for (int i : tris) std::swap(mesh->triangles[i][1], mesh->triangles[i][2]);
      ++turned;
    }
  }
  return turned;
}

}  // namespace tvmmp::geometry
