// The simulated closing and the tests of paper §4.1.2 (include/ugrasp/grasp/grasp_simulation.hpp).
#include "ugrasp/grasp/grasp_simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fcl_bodies.hpp"
#include "mesh_distance.hpp"
#include "segment_math.hpp"
#include "ugrasp/shape/fcl_geometry.hpp"

namespace ugrasp::grasp {

const char* to_string(GraspTest test) {
  switch (test) {
    case GraspTest::kNone:
      return "none";
    case GraspTest::kPenetration:
      return "penetration";
    case GraspTest::kNoContact:
      return "no contact";
    case GraspTest::kContactTiming:
      return "contact timing";
    case GraspTest::kForceClosure:
      return "force closure";
  }
  return "none";
}

const char* to_string(ClosingModel closing) {
  switch (closing) {
    case ClosingModel::kPerJoint:
      return "per-joint";
    case ClosingModel::kPerMotor:
      return "per-motor";
    case ClosingModel::kWholeFinger:
      return "whole-finger";
  }
  return "per-joint";
}

std::optional<ClosingModel> parse_closing_model(const std::string& text) {
  for (ClosingModel c :
       {ClosingModel::kPerJoint, ClosingModel::kPerMotor, ClosingModel::kWholeFinger})
    if (text == to_string(c)) return c;
  return std::nullopt;
}

const char* to_string(FingerStop stop) {
  switch (stop) {
    case FingerStop::kNone:
      return "none";
    case FingerStop::kObject:
      return "object";
    case FingerStop::kEnvironment:
      return "environment";
    case FingerStop::kFinger:
      return "finger";
  }
  return "none";
}

namespace {

using detail::FclShape;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Lower bounds above this are used as they are; below it FCL gives the exact distance.
constexpr double kExactBelow = 5e-3;

struct CapsuleModel {
  std::string name;
  int frame = 0;  // finger chain frame the capsule is attached to
  Vec3 a, b;      // in that frame
  double radius = 0.0;
  FclShape geometry;
};

// The closing moves each finger by "drives", each of which stops on its own: the finger's motors
// (ClosingModel::kPerMotor, kWholeFinger) or its joints (kPerJoint, every DH link a finger's
// motors turn). Link angle j at t is its open value plus Σ_i link_rates[j][i]·min(t, stop_i).
struct FingerModel {
  std::vector<CapsuleModel> capsules;
  double speed = 0.0;  // V_f: bound on |dp/ds| over every point of the finger (m per unit s)
  std::vector<std::vector<int>> drive_motors;  // per drive: the motors it moves with
  std::vector<std::vector<int>> body_drives;   // per capsule: the drives that move it
  robot::JointVector open_links;               // DH link angles of the open posture
  // Per link j: dθ_j/ds contributed by each drive, and the lever arm R_j.
  std::vector<std::vector<double>> link_rates;
  std::vector<double> levers;
  // Every point of the finger over its whole free closing lies in this sphere (palm frame).
  Vec3 reach_centre = Vec3::Zero();
  double reach_radius = 0.0;
};

struct BoxModel {
  std::string name;
  Pose pose;  // palm frame (palm boxes) or world (environment)
  Vec3 half;
  FclShape geometry;
};

// A capsule placed in the world.
struct Segment {
  Vec3 a, b;
  double radius;
};

// What is nearest to a finger, and how far.
struct Nearest {
  double distance = kInf;
  FingerStop what = FingerStop::kNone;
};

// The closing state of one finger: when each of its drives stopped (1 = never), and for each
// capsule the parameter at which it came to rest and what it rests on.
struct FingerState {
  std::vector<double> drive_stop;
  std::vector<double> body_stop;
  std::vector<FingerStop> body_on;
};

// The object and the environment boxes in the palm frame of one simulation: the fingers'
// capsules are tabulated in that frame, so the closing never moves them into the world.
struct Local {
  Pose object;
  Mat3 to_object;  // the object's rotation, transposed: palm-frame directions to object frame
  std::vector<Pose> environment;
  Vec3 in_object(const Vec3& p) const { return to_object * (p - object.translation); }
};

}  // namespace

struct GraspSimulator::Impl {
  robot::Hand hand;
  robot::HandGraspSpec spec;
  SimulationOptions options;
  robot::JointVector open, closed, delta;
  std::vector<FingerModel> fingers;
  std::vector<BoxModel> palm;
  std::vector<BoxModel> environment;
  AnyShape model;  // the object's shape
  FclShape object_geometry;
  bool object_is_mesh = false;
  // Exact segment–surface distances of a mesh object (mesh_distance.hpp), in place of FCL's
  // per-triangle GJK inside the closing; empty for primitives and on the reference path.
  detail::SegmentMeshDistance mesh_distance;
  double object_radius = 0.0;         // about the object frame's origin
  Vec3 object_centre = Vec3::Zero();  // bounding-box centre, object frame (torque origin)
  Pose object_box;                    // the object's bounding box, object frame
  Vec3 object_box_half = Vec3::Zero();
  // The whole hand over the whole closing lies in this sphere (palm frame).
  Vec3 swept_centre = Vec3::Zero();
  double swept_radius = 0.0;
  // finger_pairs[k] = (f, g) for the pairs of fingers that can touch while closing.
  std::vector<std::pair<int, int>> finger_pairs;
  std::vector<double> speeds;
  // Palm-frame capsules of each finger at s = i / kGridSteps (FK done once, here): the closing
  // looks them up and runs FK only inside the last grid cell of a bisection.
  static constexpr int kGridSteps = 1000;
  std::vector<std::vector<std::vector<Segment>>> grid;  // [finger][i][capsule]
  // The first contact of each finger pair while both close freely, and the fingers' stops when
  // nothing but the fingers themselves is touched: independent of the hand and object poses.
  std::vector<double> free_pair_contact;
  std::vector<FingerState> free_closing;

