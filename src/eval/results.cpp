// The evaluation's files, statistics, shards and merge (include/ugrasp/eval/results.hpp).
#include "ugrasp/eval/results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ugrasp/core/error.hpp"
#include "ugrasp/eval/stereo_scene.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"

namespace ugrasp::eval {

using ordered_json = nlohmann::ordered_json;

namespace detail {
void write_plots(const EvalRun& run, const std::string& dir);  // plots.cpp
}

Shard parse_shard(const std::string& text, const std::string& what) {
  const auto slash = text.find('/');
  if (slash == std::string::npos)
    throw InputError(what, "must be K/N, e.g. 1/4 (got '" + text + "')");
  Shard s;
  s.k = int(io::parse_count(text.substr(0, slash), 1, 1000000, what + " K"));
  s.n = int(io::parse_count(text.substr(slash + 1), 1, 1000000, what + " N"));
  if (s.k > s.n) throw InputError(what, "K must be in [1, N] (got '" + text + "')");
  return s;
}

std::pair<double, double> wilson_interval(int k, int n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = double(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z / (1 + z2n) * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double sign_test_p(int a, int b) {
  const int n = a + b, k = std::min(a, b);
  if (n == 0) return 1.0;
  double term = std::pow(0.5, n), sum = 0.0;  // C(n, 0) / 2^n
  for (int i = 0; i <= k; ++i) {
    sum += term;
    term *= double(n - i) / double(i + 1);
  }
  return std::min(1.0, 2.0 * sum);
}

std::vector<std::pair<int, int>> point_bins(bool stereo) {
  if (stereo) return {{8, 15}, {16, 31}, {32, 63}, {64, 1000000}};
  return {{8, 11}, {12, 15}, {16, 19}, {20, 25}};
}

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

ordered_json parameters_json(const RunParameters& p) {
  return {{"seed", p.seed},
          {"scenes", p.scenes},
          {"objects", p.objects},
          {"representatives", p.options.representatives},
          {"coverage_translation_m", p.options.coverage_translation},
          {"coverage_rotation_rad", p.options.coverage_rotation},
          {"stereo", p.options.stereo}};
}

ordered_json rate_json(int k, int n) {
  const auto [lo, hi] = wilson_interval(k, n);
  return {
      {"successes", k}, {"scenes", n}, {"rate", n ? double(k) / n : 0.0}, {"wilson95", {lo, hi}}};
}

// Order statistics of a sample: median and 90th percentile (nearest rank), mean.
struct Summary {
  double median = 0.0, p90 = 0.0, mean = 0.0;
};
Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p90 = v[std::size_t(std::ceil(0.9 * double(v.size()))) - 1];
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  return s;
}

// Counts over a subset of rows.
struct Tally {
  int scenes = 0, covered = 0, robust_only = 0, best_only = 0;
  int robust_not_icp = 0, icp_only = 0;  ///< robust vs ICP: robust only, ICP only
  int too_few_points = 0;                ///< stereo rows without an estimate, not in `scenes`
  std::array<int, kMethodCount> successes{}, no_grasp{};
  std::vector<double> translation, rotation;          ///< the best particle's errors
  std::vector<double> icp_translation, icp_rotation;  ///< ICP's
};
template <class Pred>
Tally tally(const std::vector<SceneRow>& rows, Pred keep) {
  Tally t;
  for (const SceneRow& r : rows) {
    if (!keep(r)) continue;
    if (r.too_few_points) {  // no estimate, no grasp: counted apart, not as a method's failure
      ++t.too_few_points;
      continue;
    }
    ++t.scenes;
    t.covered += r.covered;
    for (int m = 0; m < kMethodCount; ++m) {
      t.successes[m] += r.methods[m].success;
      t.no_grasp[m] += !r.methods[m].has_grasp;
    }
    const bool robust = r.methods[kRobust].success, best = r.methods[kBestParticle].success,
               icp = r.methods[kIcp].success;
    t.robust_only += robust && !best;
    t.best_only += best && !robust;
    t.robust_not_icp += robust && !icp;
    t.icp_only += icp && !robust;
    t.translation.push_back(r.translation_error);
    t.rotation.push_back(r.rotation_error);
    t.icp_translation.push_back(r.icp_translation_error);
    t.icp_rotation.push_back(r.icp_rotation_error);
  }
  return t;
}

ordered_json tally_json(const Tally& t) {
  ordered_json j;
  j["scenes"] = t.scenes;
  j["too_few_points"] = t.too_few_points;
  ordered_json methods;
  for (int m = 0; m < kMethodCount; ++m) {
    ordered_json r = rate_json(t.successes[m], t.scenes);
    r["no_grasp"] = t.no_grasp[m];
    methods[kMethodNames[m]] = r;
  }
  j["methods"] = methods;
  j["paired"] = {{"robust_only", t.robust_only},
                 {"best_particle_only", t.best_only},
                 {"sign_test_p", sign_test_p(t.robust_only, t.best_only)}};
  j["paired_icp"] = {{"robust_only", t.robust_not_icp},
                     {"icp_only", t.icp_only},
                     {"sign_test_p", sign_test_p(t.robust_not_icp, t.icp_only)}};
  auto errors_json = [](const std::vector<double>& translation,
                        const std::vector<double>& rotation) {
    const Summary tr = summarize(translation), ro = summarize(rotation);
    return ordered_json{
        {"translation_m", {{"median", tr.median}, {"p90", tr.p90}, {"mean", tr.mean}}},
        {"rotation_rad", {{"median", ro.median}, {"p90", ro.p90}, {"mean", ro.mean}}}};
  };
  j["pose_error"] = errors_json(t.translation, t.rotation);  // the best particle's
  j["icp_pose_error"] = errors_json(t.icp_translation, t.icp_rotation);
  j["coverage"] = {
      {"covered", t.covered},
      {"scenes", t.scenes},
      {"rate", t.scenes ? double(t.covered) / t.scenes : 0.0},
      {"wilson95",
       {wilson_interval(t.covered, t.scenes).first, wilson_interval(t.covered, t.scenes).second}}};
  return j;
}

std::string rate_text(int k, int n) {
  const auto [lo, hi] = wilson_interval(k, n);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%d/%d = %.0f %% [%.0f, %.0f]", k, n, n ? 100.0 * k / n : 0.0,
                100 * lo, 100 * hi);
  return buf;
}

// The time stages, as (name, seconds of a row).
struct Stage {
  const char* name;
  double (*seconds)(const SceneRow&);
};
// A stereo run has the rendering and the perception chain first.
std::vector<Stage> stages(bool stereo) {
  std::vector<Stage> s;
  if (stereo)
    s.push_back(Stage{"render + stereo chain", [](const SceneRow& r) { return r.cloud_seconds; }});
  s.push_back(Stage{"estimate", [](const SceneRow& r) { return r.estimate_seconds; }});
  s.push_back(Stage{"robust plan", [](const SceneRow& r) { return r.methods[0].plan_seconds; }});
  s.push_back(
      Stage{"best-particle plan", [](const SceneRow& r) { return r.methods[1].plan_seconds; }});
  s.push_back(Stage{"icp", [](const SceneRow& r) { return r.icp_seconds; }});
  s.push_back(Stage{"icp plan", [](const SceneRow& r) { return r.methods[2].plan_seconds; }});
  s.push_back(Stage{"check at truth", [](const SceneRow& r) { return r.check_seconds; }});
  return s;
}

double mean_seconds(const std::vector<SceneRow>& rows, const Stage& s) {
  double sum = 0.0;
  for (const SceneRow& r : rows) sum += s.seconds(r);
  return rows.empty() ? 0.0 : sum / double(rows.size());
}

}  // namespace

