// K weighted representatives of a particle set: the Hilbert index, weights, the exact case,
// determinism, validation, and the measured error of the Eq. (7) score on real estimates for
// hundreds of pose-dependent success tests, spatial order against a random one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <string>
#include <vector>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/estimate/representatives.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

using testing::kEye;

// ---------------------------------------------------------------------------------------------
// The curve.

// On the full grid of `dims` × `bits`, the index is a bijection onto [0, 2^(dims·bits)) and
// cells with consecutive indices are neighbours (one coordinate differs by one).
void check_hilbert(int dims, int bits) {
  const std::size_t side = std::size_t{1} << bits;
  std::size_t cells = 1;
  for (int d = 0; d < dims; ++d) cells *= side;
  std::vector<std::vector<std::uint32_t>> cell_of(cells);
  std::vector<bool> seen(cells, false);
  for (std::size_t c = 0; c < cells; ++c) {
    std::vector<std::uint32_t> x(dims), copy(dims);
    std::size_t rest = c;
    for (int d = 0; d < dims; ++d, rest /= side) x[d] = static_cast<std::uint32_t>(rest % side);
    copy = x;
    const std::uint64_t key = detail::hilbert_index(copy.data(), dims, bits);
    ASSERT_LT(key, cells) << dims << "x" << bits;
    ASSERT_FALSE(seen[key]) << dims << "x" << bits << ": key " << key << " twice";
    seen[key] = true;
    cell_of[key] = x;
  }
  std::size_t jumps = 0;
  for (std::size_t k = 1; k < cells; ++k) {
    int l1 = 0;
    for (int d = 0; d < dims; ++d)
      l1 += std::abs(static_cast<int>(cell_of[k][d]) - static_cast<int>(cell_of[k - 1][d]));
    jumps += l1 != 1;
  }
  EXPECT_EQ(jumps, 0u) << dims << "x" << bits;
  // The curve starts at the origin.
  EXPECT_EQ(cell_of[0], std::vector<std::uint32_t>(dims, 0u));
}

TEST(Representatives, HilbertIndexIsACurveThroughNeighbours) {
  check_hilbert(2, 4);
  check_hilbert(3, 3);
  check_hilbert(6, 2);
  check_hilbert(6, 3);
  // A Morton (bit-interleaving) order fails the same test: the check can fail.
  std::size_t morton_jumps = 0;
  for (std::uint32_t k = 1; k < 256; ++k) {
    const auto cell = [](std::uint32_t m) {
      std::uint32_t x = 0, y = 0;
      for (int b = 0; b < 4; ++b) {
        x |= ((m >> (2 * b)) & 1u) << b;
        y |= ((m >> (2 * b + 1)) & 1u) << b;
      }
      return std::make_pair(static_cast<int>(x), static_cast<int>(y));
    };
    const auto a = cell(k - 1), b = cell(k);
    morton_jumps += std::abs(a.first - b.first) + std::abs(a.second - b.second) != 1;
  }
  EXPECT_GT(morton_jumps, 50u);
}

// ---------------------------------------------------------------------------------------------
// Basic properties on hand-made sets.

std::vector<Particle> random_set(std::size_t n, std::uint64_t seed, double concentration = 6.0) {
  Rng rng(seed);
  std::vector<Particle> ps(n);
  double total = 0.0;
  for (Particle& p : ps) {
    p.pose = Pose(exp_so3(0.3 * Vec3(rng.normal(), rng.normal(), rng.normal())),
                  Vec3(-0.35, 0.0, 0.1) + 0.01 * Vec3(rng.normal(), rng.normal(), rng.normal()));
    total += (p.weight = std::exp(-concentration * rng.uniform()));
  }
  for (Particle& p : ps) p.weight /= total;
  return ps;
}

