// Algorithm 2 (Scaling Series): Even Density Cover, annealed weights, Prune.
#include "ugrasp/estimate/scaling_series.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "spatial_hash.hpp"
#include "ugrasp/core/parallel.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp::estimate {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Stream keys: the cover of iteration n draws from root.stream(2n) then .stream(centre index);
// Prune of iteration n from root.stream(2n + 1).
Rng cover_stream(const Rng& root, int iteration) {
  return root.stream(2 * static_cast<std::uint64_t>(iteration));
}
Rng prune_stream(const Rng& root, int iteration) {
  return root.stream(2 * static_cast<std::uint64_t>(iteration) + 1);
}

// Even Density Cover of the union of balls of radius r about `centres` (reference §1.2): for
// each centre i, M draws uniform in its ball; a draw that lies in the ball of an earlier centre
// j < i is rejected (then redrawn up to max_redraws times). Only centres within 2r of centre i
// (in both components) can own part of its ball, so each centre first collects those — from a
// translation hash with cell 2·r_t whose cells are stored contiguously (structure of arrays, so
// the scans vectorise) — and its draws are then tested against that short list. Centres are
// independent given the list, so they run in parallel, each with its own Rng stream.
// Earlier centres near one centre, structure of arrays (doubles: the exact draw tests).
struct NeighbourList {
  std::vector<double> x, y, z, k0, k1, k2, k3;
  std::vector<std::uint32_t> mask;
  std::size_t size = 0;  // entries in use (the arrays are longer: stores need no checks)
  void make_room(std::size_t extra) {
    const std::size_t n = size + extra;
    if (x.size() < n)
      for (auto* v : {&x, &y, &z, &k0, &k1, &k2, &k3}) v->resize(std::max(n, 2 * v->size()));
  }
};

struct FloatCentres {
  const float *x, *y, *z, *k0, *k1, *k2, *k3;
};

// mask[k − b] = 1 when centre k (hash order) is within the conservative 2r neighbourhood of
// (c, key c): a branch-free loop over float arrays that the compiler vectorises.
template <RotationFold kFold>
void near_mask(const FloatCentres& s, std::uint32_t b, std::uint32_t e, float cx, float cy,
               float cz, const float* c, float near2, float cos_near,
               std::uint32_t* __restrict mask) {
  const float* __restrict x = s.x;
  const float* __restrict y = s.y;
  const float* __restrict z = s.z;
  const float* __restrict k0 = s.k0;
  const float* __restrict k1 = s.k1;
  const float* __restrict k2 = s.k2;
  const float* __restrict k3 = s.k3;
  const float c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3];
  const std::ptrdiff_t lo = b, hi = e;
  for (std::ptrdiff_t k = lo; k < hi; ++k) {
    const float dx = x[k] - cx, dy = y[k] - cy, dz = z[k] - cz;
    const float d2 = dx * dx + dy * dy + dz * dz;
    if constexpr (kFold == RotationFold::kNone) {
      const float dot = k0[k] * c0 + k1[k] * c1 + k2[k] * c2 + k3[k] * c3;
      mask[k - lo] = static_cast<std::uint32_t>(d2 <= near2) &
                     static_cast<std::uint32_t>(std::fabs(dot) >= cos_near);
    } else if constexpr (kFold == RotationFold::kAxis) {
      const float dot = k0[k] * c0 + k1[k] * c1 + k2[k] * c2;
      mask[k - lo] =
          static_cast<std::uint32_t>(d2 <= near2) & static_cast<std::uint32_t>(dot >= cos_near);
    } else {
      mask[k - lo] = static_cast<std::uint32_t>(d2 <= near2);
    }
  }
  (void)k3;
}

struct CoverRequest {
  BallRadius radius;
  int per_ball = 15;
  int max_redraws = 0;
  // Each draw is made with this probability (the rest are skipped before any sampling), so a
  // cover that would exceed the particle cap costs only what it keeps; density stays even.
  double draw_probability = 1.0;
};

struct CoverOutcome {
  std::vector<Pose> particles;
  std::vector<std::uint32_t> parent;  // the centre whose ball each particle was drawn from
  std::size_t draws = 0;              // draws made (after the draw_probability coin)
};

