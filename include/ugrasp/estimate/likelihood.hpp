// The proximity/visibility measurement model of the paper, Eq. (4)–(6), with 80 % trimming.
//
// For a pose hypothesis X = (R, t) and measured points d_i (world frame), each point and the
// viewpoint are mapped into the object frame, q_i = Rᵀ(d_i − t), v = Rᵀ(viewpoint − t), and
// x0_i = shape.closest_visible(q_i, v) is the closest model point whose outward normal faces the
// viewpoint (Eq. 4; docs/design.md "Visibility"). The residual r_i = R(q_i − x0_i) is in the world
// frame and its potential is e_i = r_iᵀ C_i⁻¹ r_i. The data potential (Eq. 6) sums e_i over the
// ⌈keep_fraction·m⌉ best-explained points only (§3.2 "only the 80 % of the measurements with
// the highest likelihood are kept"; docs/design.md "Outliers"), and the annealed log-likelihood of
// Eq. (5) is −½·potential/τ. The normalisation constant of Eq. (4) is the same for every pose
// and is dropped; weights are normalised in the log domain by the Scaling Series.
//
// Heavy-tailed alternative (OutlierModel::kMixture, docs/estimate.md "Outliers"): every point
// counts, each through a Gaussian–uniform mixture p(d_i) = (1 − w)·N(r_i; 0, C) + w/V, w the
// prior outlier fraction and V the volume of a ball of radius outlier_radius about the object.
// With λ = w/(1 − w)·(2π)^{3/2}·√det C / V, −2 log p(d_i) is, up to a constant,
// φ(e_i) = 2 ln(1 + λ) − 2 ln(e^{−e_i/2} + λ): ≈ e_i near the surface (φ(0) = 0), never above
// 2 ln(1 + 1/λ) (≈ 11 at the defaults), so a far point costs a bounded amount instead of
// being dropped by rank. The data potential is Σ φ(e_i), Eq. (5)'s −½·potential/τ unchanged.
//
// Sensor covariance C (docs/design.md "Sensor noise"): σ²I by default (σ = 5 mm, read as a standard
// deviation per axis), a full 3×3 world-frame matrix, or σ² stretched by k along each point's
// viewing ray u_i = (d_i − viewpoint)/‖d_i − viewpoint‖: C_i = σ²(I + (k² − 1) u_i u_iᵀ), whose
// inverse is σ⁻²(I − (1 − 1/k²) u_i u_iᵀ) (stereo depth is noisier than the image directions;
// §5.3.3 tried k² = 2).
//
// Thread-safety: a PointCloudLikelihood is immutable after construction; potential() is const
// and may run concurrently (it uses a thread_local scratch buffer). Lifetime: it keeps a
// reference to the shape, which must outlive it; the points are copied.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

/// The sensor noise model of Eq. (4).
struct SensorNoise {
  /// Standard deviation per axis (m), C = σ²I. Range (0, ∞); default 5 mm (paper §3 and
  /// Eq. (11): "C = 0.005·I₃", read as 5 mm standard deviation; docs/design.md "Sensor noise").
  double sigma = 0.005;
  /// Full 3×3 world-frame covariance (m²), symmetric positive definite; overrides `sigma`.
  std::optional<Mat3> covariance;
  /// k >= 1: the standard deviation along each point's viewing ray is k·σ. Default 1 (no
  /// stretch). Only with the isotropic `sigma` (not with `covariance`). §5.3.3 tried k = √2.
  double ray_stretch = 1.0;
};

/// How points the model does not explain are treated (docs/estimate.md "Outliers").
enum class OutlierModel {
  /// The paper's §3.2: only the ⌈keep_fraction·m⌉ best-explained points count.
  kTrimmed,
  /// Every point counts through the Gaussian–uniform mixture φ(e) (file comment).
  kMixture,
};

