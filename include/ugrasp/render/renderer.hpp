// A ray-casting renderer of tabletop scenes for the stereo chain (paper §5.1, Fig. 10, 13, 16, 18):
// the object of a scene at its ground-truth pose on the table box, the obstacle boxes, and a
// plain background behind the table, seen through one camera of camera.hpp.
//
// Per pixel, `supersampling`² rays through a regular sub-pixel grid (deterministic antialiasing)
// are cast from the camera centre along pixel_ray() of the sub-pixel's distorted position, so
// the image carries the lens distortion. Each ray's nearest surface is found with exact analytic
// queries in the surface's own frame (slab test for boxes, quadratic for the sphere, side
// quadratic and caps for the cylinder, Möller-Trumbore triangles under a bounding-volume
// hierarchy for meshes). Its colour is Lambertian under one directional light plus an ambient
// term,
//   c = albedo · (ambient + diffuse · max(0, n·l) · lit),
// lit = 0 where a shadow ray towards the light hits another surface; the samples are averaged,
// scaled to 0-255, and Gaussian sensor noise of `noise_sigma` grey levels is added per channel.
// Albedo comes from procedural textures fixed in each surface's frame (the object file's texture
// hints: checker, stripes, print, noise; docs/render.md "Textures"), so features
// move with the object and fall where the print is. The table is uniform with a faint
// low-amplitude noise; misses take the background colour.
//
// Determinism: the noise of row y of camera `camera_index` is drawn from Rng(seed).stream keyed
// by (camera_index, y), rows are rendered with ugrasp::parallel_for into their own slots: the
// bytes depend only on the inputs and the seed, never on the thread count.
//
// Thread-safety: a RenderScene is immutable once built; render_view may run concurrently on one
// scene. Lifetime: a RenderScene owns copies of its shapes (meshes share their geometry).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/render/camera.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::render {

struct RenderOptions {
  /// Rays per pixel along each axis (n² samples on a regular grid at offsets (i + 0.5)/n - 0.5).
  /// Range [1, 8]; default 2 (4 samples): edges get 5 grey steps, enough for sub-pixel feature
  /// positions without the cost of more.
  int supersampling = 2;
  /// Standard deviation of the additive Gaussian sensor noise, grey levels of 255, per channel
  /// and pixel. Range [0, 50]; default 2.0, the order of a machine-vision CMOS sensor's temporal
  /// noise at mid grey (EMVA 1288 datasheets of VGA sensors: 1-3 DN at 8 bits).
  double noise_sigma = 2.0;
  /// Seed of the sensor noise. Any value.
  std::uint64_t seed = 1;
  /// Direction towards the directional light, world frame (normalised on use). Default
  /// (0.3, -0.2, 1): from above, slightly behind the robot and to its left, like a ceiling lamp
  /// over the robot, so the faces towards the cameras are lit and shadows fall forward-right.
  Vec3 light_direction = Vec3(0.3, -0.2, 1.0);
  /// Ambient fraction of the albedo that is seen everywhere, range [0, 1]; default 0.35.
  double ambient = 0.35;
  /// Diffuse weight of the directional light, range [0, 1]; default 0.65 (ambient + diffuse = 1:
  /// a surface facing the light shows its albedo).
  double diffuse = 0.65;
  /// Cast shadows (one shadow ray per sample).
  bool shadows = true;
  /// Worker threads for rows (0 = all cores). The image does not depend on it.
  unsigned threads = 0;
};

/// Colours of the surfaces that are not the object (albedo, RGB in [0, 1]).
struct SceneColours {
  /// Table: a light grey-beige, uniform (the paper's table top; GrabCut's background).
  Vec3 table = Vec3(0.62, 0.60, 0.55);
  /// Relative amplitude of the table's faint value noise (cell 2 cm): albedo · (1 ± amplitude).
  /// Range [0, 0.1]; default 0.015 (about ±2 grey levels): smooth and below the sensor noise, so it
  /// gives SIFT no corners.
  double table_noise = 0.015;
  /// Background (every ray that misses the table, obstacles and object): a dark blue-grey.
  Vec3 background = Vec3(0.18, 0.22, 0.32);
  /// Obstacles: a muted green.
  Vec3 obstacle = Vec3(0.35, 0.50, 0.35);
};

