// Stratified resampling along a Hilbert curve (representatives.hpp).
#include "ugrasp/estimate/representatives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp::estimate {

namespace detail {

// Skilling (2004): the "axes to transpose" step turns the coordinates in place into the
// transposed Hilbert index (bit b of the index's digit b lies in coordinate i), which is then
// read out most significant bit first, coordinate 0 first.
std::uint64_t hilbert_index(std::uint32_t* x, int dims, int bits) {
  const std::uint32_t top = 1u << (bits - 1);
  // Inverse undo: for each bit level from the top, invert or exchange the low bits. Branch-free
  // (the branches are unpredictable), with x[0] in a register.
  std::uint32_t x0 = x[0];
  for (int level = bits - 1; level > 0; --level) {
    const std::uint32_t low = (1u << level) - 1;
    x0 ^= low & (0u - ((x0 >> level) & 1u));  // i = 0: invert when the bit is set
    for (int i = 1; i < dims; ++i) {
      // Bit set: invert the low bits of x[0]; else exchange the low bits of x[0] and x[i].
      const std::uint32_t set = 0u - ((x[i] >> level) & 1u);
      x0 ^= low & set;
      const std::uint32_t t = (x0 ^ x[i]) & low & ~set;
      x0 ^= t;
      x[i] ^= t;
    }
  }
  x[0] = x0;
  // Gray encode.
  for (int i = 1; i < dims; ++i) x[i] ^= x[i - 1];
  std::uint32_t t = 0;
  for (std::uint32_t q = top; q > 1; q >>= 1)
    if (x[dims - 1] & q) t ^= q - 1;
  for (int i = 0; i < dims; ++i) x[i] ^= t;
  std::uint64_t key = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < dims; ++i) key = (key << 1) | ((x[i] >> b) & 1u);
  return key;
}

}  // namespace detail

namespace {

constexpr int kDims = 6;
constexpr int kBits = 10;  // 60-bit keys; cells of 1/1023 of the set's largest extent
constexpr int kMaxCount = 100000;

void validate(const std::vector<Particle>& particles, const RepresentativeOptions& o) {
  const std::string where = "representatives";
  if (o.count < 1 || o.count > kMaxCount)
    throw InputError(where, "count: " + std::to_string(o.count) + " is outside [1, " +
                                std::to_string(kMaxCount) + "]");
  if (!(o.rotation_length > 0.0) || !std::isfinite(o.rotation_length))
    throw InputError(where, "rotation_length: must be a finite length > 0 (m)");
  if (particles.empty()) throw InputError(where, "particles: the set is empty");
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Particle& p = particles[i];
    if (!std::isfinite(p.weight) || p.weight < 0.0)
      throw InputError(where,
                       "particles[" + std::to_string(i) + "].weight: must be finite and >= 0");
    if (p.weight > 0.0 &&
        (!p.pose.translation.allFinite() || !p.pose.rotation.coeffs().allFinite()))
      throw InputError(where, "particles[" + std::to_string(i) + "].pose: not finite");
  }
}

// Positions of the positive-weight particles `live` along the Hilbert curve through the 6-D
// vectors (t − t_best, L·log(R_bestᵀ R)); ties by input index.
std::vector<std::size_t> hilbert_order(const std::vector<Particle>& particles,
                                       const std::vector<std::size_t>& live, std::size_t best,
                                       double rotation_length) {
  const Pose& b = particles[best].pose;
  const Quat b_inv = b.rotation.conjugate();
  std::vector<std::array<double, kDims>> v(live.size());
  std::array<double, kDims> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < live.size(); ++k) {
    const Pose& p = particles[live[k]].pose;
    const Vec3 dt = p.translation - b.translation;
    const Vec3 w = rotation_length * log_so3(b_inv * p.rotation);
    v[k] = {dt.x(), dt.y(), dt.z(), w.x(), w.y(), w.z()};
    for (int d = 0; d < kDims; ++d) {
      lo[d] = std::min(lo[d], v[k][d]);
      hi[d] = std::max(hi[d], v[k][d]);
    }
  }
  double extent = 0.0;
  for (int d = 0; d < kDims; ++d) extent = std::max(extent, hi[d] - lo[d]);
  const double cells = static_cast<double>((1u << kBits) - 1);
  const double scale = extent > 0.0 ? cells / extent : 0.0;
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(live.size());
  for (std::size_t k = 0; k < live.size(); ++k) {
    std::uint32_t c[kDims];
    for (int d = 0; d < kDims; ++d)
      c[d] = static_cast<std::uint32_t>(
          std::clamp(std::floor((v[k][d] - lo[d]) * scale + 0.5), 0.0, cells));
    keyed[k] = {detail::hilbert_index(c, kDims, kBits), live[k]};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::size_t> order(live.size());
  for (std::size_t k = 0; k < live.size(); ++k) order[k] = keyed[k].second;
  return order;
}

}  // namespace

RepresentativeSet select_representatives(const std::vector<Particle>& particles,
                                         const RepresentativeOptions& options) {
  validate(particles, options);
  RepresentativeSet out;
  out.input_particles = particles.size();
  std::vector<std::size_t> live;
  double total = 0.0, sum_sq = 0.0;
  std::size_t best = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double w = particles[i].weight;
    if (w <= 0.0) continue;
    live.push_back(i);
    total += w;
    sum_sq += w * w;
    if (w > particles[best].weight) best = i;
  }
  if (live.empty() || !(total > 0.0) || !std::isfinite(total))
    throw InputError("representatives", "particles: the weights must have a positive, finite sum");
  out.input_ess = total * total / sum_sq;

  const auto k_strata = static_cast<std::size_t>(options.count);
  if (live.size() <= k_strata) {
    out.exact = true;
    for (std::size_t i : live) {
      out.poses.push_back(particles[i].pose);
      out.weights.push_back(particles[i].weight / total);
      out.source.push_back(i);
    }
    return out;
  }

  const std::vector<std::size_t> order =
      options.spatial_order ? hilbert_order(particles, live, best, options.rotation_length) : live;

  // One u_j in [j/K, (j+1)/K) per stratum, compared in units of the total weight; the walk
  // along the cumulative weights is monotone, so copies of one particle are consecutive.
  Rng rng(options.seed);
  const double inv_k = 1.0 / static_cast<double>(k_strata);
  std::vector<std::pair<std::size_t, std::size_t>> runs;  // (position in order, copies)
  std::size_t pos = 0;
  double cumulative = particles[order[0]].weight;
  for (std::size_t j = 0; j < k_strata; ++j) {
    const double target = (static_cast<double>(j) + rng.uniform()) * inv_k * total;
    while (cumulative <= target && pos + 1 < order.size())
      cumulative += particles[order[++pos]].weight;
    if (!runs.empty() && runs.back().first == pos)
      ++runs.back().second;
    else
      runs.emplace_back(pos, 1);
  }
  std::stable_sort(runs.begin(), runs.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  out.strata = options.count;
  out.error_std_bound = 0.5 / std::sqrt(static_cast<double>(k_strata));
  out.poses.reserve(runs.size());
  out.weights.reserve(runs.size());
  out.source.reserve(runs.size());
  for (const auto& [position, copies] : runs) {
    out.source.push_back(order[position]);
    out.poses.push_back(particles[order[position]].pose);
    out.weights.push_back(static_cast<double>(copies) / static_cast<double>(k_strata));
  }
  return out;
}

}  // namespace ugrasp::estimate
