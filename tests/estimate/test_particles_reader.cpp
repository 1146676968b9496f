// The particles.json reader: a real estimate reads back bit for bit, every bad input is rejected
// with its field named, the shape check, and the parse time of a 20 000-particle file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

using testing::kEye;
using ojson = nlohmann::ordered_json;

// One real estimate of the box (20 points, 10 % outliers), shared by the tests.
struct BoxEstimate {
  Box box{0.055, 0.035, 0.085};
  PoseEstimate est;
  ParticlesFileContext ctx;
  std::string text;
};

const BoxEstimate& box_estimate() {
  static const BoxEstimate* cached = [] {
    auto* b = new BoxEstimate;
    Rng rng(5);
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = 20;
    o.outlier_fraction = 0.1;
    o.seed = 8;
    const auto cloud = synth::make_synthetic_cloud(b->box, truth, kEye, o);
    b->ctx.shape = "data/objects/box.yaml";
    b->ctx.shape_description = describe(b->box);
    b->ctx.cloud = "cloud.ply";
    b->ctx.viewpoint = kEye;
    b->ctx.options.series.seed = 31;
    b->est = estimate_pose(b->box, cloud.points, kEye, b->ctx.options);
    b->text = particles_json(b->est, b->ctx);
    return b;
  }();
  return *cached;
}

// A small valid file: three particles of weights 0.5, 0.3, 0.2 in two clusters.
std::string small_file() {
  PoseEstimate est;
  const double w[3] = {0.5, 0.3, 0.2};
  for (int i = 0; i < 3; ++i) {
    Particle p;
    p.pose = Pose(Quat(Eigen::AngleAxisd(0.2 * i, Vec3(1, 2, 3).normalized())),
                  Vec3(0.01 * i, -0.2, 0.1));
    p.weight = w[i];
    p.log_likelihood = -1.5 * i;
    est.series.particles.push_back(p);
  }
  est.series.best = est.series.particles[0];
  est.analysis.cluster_of = {0, 0, 1};
  est.analysis.clusters.resize(2);
  est.analysis.clusters[0].kept = true;
  est.analysis.clusters[0].size = 2;
  est.analysis.clusters[0].weight = 0.8;
  est.analysis.clusters[1].size = 1;
  est.analysis.clusters[1].weight = 0.2;
  ParticlesFileContext ctx;
  ctx.shape = "box:0.1,0.2,0.3";
  ctx.shape_description = "box:0.1,0.2,0.3";
  return particles_json(est, ctx);
}

std::string mutate(const std::function<void(ojson&)>& edit) {
  ojson j = ojson::parse(small_file());
  edit(j);
  return j.dump(1);
}

// The message of the InputError `text` raises ("" if it parses, "other: ..." for any other
// exception).
std::string rejection(const std::string& text) {
  try {
    parse_particles_json(text, "particles.json");
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other: ") + e.what();
  }
  return "";
}

