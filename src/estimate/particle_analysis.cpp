// Particle-set analysis (paper §3.3): clusters, symmetry pruning, Markley mean, log-map
// covariance, PCA, readiness.
#include "ugrasp/estimate/particle_analysis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "spatial_hash.hpp"

namespace ugrasp::estimate {
namespace {

// Union-find with path halving; deterministic (the smaller root wins).
struct DisjointSets {
  std::vector<std::uint32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;
  }
};

// The rotation q·Rk(φ) closest to `ref` over φ (k the unit continuous axis): with
// m = ref⁻¹q, the w of m·Rk(φ) is m.w cos(φ/2) − (m.vec·k) sin(φ/2), largest in magnitude at
// φ/2 = atan2(−m.vec·k, m.w) (the same fold as shape/symmetry.hpp).
Quat fold_about_axis(const Quat& ref, const Quat& q, const Vec3& k) {
  const Quat m = ref.conjugate() * q;
  const double half = std::atan2(-m.vec().dot(k), m.w());
  Quat out = q * Quat(std::cos(half), std::sin(half) * k.x(), std::sin(half) * k.y(),
                      std::sin(half) * k.z());
  if (out.dot(ref) < 0.0) out.coeffs() = -out.coeffs();
  return out.normalized();
}

// The rotation equivalent to q under the continuous part of `sym` that is closest to `ref`
// (identity for an isotropic shape, q itself without a continuous axis).
Quat fold_continuous(const Quat& ref, const Quat& q, const Symmetry& sym) {
  if (sym.isotropic) return Quat::Identity();
  if (!sym.axis) return q;
  return fold_about_axis(ref, q, sym.axis->normalized());
}

// Angle (rad) between rotations a and b modulo the continuous part of `sym` only.
double continuous_residual(const Quat& a, const Quat& b, const Symmetry& sym) {
  if (sym.isotropic) return 0.0;
  if (!sym.axis) return rotation_angle(a, b);
  const Vec3 k = sym.axis->normalized();
  return std::acos(std::clamp((a * k).dot(b * k), -1.0, 1.0));
}

// Component id (the smallest member index) of each pose in the graph that links two poses
// within (link_t, link_r) of each other under `metric`.
std::vector<std::uint32_t> connected_components(const std::vector<Pose>& poses,
                                                const PoseBallMetric& metric, double link_t,
                                                double link_r) {
  const std::size_t n = poses.size();
  std::vector<Vec3> positions(n);
  std::vector<RotationKey> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions[i] = poses[i].translation;
    keys[i] = metric.key(poses[i].rotation);
  }
  const TranslationHash hash(positions, link_t > 0.0 ? link_t : 1.0);
  const double link_t2 = link_t * link_t;
  const double cos_link = metric.cos_threshold(link_r);
  DisjointSets sets(n);
  for (std::size_t i = 0; i < n; ++i) {
    hash.for_each_near(positions[i], [&](std::uint32_t j) {
      if (j >= i) return;
      if ((positions[j] - positions[i]).squaredNorm() > link_t2) return;
      if (!metric.close(keys[i], keys[j], cos_link)) return;
      sets.unite(static_cast<std::uint32_t>(i), j);
    });
  }
  std::vector<std::uint32_t> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = sets.find(static_cast<std::uint32_t>(i));
  return out;
}

struct WeightedStats {
  Pose mean;
  Mat3 position_cov = Mat3::Zero();
  Mat3 orientation_cov = Mat3::Zero();
  Mat6 cov = Mat6::Zero();
};

