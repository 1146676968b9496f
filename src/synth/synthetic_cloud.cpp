// Non-template parts of the synthetic cloud generator (include/ugrasp/synth/synthetic_cloud.hpp):
// option checks, outlier slots, exact mesh occlusion, and the truth record.
#include "ugrasp/synth/synthetic_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>

#include "ugrasp/io/json.hpp"
#include "ugrasp/io/output_file.hpp"

namespace ugrasp::synth {

namespace detail {

void validate(const SynthOptions& o, const Pose& pose, const Vec3& viewpoint) {
  auto bad = [](const std::string& field, const std::string& what) {
    throw InputError("synth", field + " " + what);
  };
  if (o.points == 0) bad("points", "must be at least 1");
  if (o.points > 10000000) bad("points", "must be at most 10^7");
  if (!(o.sigma >= 0.0) || !std::isfinite(o.sigma)) bad("sigma", "must be >= 0 and finite");
  if (!(o.depth_stretch > 0.0) || !std::isfinite(o.depth_stretch))
    bad("depth_stretch", "must be positive and finite");
  if (!(o.outlier_fraction >= 0.0 && o.outlier_fraction <= 1.0))
    bad("outlier_fraction", "must be in [0, 1]");
  if (!(o.outlier_margin >= 0.0 && o.outlier_margin <= 100.0))
    bad("outlier_margin", "must be in [0, 100] m");
  if (!(o.bias.direction_strength >= 0.0) || !std::isfinite(o.bias.direction_strength))
    bad("bias.direction_strength", "must be >= 0 and finite");
  if (!(o.bias.view_strength >= 0.0) || !std::isfinite(o.bias.view_strength))
    bad("bias.view_strength", "must be >= 0 and finite");
  if (o.bias.direction_strength > 0.0 &&
      (!o.bias.direction.allFinite() || !(o.bias.direction.norm() > 1e-12)))
    bad("bias.direction", "must be a finite, non-zero vector");
  if (!viewpoint.allFinite()) bad("viewpoint", "must be finite");
  if (!pose.translation.allFinite() || !pose.rotation.coeffs().allFinite())
    bad("pose", "must be finite");
}

std::vector<std::size_t> choose_outlier_slots(std::size_t total, std::size_t count, Rng rng) {
  // Partial Fisher-Yates: the first `count` entries of a uniformly shuffled 0..total-1.
  std::vector<std::size_t> idx(total);
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng.below(total - i));
    std::swap(idx[i], idx[j]);
  }
  idx.resize(count);
  std::sort(idx.begin(), idx.end());
  return idx;
}

}  // namespace detail

MeshOccluder::MeshOccluder(const std::vector<Vec3>& vertices,
                           const std::vector<std::array<std::int32_t, 3>>& triangles) {
  tris_.reserve(triangles.size());
  for (const auto& t : triangles) {
    const Vec3& a = vertices[static_cast<std::size_t>(t[0])];
    tris_.push_back({a, vertices[static_cast<std::size_t>(t[1])] - a,
                     vertices[static_cast<std::size_t>(t[2])] - a});
  }
}

bool MeshOccluder::hidden(const Vec3& x, const Vec3& v, double start_gap) const {
  // Moller-Trumbore against every triangle: the segment x + t (v - x), t in (t0, 1).
  const Vec3 dir = v - x;
  const double len = dir.norm();
  if (!(len > 0.0)) return false;
  const double t0 = start_gap / len;
  for (const Tri& tri : tris_) {
    const Vec3 p = dir.cross(tri.e2);
    const double det = tri.e1.dot(p);
    if (std::abs(det) < 1e-300) continue;  // segment parallel to the triangle's plane
    const double inv = 1.0 / det;
    const Vec3 s = x - tri.a;
    const double bu = s.dot(p) * inv;
    if (bu < 0.0 || bu > 1.0) continue;
    const Vec3 q = s.cross(tri.e1);
    const double bv = dir.dot(q) * inv;
    if (bv < 0.0 || bu + bv > 1.0) continue;
    const double t = tri.e2.dot(q) * inv;
    if (t > t0 && t < 1.0) return true;
  }
  return false;
}

namespace {

nlohmann::json options_to_json(const SynthOptions& o) {
  return {{"points", o.points},
          {"sigma", o.sigma},
          {"depth_stretch", o.depth_stretch},
          {"outlier_fraction", o.outlier_fraction},
          {"outlier_margin", o.outlier_margin},
          {"bias",
           {{"direction", io::vec_to_json(o.bias.direction)},
            {"direction_strength", o.bias.direction_strength},
            {"view_strength", o.bias.view_strength}}},
          {"occlusion", o.occlusion},
          {"seed", o.seed}};
}

}  // namespace