std::string rows_csv(const EvalRun& run) {
  std::ostringstream o;
  o << "index,object,rest,points,outliers,sigma_mm,outlier_fraction,particles,"
       "translation_error_mm,rotation_error_deg,covered,scored,icp_translation_error_mm,"
       "icp_rotation_error_deg,icp_iterations";
  const bool stereo = run.parameters.options.stereo;
  if (stereo) o << ",cloud_median_distance_mm,too_few_points";
  for (const char* m : kMethodNames)
    o << "," << m << "_has_grasp," << m << "_success," << m << "_score," << m << "_failed," << m
      << "_direction";
  o << ",estimate_s,robust_plan_s,best_particle_plan_s,check_s,icp_s,icp_plan_s"
    << (stereo ? ",cloud_s\n" : "\n");
  for (const SceneRow& r : run.rows) {
    o << r.index << "," << r.object << "," << r.rest << "," << r.points << "," << r.outliers << ","
      << fmt("%.4f", 1e3 * r.sigma) << "," << fmt("%.4f", r.outlier_fraction) << "," << r.particles
      << "," << fmt("%.4f", 1e3 * r.translation_error) << ","
      << fmt("%.4f", kDeg * r.rotation_error) << "," << int(r.covered) << "," << r.scored << ","
      << fmt("%.4f", 1e3 * r.icp_translation_error) << ","
      << fmt("%.4f", kDeg * r.icp_rotation_error) << "," << r.icp_iterations;
    if (stereo)
      o << "," << fmt("%.4f", 1e3 * r.cloud_median_distance) << "," << int(r.too_few_points);
    for (const MethodOutcome& m : r.methods)
      o << "," << int(m.has_grasp) << "," << int(m.success) << "," << fmt("%.6f", m.score) << ","
        << m.failed << "," << m.direction;
    o << "," << fmt("%.4f", r.estimate_seconds) << "," << fmt("%.4f", r.methods[0].plan_seconds)
      << "," << fmt("%.4f", r.methods[1].plan_seconds) << "," << fmt("%.4f", r.check_seconds) << ","
      << fmt("%.4f", r.icp_seconds) << "," << fmt("%.4f", r.methods[2].plan_seconds);
    if (stereo) o << "," << fmt("%.4f", r.cloud_seconds);
    o << "\n";
  }
  return o.str();
}

