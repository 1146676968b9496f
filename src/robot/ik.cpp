#include "ugrasp/robot/ik.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ugrasp::robot {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Rows =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxJoints, kMaxJoints>;

constexpr double kAtBound = 1e-9;       // rad: a value this close to a bound is on it
constexpr double kFeasibleTol = 1e-10;  // rad: accepted violation after projection

// Rotation vector of R (axis·angle, angle in [0, π]): the SO(3) log on matrices.
Vec3 log_rotation(const Mat3& r) {
  const double c = 0.5 * (r.trace() - 1.0);
  const Vec3 v = 0.5 * Vec3(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));  // sinθ·axis
  const double s = v.norm();
  if (c > -0.99) {
    if (s < 1e-12) return v;
    return v * (std::atan2(s, c) / s);
  }
  const Eigen::AngleAxisd aa(r);  // near π the antisymmetric part loses the axis
  return aa.angle() * aa.axis();
}

struct PoseError {
  Vec6 e;  // [Δp ; L·Δω]
  double position = 0.0, orientation = 0.0;
};

PoseError pose_error(const Transform& t, const Pose& target, const Mat3& target_r, double scale) {
  PoseError pe;
  const Vec3 dp = target.translation - t.translation();
  const Vec3 dw = log_rotation(target_r * t.linear().transpose());
  pe.e.head<3>() = dp;
  pe.e.tail<3>() = scale * dw;
  pe.position = dp.norm();
  pe.orientation = dw.norm();
  return pe;
}

// Orthonormal basis of the active constraint normals, built row by row (Gram-Schmidt).
struct ActiveSet {
  Rows q;  // orthonormal rows
  int size = 0;
  void reset(int n) {
    q.resize(n, n);
    size = 0;
  }
  // Adds normal `c`; false when it is (numerically) already spanned.
  bool add(const JointVector& c) {
    JointVector v = c;
    for (int k = 0; k < size; ++k) v -= q.row(k).transpose() * q.row(k).dot(v);
    const double norm = v.norm();
    if (norm < 1e-9 * std::max(1.0, c.norm())) return false;
    q.row(size++) = (v / norm).transpose();
    return true;
  }
  // x - Qᵀ Q x: the component of x along the free directions.
  JointVector project(const JointVector& x) const {
    JointVector y = x;
    for (int k = 0; k < size; ++k) y -= q.row(k).transpose() * q.row(k).dot(x);
    return y;
  }
};

// Clamp into the box, then alternating projections onto the violated rows and the box
// (converges for a non-empty polytope).
JointVector make_feasible(const KinematicChain& chain, const JointVector& x) {
  JointVector q = chain.clamp(x);
  for (int sweep = 0; sweep < 200 && chain.constraint_violation(q) > kFeasibleTol; ++sweep) {
    for (const auto& c : chain.all_constraints()) {
      const double s = c.coefficients.dot(q), nn = c.coefficients.squaredNorm();
      if (s < c.min) q += ((c.min - s) / nn) * c.coefficients;
      if (s > c.max) q += ((c.max - s) / nn) * c.coefficients;
      q = chain.clamp(q);
    }
  }
  return q;
}

}  // namespace

IkSolver::IkSolver(const KinematicChain& chain, IkOptions options)
    : chain_(chain), options_(std::move(options)) {}

IkResult solve_ik(const KinematicChain& chain, const Pose& target, const IkOptions& options) {
  return IkSolver(chain, options).solve(target);
}

IkResult IkSolver::solve(const Pose& target) const { return solve(target, options_); }

JointVector IkSolver::random_feasible(Rng& rng) const {
  const int n = chain_.num_joints();
  const JointVector lo = chain_.lower(), hi = chain_.upper();
  JointVector q(n);
  for (int attempt = 0; attempt < 200; ++attempt) {
    for (int j = 0; j < n; ++j) {
      const double a = std::isfinite(lo[j]) ? lo[j] : -kPi;
      const double b = std::isfinite(hi[j]) ? hi[j] : kPi;
      q[j] = rng.uniform(std::min(a, b), std::max(a, b));
    }
    if (chain_.constraint_violation(q) <= 0.0) return q;
  }
  return make_feasible(chain_, q);
}

