// The ray-casting renderer (include/ugrasp/render/renderer.hpp, docs/render.md).
#include "ugrasp/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <variant>

#include "ray_mesh.hpp"
#include "texture.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/core/parallel.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp::render {
namespace detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTableSalt = 0x5441424C45ull;  // "TABLE"

// One surface: its geometry in its own frame and where that frame is.
struct Surface {
  Label label = kBackground;
  Pose pose;
  // Half extents for boxes (table, obstacles, a box object).
  std::variant<Vec3, Sphere, Cylinder, RayMesh> geometry;
};

struct SceneData {
  std::vector<Surface> surfaces;  // table, obstacles, object (last)
  AnyShape object = Sphere(1.0);
  io::TextureHints texture;
  SceneColours colours;
};

namespace {

// Nearest hit of o + t d, t in (t_min, t_max), in the surface's frame: t and the outward normal.
bool hit_box(const Vec3& h, const Vec3& o, const Vec3& d, double t_min, double t_max, double& t,
             Vec3& n) {
  double lo = t_min, hi = t_max;
  int axis = -1;
  double sign = 0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (std::abs(o[i]) > h[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double t0 = (-h[i] - o[i]) * inv, t1 = (h[i] - o[i]) * inv;
    double s = -1.0;  // entering through the -i face when d_i > 0
    if (t0 > t1) std::swap(t0, t1), s = 1.0;
    if (t0 > lo) lo = t0, axis = i, sign = s;
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  if (axis < 0) return false;  // the origin is inside: not a visible surface
  t = lo;
  n = Vec3::Zero();
  n[axis] = sign;
  return true;
}

bool hit_sphere(const Sphere& s, const Vec3& o, const Vec3& d, double t_min, double t_max,
                double& t, Vec3& n) {
  const double r = s.radius();
  const double b = o.dot(d), c = o.squaredNorm() - r * r;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double tt = -b - std::sqrt(disc);
  if (!(tt > t_min && tt < t_max)) return false;
  t = tt;
  n = (o + tt * d) / r;
  return true;
}

bool hit_cylinder(const Cylinder& cyl, const Vec3& o, const Vec3& d, double t_min, double t_max,
                  double& t, Vec3& n) {
  const double r = cyl.radius(), h = 0.5 * cyl.height();
  bool found = false;
  double best = t_max;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 0) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double tt = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + tt * d.z();
      if (tt > t_min && tt < best && std::abs(z) <= h) {
        best = tt, found = true;
        n = Vec3(o.x() + tt * d.x(), o.y() + tt * d.y(), 0.0) / r;
      }
    }
  }
  if (d.z() != 0) {
    for (double s : {-1.0, 1.0}) {
      const double tt = (s * h - o.z()) / d.z();
      if (!(tt > t_min && tt < best)) continue;
      if (s * d.z() > 0) continue;  // the cap's back side
      const double x = o.x() + tt * d.x(), y = o.y() + tt * d.y();
      if (x * x + y * y <= r * r) best = tt, found = true, n = Vec3(0, 0, s);
    }
  }
  if (found) t = best;
  return found;
}

struct Hit {
  const Surface* surface = nullptr;
  double t = kInf;
  Vec3 local_point, local_normal;
};

// Nearest surface along the world ray; any_hit stops at the first one (shadow rays).
Hit cast_ray(const SceneData& s, const Vec3& o, const Vec3& d, double t_max, bool any_hit) {
  Hit best;
  best.t = t_max;
  for (const Surface& surf : s.surfaces) {
    const Vec3 lo = surf.pose.inverse_apply(o);
    const Vec3 ld = surf.pose.rotation.conjugate() * d;
    double t = 0;
    Vec3 n;
    const double t_min = 0.0;
    const bool h = std::visit(
        [&](const auto& g) {
          using G = std::decay_t<decltype(g)>;
          if constexpr (std::is_same_v<G, Vec3>)
            return hit_box(g, lo, ld, t_min, best.t, t, n);
          else if constexpr (std::is_same_v<G, Sphere>)
            return hit_sphere(g, lo, ld, t_min, best.t, t, n);
          else if constexpr (std::is_same_v<G, Cylinder>)
            return hit_cylinder(g, lo, ld, t_min, best.t, t, n);
          else
            return g.intersect(lo, ld, t_min, best.t, t, n);
        },
        surf.geometry);
    if (h) {
      best.surface = &surf, best.t = t, best.local_point = lo + t * ld, best.local_normal = n;
      if (any_hit) return best;
    }
  }
  return best;
}

Vec3 albedo_of(const SceneData& s, const Hit& h) {
  switch (h.surface->label) {
    case kObject:
      return detail::object_albedo(s.object, s.texture, h.local_point, h.local_normal);
    case kTable: {
      const double v = detail::value_noise(h.local_point / 0.02, kTableSalt);
      return s.colours.table * (1.0 + s.colours.table_noise * (2.0 * v - 1.0));
    }
    case kObstacle: {
      const double v = detail::value_noise(h.local_point / 0.02, kTableSalt + 1);
      return s.colours.obstacle * (1.0 + s.colours.table_noise * (2.0 * v - 1.0));
    }
    default:
      return s.colours.background;
  }
}

}  // namespace
}  // namespace detail

