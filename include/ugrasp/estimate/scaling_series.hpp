// The Scaling Series annealed particle filter (Petrovskaya & Khatib, T-RO 2011; paper §3.2 and
// Algorithm 2 in Appendix A; docs/design.md "Algorithms").
//
// clang-format off
//   δ_0 = radius of V_0;  for n = 1..N:
//     δ_n = zoom·δ_{n−1}   (δ_{n−1} when a capped cover's weights are flat, below)
//     τ̂_n = max(1, (δ̂_n / δ*)²),  δ̂_n = δ_0·zoomⁿ          (the paper's schedule)
//     X̄_n = EvenDensityCover(V_{n−1}, M)   (M draws per δ_{n−1}-ball, rejected inside the
//                                          ball of an earlier centre)
//     τ_n = the least τ ≥ τ̂_n whose weights keep ESS ≥ min(E, |X̄_n|/2)    (adaptive)
//     w_n ∝ p(D | X)^(1/τ_n)               (log domain, normalised by the max)
//     X̄_n = Prune(X̄_n, w_n)                (systematic resampling, duplicates removed)
//     V_n = ∪_{x ∈ X̄_n} B_{δ_n}(x)
//   X̄ = EvenDensityCover(V_N, M), weights at τ = 1 (or the least τ ≥ 1 that keeps the ESS):
//   the weighted set approximates the posterior of Eq. (3) on V_N.
// clang-format on
//
// Adaptive tempering (a deviation; as in sequential Monte Carlo samplers, Jasra et al., Scand. J.
// Stat. 2011; Del Moral, Doucet & Jasra, Stat. Comput. 2012): the schedule τ̂_n does not depend
// on the number of points m, but the potential's range grows with m, so on a dense cloud one
// particle takes all the weight in the first iteration and the set never recovers. Each
// iteration's τ_n is therefore raised above τ̂_n, by bisection on log τ, just enough that the
// effective sample size 1/Σw² stays at min(min_effective_particles, half the cover's particles); it
// is never below τ̂_n (never colder than the paper), so a sparse cloud whose weights are already
// spread runs Algorithm 2 exactly. The final set's τ is ≥ 1 by the same rule: when the cover at δ_N
// cannot resolve the τ = 1 posterior (dense clouds), the set reports the tempered one, which
// `final_temperature` records, rather than one particle with all the weight.
//
// One SE(3) metric (pose_ball.hpp): a δ-ball is a translation ball times a rotation ball whose
// radii keep their initial ratio, both multiplied by the zoom each step. τ_n uses the
// translational ratio δ_t,n/δ*_t (docs/estimate.md: with the paper's N = 35 and zoom the
// rotational δ* = 0.1° is never approached — δ_r,35 ≈ 3.2° — so a rotational ratio would leave
// τ_35 ≈ 10³ instead of ≈ 3).
//
// Held zoom (a deviation, docs/estimate.md): when a cover was thinned by the particle cap and its
// annealed weights are still flat (effective sample size ≥ hold_zoom_ess_fraction × particles),
// the likelihood at that temperature has not singled out any region, so shrinking the balls
// would only spread the capped budget over a smaller union and leave most of the tempered
// posterior uncovered. The radius is then kept for the next iteration while τ follows the
// schedule; once the weights concentrate (ESS below the fraction) the zoom resumes. Off by
// default (fraction 1): the run is then Algorithm 2 exactly.
//
// Determinism: every random draw comes from an Rng stream keyed by (iteration, centre index);
// potentials are evaluated with ugrasp::parallel_for into per-particle slots and reduced
// serially. The result is bit-identical for any thread count with the same seed (timings
// aside).
//
// Thread-safety: run_scaling_series may be called concurrently on different inputs. The
// potential function is called from `threads` threads at once and must be thread-safe.
// Memory: each calling thread keeps the draw buffer of its largest cover (centres × M poses,
// ~1.2 MB at the defaults) for the next one, instead of allocating it per iteration.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/estimate/likelihood.hpp"
#include "ugrasp/estimate/pose_ball.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