template <RotationFold kFold>
CoverOutcome cover_impl(const PoseBallMetric& metric, const std::vector<Pose>& centres,
                        const CoverRequest& request, const Rng& stream_root, unsigned threads) {
  const std::size_t n = centres.size();
  const std::size_t m = static_cast<std::size_t>(request.per_ball);
  const BallRadius& r = request.radius;
  const int max_redraws = request.max_redraws;
  const double p_draw = request.draw_probability;

  std::vector<Vec3> positions(n);
  std::vector<RotationKey> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions[i] = centres[i].translation;
    keys[i] = metric.key(centres[i].rotation);
  }
  // Candidates for "earlier centre within 2r" (spatial_hash.hpp: by translation or by
  // rotation image, whichever is more selective).
  const PoseNeighbourIndex index(metric, positions, keys, 2.0 * r.translation, 2.0 * r.rotation,
                                 threads);
  // Centres in hash order, as float structure of arrays relative to the first centre: the
  // neighbour filter is a conservative superset (thresholds widened far beyond float rounding)
  // that vectorises; the exact double tests below decide.
  const std::size_t entries = index.entries();
  const Vec3 origin = n > 0 ? positions[0] : Vec3::Zero();
  std::vector<float> fx(entries), fy(entries), fz(entries), f0(entries), f1(entries), f2(entries),
      f3(entries);
  std::vector<std::uint32_t> sidx(entries);
  const FloatCentres soa{fx.data(), fy.data(), fz.data(), f0.data(),
                         f1.data(), f2.data(), f3.data()};
  for (std::size_t k = 0; k < entries; ++k) {
    const std::uint32_t j = index.id(k);
    sidx[k] = j;
    const Vec3 p = positions[j] - origin;
    fx[k] = static_cast<float>(p.x());
    fy[k] = static_cast<float>(p.y());
    fz[k] = static_cast<float>(p.z());
    f0[k] = static_cast<float>(keys[j].v[0]);
    f1[k] = static_cast<float>(keys[j].v[1]);
    f2[k] = static_cast<float>(keys[j].v[2]);
    f3[k] = static_cast<float>(keys[j].v[3]);
  }

  const double r2 = r.translation * r.translation;
  const float near2 = static_cast<float>(4.0 * r2 * (1.0 + 1e-3) + 1e-12);
  const double cos_r = metric.cos_threshold(r.rotation);
  const float cos_near = static_cast<float>(metric.cos_threshold(2.0 * r.rotation) - 1e-4);

  // Up to m draws per centre, in place. Kept between covers (grown only): a fresh 1–2 MB buffer
  // per iteration cost its page faults and constructors every time.
  thread_local std::vector<Pose> slot_buffer;
  if (slot_buffer.size() < n * m) slot_buffer.resize(n * m);
  Pose* const slots = slot_buffer.data();
  std::vector<std::uint32_t> kept(n, 0), made(n, 0);
  parallel_for(n, threads, [&](std::size_t i) {
    thread_local NeighbourList list;
    list.size = 0;
    const Vec3 pi = positions[i] - origin;
    const float cx = static_cast<float>(pi.x()), cy = static_cast<float>(pi.y()),
                cz = static_cast<float>(pi.z());
    const float c[4] = {static_cast<float>(keys[i].v[0]), static_cast<float>(keys[i].v[1]),
                        static_cast<float>(keys[i].v[2]), static_cast<float>(keys[i].v[3])};
    index.for_each_range_near(i, [&](std::uint32_t b, std::uint32_t e) {
      // Within a cell, centres are in increasing index: only [b, first index >= i) is earlier.
      const std::uint32_t stop = static_cast<std::uint32_t>(
          std::lower_bound(sidx.begin() + b, sidx.begin() + e, static_cast<std::uint32_t>(i)) -
          sidx.begin());
      if (stop == b) return;
      list.mask.resize(stop - b);
      near_mask<kFold>(soa, b, stop, cx, cy, cz, c, near2, cos_near, list.mask.data());
      const std::uint32_t* mask = list.mask.data();
      list.make_room(stop - b);  // every entry of this cell may pass
      const auto add = [&](std::uint32_t k) {
        const std::uint32_t j = sidx[k];
        const std::size_t at = list.size++;
        list.x[at] = positions[j].x();
        list.y[at] = positions[j].y();
        list.z[at] = positions[j].z();
        list.k0[at] = keys[j].v[0];
        list.k1[at] = keys[j].v[1];
        list.k2[at] = keys[j].v[2];
        list.k3[at] = keys[j].v[3];
      };
      // Few entries pass the filter: skip blocks of 8 zero flags with one test.
      std::uint32_t k = b;
      for (; k + 8 <= stop; k += 8) {
        const std::uint32_t* m8 = mask + (k - b);
        if ((m8[0] | m8[1] | m8[2] | m8[3] | m8[4] | m8[5] | m8[6] | m8[7]) == 0) continue;
        for (std::uint32_t u = 0; u < 8; ++u)
          if (m8[u]) add(k + u);
      }
      for (; k < stop; ++k)
        if (mask[k - b]) add(k);
    });
    const std::size_t len = list.size;

    Rng rng = stream_root.stream(i);
    std::uint32_t count = 0, tries = 0;
    for (std::size_t draw = 0; draw < m; ++draw) {
      if (p_draw < 1.0 && rng.uniform() >= p_draw) continue;
      ++tries;
      for (int attempt = 0; attempt <= max_redraws; ++attempt) {
        const Vec3 t = positions[i] + PoseBallMetric::uniform_in_ball(rng, r.translation);
        const Quat q = metric.sample_rotation(centres[i].rotation, r.rotation, rng);
        // Inside the ball of an earlier centre? Translation first (cheap), then rotation.
        bool covered = false;
        if (len > 0) {
          const RotationKey qk = metric.key(q);
          for (std::size_t j = 0; j < len && !covered; ++j) {
            const double dx = list.x[j] - t.x(), dy = list.y[j] - t.y(), dz = list.z[j] - t.z();
            if (dx * dx + dy * dy + dz * dz > r2) continue;
            if constexpr (kFold == RotationFold::kNone) {
              covered = std::abs(list.k0[j] * qk.v[0] + list.k1[j] * qk.v[1] +
                                 list.k2[j] * qk.v[2] + list.k3[j] * qk.v[3]) >= cos_r;
            } else if constexpr (kFold == RotationFold::kAxis) {
              covered = list.k0[j] * qk.v[0] + list.k1[j] * qk.v[1] + list.k2[j] * qk.v[2] >= cos_r;
            } else {
              covered = true;
            }
          }
        }
        if (!covered) {
          slots[i * m + count++] = Pose(q, t);
          break;
        }
      }
    }
    kept[i] = count;
    made[i] = tries;
  });

  CoverOutcome out;
  out.particles.reserve(std::accumulate(kept.begin(), kept.end(), std::size_t{0}));
  out.parent.reserve(out.particles.capacity());
  for (std::size_t i = 0; i < n; ++i) {
    out.particles.insert(out.particles.end(), slots + i * m, slots + i * m + kept[i]);
    out.parent.insert(out.parent.end(), kept[i], static_cast<std::uint32_t>(i));
    out.draws += made[i];
  }
  return out;
}

