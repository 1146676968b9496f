#include "ugrasp/robot/chain.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ugrasp::robot {
namespace {

// T <- T · Rz(θ) · Tz(d) · Tx(a) · Rx(α), on the rotation columns and translation directly
// (about 30 flops instead of a 4x4 product).
inline void append_dh(Mat3& r, Vec3& p, double theta, double a, double d, double ca, double sa) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const Vec3 x = ct * r.col(0) + st * r.col(1);   // T·Rz(θ): columns 0 and 1 rotate
  const Vec3 y = -st * r.col(0) + ct * r.col(1);  // column 2 (z) is unchanged
  const Vec3 z = r.col(2);
  p += a * x + d * z;  // Tz(d)·Tx(a): translation (a, 0, d) in the rotated frame
  r.col(0) = x;        // ·Rx(α): y and z mix
  r.col(1) = ca * y + sa * z;
  r.col(2) = -sa * y + ca * z;
}

}  // namespace

KinematicChain::KinematicChain(std::string name, const Transform& base,
                               std::vector<JointSpec> joints, std::vector<DhLink> links,
                               const Transform& tool,
                               std::vector<LinearConstraint> extra_constraints,
                               std::vector<CollisionShape> collision)
    : name_(std::move(name)),
      base_(base),
      tool_(tool),
      joints_(std::move(joints)),
      links_(std::move(links)),
      extra_(std::move(extra_constraints)),
      collision_(std::move(collision)) {
  const int nj = num_joints(), nl = num_links();
  if (nl < 1 || nl > kMaxJoints || nj < 1 || nj > kMaxJoints)
    throw std::invalid_argument(name_ + ": a chain needs 1.." + std::to_string(kMaxJoints) +
                                " links and joints");
  lower_.resize(nj);
  upper_.resize(nj);
  for (int j = 0; j < nj; ++j) {
    if (!(joints_[j].min <= joints_[j].max))
      throw std::invalid_argument(name_ + ": joint " + joints_[j].name + " has min > max");
    lower_[j] = joints_[j].min;
    upper_[j] = joints_[j].max;
  }
  coupling_.setZero(nl, nj);
  bias_.resize(nl);
  identity_coupling_ = (nl == nj);
  for (int i = 0; i < nl; ++i) {
    const DhLink& l = links_[i];
    if (static_cast<int>(l.coupling.size()) != nj)
      throw std::invalid_argument(name_ + ": link " + l.name + " coupling has the wrong size");
    if (!(l.min <= l.max))
      throw std::invalid_argument(name_ + ": link " + l.name + " has min > max");
    for (int j = 0; j < nj; ++j) {
      coupling_(i, j) = l.coupling[j];
      if (l.coupling[j] != (i == j ? 1.0 : 0.0)) identity_coupling_ = false;
    }
    bias_[i] = l.bias;
    if (l.bias != 0.0) identity_coupling_ = false;
    fast_.push_back({l.a, l.d, std::cos(l.alpha), std::sin(l.alpha), l.offset});
    max_reach_ += std::hypot(l.a, l.d);
  }
  max_reach_ += tool_.translation().norm();
  tool_is_identity_ = (tool_.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() == 0.0;

  constraints_ = extra_;
  for (const auto& c : constraints_)
    if (c.coefficients.size() != nj)
      throw std::invalid_argument(name_ + ": constraint " + c.name + " has the wrong size");
  // A limited link turns into a row on q: min - bias <= C_i·q <= max - bias. For an identity
  // link the row duplicates the joint box unless its limits are tighter, so it is kept only then.
  for (int i = 0; i < nl; ++i) {
    const DhLink& l = links_[i];
    if (std::isinf(l.min) && std::isinf(l.max)) continue;
    LinearConstraint c;
    c.name = "link " + l.name + " limits";
    c.coefficients = coupling_.row(i).transpose();
    c.min = l.min - l.bias;
    c.max = l.max - l.bias;
    int nonzero = 0, which = -1;
    for (int j = 0; j < nj; ++j)
      if (c.coefficients[j] != 0.0) ++nonzero, which = j;
    if (nonzero == 0) {
      if (l.bias < l.min - 1e-12 || l.bias > l.max + 1e-12)
        throw std::invalid_argument(name_ + ": fixed link " + l.name + " lies outside its limits");
      continue;
    }
    if (nonzero == 1 && c.coefficients[which] == 1.0 && c.min <= lower_[which] &&
        c.max >= upper_[which])
      continue;
    constraints_.push_back(std::move(c));
  }
  for (const auto& s : collision_)
    if (s.frame < 0 || s.frame > nl + 1)
      throw std::invalid_argument(name_ + ": collision shape " + s.name + " has a bad frame");
}

int KinematicChain::joint_index(std::string_view joint) const {
  for (int j = 0; j < num_joints(); ++j)
    if (joints_[j].name == joint) return j;
  return -1;
}

int KinematicChain::frame_index(std::string_view frame) const {
  if (frame == "base") return 0;
  if (frame == "tip") return num_links() + 1;
  for (int i = 0; i < num_links(); ++i)
    if (links_[i].name == frame) return i + 1;
  return -1;
}

double KinematicChain::joint_limit_violation(const JointVector& q) const {
  double v = 0.0;
  for (int j = 0; j < num_joints(); ++j) v = std::max({v, lower_[j] - q[j], q[j] - upper_[j]});
  return v;
}

double KinematicChain::constraint_violation(const JointVector& q) const {
  double v = 0.0;
  for (const auto& c : constraints_) {
    const double s = c.coefficients.dot(q);
    v = std::max({v, c.min - s, s - c.max});
  }
  return v;
}

JointVector KinematicChain::link_angles(const JointVector& q) const {
  if (identity_coupling_) return q;
  return coupling_ * q + bias_;
}

Transform KinematicChain::with_tool(const Mat3& r, const Vec3& p) const {
  Transform t;
  t.linear() = r;
  t.translation() = p;
  t.makeAffine();
  if (!tool_is_identity_) t = t * tool_;
  return t;
}

Transform KinematicChain::tip(const JointVector& q) const {
  const JointVector ql = link_angles(q);
  Mat3 r = base_.linear();
  Vec3 p = base_.translation();
  for (int i = 0; i < num_links(); ++i) {
    const LinkConst& l = fast_[i];
    append_dh(r, p, ql[i] + l.offset, l.a, l.d, l.cos_alpha, l.sin_alpha);
  }
  return with_tool(r, p);
}

void KinematicChain::frames_from_link_angles(const JointVector& q_link, FrameList& out) const {
  const int n = num_links();
  out.resize(n + 2);
  Mat3 r = base_.linear();
  Vec3 p = base_.translation();
  out[0] = base_;
  for (int i = 0; i < n; ++i) {
    const LinkConst& l = fast_[i];
    append_dh(r, p, q_link[i] + l.offset, l.a, l.d, l.cos_alpha, l.sin_alpha);
    out[i + 1].linear() = r;
    out[i + 1].translation() = p;
    out[i + 1].makeAffine();
  }
  out[n + 1] = tool_is_identity_ ? out[n] : out[n] * tool_;
}

void KinematicChain::frames(const JointVector& q, FrameList& out) const {
  frames_from_link_angles(link_angles(q), out);
}

Transform KinematicChain::tip_and_link_jacobian(const JointVector& q_link, Jacobian& jac) const {
  const int n = num_links();
  // Axis z_{i-1} and origin o_{i-1} of each joint (the frame before link i).
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxJoints> axes(3, n),
      origins(3, n);
  Mat3 r = base_.linear();
  Vec3 p = base_.translation();
  for (int i = 0; i < n; ++i) {
    axes.col(i) = r.col(2);
    origins.col(i) = p;
    const LinkConst& l = fast_[i];
    append_dh(r, p, q_link[i] + l.offset, l.a, l.d, l.cos_alpha, l.sin_alpha);
  }
  const Transform t = with_tool(r, p);
  const Vec3 tip = t.translation();
  jac.resize(6, n);
  for (int i = 0; i < n; ++i) {
    const Vec3 z = axes.col(i);
    jac.col(i).head<3>() = z.cross(tip - origins.col(i));  // revolute: v = z × (p - o)
    jac.col(i).tail<3>() = z;
  }
  return t;
}

Transform KinematicChain::tip_and_jacobian(const JointVector& q, Jacobian& jac) const {
  if (identity_coupling_) return tip_and_link_jacobian(q, jac);
  Jacobian jl;
  const Transform t = tip_and_link_jacobian(link_angles(q), jl);
  jac.noalias() = jl.lazyProduct(coupling_);  // chain rule: ∂x/∂q = ∂x/∂q_link · C
  return t;
}

}  // namespace ugrasp::robot