struct ScalingSeriesParams {
  /// N, the number of annealing iterations. Range >= 1; default 35 (Appendix A).
  int iterations = 35;
  /// M, the draws per δ-neighbourhood in the Even Density Cover. Range >= 1; default 15
  /// (Appendix A). The main accuracy/speed knob.
  int per_neighborhood = 15;
  /// δ_0 translation: radius of V_0 about the cloud barycentre (m). Range > 0; default
  /// √3·0.1 m (Appendix A).
  double initial_translation_radius = 0.17320508075688773;
  /// δ_0 rotation (rad). Range (0, π]; default π, i.e. all of SO(3) (Appendix A).
  double initial_rotation_radius = kPi;
  /// δ*_t, the terminal translation radius (m): τ_n = (δ_t,n/δ*_t)². Range > 0; default
  /// √3·1 mm (Appendix A).
  double final_translation_radius = 0.0017320508075688772;
  /// δ*_r, the terminal rotation radius (rad). Range > 0; default 0.1° (Appendix A). Recorded
  /// and echoed only: τ follows the translational ratio (see the header comment).
  double final_rotation_radius = 0.1 * kPi / 180.0;
  /// Radius factor per iteration, in (0, 1); default 2^(−1/6) (docs/design.md "Algorithms":
  /// 2^(−1/d), d = 6, halves the volume of a 6D ball each step).
  double zoom = 0.8908987181403393;
  /// Hold the zoom after a capped cover whose annealed weights have an effective sample size
  /// ≥ this fraction of its particles (see the header comment). Range [0, 1]; 1 never holds
  /// (the paper's fixed schedule, the default), 0 holds after every capped cover. Opt-in for
  /// broad posteriors under the cap: on validation poses disjoint from the tests'
  /// (docs/estimate.md) the horse mesh's support is 60 % at 1, 78 % at 0.5, 88 % at 0.3 and
  /// 0.2, 72 % at 0.1; the price is a coarser final set (δ_N not reached) wherever it triggers,
  /// which is why it is not the default.
  double hold_zoom_ess_fraction = 1.0;
  /// Adaptive tempering (see the header comment): each iteration's τ is the least τ ≥ τ̂_n (1
  /// for the final set) whose weights have an effective sample size ≥ min(this, half the
  /// cover's particles). Range >= 0; 0 = the paper's schedule exactly. Default 60
  /// (docs/estimate.md): 100 also tempered iteration 3 of every sparse horse run (13–20 points)
  /// and moved its test support from 9/10 to 8/10; 40 and 60 temper none of them, 20 and 40
  /// leave dense box clouds (1 000–100 000 points) outside their 2σ spread in 2 of 6 trials,
  /// 60 in none.
  double min_effective_particles = 60.0;
  /// Redraws of a cover draw that fell inside an earlier ball. Default 0: plain rejection gives
  /// exactly M draws per unit δ-ball volume over the union (each point is sampled only by the
  /// first ball that contains it), so the final weights are unbiased importance weights;
  /// redraws over-sample partly covered balls (docs/history/estimate.md "Redraws"). Range >= 0.
  int max_redraws = 0;
  /// Cap on the particles of one cover (iterations 1..N). Above it the draws are thinned
  /// uniformly (each made with probability cap / expected, the density staying even) and
  /// `cap_hit` is reported. Range >= 1; default 3000 (docs/estimate.md: the paper's schedule
  /// asks for 10^4–10^5 particles per iteration on 20-point clouds, whose posteriors are broad
  /// in orientation; 3000 keeps an estimate near 0.1–0.3 s on 2 cores).
  std::size_t max_particles = 3000;
  /// Prune resamples |X̄| draws (docs/design.md "Algorithms") but at most
  /// max_particles / capped_draws_per_survivor, so that when the next cover is capped each
  /// survivor's ball still gets about this many draws. With 1 (resample |X̄|, the reference's
  /// rule) a capped cover gives ~1.7 draws per ball: every parent has about one child, and
  /// resampling is nearly pure drift — which regions survive is random, not chosen by the
  /// weights. 2 is the least that leaves room for selection. Range >= 1; default 2. Measured
  /// on 100 horse poses and 20 per primitive: docs/estimate.md "Survivors under the cap" (its
  /// sweep table, horse support by k). No effect on runs that never reach the cap.
  double capped_draws_per_survivor = 2.0;
  /// The same cap for the final cover (the returned set), which sets how finely the posterior
  /// is represented. Range >= 1; default 20000.
  std::size_t max_final_particles = 20000;
  /// Fold the shape's continuous symmetry (sphere: all rotations; cylinder: its axis) out of
  /// the state (pose_ball.hpp). Default true; false samples all of SO(3) (docs/estimate.md).
  bool fold_continuous_symmetry = true;
  /// V_0's centre; default the cloud barycentre with identity orientation (Appendix A).
  std::optional<Pose> initial_centre;
  /// Wall-clock budget for the series (s); 0 = none. It is checked after each iteration n < N
  /// has weighted its cover: once the budget is spent the series stops there and returns that
  /// cover as the set, with its weights at τ_n (final_temperature records it, so the weights
  /// stay ∝ exp(log_likelihood / τ)), its balls (radius δ_{n−1}, final_radius) as the support,
  /// and time_limit_reached set. Iteration 1 always runs, so there is always a set. A budget
  /// that does not bind leaves the result unchanged. Range >= 0, finite; default 0.
  double time_limit = 0.0;
  /// Worker threads for the potentials (0 = hardware concurrency). The result does not depend
  /// on it.
  unsigned threads = 0;
  /// Seed of every random draw.
  std::uint64_t seed = 1;
};

/// Throws std::invalid_argument naming the first parameter out of its range.
void validate(const ScalingSeriesParams& params);

