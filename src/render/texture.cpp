// Procedural textures of the renderer (src/render/texture.hpp, docs/render.md "Textures").
#include "texture.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <variant>

namespace ugrasp::render::detail {
namespace {

double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

// Salts keep the patterns of different patches (and kinds) independent.
constexpr std::uint64_t kPrintSalt = 0x5052494E54ull;  // "PRINT"
constexpr std::uint64_t kNoiseSalt = 0x4E4F495345ull;  // "NOISE"

// Text-like marks (docs/render.md "Textures"): glyph boxes of 2 x 3 cells on a pitch of
// 2.6 x 3.6 cells; 60 % hold a mark: one in eight a filled disc, the rest a subset (>= 2) of the
// seven strokes of a seven-segment digit, 0.5 cell wide. Returns 0 (no ink), 1 or 2 (colour).
int print_ink(const Eigen::Vector2d& uv, double c, std::uint64_t salt) {
  const double px = 2.6 * c, py = 3.6 * c;
  const double fi = std::floor(uv.x() / px), fj = std::floor(uv.y() / py);
  const std::uint64_t h =
      hash3(static_cast<std::int64_t>(fi), static_cast<std::int64_t>(fj), 0, salt);
  if (unit(h) >= 0.6) return 0;
  const double x = uv.x() - fi * px - 0.3 * c, y = uv.y() - fj * py - 0.3 * c;
  if (x < 0 || y < 0 || x > 2.0 * c || y > 3.0 * c) return 0;
  const int colour = 1 + static_cast<int>((h >> 40) & 1u);
  if (((h >> 8) & 7u) == 0) {  // a disc of radius one cell in the box centre
    const double dx = x - c, dy = y - 1.5 * c;
    return dx * dx + dy * dy <= c * c ? colour : 0;
  }
  unsigned mask = static_cast<unsigned>((h >> 16) & 0x7Fu);
  if (std::popcount(mask) < 2) mask |= 0x49u;  // top, middle, bottom ("E"-like)
  const double w = 0.5 * c, W = 2.0 * c, H = 3.0 * c, m = 1.5 * c;
  const bool in[7] = {
      y <= w,                      // top
      std::abs(y - m) <= 0.5 * w,  // middle
      y >= H - w,                  // bottom
      x <= w && y <= m,            // upper left
      x >= W - w && y <= m,        // upper right
      x <= w && y >= m,            // lower left
      x >= W - w && y >= m,        // lower right
  };
  for (int s = 0; s < 7; ++s)
    if ((mask >> s) & 1u && in[s]) return colour;
  return 0;
}

Eigen::Vector2d planar_uv(const Vec3& p, const Vec3& n) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[i]) > std::abs(n[axis])) axis = i;
  if (axis == 2) return {p.x(), p.y()};
  return {axis == 0 ? p.y() : p.x(), -p.z()};  // side faces: v down, so marks stand upright
}

}  // namespace

double value_noise(const Vec3& p, std::uint64_t salt) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  double acc = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
    acc += w * unit(hash3(ix + dx, iy + dy, iz + dz, salt));
  }
  return acc;
}

Eigen::Vector2d surface_uv(const AnyShape& shape, const Vec3& p, const Vec3& n) {
  if (const auto* cyl = std::get_if<Cylinder>(&shape)) {
    if (std::abs(n.z()) > 0.5) return {p.x(), p.y()};
    return {cyl->radius() * std::atan2(p.y(), p.x()), -p.z()};
  }
  if (const auto* sph = std::get_if<Sphere>(&shape)) {
    const double r = sph->radius();
    const double lat = std::asin(std::clamp(p.z() / r, -1.0, 1.0));
    return {r * std::atan2(p.y(), p.x()), -r * lat};
  }
  return planar_uv(p, n);  // box faces, mesh faces
}

Vec3 object_albedo(const AnyShape& shape, const io::TextureHints& t, const Vec3& p, const Vec3& n) {
  Vec3 albedo = t.color;
  for (std::size_t i = 0; i < t.patches.size(); ++i) {
    const io::TexturePatch& patch = t.patches[i];
    if (!patch.covers(n)) continue;
    const double c = patch.cell;
    if (patch.pattern == "checker" || patch.pattern == "stripes") {
      const Eigen::Vector2d uv = surface_uv(shape, p, n);
      long long k = static_cast<long long>(std::floor(uv.x() / c));
      if (patch.pattern == "checker") k += static_cast<long long>(std::floor(uv.y() / c));
      albedo = patch.colors[static_cast<std::size_t>(k & 1)];
    } else if (patch.pattern == "print") {
      const int ink = print_ink(surface_uv(shape, p, n), c, kPrintSalt + i);
      if (ink > 0) albedo = patch.colors[static_cast<std::size_t>(ink - 1)];
    } else {  // "noise": blobs of a two-octave solid value noise
      const double v = 0.65 * value_noise(p / c, kNoiseSalt + 2 * i) +
                       0.35 * value_noise(p * (2.0 / c), kNoiseSalt + 2 * i + 1);
      if (v > 0.6)
        albedo = patch.colors[0];
      else if (v < 0.4)
        albedo = patch.colors[1];
    }
  }
  return albedo;
}

}  // namespace ugrasp::render::detail