CoverOutcome even_density_cover(const PoseBallMetric& metric, const std::vector<Pose>& centres,
                                const CoverRequest& request, const Rng& stream_root,
                                unsigned threads) {
  switch (metric.fold()) {
    case RotationFold::kNone:
      return cover_impl<RotationFold::kNone>(metric, centres, request, stream_root, threads);
    case RotationFold::kAxis:
      return cover_impl<RotationFold::kAxis>(metric, centres, request, stream_root, threads);
    case RotationFold::kIsotropic:
      break;
  }
  return cover_impl<RotationFold::kIsotropic>(metric, centres, request, stream_root, threads);
}

// Deterministic thinning to `cap` particles: every (size/cap)-th draw, which keeps the cover's
// density even (lower by the same factor everywhere). The backstop when the draw probability
// (predicted from the previous acceptance rate) under-estimated the cover.
bool apply_cap(CoverOutcome& cover, std::size_t cap) {
  if (cover.particles.size() <= cap) return false;
  const std::size_t n = cover.particles.size();
  std::vector<Pose> thinned(cap);
  std::vector<std::uint32_t> parent(cap);
  for (std::size_t k = 0; k < cap; ++k) {
    const std::size_t idx = std::min(
        n - 1, static_cast<std::size_t>((static_cast<double>(k) + 0.5) * static_cast<double>(n) /
                                        static_cast<double>(cap)));
    thinned[k] = cover.particles[idx];
    parent[k] = cover.parent[idx];
  }
  cover.particles.swap(thinned);
  cover.parent.swap(parent);
  return true;
}

