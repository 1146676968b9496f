// Eq. (10) with exact distances and a bounding-sphere broad phase
// (include/ugrasp/plan/reach_cost.hpp).
#include "ugrasp/plan/reach_cost.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "../grasp/fcl_bodies.hpp"
#include "../grasp/segment_math.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/shape/fcl_geometry.hpp"

namespace ugrasp::plan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A robot body in the world: a capsule (segment a-b, radius r) or a box (pose, half sides),
// with its bounding sphere and its FCL geometry (shared, built once).
struct WorldBody {
  bool is_box = false;
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  double r = 0.0;
  Pose pose;
  Vec3 half = Vec3::Zero();
  Vec3 centre = Vec3::Zero();
  double bound = 0.0;
  const fcl::CollisionGeometryd* geometry = nullptr;
  int frame = 0;
};

// A body as attached to its frame (chain shapes) or to the palm (hand bodies, open posture).
struct LocalBody {
  bool is_box = false;
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  double r = 0.0;
  Pose pose;
  Vec3 half = Vec3::Zero();
  int frame = 0;  // chain frame; the tip for hand bodies
  grasp::detail::FclShape geometry;
};

struct EnvBox {
  Pose pose;
  Vec3 half;
  double bound = 0.0;
  grasp::detail::FclShape geometry;
};

double box_solid_distance(const Vec3& a, const Vec3& b, const Vec3& h) {
  return grasp::detail::min_along_segment(
      a, b, [&](const Vec3& p) { return (p.cwiseAbs() - h).cwiseMax(0.0).norm(); });
}

double fcl_distance(const fcl::CollisionGeometryd* g1, const fcl::Transform3d& t1,
                    const fcl::CollisionGeometryd* g2, const fcl::Transform3d& t2) {
  fcl::DistanceResultd res;
  fcl::distance(g1, t1, g2, t2, grasp::detail::distance_request(false, false), res);
  return res.min_distance;
}

fcl::Transform3d body_transform(const WorldBody& w) {
  return w.is_box ? w.pose.isometry() : grasp::detail::capsule_transform(w.a, w.b);
}

}  // namespace

struct ReachCost::Impl {
  robot::KinematicChain chain;
  std::vector<LocalBody> arm, hand;  // hand bodies in the palm frame, open posture
  std::optional<robot::Hand> hand_model;
  robot::JointVector open;
  AnyShape object;
  grasp::detail::FclShape object_geometry;  // primitive, or a mesh's convex hull
  bool object_is_mesh = false;
  Vec3 object_centre = Vec3::Zero();  // bounding-sphere centre, object frame
  double object_radius = 0.0;
  std::vector<Pose> hypotheses;
  std::vector<double> weights;
  std::vector<grasp::EnvironmentBox> environment;
  std::vector<EnvBox> env;
  std::vector<std::pair<int, int>> self_pairs;
  ReachCostOptions options;
  mutable std::atomic<std::uint64_t> calls{0};

  Impl(const robot::KinematicChain& c, const robot::Hand* h, const robot::JointVector& open_motors,
       const AnyShape& shape, std::vector<Pose> hyp, std::vector<double> w,
       std::vector<grasp::EnvironmentBox> e, const ReachCostOptions& o)
      : chain(c),
        open(open_motors),
        object(shape),
        hypotheses(std::move(hyp)),
        weights(std::move(w)),
        environment(std::move(e)),
        options(o) {
    check_inputs(h);
    for (const auto& s : chain.collision()) arm.push_back(local(s.geometry, s.frame));
    if (h) {
      hand_model = *h;
      const int tip = chain.num_links() + 1;
      for (const auto& body : grasp::posed_hand(*h, Pose{}, open)) {
        if (const auto* cap = std::get_if<grasp::WorldCapsule>(&body.geometry)) {
          hand.push_back(local(robot::Capsule{cap->a, cap->b, cap->radius}, tip));
        } else {
          const auto& box = std::get<grasp::WorldBox>(body.geometry);
          hand.push_back(local(robot::Box{box.pose, box.size}, tip));
        }
      }
    }
    for (const auto& b : environment)
      env.push_back({b.pose, 0.5 * b.size, 0.5 * b.size.norm(), grasp::detail::fcl_box(b.size)});
    object_is_mesh = std::holds_alternative<TriangleMesh>(object);
    object_geometry = fcl_geometry(object, MeshCollisionModel::kConvexHull);
    std::visit(
        [&](const auto& s) {
          const auto box = s.bounding_box();
          object_centre = box.center();
          object_radius = 0.5 * box.sizes().norm();
        },
        object);
    build_self_pairs();
  }

