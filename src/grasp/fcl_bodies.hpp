// FCL geometry for the robot's bodies and the environment boxes. Private to src/grasp/.
//
// Every query uses FCL's own GJK (GST_INDEP): libccd's box-box distance is wrong in FCL 0.7
// (FCL issue #508), and the hand's palm is a box.
#pragma once

#include <fcl/fcl.h>

#include <array>
#include <memory>

#include "ugrasp/grasp/hand_geometry.hpp"

namespace ugrasp::grasp::detail {

using FclShape = std::shared_ptr<fcl::CollisionGeometryd>;

/// A capsule along local z of length |b - a| centred at the origin (a sphere when a = b), and
/// the transform that puts it on segment a-b.
FclShape fcl_capsule(double radius, double length);
fcl::Transform3d capsule_transform(const Vec3& a, const Vec3& b);
FclShape fcl_box(const Vec3& size);

/// An FCL geometry with the transform that places it in the world.
struct PlacedGeometry {
  FclShape geometry;
  fcl::Transform3d transform;
};
PlacedGeometry placed(const Body& body);

inline fcl::DistanceRequestd distance_request(bool nearest_points, bool signed_distance) {
  fcl::DistanceRequestd req(nearest_points);
  req.enable_signed_distance = signed_distance;
  req.gjk_solver_type = fcl::GST_INDEP;
  req.distance_tolerance = 1e-9;
  return req;
}

/// Distance between two placed geometries, negative by the penetration depth when they overlap.
/// (FCL's own signed distance asserts inside libfcl when its contact query reports no depth, so
/// the depth comes from collide()'s contacts here; an overlap without a reported depth is 0.)
/// With `nearest`, the two nearest points (world frame; equal at the deepest contact).
double signed_distance(const fcl::CollisionGeometryd* g1, const fcl::Transform3d& t1,
                       const fcl::CollisionGeometryd* g2, const fcl::Transform3d& t2,
                       std::array<Vec3, 2>* nearest = nullptr);

}  // namespace ugrasp::grasp::detail