struct Particle {
  Pose pose;
  /// Normalised weight at τ = 1 (the weights of a set sum to 1).
  double weight = 0.0;
  /// −½·(trimmed data potential), Eq. (5) up to a constant.
  double log_likelihood = 0.0;
  /// Index of the ball of V_N the particle was drawn from (ScalingSeriesResult::support_centres).
  std::uint32_t ball = 0;
};

/// One iteration of Algorithm 2 (iteration N + 1 is the final cover at τ = 1).
struct IterationTrace {
  int iteration = 0;
  /// Radius of the balls this iteration's cover sampled (δ_{n−1}).
  BallRadius cover_radius;
  /// Radius of V_n (δ_n); equals cover_radius on the final cover.
  BallRadius radius;
  /// τ_n the weights used; scheduled_temperature is the paper's τ̂_n (1 on the final cover).
  /// They differ when adaptive tempering raised τ (`tempered`).
  double temperature = 1.0;
  double scheduled_temperature = 1.0;
  bool tempered = false;
  std::size_t centres = 0;             // balls of V_{n−1}
  std::size_t particles = 0;           // draws kept by the cover (after the cap)
  std::size_t survivors = 0;           // distinct particles after Prune (centres of V_n)
  double effective_sample_size = 0.0;  // 1 / Σ w²
  bool capped = false;
  /// Prune resampled only max_particles / capped_draws_per_survivor draws (the next cover was
  /// predicted to exceed the cap).
  bool survivors_limited = false;
  /// The zoom was held: this cover was capped and its weights flat, so radius == cover_radius.
  bool held = false;
  double seconds = 0.0;
};

struct ScalingSeriesResult {
  /// The final weighted set, sorted by decreasing weight (ties by draw order); weights sum to 1.
  std::vector<Particle> particles;
  /// The particle of largest weight (smallest potential).
  Particle best;
  /// Radius of the final cover's balls, δ_N (larger than δ_0·zoom^N when the zoom was held):
  /// the resolution of the set.
  BallRadius final_radius;
  /// Centres of the balls of V_N (the survivors of the last Prune): the set's support.
  std::vector<Pose> support_centres;
  RotationFold fold = RotationFold::kNone;
  std::vector<IterationTrace> trace;
  /// Some cover exceeded max_particles and was thinned.
  bool cap_hit = false;
  /// Iterations after which the zoom was held.
  int zoom_holds = 0;
  /// Iterations (final cover included) whose τ adaptive tempering raised above the schedule.
  int tempered_iterations = 0;
  /// τ of the returned weights: 1 unless the final cover's weights had to be tempered
  /// (ScalingSeriesParams::min_effective_particles); the weights are ∝ exp(log_likelihood / τ).
  double final_temperature = 1.0;
  /// ScalingSeriesParams::time_limit ran out: the set is the cover of iteration trace.size(),
  /// not the final one.
  bool time_limit_reached = false;
  std::size_t potential_evaluations = 0;
  double seconds = 0.0;
};

/// The potential (Eq. 6) of a pose; must be thread-safe.
using PotentialFunction = std::function<double(const Pose&)>;
/// Called after each iteration with (iterations done, total = N + 1), on the calling thread.
using ProgressFunction = std::function<void(int, int)>;

/// Algorithm 2 on any potential. `centre` is V_0's centre.
ScalingSeriesResult run_scaling_series(const PoseBallMetric& metric, const Pose& centre,
                                       const PotentialFunction& potential,
                                       const ScalingSeriesParams& params,
                                       const ProgressFunction& progress = {});

namespace detail {
/// The Even Density Cover of Algorithm 2 on its own (for tests): for each centre in order, up
/// to `per_ball` draws uniform in its ball, each rejected (and redrawn at most `max_redraws`
/// times) when it lies in the ball of an earlier centre. `parent`, if given, receives the
/// centre index of each draw.
std::vector<Pose> even_density_cover(const PoseBallMetric& metric, const std::vector<Pose>& centres,
                                     const BallRadius& radius, int per_ball, int max_redraws,
                                     std::uint64_t seed, unsigned threads,
                                     std::vector<std::uint32_t>* parent = nullptr);
}  // namespace detail

/// V_0's default centre: the barycentre of `points` with identity orientation (Appendix A).
inline Pose barycentre_pose(const std::vector<Vec3>& points) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : points) c += p;
  if (!points.empty()) c /= static_cast<double>(points.size());
  return Pose(Quat::Identity(), c);
}

/// Algorithm 2 with the likelihood of Eq. (4)–(6) for `likelihood`'s shape and cloud.
template <Shape S>
ScalingSeriesResult scaling_series(const PointCloudLikelihood<S>& likelihood,
                                   const ScalingSeriesParams& params = {},
                                   const ProgressFunction& progress = {}) {
  const PoseBallMetric metric(likelihood.shape().symmetry(), params.fold_continuous_symmetry);
  const Pose centre = params.initial_centre.value_or(barycentre_pose(likelihood.points()));
  return run_scaling_series(
      metric, centre, [&likelihood](const Pose& x) { return likelihood.potential(x); }, params,
      progress);
}

}  // namespace ugrasp::estimate