std::string rows_json(const EvalRun& run) {
  ordered_json j;
  j["format"] = "ugrasp.eval_rows/1";
  j["parameters"] = parameters_json(run.parameters);
  j["shard_count"] = run.shard_count;
  j["shards"] = run.shards;
  ordered_json rows = ordered_json::array();
  for (const SceneRow& r : run.rows) {
    ordered_json e = {{"index", r.index},
                      {"object", r.object},
                      {"rest", r.rest},
                      {"points", r.points},
                      {"outliers", r.outliers},
                      {"sigma", r.sigma},
                      {"outlier_fraction", r.outlier_fraction},
                      {"particles", r.particles},
                      {"translation_error", r.translation_error},
                      {"rotation_error", r.rotation_error},
                      {"covered", r.covered},
                      {"scored", r.scored},
                      {"icp_translation_error", r.icp_translation_error},
                      {"icp_rotation_error", r.icp_rotation_error},
                      {"icp_iterations", r.icp_iterations},
                      {"cloud_median_distance", r.cloud_median_distance},
                      {"too_few_points", r.too_few_points}};
    ordered_json methods;
    for (int m = 0; m < kMethodCount; ++m) {
      const MethodOutcome& mo = r.methods[m];
      methods[kMethodNames[m]] = {{"has_grasp", mo.has_grasp}, {"success", mo.success},
                                  {"score", mo.score},         {"failed", mo.failed},
                                  {"direction", mo.direction}, {"plan_seconds", mo.plan_seconds}};
    }
    e["methods"] = methods;
    e["cloud_seconds"] = r.cloud_seconds;
    e["estimate_seconds"] = r.estimate_seconds;
    e["check_seconds"] = r.check_seconds;
    e["icp_seconds"] = r.icp_seconds;
    rows.push_back(std::move(e));
  }
  j["rows"] = rows;
  return j.dump(1) + "\n";
}

std::string aggregate_json(const EvalRun& run) {
  const auto& rows = run.rows;
  ordered_json j;
  j["format"] = "ugrasp.eval_aggregate/1";
  j["parameters"] = parameters_json(run.parameters);
  j["all"] = tally_json(tally(rows, [](const SceneRow&) { return true; }));
  ordered_json per_object;
  for (const std::string& name : run.parameters.objects)
    per_object[name] = tally_json(tally(rows, [&](const SceneRow& r) { return r.object == name; }));
  j["per_object"] = per_object;
  ordered_json bins = ordered_json::array();
  for (const auto& [lo, hi] : point_bins(run.parameters.options.stereo)) {
    const Tally t = tally(
        rows, [lo = lo, hi = hi](const SceneRow& r) { return r.points >= lo && r.points <= hi; });
    ordered_json b = {{"points", {lo, hi}}, {"scenes", t.scenes}};
    for (int m = 0; m < kMethodCount; ++m) b[kMethodNames[m]] = rate_json(t.successes[m], t.scenes);
    bins.push_back(std::move(b));
  }
  j["success_vs_points"] = bins;
  return j.dump(1) + "\n";
}