RenderScene::RenderScene(const io::Scene& scene, const AnyShape& shape,
                         const io::TextureHints& texture, const Pose& object_pose,
                         const SceneColours& colours) {
  auto d = std::make_shared<detail::SceneData>();
  d->object = shape;
  d->texture = texture;
  d->colours = colours;
  d->surfaces.push_back({kTable, scene.table.pose, 0.5 * scene.table.size});
  for (const io::SceneBox& b : scene.obstacles)
    d->surfaces.push_back({kObstacle, b.pose, 0.5 * b.size});
  detail::Surface obj;
  obj.label = kObject;
  obj.pose = object_pose;
  std::visit(
      [&](const auto& s) {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, Box>)
          obj.geometry = s.half_extents();
        else if constexpr (std::is_same_v<S, TriangleMesh>)
          obj.geometry.template emplace<detail::RayMesh>(s);
        else
          obj.geometry = s;
      },
      shape);
  // The object first: most primary rays that matter hit it, and shadow rays stop at it.
  d->surfaces.insert(d->surfaces.begin(), std::move(obj));
  data_ = std::move(d);
}

std::pair<Label, double> RenderScene::cast(const Vec3& origin, const Vec3& direction) const {
  const detail::Hit h = detail::cast_ray(*data_, origin, direction, detail::kInf, false);
  if (!h.surface) return {kBackground, detail::kInf};
  return {h.surface->label, h.t};
}

