// Particle-set analysis (paper §3.3): clusters, symmetry pruning, Markley mean, log-map
// covariance, PCA, readiness.
#include "ugrasp/estimate/particle_analysis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "spatial_hash.hpp"
#include "ugrasp/core/parallel.hpp"

namespace ugrasp::estimate {
namespace {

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

// Component id (a member index) of each pose in the graph that links two poses within
// (link_t, link_r) of each other under `metric`. The poses come heaviest first: the first
// `exact` are linked exhaustively (single linkage; pairs already in one component are skipped
// before any distance is computed). Each later pose joins one component: that of the first
// exact pose with the same `group` (for the Scaling Series, the same ball of V_N and fold
// element: a draw of the same ball, so normally within 2δ) if it is within the link distance,
// else that of the first exact pose within it found by the hash, or it stays alone.
std::vector<std::uint32_t> connected_components(const std::vector<Pose>& poses,
                                                const std::vector<std::uint64_t>& group,
                                                const PoseBallMetric& metric, double link_t,
                                                double link_r, std::size_t exact,
                                                unsigned threads) {
  const std::size_t n = poses.size();
  std::vector<Vec3> positions(n);
  std::vector<RotationKey> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions[i] = poses[i].translation;
    keys[i] = metric.key(poses[i].rotation);
  }
  const PoseNeighbourIndex index(metric, positions, keys, link_t > 0.0 ? link_t : 1.0, link_r,
                                 threads);
  const double link_t2 = link_t * link_t;
  const double cos_link = metric.cos_threshold(link_r);
  auto linked = [&](std::size_t i, std::uint32_t j) {
    return (positions[j] - positions[i]).squaredNorm() <= link_t2 &&
           metric.close(keys[i], keys[j], cos_link);
  };
  // mode[i]: the smallest index of i's component (the label of its mode).
  constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> mode(n, kUnset);
  // The heaviest `exact`: the components of their graph, each filled from its smallest index.
  // A particle leaves the cell lists once reached, so each scan sees only the ones not yet
  // reached (the set is dense: a scan over all earlier neighbours per particle, most already
  // joined, had cost ~6 times more).
  const std::size_t heavy = std::min(exact, n);
  {
    std::vector<std::uint32_t> alive(index.entries()), alive_end(index.entries(), kUnset);
    for (std::size_t k = 0; k < alive.size(); ++k) alive[k] = index.id(k);
    std::vector<std::uint32_t> queue;
    for (std::size_t s = 0; s < heavy; ++s) {
      if (mode[s] != kUnset) continue;
      const auto label = static_cast<std::uint32_t>(s);
      mode[s] = label;
      queue.assign(1, label);
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const std::uint32_t u = queue[head];
        index.for_each_range_near(u, [&](std::uint32_t b, std::uint32_t e) {
          std::uint32_t& end = alive_end[b];
          if (end == kUnset)  // the heavy ones: a prefix (increasing index within a cell)
            end = static_cast<std::uint32_t>(std::lower_bound(alive.begin() + b, alive.begin() + e,
                                                              static_cast<std::uint32_t>(heavy)) -
                                             alive.begin());
          for (std::uint32_t k = b; k < end;) {
            const std::uint32_t j = alive[k];
            if (mode[j] == kUnset) {
              if (!linked(u, j)) {
                ++k;
                continue;
              }
              mode[j] = label;
              queue.push_back(j);
            }
            alive[k] = alive[--end];  // reached (now or by another cell's copy): drop it
          }
        });
      }
    }
  }
  // Each lighter one joins the component of the first of its group (same ball of V_N, same
  // fold element) if linked to it, else of the first heavy one linked to it in hash order, else
  // stays alone. No lighter one links to another: each is settled on its own, in parallel,
  // writing only its own entry.
  std::unordered_map<std::uint64_t, std::uint32_t> first_of_group;
  for (std::size_t i = 0; i < heavy; ++i)
    first_of_group.emplace(group[i], static_cast<std::uint32_t>(i));
  parallel_for(n - heavy, threads, [&](std::size_t r) {
    const std::size_t i = heavy + r;
    const auto it = first_of_group.find(group[i]);
    mode[i] = static_cast<std::uint32_t>(i);
    if (it != first_of_group.end() && linked(i, it->second)) {
      mode[i] = mode[it->second];
      return;
    }
    bool attached = false;
    index.for_each_range_near(i, [&](std::uint32_t b, std::uint32_t e) {
      for (std::uint32_t k = b; k < e && !attached; ++k) {
        const std::uint32_t j = index.id(k);
        if (j >= heavy) break;  // increasing index within a cell
        if (!linked(i, j)) continue;
        mode[i] = mode[j];
        attached = true;
      }
    });
  });
  return mode;
}

