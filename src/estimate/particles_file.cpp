// particles.json (ugrasp.particles/1): the writer and its strict reader; the PLY frames picture.
#include "ugrasp/estimate/particles_file.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "ugrasp/core/error.hpp"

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
  par["outlier_model"] =
      o.likelihood.outlier_model == OutlierModel::kMixture ? "mixture" : "trimmed";
  par["keep_fraction"] = o.likelihood.keep_fraction;
  par["outlier_fraction"] = o.likelihood.outlier_fraction;
  par["outlier_radius"] = o.likelihood.outlier_radius;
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
  par["time_limit"] = sp.time_limit;
  if (sp.initial_centre) par["initial_centre"] = pose(*sp.initial_centre);
  const AnalysisParams& ap = o.analysis;
  par["analysis"] = {{"link_radius", ap.link_radius},
                     {"min_cluster_weight", ap.min_cluster_weight},
                     {"summary_weight", ap.summary_weight},
                     {"max_summary_modes", ap.max_summary_modes},
                     {"negligible_weight", ap.negligible_weight},
                     {"symmetry_axis_tolerance", ap.symmetry_axis_tolerance},
                     {"max_position_std", ap.readiness.max_position_std},
                     {"max_second_orientation_std", ap.readiness.max_second_orientation_std}};
  par["min_effective_particles"] = sp.min_effective_particles;
  par["max_points"] = o.thinning.max_points;
  json boxes = json::array();
  for (const PriorBox& b : o.scene.boxes)
    boxes.push_back({{"name", b.name},
                     {"position", vec(b.pose.translation)},
                     {"orientation", quat(b.pose.rotation)},
                     {"size", vec(b.size)}});
  par["scene"] = {{"boxes", std::move(boxes)},
                  {"surface_sigmas", o.scene.surface_sigmas},
                  {"penetration_tolerance", o.scene.penetration_tolerance},
                  {"surface_samples", o.scene.surface_samples}};
  par["fit"] = {{"enabled", o.fit.enabled},
                {"level", o.fit.level},
                {"dof_per_point", o.fit.dof_per_point},
                {"extent_sigmas", o.fit.extent_sigmas}};
  j["parameters"] = par;
  j["units"] = {{"length", "m"}, {"angle", "rad"}, {"orientation", "quaternion [w, x, y, z]"}};
  j["input"] = {{"points", est.points},
                {"kept_points", est.kept_points},
                {"input_points", est.input_points},
                {"scene_points_removed", est.scene_points_removed},
                {"thinned", est.thinned},
                {"outlier_fraction_estimate", est.outlier_fraction_estimate}};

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
  // The clusters a person reads: the heaviest holding 99 % of the weight (at most 10), the rest
  // summed (ModeSummary, docs/estimate.md "Particle-set analysis", "Mode summary").
  json modes = json::array();
  for (const SummaryMode& m : an.summary.modes) {
    json e = {{"cluster", m.cluster},
              {"size", m.size},
              {"weight", m.weight},
              {"mean", pose(m.mean)},
              {"kept", m.kept}};
    e["position_std"] = vec(m.position_std);
    e["orientation_std"] = vec(m.orientation_std);
    modes.push_back(std::move(e));
  }
  j["modes"] = {{"summary_weight", o.analysis.summary_weight},
                {"listed", std::move(modes)},
                {"rest",
                 {{"clusters", an.summary.rest_clusters},
                  {"particles", an.summary.rest_particles},
                  {"weight", an.summary.rest_weight}}}};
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
  const FitVerdict& fv = est.fit;
  j["fit"] = {{"consistent", fv.consistent}, {"statistic", fv.statistic},   {"dof", fv.dof},
              {"threshold", fv.threshold},   {"level", fv.level},           {"p_value", fv.p_value},
              {"extent", fv.extent},         {"max_extent", fv.max_extent}, {"reason", fv.reason}};

  json trace = json::array();
  for (const IterationTrace& t : sr.trace) {
    trace.push_back({{"iteration", t.iteration},
                     {"cover_radius", radius(t.cover_radius)},
                     {"radius", radius(t.radius)},
                     {"temperature", t.temperature},
                     {"scheduled_temperature", t.scheduled_temperature},
                     {"tempered", t.tempered},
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
  j["model_centre"] = vec(est.model_centre);
  j["rotation_fold"] = fold_name(sr.fold);
  j["support_balls"] = sr.support_centres.size();
  j["cap_hit"] = sr.cap_hit;
  j["zoom_holds"] = sr.zoom_holds;
  j["final_temperature"] = sr.final_temperature;
  j["tempered_iterations"] = sr.tempered_iterations;
  j["time_limit_reached"] = sr.time_limit_reached;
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

// ---------------------------------------------------------------------------------------------
// The reader. A strict RFC 8259 pull parser over the text instead of a nlohmann::json document:
// nlohmann's lexer alone took ~75 ms for 20 000 particles (4.8 MB), this reader takes the time
// docs/estimate.md gives. Two passes: the first checks the syntax of the whole document and
// records where each top-level member's value starts (so syntax errors are reported before
// anything else, and the members are then read in a fixed order whatever the key order); the
// second reads the members the stages need.

namespace {

// The shortest text that reads back to x (for messages).
std::string number_text(double x) {
  if (std::isnan(x)) return "NaN";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

struct NumberToken {
  double value = 0.0;
  bool integral = false;  // no fraction, no exponent
  std::string_view text;
};

class JsonReader {
 public:
  static constexpr int kMaxDepth = 64;

  JsonReader(std::string_view text, const std::string& where) : s_(text), where_(where) {
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte order mark
  }

  const std::string& where() const { return where_; }
  std::size_t position() const { return pos_; }
  void seek(std::size_t pos) { pos_ = pos; }

  // Pass 1: the whole document is one valid value; returns the value offset of each top-level
  // member (the top level must be an object, each key once).
  std::vector<std::pair<std::string, std::size_t>> index_top_level() {
    std::vector<std::pair<std::string, std::size_t>> members;
    ws();
    if (peek() != '{') {
      skip_value(0);  // a syntax error first, if there is one
      ws();
      if (pos_ != s_.size()) fail(pos_, "unexpected text after the top-level value");
      throw InputError(where_, "expected a JSON object at the top level");
    }
    ++pos_;
    ws();
    if (peek() == '}') {
      ++pos_;
    } else {
      for (;;) {
        ws();
        const std::size_t key_at = pos_;
        std::string key(read_key());
        for (const auto& m : members)
          if (m.first == key) fail(key_at, "duplicate key \"" + key + "\"");
        ws();
        members.emplace_back(std::move(key), pos_);
        skip_value(1);
        ws();
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        if (peek() == '}') {
          ++pos_;
          break;
        }
        fail(pos_, "expected ',' or '}' after an object member");
      }
    }
    ws();
    if (pos_ != s_.size()) fail(pos_, "unexpected text after the top-level object");
    return members;
  }

  // --- Pass 2 (the syntax is known to be valid) -----------------------------------------------

  // The type of the value at the current position, for messages.
  const char* type_here() {
    ws();
    switch (peek()) {
      case '"':
        return "string";
      case '{':
        return "object";
      case '[':
        return "array";
      case 't':
      case 'f':
        return "boolean";
      case 'n':
        return "null";
      default:
        return "number";
    }
  }
  bool at_null() {
    ws();
    return peek() == 'n';
  }

  // Calls member(key) for each member; member must consume the value.
  template <class Name, class F>
  void object(Name&& name, F&& member) {
    ws();
    if (peek() != '{')
      throw InputError(where_, name() + ": expected an object, got " + type_here());
    ++pos_;
    ws();
    if (peek() == '}') {
      ++pos_;
      return;
    }
    for (;;) {
      ws();
      const std::string_view key = read_key();
      ws();
      member(key);
      ws();
      if (s_[pos_++] == '}') return;  // else ','
    }
  }

  // Calls item(index) for each element; item must consume the value. Returns the count.
  template <class Name, class F>
  std::size_t array(Name&& name, F&& item) {
    ws();
    if (peek() != '[') throw InputError(where_, name() + ": expected an array, got " + type_here());
    ++pos_;
    ws();
    std::size_t n = 0;
    if (peek() == ']') {
      ++pos_;
      return 0;
    }
    for (;;) {
      item(n++);
      ws();
      if (s_[pos_++] == ']') return n;  // else ','
    }
  }

  template <class Name>
  NumberToken number(Name&& name) {
    ws();
    const char c = peek();
    if (c != '-' && (c < '0' || c > '9')) {
      if (c == 'n')
        throw InputError(where_, name() +
                                     ": null is not a finite number (NaN and infinities "
                                     "are written as null)");
      throw InputError(where_, name() + ": expected a number, got " + type_here());
    }
    NumberToken t;
    const std::size_t start = pos_;
    t.integral = scan_number() == 0;
    t.text = s_.substr(start, pos_ - start);
    const auto res = std::from_chars(t.text.data(), t.text.data() + t.text.size(), t.value);
    if (res.ec == std::errc::result_out_of_range) {
      // Overflow is an error; underflow reads as the nearest double (0 or subnormal).
      const std::string copy(t.text);
      t.value = std::strtod(copy.c_str(), nullptr);
      if (std::isinf(t.value))
        throw InputError(where_, name() + ": " + copy + " is too large for a double");
    }
    return t;
  }

  template <class Name>
  double finite(Name&& name) {
    return number(name).value;  // JSON has no NaN or infinity; overflow is rejected above
  }

  template <class Name>
  std::uint64_t whole(Name&& name) {
    const NumberToken t = number(name);
    std::uint64_t v = 0;
    const auto res = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (!t.integral || t.text[0] == '-' || res.ec != std::errc() ||
        res.ptr != t.text.data() + t.text.size())
      throw InputError(where_, name() + ": " + std::string(t.text) + " is not a whole number >= 0");
    return v;
  }

  template <class Name>
  std::string string(Name&& name) {
    ws();
    if (peek() != '"') throw InputError(where_, name() + ": expected a string, got " + type_here());
    std::string out;
    read_string(&out);
    return out;
  }

  template <class Name>
  bool boolean(Name&& name) {
    ws();
    if (s_.compare(pos_, 4, "true") == 0) {
      pos_ += 4;
      return true;
    }
    if (s_.compare(pos_, 5, "false") == 0) {
      pos_ += 5;
      return false;
    }
    throw InputError(where_, name() + ": expected true or false, got " + type_here());
  }

  // Any value (pass 1 checks it; pass 2 skips members it does not read).
  void skip_value(int depth) {
    ws();
    if (depth > kMaxDepth) fail(pos_, "nesting deeper than " + std::to_string(kMaxDepth));
    if (pos_ >= s_.size()) fail(pos_, "unexpected end of input; expected a value");
    const char c = s_[pos_];
    if (c == '{') {
      ++pos_;
      ws();
      if (peek() == '}') {
        ++pos_;
        return;
      }
      for (;;) {
        ws();
        read_key();
        skip_value(depth + 1);
        ws();
        if (peek() == ',') {
          ++pos_;
        } else if (peek() == '}') {
          ++pos_;
          return;
        } else {
          fail(pos_, "expected ',' or '}' after an object member");
        }
      }
    }
    if (c == '[') {
      ++pos_;
      ws();
      if (peek() == ']') {
        ++pos_;
        return;
      }
      for (;;) {
        skip_value(depth + 1);
        ws();
        if (peek() == ',') {
          ++pos_;
        } else if (peek() == ']') {
          ++pos_;
          return;
        } else {
          fail(pos_, "expected ',' or ']' after an array element");
        }
      }
    }
    if (c == '"') return read_string(nullptr);
    if (c == '-' || (c >= '0' && c <= '9')) {
      const std::size_t start = pos_;
      const bool exponent = scan_number() == 2;
      // Only an exponent or more than 300 digits can overflow a double.
      const std::string_view token = s_.substr(start, pos_ - start);
      if (token.size() <= 300 && !exponent) return;
      double v = 0.0;
      const auto res = std::from_chars(token.data(), token.data() + token.size(), v);
      if (res.ec == std::errc::result_out_of_range) {
        const std::string copy(s_.substr(start, pos_ - start));
        if (std::isinf(std::strtod(copy.c_str(), nullptr)))
          fail(start, "number " + copy + " is too large for a double");
      }
      return;
    }
    for (const char* word : {"true", "false", "null"}) {
      const std::size_t len = std::strlen(word);
      if (s_.compare(pos_, len, word) == 0) {
        pos_ += len;
        return;
      }
    }
    fail(pos_, "unexpected character " + describe_char(c) + "; expected a value");
  }

 private:
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }

  void ws() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c != ' ' && c != '\n' && c != '\r' && c != '\t') return;
      ++pos_;
    }
  }

  static std::string describe_char(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F) return std::string("'") + c + "'";
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02X", u);
    return buf;
  }

  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    at = std::min(at, s_.size());
    std::size_t line = 1, line_start = 0;
    for (std::size_t i = 0; i < at; ++i)
      if (s_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    throw InputError(where_, "not valid JSON at line " + std::to_string(line) + ", column " +
                                 std::to_string(at - line_start + 1) + " (byte " +
                                 std::to_string(at) + "): " +
                                 (at == s_.size() && what.rfind("unexpected end", 0) != 0
                                      ? "unexpected end of input; " + what
                                      : what));
  }

  // -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?; returns what follows the integer part:
  // 0 nothing, 1 a fraction only, 2 an exponent.
  int scan_number() {
    const auto digits = [&] {
      const std::size_t d0 = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ - d0;
    };
    if (peek() == '-') ++pos_;
    if (peek() == '0') {
      ++pos_;
    } else if (digits() == 0) {
      fail(pos_, "invalid number: expected a digit");
    }
    int kind = 0;
    if (peek() == '.') {
      ++pos_;
      if (digits() == 0) fail(pos_, "invalid number: expected a digit after '.'");
      kind = 1;
    }
    if (peek() == 'e' || peek() == 'E') {
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      if (digits() == 0) fail(pos_, "invalid number: expected a digit in the exponent");
      kind = 2;
    }
    return kind;
  }

  std::string_view read_key() {
    if (peek() != '"') fail(pos_, "expected a string as an object key");
    const std::size_t start = pos_ + 1;
    std::size_t end = start;
    while (end < s_.size() && s_[end] != '"' && s_[end] != '\\' &&
           static_cast<unsigned char>(s_[end]) >= 0x20 &&
           static_cast<unsigned char>(s_[end]) < 0x80)
      ++end;
    const bool plain = end < s_.size() && s_[end] == '"';  // ASCII without escapes: no copy
    if (plain) {
      pos_ = end + 1;
    } else {
      key_.clear();
      read_string(&key_);
    }
    ws();
    if (peek() != ':') fail(pos_, "expected ':' after an object key");
    ++pos_;
    if (plain) return s_.substr(start, end - start);
    return key_;
  }

  static void put_utf8(std::string* out, std::uint32_t cp) {
    if (!out) return;
    if (cp < 0x80) {
      *out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      *out += static_cast<char>(0xC0 | (cp >> 6));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      *out += static_cast<char>(0xE0 | (cp >> 12));
      *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      *out += static_cast<char>(0xF0 | (cp >> 18));
      *out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::uint32_t hex4() {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = peek();
      int d = -1;
      if (c >= '0' && c <= '9') d = c - '0';
      if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
      if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
      if (d < 0) fail(pos_, "invalid \\u escape: expected four hexadecimal digits");
      v = v * 16 + static_cast<std::uint32_t>(d);
      ++pos_;
    }
    return v;
  }

  // A string at pos_ (the opening quote): escapes decoded into *out (if given), UTF-8 checked
  // (no overlong forms, surrogates or code points above U+10FFFF), control characters rejected.
  void read_string(std::string* out) {
    ++pos_;
    for (;;) {
      if (pos_ >= s_.size()) fail(pos_, "unexpected end of input in a string");
      const auto c = static_cast<unsigned char>(s_[pos_]);
      if (c == '"') {
        ++pos_;
        return;
      }
      if (c < 0x20) fail(pos_, "control character " + describe_char(s_[pos_]) + " in a string");
      if (c == '\\') {
        ++pos_;
        const char e = peek();
        ++pos_;
        switch (e) {
          case '"':
          case '\\':
          case '/':
            if (out) *out += e;
            break;
          case 'b':
            if (out) *out += '\b';
            break;
          case 'f':
            if (out) *out += '\f';
            break;
          case 'n':
            if (out) *out += '\n';
            break;
          case 'r':
            if (out) *out += '\r';
            break;
          case 't':
            if (out) *out += '\t';
            break;
          case 'u': {
            std::uint32_t cp = hex4();
            if (cp >= 0xD800 && cp < 0xDC00) {
              if (s_.compare(pos_, 2, "\\u") != 0)
                fail(pos_, "invalid \\u escape: a high surrogate must be followed by a low one");
              pos_ += 2;
              const std::uint32_t lo = hex4();
              if (lo < 0xDC00 || lo > 0xDFFF)
                fail(pos_, "invalid \\u escape: a high surrogate must be followed by a low one");
              cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
            } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
              fail(pos_, "invalid \\u escape: a lone low surrogate");
            }
            put_utf8(out, cp);
            break;
          }
          default:
            fail(pos_ - 1, "invalid escape in a string");
        }
        continue;
      }
      if (c < 0x80) {
        if (out) *out += static_cast<char>(c);
        ++pos_;
        continue;
      }
      // A multi-byte UTF-8 sequence.
      const int len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 0;
      if (len == 0 || c > 0xF4 || pos_ + static_cast<std::size_t>(len) > s_.size())
        fail(pos_, "invalid UTF-8 in a string");
      std::uint32_t cp = c & (0x7F >> len);
      for (int k = 1; k < len; ++k) {
        const auto b = static_cast<unsigned char>(s_[pos_ + static_cast<std::size_t>(k)]);
        if ((b & 0xC0) != 0x80) fail(pos_, "invalid UTF-8 in a string");
        cp = (cp << 6) | (b & 0x3F);
      }
      const std::uint32_t min_cp = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
      if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        fail(pos_, "invalid UTF-8 in a string");
      if (out) out->append(s_.data() + pos_, static_cast<std::size_t>(len));
      pos_ += static_cast<std::size_t>(len);
    }
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  const std::string& where_;
  std::string key_;  // a key that needed decoding
};

// Required members of one object, each at most once: `seen` marks them; `missing` names the first
// absent one.
class Fields {
 public:
  explicit Fields(std::initializer_list<const char*> names) : names_(names) {}
  // Index of `key` among the names (-1 if not one of them); throws on a repeat.
  template <class Name>
  int take(std::string_view key, const std::string& where, Name&& name) {
    for (std::size_t k = 0; k < names_.size(); ++k) {
      if (key != names_[k]) continue;
      if (seen_ >> k & 1u) throw InputError(where, name() + "." + names_[k] + ": duplicate field");
      seen_ |= 1u << k;
      return static_cast<int>(k);
    }
    return -1;
  }
  template <class Name>
  void require_all(const std::string& where, Name&& name) const {
    for (std::size_t k = 0; k < names_.size(); ++k)
      if (!(seen_ >> k & 1u)) throw InputError(where, name() + "." + names_[k] + ": missing field");
  }

 private:
  std::vector<const char*> names_;
  std::uint32_t seen_ = 0;
};

// Exactly n finite numbers.
template <class Name>
void numbers(JsonReader& r, std::size_t n, double* out, Name&& name) {
  const auto bad = [&] {
    return InputError(r.where(),
                      name() + ": expected an array of " + std::to_string(n) + " numbers");
  };
  const std::size_t count = r.array(name, [&](std::size_t k) {
    if (k >= n) throw bad();
    out[k] = r.finite([&] { return name() + "[" + std::to_string(k) + "]"; });
  });
  if (count != n) throw bad();
}

// [w, x, y, z]: kept as written when already unit to within 4 ulp (so that the writer's
// quaternions read back bit for bit), normalised otherwise; zero rejected.
template <class Name>
Quat unit_quaternion(JsonReader& r, Name&& name) {
  double q[4];
  numbers(r, 4, q, name);
  Quat out(q[0], q[1], q[2], q[3]);
  const double n2 = out.squaredNorm();
  if (!(n2 > 0.0) || !std::isfinite(n2))
    throw InputError(r.where(), name() + ": the quaternion has zero norm");
  if (std::abs(n2 - 1.0) > 8.0 * std::numeric_limits<double>::epsilon()) out.normalize();
  return out;
}

// An object with at least position and orientation; other members go to extra(key) (which
// returns false for a member it does not read).
template <class Name, class Extra>
Pose pose_object(JsonReader& r, Name&& name, std::initializer_list<const char*> also,
                 Extra&& extra) {
  Pose p;
  std::vector<const char*> names{"position", "orientation"};
  names.insert(names.end(), also.begin(), also.end());
  std::uint32_t seen = 0;
  r.object(name, [&](std::string_view key) {
    std::size_t k = 0;
    while (k < names.size() && key != names[k]) ++k;
    if (k == names.size()) return r.skip_value(0);
    if (seen >> k & 1u) throw InputError(r.where(), name() + "." + names[k] + ": duplicate field");
    seen |= 1u << k;
    if (k == 0) {
      numbers(r, 3, p.translation.data(), [&] { return name() + ".position"; });
    } else if (k == 1) {
      p.rotation = unit_quaternion(r, [&] { return name() + ".orientation"; });
    } else {
      extra(k - 2);
    }
  });
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!(seen >> k & 1u)) throw InputError(r.where(), name() + "." + names[k] + ": missing field");
  return p;
}

