// Object meshes: loading, cleaning, analysis and export (issue: meshes and collision).
#include "tvmmp/geometry/mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/temp_dir.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/mesh_export.h"

namespace tvmmp::geometry {
namespace {

const std::string kMeshes = std::string(TVMMP_SOURCE_DIR) + "/meshes/";

using test::TempDir;

std::string ErrorOf(const std::string& path, const MeshLoadOptions& o = {}) {
  try {
    LoadMesh(path, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Mesh, BallMatchesTheSphere) {
  MeshLoadReport rep;
  const TriangleMesh m = LoadMesh(kMeshes + "ball.obj", {}, &rep);
  const MeshProperties p = Analyze(m);
  const double r = 0.1;
  EXPECT_TRUE(p.closed);
  EXPECT_TRUE(p.oriented);
  EXPECT_TRUE(p.outward);
  EXPECT_EQ(rep.degenerate_dropped, 0);
  // An inscribed polyhedron: a little below the sphere, within the 0.5 % the issue asks for.
  EXPECT_LT(p.volume, 4.0 / 3.0 * M_PI * r * r * r);
  EXPECT_NEAR(p.volume / (4.0 / 3.0 * M_PI * r * r * r), 1.0, 1e-3);
  EXPECT_NEAR(p.area / (4.0 * M_PI * r * r), 1.0, 1e-3);
  EXPECT_LT(p.center_of_mass.norm(), 1e-9);
  // Inertia of a solid ball per unit density: 2/5 m r^2 with m = volume.
  EXPECT_NEAR(p.inertia_per_density(0, 0) / (0.4 * p.volume * r * r), 1.0, 2e-3);
  EXPECT_NEAR(p.bbox_max.x(), r, 1e-7);
}

// The box's numbers are exact in double precision (the mesh made here); from the file they are
// exact to assimp's single-precision coordinates (relative 1e-7).
TEST(Mesh, BoxVolumeAndInertiaExact) {
  const double a = 0.10, b = 0.06, c = 0.04, V = a * b * c;
  TriangleMesh exact = LoadMesh(kMeshes + "box.obj");
  for (int i = 0; i < exact.vertices.cols(); ++i) {
    for (int k = 0; k < 3; ++k) {
      exact.vertices(k, i) = (exact.vertices(k, i) > 0 ? 0.5 : -0.5) * (k == 0 ? a : k == 1 ? b : c);
    }
  }
  const MeshProperties cases[2] = {Analyze(exact), Analyze(LoadMesh(kMeshes + "box.obj"))};
  for (int i = 0; i < 2; ++i) {
    const MeshProperties& p = cases[i];
    const double rel = i == 0 ? 1e-13 : 1e-7;
    EXPECT_NEAR(p.volume / V, 1.0, rel);
    EXPECT_NEAR(p.area / (2 * (a * b + b * c + a * c)), 1.0, rel);
    EXPECT_NEAR(p.inertia_per_density(0, 0) / (V * (b * b + c * c) / 12), 1.0, rel);
    EXPECT_NEAR(p.inertia_per_density(1, 1) / (V * (a * a + c * c) / 12), 1.0, rel);
    EXPECT_NEAR(p.inertia_per_density(2, 2) / (V * (a * a + b * b) / 12), 1.0, rel);
    EXPECT_NEAR(p.inertia_per_density(0, 1), 0.0, 1e-14);
    EXPECT_LT(p.center_of_mass.norm(), 1e-9);
    EXPECT_EQ(p.vertices, 8);
    EXPECT_EQ(p.triangles, 12);
  }
}

TEST(Mesh, SameObjectInObjStlPlyAndGlb) {
  TempDir tmp;
  const TriangleMesh m = LoadMesh(kMeshes + "cylinder.obj");
  const MeshProperties ref = Analyze(m);
  for (const char* ext : {".stl", ".ply", ".glb"}) {
    const std::string path = tmp.File(std::string("cyl") + ext);
    WriteMeshes(path, {{"cylinder", m.vertices, m.triangles}});
    const MeshProperties p = Analyze(LoadMesh(path));
    EXPECT_EQ(p.vertices, ref.vertices) << ext;
    EXPECT_EQ(p.triangles, ref.triangles) << ext;
    EXPECT_TRUE(p.closed) << ext;
    EXPECT_NEAR(p.volume / ref.volume, 1.0, 1e-6) << ext;
    EXPECT_NEAR(p.area / ref.area, 1.0, 1e-6) << ext;
    EXPECT_LT((p.center_of_mass - ref.center_of_mass).norm(), 1e-8) << ext;
  }
}

TEST(Mesh, MillimetreFileWithScale) {
  TempDir tmp;
  const TriangleMesh m = LoadMesh(kMeshes + "box.obj");
  const std::string mm = tmp.File("box_mm.obj");
  WriteMeshes(mm, {{"box", 1000.0 * m.vertices, m.triangles}});
  const std::string e = ErrorOf(mm);
  EXPECT_NE(e.find("--scale 0.001"), std::string::npos) << e;
  MeshLoadOptions o;
  o.scale = 0.001;
  EXPECT_NEAR(Analyze(LoadMesh(mm, o)).volume, Analyze(m).volume, 1e-10);
}

TEST(Mesh, YUpFilesAreTurned) {
  TempDir tmp;
  const TriangleMesh m = LoadMesh(kMeshes + "box.obj");  // extents x 0.10, y 0.06, z 0.04
  const std::string path = tmp.File("box_yup.obj");
  WriteMeshes(path, {{"box", m.vertices, m.triangles}});
  MeshLoadOptions o;
  o.up = UpAxis::kY;
  const MeshProperties p = Analyze(LoadMesh(path, o));
  EXPECT_NEAR(p.bbox_max.z() - p.bbox_min.z(), 0.06, 1e-7);  // the file's y is up
  EXPECT_NEAR(p.bbox_max.y() - p.bbox_min.y(), 0.04, 1e-7);
  EXPECT_TRUE(p.outward);  // a rotation keeps the orientation
}

TEST(Mesh, OpenMeshHasNoVolume) {
  TempDir tmp;
  TriangleMesh m = LoadMesh(kMeshes + "box.obj");
  m.triangles.pop_back();
  const MeshProperties p = Analyze(m);
  EXPECT_FALSE(p.closed);
  EXPECT_TRUE(std::isnan(p.volume));
  EXPECT_TRUE(std::isnan(p.center_of_mass.x()));
}

TEST(Mesh, DegenerateTrianglesAreDroppedAndCounted) {
  TempDir tmp;
  const std::string path = tmp.File("tri.obj",
                                    "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.05 0 0\n"
                                    "f 1 2 3\nf 1 2 4\nf 1 1 3\n");
  MeshLoadReport rep;
  const TriangleMesh m = LoadMesh(path, {}, &rep);
  EXPECT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(rep.degenerate_dropped, 2);
}

TEST(Mesh, BrokenFilesGiveOneLineErrors) {
  TempDir tmp;
  auto one_line = [](const std::string& e) { return !e.empty() && e.find('\n') == std::string::npos; };
  const std::string missing = ErrorOf(tmp.File("missing.obj"));
  EXPECT_TRUE(one_line(missing) && missing.find("missing.obj: cannot open") != std::string::npos) << missing;
  const std::string garbage = ErrorOf(tmp.File("garbage.stl", "this is not a mesh\x01\x02\n"));
  EXPECT_TRUE(one_line(garbage) && garbage.find("garbage.stl") != std::string::npos) << garbage;
  const std::string points = ErrorOf(tmp.File("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  EXPECT_TRUE(one_line(points) && points.find("no triangles") != std::string::npos) << points;
  const std::string nan = ErrorOf(tmp.File("nan.obj", "v nan 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n"));
  EXPECT_TRUE(one_line(nan) && nan.find("NaN") != std::string::npos) << nan;
  const std::string flat = ErrorOf(tmp.File("flat.obj", "v 0 0 0\nv 0.1 0 0\nv 0.2 0 0\nf 1 2 3\n"));
  EXPECT_TRUE(one_line(flat) && flat.find("degenerate") != std::string::npos) << flat;
  // A face indexing a vertex the file does not have: assimp's validation (and our own check
  // behind it) make it an error, not an invalid read.
  const std::string index =
      ErrorOf(tmp.File("index.ply",
                       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                       "end_header\n0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 100000\n"));
  EXPECT_TRUE(one_line(index) && index.find("index.ply") != std::string::npos &&
              index.find("out of range") != std::string::npos)
      << index;
  MeshLoadOptions bad;
  bad.scale = -1.0;
  const std::string scale = ErrorOf(kMeshes + "box.obj", bad);
  EXPECT_TRUE(one_line(scale) && scale.find("scale -1") != std::string::npos) << scale;
}

TEST(MeshExport, RejectsUnknownExtensionAndLeavesNothing) {
  TempDir tmp;
  const TriangleMesh m = LoadMesh(kMeshes + "box.obj");
  EXPECT_THROW(WriteMeshes(tmp.File("box.xyz"), {{"box", m.vertices, m.triangles}}), Error);
  EXPECT_FALSE(std::filesystem::exists(tmp.File("box.xyz")));
  TriangleMesh broken = m;
  broken.triangles[0][0] = 99;
  EXPECT_THROW(WriteMeshes(tmp.File("b.obj"), {{"box", broken.vertices, broken.triangles}}), Error);
  EXPECT_FALSE(std::filesystem::exists(tmp.File("b.obj")));
}

}  // namespace
}  // namespace tvmmp::geometry
