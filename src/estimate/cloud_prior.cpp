// Voxel thinning and the scene prior (include/ugrasp/estimate/cloud_prior.hpp).
#include "ugrasp/estimate/cloud_prior.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "ugrasp/core/random.hpp"

namespace ugrasp::estimate {
ThinnedCloud thin_cloud(const std::vector<Vec3>& points, std::size_t max_points) {
  ThinnedCloud out;
  if (max_points == 0 || points.size() <= max_points) {
    out.points = points;
    return out;
  }
  // Selection sampling (Knuth, TAOCP vol. 2, Algorithm S): each point is kept with probability
  // (still needed) / (still to see), exactly max_points in all, in cloud order.
  Rng rng(0x7417);
  std::size_t needed = max_points;
  for (std::size_t i = 0; i < points.size() && needed > 0; ++i) {
    const double left = static_cast<double>(points.size() - i);
    if (rng.uniform() * left < static_cast<double>(needed)) {
      out.points.push_back(points[i]);
      --needed;
    }
  }
  out.thinned = true;
  return out;
}

double signed_distance(const PriorBox& box, const Vec3& p) {
  const Vec3 q = box.pose.rotation.conjugate() * (p - box.pose.translation);
  const Vec3 d = q.cwiseAbs() - 0.5 * box.size;
  const double outside = d.cwiseMax(0.0).norm();
  const double inside = std::min(d.maxCoeff(), 0.0);
  return outside + inside;
}

std::vector<std::size_t> points_off_boxes(const std::vector<Vec3>& points,
                                          const std::vector<PriorBox>& boxes, double margin) {
  std::vector<std::size_t> keep;
  keep.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    bool near = false;
    for (const PriorBox& b : boxes) near = near || signed_distance(b, points[i]) <= margin;
    if (!near) keep.push_back(i);
  }
  return keep;
}

PenetrationTest::PenetrationTest(std::vector<Vec3> samples, double bounding_radius,
                                 std::vector<PriorBox> boxes, double tolerance)
    : samples_(std::move(samples)),
      radius_(bounding_radius),
      boxes_(std::move(boxes)),
      tolerance_(tolerance) {
  for (const PriorBox& b : boxes_) {
    box_rt_.push_back(b.pose.matrix().transpose());
    inner_half_.push_back((0.5 * b.size - Vec3::Constant(tolerance_)).cwiseMax(0.0));
  }
}

bool PenetrationTest::penetrates(const Pose& pose) const {
  const Mat3 r = pose.matrix();
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const Vec3& half = inner_half_[b];
    if (!(half.minCoeff() > 0.0)) continue;  // thinner than twice the tolerance
    const Vec3 c = box_rt_[b] * (pose.translation - boxes_[b].pose.translation);
    // The object lies within radius_ of its origin: no sample can reach the inner box.
    if (((c.cwiseAbs() - half).cwiseMax(0.0)).norm() > radius_) continue;
    const Mat3 m = box_rt_[b] * r;
    for (const Vec3& s : samples_) {
      const Vec3 q = m * s + c;
      if (std::abs(q.x()) < half.x() && std::abs(q.y()) < half.y() && std::abs(q.z()) < half.z())
        return true;
    }
  }
  return false;
}

}  // namespace ugrasp::estimate
