// K weighted representatives of a particle set, for evaluating the robust grasp score of paper
// Eq. (7), score(T) = Σᵢ wᵢ p(S | T, Xᵢ) with p ∈ {0, 1}, on K poses instead of N ≈ 20 000.
//
// Method: stratified resampling along a space-filling curve. Each particle gets a 6-D vector
//   v = (t − t_best, L · log(R_bestᵀ R))
// (translation relative to the heaviest particle, rotation vector of best⁻¹·pose in the best
// particle's frame, scaled by a length L, e.g. the object's bounding radius, so that a rotation
// moves the object's surface about as far as the translation does). The vectors are quantised on
// one common grid (10 bits per coordinate over the largest extent, so the metric is kept) and
// the particles sorted by the Hilbert index of their cell (Skilling, "Programming the Hilbert
// curve", AIP Conf. Proc. 707, 2004): consecutive particles are then mostly close in SE(3).
// With the cumulative weights along that order, one u_j is drawn uniformly in [j/K, (j+1)/K)
// for j = 0..K−1 and the particle whose cumulative-weight interval contains u_j is taken; a
// particle taken c times becomes one representative of weight c/K.
//
// Error: for any f with values in [0, 1] the estimate (1/K)·Σⱼ f(X_{u_j}) is unbiased and its
// standard deviation is sqrt(Σⱼ pⱼ(1 − pⱼ))/K ≤ 0.5/√K, pⱼ being the weight fraction of stratum
// j where f = 1 (strata are independent). A pure stratum (pⱼ ∈ {0, 1}) adds nothing; when f is
// locally constant in SE(3), as grasp success is, the spatial order keeps strata compact, so
// fewer of them straddle the boundary of the success region: measured on real estimates, the
// mean error is 2–3.4 times below the bound and 25–40 % below that of a random order
// (docs/estimate.md). A particle of weight w gets wK copies on average, always between
// ⌊wK⌋ − 1 and ⌈wK⌉ + 1. When at most K particles have positive weight they are returned as
// they are (exact).
//
// Thread-safety: a pure function of its arguments. Lifetime: the result owns its data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/estimate/scaling_series.hpp"

namespace ugrasp::estimate {

struct RepresentativeOptions {
  /// K, the number of strata (at most K representatives). Range [1, 100000]; default 200: the
  /// score error's standard deviation is at most 0.5/√200 = 0.035 for any pose-dependent
  /// success test; measured, the mean error is 0.014 and the largest of 5520 was 0.092
  /// (docs/estimate.md).
  int count = 200;
  /// L (m): the length a rotation of 1 rad counts for in the spatial order. Range > 0, finite;
  /// default 0.05 m, the bounding radius of the tabletop objects the paper grasps (§5). Only
  /// the order depends on it, not the unbiasedness or the bound.
  double rotation_length = 0.05;
  /// Seed of the K uniform draws (Rng, include/ugrasp/core/random.hpp).
  std::uint64_t seed = 1;
  /// Order the particles along the Hilbert curve (true, the method above) or keep the input
  /// order (false: the stratification then follows whatever order the caller gives, e.g. a
  /// random permutation for comparisons).
  bool spatial_order = true;
};

struct RepresentativeSet {
  /// Heaviest first (ties in curve order); weights sum to 1.
  std::vector<Pose> poses;
  std::vector<double> weights;
  /// Index of each representative in the input.
  std::vector<std::size_t> source;
  std::size_t input_particles = 0;
  /// Effective sample size of the input, (Σw)²/Σw².
  double input_ess = 0.0;
  /// K, the number of strata drawn; 0 when exact (nothing drawn).
  int strata = 0;
  /// 0.5/√K, the bound on the standard deviation of Σ w f for any f in [0, 1]; 0 when exact.
  double error_std_bound = 0.0;
  /// The input's positive-weight particles, weights divided by their sum (at most K of them).
  bool exact = false;
};

/// At most options.count weighted representatives of `particles` (weights finite, >= 0, with a
/// positive sum; they need not be normalised). Deterministic for a seed. Throws
/// InputError("representatives", ...) naming the option or the particle index.
RepresentativeSet select_representatives(const std::vector<Particle>& particles,
                                         const RepresentativeOptions& options = {});

namespace detail {
/// The Hilbert index of cell `coords` (`dims` coordinates of `bits` bits each, dims·bits <= 64)
/// on the curve through the 2^(dims·bits) cells: a bijection under which consecutive indices
/// are neighbouring cells. `coords` is overwritten.
std::uint64_t hilbert_index(std::uint32_t* coords, int dims, int bits);
}  // namespace detail

}  // namespace ugrasp::estimate