struct LikelihoodOptions {
  SensorNoise noise;
  OutlierModel outlier_model = OutlierModel::kTrimmed;
  /// kMixture: the prior outlier fraction w. Range (0, 1); default 0.5 (with the radius below,
  /// the best of w ∈ {0.3, 0.5, 0.7} × r ∈ {0.05, 0.17} m at 40 % outliers on `ugrasp synth`
  /// box clouds; docs/estimate.md "Outliers").
  double outlier_fraction = 0.5;
  /// kMixture: outliers are uniform in a ball of this radius (m), V = 4/3·π·r³: the object's
  /// neighbourhood. Range (0, 100]; default 0.05 m (cap 2 ln(1 + 1/λ) ≈ 11 at σ = 5 mm).
  double outlier_radius = 0.05;
  /// Fraction of the points that count, per pose (the best-explained ones). Range (0, 1];
  /// default 0.8 (paper §3.2, "only the 80 % of the measurements with the highest likelihood
  /// are kept"). 1 disables trimming. kTrimmed only: the mixture counts every point.
  double keep_fraction = 0.8;
  /// A point with no visible model point (found == false: the viewpoint is inside the shape
  /// under this pose) costs the potential of a residual of this length along the sensor's
  /// most precise direction. Range (0, ∞); default 1 m: larger than any residual of a tabletop
  /// scene, yet finite so that log weights stay comparable.
  double unexplained_distance = 1.0;
};

/// ⌈fraction·m⌉ clamped to [1, m] (with a 1e-9 guard so that 0.8·20 counts 16, not 17).
inline std::size_t kept_point_count(std::size_t m, double fraction) {
  if (m == 0) return 0;
  const double k = std::ceil(fraction * static_cast<double>(m) - 1e-9);
  return std::clamp<std::size_t>(static_cast<std::size_t>(std::max(k, 1.0)), 1, m);
}