// Mean and covariances of particles[idx] with their weights renormalised.
WeightedStats weighted_stats(const std::vector<Particle>& particles,
                             const std::vector<std::size_t>& idx, const Symmetry& sym) {
  WeightedStats out;
  double total = 0.0;
  std::size_t heaviest = idx.front();
  for (std::size_t i : idx) {
    total += particles[i].weight;
    if (particles[i].weight > particles[heaviest].weight) heaviest = i;
  }
  std::vector<double> w(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k)
    w[k] = total > 0.0 ? particles[idx[k]].weight / total : 1.0 / static_cast<double>(idx.size());

  Vec3 t_mean = Vec3::Zero();
  for (std::size_t k = 0; k < idx.size(); ++k) t_mean += w[k] * particles[idx[k]].pose.translation;

  // Markley mean; with a continuous axis, fold every twist toward the current mean and repeat
  // (twice is enough: the second pass only refines a mean that is already axis-aligned).
  std::vector<Quat> q(idx.size());
  Quat mean = particles[heaviest].pose.rotation;
  const int passes = sym.axis && !sym.isotropic ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t k = 0; k < idx.size(); ++k)
      q[k] = fold_continuous(mean, particles[idx[k]].pose.rotation, sym);
    mean = sym.isotropic ? Quat::Identity() : markley_mean(q, w);
  }
  for (std::size_t k = 0; k < idx.size(); ++k)
    q[k] = fold_continuous(mean, particles[idx[k]].pose.rotation, sym);
  out.mean = Pose(mean, t_mean);

  // Deviations: position, and world-frame rotation vector ω with q = exp(ω)·mean.
  std::vector<Vec6> dev(idx.size());
  Vec6 dev_mean = Vec6::Zero();
  for (std::size_t k = 0; k < idx.size(); ++k) {
    dev[k].head<3>() = particles[idx[k]].pose.translation - t_mean;
    dev[k].tail<3>() = log_so3(q[k] * mean.conjugate());
    dev_mean += w[k] * dev[k];
  }
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Vec6 d = dev[k] - dev_mean;
    out.cov += w[k] * d * d.transpose();
  }
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  out.position_cov = out.cov.topLeftCorner<3, 3>();
  out.orientation_cov = out.cov.bottomRightCorner<3, 3>();
  return out;
}

// Standard deviations (decreasing) and axes (columns) of a 3×3 covariance.
void principal_axes(const Mat3& cov, Vec3& stds, Mat3& axes) {
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  for (int k = 0; k < 3; ++k) {
    const int src = 2 - k;  // Eigen sorts increasingly
    stds[k] = std::sqrt(std::max(0.0, eig.eigenvalues()[src]));
    Vec3 a = eig.eigenvectors().col(src);
    // A deterministic sign: the largest component positive.
    int big = 0;
    a.cwiseAbs().maxCoeff(&big);
    if (a[big] < 0) a = -a;
    axes.col(k) = a;
  }
}

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace

void validate(const AnalysisParams& p) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("particle analysis: " + what);
  };
  if (!(p.link_radius > 0.0) || !std::isfinite(p.link_radius)) fail("link_radius must be > 0");
  if (!(p.min_cluster_weight >= 0.0 && p.min_cluster_weight < 1.0))
    fail("min_cluster_weight must be in [0, 1)");
  if (!(p.symmetry_angle_tolerance > 0.0)) fail("symmetry_angle_tolerance must be > 0");
  if (!(p.symmetry_position_tolerance > 0.0)) fail("symmetry_position_tolerance must be > 0");
  if (!(p.symmetry_axis_tolerance > 0.0 && p.symmetry_axis_tolerance <= 0.5 * kPi))
    fail("symmetry_axis_tolerance must be in (0, pi/2]");
  if (!(p.readiness.max_position_std > 0.0)) fail("readiness.max_position_std must be > 0");
  if (!(p.readiness.max_second_orientation_std > 0.0))
    fail("readiness.max_second_orientation_std must be > 0");
}

Quat markley_mean(const std::vector<Quat>& rotations, const std::vector<double>& weights) {
  if (rotations.empty() || rotations.size() != weights.size())
    throw std::invalid_argument("markley_mean: empty input or size mismatch");
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  double total = 0.0;
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    const Quat q = rotations[i].normalized();
    const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    m += weights[i] * v * v.transpose();
    total += weights[i];
  }
  if (!(total > 0.0)) throw std::invalid_argument("markley_mean: total weight must be > 0");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(m);
  Eigen::Vector4d v = eig.eigenvectors().col(3);  // largest eigenvalue is last
  if (v[0] < 0) v = -v;
  return Quat(v[0], v[1], v[2], v[3]).normalized();
}

