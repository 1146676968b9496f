// Force closure and the Ferrari-Canny ε with reentrant Qhull (see force_closure.hpp).
extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "ugrasp/core/error.hpp"
#include "ugrasp/grasp/force_closure.hpp"

namespace ugrasp::grasp {
namespace {

// Gilbert iterations of the screen before the linear programme. Each costs one pass over the
// wrenches (6 multiply-adds per wrench); a grasp with 0 well outside its hull is usually caught
// in the first few, which the programme would take longer to prove, while a grasp in force
// closure runs them all in vain (4 measured best on random box grasps, docs/force_closure.md).
constexpr int kScreenIterations = 4;
// Numerically flat: the smallest singular value of the centred wrenches below this fraction of
// the largest (eigenvalues of their scatter matrix below its square), whatever the margin says.
constexpr double kRelativeFlatness = 1e-6;
// A lever arm whose part orthogonal to the normal is shorter than this times λ does not orient
// the friction cone (its direction would be rounding noise).
constexpr double kLeverOrientation = 1e-6;

std::string contact_field(std::size_t i, const char* what) {
  return "contact " + std::to_string(i) + ": " + what;
}

// Qhull writes its errors and warnings to a FILE*; each thread keeps one null stream for it (a
// null errfile would make qh_new_qhull fall back to stderr).
class NullStream {
 public:
  NullStream() {
#ifdef _WIN32
    file_ = std::fopen("NUL", "w");
#else
    file_ = std::fopen("/dev/null", "w");
#endif
    if (file_ == nullptr) file_ = std::tmpfile();
  }
  ~NullStream() {
    if (file_ != nullptr) std::fclose(file_);
  }
  NullStream(const NullStream&) = delete;
  NullStream& operator=(const NullStream&) = delete;
  std::FILE* get() const { return file_; }

 private:
  std::FILE* file_ = nullptr;
};

std::FILE* qhull_error_stream() {
  thread_local NullStream stream;
  return stream.get();
}

// Unit tangent t1 for the cone at a contact with inward normal n and lever arm r = p − c.
Vec3 first_tangent(const Vec3& n, const Vec3& r, double torque_scale) {
  Vec3 t = r - r.dot(n) * n;
  const double length = t.norm();
  if (length > kLeverOrientation * torque_scale) return t / length;
  int k = 0;  // the world axis least aligned with n
  n.cwiseAbs().minCoeff(&k);
  t = -n[k] * n;
  t[k] += 1.0;
  return t.normalized();
}

// The smallest singular value of the centred wrench matrix, a lower bound on that of the
// wrench matrix itself (W Wᵀ = S + N w̄ w̄ᵀ ⪰ S for the scatter S), less a rounding allowance;
// 0 when the wrenches are flat (see ForceClosureResult::degenerate).
double spread(std::span<const Vec6> w) {
  Vec6 mean = Vec6::Zero();
  for (const Vec6& x : w) mean += x;
  mean /= static_cast<double>(w.size());
  Mat6 scatter = Mat6::Zero();
  for (const Vec6& x : w) {
    const Vec6 d = x - mean;
    scatter.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat6> solver(scatter, Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) return 0.0;
  const Vec6& eig = solver.eigenvalues();  // ascending
  const double smallest = eig[0], largest = eig[5];
  if (!(smallest > kClosureMargin * kClosureMargin &&
        smallest > kRelativeFlatness * kRelativeFlatness * largest))
    return 0.0;
  return std::sqrt(std::max(smallest - 1e-14 * largest, 0.0));
}

// The linear programme of the qualitative force-closure test (in the manner of Liu, IEEE T-RA
// 15(1), 1999), here
//   maximise s  subject to  Σ_j λ_j w_j = 0,  Σ_j λ_j = 1,  λ_j ≥ s,
// written with μ_j = λ_j − s ≥ 0 and s ≥ 0, solved by a dense two-phase simplex on its 7 rows. Its
// answers are turned into certificates that are checked in floating point with allowances far below
// the margin:
//  - interior: with λ_j ≥ s > 0, Σλ_j = 1, residual r = Σλ_j w_j and σ ≤ σ_min(W), every unit u
//    has max_j u·w_j ≥ (sσ − |r|)/(1 + sN) (split Σλ_j u·w_j = u·r into its positive and
//    negative parts and use Σ_j |u·w_j| ≥ |Wᵀu| ≥ σ), a lower bound on ε;
//  - separated: the optimal dual multipliers y give u = y₁..₆ with u·w_j ≤ s* for every j (phase
//    II) or u·w_j < 0 (phase I infeasible); checked as max_j u·w_j ≤ kClosureMargin·|u|.
enum class Certificate { kInterior, kSeparated, kNone };

class ClosureLp {
 public:
  explicit ClosureLp(std::span<const Vec6> w)
      : n_(static_cast<int>(w.size())), cols_(n_ + 1 + kRows), stride_(cols_ + 1) {
    t_.assign(static_cast<std::size_t>((kRows + 1) * stride_), 0.0);
    Vec6 sum = Vec6::Zero();
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < 6; ++i) at(i, j) = w[static_cast<std::size_t>(j)][i];
      at(6, j) = 1.0;
      sum += w[static_cast<std::size_t>(j)];
    }
    for (int i = 0; i < 6; ++i) at(i, n_) = sum[i];
    at(6, n_) = n_;
    for (int i = 0; i < kRows; ++i) {
      at(i, n_ + 1 + i) = 1.0;  // artificial variables, the first basis
      basis_[static_cast<std::size_t>(i)] = n_ + 1 + i;
    }
    at(6, cols_) = 1.0;  // right-hand side (0, ..., 0, 1)
  }