std::string truth_to_json(const SyntheticCloud& c, const std::string& shape_spec,
                          const std::string& cloud_file, const std::string& shape_model) {
  nlohmann::json j;
  j["format"] = "ugrasp.truth/1";
  j["shape"] = shape_spec;
  j["shape_model"] = shape_model;
  j["cloud"] = cloud_file;
  j["pose"] = io::pose_to_json(c.pose);
  j["viewpoint"] = io::vec_to_json(c.viewpoint);
  j["parameters"] = options_to_json(c.options);
  j["outliers"] = c.outlier_indices;
  nlohmann::json sp = nlohmann::json::array();
  for (std::size_t i = 0; i < c.surface_points.size(); ++i)
    sp.push_back(c.is_outlier[i] ? nlohmann::json(nullptr) : io::vec_to_json(c.surface_points[i]));
  j["surface_points"] = sp;
  j["counts"] = {{"points", c.points.size()},
                 {"outliers", c.outlier_indices.size()},
                 {"surface_draws", c.surface_draws},
                 {"occluded", c.occluded}};
  return j.dump(2) + "\n";
}

SyntheticTruth read_truth_file(const std::string& path) {
  const std::string text = io::read_text_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
  auto field = [&](const nlohmann::json& obj, const char* key) -> const nlohmann::json& {
    if (!obj.is_object() || !obj.contains(key))
      throw InputError(path, std::string("missing field '") + key + "'");
    return obj.at(key);
  };
  try {
    if (field(j, "format") != "ugrasp.truth/1")
      throw InputError(path, "field 'format' must be \"ugrasp.truth/1\"");
    SyntheticTruth t;
    t.shape_spec = field(j, "shape").get<std::string>();
    if (j.contains("shape_model")) t.shape_model = j.at("shape_model").get<std::string>();
    if (j.contains("cloud")) t.cloud_file = j.at("cloud").get<std::string>();
    t.pose = io::pose_from_json(field(j, "pose"), path + ": pose");
    const auto& vp = field(j, "viewpoint");
    if (!vp.is_array() || vp.size() != 3)
      throw InputError(path, "field 'viewpoint' must be an array of 3 numbers");
    t.viewpoint = Vec3(vp[0].get<double>(), vp[1].get<double>(), vp[2].get<double>());
    const auto& p = field(j, "parameters");
    t.options.points = field(p, "points").get<std::size_t>();
    t.options.sigma = field(p, "sigma").get<double>();
    t.options.depth_stretch = field(p, "depth_stretch").get<double>();
    t.options.outlier_fraction = field(p, "outlier_fraction").get<double>();
    t.options.outlier_margin = field(p, "outlier_margin").get<double>();
    const auto& b = field(p, "bias");
    const auto& bd = field(b, "direction");
    if (!bd.is_array() || bd.size() != 3)
      throw InputError(path, "field 'parameters.bias.direction' must be an array of 3 numbers");
    t.options.bias.direction = Vec3(bd[0].get<double>(), bd[1].get<double>(), bd[2].get<double>());
    t.options.bias.direction_strength = field(b, "direction_strength").get<double>();
    t.options.bias.view_strength = field(b, "view_strength").get<double>();
    t.options.occlusion = field(p, "occlusion").get<bool>();
    t.options.seed = field(p, "seed").get<std::uint64_t>();
    t.outlier_indices = field(j, "outliers").get<std::vector<std::size_t>>();
    for (std::size_t k : t.outlier_indices)
      if (k >= t.options.points)
        throw InputError(path, "field 'outliers' holds index " + std::to_string(k) +
                                   " beyond parameters.points");
    if (j.contains("surface_points")) {
      for (const auto& e : j.at("surface_points")) {
        if (e.is_null()) {
          t.surface_points.emplace_back(Vec3::Constant(std::nan("")));
        } else {
          if (!e.is_array() || e.size() != 3)
            throw InputError(path, "field 'surface_points' entries must be [x, y, z] or null");
          t.surface_points.emplace_back(e[0].get<double>(), e[1].get<double>(), e[2].get<double>());
        }
      }
    }
    return t;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("malformed truth record: ") + e.what());
  }
}

}  // namespace ugrasp::synth