TEST(ParticlesReader, RealEstimateReadsBackBitForBit) {
  const BoxEstimate& b = box_estimate();
  const double t0 = monotonic_seconds();
  const ParticleFile f = parse_particles_json(b.text, "particles.json");
  const double seconds = monotonic_seconds() - t0;
  const std::vector<Particle>& ps = b.est.series.particles;
  ASSERT_EQ(f.particles.size(), ps.size());
  ASSERT_GT(ps.size(), 1000u);
  double sum = 0.0;
  for (const Particle& p : ps) sum += p.weight;
  std::printf(
      "box estimate: %zu particles, file %zu bytes, read in %.1f ms; weights sum - 1 = "
      "%.3g\n",
      ps.size(), b.text.size(), seconds * 1e3, sum - 1.0);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Particle& a = ps[i];
    const Particle& r = f.particles[i];
    bool same = a.weight == r.weight && a.log_likelihood == r.log_likelihood;
    for (int k = 0; k < 3; ++k) same = same && a.pose.translation[k] == r.pose.translation[k];
    for (int k = 0; k < 4; ++k)
      same = same && a.pose.rotation.coeffs()[k] == r.pose.rotation.coeffs()[k];
    same = same && f.cluster[i] == b.est.analysis.cluster_of[i];
    mismatches += !same;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(f.best.weight, b.est.series.best.weight);
  EXPECT_EQ(f.best.pose.translation, b.est.series.best.pose.translation);
  EXPECT_EQ(f.best.pose.rotation.coeffs(), b.est.series.best.pose.rotation.coeffs());
  EXPECT_EQ(f.mean.translation, b.est.analysis.mean.translation);
  EXPECT_EQ(f.mean.rotation.coeffs(), b.est.analysis.mean.rotation.coeffs());
  EXPECT_EQ(f.mean_covariance, b.est.analysis.covariance);
  EXPECT_EQ(f.ready_to_grasp, b.est.analysis.readiness.ready);
  EXPECT_EQ(f.readiness_reason, b.est.analysis.readiness.reason);
  EXPECT_EQ(f.kept_weight, b.est.analysis.kept_weight);
  EXPECT_EQ(f.shape, "data/objects/box.yaml");
  EXPECT_EQ(f.shape_description, "box:0.055,0.035,0.085");
  EXPECT_EQ(f.cloud, "cloud.ply");
  EXPECT_EQ(f.viewpoint, kEye);
  EXPECT_EQ(f.seed, 31u);
  EXPECT_EQ(f.rotation_fold, RotationFold::kNone);
  EXPECT_EQ(f.final_radius.translation, b.est.series.final_radius.translation);
  EXPECT_EQ(f.final_radius.rotation, b.est.series.final_radius.rotation);
  ASSERT_EQ(f.clusters.size(), b.est.analysis.clusters.size());
  double kept = 0.0;
  for (std::size_t i = 0; i < f.particles.size(); ++i) {
    EXPECT_EQ(f.kept(i), f.cluster[i] >= 0 && b.est.analysis.clusters[f.cluster[i]].kept);
    if (f.kept(i)) kept += f.particles[i].weight;
  }
  EXPECT_NEAR(kept, f.kept_weight, 1e-9);
  // The check can fail: one particle moved by one ulp is seen.
  std::string moved = b.text;
  const std::size_t at = moved.find("\"weight\":", moved.find("\"particles\"")) + 9;
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = moved.find(',', at);
  const double w0 = std::stod(moved.substr(at, end - at));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", std::nextafter(w0, 1.0));
  moved.replace(at, end - at, buf);
  EXPECT_NE(parse_particles_json(moved, "x").particles[0].weight, ps[0].weight);
}

TEST(ParticlesReader, ReadsTheFileFromDisk) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ugrasp_particles_reader_" + std::to_string(::getpid()) + ".json"))
                               .string();
  {
    std::ofstream out(path, std::ios::binary);
    out << small_file();
  }
  const ParticleFile f = read_particles_file(path);
  std::filesystem::remove(path);
  EXPECT_EQ(f.path, path);
  ASSERT_EQ(f.particles.size(), 3u);
  EXPECT_EQ(f.particles[1].weight, 0.3);
  EXPECT_EQ(f.cluster[2], 1);
  EXPECT_TRUE(f.kept(0));
  EXPECT_FALSE(f.kept(2));
  try {
    read_particles_file(path);
    FAIL() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open the file for reading");
  }
}