// A particle: pose, weight (finite, >= 0), log_likelihood (a number, or null = -infinity) and,
// when `cluster` is given, an integer cluster index.
template <class Name>
Particle particle_object(JsonReader& r, Name&& name, long long* cluster) {
  Particle p;
  const auto extra = [&](std::size_t k) {
    if (k == 0) {
      p.weight = r.finite([&] { return name() + ".weight"; });
      if (p.weight < 0.0)
        throw InputError(r.where(), name() + ".weight: " + number_text(p.weight) + " is negative");
    } else if (k == 1) {
      if (r.at_null()) {
        r.skip_value(0);
        p.log_likelihood = -std::numeric_limits<double>::infinity();
      } else {
        p.log_likelihood = r.finite([&] { return name() + ".log_likelihood"; });
      }
    } else {
      const NumberToken t = r.number([&] { return name() + ".cluster"; });
      long long c = 0;
      const auto res = std::from_chars(t.text.data(), t.text.data() + t.text.size(), c);
      if (!t.integral || res.ec != std::errc())
        throw InputError(r.where(),
                         name() + ".cluster: " + std::string(t.text) + " is not an integer");
      *cluster = c;
    }
  };
  if (cluster)
    p.pose = pose_object(r, name, {"weight", "log_likelihood", "cluster"}, extra);
  else
    p.pose = pose_object(r, name, {"weight", "log_likelihood"}, extra);
  return p;
}

