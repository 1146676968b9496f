// One evaluation scene end to end (include/ugrasp/eval/evaluate.hpp).
#include "ugrasp/eval/evaluate.hpp"

#include <cmath>

#include "ugrasp/core/error.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/eval/icp.hpp"
#include "ugrasp/eval/stereo_scene.hpp"
#include "ugrasp/grasp/grasp_planner.hpp"
#include "ugrasp/shape/symmetry.hpp"

namespace ugrasp::eval {

void validate(const EvalOptions& o) {
  if (!(o.representatives >= 1 && o.representatives <= 100000))
    throw InputError("--representatives", "must be in [1, 100000]");
  if (!(o.coverage_translation > 0.0 && std::isfinite(o.coverage_translation)))
    throw InputError("options", "coverage_translation: must be > 0");
  if (!(o.coverage_rotation > 0.0 && std::isfinite(o.coverage_rotation)))
    throw InputError("options", "coverage_rotation: must be > 0");
  validate(o.icp);
}

Scene make_eval_scene(const EvalContext& ctx, std::uint64_t seed, int index,
                      const EvalOptions& options) {
  if (!options.stereo) return make_scene(ctx.objects, seed, index, ctx.scenes);
  if (!ctx.robot) throw InputError("context", "robot: not set");
  StereoSceneOptions so;
  so.threads = options.threads;
  return make_stereo_scene(ctx.objects, *ctx.robot, seed, index, ctx.scenes, so);
}

SceneRow evaluate_scene(const EvalContext& ctx, const Scene& scene, const EvalOptions& options) {
  validate(options);
  if (!ctx.robot) throw InputError("context", "robot: not set");
  if (scene.object < 0 || scene.object >= int(ctx.objects.size()))
    throw InputError("scene", "object index out of range");
  const EvalObject& obj = ctx.objects[std::size_t(scene.object)];
  SceneRow row;
  row.index = scene.index;
  row.object = obj.name;
  row.rest = scene.rest;
  row.points = scene.points;
  row.outliers = scene.outliers;
  row.sigma = scene.sigma;
  row.outlier_fraction = scene.outlier_fraction;
  row.cloud_median_distance = scene.cloud_median_distance;
  row.cloud_seconds = scene.cloud_seconds;
  for (MethodOutcome& m : row.methods) m.failed = grasp::to_string(grasp::GraspTest::kNone);
  if (scene.stereo && int(scene.cloud.size()) < kMinStereoPoints) {
    row.too_few_points = true;  // recorded, not an error: the chain found too little
    return row;
  }

  // 1. The pose distribution (defaults; the thread count does not change it).
  double t0 = estimate::monotonic_seconds();
  estimate::EstimateOptions eo;
  eo.series.threads = options.threads;
  const estimate::PoseEstimate est = std::visit(
      [&](const auto& sh) { return estimate::estimate_pose(sh, scene.cloud, scene.viewpoint, eo); },
      obj.shape);
  row.estimate_seconds = estimate::monotonic_seconds() - t0;
  const Symmetry& sym =
      std::visit([](const auto& sh) -> const Symmetry& { return sh.symmetry(); }, obj.shape);
  const Pose& best = est.series.best.pose;
  row.particles = int(est.series.particles.size());
  row.translation_error = (best.translation - scene.truth.translation).norm();
  row.rotation_error = rotation_error_modulo_symmetry(best.rotation, scene.truth.rotation, sym);
  for (const estimate::Particle& p : est.series.particles)
    if ((p.pose.translation - scene.truth.translation).norm() <= options.coverage_translation &&
        rotation_error_modulo_symmetry(p.pose.rotation, scene.truth.rotation, sym) <=
            options.coverage_rotation) {
      row.covered = true;
      break;
    }

  // 2. The ICP baseline's single estimate from the same cloud (§5.2).
  t0 = estimate::monotonic_seconds();
  const IcpResult icp = icp_pose(obj.shape, scene.cloud, options.icp);
  row.icp_seconds = estimate::monotonic_seconds() - t0;
  row.icp_iterations = icp.iterations;
  row.icp_translation_error = (icp.pose.translation - scene.truth.translation).norm();
  row.icp_rotation_error =
      rotation_error_modulo_symmetry(icp.pose.rotation, scene.truth.rotation, sym);

  // 3. Each method's plan, its top grasp executed at the truth. Robust and best-particle share
  // the problem (so the candidates); ICP's is the same with its pose as the only particle.
  const grasp::GraspProblem problem{.robot = ctx.robot,
                                    .arm_chain = ctx.arm_chain,
                                    .hand = ctx.hand,
                                    .object = obj.shape,
                                    .particles = est.series.particles,
                                    .most_likely = best,
                                    .environment = {ctx.scenes.workspace.table},
                                    .start_joints = ctx.scenes.workspace.start_joints};
  grasp::GraspProblem icp_problem = problem;
  icp_problem.particles = {estimate::Particle{.pose = icp.pose, .weight = 1.0}};
  icp_problem.most_likely = icp.pose;
  const grasp::GraspSimulator at_truth(ctx.robot->hand(ctx.hand), obj.shape,
                                       {ctx.scenes.workspace.table});
  for (int m = 0; m < kMethodCount; ++m) {
    grasp::GraspPlannerOptions po;
    po.threads = options.threads;
    po.representatives.count = options.representatives;
    po.mode = m == kRobust ? grasp::ScoreMode::kRobust : grasp::ScoreMode::kBestParticle;
    const grasp::GraspPlan plan = grasp::plan_grasps(m == kIcp ? icp_problem : problem, po);
    MethodOutcome& out = row.methods[std::size_t(m)];
    out.plan_seconds = plan.seconds;
    out.failed = grasp::to_string(grasp::GraspTest::kNone);
    if (m == kRobust) row.scored = plan.counts.scored;
    if (plan.grasps.empty()) continue;
    const grasp::Grasp& top = plan.grasps.front();
    out.has_grasp = true;
    out.score = top.score;
    out.direction = top.pose.direction;
    t0 = estimate::monotonic_seconds();
    const grasp::GraspOutcome outcome = at_truth.simulate(top.pose.palm, scene.truth);
    row.check_seconds += estimate::monotonic_seconds() - t0;
    out.success = outcome.success;
    out.failed = grasp::to_string(outcome.failed);
  }
  return row;
}

}  // namespace ugrasp::eval
