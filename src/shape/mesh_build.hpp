// Private: mesh construction shared by the TriangleMesh constructor, scaled() and convex_hull().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::detail {

/// Validates, welds, cleans, orients and indexes (triangle_mesh.cpp). Throws InputError(source).
std::shared_ptr<MeshData> build_mesh(std::vector<Vec3> vertices,
                                     std::vector<TriangleMesh::Triangle> triangles,
                                     const std::string& source, const MeshOptions& options);
/// Records the scale applied to the source's coordinates.
void set_mesh_scale(MeshData& data, double scale);

}  // namespace ugrasp::detail
