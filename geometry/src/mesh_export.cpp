#include "tvmmp/geometry/mesh_export.h"

#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "tvmmp/error.h"

namespace tvmmp::geometry {

namespace {

std::string FormatId(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".obj") return "objnomtl";
  if (ext == ".stl") return "stlb";
  if (ext == ".ply") return "ply";
  if (ext == ".glb") return "glb2";
  if (ext == ".gltf") return "gltf2";
  throw Error(path + ": unknown mesh extension '" + ext + "' (expected .obj, .stl, .ply, .glb or .gltf)");
}

}  // namespace

void WriteMeshes(const std::string& path, const std::vector<NamedMesh>& meshes) {
  const std::string format = FormatId(path);
  if (meshes.empty()) throw Error(path + ": nothing to write (no mesh)");
  // aiScene's destructor frees every array it points to: allocate with new[] / new.
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("root");
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = static_cast<unsigned>(meshes.size());
  scene->mMeshes = new aiMesh*[meshes.size()]();
  scene->mRootNode->mNumChildren = static_cast<unsigned>(meshes.size());
  scene->mRootNode->mChildren = new aiNode*[meshes.size()]();
  for (size_t m = 0; m < meshes.size(); ++m) {
    const NamedMesh& in = meshes[m];
    const int nv = static_cast<int>(in.vertices.cols());
    if (nv == 0 || in.triangles.empty()) throw Error(path + ": mesh '" + in.name + "' is empty");
    aiMesh* mesh = new aiMesh();
    scene->mMeshes[m] = mesh;
    mesh->mName = in.name;
    mesh->mMaterialIndex = 0;
    mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    mesh->mNumVertices = static_cast<unsigned>(nv);
    mesh->mVertices = new aiVector3D[nv];
    for (int i = 0; i < nv; ++i) {
      mesh->mVertices[i] = aiVector3D(static_cast<ai_real>(in.vertices(0, i)), static_cast<ai_real>(in.vertices(1, i)),
                                      static_cast<ai_real>(in.vertices(2, i)));
    }
    mesh->mNumFaces = static_cast<unsigned>(in.triangles.size());
    mesh->mFaces = new aiFace[in.triangles.size()];
    for (size_t f = 0; f < in.triangles.size(); ++f) {
      aiFace& face = mesh->mFaces[f];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (int c = 0; c < 3; ++c) {
        const int v = in.triangles[f][c];
        if (v < 0 || v >= nv) {
          throw Error(path + ": mesh '" + in.name + "' triangle " + std::to_string(f) + " has vertex index " +
                      std::to_string(v) + " out of range");
        }
        face.mIndices[c] = static_cast<unsigned>(v);
      }
    }
    aiNode* node = new aiNode(in.name);
    node->mParent = scene->mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{static_cast<unsigned>(m)};
    scene->mRootNode->mChildren[m] = node;
  }
  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".part" + target.extension().string());
  Assimp::Exporter exporter;
  if (exporter.Export(scene.get(), format, tmp.string()) != AI_SUCCESS) {
    std::remove(tmp.string().c_str());
    throw Error(path + ": assimp could not write the mesh: " + exporter.GetErrorString());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.string().c_str());
    throw Error(path + ": cannot move the written mesh into place: " + ec.message());
  }
}

}  // namespace tvmmp::geometry