  void check_inputs(const robot::Hand* h) {
    const std::string where = "reach cost";
    if (!(options.min_distance >= 1e-5 && options.min_distance <= 0.1))
      throw InputError(where, "min_distance must be in [1e-5, 0.1]");
    if (options.self_collision_frame_gap < 1)
      throw InputError(where, "self_collision_frame_gap must be >= 1");
    if (hypotheses.empty()) throw InputError(where, "no object-pose hypothesis");
    if (weights.size() != hypotheses.size())
      throw InputError(where, "hypotheses and weights differ in size");
    double sum = 0.0;
    for (double w : weights) {
      if (!(w >= 0.0 && std::isfinite(w))) throw InputError(where, "weights must be finite, >= 0");
      sum += w;
    }
    if (!(sum > 0.0)) throw InputError(where, "weights must have a positive sum");
    for (double& w : weights) w /= sum;
    if (h && open.size() != h->num_motors())
      throw InputError(where, "open posture has the wrong number of motors");
  }

  static LocalBody local(const std::variant<robot::Capsule, robot::Box>& g, int frame) {
    LocalBody l;
    l.frame = frame;
    if (const auto* c = std::get_if<robot::Capsule>(&g)) {
      l.a = c->a;
      l.b = c->b;
      l.r = c->radius;
      l.geometry = grasp::detail::fcl_capsule(c->radius, (c->b - c->a).norm());
    } else {
      const auto& box = std::get<robot::Box>(g);
      l.is_box = true;
      l.pose = box.pose;
      l.half = 0.5 * box.size;
      l.geometry = grasp::detail::fcl_box(box.size);
    }
    return l;
  }

  static WorldBody place(const LocalBody& l, const robot::Transform& f) {
    WorldBody w;
    w.is_box = l.is_box;
    w.frame = l.frame;
    w.geometry = l.geometry.get();
    if (l.is_box) {
      w.pose = Pose::from_isometry(f) * l.pose;
      w.half = l.half;
      w.centre = w.pose.translation;
      w.bound = l.half.norm();
    } else {
      w.a = f * l.a;
      w.b = f * l.b;
      w.r = l.r;
      w.centre = 0.5 * (w.a + w.b);
      w.bound = 0.5 * (w.b - w.a).norm() + l.r;
    }
    return w;
  }

  void world(const robot::JointVector& q, std::vector<WorldBody>& out) const {
    thread_local robot::FrameList frames;
    chain.frames(q, frames);
    out.clear();
    for (const auto& l : arm) out.push_back(place(l, frames.at(l.frame)));
    for (const auto& l : hand) out.push_back(place(l, frames.back()));
  }

  // --- pair distances (≤ 0 in contact) ------------------------------------------------------

  double to_object(const WorldBody& w, const Pose& x) const {
    if (!w.is_box && !object_is_mesh) {
      const Vec3 a = x.inverse_apply(w.a), b = x.inverse_apply(w.b);
      if (const auto* box = std::get_if<Box>(&object))
        return box_solid_distance(a, b, box->half_extents()) - w.r;
      if (const auto* c = std::get_if<Cylinder>(&object)) {
        const double r = c->radius(), h = 0.5 * c->height();
        return grasp::detail::min_along_segment(
                   a, b,
                   [&](const Vec3& p) { return grasp::detail::point_cylinder_distance(p, r, h); }) -
               w.r;
      }
      const double r = std::get<Sphere>(object).radius();
      return grasp::detail::point_segment_distance(Vec3::Zero(), a, b) - r - w.r;
    }
    return fcl_distance(object_geometry.get(), x.isometry(), w.geometry, body_transform(w));
  }

  static double to_box(const WorldBody& w, const EnvBox& e) {
    if (w.is_box)
      return fcl_distance(e.geometry.get(), e.pose.isometry(), w.geometry, body_transform(w));
    const Vec3 a = e.pose.inverse_apply(w.a), b = e.pose.inverse_apply(w.b);
    return box_solid_distance(a, b, e.half) - w.r;
  }

  static double between(const WorldBody& u, const WorldBody& v) {
    if (!u.is_box && !v.is_box)
      return grasp::detail::segment_segment_distance(u.a, u.b, v.a, v.b) - u.r - v.r;
    if (u.is_box && v.is_box)
      return fcl_distance(u.geometry, body_transform(u), v.geometry, body_transform(v));
    const WorldBody& box = u.is_box ? u : v;
    const WorldBody& cap = u.is_box ? v : u;
    const Vec3 a = box.pose.inverse_apply(cap.a), b = box.pose.inverse_apply(cap.b);
    return box_solid_distance(a, b, box.half) - cap.r;
  }

  // --- robot-wide distances with the broad phase ---------------------------------------------

  double robot_object(const std::vector<WorldBody>& bodies, const Pose& x) const {
    const Vec3 c = x * object_centre;
    double best = kInf;
    for (const auto& w : bodies) {
      const double lower = (w.centre - c).norm() - w.bound - object_radius;
      if (lower >= best) continue;
      best = std::min(best, to_object(w, x));
    }
    return best;
  }

