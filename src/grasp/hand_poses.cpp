// Candidate hand poses (include/ugrasp/grasp/hand_poses.hpp).
#include "ugrasp/grasp/hand_poses.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace ugrasp::grasp {
namespace {

// A unit vector perpendicular to u (the world axis least aligned with it, made orthogonal).
Vec3 perpendicular(const Vec3& u) {
  Vec3 axis = Vec3::UnitX();
  if (std::abs(u.y()) < std::abs(u.dot(axis))) axis = Vec3::UnitY();
  if (std::abs(u.z()) < std::abs(u.dot(axis))) axis = Vec3::UnitZ();
  return (axis - axis.dot(u) * u).normalized();
}

std::vector<std::pair<std::string, Vec3>> axis_directions(const char* suffix) {
  std::vector<std::pair<std::string, Vec3>> out;
  const char* names[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    for (int sign : {1, -1}) {
      // The palm moves along -n to reach the face whose outward normal is n.
      const Vec3 n = sign * Vec3::Unit(k);
      out.emplace_back(std::string(sign > 0 ? "+" : "-") + names[k] + suffix, -n);
    }
  return out;
}

}  // namespace

Pose candidate_frame(const AnyShape& shape, const Pose& object_pose) {
  if (std::holds_alternative<Sphere>(shape)) return Pose(Quat::Identity(), object_pose.translation);
  if (std::holds_alternative<Cylinder>(shape)) {
    const Vec3 axis = object_pose.rotation * Vec3::UnitZ();
    const Vec3 x = perpendicular(axis);
    Mat3 r;
    r << x, axis.cross(x), axis;
    return Pose(Quat(r), object_pose.translation);
  }
  return object_pose;
}

std::vector<std::pair<std::string, Vec3>> main_directions(const AnyShape& shape,
                                                          const HandPoseOptions& o) {
  if (o.radial_directions < 1 || o.radial_directions > 72)
    throw std::invalid_argument("radial_directions outside [1, 72]");
  if (std::holds_alternative<Box>(shape)) return axis_directions(" face");
  if (std::holds_alternative<Cylinder>(shape)) {
    std::vector<std::pair<std::string, Vec3>> out = {{"+z cap", -Vec3::UnitZ()},
                                                     {"-z cap", Vec3::UnitZ()}};
    for (int j = 0; j < o.radial_directions; ++j) {
      const double phi = 2.0 * kPi * j / o.radial_directions;
      out.emplace_back("side " + std::to_string(j), -Vec3(std::cos(phi), std::sin(phi), 0.0));
    }
    return out;
  }
  if (std::holds_alternative<Sphere>(shape)) {
    auto out = axis_directions("");
    for (int k = 0; k < 8; ++k) {
      const Vec3 d((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
      out.emplace_back("diagonal " + std::to_string(k), -d.normalized());
    }
    return out;
  }
  // Mesh: principal axes of the surface's area-weighted second moment.
  const auto& mesh = std::get<TriangleMesh>(shape);
  const auto& v = mesh.vertices();
  double area = 0.0;
  Vec3 c = Vec3::Zero();
  for (const auto& t : mesh.triangles()) {
    const Vec3 a = v[t[0]], b = v[t[1]], d = v[t[2]];
    const double w = 0.5 * (b - a).cross(d - a).norm();
    area += w;
    c += w * (a + b + d) / 3.0;
  }
  c /= area;
  Mat3 m = Mat3::Zero();
  for (const auto& t : mesh.triangles()) {
    const Vec3 a = v[t[0]] - c, b = v[t[1]] - c, d = v[t[2]] - c;
    const double w = 0.5 * (b - a).cross(d - a).norm();
    // Exact second moment of a triangle (uniform density): (area / 12) (Σ vv^T + s s^T).
    const Vec3 s = a + b + d;
    m += (w / 12.0) *
         (a * a.transpose() + b * b.transpose() + d * d.transpose() + s * s.transpose());
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(m);
  std::vector<std::pair<std::string, Vec3>> out;
  for (int k = 2; k >= 0; --k)
    for (int sign : {1, -1})
      out.emplace_back(std::string("principal ") + (sign > 0 ? "+" : "-") + std::to_string(3 - k),
                       -sign * eig.eigenvectors().col(k).normalized());
  return out;
}

double support(const AnyShape& shape, const Vec3& u) {
  if (const auto* b = std::get_if<Box>(&shape)) return b->half_extents().dot(u.cwiseAbs());
  if (const auto* c = std::get_if<Cylinder>(&shape))
    return c->radius() * std::hypot(u.x(), u.y()) + 0.5 * c->height() * std::abs(u.z());
  if (const auto* s = std::get_if<Sphere>(&shape)) return s->radius() * u.norm();
  double h = -1e300;
  for (const auto& p : std::get<TriangleMesh>(shape).vertices()) h = std::max(h, p.dot(u));
  return h;
}

Pose hand_pose_for(const AnyShape& shape, const robot::HandGraspSpec& hand, const Vec3& approach,
                   const Vec3& closing, double standoff, double lateral) {
  // R maps the palm basis [closing, approach × closing, approach] onto the wanted one.
  Mat3 palm_basis, world_basis;
  palm_basis << hand.closing, hand.approach.cross(hand.closing), hand.approach;
  world_basis << closing, approach.cross(closing), approach;
  const Mat3 r = world_basis * palm_basis.transpose();
  // The palm plane sits `standoff` before the object's extreme point along -approach; the grasp
  // centre's in-plane part lands on the approach line through the origin, moved by `lateral`.
  const double reach = support(shape, -approach);
  const Vec3 centre_in_plane = hand.centre - hand.centre.dot(hand.approach) * hand.approach;
  const Vec3 origin = -(reach + standoff) * approach - r * centre_in_plane + lateral * closing;
  return Pose(Quat(r), origin);
}

std::vector<HandPoseCandidate> sample_hand_poses(const AnyShape& shape, const Pose& object_pose,
                                                 const robot::HandGraspSpec& hand,
                                                 const HandPoseOptions& o) {
  if (o.rolls < 1 || o.rolls > 72) throw std::invalid_argument("rolls outside [1, 72]");
  for (double s : o.standoffs)
    if (!(s >= 0.0) || !std::isfinite(s)) throw std::invalid_argument("standoffs must be >= 0");
  for (double l : o.lateral_offsets)
    if (!std::isfinite(l)) throw std::invalid_argument("lateral offsets must be finite");
  const Pose frame = candidate_frame(shape, object_pose);
  std::vector<HandPoseCandidate> out;
  for (const auto& [name, a] : main_directions(shape, o)) {
    const Vec3 base = perpendicular(a);
    for (int k = 0; k < o.rolls; ++k) {
      const double roll = 2.0 * kPi * k / o.rolls;
      const Vec3 closing = Eigen::AngleAxisd(roll, a) * base;
      for (double standoff : o.standoffs)
        for (double lateral : o.lateral_offsets) {
          const Pose local = hand_pose_for(shape, hand, a, closing, standoff, lateral);
          out.push_back({frame * local, frame.rotation * a, name, roll, standoff, lateral});
        }
    }
  }
  return out;
}

}  // namespace ugrasp::grasp
