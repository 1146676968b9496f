// The command line's shape SPEC (docs/design.md "Command line"):
//   box:SX,SY,SZ        full side lengths (m)
//   cylinder:R,H        radius and height (m), axis z
//   sphere:R            radius (m)
//   mesh:PATH[,SCALE]   any format assimp reads, coordinates times SCALE (default 1)
//   PATH.yaml | .yml    an object file (io/object_file.hpp), e.g. data/objects/box.yaml
//
// Errors are InputError: `what` (e.g. "--shape") and the spec, then the field that is wrong
// (unknown kind, wrong count, a dimension that is not a positive finite number, a missing file,
// a mesh without triangles).
//
// Thread-safety: reentrant.
#pragma once

#include <string>

#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::io {

/// The SPEC syntax in one line, for the --shape help text of every command.
inline constexpr const char* kShapeSpecSyntax =
    "SPEC: box:SX,SY,SZ | cylinder:R,H | sphere:R | mesh:PATH[,SCALE] | object .yaml";

/// Builds the shape a SPEC names.
AnyShape load_shape(const std::string& spec, const std::string& what = "shape");

/// Whether `spec` names an object file rather than an inline kind (ends in .yaml or .yml,
/// case-insensitively, and has no "kind:" prefix).
bool is_object_file_spec(const std::string& spec);

}  // namespace ugrasp::io