template <Shape S>
class PointCloudLikelihood {
 public:
  /// `points` and `viewpoint` in the world frame, metres. Throws std::invalid_argument for an
  /// empty or non-finite cloud, a non-finite viewpoint or invalid options (callers that face
  /// users validate first and throw InputError; see estimate.hpp).
  PointCloudLikelihood(const S& shape, std::vector<Vec3> points, const Vec3& viewpoint,
                       const LikelihoodOptions& options = {})
      : shape_(shape), points_(std::move(points)), viewpoint_(viewpoint), options_(options) {
    if (points_.empty()) throw std::invalid_argument("likelihood: the cloud is empty");
    for (const Vec3& p : points_)
      if (!p.allFinite()) throw std::invalid_argument("likelihood: non-finite point");
    if (!viewpoint_.allFinite()) throw std::invalid_argument("likelihood: non-finite viewpoint");
    if (!(options.keep_fraction > 0.0 && options.keep_fraction <= 1.0))
      throw std::invalid_argument("likelihood: keep_fraction must be in (0, 1]");
    if (!(options.unexplained_distance > 0.0) || !std::isfinite(options.unexplained_distance))
      throw std::invalid_argument("likelihood: unexplained_distance must be positive");
    if (!(options.outlier_fraction > 0.0 && options.outlier_fraction < 1.0))
      throw std::invalid_argument("likelihood: outlier_fraction must be in (0, 1)");
    if (!(options.outlier_radius > 0.0 && options.outlier_radius <= 100.0))
      throw std::invalid_argument("likelihood: outlier_radius must be in (0, 100] m");
    const SensorNoise& n = options.noise;
    double min_variance;
    double det_covariance;
    if (n.covariance) {
      const Mat3& c = *n.covariance;
      if (!c.allFinite() || (c - c.transpose()).norm() > 1e-12 * c.norm())
        throw std::invalid_argument("likelihood: covariance must be finite and symmetric");
      Eigen::SelfAdjointEigenSolver<Mat3> eig(c);
      if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0))
        throw std::invalid_argument("likelihood: covariance must be positive definite");
      if (n.ray_stretch != 1.0)
        throw std::invalid_argument("likelihood: ray_stretch needs the isotropic sigma");
      information_ = c.inverse();
      det_covariance = eig.eigenvalues().prod();
      mode_ = Mode::kFull;
      min_variance = eig.eigenvalues().minCoeff();
    } else {
      if (!(n.sigma > 0.0) || !std::isfinite(n.sigma))
        throw std::invalid_argument("likelihood: sigma must be positive and finite");
      if (!(n.ray_stretch >= 1.0) || !std::isfinite(n.ray_stretch))
        throw std::invalid_argument("likelihood: ray_stretch must be >= 1");
      inv_sigma2_ = 1.0 / (n.sigma * n.sigma);
      min_variance = n.sigma * n.sigma;
      det_covariance = std::pow(min_variance, 3) * n.ray_stretch * n.ray_stretch;
      if (n.ray_stretch != 1.0) {
        mode_ = Mode::kRay;
        ray_shrink_ = 1.0 - 1.0 / (n.ray_stretch * n.ray_stretch);
        rays_.reserve(points_.size());
        for (const Vec3& p : points_) {
          const Vec3 u = p - viewpoint_;
          rays_.push_back(u.norm() > 0.0 ? Vec3(u.normalized()) : Vec3::Zero());
        }
      }
    }
    unexplained_potential_ =
        options.unexplained_distance * options.unexplained_distance / min_variance;
    // e_i >= |r|² / (largest variance): along a stretched ray the variance is k²σ².
    min_information_ =
        n.covariance
            ? 1.0 / Eigen::SelfAdjointEigenSolver<Mat3>(*n.covariance).eigenvalues().maxCoeff()
            : 1.0 / (n.sigma * n.sigma * n.ray_stretch * n.ray_stretch);
    box_ = shape_.bounding_box();
    // 1 nm per metre of scale: far above the rounding of a surface point or of the distance.
    box_slack_ = 1e-9 * (1.0 + box_.diagonal().norm() + box_.center().norm());
    kept_ = kept_point_count(points_.size(), options.keep_fraction);
    const double r = options.outlier_radius;
    outlier_density_ratio_ = std::pow(2.0 * std::numbers::pi, 1.5) * std::sqrt(det_covariance) /
                             (4.0 / 3.0 * std::numbers::pi * r * r * r);
    if (options.outlier_model == OutlierModel::kMixture) {
      mixture_ = true;
      kept_ = points_.size();
      const double w = options.outlier_fraction;
      mixture_lambda_ = w / (1.0 - w) * outlier_density_ratio_;
      mixture_offset_ = 2.0 * std::log1p(mixture_lambda_);
    }
  }

  std::size_t point_count() const { return points_.size(); }
  /// Number of points that count in the trimmed potential: ⌈keep_fraction·m⌉.
  std::size_t kept_count() const { return kept_; }
  const std::vector<Vec3>& points() const { return points_; }
  const Vec3& viewpoint() const { return viewpoint_; }
  const LikelihoodOptions& options() const { return options_; }
  const S& shape() const { return shape_; }
  /// The potential charged for a point with no visible model point.
  double unexplained_potential() const { return unexplained_potential_; }
  /// κ = (2π)^{3/2}·√det C / V: the uniform's density over the Gaussian's peak (any model).
  double outlier_density_ratio() const { return outlier_density_ratio_; }
  /// kMixture: λ = w/(1 − w)·κ (file comment); 0 for kTrimmed.
  double mixture_lambda() const { return mixture_lambda_; }
  /// The per-point potential that enters the sum: φ(e) for kMixture, e itself for kTrimmed.
  double counted_potential(double e) const {
    return mixture_ ? mixture_offset_ - 2.0 * std::log(std::exp(-0.5 * e) + mixture_lambda_) : e;
  }
  /// kMixture: e_i above which a point is more likely an outlier than not at the prior w,
  /// (1 − w)·N = w/V ⇔ e = 2 ln(1/λ); +∞ for kTrimmed.
  double mixture_crossover() const {
    return mixture_ ? -2.0 * std::log(mixture_lambda_) : std::numeric_limits<double>::infinity();
  }

  /// e_i for every point (untrimmed, before the mixture's φ), in cloud order: the terms of
  /// Eq. (6).
  void point_potentials(const Pose& pose, std::vector<double>& out) const {
    out.resize(points_.size());
    for_each_term(pose, [&out](std::size_t i, double e) { out[i] = e; });
  }

  /// kMixture: Σ φ(e_i) over all points. kTrimmed:
  /// the trimmed data potential of Eq. (6): the sum of the kept_count() smallest e_i. When at
  /// most 8 points are trimmed (clouds of up to 40 points at 0.8) the trimmed ones are held
  /// back in a small array while the others are summed, no sort and no buffer; otherwise
  /// std::nth_element on a thread-local buffer. For shapes with costly queries (kCostlyQueries:
  /// meshes) a point whose bounding-box lower bound already exceeds kept_count() exact terms is
  /// never queried: it is surely trimmed, and the result is bit-identical (bounded_terms()).
  double potential(const Pose& pose) const {
    const std::size_t dropped = points_.size() - kept_;
    double sum = 0.0;
    if (mixture_) {  // Σ φ(e_i) over every point
      for_each_term(pose, [&](std::size_t, double e) { sum += counted_potential(e); });
      return sum;
    }
    if (dropped == 0) {
      for_each_term(pose, [&sum](std::size_t, double e) { sum += e; });
      return sum;
    }
    if (dropped <= kHeldBack) {
      if constexpr (kCostlyQueries<S>) {
        thread_local std::vector<double> terms;
        bounded_terms(pose, terms);
        return held_back_sum(dropped, [&](auto&& f) {
          for (std::size_t i = 0; i < terms.size(); ++i) f(i, terms[i]);
        });
      } else {
        return held_back_sum(dropped, [&](auto&& f) { for_each_term(pose, f); });
      }
    }
    thread_local std::vector<double> scratch;
    point_potentials(pose, scratch);
    std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(kept_ - 1),
                     scratch.end());
    for (std::size_t i = 0; i < kept_; ++i) sum += scratch[i];
    return sum;
  }

  /// kMixture at an annealing step: the mixture whose Gaussian has covariance s·C (s >= 1; the
  /// Scaling Series' τ_n, so that this potential divided by τ_n is −2 log of that mixture, as
  /// the trimmed Gaussian's is of N(0, τ_n·C)): Σ s·φ_s(e_i/s), φ_s with λ·s^{3/2}. Its cap
  /// grows with s (≈ 11 at s = 1, ≈ 58 at s = 33), so early, coarse iterations keep the
  /// Gaussian's wide basin and late ones the mixture's robustness. s = 1 is potential(pose);
  /// kTrimmed ignores s.
  double potential(const Pose& pose, double inflation) const {
    if (!mixture_ || inflation == 1.0) return potential(pose);
    const double lambda = mixture_lambda_ * inflation * std::sqrt(inflation);
    const double offset = 2.0 * std::log1p(lambda), half_inverse = -0.5 / inflation;
    double sum = 0.0;
    for_each_term(pose, [&](std::size_t, double e) {
      sum += offset - 2.0 * std::log(std::exp(half_inverse * e) + lambda);
    });
    return inflation * sum;
  }

  /// log p(D | X) up to a constant, at temperature τ (Eq. 5 with the potential divided by τ).
  double log_likelihood(const Pose& pose, double temperature = 1.0) const {
    return -0.5 * potential(pose) / temperature;
  }

 private:
  enum class Mode { kIsotropic, kRay, kFull };
  static constexpr std::size_t kHeldBack = 8;

  // Σ of all terms but the `dropped` largest, as `each(f)` calls f(i, e_i) in cloud order: the
  // largest seen so far are held back in a small array, the others summed as they come.
  template <class Each>
  static double held_back_sum(std::size_t dropped, Each&& each) {
    std::array<double, kHeldBack> held{};
    std::size_t n_held = 0;
    double sum = 0.0;
    each([&](std::size_t, double e) {
      if (n_held < dropped) {
        held[n_held++] = e;
        return;
      }
      std::size_t smallest = 0;  // the smallest held term: the one a larger e displaces
      for (std::size_t j = 1; j < dropped; ++j)
        if (held[j] < held[smallest]) smallest = j;
      if (e > held[smallest]) std::swap(e, held[smallest]);
      sum += e;
    });
    return sum;
  }

  // e_i of point i, whose object-frame position is q (Eq. 4 with the chosen covariance).
  double term(std::size_t i, const Vec3& q, const Vec3& view_obj, const Mat3& rt,
              const Mat3& info_obj) const {
    const SurfacePoint x0 = shape_.closest_visible(q, view_obj);
    if (!x0.found) return unexplained_potential_;
    const Vec3 r = q - x0.point;  // object frame; ‖R r‖ = ‖r‖
    switch (mode_) {
      case Mode::kIsotropic:
        break;
      case Mode::kRay: {
        const double along = r.dot(rt * rays_[i]);
        return (r.squaredNorm() - ray_shrink_ * along * along) * inv_sigma2_;
      }
      case Mode::kFull:
        return r.dot(info_obj * r);
    }
    return r.squaredNorm() * inv_sigma2_;
  }

  // Calls f(i, e_i) for every point in cloud order.
  template <class F>
  void for_each_term(const Pose& pose, F&& f) const {
    const Mat3 rt = pose.matrix().transpose();
    const Vec3 view_obj = rt * (viewpoint_ - pose.translation);
    Mat3 info_obj = Mat3::Zero();  // Rᵀ C⁻¹ R: rᵀC⁻¹r on the object-frame residual
    if (mode_ == Mode::kFull) info_obj = rt * information_ * rt.transpose();
    for (std::size_t i = 0; i < points_.size(); ++i)
      f(i, term(i, rt * (points_[i] - pose.translation), view_obj, rt, info_obj));
  }

  // The terms in cloud order, +∞ for points that are surely trimmed: in increasing order of the
  // lower bound e_i ≥ min_information·d(q_i, box)² (capped by the unexplained potential, which a
  // found = false point costs), points are queried until kept_count() exact terms lie strictly
  // below the next bound; the rest are skipped. A skipped term exceeds kept_ others, so it is
  // among the trimmed, and held_back_sum() treats +∞ exactly as it would the true value (it
  // enters the held array on arrival and stays): the sum is bit-identical. No skip can happen
  // before kept_ terms are exact, so only the m − kept_ largest bounds (by bound, then index)
  // need an order: the others are queried first, in cloud order, without sorting.
  void bounded_terms(const Pose& pose, std::vector<double>& terms) const {
    const std::size_t m = points_.size();
    const std::size_t late = m - kept_;  // 1..kHeldBack here
    const Mat3 rt = pose.matrix().transpose();
    const Vec3 view_obj = rt * (viewpoint_ - pose.translation);
    Mat3 info_obj = Mat3::Zero();
    if (mode_ == Mode::kFull) info_obj = rt * information_ * rt.transpose();
    thread_local BoundScratch scratch;  // one thread-local lookup per pose
    BoundScratch& s = scratch;
    s.reserve(m);
    Vec3* q = s.q.data();
    double* bound = s.bound.data();
    char* late_flag = s.late.data();
    terms.assign(m, std::numeric_limits<double>::infinity());
    // top[0, n_top): the `late` largest bounds so far, ascending by (bound, index).
    std::array<std::uint32_t, kHeldBack> top{};
    std::size_t n_top = 0;
    const auto before = [bound](std::uint32_t a, std::uint32_t b) {
      return bound[a] < bound[b] || (bound[a] == bound[b] && a < b);
    };
    for (std::size_t i = 0; i < m; ++i) {
      q[i] = rt * (points_[i] - pose.translation);
      // Distance to the box, branch-free (the same value as AlignedBox::exteriorDistance).
      const Vec3 out = (box_.min() - q[i]).cwiseMax(q[i] - box_.max()).cwiseMax(0.0);
      const double d = std::max(0.0, std::sqrt(out.squaredNorm()) - box_slack_);
      bound[i] = std::min(d * d * min_information_, unexplained_potential_);
      late_flag[i] = 0;
      const auto k = static_cast<std::uint32_t>(i);
      if (n_top < late) {  // append, then move down to its place
        std::size_t j = n_top++;
        for (top[j] = k; j > 0 && before(top[j], top[j - 1]); --j) std::swap(top[j], top[j - 1]);
      } else if (before(top[0], k)) {  // displace the smallest of the top, then move it up
        top[0] = k;
        for (std::size_t j = 0; j + 1 < n_top && before(top[j + 1], top[j]); ++j)
          std::swap(top[j], top[j + 1]);
      }
    }
    // The first kept_ (in bound order) are all queried: their largest exact term gates the rest.
    // Each late term that is queried and smaller replaces the largest, so only the largest
    // min(kept_, late + 1) of them matter: `big`, descending; big[0] is the gate.
    for (std::size_t j = 0; j < n_top; ++j) late_flag[top[j]] = 1;
    const std::size_t c = std::min(kept_, late + 1);
    std::array<double, kHeldBack + 1> big{};
    std::size_t n_big = 0;
    const auto insert_big = [&](double e) {  // e enters the descending top c (the last drops)
      std::size_t k;
      if (n_big < c) {
        k = n_big++;
      } else if (e > big[c - 1]) {
        k = c - 1;
      } else {
        return;
      }
      for (; k > 0 && big[k - 1] < e; --k) big[k] = big[k - 1];
      big[k] = e;
    };
    for (std::size_t i = 0; i < m; ++i) {
      if (late_flag[i]) continue;
      const double e = term(i, q[i], view_obj, rt, info_obj);
      terms[i] = e;
      insert_big(e);
    }
    double worst = big[0];  // the largest of the kept_ smallest exact terms
    for (std::size_t j = 0; j < n_top; ++j) {
      const std::uint32_t i = top[j];
      if (bound[i] > worst) break;  // this one and the later ones: surely trimmed
      const double e = term(i, q[i], view_obj, rt, info_obj);
      terms[i] = e;
      if (!(e < worst)) continue;
      // Drop the largest, then e joins: the new gate is the largest of the rest and e.
      for (std::size_t k = 0; k + 1 < n_big; ++k) big[k] = big[k + 1];
      --n_big;
      insert_big(e);
      worst = big[0];
    }
  }

  struct BoundScratch {
    std::vector<Vec3> q;
    std::vector<double> bound;
    std::vector<char> late;        // among the m − kept_ largest bounds
    void reserve(std::size_t m) {  // grows only: no per-pose reallocation or clearing
      if (q.size() < m) q.resize(m), bound.resize(m), late.resize(m);
    }
  };

  const S& shape_;
  std::vector<Vec3> points_;
  Vec3 viewpoint_;
  LikelihoodOptions options_;
  Mode mode_ = Mode::kIsotropic;
  double inv_sigma2_ = 0.0;
  double ray_shrink_ = 0.0;
  Mat3 information_ = Mat3::Identity();
  std::vector<Vec3> rays_;
  double unexplained_potential_ = 0.0;
  double min_information_ = 0.0;  // smallest eigenvalue of C⁻¹ (lower bounds on e_i)
  Eigen::AlignedBox3d box_;       // the shape's bounding box, object frame
  double box_slack_ = 0.0;        // subtracted from box distances (rounding)
  std::size_t kept_ = 0;
  bool mixture_ = false;
  double outlier_density_ratio_ = 0.0;
  double mixture_lambda_ = 0.0;
  double mixture_offset_ = 0.0;  // 2 ln(1 + λ): φ(0) = 0
};

}  // namespace ugrasp::estimate