TEST(ParticlesReader, RejectsBadInputNamingTheField) {
  ASSERT_EQ(rejection(small_file()), "");  // the unmutated file parses
  struct Case {
    const char* what;
    std::string text;
    std::string expected;  // a substring of the message
  };
  const std::string full = small_file();
  const Case cases[] = {
      {"another format", mutate([](ojson& j) { j["format"] = "ugrasp.particles/2"; }),
       "particles.json: format: \"ugrasp.particles/2\" is not \"ugrasp.particles/1\""},
      {"no format", mutate([](ojson& j) { j.erase("format"); }), "format: missing field"},
      {"weights sum to 0.9", mutate([](ojson& j) {
         for (auto& p : j["particles"]) p["weight"] = p["weight"].get<double>() * 0.9;
       }),
       "particles[].weight: the weights sum to 0.9"},
      {"negative weight", mutate([](ojson& j) { j["particles"][2]["weight"] = -0.1; }),
       "particles.json: particles[2].weight: -0.1 is negative"},
      {"NaN written as null", mutate([](ojson& j) { j["particles"][1]["position"][1] = nullptr; }),
       "particles[1].position[1]: null is not a finite number"},
      {"null weight", mutate([](ojson& j) { j["particles"][0]["weight"] = nullptr; }),
       "particles[0].weight: null"},
      {"missing orientation", mutate([](ojson& j) { j["particles"][2].erase("orientation"); }),
       "particles[2].orientation: missing field"},
      {"short orientation", mutate([](ojson& j) { j["particles"][0]["orientation"].erase(3); }),
       "particles[0].orientation: expected an array of 4 numbers"},
      {"zero quaternion", mutate([](ojson& j) {
         j["particles"][1]["orientation"] = {0.0, 0.0, 0.0, 0.0};
       }),
       "particles[1].orientation: the quaternion has zero norm"},
      {"string coordinate", mutate([](ojson& j) { j["particles"][0]["position"][0] = "0.1"; }),
       "particles[0].position[0]: expected a number, got string"},
      {"truncated file", full.substr(0, full.size() / 2), "not valid JSON at line "},
      {"empty particles", mutate([](ojson& j) { j["particles"] = ojson::array(); }),
       "particles: the list is empty"},
      {"not sorted", mutate([](ojson& j) { std::swap(j["particles"][0], j["particles"][2]); }),
       "particles[1].weight: 0.3 is larger than the previous particle's 0.2"},
      {"cluster out of range", mutate([](ojson& j) { j["particles"][1]["cluster"] = 2; }),
       "particles[1].cluster: 2 is not an integer in [-1, 2)"},
      {"missing best", mutate([](ojson& j) { j.erase("best"); }), "best: missing field"},
      {"missing shape description",
       mutate([](ojson& j) { j["parameters"].erase("shape_description"); }),
       "parameters.shape_description: missing field"},
      {"bad fold", mutate([](ojson& j) { j["rotation_fold"] = "twist"; }),
       "rotation_fold: \"twist\" is not none, axis or isotropic"},
      {"short covariance", mutate([](ojson& j) { j["mean"]["covariance"][3].erase(5); }),
       "mean.covariance[3]: expected an array of 6 numbers"},
      {"top-level array", "[1, 2]", "expected a JSON object at the top level"},
  };
  for (const Case& c : cases) {
    const std::string msg = rejection(c.text);
    EXPECT_NE(msg.find(c.expected), std::string::npos)
        << c.what << ": got \"" << msg << "\", expected \"" << c.expected << "\"";
    EXPECT_EQ(msg.rfind("particles.json: ", 0), 0u) << c.what << ": " << msg;
  }
  // The truncated file's message gives the line, the column and the byte.
  const std::string trunc = rejection(full.substr(0, 40));
  EXPECT_NE(trunc.find("(byte 40)"), std::string::npos) << trunc;
}

// Whether nlohmann::json accepts `text` as JSON: the oracle for the reader's own syntax checks.
bool nlohmann_accepts(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    return !j.is_discarded();
  } catch (const nlohmann::json::exception&) {
    return false;  // parse_error, or out_of_range for a number too large for a double
  }
}

