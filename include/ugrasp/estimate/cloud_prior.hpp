// What is known about a cloud before its pose is estimated: a random thinning of dense clouds
// and the scene (table, obstacles) as a prior, the inputs of estimate_pose beyond Eq. (4)–(6).
//
//  - Thinning: a cloud of more than `max_points` points is replaced by a uniform random subset
//    of `max_points` of its points (fixed seed, cloud order kept). Each kept point is a genuine
//    measurement, so the noise model of Eq. (4) still holds: the thinned cloud carries less
//    information than the dense one (its posterior is broader, never narrower), and the
//    likelihood's cost is bounded. Not a voxel grid: with cells comparable to σ the cells cut
//    a noisy surface into layers whose centroids sit ~σ off it (measured on a 10 000-point box
//    cloud, σ = 5 mm, 8.8 mm cells: mean kept residual potential 1.25 per point at the best
//    pose, against 0.41 for the raw points), which the χ² verdict and the estimate then see.
//  - Scene: boxes known exactly (the scene file's table and obstacles). A point within
//    `surface_sigmas`·σ of a box, or inside it, is not an object point and is removed before the
//    estimate (segmentation leftovers are mostly table points). A pose that puts the object
//    into a box deeper than `penetration_tolerance` gets no weight (potential +∞): the object
//    cannot be inside the table. Penetration is tested on a fixed set of surface samples of the
//    object (deterministic, `surface_samples` of them), so a part thinner than their spacing
//    may enter a box unseen.
//
// Thread-safety: the functions are pure; a PenetrationTest is immutable and its const
// methods may run concurrently. Lifetime: results own their data; nothing refers to the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

struct ThinningOptions {
  /// Clouds with more points than this are thinned to this many. Range >= 3; 0
  /// never thins. Default 400: a 100 000-point cloud then estimates in well under 1 s on two
  /// cores (docs/estimate.md), and 400 centroids of a tabletop object's visible surface (a few
  /// mm apart) fix its pose far below the final δ-ball's 3 mm / 3°.
  std::size_t max_points = 400;
};

struct ThinnedCloud {
  std::vector<Vec3> points;
  bool thinned = false;
};

/// The thinning above (points unchanged when there are at most max_points, or when max_points
/// is 0). Deterministic: the same cloud gives the same subset.
ThinnedCloud thin_cloud(const std::vector<Vec3>& points, std::size_t max_points);

/// A box known exactly (a scene's table or obstacle): centre pose and full side lengths (m).
struct PriorBox {
  std::string name;
  Pose pose;
  Vec3 size = Vec3::Zero();
};

struct ScenePrior {
  /// The table and obstacles, world frame. Empty: no scene prior (the default).
  std::vector<PriorBox> boxes;
  /// A point within this many standard deviations of the sensor (its largest, along the
  /// viewing ray when stretched) of a box's surface, or inside a box, is removed. Range
  /// [0, 100]; default 3 (99.7 % of a table's points at σ = 5 mm; the price: the object's own
  /// points within 15 mm of the table top go too).
  double surface_sigmas = 3.0;
  /// A pose whose object surface samples enter a box deeper than this (m) gets no weight.
  /// Range [0, 1]; default 5 mm: the final δ-ball (3 mm, 3°) about a pose resting on the table
  /// tilts a 10 cm object's corners by ~3 mm, and those poses must keep their weight.
  double penetration_tolerance = 0.005;
  /// Surface samples of the object for the penetration test. Range [1, 100000]; default 256
  /// (spacing ~7 mm on the 55×35×85 mm box).
  std::size_t surface_samples = 256;
};

/// Signed distance from `p` (world) to the box: negative inside.
double signed_distance(const PriorBox& box, const Vec3& p);

/// Indices of the points that are not within `margin` of any box (nor inside one), in order.
std::vector<std::size_t> points_off_boxes(const std::vector<Vec3>& points,
                                          const std::vector<PriorBox>& boxes, double margin);

/// Whether a pose puts the object (its surface samples, object frame) into a box.
class PenetrationTest {
 public:
  PenetrationTest(std::vector<Vec3> samples, double bounding_radius, std::vector<PriorBox> boxes,
                  double tolerance);
  /// True when some sample lies inside some box by more than the tolerance.
  bool penetrates(const Pose& pose) const;
  bool empty() const { return boxes_.empty(); }

 private:
  std::vector<Vec3> samples_;
  double radius_ = 0.0;
  std::vector<PriorBox> boxes_;
  std::vector<Mat3> box_rt_;      // box rotation transposed
  std::vector<Vec3> inner_half_;  // half sizes minus the tolerance
  double tolerance_ = 0.0;
};

/// `count` surface points of `shape` (object frame) from a fixed seed.
template <Shape S>
std::vector<Vec3> object_surface_samples(const S& shape, std::size_t count,
                                         std::uint64_t seed = 0x5eed) {
  Rng rng(seed);
  std::vector<Vec3> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) out.push_back(shape.sample_surface(rng).point);
  return out;
}

}  // namespace ugrasp::estimate