ParticleAnalysis analyze_particles(const std::vector<Particle>& particles, const Symmetry& symmetry,
                                   const PoseBallMetric& metric, const BallRadius& final_radius,
                                   const AnalysisParams& params, const std::vector<Pose>* centres) {
  validate(params);
  if (particles.empty()) throw std::invalid_argument("particle analysis: no particles");
  const std::size_t n = particles.size();
  ParticleAnalysis out;

  // 1. Neighbourhood graph → connected components: of the balls of V_N when the set records
  // them (balls that overlap are linked, each particle joins its ball), else of the particles.
  const double link_t = params.link_radius * final_radius.translation;
  const double link_r = params.link_radius * final_radius.rotation;
  std::vector<std::uint32_t> node_component;
  if (centres) {
    node_component = connected_components(*centres, metric, link_t, link_r);
  } else {
    std::vector<Pose> poses(n);
    for (std::size_t i = 0; i < n; ++i) poses[i] = particles[i].pose;
    node_component = connected_components(poses, metric, link_t, link_r);
  }
  std::vector<std::vector<std::size_t>> members;
  {
    std::vector<int> root_to_cluster(node_component.size(), -1);
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t node = i;
      if (centres) {
        node = particles[i].ball;
        if (node >= centres->size())
          throw std::invalid_argument("particle analysis: particle " + std::to_string(i) +
                                      " refers to a missing ball");
      }
      const std::uint32_t r = node_component[node];
      if (root_to_cluster[r] < 0) {
        root_to_cluster[r] = static_cast<int>(members.size());
        members.emplace_back();
      }
      members[static_cast<std::size_t>(root_to_cluster[r])].push_back(i);
    }
  }
  std::vector<double> cluster_weight(members.size(), 0.0);
  for (std::size_t c = 0; c < members.size(); ++c)
    for (std::size_t i : members[c]) cluster_weight[c] += particles[i].weight;
  std::vector<std::size_t> by_weight(members.size());
  std::iota(by_weight.begin(), by_weight.end(), std::size_t{0});
  std::stable_sort(by_weight.begin(), by_weight.end(), [&](std::size_t a, std::size_t b) {
    return cluster_weight[a] > cluster_weight[b];
  });
  out.cluster_of.assign(n, -1);
  for (std::size_t rank = 0; rank < by_weight.size(); ++rank) {
    const auto& mem = members[by_weight[rank]];
    ParticleCluster c;
    c.size = mem.size();
    c.weight = cluster_weight[by_weight[rank]];
    c.mean = weighted_stats(particles, mem, symmetry).mean;
    out.clusters.push_back(c);
    for (std::size_t i : mem) out.cluster_of[i] = static_cast<int>(rank);
  }

  // 2. Are the significant clusters symmetric twins of the heaviest?
  const Pose& main = out.clusters.front().mean;
  out.clusters.front().symmetry_element = 0;
  std::size_t significant = 0;
  for (ParticleCluster& c : out.clusters) {
    if (c.weight < params.min_cluster_weight && &c != &out.clusters.front()) continue;
    ++significant;
    if (&c == &out.clusters.front()) continue;
    double best = kPi;
    int best_element = -1;
    for (std::size_t s = 0; s < symmetry.rotations.size(); ++s) {
      const double err =
          continuous_residual(main.rotation * symmetry.rotations[s], c.mean.rotation, symmetry);
      if (err < best) best = err, best_element = static_cast<int>(s);
    }
    c.symmetry_residual = best;
    const bool close_position =
        (c.mean.translation - main.translation).norm() <= params.symmetry_position_tolerance;
    if (best <= params.symmetry_angle_tolerance && close_position)
      c.symmetry_element = best_element;
    else
      out.symmetric = false;
  }
  const std::size_t group_order = symmetry.isotropic ? 1 : symmetry.rotations.size();
  if (significant > group_order) out.symmetric = false;

  if (out.symmetric) {
    out.clusters.front().kept = true;
    for (std::size_t i = 0; i < n; ++i)
      if (out.cluster_of[i] == 0) out.kept.push_back(i);
  } else {
    for (ParticleCluster& c : out.clusters) c.kept = true;
    out.kept.resize(n);
    std::iota(out.kept.begin(), out.kept.end(), std::size_t{0});
  }
  for (std::size_t i : out.kept) out.kept_weight += particles[i].weight;

  // 3. Statistics of the kept set.
  const WeightedStats st = weighted_stats(particles, out.kept, symmetry);
  out.mean = st.mean;
  out.position_covariance = st.position_cov;
  out.orientation_covariance = st.orientation_cov;
  out.covariance = st.cov;

  // 4. PCA; discard the continuous symmetry axis.
  PoseSpread& sp = out.spread;
  principal_axes(st.position_cov, sp.position_std, sp.position_axes);
  principal_axes(st.orientation_cov, sp.orientation_std, sp.orientation_axes);
  if (symmetry.isotropic) {
    sp.orientation_discarded = {true, true, true};
  } else if (symmetry.axis) {
    const Vec3 axis_world = out.mean.rotation * symmetry.axis->normalized();
    int best = 0;
    double best_cos = -1.0;
    for (int k = 0; k < 3; ++k) {
      const double c = std::abs(sp.orientation_axes.col(k).dot(axis_world));
      if (c > best_cos) best_cos = c, best = k;
    }
    if (best_cos >= std::cos(params.symmetry_axis_tolerance)) sp.orientation_discarded[best] = true;
  }

  // 5. Readiness (DESIGN "Readiness").
  Readiness& rd = out.readiness;
  rd.position_std = sp.position_std[0];
  std::vector<double> remaining;
  for (int k = 0; k < 3; ++k)
    if (!sp.orientation_discarded[k]) remaining.push_back(sp.orientation_std[k]);
  rd.first_orientation_std = remaining.size() > 0 ? remaining[0] : 0.0;
  rd.second_orientation_std = remaining.size() > 1 ? remaining[1] : 0.0;
  const ReadinessThresholds& th = params.readiness;
  const double deg = 180.0 / kPi;
  const bool position_ok = rd.position_std <= th.max_position_std;
  const bool orientation_ok =
      remaining.size() < 2 || rd.second_orientation_std < th.max_second_orientation_std;
  std::string why;
  if (!out.symmetric) {
    why = "the particle set has " + std::to_string(significant) +
          " significant clusters that the shape's symmetries do not explain";
  } else {
    why = format("position std %.1f mm on its main axis (limit %.1f mm)", rd.position_std * 1e3,
                 th.max_position_std * 1e3);
    if (remaining.size() >= 2)
      why +=
          format("; orientation std %.1f deg on the second axis (limit %.1f deg; first %.1f deg)",
                 rd.second_orientation_std * deg, th.max_second_orientation_std * deg,
                 rd.first_orientation_std * deg);
    else
      why += "; orientation not constrained by readiness (symmetric shape)";
    const int dropped = static_cast<int>(
        std::count(sp.orientation_discarded.begin(), sp.orientation_discarded.end(), true));
    if (dropped == 1) why += "; symmetry axis discarded";
    if (out.clusters.size() > 1 && significant > 1)
      why += "; " + std::to_string(significant) + " symmetric clusters, heaviest kept";
  }
  rd.ready = out.symmetric && position_ok && orientation_ok;
  rd.reason = (rd.ready ? "ready: " : "not ready: ") + why;
  return out;
}

ParticleAnalysis analyze_particles(const ScalingSeriesResult& result, const Symmetry& symmetry,
                                   const AnalysisParams& params) {
  const PoseBallMetric metric(symmetry, result.fold != RotationFold::kNone);
  return analyze_particles(result.particles, symmetry, metric, result.final_radius, params,
                           result.support_centres.empty() ? nullptr : &result.support_centres);
}

}  // namespace ugrasp::estimate
