// particles.json (ugrasp.particles/1) and the PLY frames picture.
#include "ugrasp/estimate/particles_file.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace ugrasp::estimate {
namespace {

// ordered_json keeps the keys in the order written ("format" first).
using json = nlohmann::ordered_json;

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json quat(const Quat& q) { return json::array({q.w(), q.x(), q.y(), q.z()}); }

json pose(const Pose& p) {
  return {{"position", vec(p.translation)}, {"orientation", quat(p.rotation)}};
}

json matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

// Axes as a list of unit vectors (the columns of `axes`).
json axes_list(const Mat3& axes) {
  json out = json::array();
  for (int k = 0; k < 3; ++k) out.push_back(vec(axes.col(k)));
  return out;
}

const char* fold_name(RotationFold f) {
  switch (f) {
    case RotationFold::kNone:
      return "none";
    case RotationFold::kAxis:
      return "axis";
    case RotationFold::kIsotropic:
      return "isotropic";
  }
  return "none";
}

json radius(const BallRadius& r) {
  return {{"translation", r.translation}, {"rotation", r.rotation}};
}

// A double as nlohmann::json writes it: the shortest text that reads back to the same value
// (std::to_chars), with ".0" on integral values, and null for NaN and infinities.
void append_number(std::string& out, double x) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  const std::string_view text(buf, static_cast<std::size_t>(res.ptr - buf));
  out += text;
  if (text.find_first_of(".e") == std::string_view::npos) out += ".0";
}

// One particle, the same object json(...).dump() would give:
// {"position":[x,y,z],"orientation":[w,x,y,z],"weight":w,"log_likelihood":l,"cluster":c}.
void append_particle(std::string& out, const Particle& p, long long cluster) {
  const auto list = [&](std::initializer_list<double> values) {
    out += '[';
    bool first = true;
    for (double v : values) {
      if (!first) out += ',';
      first = false;
      append_number(out, v);
    }
    out += ']';
  };
  const Vec3& t = p.pose.translation;
  const Quat& q = p.pose.rotation;
  out += "{\"position\":";
  list({t.x(), t.y(), t.z()});
  out += ",\"orientation\":";
  list({q.w(), q.x(), q.y(), q.z()});
  out += ",\"weight\":";
  append_number(out, p.weight);
  out += ",\"log_likelihood\":";
  append_number(out, p.log_likelihood);
  out += ",\"cluster\":";
  out += std::to_string(cluster);
  out += '}';
}

}  // namespace

