// World-frame bodies of the hand and of an arm chain (include/ugrasp/grasp/hand_geometry.hpp).
#include "ugrasp/grasp/hand_geometry.hpp"

#include "fcl_bodies.hpp"

namespace ugrasp::grasp {
namespace detail {

FclShape fcl_capsule(double radius, double length) {
  if (length <= 1e-12) return std::make_shared<fcl::Sphered>(radius);
  return std::make_shared<fcl::Capsuled>(radius, length);
}

fcl::Transform3d capsule_transform(const Vec3& a, const Vec3& b) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.translation() = 0.5 * (a + b);
  const Vec3 axis = b - a;
  if (axis.norm() > 1e-12)
    t.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
  return t;
}

FclShape fcl_box(const Vec3& size) {
  return std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
}

PlacedGeometry placed(const Body& body) {
  if (const auto* c = std::get_if<WorldCapsule>(&body.geometry))
    return {fcl_capsule(c->radius, (c->b - c->a).norm()), capsule_transform(c->a, c->b)};
  const auto& box = std::get<WorldBox>(body.geometry);
  return {fcl_box(box.size), box.pose.isometry()};
}

double signed_distance(const fcl::CollisionGeometryd* g1, const fcl::Transform3d& t1,
                       const fcl::CollisionGeometryd* g2, const fcl::Transform3d& t2,
                       std::array<Vec3, 2>* nearest) {
  fcl::DistanceResultd res;
  fcl::distance(g1, t1, g2, t2, distance_request(nearest != nullptr, false), res);
  if (res.min_distance > 0.0) {
    if (nearest) *nearest = {res.nearest_points[0], res.nearest_points[1]};
    return res.min_distance;
  }
  fcl::CollisionRequestd creq(8, true);
  creq.gjk_solver_type = fcl::GST_INDEP;
  fcl::CollisionResultd cres;
  fcl::collide(g1, t1, g2, t2, creq, cres);
  double depth = 0.0;
  Vec3 at = 0.5 * (t1.translation() + t2.translation());
  for (std::size_t i = 0; i < cres.numContacts(); ++i) {
    const auto& c = cres.getContact(i);
    if (c.penetration_depth > depth) {
      depth = c.penetration_depth;
      at = c.pos;
    }
  }
  if (nearest) *nearest = {at, at};
  return -depth;
}

}  // namespace detail

void place_shapes(const std::vector<robot::CollisionShape>& shapes, const robot::FrameList& frames,
                  int finger, std::vector<Body>& out) {
  int index = 0;
  for (const auto& s : shapes) {
    const robot::Transform& f = frames.at(s.frame);
    Body body{s.name, finger, index++, {}};
    if (const auto* c = std::get_if<robot::Capsule>(&s.geometry)) {
      body.geometry = WorldCapsule{f * c->a, f * c->b, c->radius};
    } else {
      const auto& b = std::get<robot::Box>(s.geometry);
      body.geometry = WorldBox{Pose::from_isometry(f) * b.pose, b.size};
    }
    out.push_back(std::move(body));
  }
}

std::vector<Body> posed_hand(const robot::Hand& hand, const Pose& palm,
                             const robot::JointVector& motors) {
  std::vector<Body> out;
  const robot::Transform world_palm = palm.isometry();
  place_shapes(hand.palm_collision(), robot::FrameList{world_palm}, -1, out);
  robot::FrameList frames;
  for (int f = 0; f < hand.num_fingers(); ++f) {
    hand.finger_frames(f, motors, frames);
    for (auto& fr : frames) fr = world_palm * fr;
    place_shapes(hand.fingers()[f].chain.collision(), frames, f, out);
  }
  return out;
}

std::vector<Body> posed_chain(const robot::KinematicChain& chain, const robot::JointVector& q) {
  std::vector<Body> out;
  place_shapes(chain.collision(), chain.frames(q), -1, out);
  return out;
}

bool allowed_self_contact(const Body& a, const Body& b) {
  if (a.finger >= 0 && a.finger == b.finger) return true;  // phalanges of one finger
  if (a.finger < 0 && b.finger < 0) return true;           // palm parts
  const Body& finger_body = a.finger >= 0 ? a : b;
  return (a.finger < 0 || b.finger < 0) && finger_body.index == 0;  // palm vs proximal
}

double body_distance(const Body& a, const Body& b) {
  const auto pa = detail::placed(a), pb = detail::placed(b);
  return detail::signed_distance(pa.geometry.get(), pa.transform, pb.geometry.get(), pb.transform);
}

std::vector<std::pair<int, int>> hand_self_collisions(const std::vector<Body>& bodies,
                                                      double clearance) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < bodies.size(); ++i)
    for (std::size_t j = i + 1; j < bodies.size(); ++j)
      if (!allowed_self_contact(bodies[i], bodies[j]) &&
          body_distance(bodies[i], bodies[j]) <= clearance)
        out.emplace_back(int(i), int(j));
  return out;
}

}  // namespace ugrasp::grasp