// A file truncated anywhere, or with one byte replaced, inserted or deleted, is either read (and
// then valid) or rejected with an InputError, never anything else; the reader calls it "not
// valid JSON" exactly when nlohmann::json rejects it too; both outcomes occur.
TEST(ParticlesReader, CorruptedFilesGiveInputErrors) {
  const std::string full = small_file();
  int parsed = 0, rejected = 0, syntax = 0, other = 0, disagree = 0;
  const std::size_t last_brace = full.rfind('}');
  for (std::size_t cut = 0; cut <= last_brace; cut += 7) {
    const std::string msg = rejection(full.substr(0, cut));
    (msg.empty() ? parsed : msg.rfind("other: ", 0) == 0 ? other : rejected)++;
  }
  EXPECT_EQ(parsed, 0);  // every prefix without the closing brace is incomplete JSON
  Rng rng(12);
  const char bytes[] = {'0', '9', '-',  '.', 'e',  '"',  ',',    ']',    '}',
                        ' ', 'x', '\\', 'u', '\0', '\n', '\x80', '\xC3', '\xFF',
                        '{', '[', ':',  'n', '+',  'E',  '1',    '\t',   'a'};
  for (int trial = 0; trial < 6000; ++trial) {
    std::string text = full;
    const std::size_t at = rng.below(text.size());
    const char b = bytes[rng.below(sizeof bytes)];
    switch (trial % 3) {
      case 0:
        text[at] = b;
        break;
      case 1:
        text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), b);
        break;
      default:
        text.erase(at, 1);
    }
    const std::string msg = rejection(text);
    const bool not_json = msg.find(": not valid JSON") != std::string::npos;
    // nlohmann::json's lexer takes a NUL byte for the end of input, so it accepts a NUL after
    // the top-level object, which RFC 8259 (and the reader) reject: not a disagreement.
    const std::size_t close = text.rfind('}');
    const bool nul_after_end =
        close != std::string::npos && text.find('\0', close) != std::string::npos;
    if (not_json == nlohmann_accepts(text) && msg.find("duplicate") == std::string::npos &&
        !nul_after_end) {
      if (++disagree <= 5) ADD_FAILURE() << "nlohmann and the reader disagree on: " << msg;
    }
    if (msg.empty()) {
      const ParticleFile f = parse_particles_json(text, "x");
      double sum = 0.0;
      for (const Particle& p : f.particles) {
        EXPECT_GE(p.weight, 0.0);
        EXPECT_NEAR(p.pose.rotation.norm(), 1.0, 1e-15);
        sum += p.weight;
      }
      EXPECT_NEAR(sum, 1.0, 1e-15);
      ++parsed;
    } else if (msg.rfind("other: ", 0) == 0) {
      ++other;
      ADD_FAILURE() << msg;
    } else {
      ++rejected;
      syntax += not_json;
    }
  }
  std::printf("corrupted small files: %d read, %d rejected (%d as not JSON), %d other\n", parsed,
              rejected, syntax, other);
  EXPECT_EQ(other, 0);
  EXPECT_EQ(disagree, 0);
  EXPECT_GT(parsed, 200);
  EXPECT_GT(syntax, 1000);
  EXPECT_GT(rejected - syntax, 200);  // valid JSON, wrong content
}

// The syntax errors the reader reports itself, each with its position.
TEST(ParticlesReader, SyntaxErrorsGiveThePosition) {
  const std::string full = small_file();
  const struct {
    std::string text, expected;
  } cases[] = {
      {"{\"a\": 01}", "line 1, column 8 (byte 7): expected ',' or '}' after an object member"},
      {"{\"a\": 1.}", "line 1, column 9 (byte 8): invalid number: expected a digit after '.'"},
      {"{\"a\": -}", "invalid number: expected a digit"},
      {"{\"a\": [1, 2,]}", "line 1, column 13 (byte 12): unexpected character ']'"},
      {"{\"a\": 1,\n \"a\": 2}", "line 2, column 2 (byte 10): duplicate key \"a\""},
      {"{\"a\": \"\\q\"}", "invalid escape in a string"},
      {"{\"a\": \"\xC3\x28\"}", "invalid UTF-8 in a string"},
      {"{\"a\": \"\\ud800\"}", "a high surrogate must be followed by a low one"},
      {"{\"a\": 1e999}", "number 1e999 is too large for a double"},
      {"{\"a\": tru}", "unexpected character 't'"},
      {"{\"a\": 1} x", "unexpected text after the top-level object"},
      {std::string(100, '['), "nesting deeper than 64"},
      {"", "line 1, column 1 (byte 0): unexpected end of input"},
  };
  for (const auto& c : cases) {
    const std::string msg = rejection(c.text);
    EXPECT_NE(msg.find("particles.json: not valid JSON at line "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expected), std::string::npos)
        << "got \"" << msg << "\", expected \"" << c.expected << "\"";
    EXPECT_FALSE(nlohmann_accepts(c.text) && msg.find("duplicate") == std::string::npos) << msg;
  }
  // A repeated particle field is rejected too; escapes and UTF-8 in strings are decoded.
  std::string twice = full;
  twice.replace(twice.find("\"weight\":"), 9, "\"weight\":0.5,\"weight\":");
  EXPECT_NE(rejection(twice).find("particles[0].weight: duplicate field"), std::string::npos)
      << rejection(twice);
  const std::string unicode =
      mutate([](ojson& j) { j["parameters"]["cloud"] = "caf\u00e9 \U0001F600 \"x\"\n"; });
  EXPECT_EQ(parse_particles_json(unicode, "x").cloud, "caf\u00e9 \U0001F600 \"x\"\n");
  std::string escaped = full;
  escaped.replace(escaped.find("\"cloud\": \"\""), 11, "\"cloud\": \"\\u00e9\\ud83d\\ude00\\/\"");
  EXPECT_EQ(parse_particles_json(escaped, "x").cloud, "\u00e9\U0001F600/");
}