// Normalised weights exp(−½U/τ − max) (log domain); returns 1/Σw².
double annealed_weights(const std::vector<double>& potentials, double temperature,
                        std::vector<double>& weights) {
  const std::size_t n = potentials.size();
  weights.resize(n);
  double max_log = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    weights[i] = -0.5 * potentials[i] / temperature;
    max_log = std::max(max_log, weights[i]);
  }
  if (!std::isfinite(max_log)) {  // no pose has any weight: nothing tells them apart
    std::fill(weights.begin(), weights.end(), n > 0 ? 1.0 / static_cast<double>(n) : 0.0);
    return static_cast<double>(n);
  }
  double sum = 0.0;
  for (double& w : weights) {
    w = std::exp(w - max_log);
    sum += w;
  }
  double sum_sq = 0.0;
  for (double& w : weights) {
    w /= sum;
    sum_sq += w * w;
  }
  return 1.0 / sum_sq;
}

// The least τ ≥ `floor` whose weights have ESS ≥ `target` (adaptive tempering): the ESS at
// `floor` first; if short, bisection on log τ between `floor` and a τ at which every finite
// log-weight lies within 1e-9 of the largest (ESS = the finite count there). 60 halvings of a
// log-interval of at most ~60 leave τ within a factor 1 + 1e-16 of the boundary; the upper end
// is returned, so the ESS target always holds. Serial and deterministic. +∞ potentials (no
// weight) are left out of the range and get weight 0 at any τ.
double adapt_temperature(const std::vector<double>& potentials, double floor, double target,
                         std::vector<double>& weights) {
  if (annealed_weights(potentials, floor, weights) >= target) return floor;
  double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u;
  for (double u : potentials)
    if (std::isfinite(u)) lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u);
  if (!(hi_u > lo_u)) return floor;
  double lo = std::log(floor), hi = std::log(std::max(floor, 0.5 * (hi_u - lo_u) / 1e-9));
  if (annealed_weights(potentials, std::exp(hi), weights) < target) return std::exp(hi);
  for (int k = 0; k < 60 && hi - lo > 1e-12; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (annealed_weights(potentials, std::exp(mid), weights) >= target)
      hi = mid;
    else
      lo = mid;
  }
  const double tau = std::exp(hi);
  annealed_weights(potentials, tau, weights);
  return tau;
}

// Prune (reference §1.3): systematic (low-variance) resampling of n draws by weight, then the
// distinct survivors in index order.
std::vector<std::size_t> prune(const std::vector<double>& weights, std::size_t draws, Rng rng) {
  const std::size_t n = weights.size();
  std::vector<std::size_t> survivors;
  if (n == 0 || draws == 0) return survivors;
  const double step = 1.0 / static_cast<double>(draws);
  double target = rng.uniform() * step;
  double cumulative = weights[0];
  std::size_t i = 0;
  for (std::size_t k = 0; k < draws; ++k) {
    while (cumulative < target && i + 1 < n) cumulative += weights[++i];
    if (survivors.empty() || survivors.back() != i) survivors.push_back(i);
    target += step;
  }
  return survivors;
}

void evaluate(const std::vector<Pose>& particles, const PotentialFunction& potential,
              unsigned threads, std::vector<double>& out) {
  out.resize(particles.size());
  parallel_for(particles.size(), threads, [&](std::size_t i) { out[i] = potential(particles[i]); });
}

BallRadius scaled(const BallRadius& r, double factor) {
  return {r.translation * factor, r.rotation * factor};
}

}  // namespace