/// Pixel labels of a rendered view (the surface the centre ray of the pixel hits).
enum Label : std::uint8_t { kBackground = 0, kTable = 1, kObject = 2, kObstacle = 3 };

/// 8-bit RGB, rows top to bottom, 3 bytes per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

struct RenderedView {
  RgbImage image;
  /// One Label per pixel (row-major), from the ray through the pixel centre (no noise).
  std::vector<std::uint8_t> labels;
};

namespace detail {
struct SceneData;  // src/render/renderer.cpp
}

/// What is drawn: the table and obstacles of a scene and the object at a pose, textured.
class RenderScene {
 public:
  /// The object `shape` with `texture` at `object_pose` (the scene's truth) in the scene's
  /// table and obstacles.
  RenderScene(const io::Scene& scene, const AnyShape& shape, const io::TextureHints& texture,
              const Pose& object_pose, const SceneColours& colours = {});

  /// The label and distance of the first surface along the ray (origin, unit direction);
  /// kBackground and +inf when it hits nothing.
  std::pair<Label, double> cast(const Vec3& origin, const Vec3& direction) const;

  const detail::SceneData& data() const { return *data_; }

 private:
  std::shared_ptr<const detail::SceneData> data_;
};

/// Renders one camera. `camera_index` (0 left, 1 right) keys the noise streams. Throws
/// std::invalid_argument for options out of range.
RenderedView render_view(const RenderScene& scene, const CameraView& camera,
                         const RenderOptions& options, int camera_index);

/// Texture hints for an object given by an inline SPEC (no object file): print all over in black
/// and white on light grey, so that stereo finds features on every side.
io::TextureHints default_texture();

/// The table rectangle of the left image, [x, y, w, h] (paper §5.1: "a rectangle in the images
/// that corresponds roughly to the tabletop"): the largest axis-aligned rectangle of pixels whose
/// rays meet the table top (occlusion ignored), inset by `inset` pixels on every side. All of it
/// lies on the table, and table is seen all around it, so GrabCut, which takes what is outside
/// the rectangle as background, learns the table's colour as background.
///
/// With `object` ([x, y, w, h], the object's silhouette box in the left image) the rectangle is
/// the largest one of table pixels that, after the inset, still contains that box grown by
/// `object_margin` pixels (clipped to the image): the object then lies clear of the band along
/// the rectangle's contour that segmentation drops (vision::SegmentationOptions::contour_band),
/// whatever the table's outline in the image. Without it the largest rectangle may end on the
/// object's lowest row when the table's near edge crosses the image.
///
/// Throws InputError(where, ...) when the table top is not in the image, the rectangle is empty
/// after the inset, or no rectangle of table pixels holds the grown object box (an object at the
/// table's edge in the image).
std::array<int, 4> table_roi(const io::SceneBox& table, const CameraView& camera, int inset,
                             const std::string& where,
                             const std::optional<std::array<int, 4>>& object = std::nullopt,
                             int object_margin = 0);

/// The bounding box [x, y, w, h] of the pixels labelled kObject (centre-ray labels) in `view`;
/// nullopt when the object is not in the image.
std::optional<std::array<int, 4>> object_silhouette_box(const RenderedView& view);

/// The rendered scenes' rectangle (`ugrasp render`, `ugrasp eval --stereo`): table_roi with the
/// kRoiInset inset, holding the object's silhouette in `left_view` (the view rendered through
/// `left`) with a kRoiObjectMargin margin; the plain largest table rectangle when the object is
/// not in the image. Throws table_roi's InputError(where, ...).
std::array<int, 4> scene_table_roi(const io::SceneBox& table, const CameraView& left,
                                   const RenderedView& left_view, const std::string& where);

/// Margin kept around the object's silhouette box inside the rendered scenes' rectangle, pixels:
/// twice the segmentation's 12-px contour band, so GrabCut also sees table around the object
/// inside the rectangle.
inline constexpr int kRoiObjectMargin = 24;

/// Default inset of table_roi, pixels: 2.5 % of the 640-pixel width.
inline constexpr int kRoiInset = 16;

}  // namespace ugrasp::render