std::string particles_json(const PoseEstimate& est, const ParticlesFileContext& ctx) {
  const ScalingSeriesResult& sr = est.series;
  const ParticleAnalysis& an = est.analysis;
  const EstimateOptions& o = ctx.options;
  json j;
  j["format"] = "ugrasp.particles/1";

  json par;
  par["shape"] = ctx.shape;
  par["shape_description"] = ctx.shape_description;
  par["cloud"] = ctx.cloud;
  par["viewpoint"] = vec(ctx.viewpoint);
  par["viewpoint_source"] = ctx.viewpoint_source;
  if (o.likelihood.noise.covariance)
    par["covariance"] = matrix(*o.likelihood.noise.covariance);
  else
    par["sigma"] = o.likelihood.noise.sigma;
  par["ray_stretch"] = o.likelihood.noise.ray_stretch;
  par["keep_fraction"] = o.likelihood.keep_fraction;
  par["unexplained_distance"] = o.likelihood.unexplained_distance;
  const ScalingSeriesParams& sp = o.series;
  par["iterations"] = sp.iterations;
  par["per_neighborhood"] = sp.per_neighborhood;
  par["initial_radius"] = {{"translation", sp.initial_translation_radius},
                           {"rotation", sp.initial_rotation_radius}};
  par["final_radius_target"] = {{"translation", sp.final_translation_radius},
                                {"rotation", sp.final_rotation_radius}};
  par["zoom"] = sp.zoom;
  par["max_redraws"] = sp.max_redraws;
  par["hold_zoom_ess_fraction"] = sp.hold_zoom_ess_fraction;
  par["max_particles"] = sp.max_particles;
  par["capped_draws_per_survivor"] = sp.capped_draws_per_survivor;
  par["max_final_particles"] = sp.max_final_particles;
  par["fold_continuous_symmetry"] = sp.fold_continuous_symmetry;
  par["seed"] = sp.seed;
  par["threads"] = sp.threads;
  if (sp.initial_centre) par["initial_centre"] = pose(*sp.initial_centre);
  const AnalysisParams& ap = o.analysis;
  par["analysis"] = {{"link_radius", ap.link_radius},
                     {"min_cluster_weight", ap.min_cluster_weight},
                     {"negligible_weight", ap.negligible_weight},
                     {"symmetry_axis_tolerance", ap.symmetry_axis_tolerance},
                     {"max_position_std", ap.readiness.max_position_std},
                     {"max_second_orientation_std", ap.readiness.max_second_orientation_std}};
  j["parameters"] = par;
  j["units"] = {{"length", "m"}, {"angle", "rad"}, {"orientation", "quaternion [w, x, y, z]"}};
  j["input"] = {{"points", est.points}, {"kept_points", est.kept_points}};

  // The particles are written below straight from sr.particles (one line each): building 18 000
  // json objects and dumping them took ~0.1 s of a 0.6 s horse run of `ugrasp estimate`.
  j["particles"] = json::array();

  json best = pose(sr.best.pose);
  best["weight"] = sr.best.weight;
  best["log_likelihood"] = sr.best.log_likelihood;
  j["best"] = best;

  json mean = pose(an.mean);
  mean["covariance"] = matrix(an.covariance);
  mean["covariance_order"] = {"x", "y", "z", "rx", "ry", "rz"};
  mean["covariance_frame"] =
      "world; rotation part = rotation vector w with R = exp([w]x) R_mean (fixed axes, REP-103)";
  j["mean"] = mean;

  json clusters = json::array();
  for (const ParticleCluster& c : an.clusters) {
    json e = {{"size", c.size}, {"weight", c.weight}, {"mean", pose(c.mean)}, {"kept", c.kept}};
    e["symmetry_element"] = c.symmetry_element;
    e["symmetry_residual"] = c.symmetry_residual;
    clusters.push_back(std::move(e));
  }
  j["clusters"] = std::move(clusters);
  j["symmetric_clusters"] = an.symmetric;
  j["kept_weight"] = an.kept_weight;

  const PoseSpread& s = an.spread;
  j["spread"] = {
      {"position", {{"std", vec(s.position_std)}, {"axes", axes_list(s.position_axes)}}},
      {"orientation",
       {{"std", vec(s.orientation_std)},
        {"axes", axes_list(s.orientation_axes)},
        {"discarded", json::array({s.orientation_discarded[0], s.orientation_discarded[1],
                                   s.orientation_discarded[2]})}}}};

  const Readiness& rd = an.readiness;
  j["ready_to_grasp"] = rd.ready;
  j["readiness"] = {{"ready", rd.ready},
                    {"reason", rd.reason},
                    {"position_std", rd.position_std},
                    {"first_orientation_std", rd.first_orientation_std},
                    {"second_orientation_std", rd.second_orientation_std}};

  json trace = json::array();
  for (const IterationTrace& t : sr.trace) {
    trace.push_back({{"iteration", t.iteration},
                     {"cover_radius", radius(t.cover_radius)},
                     {"radius", radius(t.radius)},
                     {"temperature", t.temperature},
                     {"centres", t.centres},
                     {"particles", t.particles},
                     {"survivors", t.survivors},
                     {"effective_sample_size", t.effective_sample_size},
                     {"capped", t.capped},
                     {"held", t.held},
                     {"survivors_limited", t.survivors_limited},
                     {"seconds", t.seconds}});
  }
  j["timing"] = {{"estimate_seconds", sr.seconds},
                 {"analysis_seconds", est.analysis_seconds},
                 {"total_seconds", ctx.total_seconds},
                 {"potential_evaluations", sr.potential_evaluations},
                 {"iterations", std::move(trace)}};
  j["final_radius"] = radius(sr.final_radius);
  j["rotation_fold"] = fold_name(sr.fold);
  j["support_balls"] = sr.support_centres.size();
  j["cap_hit"] = sr.cap_hit;
  j["zoom_holds"] = sr.zoom_holds;
  // One line per particle and per iteration, the rest indented: readable, and a few MB at most.
  std::string out = "{\n";
  bool first = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!first) out += ",\n";
    first = false;
    out += " ";
    out += json(it.key()).dump();
    out += ": ";
    if (it.key() == "particles") {
      out += "[";
      for (std::size_t i = 0; i < sr.particles.size(); ++i) {
        out += i ? ",\n  " : "\n  ";
        append_particle(out, sr.particles[i], i < an.cluster_of.size() ? an.cluster_of[i] : -1);
      }
      out += "\n ]";
    } else {
      std::string v = it->dump(1);
      std::string indented;
      for (char c : v) {
        indented += c;
        if (c == '\n') indented += ' ';
      }
      out += indented;
    }
  }
  out += "\n}\n";
  return out;
}