// The discrete symmetry element s (index into sym.rotations) for which q·S_s, folded about the
// continuous axis, is closest to `ref`, and that folded rotation.
struct Folded {
  Quat rotation;
  int element = 0;
};
Folded fold_to(const Quat& ref, const Quat& q, const Symmetry& sym) {
  Folded best{fold_continuous(ref, q, sym), 0};
  if (sym.isotropic) return best;
  double best_err = continuous_residual(ref, best.rotation, sym);
  for (std::size_t s = 1; s < sym.rotations.size(); ++s) {
    const Quat cand = fold_continuous(ref, q * sym.rotations[s], sym);
    const double err = continuous_residual(ref, cand, sym);
    if (err < best_err - 1e-12) best = {cand, static_cast<int>(s)}, best_err = err;
  }
  if (best.rotation.dot(ref) < 0.0) best.rotation.coeffs() = -best.rotation.coeffs();
  return best;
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
  // .eval(): reading the transpose while writing out.cov would alias (Eigen evaluates lazily).
  out.cov = (0.5 * (out.cov + out.cov.transpose())).eval();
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
  if (p.max_linked_particles < 1) fail("max_linked_particles must be >= 1");
  if (!(p.negligible_weight >= 0.0 && p.negligible_weight <= 0.01))
    fail("negligible_weight must be in [0, 0.01]");
  if (!(p.symmetry_axis_tolerance > 0.0 && p.symmetry_axis_tolerance <= 0.5 * kPi))
    fail("symmetry_axis_tolerance must be in (0, pi/2]");
  if (!(p.summary_weight > 0.0 && p.summary_weight <= 1.0))
    fail("summary_weight must be in (0, 1]");
  if (p.max_summary_modes < 1) fail("max_summary_modes must be >= 1");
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
                                   const AnalysisParams& params) {
  validate(params);
  if (particles.empty()) throw std::invalid_argument("particle analysis: no particles");
  const std::size_t n = particles.size();
  ParticleAnalysis out;
  out.cluster_of.assign(n, -1);

  // 0. The particles that carry the weight: the heaviest ones holding all but
  // params.negligible_weight of it (the tail of a final cover weighted at τ = 1 holds thousands
  // of particles with weights of 1e-10 and less; they change no statistic).
  std::vector<std::size_t> by_weight(n);
  std::iota(by_weight.begin(), by_weight.end(), std::size_t{0});
  std::stable_sort(by_weight.begin(), by_weight.end(), [&](std::size_t a, std::size_t b) {
    return particles[a].weight > particles[b].weight;
  });
  double total = 0.0;
  for (const Particle& p : particles) total += p.weight;
  if (!(total > 0.0)) throw std::invalid_argument("particle analysis: total weight must be > 0");
  std::vector<std::size_t> carriers;
  double held = 0.0;
  for (std::size_t i : by_weight) {
    if (!carriers.empty() && held >= (1.0 - params.negligible_weight) * total) break;
    carriers.push_back(i);
    held += particles[i].weight;
  }

  // 1. Fold every carrier onto the symmetric equivalent closest to the heaviest particle, so
  // that symmetric twins land on one another; record which element did it.
  const Quat reference = particles[by_weight.front()].pose.rotation;
  std::vector<Pose> folded(carriers.size());
  std::vector<int> element(carriers.size());
  std::vector<std::uint64_t> group(carriers.size());  // (ball of V_N, fold element)
  for (std::size_t k = 0; k < carriers.size(); ++k) {
    const Particle& p = particles[carriers[k]];
    const Folded f = fold_to(reference, p.pose.rotation, symmetry);
    folded[k] = Pose(f.rotation, p.pose.translation);
    element[k] = f.element;
    group[k] = (static_cast<std::uint64_t>(p.ball) << 16) | static_cast<std::uint64_t>(f.element);
  }

  // 2. Neighbourhood graph on the folded poses: its components are the modes modulo symmetry.
  const std::vector<std::uint32_t> component = connected_components(
      folded, group, metric, params.link_radius * final_radius.translation,
      params.link_radius * final_radius.rotation, params.max_linked_particles, params.threads);

  // 3. Clusters = (mode, symmetry element) groups: the twins of a mode are the particles it
  // received from the other elements' sectors.
  struct Group {
    std::uint32_t mode;
    int element;
    std::vector<std::size_t> members;  // indices into carriers
    double weight = 0.0;
  };
  std::vector<Group> groups;
  {
    std::vector<std::pair<std::uint64_t, std::size_t>> key_of(carriers.size());
    for (std::size_t k = 0; k < carriers.size(); ++k)
      key_of[k] = {
          (static_cast<std::uint64_t>(component[k]) << 16) | static_cast<std::uint64_t>(element[k]),
          k};
    std::stable_sort(key_of.begin(), key_of.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t q = 0; q < key_of.size(); ++q) {
      const std::size_t k = key_of[q].second;
      if (groups.empty() || groups.back().mode != component[k] ||
          groups.back().element != element[k])
        groups.push_back({component[k], element[k], {}, 0.0});
      groups.back().members.push_back(k);
      groups.back().weight += particles[carriers[k]].weight / total;
    }
  }
  std::vector<double> mode_weight(carriers.size(), 0.0);
  for (const Group& g : groups) mode_weight[g.mode] += g.weight;
  std::vector<std::size_t> order(groups.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return groups[a].weight > groups[b].weight;
  });
  const Group& heaviest = groups[order.front()];
  const std::uint32_t main_mode = heaviest.mode;

  // 4. Symmetric when every significant mode is the main one (its other groups are twins).
  std::size_t significant_modes = 0;
  {
    std::vector<bool> seen(carriers.size(), false);
    for (const Group& g : groups) {
      if (seen[g.mode]) continue;
      seen[g.mode] = true;
      if (g.mode == main_mode || mode_weight[g.mode] >= params.min_cluster_weight)
        ++significant_modes;
    }
  }
  out.symmetric = significant_modes == 1;
  std::size_t significant_twins = 0;  // significant groups of the main mode

  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    const Group& g = groups[order[rank]];
    std::vector<std::size_t> idx;
    for (std::size_t k : g.members) idx.push_back(carriers[k]);
    ParticleCluster c;
    c.size = idx.size();
    c.weight = g.weight;
    c.mean = weighted_stats(particles, idx, symmetry).mean;
    if (g.mode == main_mode) {
      c.symmetry_element = g.element;  // its sector; made relative to the heaviest below
      if (g.weight >= params.min_cluster_weight || &g == &heaviest) ++significant_twins;
    } else {
      c.symmetry_element = -1;
    }
    c.kept = out.symmetric ? &g == &heaviest : true;
    out.clusters.push_back(c);
    for (std::size_t i : idx) out.cluster_of[i] = static_cast<int>(rank);
  }
  // Twins relative to the heaviest cluster: sector elements S_h (heaviest) and S_g relate by
  // S = S_h⁻¹ S_g (a group element, found by nearest match); the residual compares the means.
  const ParticleCluster& main_cluster = out.clusters.front();
  const Quat s_main = symmetry.rotations[static_cast<std::size_t>(heaviest.element)];
  for (ParticleCluster& c : out.clusters) {
    if (c.symmetry_element < 0) {
      c.symmetry_residual =
          continuous_residual(main_cluster.mean.rotation, c.mean.rotation, symmetry);
      continue;
    }
    const Quat rel =
        s_main.conjugate() * symmetry.rotations[static_cast<std::size_t>(c.symmetry_element)];
    int nearest = 0;
    double nearest_angle = kPi + 1.0;
    for (std::size_t k = 0; k < symmetry.rotations.size(); ++k) {
      const double a = rotation_angle(symmetry.rotations[k], rel);
      if (a < nearest_angle) nearest_angle = a, nearest = static_cast<int>(k);
    }
    c.symmetry_element = nearest;
    c.symmetry_residual = continuous_residual(
        main_cluster.mean.rotation * symmetry.rotations[static_cast<std::size_t>(nearest)],
        c.mean.rotation, symmetry);
  }
  // Kept particles: the heaviest cluster when symmetric, else every carrier.
  if (out.symmetric) {
    for (std::size_t k : heaviest.members) out.kept.push_back(carriers[k]);
  } else {
    out.kept = carriers;
  }
  std::sort(out.kept.begin(), out.kept.end());
  for (std::size_t i : out.kept) out.kept_weight += particles[i].weight / total;
  const std::size_t significant = out.symmetric ? significant_twins : significant_modes;

  // 5. Statistics of the kept set (folded onto the reference's sector when several modes are
  // kept, so that twins do not inflate the spread).
  std::vector<Particle> folded_particles;
  const std::vector<Particle>* stats_set = &particles;
  if (!out.symmetric) {
    folded_particles = particles;
    for (std::size_t k = 0; k < carriers.size(); ++k)
      folded_particles[carriers[k]].pose = folded[k];
    stats_set = &folded_particles;
  }
  const WeightedStats st = weighted_stats(*stats_set, out.kept, symmetry);
  out.mean = st.mean;
  out.position_covariance = st.position_cov;
  out.orientation_covariance = st.orientation_cov;
  out.covariance = st.cov;

  // 6. PCA; discard the continuous symmetry axis.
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

  // 7. Readiness (docs/design.md "Readiness").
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
          " separate modes (significant clusters the shape's symmetries do not relate)";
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
  out.summary =
      summarize_modes(particles, out, symmetry, params.summary_weight, params.max_summary_modes);
  return out;
}