  Impl(const robot::Hand& h, const AnyShape& obj, std::vector<EnvironmentBox> env,
       SimulationOptions opt)
      : hand(h), options(opt), model(obj) {
    if (!hand.grasp())
      throw std::invalid_argument("hand " + hand.name() +
                                  " has no grasp block (approach, centre, postures)");
    spec = *hand.grasp();
    check_options();
    open = hand.posture(spec.open);
    closed = hand.posture(spec.closed);
    delta = closed - open;
    build_fingers();
    for (const auto& s : hand.palm_collision()) {
      if (const auto* box = std::get_if<robot::Box>(&s.geometry))
        palm.push_back({s.name, box->pose, 0.5 * box->size, detail::fcl_box(box->size)});
      else
        throw std::invalid_argument("hand " + hand.name() + ": palm shape " + s.name +
                                    " must be a box");
    }
    for (auto& e : env)
      environment.push_back({e.name, e.pose, 0.5 * e.size, detail::fcl_box(e.size)});
    object_geometry = fcl_geometry(model, MeshCollisionModel::kTriangles);
    object_is_mesh = std::holds_alternative<TriangleMesh>(model);
    if (object_is_mesh && options.broad_phase)
      mesh_distance = detail::SegmentMeshDistance(std::get<TriangleMesh>(model));
    std::visit(
        [&](const auto& s) {
          object_radius = s.bounding_radius();
          object_centre = s.bounding_box().center();
          object_box = Pose(Quat::Identity(), object_centre);
          object_box_half = 0.5 * s.bounding_box().sizes();
        },
        model);
    build_grid();
    build_reach();
    build_swept_sphere();
    build_finger_pairs();
    build_free_closing();
    for (const auto& f : fingers) speeds.push_back(f.speed);
  }

  void check_options() const {
    const auto& o = options;
    const auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
    if (!in(o.s_tolerance, 1e-6, 1e-3))
      throw std::invalid_argument("s_tolerance outside [1e-6, 1e-3]");
    if (!in(o.contact_distance, 1e-5, 5e-3))
      throw std::invalid_argument("contact_distance outside [1e-5, 5e-3]");
    if (!in(o.penetration_tolerance, 0.0, 5e-3))
      throw std::invalid_argument("penetration_tolerance outside [0, 5e-3]");
    if (!in(o.timing_window, 0.0, 1.0)) throw std::invalid_argument("timing_window outside [0, 1]");
  }

  // Capsules per finger and the speed bound V_f = Σ_j |dθ_j/ds| R_j, where R_j bounds the
  // distance from joint j's axis to any point of the finger beyond it: the lengths of the links
  // from j on, the tool offset and the largest capsule radius.
  void build_fingers() {
    for (const auto& f : hand.fingers()) {
      FingerModel fm;
      double max_radius = 0.0;
      for (const auto& s : f.chain.collision()) {
        const auto* c = std::get_if<robot::Capsule>(&s.geometry);
        if (!c)
          throw std::invalid_argument("hand " + hand.name() + ": finger shape " + s.name +
                                      " must be a capsule");
        fm.capsules.push_back({s.name, s.frame, c->a, c->b, c->radius,
                               detail::fcl_capsule(c->radius, (c->b - c->a).norm())});
        max_radius = std::max(max_radius, c->radius);
      }
      const auto& links = f.chain.links();
      const int n = static_cast<int>(links.size());
      const int fi = static_cast<int>(fingers.size());
      // dθ_j/ds from motor m: its coupling times its rate.
      const auto motor_rate = [&](int j, int m) {
        return m < int(links[j].coupling.size()) ? links[j].coupling[m] * delta[m] : 0.0;
      };
      // The drives, each with the motors it moves with and its dθ_j/ds for every link j.
      std::vector<std::vector<double>> drive_rates;
      const auto add_drive = [&](std::vector<int> with, std::vector<double> rates) {
        fm.drive_motors.push_back(std::move(with));
        drive_rates.push_back(std::move(rates));
      };
      const std::vector<int>& motors = spec.finger_motors[fi];
      if (options.closing == ClosingModel::kPerJoint) {
        for (int j = 0; j < n; ++j) {  // a drive per link some moving motor turns
          std::vector<int> with;
          std::vector<double> rates(n, 0.0);
          for (int m : motors)
            if (delta[m] != 0.0 && motor_rate(j, m) != 0.0) {
              with.push_back(m);
              rates[j] += motor_rate(j, m);
            }
          if (!with.empty()) add_drive(std::move(with), std::move(rates));
        }
      } else {
        for (int m : motors) {  // a drive per moving motor
          if (delta[m] == 0.0) continue;
          std::vector<double> rates(n);
          for (int j = 0; j < n; ++j) rates[j] = motor_rate(j, m);
          add_drive({m}, std::move(rates));
        }
      }
      fm.open_links = f.chain.link_angles(open);
      for (int j = 0; j < n; ++j) {
        std::vector<double> rates;
        for (const auto& d : drive_rates) rates.push_back(d[j]);
        double lever = f.chain.tool().translation().norm() + max_radius;
        for (int k = j; k < n; ++k) lever += std::hypot(links[k].a, links[k].d);
        fm.link_rates.push_back(std::move(rates));
        fm.levers.push_back(lever);
      }
      // A capsule on frame i moves with links 0..i-1: with every drive that turns one of them.
      for (const auto& c : fm.capsules) {
        std::vector<int> moved_by;
        for (std::size_t di = 0; di < fm.drive_motors.size(); ++di) {
          bool moves = false;
          for (int j = 0; j < std::min(c.frame, n); ++j)
            moves = moves || fm.link_rates[j][di] != 0.0;
          if (moves) moved_by.push_back(int(di));
        }
        fm.body_drives.push_back(std::move(moved_by));
      }
      fm.speed = speed_bound(fm, {}, 0.0);
      fingers.push_back(std::move(fm));
    }
  }