std::string particle_frames_ply(const std::vector<Particle>& particles,
                                const FramesPlyOptions& options) {
  static_assert(std::endian::native == std::endian::little, "binary PLY is written raw");
  std::size_t n = particles.size();
  if (options.max_particles > 0) n = std::min(n, options.max_particles);
  // The heaviest first (the input is usually sorted already; sort indices to be sure).
  std::vector<std::size_t> order(particles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return particles[a].weight > particles[b].weight;
  });
  double w_max = 0.0;
  for (const Particle& p : particles) w_max = std::max(w_max, p.weight);
  const double log_floor = std::log(1e-6);

  const std::size_t vertices = 9 * n, faces = 3 * n;
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment ugrasp particle frames: x, y, z "
      "axes as thin triangles; colour = weight (red low, blue high, log scale)\n";
  out += "element vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\n";
  out += "end_header\n";

  auto put = [&out](const void* data, std::size_t size) {
    out.append(static_cast<const char*>(data), size);
  };
  const double len = options.axis_length, width = options.axis_width * options.axis_length;
  for (std::size_t k = 0; k < n; ++k) {
    const Particle& p = particles[order[k]];
    double t = 1.0;
    if (w_max > 0.0)
      t = p.weight > 0.0
              ? std::clamp((std::log(p.weight / w_max) - log_floor) / -log_floor, 0.0, 1.0)
              : 0.0;
    const std::uint8_t rgb[3] = {static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - t))), 0,
                                 static_cast<std::uint8_t>(std::lround(255.0 * t))};
    const Mat3 r = p.pose.matrix();
    const Vec3& o = p.pose.translation;
    for (int axis = 0; axis < 3; ++axis) {
      const Vec3 tip = o + len * r.col(axis);
      const Vec3 side = o + width * r.col((axis + 1) % 3);
      for (const Vec3* v : {&o, &tip, &side}) {
        const float xyz[3] = {static_cast<float>(v->x()), static_cast<float>(v->y()),
                              static_cast<float>(v->z())};
        put(xyz, sizeof xyz);
        put(rgb, sizeof rgb);
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      const std::uint8_t count = 3;
      put(&count, 1);
      const std::int32_t base =
          static_cast<std::int32_t>(9 * k + 3 * static_cast<std::size_t>(axis));
      const std::int32_t idx[3] = {base, base + 1, base + 2};
      put(idx, sizeof idx);
    }
  }
  return out;
}

}  // namespace ugrasp::estimate
