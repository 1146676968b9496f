// Serial kinematic chains in standard Denavit-Hartenberg form (iKin's convention,
// docs/design.md "iCub facts"):
//
//   T_root->tip(q) = H0 · Π_i H_i(θ_i) · HN,   H_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i),
//   θ_i = q_link,i + offset_i,                  q_link = C·q + bias.
//
// `q` is the vector of *robot joints* (what a user commands: the 10 torso+arm angles, the 9 head
// values with eye version/vergence, or the 9 hand motors); `q_link` are the DH joint angles. The
// affine coupling C, bias maps one to the other, so the eye pan (version ± vergence/2) and the
// finger tendons (one motor driving 2-3 phalanges) are data, not code. For the arm C = I.
//
// Limits: each robot joint has a box [min, max]; a link may add its own limits on q_link (for
// coupled links these are linear constraints on q); the model may list extra linear inequality
// constraints min <= c·q <= max (iCub's shoulder-cable and forearm constraints). All limits are in
// radians; `all_constraints()` holds the link limits and the extra constraints together.
//
// Frames: frame 0 is the base (H0), frame i+1 is the frame after link i, and the tip is frame n
// times HN. The geometric Jacobian maps q-dot to the tip's [linear; angular] velocity, both in
// the root frame (rows 0-2 linear, 3-5 angular).
//
// Thread-safety: a KinematicChain is immutable after construction; every const member may be
// called from many threads at once. Hot-path functions do not allocate (fixed-capacity vectors).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::robot {

/// Capacity of a chain: links and robot joints. iCub's longest chain has 10 links.
inline constexpr int kMaxJoints = 16;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;
using Transform = Eigen::Isometry3d;
using FrameList = std::vector<Transform, Eigen::aligned_allocator<Transform>>;

inline constexpr double kNoLimit = std::numeric_limits<double>::infinity();

/// A robot joint (what a user commands), limits in rad.
struct JointSpec {
  std::string name;
  double min = -kNoLimit;
  double max = kNoLimit;
};

/// One standard-DH link. Lengths in m, angles in rad.
struct DhLink {
  std::string name;  // names the frame after this link
  double a = 0.0;
  double d = 0.0;
  double alpha = 0.0;
  double offset = 0.0;  // θ = q_link + offset
  /// q_link = bias + Σ coupling[j]·q[j]; size = number of robot joints.
  std::vector<double> coupling;
  double bias = 0.0;
  /// Limits on q_link itself (rad); ±inf when the robot-joint box already covers them.
  double min = -kNoLimit;
  double max = kNoLimit;
};

/// min <= coefficients·q <= max (rad).
struct LinearConstraint {
  std::string name;
  JointVector coefficients;
  double min = -kNoLimit;
  double max = kNoLimit;
};

/// Segment a-b swept by a sphere of `radius` (m), in the frame it is attached to.
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
};

/// Box with full side lengths `size`, centred at pose.translation, axes pose.rotation.
struct Box {
  Pose pose;
  Vec3 size = Vec3::Zero();
};

/// Collision geometry rigidly attached to frame `frame` of a chain (0 = base, i+1 = after link i).
struct CollisionShape {
  std::string name;
  int frame = 0;
  std::variant<Capsule, Box> geometry;
};

class KinematicChain {
 public:
  /// Throws std::invalid_argument on inconsistent sizes, min > max, or more than kMaxJoints
  /// links/joints (the YAML loader checks files first and names the key).
  KinematicChain(std::string name, const Transform& base, std::vector<JointSpec> joints,
                 std::vector<DhLink> links, const Transform& tool,
                 std::vector<LinearConstraint> extra_constraints = {},
                 std::vector<CollisionShape> collision = {});

  const std::string& name() const { return name_; }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int num_links() const { return static_cast<int>(links_.size()); }
  const std::vector<JointSpec>& joints() const { return joints_; }
  const std::vector<DhLink>& links() const { return links_; }
  const Transform& base() const { return base_; }
  const Transform& tool() const { return tool_; }
  const std::vector<CollisionShape>& collision() const { return collision_; }
  /// Extra constraints from the model file, as given.
  const std::vector<LinearConstraint>& extra_constraints() const { return extra_; }
  /// Extra constraints plus the link limits of coupled links, as rows on q.
  const std::vector<LinearConstraint>& all_constraints() const { return constraints_; }
  /// Index of the joint named `joint`, or -1.
  int joint_index(std::string_view joint) const;
  /// Frame index (0 = "base", i+1 = links()[i].name, num_links()+1 = "tip"), or -1.
  int frame_index(std::string_view frame) const;

  JointVector lower() const { return lower_; }
  JointVector upper() const { return upper_; }
  /// Mid-point of the joint box (the IK's first start).
  JointVector middle() const { return 0.5 * (lower_ + upper_); }
  JointVector clamp(const JointVector& q) const { return q.cwiseMax(lower_).cwiseMin(upper_); }
  /// Largest violation of the joint box (rad; 0 when inside).
  double joint_limit_violation(const JointVector& q) const;
  /// Largest violation of all_constraints() (rad; 0 when satisfied).
  double constraint_violation(const JointVector& q) const;
  /// Inside the box and the linear constraints, within `tolerance` rad.
  bool is_feasible(const JointVector& q, double tolerance = 1e-9) const {
    return joint_limit_violation(q) <= tolerance && constraint_violation(q) <= tolerance;
  }

  /// q_link = C·q + bias.
  JointVector link_angles(const JointVector& q) const;

  /// Forward kinematics: the tip pose (root frame).
  Transform tip(const JointVector& q) const;
  Pose tip_pose(const JointVector& q) const { return Pose::from_isometry(tip(q)); }
  /// Every frame: out[0] = base, out[i+1] = after link i, out[n+1] = tip. Resizes `out`.
  void frames(const JointVector& q, FrameList& out) const;
  FrameList frames(const JointVector& q) const {
    FrameList f;
    frames(q, f);
    return f;
  }
  /// Tip pose and the geometric Jacobian (6 x num_joints) with respect to q.
  Transform tip_and_jacobian(const JointVector& q, Jacobian& jacobian) const;
  Jacobian jacobian(const JointVector& q) const {
    Jacobian j;
    tip_and_jacobian(q, j);
    return j;
  }
  /// Same, from DH link angles directly (no coupling): 6 x num_links.
  Transform tip_and_link_jacobian(const JointVector& q_link, Jacobian& jacobian) const;
  /// Frames from link angles directly (for tables stated per DH link, e.g. "fingers at q = 0").
  void frames_from_link_angles(const JointVector& q_link, FrameList& out) const;

  /// Upper bound on |tip - base origin| over all q: Σ sqrt(a² + d²) + |HN translation|.
  double max_reach() const { return max_reach_; }
  /// The point max_reach() is measured from (the origin of H0, which lies on the first axis).
  Vec3 reach_center() const { return base_.translation(); }

 private:
  struct LinkConst {
    double a, d, cos_alpha, sin_alpha, offset;
  };
  // The tip pose from the last link frame (rotation r, origin p): that frame times HN.
  Transform with_tool(const Mat3& r, const Vec3& p) const;

  std::string name_;
  Transform base_, tool_;
  std::vector<JointSpec> joints_;
  std::vector<DhLink> links_;
  std::vector<LinearConstraint> extra_, constraints_;
  std::vector<CollisionShape> collision_;
  std::vector<LinkConst> fast_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxJoints>
      coupling_;
  JointVector bias_, lower_, upper_;
  bool identity_coupling_ = false;
  bool tool_is_identity_ = false;
  double max_reach_ = 0.0;
};

}  // namespace ugrasp::robot
