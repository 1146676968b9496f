// Point-cloud parsing/writing throughput and synthetic-cloud generation time (docs/io.md,
// docs/synth.md). Single thread; parsing from memory so that the disk is not measured.
#include <benchmark/benchmark.h>

#include <string>

#include "ugrasp/core/random.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace {

using namespace ugrasp;

PointCloud make_cloud(std::size_t n) {
  Rng rng(3);
  PointCloud c;
  c.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    c.points.emplace_back(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
  return c;
}

void parse_bench(benchmark::State& state, io::CloudFormat format, bool binary) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  io::CloudWriteOptions o;
  o.binary = binary;
  const std::string bytes = io::format_point_cloud(make_cloud(n), format, o);
  for (auto _ : state) {
    PointCloud c = io::parse_point_cloud(bytes, format, "bench");
    benchmark::DoNotOptimize(c.points.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

void BM_ParsePlyBinary(benchmark::State& s) { parse_bench(s, io::CloudFormat::kPly, true); }
void BM_ParsePlyAscii(benchmark::State& s) { parse_bench(s, io::CloudFormat::kPly, false); }
void BM_ParsePcdBinary(benchmark::State& s) { parse_bench(s, io::CloudFormat::kPcd, true); }
void BM_ParsePcdAscii(benchmark::State& s) { parse_bench(s, io::CloudFormat::kPcd, false); }
void BM_ParseXyz(benchmark::State& s) { parse_bench(s, io::CloudFormat::kXyz, false); }
BENCHMARK(BM_ParsePlyBinary)->Arg(100000);
BENCHMARK(BM_ParsePlyAscii)->Arg(100000);
BENCHMARK(BM_ParsePcdBinary)->Arg(100000);
BENCHMARK(BM_ParsePcdAscii)->Arg(100000);
BENCHMARK(BM_ParseXyz)->Arg(100000);

void BM_FormatPlyBinary(benchmark::State& state) {
  const PointCloud c = make_cloud(100000);
  for (auto _ : state) {
    std::string s = io::format_point_cloud(c, io::CloudFormat::kPly);
    benchmark::DoNotOptimize(s.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 100000));
}
BENCHMARK(BM_FormatPlyBinary);

void BM_FormatPlyAscii(benchmark::State& state) {
  const PointCloud c = make_cloud(100000);
  io::CloudWriteOptions o;
  o.binary = false;
  for (auto _ : state) {
    std::string s = io::format_point_cloud(c, io::CloudFormat::kPly, o);
    benchmark::DoNotOptimize(s.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 100000));
}
BENCHMARK(BM_FormatPlyAscii);

// The paper's regime: 20 points, 10 % outliers, a front-face bias, sigma 5 mm.
const Pose kPose(Quat(Eigen::AngleAxisd(0.3, Vec3(0.2, -0.4, 1).normalized())),
                 Vec3(-0.35, 0.02, -0.1));
const Vec3 kViewpoint = kPose * Vec3(0.3, 0.12, 0.25);

synth::SynthOptions paper_options(std::uint64_t seed) {
  synth::SynthOptions o;
  o.points = 20;
  o.outlier_fraction = 0.1;
  o.bias.direction = Vec3::UnitX();
  o.bias.direction_strength = 3;
  o.seed = seed;
  return o;
}

void BM_SynthBox20(benchmark::State& state) {
  const Box box(0.055, 0.035, 0.085);
  std::uint64_t seed = 1;
  for (auto _ : state) {
    auto c = synth::make_synthetic_cloud(box, kPose, kViewpoint, paper_options(seed++));
    benchmark::DoNotOptimize(c.points.data());
  }
}
BENCHMARK(BM_SynthBox20)->Unit(benchmark::kMicrosecond);

void synth_horse(benchmark::State& state, bool occlusion) {
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  std::uint64_t seed = 1;
  for (auto _ : state) {
    synth::SynthOptions o = paper_options(seed++);
    o.occlusion = occlusion;
    auto c = synth::make_synthetic_cloud(horse, kPose, kViewpoint, o);
    benchmark::DoNotOptimize(c.points.data());
  }
}
void BM_SynthHorse20(benchmark::State& s) { synth_horse(s, true); }
void BM_SynthHorse20NoOcclusion(benchmark::State& s) { synth_horse(s, false); }
BENCHMARK(BM_SynthHorse20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SynthHorse20NoOcclusion)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
