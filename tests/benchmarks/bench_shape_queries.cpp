// Closest and closest-visible point queries per shape, single thread (issue 2 targets: <= 30 ns
// per closest-visible query for primitives, <= 300 ns for a ~150-triangle mesh, <= 1 us for a
// ~5k-triangle mesh). Results are in docs/shapes.md.
//
//   ugrasp_bench_shape_queries --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Three query distributions, in the shape's frame, each with its own viewpoint: a camera 0.3-0.6 m
// away in a random direction (the iCub's reach):
//   seen:   a surface point visible from that viewpoint plus N(0, (5 mm)^2 I) noise -- a stereo
//           point (docs/design.md's sensor model) under a pose hypothesis close to the truth, what
//           the likelihood evaluates most once the Scaling Series has zoomed in;
//   near:   any surface point plus the same noise (half of them behind the object as seen from
//           the viewpoint: a wrong orientation hypothesis);
//   spread: uniform in a ball of twice the bounding radius -- the first, coarse iterations.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "shape/mesh_fixtures.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/shape/any_shape.hpp"

using namespace ugrasp;

namespace {

struct Query {
  Vec3 q, eye;
};

enum class Spread { kSeen, kNear, kSpread };

template <class S>
std::vector<Query> make_queries(const S& shape, Spread spread, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Query> out(4096);
  const Vec3 c = shape.bounding_box().center();
  for (auto& x : out) {
    x.eye = c + rng.unit_vector() * rng.uniform(0.3, 0.6);
    const Vec3 noise = 0.005 * Vec3(rng.normal(), rng.normal(), rng.normal());
    switch (spread) {
      case Spread::kSeen:
        x.q = sample_visible(shape, x.eye, rng).point + noise;
        break;
      case Spread::kNear:
        x.q = shape.sample_surface(rng).point + noise;
        break;
      case Spread::kSpread:
        x.q = c + rng.in_ball(2.0 * shape.bounding_radius());
        break;
    }
  }
  return out;
}

template <class S>
void run(benchmark::State& state, const S& shape, bool visible, Spread spread) {
  const std::vector<Query> queries = make_queries(shape, spread, 42);
  std::size_t i = 0;
  for (auto _ : state) {
    const Query& x = queries[i++ & 4095];
    if (visible) {
      benchmark::DoNotOptimize(shape.closest_visible(x.q, x.eye));
    } else {
      benchmark::DoNotOptimize(shape.closest(x.q));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// The paper's objects (Fig. 8) at iCub-graspable sizes, and two meshes.
const Sphere& ball() {
  static const Sphere s(0.02);
  return s;
}
const Cylinder& glue_stick() {
  static const Cylinder c(0.014, 0.1);  // data/objects/glue_stick.yaml
  return c;
}
const Box& box() {
  static const Box b(0.055, 0.035, 0.085);
  return b;
}
const TriangleMesh& horse() {  // the project's horse (data/objects), 152 triangles, 7 cm long
  static const TriangleMesh m = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  return m;
}
const TriangleMesh& horse_outer() {  // the same with MeshOptions::outer_grid_levels = 2
  static const TriangleMesh m = [] {
    MeshOptions o;
    o.outer_grid_levels = 2;
    return io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj", 1.0, o);
  }();
  return m;
}
const TriangleMesh& duck() {  // Debian assimp-testmodels' COLLADA duck, 4212 triangles, ~8 cm
  static const TriangleMesh m =
      io::read_triangle_mesh(test::kAssimpModels + "/Collada/duck.dae", 0.05);
  return m;
}
const TriangleMesh& icosphere5120() {  // convex, 5120 triangles, radius 4 cm
  static const TriangleMesh m = test::icosphere(4, 0.04);
  return m;
}

template <class S>
void register_shape(const std::string& name, const S& (*get)()) {
  const std::pair<Spread, const char*> spreads[] = {
      {Spread::kSeen, "/seen"}, {Spread::kNear, "/near"}, {Spread::kSpread, "/spread"}};
  for (bool visible : {false, true})
    for (const auto& [spread, tag] : spreads) {
      const std::string label = name + (visible ? "/closest_visible" : "/closest") + tag;
      const Spread which = spread;
      benchmark::RegisterBenchmark(label.c_str(), [get, visible, which](benchmark::State& st) {
        run(st, get(), visible, which);
      });
    }
}

}  // namespace

int main(int argc, char** argv) {
  register_shape<Sphere>("sphere", ball);
  register_shape<Cylinder>("cylinder", glue_stick);
  register_shape<Box>("box", box);
  register_shape<TriangleMesh>("horse152", horse);
  register_shape<TriangleMesh>("horse152_outer2", horse_outer);
  register_shape<TriangleMesh>("duck4212", duck);
  register_shape<TriangleMesh>("icosphere5120", icosphere5120);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
