// Seeded evaluation scenes (include/ugrasp/eval/scenes.hpp).
#include "ugrasp/eval/scenes.hpp"

#include <algorithm>
#include <utility>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/grasp/hand_poses.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::eval {

std::vector<EvalObject> load_eval_objects(const std::string& objects_dir,
                                          const std::vector<std::string>& names) {
  if (names.empty()) throw InputError("--objects", "no object given");
  std::vector<EvalObject> out;
  for (const std::string& name : names) {
    const auto& known = known_objects();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("--objects", "unknown object '" + name + "' (known: " + list + ")");
    }
    for (const EvalObject& o : out)
      if (o.name == name) throw InputError("--objects", "'" + name + "' given twice");
    io::ObjectModel model = io::load_object_file(objects_dir + "/" + name + ".yaml");
    out.push_back({name, std::move(model.shape), std::move(model.texture)});
  }
  return out;
}

void validate(const SceneOptions& o) {
  const auto& c = o.clouds;
  const auto& w = o.workspace;
  if (!(c.points_min >= 3 && c.points_min <= c.points_max && c.points_max <= 10000))
    throw InputError("options", "clouds.points_min/points_max: need 3 <= min <= max <= 10000");
  if (!(c.sigma_min >= 0.0 && c.sigma_min <= c.sigma_max && c.sigma_max <= 0.05))
    throw InputError("options", "clouds.sigma_min/sigma_max: need 0 <= min <= max <= 0.05 m");
  if (!(c.outlier_max >= 0.0 && c.outlier_max <= 0.5))
    throw InputError("options", "clouds.outlier_max: must be in [0, 0.5]");
  if (!(w.eye_jitter >= 0.0 && w.eye_jitter <= 0.05))
    throw InputError("options", "workspace.eye_jitter: must be in [0, 0.05] m");
  if (!(w.x_min <= w.x_max && w.y_min <= w.y_max))
    throw InputError("options", "workspace.x_min/x_max/y_min/y_max: need min <= max");
}

Pose resting_pose(const AnyShape& shape, const Vec3& down, double yaw, double x, double y,
                  double table_top) {
  const Quat q =
      Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) * Quat::FromTwoVectors(down, -Vec3::UnitZ());
  return Pose(q, Vec3(x, y, table_top + grasp::support(shape, down)));
}

RestingSide resting_side(const std::string& name, std::uint64_t pick) {
  static const char* const kFace[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  pick %= 6;
  if (name == "box") {
    Vec3 d = Vec3::Zero();
    d[int(pick / 2)] = pick % 2 ? -1.0 : 1.0;
    return {d, std::string(kFace[pick]) + " face"};
  }
  if (name == "glue_stick") {
    if (pick % 2 == 0) return {Vec3::UnitX(), "side"};
    if (pick % 4 == 1) return {Vec3::UnitZ(), "+z cap"};
    return {-Vec3::UnitZ(), "-z cap"};
  }
  return {-Vec3::UnitZ(), name == "horse" ? "hooves" : "any"};
}

Scene make_scene(const std::vector<EvalObject>& objects, std::uint64_t seed, int index,
                 const SceneOptions& options) {
  if (objects.empty()) throw InputError("--objects", "no object given");
  if (index < 0) throw InputError("index", "must be >= 0");
  validate(options);
  const Workspace& w = options.workspace;
  const CloudRanges& c = options.clouds;
  Rng rng = Rng(seed).stream(std::uint64_t(index));
  Scene s;
  s.seed = seed;
  s.index = index;
  s.object = index % int(objects.size());
  const EvalObject& obj = objects[std::size_t(s.object)];
  // The draw order is part of the format: changing it changes every scene.
  const double x = rng.uniform(w.x_min, w.x_max), y = rng.uniform(w.y_min, w.y_max);
  const double yaw = rng.uniform(0.0, 2.0 * kPi);
  const RestingSide side = resting_side(obj.name, rng.below(6));
  s.rest = side.name;
  s.truth = resting_pose(obj.shape, side.down, yaw, x, y, w.table_top());
  if (obj.name == "ball") s.truth.rotation = rng.rotation();
  const double j = w.eye_jitter;
  s.viewpoint = w.left_eye + Vec3(rng.uniform(-j, j), rng.uniform(-j, j), rng.uniform(-j, j));
  synth::SynthOptions o;
  o.points = std::size_t(c.points_min) + rng.below(std::uint64_t(c.points_max - c.points_min + 1));
  o.sigma = rng.uniform(c.sigma_min, c.sigma_max);
  o.outlier_fraction = rng.uniform(0.0, c.outlier_max);
  o.seed = rng.next_u64();
  const synth::SyntheticCloud cloud = std::visit(
      [&](const auto& sh) { return synth::make_synthetic_cloud(sh, s.truth, s.viewpoint, o); },
      obj.shape);
  s.cloud = cloud.points;
  s.points = int(o.points);
  s.sigma = o.sigma;
  s.outlier_fraction = o.outlier_fraction;
  s.outliers = int(cloud.outlier_indices.size());
  return s;
}

}  // namespace ugrasp::eval
