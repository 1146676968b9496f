// Object files (`format: ugrasp.object/1`, YAML; docs/objects.md): a named shape model with
// optional texture hints for rendering and for synthetic-cloud density. The paper's four objects
// (Fig. 8) are in data/objects/: ball.yaml, glue_stick.yaml, box.yaml, horse.yaml.
//
//   format: ugrasp.object/1
//   name: glue_stick
//   description: free text (optional)
//   shape: {type: cylinder, radius: 0.014, height: 0.1}
//     # or {type: box, size: [sx, sy, sz]} | {type: sphere, radius: r}
//     #    {type: mesh, file: horse.obj, scale: 1.0}   (file relative to the YAML file)
//   texture:                                   # optional
//     color: [r, g, b]                         # base albedo in [0, 1]
//     patches:                                 # printed regions, where stereo finds features
//       - {pattern: checker, direction: [1, 0, 0], angle: 60, cell: 0.005,
//          colors: [[0, 0, 0], [1, 1, 1]]}
//
// A patch covers the surface points whose outward normal n (object frame) has
// n . direction >= cos(angle). Unknown keys anywhere are errors naming the key; every error is an
// InputError naming the file, the line and the key.
//
// Thread-safety: load_object_file is reentrant. The returned model is a value.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::io {

struct TexturePatch {
  /// "checker", "stripes", "noise" (random blobs) or "print" (text-like marks).
  std::string pattern = "noise";
  /// Centre of the patch as an outward-normal direction in the object frame (unit).
  Vec3 direction = Vec3::UnitX();
  /// Half-angle of the patch in degrees, (0, 180]; 180 covers the whole surface.
  double angle_deg = 180.0;
  /// Feature size (checker square, stripe width, blob size) in metres, > 0.
  double cell = 0.005;
  /// The pattern's two colours, RGB in [0, 1].
  std::array<Vec3, 2> colors{Vec3::Zero(), Vec3::Ones()};

  /// Whether a surface point with outward normal n (object frame, unit) is in the patch.
  bool covers(const Vec3& n) const;
};

struct TextureHints {
  Vec3 color = Vec3::Constant(0.7);  ///< base albedo, RGB in [0, 1]
  std::vector<TexturePatch> patches;
};

struct ObjectModel {
  std::string path;         ///< the YAML file it was read from
  std::string name;         ///< `name`
  std::string description;  ///< `description`, may be empty
  AnyShape shape;           ///< the model, in its own frame (docs/design.md "Object frames")
  TextureHints texture;
};

/// Reads and validates an object file. Mesh files are loaded (read_triangle_mesh, io/mesh_file.hpp)
/// relative to the YAML's directory.
ObjectModel load_object_file(const std::string& path);

}  // namespace ugrasp::io