ModeSummary summarize_modes(const std::vector<Particle>& particles,
                            const ParticleAnalysis& analysis, const Symmetry& symmetry,
                            double summary_weight, std::size_t max_modes) {
  ModeSummary out;
  const std::vector<ParticleCluster>& clusters = analysis.clusters;  // heaviest first
  double held = 0.0;
  std::size_t listed = 0;
  while (listed < clusters.size() && listed < max_modes && held < summary_weight)
    held += clusters[listed++].weight;
  std::vector<std::vector<std::size_t>> members(listed);
  for (std::size_t i = 0; i < analysis.cluster_of.size(); ++i) {
    const int c = analysis.cluster_of[i];
    if (c >= 0 && static_cast<std::size_t>(c) < listed)
      members[static_cast<std::size_t>(c)].push_back(i);
    else
      ++out.rest_particles;
  }
  double listed_weight = 0.0;
  for (std::size_t c = 0; c < listed; ++c) {
    SummaryMode m;
    m.cluster = c;
    m.size = clusters[c].size;
    m.weight = clusters[c].weight;
    m.mean = clusters[c].mean;
    m.kept = clusters[c].kept;
    if (!members[c].empty()) {
      const WeightedStats st = weighted_stats(particles, members[c], symmetry);
      Mat3 axes;
      principal_axes(st.position_cov, m.position_std, axes);
      principal_axes(st.orientation_cov, m.orientation_std, axes);
    }
    listed_weight += m.weight;
    out.modes.push_back(m);
  }
  out.rest_clusters = clusters.size() - listed;
  out.rest_weight = std::max(0.0, 1.0 - listed_weight);
  return out;
}

ParticleAnalysis analyze_particles(const ScalingSeriesResult& result, const Symmetry& symmetry,
                                   const AnalysisParams& params) {
  const PoseBallMetric metric(symmetry, result.fold != RotationFold::kNone);
  return analyze_particles(result.particles, symmetry, metric, result.final_radius, params);
}

}  // namespace ugrasp::estimate