RenderedView render_view(const RenderScene& scene, const CameraView& camera, const RenderOptions& o,
                         int camera_index) {
  if (o.supersampling < 1 || o.supersampling > 8)
    throw std::invalid_argument("render: supersampling must be in [1, 8]");
  if (!(o.noise_sigma >= 0 && o.noise_sigma <= 50))
    throw std::invalid_argument("render: noise_sigma must be in [0, 50]");
  if (!(o.ambient >= 0 && o.ambient <= 1 && o.diffuse >= 0 && o.diffuse <= 1))
    throw std::invalid_argument("render: ambient and diffuse must be in [0, 1]");
  if (!(o.light_direction.norm() > 0) || !o.light_direction.allFinite())
    throw std::invalid_argument("render: light_direction must be a non-zero finite vector");
  check_intrinsics(camera.intrinsics, "render: camera");
  const detail::SceneData& s = scene.data();
  const robot::CameraIntrinsics& k = camera.intrinsics;
  const int w = k.width, h = k.height, n = o.supersampling;
  const Vec3 light = o.light_direction.normalized();
  const Vec3 centre = camera.pose.translation;
  const Mat3 rot = camera.pose.matrix();

  RenderedView out;
  out.image.width = w, out.image.height = h;
  out.image.rgb.assign(static_cast<std::size_t>(w) * h * 3, 0);
  out.labels.assign(static_cast<std::size_t>(w) * h, kBackground);
  const Rng base(o.seed);

  parallel_for(static_cast<std::size_t>(h), o.threads, [&](std::size_t row) {
    const int y = static_cast<int>(row);
    Rng noise = base.stream(static_cast<std::uint64_t>(camera_index) * 1000003ull + row);
    for (int x = 0; x < w; ++x) {
      Vec3 sum = Vec3::Zero();
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) {
          const Vec2 px(x + (sx + 0.5) / n - 0.5, y + (sy + 0.5) / n - 0.5);
          const Vec3 dir = rot * pixel_ray(k, px);
          const detail::Hit hit = detail::cast_ray(s, centre, dir, detail::kInf, false);
          if (!hit.surface) {
            sum += s.colours.background;
            continue;
          }
          const Vec3 albedo = detail::albedo_of(s, hit);
          const Vec3 normal = hit.surface->pose.rotation * hit.local_normal;
          double lambert = std::max(0.0, normal.dot(light));
          if (lambert > 0 && o.shadows) {
            const Vec3 p = centre + hit.t * dir + 1e-7 * normal;
            if (detail::cast_ray(s, p, light, detail::kInf, true).surface) lambert = 0;
          }
          sum += albedo * (o.ambient + o.diffuse * lambert);
        }
      sum /= static_cast<double>(n * n);
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      for (int c = 0; c < 3; ++c) {
        double v = 255.0 * sum[c];
        if (o.noise_sigma > 0) v += o.noise_sigma * noise.normal();
        out.image.rgb[3 * i + c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
      const Vec3 dir = rot * pixel_ray(k, Vec2(x, y));
      const detail::Hit hit = detail::cast_ray(s, centre, dir, detail::kInf, false);
      out.labels[i] = hit.surface ? hit.surface->label : kBackground;
    }
  });
  return out;
}

io::TextureHints default_texture() {
  io::TextureHints t;
  t.color = Vec3::Constant(0.75);
  io::TexturePatch p;
  p.pattern = "print";
  p.angle_deg = 180.0;
  p.cell = 0.004;
  t.patches.push_back(p);
  return t;
}

std::array<int, 4> table_roi(const io::SceneBox& table, const CameraView& camera, int inset,
                             const std::string& where,
                             const std::optional<std::array<int, 4>>& object, int object_margin) {
  // The pixels whose ray meets the table top's rectangle (the plane z = +h_z of the table
  // frame; occlusion by the object does not matter for the rectangle).
  const Vec3 h = 0.5 * table.size;
  const robot::CameraIntrinsics& k = camera.intrinsics;
  const Pose cam_in_table = table.pose.inverse() * camera.pose;
  const Mat3 rot = cam_in_table.matrix();
  const Vec3 o = cam_in_table.translation;
  const auto on_table = [&](int x, int y) {
    const Vec3 d = rot * pixel_ray(k, Vec2(x, y));
    if (!(d.z() * (h.z() - o.z()) > 0)) return false;  // the plane is not ahead
    const Vec3 p = o + ((h.z() - o.z()) / d.z()) * d;
    return std::abs(p.x()) <= h.x() && std::abs(p.y()) <= h.y();
  };
  // The largest axis-aligned rectangle of table-top pixels (the paper's "rectangle that
  // corresponds roughly to the tabletop": all of it lies on the table, so the table seen around
  // it teaches GrabCut the table's colour as background). Row by row, `height[x]` counts the
  // table pixels ending at this row in column x, and the largest rectangle under that histogram
  // is found with a stack of increasing heights.
  // With an object box, only rectangles holding the box grown by margin + inset count (the
  // largest such rectangle is a maximal one, which the scan below visits).
  int need_x0 = k.width, need_y0 = k.height, need_x1 = -1, need_y1 = -1;  // inclusive
  if (object) {
    const int grow = object_margin + inset;
    const std::array<int, 4>& b = *object;
    need_x0 = std::max(0, b[0] - grow), need_y0 = std::max(0, b[1] - grow);
    need_x1 = std::min(k.width - 1, b[0] + b[2] - 1 + grow);
    need_y1 = std::min(k.height - 1, b[1] + b[3] - 1 + grow);
  }
  const auto holds_object = [&](int x0, int y0, int x1, int y1) {
    return x0 <= need_x0 && y0 <= need_y0 && x1 >= need_x1 && y1 >= need_y1;
  };
  std::vector<int> height(std::size_t(k.width), 0);
  std::vector<int> stack;
  long best_area = 0;
  int bx = 0, by = 0, bw = 0, bh = 0;
  for (int y = 0; y < k.height; ++y) {
    for (int x = 0; x < k.width; ++x)
      height[std::size_t(x)] = on_table(x, y) ? height[std::size_t(x)] + 1 : 0;
    stack.clear();
    for (int x = 0; x <= k.width; ++x) {
      const int hx = x < k.width ? height[std::size_t(x)] : 0;
      while (!stack.empty() && height[std::size_t(stack.back())] >= hx) {
        const int top = height[std::size_t(stack.back())];
        stack.pop_back();
        const int left = stack.empty() ? 0 : stack.back() + 1;
        const long area = long(top) * (x - left);
        if (area > best_area && holds_object(left, y - top + 1, x - 1, y))
          best_area = area, bx = left, by = y - top + 1, bw = x - left, bh = top;
      }
      stack.push_back(x);
    }
  }
  if (best_area == 0 && object)
    throw InputError(where,
                     "no rectangle of table pixels in the left image holds the object's "
                     "silhouette with a " +
                         std::to_string(object_margin) + "-pixel margin and the " +
                         std::to_string(inset) +
                         "-pixel inset (is the object at the table's edge?)");
  if (best_area == 0) throw InputError(where, "the table top is not in the left image");
  if (bw <= 2 * inset || bh <= 2 * inset)
    throw InputError(where, "the table top covers too little of the left image for a " +
                                std::to_string(inset) + "-pixel inset");
  return {bx + inset, by + inset, bw - 2 * inset, bh - 2 * inset};
}

std::optional<std::array<int, 4>> object_silhouette_box(const RenderedView& view) {
  const int w = view.image.width, h = view.image.height;
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (view.labels[std::size_t(y * w + x)] == kObject)
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  if (x1 < 0) return std::nullopt;
  return std::array<int, 4>{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

std::array<int, 4> scene_table_roi(const io::SceneBox& table, const CameraView& left,
                                   const RenderedView& left_view, const std::string& where) {
  return table_roi(table, left, kRoiInset, where, object_silhouette_box(left_view),
                   kRoiObjectMargin);
}

}  // namespace ugrasp::render