  robot::JointVector motors_at(double s) const { return open + s * delta; }

  // V_f for the drives still running at t (drive i runs while stop[i] > t; an empty `stop`: all
  // of them).
  static double speed_bound(const FingerModel& fm, const std::vector<double>& stop, double t) {
    double v = 0.0;
    for (std::size_t j = 0; j < fm.levers.size(); ++j) {
      double rate = 0.0;
      for (std::size_t i = 0; i < fm.drive_motors.size(); ++i)
        if (stop.empty() || stop[i] > t) rate += fm.link_rates[j][i];
      v += std::abs(rate) * fm.levers[j];
    }
    return v;
  }

  // Capsules of finger f (palm frame) at parameter t when each of its drives stops at stop[i]:
  // the grid's while none has stopped before t, else by FK into `scratch`.
  const std::vector<Segment>& finger_at(int f, double t, const std::vector<double>& stop,
                                        std::vector<Segment>& scratch,
                                        robot::FrameList& frames) const {
    const FingerModel& fm = fingers[f];
    bool all_running = true;
    for (double st : stop) all_running = all_running && st >= t;
    if (all_running) return finger_segments(f, t, scratch, frames);
    robot::JointVector q_link = fm.open_links;
    for (std::size_t j = 0; j < fm.link_rates.size(); ++j)
      for (std::size_t i = 0; i < stop.size(); ++i)
        q_link[j] += fm.link_rates[j][i] * std::min(t, stop[i]);
    hand.fingers()[f].chain.frames_from_link_angles(q_link, frames);
    scratch.clear();
    for (const auto& c : fm.capsules) {
      const robot::Transform& tr = frames[c.frame];
      scratch.push_back({tr * c.a, tr * c.b, c.radius});
    }
    return scratch;
  }

  // Capsules of finger f at closing parameter s, palm frame (the grid's when s is on it).
  const std::vector<Segment>& finger_segments(int f, double s, std::vector<Segment>& scratch,
                                              robot::FrameList& frames) const {
    const double x = s * kGridSteps;
    const double i = std::round(x);
    if (!grid.empty() && std::abs(x - i) < 1e-9 && i >= 0 && i <= kGridSteps)
      return grid[f][static_cast<std::size_t>(i)];
    fk_segments(f, s, scratch, frames);
    return scratch;
  }

  void fk_segments(int f, double s, std::vector<Segment>& out, robot::FrameList& frames) const {
    hand.finger_frames(f, motors_at(s), frames);
    out.clear();
    for (const auto& c : fingers[f].capsules) {
      const robot::Transform& t = frames[c.frame];
      out.push_back({t * c.a, t * c.b, c.radius});
    }
  }

  void build_grid() {
    robot::FrameList frames;
    grid.resize(fingers.size());
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      grid[f].resize(kGridSteps + 1);
      for (int i = 0; i <= kGridSteps; ++i)
        fk_segments(int(f), double(i) / kGridSteps, grid[f][i], frames);
    }
  }