  Certificate solve(std::span<const Vec6> w, double sigma) {
    // Phase I: minimise the sum of the artificial variables.
    std::vector<double> cost(static_cast<std::size_t>(cols_), 0.0);
    for (int k = 0; k < kRows; ++k) cost[static_cast<std::size_t>(n_ + 1 + k)] = 1.0;
    if (!optimise(cost, cols_)) return Certificate::kNone;
    double infeasibility = 0.0;
    for (int i = 0; i < kRows; ++i)
      if (basis_[static_cast<std::size_t>(i)] > n_) infeasibility += at(i, cols_);
    if (infeasibility > 1e-12) return check_separation(w, cost);
    drive_out_artificials();
    // Phase II: maximise s (minimise −s); artificial variables may no longer enter.
    std::fill(cost.begin(), cost.end(), 0.0);
    cost[static_cast<std::size_t>(n_)] = -1.0;
    if (!optimise(cost, n_ + 1)) return Certificate::kNone;
    if (check_interior(w, sigma)) return Certificate::kInterior;
    return check_separation(w, cost);
  }

 private:
  static constexpr int kRows = 7;
  static constexpr double kPivotTolerance = 1e-11;
  static constexpr double kCostTolerance = 1e-12;

  double& at(int i, int j) { return t_[static_cast<std::size_t>(i * stride_ + j)]; }

  // Simplex iterations over the entering columns [0, enter_limit): Dantzig's rule (most
  // negative reduced cost), switching to Bland's (first negative; no cycling) after 2·(rows + 1)
  // degenerate pivots in a row. The reduced costs are row kRows of the tableau, set up here
  // from `cost` and updated by every pivot. False when the iteration cap is hit (never seen;
  // the caller then falls back to Qhull).
  bool optimise(const std::vector<double>& cost, int enter_limit) {
    for (int j = 0; j <= cols_; ++j) {
      double reduced = j < cols_ ? cost[static_cast<std::size_t>(j)] : 0.0;
      for (int i = 0; i < kRows; ++i)
        reduced -= cost[static_cast<std::size_t>(basis_[static_cast<std::size_t>(i)])] * at(i, j);
      at(kRows, j) = reduced;
    }
    for (int i = 0; i < kRows; ++i) at(kRows, basis_[static_cast<std::size_t>(i)]) = 0.0;
    const int cap = 50 * (cols_ + kRows);
    int degenerate_run = 0;
    for (int iteration = 0; iteration < cap; ++iteration) {
      const bool bland = degenerate_run > 2 * (kRows + 1);
      int enter = -1;
      double most = -kCostTolerance;
      for (int j = 0; j < enter_limit; ++j) {
        const double reduced = at(kRows, j);
        if (reduced < most) {
          enter = j;
          if (bland) break;
          most = reduced;
        }
      }
      if (enter < 0) return true;
      int leave = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int i = 0; i < kRows; ++i) {
        const double a = at(i, enter);
        if (a <= kPivotTolerance) continue;
        const double ratio = at(i, cols_) / a;
        const bool tie_wins =
            leave >= 0 && ratio == best &&
            basis_[static_cast<std::size_t>(i)] < basis_[static_cast<std::size_t>(leave)];
        if (leave < 0 || ratio < best || tie_wins) {
          best = ratio;
          leave = i;
        }
      }
      if (leave < 0) return false;  // unbounded: impossible here (s ≤ 1/N, μ_j ≤ 1)
      degenerate_run = best == 0.0 ? degenerate_run + 1 : 0;
      pivot(leave, enter);
    }
    return false;
  }

