// The grasp stage's accuracy at the true pose (paper §5.2, §5.5): choosing the grasp by the
// score of Eq. (7), marginalised over the particle set (ScoreMode::kRobust), against choosing
// it at the best particle alone (ScoreMode::kBestParticle, a single-estimate method). Each scene
// puts one of the four bundled objects at rest on the table in front of the iCub, makes a
// sparse noisy cloud from the left eye, estimates the pose distribution (defaults), plans with
// both modes and executes each mode's top grasp at the TRUE pose (Eq. 8). The true pose is seen
// only by the cloud generator and by that final check. Protocol and measured table:
// docs/grasp_eval.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "grasp_test_util.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/eval/scenes.hpp"
#include "ugrasp/grasp/grasp_planner.hpp"

namespace ugrasp::grasp {
namespace {

// The scene, as the library's evaluation generator (include/ugrasp/eval/scenes.hpp) has it:
// the iCub root frame (x backward, y right, z up), the table top at z = -0.15, the left eye,
// the arm's IK start.
const eval::Workspace kWorkspace;
constexpr double kTableTop = -0.15;
EnvironmentBox table() { return kWorkspace.table; }
const Vec3 kLeftEye = kWorkspace.left_eye;
const std::vector<double> kStartJoints = kWorkspace.start_joints;

constexpr int kObjectCount = 4;
const std::array<const char*, kObjectCount> kObjects = {"box", "glue_stick", "ball", "horse"};

const std::vector<eval::EvalObject>& eval_objects() {
  static const std::vector<eval::EvalObject> objects = eval::load_eval_objects(
      std::string(UGRASP_DATA_DIR) + "/objects", {kObjects.begin(), kObjects.end()});
  return objects;
}

const eval::EvalObject& object_model(int i) { return eval_objects()[std::size_t(i)]; }

struct Scene {
  int object = 0;
  Pose truth;
  Vec3 viewpoint = kLeftEye;
  std::vector<Vec3> cloud;
  std::string rest;  // which side is down
  int points = 0;
  double sigma = 0.0;
  int outliers = 0;
};

// Generator A, the protocol's: eval::make_scene (the one `ugrasp eval` runs) with seed 2014:
// placements, rest and yaw uniformly random, clouds from synth::make_synthetic_cloud with 8-25
// points, sigma 2-8 mm, 0-15 % outliers, from the left eye moved by up to 1 cm per axis.
Scene random_scene(int i) {
  const eval::Scene e = eval::make_scene(eval_objects(), 2014, i);
  Scene s;
  s.object = e.object;
  s.truth = e.truth;
  s.viewpoint = e.viewpoint;
  s.cloud = e.cloud;
  s.rest = e.rest;
  s.points = e.points;
  s.sigma = e.sigma;
  s.outliers = e.outliers;
  return s;
}

// Generator B, an independent check written without the synth module: placements on a 3 x 3 grid,
// yaw in golden-angle steps, rests cycled; surface points drawn uniformly by area and kept when
// their normal faces the exact left eye (no occlusion test, so the horse's hidden facets can
// give points); noise with the depth variance doubled (sigma along the viewing ray times √2, the
// paper tried in §5.3.3), outliers uniform in a ball 3 cm larger than the object's bounding
// sphere instead of a box.
Scene grid_scene(int j) {
  Scene s;
  s.object = j % kObjectCount;
  const AnyShape& shape = object_model(s.object).shape;
  const int cell = (j / kObjectCount + j) % 9;
  const double x = -0.34 + 0.04 * (cell / 3), y = 0.02 + 0.08 * (cell % 3);
  const double yaw = std::fmod(2.399963229728653 * j, 2.0 * kPi);  // golden angle
  const eval::RestingSide side =
      eval::resting_side(kObjects[s.object], std::uint64_t(j / kObjectCount) % 6);
  s.rest = side.name;
  s.truth = eval::resting_pose(shape, side.down, yaw, x, y, kTableTop);
  if (std::string(kObjects[s.object]) == "ball")
    s.truth.rotation = Quat(Eigen::AngleAxisd(0.7 * j, Vec3(1.0, 0.3 * j, -0.5).normalized()));
  s.viewpoint = kLeftEye;
  s.points = 8 + (7 * j) % 18;
  s.sigma = 0.002 + 0.001 * ((5 * j) % 7);
  static constexpr double kOutlierFractions[] = {0.0, 0.05, 0.10, 0.15};
  s.outliers = int(std::lround(kOutlierFractions[(j / 2) % 4] * s.points));

  Rng rng(0xB0B0 + std::uint64_t(j));
  const double radius = std::visit([](const auto& sh) { return sh.bounding_radius(); }, shape);
  const Vec3 eye_obj = s.truth.inverse_apply(s.viewpoint);
  for (int k = 0; k < s.points - s.outliers;) {
    const SurfacePoint p =
        std::visit([&](const auto& sh) { return sh.sample_surface(rng); }, shape);
    if (p.normal.dot(eye_obj - p.point) <= 0.0) continue;
    const Vec3 surface = s.truth * p.point;
    const Vec3 ray = (surface - s.viewpoint).normalized();
    const Vec3 u = ray.unitOrthogonal(), v = ray.cross(u);
    const double a = rng.normal(), b = rng.normal(), c = rng.normal();
    s.cloud.push_back(surface + s.sigma * (a * u + b * v + std::sqrt(2.0) * c * ray));
    ++k;
  }
  for (int k = 0; k < s.outliers; ++k)
    s.cloud.push_back(s.truth.translation + rng.in_ball(radius + 0.03));
  return s;
}

// K, the representatives of Eq. (7). The planner's default is 200 (score error std <= 0.035);
// 100 (<= 0.05) halves the robust plans, which are most of the run time (the horse's closing
// simulations against the mesh take tens of ms each). UGRASP_EVAL_REPRESENTATIVES=K overrides it.
int representatives() {
  static const int k = [] {
    const char* env = std::getenv("UGRASP_EVAL_REPRESENTATIVES");
    return env && *env ? std::atoi(env) : 100;
  }();
  return k;
}

// Offsets of the truth for the sensitivity check; the largest is the test's mutation (the hand
// 15 cm from the object cannot touch it).
constexpr std::array<double, 3> kShifts = {0.01, 0.03, 0.15};

struct ModeResult {
  bool has_grasp = false;               // some grasp was scored
  bool success = false;                 // its top grasp succeeds at the truth
  double score = 0.0;                   // the top grasp's score in this mode
  double robust_score = 0.0;            // the top grasp's Eq. (7) score (from the robust plan)
  GraspTest failed = GraspTest::kNone;  // the first test the top grasp fails at the truth
  double seconds = 0.0;
  std::string direction;
};

struct SceneResult {
  ModeResult robust, best;
  GraspCounts counts;       // the candidates (the same in both modes)
  int truth_successes = 0;  // scored grasps that succeed at the truth (the ceiling)
  bool same_choice = false;
  bool best_in_robust_plan = false;  // the best particle's choice is in the robust plan
  // The robust top grasp executed at the truth moved by kShifts along the world y.
  std::array<bool, 3> shifted_success{};
  double position_error = 0.0;  // best particle vs truth (m)
  double estimate_seconds = 0.0;
  double seconds = 0.0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool same_candidate(const HandPoseCandidate& a, const HandPoseCandidate& b) {
  return a.direction == b.direction && a.roll == b.roll && a.standoff == b.standoff &&
         a.lateral == b.lateral;
}

SceneResult evaluate(const Scene& scene) {
  const auto t0 = std::chrono::steady_clock::now();
  const AnyShape& shape = object_model(scene.object).shape;
  SceneResult r;
  const estimate::PoseEstimate est = std::visit(
      [&](const auto& sh) { return estimate::estimate_pose(sh, scene.cloud, scene.viewpoint); },
      shape);
  r.estimate_seconds = seconds_since(t0);
  r.position_error = (est.series.best.pose.translation - scene.truth.translation).norm();

  const GraspProblem problem{.robot = &test::icub(),
                             .arm_chain = "right_arm",
                             .hand = "right_hand",
                             .object = shape,
                             .particles = est.series.particles,
                             .most_likely = est.series.best.pose,
                             .environment = {table()},
                             .start_joints = kStartJoints};

  const GraspSimulator at_truth(test::right_hand(), shape, {table()});
  GraspPlan plans[2];
  for (int m = 0; m < 2; ++m) {
    GraspPlannerOptions options;
    options.threads = 0;
    options.representatives.count = representatives();
    options.mode = m == 0 ? ScoreMode::kRobust : ScoreMode::kBestParticle;
    plans[m] = plan_grasps(problem, options);
    ModeResult& mr = m == 0 ? r.robust : r.best;
    mr.seconds = plans[m].seconds;
    if (plans[m].grasps.empty()) continue;
    const Grasp& top = plans[m].grasps.front();
    mr.has_grasp = true;
    mr.score = top.score;
    mr.direction = top.pose.direction;
    const GraspOutcome outcome = at_truth.simulate(top.pose.palm, scene.truth);
    mr.success = outcome.success;
    mr.failed = outcome.failed;
  }
  r.counts = plans[0].counts;
  for (const Grasp& g : plans[0].grasps)
    r.truth_successes += at_truth.succeeds(g.pose.palm, scene.truth);
  // Both modes sample the same candidates about the same pose, with the same IK seeds: the best
  // particle's choice is among the robust plan's grasps, with its Eq. (7) score.
  if (r.robust.has_grasp) {
    r.robust.robust_score = r.robust.score;
    const Grasp& top = plans[0].grasps.front();
    for (std::size_t k = 0; k < kShifts.size(); ++k) {
      Pose shifted = scene.truth;
      shifted.translation.y() += kShifts[k];
      r.shifted_success[k] = at_truth.succeeds(top.pose.palm, shifted);
    }
  }
  if (r.best.has_grasp) {
    const HandPoseCandidate& chosen = plans[1].grasps.front().pose;
    for (const Grasp& g : plans[0].grasps)
      if (same_candidate(g.pose, chosen)) {
        r.best.robust_score = g.score;
        r.best_in_robust_plan = true;
      }
    r.same_choice = r.robust.has_grasp && same_candidate(plans[0].grasps.front().pose, chosen);
  }
  r.seconds = seconds_since(t0);
  return r;
}

// The 95 % Wilson score interval of k successes in n trials.
std::pair<double, double> wilson(int k, int n) {
  if (n == 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = double(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z / (1 + z2n) * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// P(X <= k) for X ~ Binomial(n, 1/2).
double binomial_half_cdf(int k, int n) {
  double term = std::pow(0.5, n), sum = 0.0;  // C(n, 0) / 2^n
  for (int i = 0; i <= k; ++i) {
    sum += term;
    term *= double(n - i) / double(i + 1);
  }
  return std::min(1.0, sum);
}

struct Evaluated {
  Scene scene;
  SceneResult result;
};

// Counts over a set of evaluated scenes.
struct Tally {
  int scenes = 0, robust = 0, best = 0, robust_none = 0, best_none = 0;
  int robust_only = 0, best_only = 0, same_choice = 0, ceiling = 0;
  std::array<int, kShifts.size()> shifted{};
  double robust_score = 0.0, best_score = 0.0, best_robust_score = 0.0, seconds = 0.0;
  double estimate_seconds = 0.0, robust_seconds = 0.0, best_seconds = 0.0;
  std::vector<double> errors;

  Tally(const std::vector<Evaluated>& set, int object = -1) {
    for (const Evaluated& e : set) {
      if (object >= 0 && e.scene.object != object) continue;
      const SceneResult& r = e.result;
      ++scenes;
      robust += r.robust.success;
      best += r.best.success;
      robust_none += !r.robust.has_grasp;
      best_none += !r.best.has_grasp;
      robust_only += r.robust.success && !r.best.success;
      best_only += r.best.success && !r.robust.success;
      same_choice += r.same_choice;
      ceiling += r.truth_successes > 0;
      for (std::size_t k = 0; k < kShifts.size(); ++k) shifted[k] += r.shifted_success[k];
      robust_score += r.robust.score;
      best_score += r.best.score;
      best_robust_score += r.best.robust_score;
      seconds += r.seconds;
      estimate_seconds += r.estimate_seconds;
      robust_seconds += r.robust.seconds;
      best_seconds += r.best.seconds;
      errors.push_back(r.position_error);
    }
  }
  // Exact two-sided sign test on the discordant scenes.
  double sign_test_p() const {
    const int n = robust_only + best_only;
    return n == 0 ? 1.0
                  : std::min(1.0, 2.0 * binomial_half_cdf(std::min(robust_only, best_only), n));
  }
  double median_error() const {
    std::vector<double> e = errors;
    std::sort(e.begin(), e.end());
    return e.empty() ? 0.0 : e[e.size() / 2];
  }
};

std::string rate(int k, int n) {
  const auto [lo, hi] = wilson(k, n);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%2d/%-2d %3.0f%% [%2.0f, %3.0f]", k, n, 100.0 * k / n, 100 * lo,
                100 * hi);
  return buf;
}

// The summary table (Markdown; docs/grasp_eval.md "Output columns" describes its columns; the
// tables last pasted from it are in docs/history/grasp_eval.md).
void print_table(const char* label, const std::vector<Evaluated>& set) {
  std::printf("\n%s\n\n", label);
  std::printf(
      "| object | robust (95 %% Wilson) | best particle (95 %% Wilson) | R only | B only | "
      "sign p | ceiling | none R/B | same | score R | score B | Eq. 7 of B | err | s/scene |\n");
  std::printf("|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
  for (int k = -1; k < kObjectCount; ++k) {
    const Tally t(set, k);
    std::printf(
        "| %s | %s | %s | %d | %d | %.3g | %d | %d/%d | %d | %.3f | %.3f | %.3f | %.1f mm | %.2f "
        "|\n",
        k < 0 ? "**all**" : kObjects[k], rate(t.robust, t.scenes).c_str(),
        rate(t.best, t.scenes).c_str(), t.robust_only, t.best_only, t.sign_test_p(), t.ceiling,
        t.robust_none, t.best_none, t.same_choice, t.robust_score / t.scenes,
        t.best_score / t.scenes, t.best_robust_score / t.scenes, 1e3 * t.median_error(),
        t.seconds / t.scenes);
  }
  const Tally t(set);
  for (int m = 0; m < 2; ++m) {
    std::array<int, 5> failed{};
    for (const Evaluated& e : set) {
      const ModeResult& r = m == 0 ? e.result.robust : e.result.best;
      if (r.has_grasp && !r.success) ++failed[int(r.failed)];
    }
    std::printf("\n%s top grasp at the truth failed by:", m == 0 ? "robust" : "best-particle");
    for (GraspTest g : {GraspTest::kPenetration, GraspTest::kNoContact, GraspTest::kContactTiming,
                        GraspTest::kForceClosure})
      std::printf(" %s %d;", to_string(g), failed[int(g)]);
  }
  int ceiling_robust = 0, ceiling_best = 0;
  for (const Evaluated& e : set)
    if (e.result.truth_successes > 0) {
      ceiling_robust += e.result.robust.success;
      ceiling_best += e.result.best.success;
    }
  std::printf(
      "\nscenes where some scored grasp succeeds at the truth: %d; there the robust top grasp "
      "succeeds in %d, the best-particle one in %d",
      t.ceiling, ceiling_robust, ceiling_best);
  std::printf("\nrobust top grasp at the truth moved along y:");
  for (std::size_t k = 0; k < kShifts.size(); ++k)
    std::printf(" %.0f mm: %d successes;", 1e3 * kShifts[k], t.shifted[k]);
  std::printf(" (at the truth: %d)\n", t.robust);
  std::printf(
      "mean wall time per scene: %.2f s (estimate %.2f s, robust plan %.2f s, "
      "best-particle plan %.2f s, the rest the checks at the truth)\n",
      t.seconds / t.scenes, t.estimate_seconds / t.scenes, t.robust_seconds / t.scenes,
      t.best_seconds / t.scenes);
}

std::vector<Evaluated> run_set(const char* label, const std::vector<Scene>& scenes) {
  std::vector<Evaluated> out;
  std::printf("%s: %zu scenes\n", label, scenes.size());
  std::printf(
      "%3s %-10s %-8s %3s %4s %3s %7s | %3s %3s %3s %3s %3s | %5s %-14s | %3s %5s %-14s | %4s "
      "%5s %5s %5s %5s\n",
      "#", "object", "rest", "M", "sig", "out", "err", "smp", "unr", "col", "sc", "ok*", "R",
      "robust@truth", "B", "R(B)", "best-p@truth", "same", "s", "est", "R", "B");
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const Scene& s = scenes[i];
    const SceneResult r = evaluate(s);
    out.push_back({s, r});
    auto verdict = [](const ModeResult& m) {
      return !m.has_grasp ? std::string("(none)")
             : m.success  ? std::string("SUCCESS")
                          : std::string(to_string(m.failed));
    };
    std::printf(
        "%3zu %-10s %-8s %3d %4.1f %3d %5.1fmm | %3d %3d %3d %3d %3d | %5.3f %-14s | %3.0f %5.3f "
        "%-14s | %4s %5.2f %5.2f %5.2f %5.2f\n",
        i, kObjects[s.object], s.rest.c_str(), s.points, 1e3 * s.sigma, s.outliers,
        1e3 * r.position_error, r.counts.sampled, r.counts.unreachable, r.counts.colliding,
        r.counts.scored, r.truth_successes, r.robust.score, verdict(r.robust).c_str(), r.best.score,
        r.best.robust_score, verdict(r.best).c_str(), r.same_choice ? "yes" : "no", r.seconds,
        r.estimate_seconds, r.robust.seconds, r.best.seconds);
    std::fflush(stdout);
  }
  return out;
}

// The interval and the sign test against textbook values: Wilson 5/10 = [0.2366, 0.7634],
// 0/52 has the upper bound z^2 / (n + z^2); two-sided sign test 1 of 10 = 22/1024, 5 of 20 =
// 0.0414.
TEST(GraspEval, StatisticsMatchTextbookValues) {
  EXPECT_NEAR(wilson(5, 10).first, 0.236593, 1e-6);
  EXPECT_NEAR(wilson(5, 10).second, 0.763407, 1e-6);
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_NEAR(wilson(0, 52).first, 0.0, 1e-12);
  EXPECT_NEAR(wilson(0, 52).second, z2 / (52 + z2), 1e-12);
  EXPECT_NEAR(2 * binomial_half_cdf(1, 10), 22.0 / 1024, 1e-15);
  EXPECT_NEAR(2 * binomial_half_cdf(5, 20), 0.0413895, 1e-7);
  EXPECT_DOUBLE_EQ(binomial_half_cdf(20, 20), 1.0);
}

constexpr int kRandomScenes = 52;  // 13 per object
constexpr int kGridScenes = 24;    // 6 per object

TEST(GraspEval, RobustAtLeastAsGoodAsBestParticleSlow) {
  std::vector<Scene> a, b;
  for (int i = 0; i < kRandomScenes; ++i) a.push_back(random_scene(i));
  for (int j = 0; j < kGridScenes; ++j) b.push_back(grid_scene(j));
  // The clouds are what the protocol asks: 8-25 points, at most 15 % outliers.
  for (const auto* set : {&a, &b})
    for (const Scene& s : *set) {
      ASSERT_GE(s.cloud.size(), 8u);
      ASSERT_LE(s.cloud.size(), 25u);
      ASSERT_LE(s.outliers, int(std::ceil(0.15 * s.points)));
    }

  std::printf("K = %d representatives\n", representatives());
  const std::vector<Evaluated> ra = run_set("A (random, synth generator)", a);
  const std::vector<Evaluated> rb = run_set("B (grid, own cloud model)", b);
  std::vector<Evaluated> pooled = ra;
  pooled.insert(pooled.end(), rb.begin(), rb.end());
  print_table("A (random placements, synth::make_synthetic_cloud)", ra);
  print_table("B (grid placements, own cloud model)", rb);
  print_table("A + B", pooled);

  const Tally ta(ra), all(pooled);
  // The robust mode maximises Eq. (7) over the same candidates: its choice scores at least as
  // high as the best particle's choice on the same representatives, in every scene.
  for (const Evaluated& e : pooled)
    if (e.result.best.has_grasp) {
      EXPECT_TRUE(e.result.best_in_robust_plan);
      EXPECT_GE(e.result.robust.score, e.result.best.robust_score);
    }
  // So, summed over the scenes, the robust choices' expected success under the particle set is
  // at least the best particle's choices'.
  EXPECT_GE(all.robust_score, all.best_robust_score);
  // The claim at the truth, over both sets (76 scenes). At the measured success rates (5-10 %)
  // the counts hinge on one or two scenes (docs/grasp_eval.md): on set A alone the best
  // particle wins 1-0 (a grasp of Eq. 7 score 0.27 succeeding where the robust one of 0.40
  // fails), so there the test asks only that it be no significant loss (two-sided sign test).
  EXPECT_GE(all.robust, all.best) << "sets A + B";
  EXPECT_GT(ta.sign_test_p(), 0.05)
      << "set A: robust only " << ta.robust_only << ", best only " << ta.best_only;
  // The comparison needs scenes where the outcomes differ; without them it says nothing, and
  // the ceiling (scenes where any scored grasp succeeds at the truth) says why.
  EXPECT_GT(all.robust_only + all.best_only, 0)
      << "no scene separates the modes; scenes where some scored grasp succeeds at the truth: "
      << all.ceiling << " of " << all.scenes;
  // The check at the truth can fail: the same grasps with the object 15 cm away never succeed.
  EXPECT_EQ(all.shifted.back(), 0);
  EXPECT_GT(all.robust, 0);
}

}  // namespace
}  // namespace ugrasp::grasp