std::string timing_json(const EvalRun& run) {
  ordered_json j;
  j["format"] = "ugrasp.eval_timing/1";
  j["scenes"] = run.rows.size();
  ordered_json per_stage;
  double total = 0.0;
  for (const Stage& s : stages(run.parameters.options.stereo)) {
    const double m = mean_seconds(run.rows, s);
    per_stage[s.name] = m;
    total += m;
  }
  j["mean_seconds_per_scene"] = per_stage;
  j["mean_seconds_per_scene_total"] = total;
  return j.dump(1) + "\n";
}

std::string results_markdown(const EvalRun& run, const std::string& command) {
  const auto& rows = run.rows;
  const RunParameters& p = run.parameters;
  std::ostringstream o;
  std::string objects;
  for (const auto& n : p.objects) objects += (objects.empty() ? "" : ",") + n;
  o << "Command: `" << command << "`\n\n";
  o << "Seed " << p.seed << ", " << rows.size() << " of " << p.scenes << " scenes (objects "
    << objects << "), K = " << p.options.representatives
    << " representatives for Eq. (7); coverage within "
    << fmt("%.0f", 1e3 * p.options.coverage_translation) << " mm and "
    << fmt("%.0f", kDeg * p.options.coverage_rotation) << " deg.\n\n";
  if (p.options.stereo) {
    const Tally all = tally(rows, [](const SceneRow&) { return true; });
    o << "Clouds: rendered stereo pairs through the perception chain (segmentation on), not "
         "synth. "
      << all.too_few_points << " of " << rows.size() << " scenes gave fewer than "
      << kMinStereoPoints
      << " points (too few points): no estimate, no grasp, left out of the rates below.\n\n";
    o << "| objects | scenes | too few points | points median [min, max] | cloud's median distance "
         "to the true surface, median / p90 over scenes |\n|---|--:|--:|---|---|\n";
    auto cloud_line = [&](const std::string& label, const std::string& object) {
      std::vector<double> pts, dist;
      int n = 0, few = 0;
      for (const SceneRow& r : rows) {
        if (!object.empty() && r.object != object) continue;
        ++n;
        few += r.too_few_points;
        pts.push_back(r.points);
        if (r.points > 0) dist.push_back(r.cloud_median_distance);
      }
      const Summary ps = summarize(pts), ds = summarize(dist);
      const double lo = pts.empty() ? 0 : *std::min_element(pts.begin(), pts.end());
      const double hi = pts.empty() ? 0 : *std::max_element(pts.begin(), pts.end());
      o << "| " << label << " | " << n << " | " << few << " | " << fmt("%.0f", ps.median) << " ["
        << fmt("%.0f", lo) << ", " << fmt("%.0f", hi) << "] | " << fmt("%.1f", 1e3 * ds.median)
        << " / " << fmt("%.1f", 1e3 * ds.p90) << " mm |\n";
    };
    cloud_line("**all**", "");
    for (const std::string& name : p.objects) cloud_line(name, name);
    o << "\n";
  }

  o << "| objects | scenes | robust (95 % Wilson) | best particle (95 % Wilson) | ICP (95 % "
       "Wilson) "
       "| R only vs B | B only | sign p | R only vs ICP | ICP only | sign p | no grasp (R / B / "
       "ICP) | coverage |\n";
  o << "|---|--:|---|---|---|--:|--:|--:|--:|--:|--:|---|---|\n";
  auto line = [&](const std::string& label, const Tally& t) {
    o << "| " << label << " | " << t.scenes;
    for (int m = 0; m < kMethodCount; ++m) o << " | " << rate_text(t.successes[m], t.scenes);
    o << " | " << t.robust_only << " | " << t.best_only << " | "
      << fmt("%.3g", sign_test_p(t.robust_only, t.best_only)) << " | " << t.robust_not_icp << " | "
      << t.icp_only << " | " << fmt("%.3g", sign_test_p(t.robust_not_icp, t.icp_only)) << " | "
      << t.no_grasp[kRobust] << " / " << t.no_grasp[kBestParticle] << " / " << t.no_grasp[kIcp]
      << " | " << rate_text(t.covered, t.scenes) << " |\n";
  };
  line("**all**", tally(rows, [](const SceneRow&) { return true; }));
  for (const std::string& name : p.objects)
    line(name, tally(rows, [&](const SceneRow& r) { return r.object == name; }));

  // The two single estimates' pose errors on the same scenes.
  o << "\nPose error of the single estimates (rotation modulo the object's symmetry), median / "
       "90th percentile:\n\n| objects | scenes | best particle: translation | rotation | ICP: "
       "translation | rotation | ICP closer (translation) |\n|---|--:|---|---|---|---|--:|\n";
  auto error_line = [&](const std::string& label, const Tally& t) {
    const Summary tr = summarize(t.translation), ro = summarize(t.rotation);
    const Summary itr = summarize(t.icp_translation), iro = summarize(t.icp_rotation);
    int icp_closer = 0;
    for (std::size_t i = 0; i < t.translation.size(); ++i)
      icp_closer += t.icp_translation[i] < t.translation[i];
    o << "| " << label << " | " << t.scenes << " | " << fmt("%.1f", 1e3 * tr.median) << " / "
      << fmt("%.1f", 1e3 * tr.p90) << " mm | " << fmt("%.1f", kDeg * ro.median) << " / "
      << fmt("%.1f", kDeg * ro.p90) << " deg | " << fmt("%.1f", 1e3 * itr.median) << " / "
      << fmt("%.1f", 1e3 * itr.p90) << " mm | " << fmt("%.1f", kDeg * iro.median) << " / "
      << fmt("%.1f", kDeg * iro.p90) << " deg | " << icp_closer << " |\n";
  };
  error_line("**all**", tally(rows, [](const SceneRow&) { return true; }));
  for (const std::string& name : p.objects)
    error_line(name, tally(rows, [&](const SceneRow& r) { return r.object == name; }));

  o << "\nSuccess versus point count:\n\n| points | scenes | robust | best particle | ICP | R only "
       "vs B | B only | R only vs ICP | ICP only |\n|---|--:|---|---|---|--:|--:|--:|--:|\n";
  for (const auto& [lo, hi] : point_bins(run.parameters.options.stereo)) {
    const Tally t = tally(
        rows, [lo = lo, hi = hi](const SceneRow& r) { return r.points >= lo && r.points <= hi; });
    o << "| " << lo;
    if (hi >= 1000000)
      o << "+";
    else
      o << "-" << hi;
    o << " | " << t.scenes;
    for (int m = 0; m < kMethodCount; ++m) o << " | " << rate_text(t.successes[m], t.scenes);
    o << " | " << t.robust_only << " | " << t.best_only << " | " << t.robust_not_icp << " | "
      << t.icp_only << " |\n";
  }

  // Why the top grasps fail at the truth.
  o << "\nFirst test the top grasp fails at the true pose (scenes with a scored grasp):\n\n"
       "| method | success | penetration | no contact | contact timing | force closure |\n"
       "|---|--:|--:|--:|--:|--:|\n";
  for (int m = 0; m < kMethodCount; ++m) {
    std::map<std::string, int> failed;
    int ok = 0;
    for (const SceneRow& r : rows)
      if (r.methods[m].has_grasp) {
        if (r.methods[m].success)
          ++ok;
        else
          ++failed[r.methods[m].failed];
      }
    o << "| " << kMethodNames[m] << " | " << ok;
    for (const char* f : {"penetration", "no contact", "contact timing", "force closure"})
      o << " | " << failed[f];
    o << " |\n";
  }

  o << "\nScenes where the best particle's grasp succeeds and the robust one fails:";
  int lost = 0;
  for (const SceneRow& r : rows)
    if (r.methods[1].success && !r.methods[0].success) {
      o << (lost++ ? ";" : "") << " #" << r.index << " " << r.object << " (" << r.rest << ", "
        << r.points << " points, error " << fmt("%.1f", 1e3 * r.translation_error) << " mm, robust "
        << (r.methods[0].has_grasp ? r.methods[0].failed : std::string("no grasp")) << ")";
    }
  o << (lost ? ".\n" : " none.\n");
  o << "\nScenes where ICP's grasp succeeds and the robust one fails:";
  lost = 0;
  for (const SceneRow& r : rows)
    if (r.methods[kIcp].success && !r.methods[kRobust].success) {
      o << (lost++ ? ";" : "") << " #" << r.index << " " << r.object << " (" << r.rest << ", "
        << r.points << " points, ICP error " << fmt("%.1f", 1e3 * r.icp_translation_error)
        << " mm, robust "
        << (r.methods[kRobust].has_grasp ? r.methods[kRobust].failed : std::string("no grasp"))
        << ")";
    }
  o << (lost ? ".\n" : " none.\n");

  o << "\nMean wall time per scene (s; not reproducible, shared machine):\n\n| stage | s |\n"
       "|---|--:|\n";
  double total = 0.0;
  for (const Stage& s : stages(run.parameters.options.stereo)) {
    const double m = mean_seconds(rows, s);
    total += m;
    o << "| " << s.name << " | " << fmt("%.2f", m) << " |\n";
  }
  o << "| total | " << fmt("%.2f", total) << " |\n";
  return o.str();
}