RotationFold fold_from_name(const std::string& s, const std::string& where) {
  if (s == "none") return RotationFold::kNone;
  if (s == "axis") return RotationFold::kAxis;
  if (s == "isotropic") return RotationFold::kIsotropic;
  throw InputError(where, "rotation_fold: \"" + s + "\" is not none, axis or isotropic");
}

// A fixed field name for messages.
auto named(const char* s) {
  return [s] { return std::string(s); };
}

}  // namespace

ParticleFile parse_particles_json(const std::string& text, const std::string& label) {
  const std::string& where = label;
  JsonReader r(text, where);
  const auto members = r.index_top_level();  // pass 1: syntax
  const auto go = [&](const char* key) {
    for (const auto& m : members)
      if (m.first == key) {
        r.seek(m.second);
        return;
      }
    throw InputError(where, std::string(key) + ": missing field");
  };

  go("format");
  if (r.type_here() != std::string_view("string") ||
      r.string(named("format")) != "ugrasp.particles/1") {
    go("format");
    const std::size_t start = r.position();
    r.skip_value(0);
    std::string shown = text.substr(start, std::min<std::size_t>(r.position() - start, 60));
    if (r.position() - start > 60) shown += "...";
    throw InputError(where, "format: " + shown + " is not \"ugrasp.particles/1\"");
  }

  ParticleFile out;
  out.path = label;
  {
    go("parameters");
    Fields f({"shape", "shape_description", "cloud", "viewpoint", "seed"});
    const auto name = named("parameters");
    r.object(name, [&](std::string_view key) {
      switch (f.take(key, where, name)) {
        case 0:
          out.shape = r.string(named("parameters.shape"));
          break;
        case 1:
          out.shape_description = r.string(named("parameters.shape_description"));
          break;
        case 2:
          out.cloud = r.string(named("parameters.cloud"));
          break;
        case 3:
          numbers(r, 3, out.viewpoint.data(), named("parameters.viewpoint"));
          break;
        case 4:
          out.seed = r.whole(named("parameters.seed"));
          break;
        default:
          r.skip_value(0);
      }
    });
    f.require_all(where, name);
  }

  go("clusters");
  r.array(named("clusters"), [&](std::size_t c) {
    const auto name = [c] { return "clusters[" + std::to_string(c) + "]"; };
    ParticleFileCluster pc;
    Fields f({"size", "weight", "mean", "kept"});
    r.object(name, [&](std::string_view key) {
      switch (f.take(key, where, name)) {
        case 0:
          pc.size = r.whole([&] { return name() + ".size"; });
          break;
        case 1:
          pc.weight = r.finite([&] { return name() + ".weight"; });
          break;
        case 2:
          pc.mean = pose_object(
              r, [&] { return name() + ".mean"; }, {}, [](std::size_t) {});
          break;
        case 3:
          pc.kept = r.boolean([&] { return name() + ".kept"; });
          break;
        default:
          r.skip_value(0);
      }
    });
    f.require_all(where, name);
    out.clusters.push_back(pc);
  });

  go("particles");
  const auto n_clusters = static_cast<long long>(out.clusters.size());
  out.particles.reserve(text.size() / 160);
  out.cluster.reserve(text.size() / 160);
  r.array(named("particles"), [&](std::size_t i) {
    const auto name = [i] { return "particles[" + std::to_string(i) + "]"; };
    long long c = 0;
    const Particle p = particle_object(r, name, &c);
    if (i > 0 && p.weight > out.particles.back().weight)
      throw InputError(where, name() + ".weight: " + number_text(p.weight) +
                                  " is larger than the previous particle's " +
                                  number_text(out.particles.back().weight) +
                                  " (particles are written heaviest first)");
    if (c < -1 || c >= n_clusters)
      throw InputError(where, name() + ".cluster: " + std::to_string(c) +
                                  " is not an integer in [-1, " + std::to_string(n_clusters) +
                                  ") (an index into clusters, -1 for none)");
    out.particles.push_back(p);
    out.cluster.push_back(static_cast<int>(c));
  });
  if (out.particles.empty())
    throw InputError(where, "particles: the list is empty (at least one particle is required)");

  // The weights must sum to 1 (Neumaier's compensated sum: exact to about one ulp).
  double sum = 0.0, compensation = 0.0;
  for (const Particle& p : out.particles) {
    const double t = sum + p.weight;
    compensation += std::abs(sum) >= p.weight ? (sum - t) + p.weight : (p.weight - t) + sum;
    sum = t;
  }
  sum += compensation;
  if (!(std::abs(sum - 1.0) <= 1e-9))
    throw InputError(where, "particles[].weight: the weights sum to " + number_text(sum) +
                                ", not 1 (tolerance 1e-9)");
  go("best");
  out.best = particle_object(r, named("best"), nullptr);
  const double rounding =
      static_cast<double>(out.particles.size()) * std::numeric_limits<double>::epsilon();
  if (std::abs(sum - 1.0) > rounding) {
    for (Particle& p : out.particles) p.weight /= sum;
    out.best.weight /= sum;
  }

  go("mean");
  out.mean = pose_object(r, named("mean"), {"covariance"}, [&](std::size_t) {
    const std::size_t rows = r.array(named("mean.covariance"), [&](std::size_t row) {
      if (row >= 6) throw InputError(where, "mean.covariance: expected 6 rows of 6 numbers");
      double v[6];
      numbers(r, 6, v, [row] { return "mean.covariance[" + std::to_string(row) + "]"; });
      for (int c = 0; c < 6; ++c) out.mean_covariance(static_cast<Eigen::Index>(row), c) = v[c];
    });
    if (rows != 6) throw InputError(where, "mean.covariance: expected 6 rows of 6 numbers");
  });

  go("kept_weight");
  out.kept_weight = r.finite(named("kept_weight"));
  go("ready_to_grasp");
  out.ready_to_grasp = r.boolean(named("ready_to_grasp"));
  {
    go("readiness");
    Fields f({"reason"});
    const auto name = named("readiness");
    r.object(name, [&](std::string_view key) {
      if (f.take(key, where, name) == 0)
        out.readiness_reason = r.string(named("readiness.reason"));
      else
        r.skip_value(0);
    });
    f.require_all(where, name);
  }
  go("rotation_fold");
  out.rotation_fold = fold_from_name(r.string(named("rotation_fold")), where);
  {
    go("final_radius");
    Fields f({"translation", "rotation"});
    const auto name = named("final_radius");
    r.object(name, [&](std::string_view key) {
      switch (f.take(key, where, name)) {
        case 0:
          out.final_radius.translation = r.finite(named("final_radius.translation"));
          break;
        case 1:
          out.final_radius.rotation = r.finite(named("final_radius.rotation"));
          break;
        default:
          r.skip_value(0);
      }
    });
    f.require_all(where, name);
  }
  return out;
}

ParticleFile read_particles_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return parse_particles_json(buffer.str(), path);
}

void check_particles_shape(const ParticleFile& file, const std::string& shape_description,
                           const std::string& where) {
  if (file.shape_description == shape_description) return;
  throw InputError(where, "the shape is \"" + shape_description + "\" but " + file.path +
                              " was estimated for \"" + file.shape_description +
                              "\" (parameters.shape_description)");
}

}  // namespace ugrasp::estimate