  bool in_basis(int j) const { return std::find(basis_.begin(), basis_.end(), j) != basis_.end(); }

  void pivot(int row, int col) {
    const double inv = 1.0 / at(row, col);
    for (int j = 0; j <= cols_; ++j) at(row, j) *= inv;
    at(row, col) = 1.0;
    for (int i = 0; i <= kRows; ++i) {  // the constraint rows and the reduced costs
      if (i == row) continue;
      const double f = at(i, col);
      if (f == 0.0) continue;
      for (int j = 0; j <= cols_; ++j) at(i, j) -= f * at(row, j);
      at(i, col) = 0.0;
    }
    basis_[static_cast<std::size_t>(row)] = col;
  }

  // Artificial variables left in the basis at level 0 are swapped for structural ones where the
  // row allows it (a degenerate pivot); a row that does not is redundant and keeps it at 0.
  void drive_out_artificials() {
    for (int i = 0; i < kRows; ++i) {
      if (basis_[static_cast<std::size_t>(i)] <= n_) continue;
      for (int j = 0; j <= n_; ++j) {
        if (std::abs(at(i, j)) > 1e-9 && !in_basis(j)) {
          pivot(i, j);
          break;
        }
      }
    }
  }

  // Dual multipliers y = c_Bᵀ B⁻¹; B⁻¹ sits in the artificial columns of the tableau.
  Eigen::Matrix<double, kRows, 1> duals(const std::vector<double>& cost) {
    Eigen::Matrix<double, kRows, 1> y = Eigen::Matrix<double, kRows, 1>::Zero();
    for (int k = 0; k < kRows; ++k)
      for (int i = 0; i < kRows; ++i)
        y[k] +=
            cost[static_cast<std::size_t>(basis_[static_cast<std::size_t>(i)])] * at(i, n_ + 1 + k);
    return y;
  }

  Certificate check_separation(std::span<const Vec6> w, const std::vector<double>& cost) {
    const Vec6 u = duals(cost).head<6>();
    const double norm = u.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return Certificate::kNone;
    for (const Vec6& x : w)
      if (u.dot(x) > kClosureMargin * norm) return Certificate::kNone;
    return Certificate::kSeparated;
  }

  bool check_interior(std::span<const Vec6> w, double sigma) {
    std::vector<double> mu(static_cast<std::size_t>(n_ + 1), 0.0);
    for (int i = 0; i < kRows; ++i) {
      const int b = basis_[static_cast<std::size_t>(i)];
      if (b <= n_) mu[static_cast<std::size_t>(b)] = at(i, cols_);
    }
    const double s = mu[static_cast<std::size_t>(n_)];
    if (!(s > 0.0)) return false;
    double total = 0.0, lowest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n_; ++j) {
      const double lambda = mu[static_cast<std::size_t>(j)] + s;
      total += lambda;
      lowest = std::min(lowest, lambda);
    }
    if (!(lowest > 0.0 && total > 0.0)) return false;
    Vec6 residual = Vec6::Zero();
    for (int j = 0; j < n_; ++j)
      residual += ((mu[static_cast<std::size_t>(j)] + s) / total) * w[static_cast<std::size_t>(j)];
    const double smin = lowest / total;
    const double bound = (smin * sigma - residual.norm() - 1e-14) / (1.0 + smin * n_);
    return bound > kClosureMargin;
  }

  int n_, cols_, stride_;
  std::vector<double> t_;
  std::array<int, kRows> basis_{};
};