TEST(Representatives, WeightsSourcesAndBound) {
  const auto ps = random_set(5000, 2);
  for (int k : {1, 7, 200, 4999}) {
    RepresentativeOptions o;
    o.count = k;
    const RepresentativeSet r = select_representatives(ps, o);
    EXPECT_FALSE(r.exact);
    EXPECT_EQ(r.strata, k);
    EXPECT_EQ(r.input_particles, 5000u);
    EXPECT_DOUBLE_EQ(r.error_std_bound, 0.5 / std::sqrt(k));
    ASSERT_EQ(r.poses.size(), r.weights.size());
    ASSERT_EQ(r.poses.size(), r.source.size());
    EXPECT_LE(r.poses.size(), static_cast<std::size_t>(k));
    EXPECT_NEAR(std::accumulate(r.weights.begin(), r.weights.end(), 0.0), 1.0, 1e-12) << k;
    std::vector<std::size_t> sorted = r.source;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "duplicates";
    for (std::size_t i = 0; i < r.poses.size(); ++i) {
      ASSERT_LT(r.source[i], ps.size());
      EXPECT_EQ(r.poses[i].translation, ps[r.source[i]].pose.translation);
      // Weight = copies / K with copies a positive integer; heaviest first.
      const double copies = r.weights[i] * k;
      EXPECT_NEAR(copies, std::round(copies), 1e-9);
      EXPECT_GE(std::round(copies), 1.0);
      if (i > 0) {
        EXPECT_LE(r.weights[i], r.weights[i - 1]);
      }
    }
  }
  double sum_sq = 0.0;
  for (const Particle& p : ps) sum_sq += p.weight * p.weight;
  EXPECT_NEAR(select_representatives(ps).input_ess, 1.0 / sum_sq, 1e-9 / sum_sq);
}

TEST(Representatives, SmallSetsAreReturnedExactly) {
  auto ps = random_set(150, 4);
  ps[10].weight = 0.0;                     // dropped: contributes nothing
  for (Particle& p : ps) p.weight *= 3.0;  // unnormalised input is fine
  const RepresentativeSet r = select_representatives(ps, {.count = 149});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.strata, 0);
  EXPECT_EQ(r.error_std_bound, 0.0);
  ASSERT_EQ(r.poses.size(), 149u);
  double total = 0.0;
  for (const Particle& p : ps) total += p.weight;
  for (std::size_t i = 0; i < r.poses.size(); ++i) {
    const std::size_t src = i < 10 ? i : i + 1;
    EXPECT_EQ(r.source[i], src);
    EXPECT_EQ(r.weights[i], ps[src].weight / total);
    EXPECT_EQ(r.poses[i].rotation.coeffs(), ps[src].pose.rotation.coeffs());
  }
  // One more positive particle than K: resampled.
  ps[10].weight = 0.001;
  EXPECT_FALSE(select_representatives(ps, {.count = 149}).exact);
}

TEST(Representatives, DeterministicForASeed) {
  const auto ps = random_set(8000, 5);
  const RepresentativeSet a = select_representatives(ps, {.count = 300, .seed = 9});
  const RepresentativeSet b = select_representatives(ps, {.count = 300, .seed = 9});
  const RepresentativeSet c = select_representatives(ps, {.count = 300, .seed = 10});
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_NE(a.source, c.source);
}

TEST(Representatives, HeavyParticlesGetTheirShare) {
  auto ps = random_set(4000, 6);
  for (Particle& p : ps) p.weight *= 0.6;
  ps[1234].weight = 0.4;  // 40 % of the total: 80 ± 1 of 200 strata
  const RepresentativeSet r = select_representatives(ps);
  ASSERT_EQ(r.source[0], 1234u);
  EXPECT_NEAR(r.weights[0], 0.4, 1.0 / 200 + 1e-12);
}