  // Each finger's reach over its free closing, from the grid: the bounding box's centre, the
  // farthest capsule end point plus the radius, and the Lipschitz margin V_f h / 2 between
  // grid points. A finger whose reach meets nothing never stops, so it stays on this sweep.
  void build_reach() {
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      Eigen::AlignedBox3d box;
      double r = 0.0;
      for (const auto& cell : grid[f])
        for (const auto& sg : cell) {
          box.extend(sg.a);
          box.extend(sg.b);
          r = std::max(r, sg.radius);
        }
      const Vec3 c = box.center();
      double rad = 0.0;
      for (const auto& cell : grid[f])
        for (const auto& sg : cell) rad = std::max({rad, (sg.a - c).norm(), (sg.b - c).norm()});
      fingers[f].reach_centre = c;
      fingers[f].reach_radius = rad + r + fingers[f].speed / (2.0 * kGridSteps);
    }
  }

  // The finger-pair contacts of the free closing (every finger closing in the air).
  void build_free_closing() {
    std::vector<Segment> sf, sg;
    robot::FrameList frames;
    std::vector<FingerState> state;
    for (int f = 0; f < hand.num_fingers(); ++f) state.push_back(open_state(f));
    std::vector<double> pair_contact;
    for (const auto& [f, g] : finger_pairs)
      pair_contact.push_back(first_finger_contact(f, g, state, sf, sg, frames));
    stop_finger_contacts(state, sf, sg, frames, false);
    free_pair_contact = std::move(pair_contact);
    free_closing = std::move(state);
  }

  void build_swept_sphere() {
    std::vector<Vec3> pts;
    double r = 0.0;
    std::vector<Segment> seg;
    robot::FrameList frames;
    constexpr int kSteps = 100;
    double vmax = 0.0;
    for (int f = 0; f < hand.num_fingers(); ++f) {
      vmax = std::max(vmax, fingers[f].speed);
      for (int i = 0; i <= kSteps; ++i) {
        for (const auto& sg : finger_segments(f, double(i) / kSteps, seg, frames)) {
          pts.push_back(sg.a);
          pts.push_back(sg.b);
          r = std::max(r, sg.radius);
        }
      }
    }
    for (const auto& b : palm) {
      for (int k = 0; k < 8; ++k) {
        const Vec3 corner((k & 1 ? 1 : -1) * b.half.x(), (k & 2 ? 1 : -1) * b.half.y(),
                          (k & 4 ? 1 : -1) * b.half.z());
        pts.push_back(b.pose * corner);
      }
    }
    Vec3 c = Vec3::Zero();
    for (const auto& p : pts) c += p;
    c /= double(pts.size());
    double rad = 0.0;
    for (const auto& p : pts) rad = std::max(rad, (p - c).norm());
    swept_centre = c;
    // Between samples a point moves at most vmax / (2 kSteps) from the nearer sample.
    swept_radius = rad + r + vmax / (2.0 * kSteps);
  }

  // Fingers whose flexion planes are this close to parallel are side by side (the iCub's
  // index, middle, ring and little: 0-12 deg apart; its thumb: 28-35 deg from each).
  static constexpr double kSideBySideAngle = 15.0 * M_PI / 180.0;

  // Pairs of fingers that come within reach of each other somewhere in [0, 1]²: a grid of
  // (s_f, s_g) with the Lipschitz margin (V_f + V_g) h / 2 rules the others out for good.
  void build_finger_pairs() {
    constexpr int kGrid = 40;
    const double h = 1.0 / kGrid;
    std::vector<std::vector<std::vector<Segment>>> table(fingers.size());
    robot::FrameList frames;
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      table[f].resize(kGrid + 1);
      for (int i = 0; i <= kGrid; ++i)
        table[f][i] = finger_segments(int(f), i * h, table[f][i], frames);
    }
    // Each finger's flexion plane: through its tip at s = 0, 1/2 and 1 (unit normal).
    std::vector<Vec3> plane_normal(fingers.size(), Vec3::Zero());
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      if (table[f][0].empty()) continue;
      const Vec3 t0 = table[f][0].back().b, t1 = table[f][kGrid / 2].back().b,
                 t2 = table[f][kGrid].back().b;
      const Vec3 n = (t1 - t0).cross(t2 - t0);
      if (n.norm() > 1e-9) plane_normal[f] = n.normalized();
    }
    for (int f = 0; f < int(fingers.size()); ++f)
      for (int g = f + 1; g < int(fingers.size()); ++g) {
        // Side-by-side fingers slide past each other: their flexion planes are within
        // kSideBySideAngle of parallel, so a contact between them has its normal across the
        // planes, nearly perpendicular to the motion and far outside the friction cone (a
        // sideways push, taken by the fingers' lateral compliance), not a stop.
        if (std::abs(plane_normal[f].dot(plane_normal[g])) > std::cos(kSideBySideAngle)) continue;
        const double margin = 0.5 * (fingers[f].speed + fingers[g].speed) * h;
        bool can_touch = false;
        for (int i = 0; i <= kGrid && !can_touch; ++i)
          for (int j = 0; j <= kGrid && !can_touch; ++j)
            can_touch = segments_distance(table[f][i], table[g][j]) <= margin;
        if (can_touch) finger_pairs.emplace_back(f, g);
      }
  }

  static double segments_distance(const std::vector<Segment>& p, const std::vector<Segment>& q) {
    double d = kInf;
    for (const auto& a : p)
      for (const auto& b : q)
        d = std::min(d, detail::segment_segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius);
    return d;
  }

  // --- distances to the object and the environment -----------------------------------------

  // Exact FCL distance of a capsule to the object at `object` (object at identity, the capsule
  // moved into the object frame: the order whose nearest points FCL gets right for meshes).
  double capsule_object_exact(const Segment& s, const FclShape& caps, const Pose& object,
                              bool signed_distance, Vec3* point_on_object = nullptr) const {
    const Vec3 a = object.inverse_apply(s.a), b = object.inverse_apply(s.b);
    const fcl::Transform3d tf = detail::capsule_transform(a, b);
    if (signed_distance || point_on_object) {
      std::array<Vec3, 2> near;
      const double d = detail::signed_distance(object_geometry.get(), fcl::Transform3d::Identity(),
                                               caps.get(), tf, &near);
      if (point_on_object) *point_on_object = 0.5 * (near[0] + near[1]);
      return d;
    }
    fcl::DistanceResultd res;
    fcl::distance(object_geometry.get(), fcl::Transform3d::Identity(), caps.get(), tf,
                  detail::distance_request(false, false), res);
    return res.min_distance;
  }

  // Distance of a capsule to the object (≤ 0 when they overlap), or a lower bound when that is
  // farther than kExactBelow. Convex primitives: the segment's distance to the solid, minimised
  // along the segment (convex in t), minus the radius; meshes: mesh_distance (FCL on the
  // reference path). A mesh distance at or above `cutoff` (> 0) may be reported as +inf: the
  // caller needs only what comes below it.
  double capsule_object(const Segment& s, const FclShape& caps, const Local& at,
                        double cutoff = kInf) const {
    const double bound =
        detail::point_segment_distance(at.object.translation, s.a, s.b) - s.radius - object_radius;
    if (bound > kExactBelow) return bound;
    if (object_is_mesh) {
      if (mesh_distance.empty()) return capsule_object_exact(s, caps, at.object, false);
      if (bound >= cutoff) return kInf;
      return mesh_distance.distance(at.in_object(s.a), at.in_object(s.b), cutoff + s.radius) -
             s.radius;
    }
    const Vec3 a = at.in_object(s.a), b = at.in_object(s.b);
    // Tighter bounds before the exact search: a cylinder lies inside the capsule of its radius
    // about its axis segment; a box's distance from the segment's midpoint, less half the
    // segment.
    if (const auto* c = std::get_if<Cylinder>(&model)) {
      const Vec3 h(0.0, 0.0, 0.5 * c->height());
      const double axis_bound =
          detail::segment_segment_distance(a, b, -h, h) - c->radius() - s.radius;
      if (axis_bound > kExactBelow) return axis_bound;
    } else if (const auto* box = std::get_if<Box>(&model)) {
      const double box_bound =
          ((0.5 * (a + b)).cwiseAbs() - box->half_extents()).cwiseMax(0.0).norm() -
          0.5 * (b - a).norm() - s.radius;
      if (box_bound > kExactBelow) return box_bound;
    }
    return solid_distance(a, b) - s.radius;
  }

  // min over the segment a-b (object frame) of the distance to the solid primitive.
  double solid_distance(const Vec3& a, const Vec3& b) const {
    if (const auto* box = std::get_if<Box>(&model))
      return detail::segment_box_distance(a, b, box->half_extents()).distance;
    if (const auto* c = std::get_if<Cylinder>(&model)) {
      const double r = c->radius(), h = 0.5 * c->height();
      return detail::min_along_segment(
          a, b, [&](const Vec3& p) { return detail::point_cylinder_distance(p, r, h); });
    }
    const double r = std::get<Sphere>(model).radius();
    return std::max(detail::point_segment_distance(Vec3::Zero(), a, b) - r, 0.0);
  }

  // Distance of a capsule to an environment box at `pose` (≤ 0 when they overlap), or a lower
  // bound when that is farther than kExactBelow.
  static double capsule_environment(const Segment& s, const Pose& pose, const Vec3& half) {
    const Vec3 a = pose.inverse_apply(s.a), b = pose.inverse_apply(s.b);
    const double bound = detail::point_box_distance(0.5 * (a + b), Pose(), half) -
                         0.5 * (s.b - s.a).norm() - s.radius;
    if (bound > kExactBelow) return bound;
    return detail::segment_box_distance(a, b, half).distance - s.radius;
  }

  // Inside a mesh object (FCL sees a surface): the closest surface point's normal faces away.
  bool inside_mesh(const Vec3& world_point, const Pose& object) const {
    if (!object_is_mesh) return false;
    const Vec3 p = object.inverse_apply(world_point);
    const SurfacePoint c = std::get<TriangleMesh>(model).closest(p);
    return (p - c.point).dot(c.normal) < 0.0;
  }

  // --- the closing ---------------------------------------------------------------------------

  // The next parameter after s for a safe step `step`: rounded down onto the grid when that
  // still advances (safe), else the next grid point (then checked, and bisected if in contact).
  static double next_parameter(double s, double step) {
    const double target = std::min(1.0, s + step);
    const double down = std::floor(target * kGridSteps) / kGridSteps;
    if (down > s) return down;
    return std::min(1.0, (std::floor(s * kGridSteps + 1e-9) + 1.0) / kGridSteps);
  }

  // Bisection of (lo, hi] (lo free, hi in contact) down to the tolerance: on grid points while
  // the bracket spans several, then by FK. `touching(s)` says whether s is in contact.
  template <class Touching>
  double bisect(double lo, double hi, Touching&& touching) const {
    while (hi - lo > options.s_tolerance) {
      double mid = 0.5 * (lo + hi);
      const double on_grid = std::round(mid * kGridSteps) / kGridSteps;
      if (on_grid > lo && on_grid < hi) mid = on_grid;
      (touching(mid) ? hi : lo) = mid;
    }
    return lo;
  }

  // Whether capsule k still moves at t (one of its drives runs past t).
  static bool body_moving(const FingerModel& fm, const FingerState& st, std::size_t k, double t) {
    for (int mi : fm.body_drives[k])
      if (st.drive_stop[mi] > t) return true;
    return false;
  }

  // Nearest object or environment over the capsules of f that still move at t. With
  // `touch_only` only whether the distance is <= 0 is asked: the search stops at the first
  // touching body, and a positive distance comes back as some positive value.
  Nearest moving_nearest(int f, const FingerState& st, double t, const std::vector<Segment>& seg,
                         const Local& at, std::vector<Nearest>* per_body = nullptr,
                         bool touch_only = false) const {
    Nearest n;
    if (per_body) per_body->assign(seg.size(), Nearest{});
    // Distal bodies first: the fingertip is most often the nearest, and the cut-off below
    // prunes more once it is known (the order changes no result).
    for (std::size_t k = seg.size(); k-- > 0;) {
      if (!body_moving(fingers[f], st, k, t)) continue;
      const FclShape& caps = fingers[f].capsules[k].geometry;
      Nearest env;
      for (std::size_t e = 0; e < environment.size(); ++e) {
        const double de = capsule_environment(seg[k], at.environment[e], environment[e].half);
        if (de < env.distance) env = {de, FingerStop::kEnvironment};
      }
      // The object's distance matters only below the nearest thing found so far (the step) and
      // below 0 (a stop): a mesh query is cut off above both, with a 1 nm margin so that
      // rounding cannot hide a value that would have been the minimum. The minimum, each
      // body's sign and what it touches are the same as without the cut-off.
      constexpr double kMargin = 1e-9;
      const double known = touch_only ? 0.0 : std::min(n.distance, env.distance);
      const double cutoff =
          options.broad_phase && known < kInf ? std::max(known, 0.0) + kMargin : kInf;
      Nearest nk{capsule_object(seg[k], caps, at, cutoff), FingerStop::kObject};
      if (env.distance < nk.distance) nk = env;
      if (per_body) (*per_body)[k] = nk;
      if (nk.distance < n.distance) n = nk;
      if (touch_only && options.broad_phase && n.distance <= 0.0) break;
    }
    return n;
  }

  // A capsule that touches at t stops every running drive that moves it: the drives that move
  // only the capsules beyond it keep going (per joint: the tendon wraps the finger on after a
  // phalanx is blocked, as GraspIt!'s autoGrasp does per link; per motor: only a distal motor
  // of its own does), and with kWholeFinger every drive of the finger stops.
  void stop_bodies(int f, FingerState& st, double t, const std::vector<Nearest>& at) const {
    const FingerModel& fm = fingers[f];
    for (std::size_t k = 0; k < at.size(); ++k) {
      if (at[k].distance > 0.0 || !body_moving(fm, st, k, t)) continue;
      for (int mi : fm.body_drives[k]) st.drive_stop[mi] = std::min(st.drive_stop[mi], t);
      if (options.closing == ClosingModel::kWholeFinger)
        for (double& m : st.drive_stop) m = std::min(m, t);
      st.body_stop[k] = t;
      st.body_on[k] = at[k].what;
    }
    // Capsules that no motor moves any more rest where they are.
    for (std::size_t k = 0; k < at.size(); ++k)
      if (st.body_on[k] == FingerStop::kNone && !body_moving(fm, st, k, t)) st.body_stop[k] = t;
  }

  FingerState open_state(int f) const {
    const FingerModel& fm = fingers[f];
    return {std::vector<double>(fm.drive_motors.size(), 1.0),
            std::vector<double>(fm.capsules.size(), 1.0),
            std::vector<FingerStop>(fm.capsules.size(), FingerStop::kNone)};
  }

  // Whether finger f, in any configuration of its motors, stays clear of the object and of the
  // environment: its reach sphere (palm frame) does not meet the object's bounding sphere nor
  // any environment box. The closing of such a finger cannot stop on either.
  bool out_of_reach(int f, const Local& at) const {
    const FingerModel& fm = fingers[f];
    if ((fm.reach_centre - at.object.translation).norm() <= fm.reach_radius + object_radius)
      return false;
    for (std::size_t e = 0; e < environment.size(); ++e)
      if (detail::point_box_distance(fm.reach_centre, at.environment[e], environment[e].half) <=
          fm.reach_radius)
        return false;
    return true;
  }

  // Closes finger f alone against the object and the environment from s = 0: conservative
  // advancement with the speed bound of the motors still running, bisection of a step that
  // ends in contact, then the touching capsules' motors stop and the others go on.
  FingerState close_finger(int f, const Local& at, std::vector<Segment>& scratch,
                           robot::FrameList& frames) const {
    const FingerModel& fm = fingers[f];
    FingerState st = open_state(f);
    std::vector<Nearest> per_body;
    double s = 0.0;
    for (int guard = 0; guard < 100000; ++guard) {
      bool any = false;
      for (double m : st.drive_stop) any = any || m > s;
      if (!any) break;
      const Nearest n =
          moving_nearest(f, st, s, finger_at(f, s, st.drive_stop, scratch, frames), at, &per_body);
      if (n.distance <= 0.0) {
        stop_bodies(f, st, s, per_body);
        continue;
      }
      const double speed = speed_bound(fm, st.drive_stop, s);
      if (speed <= 0.0) break;
      const double s1 = next_parameter(s, n.distance / speed);
      const Nearest n1 = moving_nearest(f, st, s1, finger_at(f, s1, st.drive_stop, scratch, frames),
                                        at, &per_body);
      if (n1.distance <= 0.0) {
        // Contact inside (s, s1]: bisect to the tolerance; the capsules touching at the upper
        // end stop at the lower one, the last free configuration.
        double hi = s1;
        const double lo = bisect(s, s1, [&](double mid) {
          const bool touching =
              moving_nearest(f, st, mid, finger_at(f, mid, st.drive_stop, scratch, frames), at,
                             nullptr, true)
                  .distance <= 0.0;
          if (touching) hi = mid;
          return touching;
        });
        moving_nearest(f, st, hi, finger_at(f, hi, st.drive_stop, scratch, frames), at, &per_body);
        for (auto& nb : per_body)
          if (nb.distance <= 0.0) nb.distance = 0.0;
        stop_bodies(f, st, lo, per_body);
        s = lo;
        continue;
      }
      if (s1 >= 1.0) break;
      s = s1;
    }
    return st;
  }

  // Fingers f and g, each with its motors' stops: the first t at which they touch, or +inf.
  // Palm frame: it depends on the two fingers' stops alone, not on the hand or object pose.
  double first_finger_contact(int f, int g, const std::vector<FingerState>& st,
                              std::vector<Segment>& sf, std::vector<Segment>& sg,
                              robot::FrameList& frames) const {
    double end = 0.0;
    for (int x : {f, g})
      for (double m : st[x].drive_stop) end = std::max(end, m);
    const auto gap = [&](double t) {
      const auto& a = finger_at(f, t, st[f].drive_stop, sf, frames);
      const auto& b = finger_at(g, t, st[g].drive_stop, sg, frames);
      return segments_distance(a, b);
    };
    const auto speed = [&](int x, double t) {
      return speed_bound(fingers[x], st[x].drive_stop, t);
    };
    double t = 0.0, d = gap(0.0);
    if (d <= 0.0) return kInf;  // touching in the open hand: not a closing event
    while (t < end) {
      const double v = speed(f, t) + speed(g, t);
      if (v <= 0.0) return kInf;
      const double t1 = std::min(end, next_parameter(t, d / v));
      const double d1 = gap(t1);
      if (d1 <= 0.0) return bisect(t, t1, [&](double mid) { return gap(mid) <= 0.0; });
      t = t1;
      d = d1;
    }
    return kInf;
  }

  static bool closes_freely(const FingerState& st) {
    for (double m : st.drive_stop)
      if (m != 1.0) return false;
    return true;
  }

  // Fingers that touch each other stop every motor still running: the earliest first contact
  // of a pair, in turn. A pair's first contact depends only on its two fingers' stops, so it is
  // computed again only when one of them changed, and taken from free_pair_contact (computed
  // once, in the constructor) while both close freely; with broad_phase off, every pair is
  // computed every round (the reference path).
  void stop_finger_contacts(std::vector<FingerState>& state, std::vector<Segment>& sf,
                            std::vector<Segment>& sg, robot::FrameList& frames, bool reuse) const {
    const int nf = hand.num_fingers();
    std::vector<double> first_t(finger_pairs.size(), kInf);
    std::vector<bool> stale(finger_pairs.size(), true);
    for (int round = 0; round < 2 * nf; ++round) {
      double first = kInf;
      int ff = -1, gg = -1;
      for (std::size_t p = 0; p < finger_pairs.size(); ++p) {
        const auto [f, g] = finger_pairs[p];
        if (stale[p] || !reuse) {
          first_t[p] = reuse && p < free_pair_contact.size() && closes_freely(state[f]) &&
                               closes_freely(state[g])
                           ? free_pair_contact[p]
                           : first_finger_contact(f, g, state, sf, sg, frames);
          stale[p] = false;
        }
        if (first_t[p] < first) {
          first = first_t[p];
          ff = f;
          gg = g;
        }
      }
      if (ff < 0) break;
      for (int x : {ff, gg}) {
        for (std::size_t k = 0; k < state[x].body_stop.size(); ++k)
          if (body_moving(fingers[x], state[x], k, first)) {
            state[x].body_stop[k] = first;
            state[x].body_on[k] = FingerStop::kFinger;
          }
        for (double& m : state[x].drive_stop) m = std::min(m, first);
      }
      for (std::size_t p = 0; p < finger_pairs.size(); ++p) {
        const auto [f, g] = finger_pairs[p];
        if (f == ff || f == gg || g == ff || g == gg) stale[p] = true;
      }
    }
  }

  // Per finger: its first resting contact (what stopped it) and the last motor stop; the motors
  // to command, each at its largest stop among the fingers it drives.
  void summarise_stops(const std::vector<FingerState>& state, GraspOutcome& out) const {
    const int nf = hand.num_fingers();
    for (int f = 0; f < nf; ++f) {
      double last = 0.0, first_contact = kInf;
      for (double m : state[f].drive_stop) last = std::max(last, m);
      for (std::size_t k = 0; k < state[f].body_on.size(); ++k)
        if (state[f].body_on[k] != FingerStop::kNone && state[f].body_stop[k] < first_contact) {
          first_contact = state[f].body_stop[k];
          out.finger_stop[f] = state[f].body_on[k];
        }
      out.finger_s[f] = state[f].drive_stop.empty() ? 0.0 : last;
    }
    for (int m = 0; m < hand.num_motors(); ++m) {
      double sm = 0.0;
      for (int f = 0; f < nf; ++f)
        for (std::size_t i = 0; i < fingers[f].drive_motors.size(); ++i)
          for (int dm : fingers[f].drive_motors[i])
            if (dm == m) sm = std::max(sm, state[f].drive_stop[i]);
      out.motors[m] = open[m] + sm * delta[m];
    }
  }

  // `verdict`: only success matters (succeeds()), so the penetration test may stop at the
  // first body beyond the tolerance; otherwise the deepest one is reported.
  GraspOutcome run(const Pose& palm_pose, const Pose& object, bool epsilon, bool verdict) const {
    GraspOutcome out;
    const int nf = hand.num_fingers();
    out.finger_s.assign(nf, 0.0);
    out.finger_stop.assign(nf, FingerStop::kNone);
    out.motors = open;
    const bool fast = options.broad_phase;
    const Pose to_palm = palm_pose.inverse();
    Local at{to_palm * object, Mat3::Identity(), {}};
    at.to_object = at.object.rotation.toRotationMatrix().transpose();
    for (const auto& e : environment) at.environment.push_back(to_palm * e.pose);
    std::vector<Segment> seg, seg2;
    robot::FrameList frames;

    // Broad phase: the whole hand, over every configuration, out of reach of the object and of
    // the environment: nothing can touch or overlap, and the fingers close as they would in the
    // air (free_closing, computed once).
    if (fast) {
      bool clear = (swept_centre - at.object.translation).norm() > swept_radius + object_radius;
      for (std::size_t e = 0; clear && e < environment.size(); ++e)
        clear = detail::point_box_distance(swept_centre, at.environment[e], environment[e].half) >
                swept_radius;
      if (clear) {
        summarise_stops(free_closing, out);
        out.failed = GraspTest::kNoContact;
        return out;
      }
    }

    // 1. Penetration of the open hand (and palm contacts).
    const double pen_tol = options.penetration_tolerance;
    const auto note_penetration = [&](double d, const std::string& body) {
      if (-d > out.penetration_depth) {
        out.penetration_depth = -d;
        out.penetrating_body = body;
      }
      return verdict && fast && out.penetration_depth > pen_tol;
    };
    const auto penetrates = [&] {
      out.failed = GraspTest::kPenetration;
      return out;
    };
    std::vector<Contact> palm_contacts;
    // A palm box farther than this from a box (the separating-axis bound) neither touches nor
    // overlaps it: FCL is not asked (broad phase).
    constexpr double kRounding = 1e-9;
    for (const auto& b : palm) {
      std::array<Vec3, 2> near;
      const Pose rel = at.object.inverse() * b.pose;
      if (!fast || detail::box_box_separation(rel, b.half, object_box, object_box_half) <=
                       options.contact_distance + kRounding) {
        double d = detail::signed_distance(object_geometry.get(), fcl::Transform3d::Identity(),
                                           b.geometry.get(), rel.isometry(), &near);
        if (inside_mesh(b.pose.translation, at.object)) d = std::min(d, -kInf);
        if (note_penetration(d, b.name)) return penetrates();
        if (d <= options.contact_distance && d >= -pen_tol)
          palm_contacts.push_back(
              surface_contact(0.5 * (near[0] + near[1]), object, -1, b.name, 0.0, d));
      }
      for (std::size_t e = 0; e < environment.size(); ++e) {
        if (fast && detail::box_box_separation(at.environment[e], environment[e].half, b.pose,
                                               b.half) > kRounding)
          continue;
        if (note_penetration(
                detail::signed_distance(environment[e].geometry.get(), at.environment[e].isometry(),
                                        b.geometry.get(), b.pose.isometry()),
                b.name + " / " + environment[e].name))
          return penetrates();
      }
    }
    for (int f = 0; f < nf; ++f) {
      const auto& open_seg = finger_segments(f, 0.0, seg, frames);
      for (std::size_t k = 0; k < open_seg.size(); ++k) {
        const Segment& sk = open_seg[k];
        const auto& caps = fingers[f].capsules[k];
        if (detail::point_segment_distance(at.object.translation, sk.a, sk.b) - sk.radius -
                object_radius <=
            0.0) {
          // A mesh's depth comes from FCL's collide(), asked only when the exact distance says
          // the capsule overlaps the surface (a positive distance is never a penetration).
          double d = capsule_object(sk, caps.geometry, at);
          if (object_is_mesh && (d <= 0.0 || mesh_distance.empty()))
            d = capsule_object_exact(sk, caps.geometry, at.object, true);
          if (inside_mesh(0.5 * (sk.a + sk.b), at.object)) d = -kInf;
          if (note_penetration(d, caps.name)) return penetrates();
        }
        for (std::size_t e = 0; e < environment.size(); ++e)
          if (note_penetration(capsule_environment(sk, at.environment[e], environment[e].half),
                               caps.name + " / " + environment[e].name))
            return penetrates();
      }
    }
    if (out.penetration_depth > pen_tol) return penetrates();

    // 2. Each finger against the object and the environment, then against the other fingers.
    // A finger whose reach cannot meet either closes completely (broad phase).
    std::vector<FingerState> state(nf);
    for (int f = 0; f < nf; ++f)
      state[f] = fast && out_of_reach(f, at) ? open_state(f) : close_finger(f, at, seg, frames);
    stop_finger_contacts(state, seg, seg2, frames, fast);
    summarise_stops(state, out);

    // 3. Contacts with the object: the palm's, and every finger capsule within contact_distance
    // of it in the final configuration, at the parameter where it came to rest.
    out.contacts = palm_contacts;
    for (int f = 0; f < nf; ++f) {
      const auto& final_seg = finger_at(f, 1.0, state[f].drive_stop, seg, frames);
      for (std::size_t k = 0; k < final_seg.size(); ++k) {
        const auto& caps = fingers[f].capsules[k];
        if (capsule_object(final_seg[k], caps.geometry, at) > options.contact_distance) continue;
        Vec3 p;
        const double d = capsule_object_exact(final_seg[k], caps.geometry, at.object, false, &p);
        if (d > options.contact_distance) continue;
        out.contacts.push_back(surface_contact(p, object, f, caps.name, state[f].body_stop[k], d));
      }
    }
    if (out.contacts.empty()) {
      out.failed = GraspTest::kNoContact;
      return out;
    }
    double first = kInf, last = -kInf;
    for (const auto& c : out.contacts) {
      first = std::min(first, c.s);
      last = std::max(last, c.s);
    }
    out.timing_spread = last - first;

    // 4. Force closure of all the contacts, then of those made within timing_window of the
    // first one: the object must be held before a later finger arrives (header comment).
    // Without `epsilon` only the verdict is computed (a linear programme, microseconds), not
    // Qhull's ε (milliseconds).
    const Vec3 centre = object * object_centre;
    const auto contact_points = [&](double until) {
      std::vector<ContactPoint> cp;
      for (const auto& c : out.contacts)
        if (c.s <= until) cp.push_back({c.point, c.normal});
      return cp;
    };
    const auto all = contact_points(kInf);
    if (epsilon) {
      out.force_closure = evaluate_force_closure(all, centre, object_radius, options.friction);
    } else {
      out.force_closure.force_closure =
          in_force_closure(all, centre, object_radius, options.friction);
    }
    if (!out.force_closure.force_closure) {
      out.failed = GraspTest::kForceClosure;
      return out;
    }
    if (out.timing_spread > options.timing_window &&
        !in_force_closure(contact_points(first + options.timing_window), centre, object_radius,
                          options.friction)) {
      out.failed = GraspTest::kContactTiming;
      return out;
    }
    out.success = true;
    return out;
  }

  // The object surface point nearest to `object_frame_point` with its normal, in the world.
  Contact surface_contact(const Vec3& object_frame_point, const Pose& object, int finger,
                          const std::string& body, double s, double distance) const {
    const SurfacePoint sp =
        std::visit([&](const auto& sh) { return sh.closest(object_frame_point); }, model);
    Contact c;
    c.point = object * sp.point;
    c.normal = object.rotation * sp.normal;
    c.s = s;
    c.finger = finger;
    c.body = body;
    c.distance = distance;
    return c;
  }
};

GraspSimulator::GraspSimulator(const robot::Hand& hand, const AnyShape& object,
                               std::vector<EnvironmentBox> environment, SimulationOptions options)
    : impl_(std::make_unique<Impl>(hand, object, std::move(environment), options)) {}
GraspSimulator::~GraspSimulator() = default;
GraspSimulator::GraspSimulator(GraspSimulator&&) noexcept = default;
GraspSimulator& GraspSimulator::operator=(GraspSimulator&&) noexcept = default;

GraspOutcome GraspSimulator::simulate(const Pose& palm, const Pose& object) const {
  return impl_->run(palm, object, true, false);
}
bool GraspSimulator::succeeds(const Pose& palm, const Pose& object) const {
  return impl_->run(palm, object, false, true).success;
}
const robot::Hand& GraspSimulator::hand() const { return impl_->hand; }
const SimulationOptions& GraspSimulator::options() const { return impl_->options; }
const std::vector<double>& GraspSimulator::finger_speed_bounds() const { return impl_->speeds; }

}  // namespace ugrasp::grasp