// Qhull on the wrenches (affine hull already known to be 6-D). Sets epsilon, volume and
// force_closure, or degenerate when Qhull refuses the input.
void qhull_metrics(std::span<const Vec6> w, ForceClosureResult& result) {
  std::vector<coordT> coords(6 * w.size());
  for (std::size_t i = 0; i < w.size(); ++i)
    for (int k = 0; k < 6; ++k) coords[6 * i + k] = w[i][k];
  std::FILE* err = qhull_error_stream();
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err);
  // Default options for 6-D input (exact merging of coplanar facets, Qx) plus FA for the
  // volume. No joggle (QJ): a flat input must be refused, not perturbed into a thin hull.
  char options[] = "qhull FA";
  const int status =
      qh_new_qhull(qh, 6, static_cast<int>(w.size()), coords.data(), False, options, nullptr, err);
  if (status == 0) {
    double epsilon = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      // Unit outward normal; interior points satisfy normal·x + offset ≤ 0.
      epsilon = std::min(epsilon, -facet->offset);
    }
    if (epsilon > kClosureMargin && std::isfinite(epsilon)) {
      result.force_closure = true;
      result.epsilon = epsilon;
      result.volume = qh->totvol;
    }
  } else {
    result.degenerate = true;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
}

enum class Stage { kDegenerate, kSeparated, kInterior, kUndecided };

// The cheap exact stages, in order of cost: finiteness, size and spread (degenerate), then with
// `screen` the Gilbert screen and the linear programme.
Stage classify(std::span<const Vec6> w, bool screen) {
  for (const Vec6& x : w)
    if (!x.allFinite()) return Stage::kDegenerate;
  if (w.size() <= 6) return Stage::kDegenerate;  // no 6-D interior
  const double sigma = spread(w);
  if (sigma == 0.0) return Stage::kDegenerate;
  if (!screen) return Stage::kUndecided;
  if (separable_from_origin(w, kScreenIterations)) return Stage::kSeparated;
  ClosureLp lp(w);
  switch (lp.solve(w, sigma)) {
    case Certificate::kInterior:
      return Stage::kInterior;
    case Certificate::kSeparated:
      return Stage::kSeparated;
    case Certificate::kNone:
      break;
  }
  return Stage::kUndecided;
}

ForceClosureResult evaluate(std::span<const Vec6> w, bool screen) {
  ForceClosureResult result;
  result.wrenches = static_cast<int>(w.size());
  switch (classify(w, screen)) {
    case Stage::kDegenerate:
      result.degenerate = true;
      return result;
    case Stage::kSeparated:
      return result;
    case Stage::kInterior:  // ε still needs the hull
    case Stage::kUndecided:
      break;
  }
  qhull_metrics(w, result);
  return result;
}

}  // namespace

void validate(const FrictionModel& model) {
  const std::string where = "friction model";
  if (!(model.mu > 0.0 && model.mu <= 2.0))
    throw InputError(where, "mu = " + std::to_string(model.mu) + " is outside (0, 2]");
  if (model.cone_edges < 3 || model.cone_edges > 64)
    throw InputError(where,
                     "cone_edges = " + std::to_string(model.cone_edges) + " is outside [3, 64]");
  if (!(model.torsion_ratio > 0.0 && model.torsion_ratio <= 1.0))
    throw InputError(
        where, "torsion_ratio = " + std::to_string(model.torsion_ratio) + " is outside (0, 1]");
}