// Weights within 1e-9 of summing to 1 are renormalised; a non-unit quaternion is normalised.
TEST(ParticlesReader, RenormalisesWithinTheTolerance) {
  const double scale = 1.0 + 5e-10;
  const ParticleFile f =
      parse_particles_json(mutate([&](ojson& j) {
                             for (auto& p : j["particles"])
                               p["weight"] = p["weight"].get<double>() * scale;
                             j["best"]["weight"] = 0.5 * scale;
                             j["particles"][0]["orientation"] = {2.0, 0.0, 0.0, 0.0};
                           }),
                           "particles.json");
  double sum = 0.0;
  for (const Particle& p : f.particles) sum += p.weight;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_NEAR(f.particles[1].weight, 0.3, 1e-15);
  EXPECT_NEAR(f.best.weight, 0.5, 1e-15);
  EXPECT_EQ(f.particles[0].pose.rotation.coeffs(), Quat::Identity().coeffs());
  // 2e-9 off is rejected.
  const std::string msg = rejection(mutate([](ojson& j) {
    for (auto& p : j["particles"]) p["weight"] = p["weight"].get<double>() * (1.0 + 2e-9);
  }));
  EXPECT_NE(msg.find("particles[].weight: the weights sum to 1.000000002"), std::string::npos)
      << msg;
}

TEST(ParticlesReader, ShapeCheck) {
  const BoxEstimate& b = box_estimate();
  const ParticleFile f = parse_particles_json(b.text, "particles.json");
  EXPECT_NO_THROW(check_particles_shape(f, describe(Box(0.055, 0.035, 0.085)), "--shape"));
  try {
    check_particles_shape(f, describe(Box(0.055, 0.035, 0.086)), "--shape");
    FAIL() << "a different box was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--shape: the shape is \"box:0.055,0.035,0.086\" but particles.json was estimated "
              "for \"box:0.055,0.035,0.085\" (parameters.shape_description)");
  }
  EXPECT_THROW(check_particles_shape(f, describe(Sphere(0.02)), "--shape"), InputError);
}

// 20 000 particles (~3 MB): the parse time (printed; docs/estimate.md quotes it).
TEST(ParticlesReader, ParsesTwentyThousandParticlesQuickly) {
  PoseEstimate est;
  Rng rng(3);
  const std::size_t n = 20000;
  double total = 0.0;
  std::vector<double> w(n);
  for (double& x : w) total += (x = std::exp(-8.0 * rng.uniform()));
  std::sort(w.begin(), w.end(), std::greater<>());
  for (std::size_t i = 0; i < n; ++i) {
    Particle p;
    p.pose = Pose(rng.rotation(), Vec3(rng.uniform(-0.5, 0), rng.uniform(-0.2, 0.2), 0.1));
    p.weight = w[i] / total;
    p.log_likelihood = -40.0 * rng.uniform();
    est.series.particles.push_back(p);
  }
  est.series.best = est.series.particles[0];
  est.analysis.cluster_of.assign(n, 0);
  est.analysis.clusters.resize(1);
  const std::string text = particles_json(est, ParticlesFileContext{});
  double best = 1e9;
  std::size_t count = 0;
  for (int rep = 0; rep < 5; ++rep) {
    const double t0 = monotonic_seconds();
    count = parse_particles_json(text, "big.json").particles.size();
    best = std::min(best, monotonic_seconds() - t0);
  }
  std::printf("parse of %zu particles, %.2f MB: %.1f ms (best of 5)\n", count,
              static_cast<double>(text.size()) / 1e6, best * 1e3);
  EXPECT_EQ(count, n);
  EXPECT_LT(best, 0.1);  // regression guard; 20-42 ms measured on the shared 2 cores
}

}  // namespace
}  // namespace ugrasp::estimate
