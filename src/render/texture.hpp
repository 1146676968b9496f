// Private: the renderer's procedural textures (docs/render.md "Textures"). Every pattern is a
// pure function of a point and normal in the surface's own frame, so it is deterministic and
// moves with the object.
#pragma once

#include <cmath>
#include <cstdint>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::render::detail {

/// A 64-bit integer hash (splitmix64's finaliser).
inline std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline std::uint64_t hash3(std::int64_t i, std::int64_t j, std::int64_t k, std::uint64_t salt) {
  std::uint64_t h = mix(salt + 0x9E3779B97F4A7C15ull);
  h = mix(h ^ static_cast<std::uint64_t>(i));
  h = mix(h ^ static_cast<std::uint64_t>(j));
  return mix(h ^ static_cast<std::uint64_t>(k));
}
inline double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

/// Smooth value noise in [0, 1] with unit lattice spacing (trilinear, smoothstep weights).
double value_noise(const Vec3& p, std::uint64_t salt);

/// 2-D surface coordinates (m) of a point on `shape` with outward normal n (shape frame): a box
/// face's two in-face coordinates, the cylinder side unrolled (arc length, z) and its caps (x, y),
/// the sphere's (r·longitude, r·latitude), a mesh face projected on the plane of its dominant
/// normal axis.
Eigen::Vector2d surface_uv(const AnyShape& shape, const Vec3& p, const Vec3& n);

/// The albedo of the object's surface at p (shape frame) with normal n: the base colour, painted
/// over by each patch that covers n, in order.
Vec3 object_albedo(const AnyShape& shape, const io::TextureHints& t, const Vec3& p, const Vec3& n);

}  // namespace ugrasp::render::detail