std::vector<Vec6> grasp_wrenches(std::span<const ContactPoint> contacts, const Vec3& centre,
                                 double torque_scale, const FrictionModel& model) {
  validate(model);
  const std::string where = "force closure";
  if (!(std::isfinite(torque_scale) && torque_scale > 0.0))
    throw InputError(where, "torque_scale = " + std::to_string(torque_scale) + " must be > 0");
  if (!centre.allFinite()) throw InputError(where, "the centre is not finite");
  const int m = model.cone_edges;
  const int per_contact = m + (model.soft_finger ? 2 : 0);
  std::vector<Vec6> w;
  w.reserve(contacts.size() * static_cast<std::size_t>(per_contact));
  // cos θ_j, sin θ_j once for all contacts.
  std::vector<double> c(static_cast<std::size_t>(m)), s(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j) {
    const double theta = 2.0 * kPi * j / m;
    c[static_cast<std::size_t>(j)] = std::cos(theta);
    s[static_cast<std::size_t>(j)] = std::sin(theta);
  }
  const double inv_scale = 1.0 / torque_scale;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const ContactPoint& contact = contacts[i];
    if (!contact.point.allFinite()) throw InputError(where, contact_field(i, "point not finite"));
    const double length = contact.normal.norm();
    if (!std::isfinite(length) || length < 1e-12)
      throw InputError(where, contact_field(i, "normal not finite or zero"));
    const Vec3 n = -contact.normal / length;
    const Vec3 r = contact.point - centre;
    const Vec3 t1 = first_tangent(n, r, torque_scale);
    const Vec3 t2 = n.cross(t1);
    for (int j = 0; j < m; ++j) {
      const auto k = static_cast<std::size_t>(j);
      const Vec3 f = n + model.mu * (c[k] * t1 + s[k] * t2);
      Vec6 x;
      x << f, r.cross(f) * inv_scale;
      w.push_back(x);
    }
    if (model.soft_finger) {
      const Vec3 moment = r.cross(n) * inv_scale;
      const Vec3 torsion = model.torsion_ratio * n;
      Vec6 x;
      x << n, moment + torsion;
      w.push_back(x);
      x << n, moment - torsion;
      w.push_back(x);
    }
  }
  return w;
}

bool separable_from_origin(std::span<const Vec6> wrenches, int iterations) {
  if (wrenches.empty()) return true;
  // Gilbert's algorithm for the point of the hull nearest 0, from the centroid: x stays in the
  // hull and its norm decreases; whenever every wrench satisfies w·x ≥ −margin·|x|, u = −x/|x|
  // is a separating direction (u·w ≤ margin) and ε ≤ margin.
  Vec6 x = Vec6::Zero();
  for (const Vec6& w : wrenches) x += w;
  x /= static_cast<double>(wrenches.size());
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const double norm = x.norm();
    if (!(norm > kClosureMargin)) return false;  // 0 is in the hull or too close to it to tell
    std::size_t support = 0;
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < wrenches.size(); ++j) {
      const double d = wrenches[j].dot(x);
      if (d < lowest) {
        lowest = d;
        support = j;
      }
    }
    if (lowest >= -kClosureMargin * norm) return true;
    // The point of the segment [x, w_support] nearest 0.
    const Vec6 step = wrenches[support] - x;
    const double t = std::clamp(-x.dot(step) / step.squaredNorm(), 0.0, 1.0);
    x += t * step;
  }
  return false;
}

ForceClosureResult evaluate_wrench_hull(std::span<const Vec6> wrenches) {
  return evaluate(wrenches, false);
}

bool in_force_closure(std::span<const Vec6> wrenches) {
  switch (classify(wrenches, true)) {
    case Stage::kDegenerate:
    case Stage::kSeparated:
      return false;
    case Stage::kInterior:
      return true;
    case Stage::kUndecided:
      break;
  }
  ForceClosureResult result;
  qhull_metrics(wrenches, result);
  return result.force_closure;
}

bool in_force_closure(std::span<const ContactPoint> contacts, const Vec3& centre,
                      double torque_scale, const FrictionModel& model) {
  const std::vector<Vec6> w = grasp_wrenches(contacts, centre, torque_scale, model);
  return in_force_closure(w);
}

ForceClosureResult evaluate_force_closure(std::span<const ContactPoint> contacts,
                                          const Vec3& centre, double torque_scale,
                                          const FrictionModel& model) {
  const std::vector<Vec6> w = grasp_wrenches(contacts, centre, torque_scale, model);
  return evaluate(w, true);
}

}  // namespace ugrasp::grasp