void write_run(const EvalRun& run, const std::string& dir, const std::string& command) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError("-o", "cannot create the directory " + dir);
  const std::string d = dir + "/";
  for (const char* f : {"rows.csv", "rows.json", "aggregate.json", "timing.json", "results.md"})
    io::check_output_path(d + f);
  io::write_file_atomically(d + "rows.csv", rows_csv(run));
  io::write_file_atomically(d + "rows.json", rows_json(run));
  io::write_file_atomically(d + "aggregate.json", aggregate_json(run));
  io::write_file_atomically(d + "timing.json", timing_json(run));
  io::write_file_atomically(d + "results.md", results_markdown(run, command));
  detail::write_plots(run, dir);
}

namespace {

template <class T>
T field(const ordered_json& j, const char* key, const std::string& file, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw InputError(file, path + key + ": missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(file, path + key + ": wrong type");
  }
}

}  // namespace

EvalRun read_run(const std::string& dir) {
  const std::string file = dir + "/rows.json";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(dir, "not a directory (--merge takes directories written by ugrasp eval)");
  if (!std::filesystem::exists(file, ec))
    throw InputError(file, "missing: not the output of ugrasp eval");
  ordered_json j;
  try {
    j = ordered_json::parse(io::read_text_file(file));
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw InputError(file, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("format", std::string()) != "ugrasp.eval_rows/1")
    throw InputError(file, "format: expected \"ugrasp.eval_rows/1\"");
  EvalRun run;
  const ordered_json& p = j["parameters"];
  run.parameters.seed = field<std::uint64_t>(p, "seed", file, "parameters.");
  run.parameters.scenes = field<int>(p, "scenes", file, "parameters.");
  run.parameters.objects = field<std::vector<std::string>>(p, "objects", file, "parameters.");
  run.parameters.options.representatives = field<int>(p, "representatives", file, "parameters.");
  run.parameters.options.coverage_translation =
      field<double>(p, "coverage_translation_m", file, "parameters.");
  run.parameters.options.coverage_rotation =
      field<double>(p, "coverage_rotation_rad", file, "parameters.");
  // Optional keys: outputs written before --stereo existed are synthetic runs.
  if (p.contains("stereo"))
    run.parameters.options.stereo = field<bool>(p, "stereo", file, "parameters.");
  run.shard_count = field<int>(j, "shard_count", file, "");
  run.shards = field<std::vector<int>>(j, "shards", file, "");
  if (!j.contains("rows") || !j["rows"].is_array()) throw InputError(file, "rows: missing");
  for (std::size_t i = 0; i < j["rows"].size(); ++i) {
    const ordered_json& e = j["rows"][i];
    const std::string at = "rows[" + std::to_string(i) + "].";
    SceneRow r;
    r.index = field<int>(e, "index", file, at);
    r.object = field<std::string>(e, "object", file, at);
    r.rest = field<std::string>(e, "rest", file, at);
    r.points = field<int>(e, "points", file, at);
    r.outliers = field<int>(e, "outliers", file, at);
    r.sigma = field<double>(e, "sigma", file, at);
    r.outlier_fraction = field<double>(e, "outlier_fraction", file, at);
    r.particles = field<int>(e, "particles", file, at);
    r.translation_error = field<double>(e, "translation_error", file, at);
    r.rotation_error = field<double>(e, "rotation_error", file, at);
    r.covered = field<bool>(e, "covered", file, at);
    r.scored = field<int>(e, "scored", file, at);
    r.icp_translation_error = field<double>(e, "icp_translation_error", file, at);
    r.icp_rotation_error = field<double>(e, "icp_rotation_error", file, at);
    r.icp_iterations = field<int>(e, "icp_iterations", file, at);
    if (e.contains("cloud_median_distance"))
      r.cloud_median_distance = field<double>(e, "cloud_median_distance", file, at);
    if (e.contains("too_few_points")) r.too_few_points = field<bool>(e, "too_few_points", file, at);
    if (e.contains("cloud_seconds")) r.cloud_seconds = field<double>(e, "cloud_seconds", file, at);
    const ordered_json methods = field<ordered_json>(e, "methods", file, at);
    for (int m = 0; m < kMethodCount; ++m) {
      const std::string mat = at + "methods." + kMethodNames[m] + ".";
      const ordered_json mo = field<ordered_json>(methods, kMethodNames[m], file, at + "methods.");
      MethodOutcome& o = r.methods[m];
      o.has_grasp = field<bool>(mo, "has_grasp", file, mat);
      o.success = field<bool>(mo, "success", file, mat);
      o.score = field<double>(mo, "score", file, mat);
      o.failed = field<std::string>(mo, "failed", file, mat);
      o.direction = field<std::string>(mo, "direction", file, mat);
      o.plan_seconds = field<double>(mo, "plan_seconds", file, mat);
    }
    r.estimate_seconds = field<double>(e, "estimate_seconds", file, at);
    r.check_seconds = field<double>(e, "check_seconds", file, at);
    r.icp_seconds = field<double>(e, "icp_seconds", file, at);
    if (!run.rows.empty() && r.index <= run.rows.back().index)
      throw InputError(file, at + "index: not ascending");
    run.rows.push_back(std::move(r));
  }
  return run;
}

EvalRun merge_runs(const std::vector<EvalRun>& runs, const std::vector<std::string>& dirs) {
  if (runs.empty()) throw InputError("--merge", "no directory given");
  EvalRun out;
  out.parameters = runs[0].parameters;
  out.shard_count = runs[0].shard_count;
  std::map<int, std::size_t> owner;  // shard K -> run
  std::map<int, SceneRow> rows;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const EvalRun& r = runs[i];
    const std::string file = dirs[i] + "/rows.json";
    if (parameters_json(r.parameters) != parameters_json(out.parameters))
      throw InputError(file, "parameters: differ from those of " + dirs[0] + "/rows.json (" +
                                 parameters_json(r.parameters).dump() + " vs " +
                                 parameters_json(out.parameters).dump() + ")");
    if (r.shard_count != out.shard_count)
      throw InputError(file, "shard_count: " + std::to_string(r.shard_count) + " differs from " +
                                 std::to_string(out.shard_count) + " in " + dirs[0] + "/rows.json");
    for (int k : r.shards) {
      if (owner.count(k))
        throw InputError(file, "shards: shard " + std::to_string(k) + "/" +
                                   std::to_string(r.shard_count) + " is also in " + dirs[owner[k]] +
                                   "/rows.json");
      owner[k] = i;
    }
    for (const SceneRow& row : r.rows) rows[row.index] = row;
  }
  for (const auto& [k, i] : owner) out.shards.push_back(k);
  for (auto& [index, row] : rows) out.rows.push_back(std::move(row));
  return out;
}

}  // namespace ugrasp::eval
