// The shape seen from its centre (docs/estimate.md "Model frame and centre"): the estimate samples
// and measures poses of a frame at the model's centre c, not of the model's own frame, because
// V_0 is a ball about the cloud's barycentre and a scanned model's origin can lie 25 cm from its
// geometry, outside that ball. The results are converted back to the model's frame:
//
//   X_model = X_centre · T(−c)   (R, t) ↦ (R, t − R·c),   since p_model = p_centre + c.
//
// c is the bounding-box centre moved into the fixed set of the shape's symmetry group (the
// group average of the box centre, then projected onto a continuous axis; the origin for an
// isotropic shape), so the symmetries stay rotations about the new origin. A shape whose box is
// centred on its origin has c = 0 exactly and is used as it is (bit-identical results).
//
// Thread-safety: CentredShape is as thread-safe as the shape it wraps. Lifetime: it refers to
// the wrapped shape, which must outlive it.
#pragma once

#include <algorithm>
#include <cmath>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

/// `box_centre` moved into the fixed set of `symmetry` (see the file comment).
Vec3 symmetric_centre(const Vec3& box_centre, const Symmetry& symmetry);

/// The model's centre c in its own frame: where the estimate puts its frame's origin.
template <Shape S>
Vec3 model_centre(const S& shape) {
  return symmetric_centre(shape.bounding_box().center(), shape.symmetry());
}

/// A pose of the centre frame as a pose of the model frame: X · T(−c).
inline Pose centre_to_model(const Pose& x, const Vec3& centre) {
  return Pose(x.rotation, x.translation - x.rotation * centre);
}
/// The inverse: a pose of the model frame as a pose of the centre frame, X · T(c).
inline Pose model_to_centre(const Pose& x, const Vec3& centre) {
  return Pose(x.rotation, x.translation + x.rotation * centre);
}

/// `shape` in a frame whose origin is the model point `centre`: p_centred = p_model − centre.
template <Shape S>
class CentredShape {
 public:
  CentredShape(const S& shape, const Vec3& centre)
      : shape_(&shape), centre_(centre), symmetry_(shape.symmetry()) {
    const Eigen::AlignedBox3d b = shape.bounding_box();
    box_ = Eigen::AlignedBox3d(b.min() - centre, b.max() - centre);
    // A sphere about `centre` enclosing the box (and so the shape), or the shape's own sphere
    // moved by |c|, whichever is smaller.
    radius_ = std::min(0.5 * b.diagonal().norm() + (b.center() - centre).norm(),
                       shape.bounding_radius() + centre.norm());
  }

  SurfacePoint closest(const Vec3& q) const { return shifted(shape_->closest(q + centre_)); }
  SurfacePoint closest_visible(const Vec3& q, const Vec3& viewpoint) const {
    return shifted(shape_->closest_visible(q + centre_, viewpoint + centre_));
  }
  SurfacePoint sample_surface(Rng& rng) const { return shifted(shape_->sample_surface(rng)); }
  double area() const { return shape_->area(); }
  double bounding_radius() const { return radius_; }
  Eigen::AlignedBox3d bounding_box() const { return box_; }
  const Symmetry& symmetry() const { return symmetry_; }

  const Vec3& centre() const { return centre_; }
  const S& model() const { return *shape_; }

 private:
  SurfacePoint shifted(SurfacePoint p) const {
    p.point -= centre_;
    return p;
  }

  const S* shape_;
  Vec3 centre_;
  Symmetry symmetry_;
  Eigen::AlignedBox3d box_;
  double radius_ = 0.0;
};

}  // namespace ugrasp::estimate

namespace ugrasp {
template <class S>
inline constexpr bool kCostlyQueries<estimate::CentredShape<S>> = kCostlyQueries<S>;
}  // namespace ugrasp