TEST(Representatives, RejectsBadInput) {
  const auto ps = random_set(10, 7);
  const auto message = [](const std::vector<Particle>& p, const RepresentativeOptions& o) {
    try {
      select_representatives(p, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(ps, {.count = 0}), "representatives: count: 0 is outside [1, 100000]");
  EXPECT_EQ(message(ps, {.count = 100001}),
            "representatives: count: 100001 is outside [1, 100000]");
  EXPECT_NE(message(ps, {.rotation_length = 0.0}).find("rotation_length"), std::string::npos);
  EXPECT_NE(message({}, {}).find("particles: the set is empty"), std::string::npos);
  auto bad = ps;
  bad[3].weight = -0.01;
  EXPECT_EQ(message(bad, {}), "representatives: particles[3].weight: must be finite and >= 0");
  bad[3].weight = std::nan("");
  EXPECT_NE(message(bad, {}).find("particles[3].weight"), std::string::npos);
  for (Particle& p : bad) p.weight = 0.0;
  EXPECT_NE(message(bad, {}).find("positive, finite sum"), std::string::npos);
  EXPECT_EQ(message(ps, {}), "");
}

// ---------------------------------------------------------------------------------------------
// The score error on real estimates.

struct Scene {
  std::string name;
  std::vector<Particle> particles;
  PoseBallMetric metric;
  double radius = 0.0;  // bounding radius (m)
  double ess = 0.0;
};

const std::vector<Scene>& scenes() {
  static const std::vector<Scene> cached = [] {
    std::vector<Scene> out;
    const struct {
      const char* object;
      std::uint64_t seed;
    } runs[] = {{"box", 1}, {"box", 2}, {"glue_stick", 3}, {"ball", 4}};
    for (const auto& run : runs) {
      const AnyShape any = testing::load_object(run.object);
      std::visit(
          [&](const auto& shape) {
            Rng rng(100 + run.seed);
            const Pose truth = testing::random_pose_in_front(rng);
            synth::SynthOptions o;
            o.points = 20;
            o.outlier_fraction = 0.1;
            o.seed = 200 + run.seed;
            const auto cloud = synth::make_synthetic_cloud(shape, truth, kEye, o);
            EstimateOptions opt;
            opt.series.seed = 300 + run.seed;
            const PoseEstimate est = estimate_pose(shape, cloud.points, kEye, opt);
            Scene s;
            s.name = std::string(run.object) + "#" + std::to_string(run.seed);
            s.particles = est.series.particles;
            s.metric = PoseBallMetric(shape.symmetry(), opt.series.fold_continuous_symmetry);
            s.radius = shape.bounding_radius();
            double sq = 0.0;
            for (const Particle& p : s.particles) sq += p.weight * p.weight;
            s.ess = 1.0 / sq;
            out.push_back(std::move(s));
          },
          any);
    }
    return out;
  }();
  return cached;
}

// Weighted quantile of `v` at fraction q.
double quantile(const std::vector<double>& v, const std::vector<Particle>& ps, double q) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  double c = 0.0;
  for (std::size_t i : idx) {
    c += ps[i].weight;
    if (c >= q) return v[i];
  }
  return v[idx.back()];
}

// A particle index drawn by weight.
std::size_t draw(const std::vector<Particle>& ps, Rng& rng) {
  const double u = rng.uniform();
  double c = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if ((c += ps[i].weight) > u) return i;
  return ps.size() - 1;
}

// Binary success tests that depend on the pose the way a grasp does (locally constant in SE(3)),
// each thresholded at a random weighted quantile so that its score lies well inside (0, 1):
//   0 half-space of the position, 1 slab, 2 ball about a drawn particle, 3 rotation within an
//   angle of a drawn particle's (the shape's symmetry metric), 4 half-space AND rotation cone,
//   5 a point of the object (on its bounding sphere) in a half-space.
// Returns one 0/1 vector per test.
std::vector<std::vector<std::uint8_t>> success_tests(const Scene& s, int count, Rng& rng) {
  const std::vector<Particle>& ps = s.particles;
  const Pose& best = ps.front().pose;
  const std::size_t n = ps.size();
  std::vector<std::vector<std::uint8_t>> out;
  std::vector<double> a(n), b(n);
  const auto threshold = [&](const std::vector<double>& v, double lo, double hi) {
    return quantile(v, ps, rng.uniform(lo, hi));
  };
  for (int t = 0; t < count; ++t) {
    std::vector<std::uint8_t> f(n);
    const int kind = t % 6;
    const Vec3 dir = rng.unit_vector();
    if (kind == 0 || kind == 1 || kind == 4) {
      for (std::size_t i = 0; i < n; ++i) a[i] = dir.dot(ps[i].pose.translation - best.translation);
    }
    if (kind == 0) {
      const double thr = threshold(a, 0.05, 0.95);
      for (std::size_t i = 0; i < n; ++i) f[i] = a[i] > thr;
    } else if (kind == 1) {
      const double q0 = rng.uniform(0.0, 0.6);
      const double lo = quantile(a, ps, q0), hi = quantile(a, ps, q0 + rng.uniform(0.1, 0.4));
      for (std::size_t i = 0; i < n; ++i) f[i] = a[i] > lo && a[i] <= hi;
    } else if (kind == 2) {
      const Vec3 c = ps[draw(ps, rng)].pose.translation;
      for (std::size_t i = 0; i < n; ++i) a[i] = (ps[i].pose.translation - c).norm();
      const double thr = threshold(a, 0.05, 0.95);
      for (std::size_t i = 0; i < n; ++i) f[i] = a[i] <= thr;
    } else if (kind == 3 || kind == 4) {
      const Quat ref = ps[draw(ps, rng)].pose.rotation;
      for (std::size_t i = 0; i < n; ++i)
        b[i] = s.metric.rotation_distance(ps[i].pose.rotation, ref);
      const double rthr = threshold(b, kind == 3 ? 0.05 : 0.3, kind == 3 ? 0.95 : 0.95);
      if (kind == 3) {
        for (std::size_t i = 0; i < n; ++i) f[i] = b[i] <= rthr;
      } else {
        const double thr = threshold(a, 0.05, 0.7);
        for (std::size_t i = 0; i < n; ++i) f[i] = a[i] > thr && b[i] <= rthr;
      }
    } else {
      const Vec3 point = s.radius * rng.unit_vector();  // object frame
      const Vec3 ref = best * point;
      for (std::size_t i = 0; i < n; ++i) a[i] = dir.dot(ps[i].pose * point - ref);
      const double thr = threshold(a, 0.05, 0.95);
      for (std::size_t i = 0; i < n; ++i) f[i] = a[i] > thr;
    }
    out.push_back(std::move(f));
  }
  return out;
}

struct ErrorStats {
  double mean = 0.0, p95 = 0.0, max = 0.0;
};

ErrorStats stats(std::vector<double> e) {
  ErrorStats s;
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  s.mean = std::accumulate(e.begin(), e.end(), 0.0) / static_cast<double>(e.size());
  s.p95 = e[static_cast<std::size_t>(0.95 * static_cast<double>(e.size() - 1))];
  s.max = e.back();
  return s;
}

TEST(Representatives, ScoreErrorIsFarBelowTheBound) {
  const std::vector<Scene>& all = scenes();
  constexpr int kTests = 360;
  constexpr int kSeeds = 4;
  // Per scene: the tests and their full-set scores (non-trivial ones only).
  std::vector<std::vector<std::vector<std::uint8_t>>> tests(all.size());
  std::vector<std::vector<double>> full(all.size());
  std::vector<std::vector<int>> group(all.size());  // 0 position only, 1 rotation, 2 object point
  std::size_t total_tests = 0;
  for (std::size_t s = 0; s < all.size(); ++s) {
    Rng rng(500 + s);
    int t = -1;
    for (auto& f : success_tests(all[s], kTests, rng)) {
      ++t;
      double score = 0.0;
      for (std::size_t i = 0; i < f.size(); ++i) score += f[i] ? all[s].particles[i].weight : 0.0;
      if (score < 0.02 || score > 0.98) continue;  // nearly constant on the set: uninformative
      full[s].push_back(score);
      group[s].push_back(t % 6 <= 2 ? 0 : t % 6 <= 4 ? 1 : 2);
      tests[s].push_back(std::move(f));
    }
    std::printf("%-12s N = %zu, ESS = %.0f, %zu informative tests of %d\n", all[s].name.c_str(),
                all[s].particles.size(), all[s].ess, tests[s].size(), kTests);
    EXPECT_GE(tests[s].size(), static_cast<std::size_t>(kTests / 2)) << all[s].name;
    total_tests += tests[s].size();
  }
  EXPECT_GE(total_tests, 900u);

  std::printf(
      "K     bound   | spatial mean   p95     max    | random mean   p95     max    | "
      "heaviest-K mean\n");
  for (int k : {50, 200, 1000}) {
    std::vector<double> spatial, shuffled_order, heaviest;
    double signed_sum = 0.0;
    std::vector<double> by_group[2][3];  // [spatial, random][group]
    for (std::size_t s = 0; s < all.size(); ++s) {
      const std::vector<Particle>& ps = all[s].particles;
      const auto score = [&](const RepresentativeSet& r, const std::vector<std::uint8_t>& f,
                             const std::vector<std::size_t>* map) {
        double sc = 0.0;
        for (std::size_t i = 0; i < r.source.size(); ++i)
          sc += f[map ? (*map)[r.source[i]] : r.source[i]] ? r.weights[i] : 0.0;
        return sc;
      };
      for (int seed = 1; seed <= kSeeds; ++seed) {
        RepresentativeOptions o;
        o.count = k;
        o.seed = static_cast<std::uint64_t>(seed);
        o.rotation_length = all[s].radius;
        const RepresentativeSet rs = select_representatives(ps, o);
        // The same stratification over a random permutation of the particles.
        std::vector<std::size_t> perm(ps.size());
        std::iota(perm.begin(), perm.end(), std::size_t{0});
        Rng shuffle(900 + static_cast<std::uint64_t>(seed));
        for (std::size_t i = perm.size(); i > 1; --i)
          std::swap(perm[i - 1], perm[shuffle.below(i)]);
        std::vector<Particle> shuffled(ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) shuffled[i] = ps[perm[i]];
        o.spatial_order = false;
        const RepresentativeSet rr = select_representatives(shuffled, o);
        for (std::size_t t = 0; t < tests[s].size(); ++t) {
          const double e = score(rs, tests[s][t], nullptr) - full[s][t];
          const double er = score(rr, tests[s][t], &perm) - full[s][t];
          spatial.push_back(std::abs(e));
          shuffled_order.push_back(std::abs(er));
          signed_sum += e;
          by_group[0][group[s][t]].push_back(std::abs(e));
          by_group[1][group[s][t]].push_back(std::abs(er));
        }
      }
      // A biased reduction for contrast (and to show the check can fail): the K heaviest
      // particles, weights renormalised.
      const std::size_t m = std::min<std::size_t>(static_cast<std::size_t>(k), ps.size());
      double kept = 0.0;
      for (std::size_t i = 0; i < m; ++i) kept += ps[i].weight;
      for (std::size_t t = 0; t < tests[s].size(); ++t) {
        double sc = 0.0;
        for (std::size_t i = 0; i < m; ++i) sc += tests[s][t][i] ? ps[i].weight / kept : 0.0;
        heaviest.push_back(std::abs(sc - full[s][t]));
      }
    }
    const double bound = 0.5 / std::sqrt(k);
    const ErrorStats sp = stats(spatial), rd = stats(shuffled_order), hv = stats(heaviest);
    std::printf("%-5d %.4f  | %.4f        %.4f  %.4f | %.4f       %.4f  %.4f | %.4f\n", k, bound,
                sp.mean, sp.p95, sp.max, rd.mean, rd.p95, rd.max, hv.mean);
    std::printf(
        "      mean by test kind, spatial / random: position %.4f / %.4f, rotation "
        "%.4f / %.4f, object point %.4f / %.4f; mean signed error %+.5f\n",
        stats(by_group[0][0]).mean, stats(by_group[1][0]).mean, stats(by_group[0][1]).mean,
        stats(by_group[1][1]).mean, stats(by_group[0][2]).mean, stats(by_group[1][2]).mean,
        signed_sum / static_cast<double>(spatial.size()));
    EXPECT_LE(sp.mean, bound) << k;
    EXPECT_LE(sp.max, 4.0 * bound) << k;
    // Unbiased: the errors of thousands of (test, seed) pairs average out.
    EXPECT_LT(std::abs(signed_sum / static_cast<double>(spatial.size())), 0.1 * bound) << k;
    EXPECT_LT(sp.mean, rd.mean) << k;
    // The unbiased random-order version respects the bound on average as well.
    EXPECT_LE(rd.mean, bound) << k;
    if (k <= 200) {
      EXPECT_GT(hv.mean, bound) << "the heaviest-K mutation should fail the bound";
    }
  }
}

TEST(Representatives, TimingOnARealEstimate) {
  const Scene& s = scenes().front();
  double best = 1e9;
  RepresentativeSet r;
  for (int rep = 0; rep < 5; ++rep) {
    const double t0 = monotonic_seconds();
    r = select_representatives(s.particles, {.count = 200, .rotation_length = s.radius});
    best = std::min(best, monotonic_seconds() - t0);
  }
  std::printf("select_representatives: N = %zu, K = 200 -> %zu representatives in %.2f ms\n",
              s.particles.size(), r.poses.size(), best * 1e3);
  EXPECT_LT(best, 0.1);
  const auto ps = random_set(20000, 11);
  best = 1e9;
  for (int rep = 0; rep < 5; ++rep) {
    const double t0 = monotonic_seconds();
    r = select_representatives(ps);
    best = std::min(best, monotonic_seconds() - t0);
  }
  std::printf("select_representatives: N = %zu, K = 200 -> %zu representatives in %.2f ms\n",
              ps.size(), r.poses.size(), best * 1e3);
  EXPECT_LT(best, 0.1);
}

}  // namespace
}  // namespace ugrasp::estimate