namespace detail {
std::vector<Pose> even_density_cover(const PoseBallMetric& metric, const std::vector<Pose>& centres,
                                     const BallRadius& radius, int per_ball, int max_redraws,
                                     std::uint64_t seed, unsigned threads,
                                     std::vector<std::uint32_t>* parent) {
  CoverRequest request;
  request.radius = radius;
  request.per_ball = per_ball;
  request.max_redraws = max_redraws;
  CoverOutcome out =
      ugrasp::estimate::even_density_cover(metric, centres, request, Rng(seed), threads);
  if (parent) *parent = std::move(out.parent);
  return std::move(out.particles);
}
}  // namespace detail

void validate(const ScalingSeriesParams& p) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("scaling series: " + what);
  };
  if (p.iterations < 1) fail("iterations must be >= 1");
  if (p.per_neighborhood < 1) fail("per_neighborhood must be >= 1");
  if (!(p.initial_translation_radius > 0.0) || !std::isfinite(p.initial_translation_radius))
    fail("initial_translation_radius must be positive");
  if (!(p.initial_rotation_radius > 0.0) || !(p.initial_rotation_radius <= kPi))
    fail("initial_rotation_radius must be in (0, pi]");
  if (!(p.final_translation_radius > 0.0) || !std::isfinite(p.final_translation_radius))
    fail("final_translation_radius must be positive");
  if (!(p.final_rotation_radius > 0.0) || !std::isfinite(p.final_rotation_radius))
    fail("final_rotation_radius must be positive");
  if (!(p.zoom > 0.0 && p.zoom < 1.0)) fail("zoom must be in (0, 1)");
  if (p.max_redraws < 0) fail("max_redraws must be >= 0");
  if (!(p.capped_draws_per_survivor >= 1.0) || !std::isfinite(p.capped_draws_per_survivor))
    fail("capped_draws_per_survivor must be >= 1");
  if (!(p.hold_zoom_ess_fraction >= 0.0 && p.hold_zoom_ess_fraction <= 1.0))
    fail("hold_zoom_ess_fraction must be in [0, 1]");
  if (!(p.min_effective_particles >= 0.0) || !std::isfinite(p.min_effective_particles))
    fail("min_effective_particles must be >= 0");
  if (p.max_particles < 1) fail("max_particles must be >= 1");
  if (p.max_final_particles < 1) fail("max_final_particles must be >= 1");
  if (!(p.time_limit >= 0.0) || !std::isfinite(p.time_limit))
    fail("time_limit must be >= 0 and finite");
  if (p.initial_centre && (!p.initial_centre->translation.allFinite() ||
                           !p.initial_centre->rotation.coeffs().allFinite()))
    fail("initial_centre must be finite");
}