namespace {

class StartSolver {
 public:
  StartSolver(const KinematicChain& chain, const IkOptions& o, const Pose& target)
      : chain_(chain), o_(o), target_(target), target_r_(target.matrix()), n_(chain.num_joints()) {
    lo_ = chain.lower();
    hi_ = chain.upper();
  }

  // Feasible point near x: clamp into the box, then alternating projections onto the violated
  // linear rows; if that does not settle, the feasible point on the segment from `from` (which is
  // feasible) to clamp(x).
  JointVector project(const JointVector& from, const JointVector& x) const {
    JointVector y = chain_.clamp(x);
    const auto& rows = chain_.all_constraints();
    if (rows.empty()) return y;
    for (int sweep = 0; sweep < 8; ++sweep) {
      bool moved = false;
      for (const auto& c : rows) {
        const double s = c.coefficients.dot(y);
        double target = s;
        if (s < c.min) target = c.min;
        if (s > c.max) target = c.max;
        if (target != s) {
          y += ((target - s) / c.coefficients.squaredNorm()) * c.coefficients;
          y = chain_.clamp(y);
          moved = true;
        }
      }
      if (!moved || chain_.constraint_violation(y) <= kFeasibleTol) break;
    }
    if (chain_.constraint_violation(y) <= kFeasibleTol) return y;
    // Ratio test along from -> clamp(x): the largest t keeping every row satisfied.
    const JointVector z = chain_.clamp(x), d = z - from;
    double t = 1.0;
    for (const auto& c : rows) {
      const double s0 = c.coefficients.dot(from), ds = c.coefficients.dot(d);
      if (ds > 0 && s0 + t * ds > c.max) t = std::max(0.0, (c.max - s0) / ds);
      if (ds < 0 && s0 + t * ds < c.min) t = std::max(0.0, (c.min - s0) / ds);
    }
    return from + t * d;
  }

