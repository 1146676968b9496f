// Mesh files: any format assimp reads, as a TriangleMesh (docs/shapes.md "Loading mesh files").
//
// The loading lives in the io component, not in shape, so that a program which builds its meshes
// from vertices and triangles (or uses only primitives or its own Shape type) links no assimp.
//
// Thread-safety: reentrant (one assimp importer per call).
#pragma once

#include <string>

#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::io {

/// Loads any format assimp reads (STL, OBJ, PLY, OFF, DAE, 3DS, ...), node transforms applied,
/// all meshes of the file merged, coordinates multiplied by `scale`, then built as a
/// TriangleMesh (welded, cleaned, oriented; triangle_mesh.hpp) named by `path`, whose scale()
/// is `scale`. Throws InputError(path, ...) for a missing, unreadable or empty file, a file
/// assimp cannot parse or one without triangles; std::invalid_argument for a scale that is not
/// positive and finite.
TriangleMesh read_triangle_mesh(const std::string& path, double scale = 1.0,
                                const MeshOptions& options = {});

}  // namespace ugrasp::io
