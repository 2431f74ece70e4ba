#include "tvmmp/geometry/mesh.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "ray_triangle.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/point_grid.h"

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
void Collect(const std::string& path, const aiScene* scene, std::vector<Eigen::Vector3d>* points,
             std::vector<Eigen::Vector3i>* triangles, int* meshes) {
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> todo = {{scene->mRootNode, aiMatrix4x4()}};
  while (!todo.empty()) {
    const auto [node, parent] = todo.back();
    todo.pop_back();
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      if (node->mMeshes[m] >= scene->mNumMeshes) throw Error(path + ": a node names mesh " + std::to_string(node->mMeshes[m]) + " of " + std::to_string(scene->mNumMeshes));
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
      if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
      ++*meshes;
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
            throw Error(path + ": face " + std::to_string(f) + " indexes vertex " + std::to_string(face.mIndices[k]) + " of a mesh with " +
                        std::to_string(mesh->mNumVertices) + " vertices");
          }
        }
        triangles->emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2]));
      }
    }
    for (unsigned c = node->mNumChildren; c-- > 0;) todo.emplace_back(node->mChildren[c], transform);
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
    constexpr std::uintmax_t kMaxBytes = std::uintmax_t{1} << 30;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (!ec && bytes > kMaxBytes) {
      throw Error(path + ": " + std::to_string(bytes >> 20) + " MiB, over the 1024 MiB a mesh may have (simplify it first)");
    }
  }
  Assimp::Importer importer;
  // assimp's own validation too: indices, counts and names checked before any use.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    const std::string why = importer.GetErrorString();
    if (why.find("contains no faces") != std::string::npos) throw Error(path + ": the file has no triangles (" + why + ")");
    throw Error(path + ": assimp cannot read the mesh: " + why);
  }
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3i> raw;
  Collect(path, scene, &points, &raw, &rep.source_meshes);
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
    throw Error(path + ": bounding-box diagonal " + Num(diag) + " m after scale " + Num(o.scale) +
                " is outside [" + Num(o.min_size) + ", " + Num(o.max_size) + "] m; " +
                (diag > o.max_size ? "a millimetre file? try --scale 0.001"
                                   : "a file in kilometres or a speck? check --scale"));
  }
  // Weld by position: the first vertex within the tolerance keeps its place.
  const double h = std::max(o.weld_tolerance * diag, 1e-300);
  PointGrid grid(h);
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
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices.col(t[0]), b = mesh.vertices.col(t[1]),
                          c = mesh.vertices.col(t[2]);
    p.area += 0.5 * (b - a).cross(c - a).norm();
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  }
  bool closed = true, oriented = true;
  for (const auto& [edge, count] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    const int reverse = back == directed.end() ? 0 : back->second;
    if (count + reverse != 2) closed = false;
    if (count != 1) oriented = false;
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
  for (size_t i = 0; i < mesh->triangles.size(); ++i) shells[find(mesh->triangles[i][0])].push_back(static_cast<int>(i));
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