  static double robot_box(const std::vector<WorldBody>& bodies, const EnvBox& e) {
    double best = kInf;
    for (const auto& w : bodies) {
      const double lower = grasp::detail::point_box_distance(w.centre, e.pose, e.half) - w.bound;
      if (lower >= best) continue;
      best = std::min(best, to_box(w, e));
    }
    return best;
  }

  CostTerms terms(const robot::JointVector& q) const {
    calls.fetch_add(1, std::memory_order_relaxed);
    thread_local std::vector<WorldBody> bodies;
    world(q, bodies);
    const double dmin = options.min_distance;
    CostTerms t;
    t.obstacle_distance = kInf;
    for (const auto& e : env) {
      const double d = robot_box(bodies, e);
      t.obstacle_distance = std::min(t.obstacle_distance, d);
      t.obstacle_term = std::max(t.obstacle_term, 1.0 / std::max(d, dmin));
    }
    t.nearest_hypothesis_distance = kInf;
    for (std::size_t i = 0; i < hypotheses.size(); ++i) {
      const double d = robot_object(bodies, hypotheses[i]);
      if (i == 0) t.first_hypothesis_distance = d;
      t.nearest_hypothesis_distance = std::min(t.nearest_hypothesis_distance, d);
      t.object_term += weights[i] / std::max(d, dmin);
    }
    t.cost = std::max(t.obstacle_term, t.object_term);
    return t;
  }

  void build_self_pairs() {
    std::vector<int> frames;
    for (const auto& l : arm) frames.push_back(l.frame);
    for (const auto& l : hand) frames.push_back(l.frame);
    for (std::size_t i = 0; i < frames.size(); ++i)
      for (std::size_t j = i + 1; j < frames.size(); ++j)
        if (std::abs(frames[i] - frames[j]) >= options.self_collision_frame_gap)
          self_pairs.emplace_back(int(i), int(j));
  }
};

ReachCost::ReachCost(const robot::KinematicChain& chain, const robot::Hand* hand,
                     const robot::JointVector& open_motors, const AnyShape& object,
                     std::vector<Pose> hypotheses, std::vector<double> weights,
                     std::vector<grasp::EnvironmentBox> environment, ReachCostOptions options)
    : impl_(std::make_unique<Impl>(chain, hand, open_motors, object, std::move(hypotheses),
                                   std::move(weights), std::move(environment), options)) {}
ReachCost::~ReachCost() = default;
ReachCost::ReachCost(ReachCost&&) noexcept = default;
ReachCost& ReachCost::operator=(ReachCost&&) noexcept = default;

double ReachCost::cost(const robot::JointVector& q) const { return impl_->terms(q).cost; }
CostTerms ReachCost::terms(const robot::JointVector& q) const { return impl_->terms(q); }

std::vector<grasp::Body> ReachCost::bodies(const robot::JointVector& q) const {
  std::vector<grasp::Body> out = grasp::posed_chain(impl_->chain, q);
  if (impl_->hand_model) {
    auto h = grasp::posed_hand(*impl_->hand_model, impl_->chain.tip_pose(q), impl_->open);
    out.insert(out.end(), std::make_move_iterator(h.begin()), std::make_move_iterator(h.end()));
  }
  return out;
}

double ReachCost::object_distance(const robot::JointVector& q, const Pose& pose) const {
  std::vector<WorldBody> bodies;
  impl_->world(q, bodies);
  return impl_->robot_object(bodies, pose);
}

double ReachCost::obstacle_distance(const robot::JointVector& q, std::size_t index) const {
  std::vector<WorldBody> bodies;
  impl_->world(q, bodies);
  return Impl::robot_box(bodies, impl_->env.at(index));
}

double ReachCost::collision_clearance(const robot::JointVector& q) const {
  thread_local std::vector<WorldBody> bodies;
  impl_->world(q, bodies);
  double d = kInf;
  for (const auto& e : impl_->env) d = std::min(d, Impl::robot_box(bodies, e));
  for (const auto& [i, j] : impl_->self_pairs) {
    const WorldBody &u = bodies[std::size_t(i)], &v = bodies[std::size_t(j)];
    if ((u.centre - v.centre).norm() - u.bound - v.bound >= d) continue;
    d = std::min(d, Impl::between(u, v));
  }
  return d;
}

const std::vector<std::pair<int, int>>& ReachCost::self_collision_pairs() const {
  return impl_->self_pairs;
}
const std::vector<Pose>& ReachCost::hypotheses() const { return impl_->hypotheses; }
const std::vector<double>& ReachCost::weights() const { return impl_->weights; }
const std::vector<grasp::EnvironmentBox>& ReachCost::environment() const {
  return impl_->environment;
}
const ReachCostOptions& ReachCost::options() const { return impl_->options; }
const robot::KinematicChain& ReachCost::chain() const { return impl_->chain; }
std::uint64_t ReachCost::calls() const { return impl_->calls.load(std::memory_order_relaxed); }

}  // namespace ugrasp::plan