ScalingSeriesResult run_scaling_series(const PoseBallMetric& metric, const Pose& centre,
                                       const PotentialFunction& potential,
                                       const ScalingSeriesParams& params,
                                       const ProgressFunction& progress) {
  validate(params);
  if (!centre.translation.allFinite() || !centre.rotation.coeffs().allFinite())
    throw std::invalid_argument("scaling series: non-finite centre");
  const auto t_start = Clock::now();
  const Rng root(params.seed);
  const int last = params.iterations + 1;  // the final cover at τ = 1

  ScalingSeriesResult result;
  result.fold = metric.fold();

  BallRadius radius{params.initial_translation_radius, params.initial_rotation_radius};
  std::vector<Pose> centres{Pose(metric.canonical(centre.rotation), centre.translation)};
  std::vector<double> potentials, weights;
  CoverOutcome cover;
  double acceptance = 1.0;        // kept / draws of the previous cover
  BallRadius scheduled = radius;  // δ̂_n = δ_0·zoomⁿ, which sets τ_n

  for (int n = 1; n <= last; ++n) {
    const auto t0 = Clock::now();
    const bool final_step = n == last;
    IterationTrace tr;
    tr.iteration = n;
    tr.cover_radius = radius;
    tr.centres = centres.size();
    // τ_n = max(1, (δ̂_t,n/δ*_t)²); the final step is at τ = 1 on V_N.
    if (!final_step) scheduled = scaled(scheduled, params.zoom);
    const double ratio = scheduled.translation / params.final_translation_radius;
    tr.scheduled_temperature = final_step ? 1.0 : std::max(1.0, ratio * ratio);

    CoverRequest request;
    request.radius = radius;
    request.per_ball = params.per_neighborhood;
    request.max_redraws = params.max_redraws;
    const double expected = acceptance * static_cast<double>(centres.size()) *
                            static_cast<double>(params.per_neighborhood);
    const std::size_t cap_n = final_step ? params.max_final_particles : params.max_particles;
    const double cap = static_cast<double>(cap_n);
    request.draw_probability = expected > cap ? cap / expected : 1.0;
    cover = even_density_cover(metric, centres, request, cover_stream(root, n), params.threads);
    if (cover.draws > 0)
      acceptance = static_cast<double>(cover.particles.size()) / static_cast<double>(cover.draws);
    tr.capped = request.draw_probability < 1.0;
    tr.capped = apply_cap(cover, cap_n) || tr.capped;
    result.cap_hit = result.cap_hit || tr.capped;
    const std::vector<Pose>& particles = cover.particles;
    tr.particles = particles.size();

    evaluate(particles, potential, params.threads, potentials);
    result.potential_evaluations += particles.size();
    tr.temperature = adapt_temperature(
        potentials, tr.scheduled_temperature,
        std::min(params.min_effective_particles, 0.5 * static_cast<double>(particles.size())),
        weights);
    tr.tempered = tr.temperature > tr.scheduled_temperature;
    result.tempered_iterations += tr.tempered ? 1 : 0;
    if (final_step) result.final_temperature = tr.temperature;
    tr.effective_sample_size = annealed_weights(potentials, tr.temperature, weights);
    // Out of time: this weighted cover is the set (ScalingSeriesParams::time_limit).
    const bool out_of_time =
        !final_step && params.time_limit > 0.0 && seconds_since(t_start) >= params.time_limit;
    const bool last_step = final_step || out_of_time;
    if (out_of_time) {
      result.time_limit_reached = true;
      result.final_temperature = tr.temperature;
    }
    // δ_n = zoom·δ_{n−1}, or δ_{n−1} when this capped cover's weights are still flat.
    tr.held = !last_step && tr.capped && params.hold_zoom_ess_fraction < 1.0 &&
              tr.effective_sample_size >=
                  params.hold_zoom_ess_fraction * static_cast<double>(particles.size());
    result.zoom_holds += tr.held ? 1 : 0;
    const BallRadius next = last_step || tr.held ? radius : scaled(radius, params.zoom);

    if (!last_step) {
      // |X̄| resampling draws; when the next cover is predicted to exceed the cap (at this
      // cover's acceptance rate), only as many as it can serve with capped_draws_per_survivor
      // particles per ball.
      std::vector<std::size_t> survivors = prune(weights, particles.size(), prune_stream(root, n));
      const double next_cap = static_cast<double>(params.max_particles);
      const auto served = static_cast<std::size_t>(next_cap / params.capped_draws_per_survivor);
      if (acceptance * static_cast<double>(survivors.size()) * params.per_neighborhood > next_cap &&
          particles.size() > served) {
        survivors = prune(weights, std::max<std::size_t>(1, served), prune_stream(root, n));
        tr.survivors_limited = true;
      }
      centres.clear();
      for (std::size_t s : survivors) centres.push_back(particles[s]);
      tr.survivors = centres.size();
    } else {
      tr.survivors = particles.size();
      result.support_centres = centres;
    }
    tr.radius = next;
    radius = next;
    tr.seconds = seconds_since(t0);
    result.trace.push_back(tr);
    if (progress) progress(n, last);
    if (out_of_time) break;
  }

  const std::vector<Pose>& particles = cover.particles;
  std::vector<std::size_t> order(particles.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return weights[a] > weights[b]; });
  result.particles.reserve(order.size());
  for (std::size_t i : order)
    result.particles.push_back({particles[i], weights[i], -0.5 * potentials[i], cover.parent[i]});
  result.best = result.particles.front();
  result.final_radius = radius;
  result.seconds = seconds_since(t_start);
  return result;
}

}  // namespace ugrasp::estimate
