// io::read_triangle_mesh: any mesh format assimp reads (include/ugrasp/io/mesh_file.hpp).
//
// Only aiProcess_Triangulate and aiProcess_ValidateDataStructure are asked of assimp: no
// aiProcess_GenNormals (it splits shared vertices, docs/design.md "Dependencies") and no
// aiProcess_FindDegenerates (we count degenerate triangles ourselves). Node transforms are applied
// by walking the node graph, so a mesh instanced by several nodes appears once per instance, as the
// file draws it.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/mesh_file.hpp"

namespace ugrasp::io {

namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return e;
}

void collect(const aiScene* scene, const aiNode* node, const Eigen::Matrix4d& parent,
             std::vector<Vec3>& vertices, std::vector<TriangleMesh::Triangle>& triangles,
             std::size_t& non_triangles, int depth) {
  if (depth > 1000) return;  // a malformed, cyclic graph cannot hang or overflow the stack
  const Eigen::Matrix4d world = parent * to_eigen(node->mTransformation);
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    if (node->mMeshes[k] >= scene->mNumMeshes) continue;
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
    const auto base = static_cast<std::int32_t>(vertices.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& p = mesh->mVertices[i];
      const Eigen::Vector4d w = world * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      vertices.emplace_back(w.head<3>() / w[3]);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) {  // points and lines
        ++non_triangles;
        continue;
      }
      triangles.push_back({base + static_cast<std::int32_t>(face.mIndices[0]),
                           base + static_cast<std::int32_t>(face.mIndices[1]),
                           base + static_cast<std::int32_t>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    collect(scene, node->mChildren[c], world, vertices, triangles, non_triangles, depth + 1);
}

}  // namespace

TriangleMesh read_triangle_mesh(const std::string& path, double scale, const MeshOptions& options) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw std::invalid_argument("mesh scale must be positive and finite (got " +
                                std::to_string(scale) + ")");
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(path, "mesh file not found");
  if (!std::filesystem::is_regular_file(status)) throw InputError(path, "not a regular file");
  if (!std::ifstream(path, std::ios::binary).good()) throw InputError(path, "cannot be read");
  if (std::filesystem::file_size(path, ec) == 0 && !ec) throw InputError(path, "file is empty");

  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    const std::string why = importer.GetErrorString();
    throw InputError(path, "not a mesh assimp can read" + (why.empty() ? "" : ": " + why));
  }
  if (scene->mNumMeshes == 0) throw InputError(path, "file contains no mesh");
  std::vector<Vec3> vertices;
  std::vector<TriangleMesh::Triangle> triangles;
  std::size_t non_triangles = 0;
  collect(scene, scene->mRootNode, Eigen::Matrix4d::Identity(), vertices, triangles, non_triangles,
          0);
  if (triangles.empty())
    throw InputError(
        path, "mesh has no triangles" +
                  (non_triangles ? " (only " + std::to_string(non_triangles) + " points or lines)"
                                 : std::string()));
  for (Vec3& p : vertices) p *= scale;
  return TriangleMesh(std::move(vertices), std::move(triangles), path, options, scale);
}

}  // namespace ugrasp::io