  // Runs damped least squares from q0; returns true and fills `out` when converged.
  bool run(const JointVector& q0, IkSolution& out, int& iterations) const {
    JointVector q = q0;
    Jacobian jac, jac_try;
    Transform t = chain_.tip_and_jacobian(q, jac);
    PoseError err = pose_error(t, target_, target_r_, o_.rotation_scale);
    double cost = err.e.squaredNorm();
    double lambda = o_.damping;
    double window_cost = cost;
    int window_start = 0;
    ActiveSet active;
    const auto& rows = chain_.all_constraints();
    for (int it = 0; it < o_.max_iterations; ++it) {
      if (err.position <= o_.position_tolerance && err.orientation <= o_.orientation_tolerance) {
        out.joints = q;
        out.position_error = err.position;
        out.orientation_error = err.orientation;
        return true;
      }
      ++iterations;
      Jacobian js = jac;
      js.bottomRows<3>() *= o_.rotation_scale;
      const double mu = 0.5 * cost + lambda;  // Sugihara (2011): damping tracks the error

      // Damped least squares restricted to the free directions; grow the active set while the
      // step pushes through a bound the point already sits on.
      active.reset(n_);
      JointVector dq(n_);
      for (int pass = 0; pass <= n_; ++pass) {
        Jacobian jp = js;
        if (active.size > 0)
          for (int r = 0; r < 6; ++r) jp.row(r) = active.project(js.row(r).transpose()).transpose();
        Mat6 m = jp.lazyProduct(jp.transpose());  // small: no GEMM path
        m.diagonal().array() += mu;
        const Vec6 y = m.llt().solve(err.e);
        dq = jp.transpose() * y;
        bool added = false;
        for (int j = 0; j < n_ && !added; ++j) {
          const bool at_lo = q[j] <= lo_[j] + kAtBound && dq[j] < 0;
          const bool at_hi = q[j] >= hi_[j] - kAtBound && dq[j] > 0;
          if (at_lo || at_hi) added = active.add(JointVector::Unit(n_, j));
        }
        for (std::size_t k = 0; k < rows.size() && !added; ++k) {
          const auto& c = rows[k];
          const double s = c.coefficients.dot(q), ds = c.coefficients.dot(dq);
          if ((s <= c.min + kAtBound && ds < 0) || (s >= c.max - kAtBound && ds > 0))
            added = active.add(c.coefficients);
        }
        if (!added) break;
      }

      const JointVector q_try = project(q, q + dq);
      const Transform t_try = chain_.tip_and_jacobian(q_try, jac_try);
      const PoseError err_try = pose_error(t_try, target_, target_r_, o_.rotation_scale);
      const double cost_try = err_try.e.squaredNorm();
      if (cost_try < cost) {
        q = q_try;
        t = t_try;
        jac = jac_try;
        err = err_try;
        cost = cost_try;
        lambda = std::max(0.5 * lambda, o_.damping);
      } else {
        lambda *= 4.0;
        if (lambda > 1e6) break;  // no descent direction left: a local minimum at the limits
      }
      if (it - window_start >= o_.stall_window) {
        if (cost > 0.25 * window_cost) break;  // |e| has not halved: abandon this start
        window_cost = cost;
        window_start = it;
      }
    }
    if (err.position <= o_.position_tolerance && err.orientation <= o_.orientation_tolerance) {
      out.joints = q;
      out.position_error = err.position;
      out.orientation_error = err.orientation;
      return true;
    }
    return false;
  }

 private:
  const KinematicChain& chain_;
  const IkOptions& o_;
  const Pose& target_;
  Mat3 target_r_;
  int n_;
  JointVector lo_, hi_;
};

}  // namespace

IkResult IkSolver::solve(const Pose& target, const IkOptions& o) const {
  if (o.solutions < 1 || o.max_attempts < 1 || o.max_iterations < 1 || !(o.rotation_scale > 0) ||
      !(o.damping > 0) || !(o.position_tolerance > 0) || !(o.orientation_tolerance > 0))
    throw std::invalid_argument("IkOptions: counts, tolerances, scale and damping must be > 0");
  IkResult result;
  const double distance = (target.translation - chain_.reach_center()).norm();
  if (distance > chain_.max_reach() + o.position_tolerance) {
    result.status = IkStatus::kBeyondReach;
    return result;
  }
  const StartSolver solver(chain_, o, target);
  const Rng rng(o.seed);
  for (int attempt = 0; attempt < o.max_attempts; ++attempt) {
    JointVector start;
    if (attempt == 0) {
      start = o.initial ? *o.initial : chain_.middle();
      if (start.size() != chain_.num_joints())
        throw std::invalid_argument("IkOptions::initial has the wrong number of joints");
      start = make_feasible(chain_, start);
    } else {
      Rng r = rng.stream(static_cast<std::uint64_t>(attempt));
      start = random_feasible(r);
    }
    ++result.attempts;
    IkSolution s;
    if (!solver.run(start, s, result.iterations)) continue;
    if (!chain_.is_feasible(s.joints, 1e-9)) continue;  // cannot happen: every step is projected
    bool distinct = true;
    for (const auto& other : result.solutions)
      if ((other.joints - s.joints).norm() < o.distinct_distance) distinct = false;
    if (!distinct) continue;
    result.solutions.push_back(std::move(s));
    if (static_cast<int>(result.solutions.size()) >= o.solutions) break;
  }
  result.status = result.solutions.empty() ? IkStatus::kNotConverged : IkStatus::kSolved;
  return result;
}

}  // namespace ugrasp::robot
