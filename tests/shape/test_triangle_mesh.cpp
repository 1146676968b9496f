// TriangleMesh: exact queries against brute force over all triangles, construction (welding,
// cleaning, orientation), sampling, and bad input (mesh files: tests/io/test_mesh_file.cpp).
#include <gtest/gtest.h>

#include "shape/mesh_fixtures.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/shape/any_shape.hpp"

using namespace ugrasp;
using namespace ugrasp::test;

static_assert(Shape<TriangleMesh>);

namespace {

// Distance from x to triangle i of m (0 when x lies on it).
double distance_to_triangle(const TriangleMesh& m, int i, const Vec3& x) {
  const auto& t = m.triangles()[i];
  const auto& v = m.vertices();
  return (reference_closest_on_triangle(x, v[t[0]], v[t[1]], v[t[2]]) - x).norm();
}

// Queries near the surface (as the likelihood asks late in the Scaling Series) and spread over
// a ball twice the bounding radius (early on); viewpoints from near to far.
void check_against_brute_force(const TriangleMesh& m, int queries, std::uint64_t seed) {
  Rng rng(seed);
  const double R = m.bounding_radius();
  const Vec3 c = m.bounding_box().center();
  int visible_found = 0;
  for (int k = 0; k < queries; ++k) {
    Vec3 q;
    if (k % 2 == 0) {
      q = m.sample_surface(rng).point + rng.in_ball(0.1 * R);
    } else {
      q = c + rng.in_ball(2.0 * R);
    }
    const Vec3 eye = c + rng.unit_vector() * R * std::exp(rng.uniform(0.2, 3.0));

    const BruteResult all = brute_force(m, q, nullptr);
    const MeshHit hit = m.closest_hit(q);
    ASSERT_TRUE(hit.surface.found);
    ASSERT_GE(hit.triangle, 0);
    EXPECT_NEAR((hit.surface.point - q).norm(), all.distance, 1e-9) << m.source() << " k=" << k;
    EXPECT_LT(distance_to_triangle(m, hit.triangle, hit.surface.point), 1e-12);
    EXPECT_EQ(hit.surface.normal, m.face_normals()[hit.triangle]);

    const BruteResult vis = brute_force(m, q, &eye);
    const MeshHit vh = m.closest_visible_hit(q, eye);
    ASSERT_EQ(vh.surface.found, vis.triangle >= 0) << m.source() << " k=" << k;
    if (!vh.surface.found) continue;
    ++visible_found;
    EXPECT_NEAR((vh.surface.point - q).norm(), vis.distance, 1e-9) << m.source() << " k=" << k;
    EXPECT_LT(distance_to_triangle(m, vh.triangle, vh.surface.point), 1e-12);
    EXPECT_EQ(vh.surface.normal, m.face_normals()[vh.triangle]);
    const Vec3 a = m.vertices()[m.triangles()[vh.triangle][0]];
    EXPECT_GT(vh.surface.normal.dot(eye - a), 0.0);  // its triangle faces the viewpoint
  }
  EXPECT_GT(visible_found, queries * 9 / 10);
}

TriangleMesh cube_soup(double s, bool inward) {
  // 12 triangles with their own 36 vertices, as an STL file stores them.
  const double h = 0.5 * s;
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};  // outward
  std::vector<Vec3> v;
  std::vector<TriangleMesh::Triangle> t;
  for (const auto& q : quads) {
    for (const auto& tri : {std::array<int, 3>{q[0], q[1], q[2]}, {q[0], q[2], q[3]}}) {
      const int b = static_cast<int>(v.size());
      for (int k : tri) v.push_back(corners[k]);
      t.push_back(inward ? TriangleMesh::Triangle{b, b + 2, b + 1}
                         : TriangleMesh::Triangle{b, b + 1, b + 2});
    }
  }
  return TriangleMesh(std::move(v), std::move(t), "cube");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no throw";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Queries

TEST(MeshQueries, BumpyBlobMatchesBruteForce) {
  const TriangleMesh m = blob(10, 9, 0.03, 0.25, "blob");
  ASSERT_EQ(m.num_triangles(), 160u);
  ASSERT_TRUE(m.report().closed());
  check_against_brute_force(m, 4000, 1);
}

TEST(MeshQueries, ProjectHorseMatchesBruteForce) {
  const TriangleMesh m = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  ASSERT_EQ(m.num_triangles(), 152u);
  check_against_brute_force(m, 4000, 7);
}

TEST(MeshQueries, IcosphereMatchesBruteForce) {
  const TriangleMesh m = icosphere(3, 0.05);
  ASSERT_EQ(m.num_triangles(), 1280u);
  check_against_brute_force(m, 2000, 2);
}

TEST(MeshQueries, RealMeshesMatchBruteForce) {
  // Closed (duck), open with holes (bunny), many open parts (spider).
  for (const std::string& path : {kAssimpModels + "/Collada/duck.dae", kOpenCvBunny,
                                  kAssimpModels + "/STL/Spider_binary.stl"}) {
    SCOPED_TRACE(path);
    check_against_brute_force(io::read_triangle_mesh(path), 1000, 3);
  }
}

TEST(MeshQueries, QueriesOnTheSurfaceAndFarAway) {
  // On vertices, edge midpoints and face centroids the distance is 0; far away it is exact too.
  const TriangleMesh m = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  const auto& v = m.vertices();
  Rng rng(11);
  for (std::size_t i = 0; i < m.num_triangles(); ++i) {
    const auto& t = m.triangles()[i];
    for (const Vec3& x :
         {v[t[0]], Vec3(0.5 * (v[t[0]] + v[t[1]])), Vec3((v[t[0]] + v[t[1]] + v[t[2]]) / 3.0)}) {
      EXPECT_LT((m.closest(x).point - x).norm(), 1e-12);
      const Vec3 eye = x + m.face_normals()[i] * 0.3;  // this face is seen from here
      EXPECT_LT((m.closest_visible(x, eye).point - x).norm(), 1e-12);
    }
  }
  for (int k = 0; k < 200; ++k) {
    const Vec3 q = rng.unit_vector() * rng.uniform(1.0, 100.0), eye = rng.unit_vector() * 0.5;
    EXPECT_NEAR((m.closest(q).point - q).norm(), brute_force(m, q, nullptr).distance, 1e-9);
    EXPECT_NEAR((m.closest_visible(q, eye).point - q).norm(), brute_force(m, q, &eye).distance,
                1e-9);
  }
}

TEST(MeshQueries, OffsetTinyAndSliverMeshesMatchBruteForce) {
  // Far from the origin (float coordinates there have 8 mm spacing), tiny (0.1 mm), and made of
  // needle-like triangles (aspect ratio ~1e5): the float filter must never lose the answer.
  const TriangleMesh base = blob(10, 9, 0.03, 0.25);
  std::vector<Vec3> shifted = base.vertices();
  for (Vec3& p : shifted) p += Vec3(1e5, -2e5, 3e4);
  check_against_brute_force(TriangleMesh(shifted, base.triangles(), "offset"), 500, 12);
  check_against_brute_force(base.scaled(1e-3), 500, 13);
  std::vector<Vec3> fan{{0, 0, 0}};
  std::vector<TriangleMesh::Triangle> tris;
  const int spokes = 400;
  for (int i = 0; i <= spokes; ++i) {  // a thin fan: triangles 1e-5 rad wide, 5 cm long
    const double a = 1e-5 * i;
    fan.push_back(Vec3(0.05 * std::cos(a), 0.05 * std::sin(a), 0.001 * std::sin(40.0 * i)));
    if (i > 0) tris.push_back({0, i, i + 1});
  }
  check_against_brute_force(TriangleMesh(fan, tris, "slivers"), 500, 14);
}

TEST(MeshQueries, CandidateGridAndTreeAgreeWithBruteForce) {
  // Small meshes answer most queries near the surface from the candidate grid; without it, from
  // the tree alone. Both are exact.
  for (const TriangleMesh& base :
       {io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj"), blob(10, 9, 0.03, 0.25),
        io::read_triangle_mesh(test::kAssimpModels + "/OBJ/box.obj", 0.05)}) {
    MeshOptions tree_only;
    tree_only.candidate_grid = false;
    const TriangleMesh tree(base.vertices(), base.triangles(), "tree", tree_only);
    check_against_brute_force(tree, 1000, 15);
    Rng rng(16);
    const double R = base.bounding_radius();
    for (int k = 0; k < 20000; ++k) {
      // Mostly within the grid (which reaches a quarter of the largest side beyond the box).
      const Vec3 q = k % 2 ? Vec3(base.sample_surface(rng).point + rng.in_ball(0.3 * R))
                           : Vec3(rng.in_ball(1.5 * R));
      const Vec3 eye = rng.unit_vector() * rng.uniform(2 * R, 20 * R);
      EXPECT_NEAR((base.closest(q).point - q).norm(), (tree.closest(q).point - q).norm(), 1e-12);
      const SurfacePoint a = base.closest_visible(q, eye), b = tree.closest_visible(q, eye);
      ASSERT_EQ(a.found, b.found);
      if (a.found) {
        EXPECT_NEAR((a.point - q).norm(), (b.point - q).norm(), 1e-12) << k;
      }
    }
  }
}

TEST(MeshQueries, OuterGridLevelsAnswerFarQueriesExactly) {
  // Beyond the finest grid level (the box grown by 15 % of its largest side) the coarser levels,
  // out to 1.5 and 3 radii, answer: check that they do, and that their answers are the brute-force
  // ones, for closest and closest-visible queries and viewpoints from near to far (and beyond the
  // last level, from the tree). The outer levels are opt-in (MeshOptions::outer_grid_levels).
  MeshOptions outer;
  outer.outer_grid_levels = 2;
  const TriangleMesh blob_mesh = blob(10, 9, 0.03, 0.25);
  for (const TriangleMesh& m :
       {io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj", 1.0, outer),
        TriangleMesh(blob_mesh.vertices(), blob_mesh.triangles(), "blob", outer)}) {
    SCOPED_TRACE(m.source());
    Rng rng(21);
    const Vec3 c = m.bounding_box().center();
    double R = 0.0;  // radius about the box centre, as the grid measures it
    for (const Vec3& v : m.vertices()) R = std::max(R, (v - c).norm());
    Eigen::AlignedBox3d fine = m.bounding_box();
    const double margin = 0.15 * fine.sizes().maxCoeff();
    fine.min().array() -= margin;
    fine.max().array() += margin;
    int per_level[4] = {0, 0, 0, 0}, outside_fine = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vec3 q = c + rng.unit_vector() * R * rng.uniform(0.8, 4.0);
      const Vec3 eye = k % 3 == 0
                           ? Vec3(q + rng.unit_vector() * R * rng.uniform(0.1, 2.0))
                           : Vec3(c + rng.unit_vector() * R * std::exp(rng.uniform(0.2, 3.0)));
      const int level = m.candidate_grid_level(q);
      ASSERT_GE(level, -1);
      ASSERT_LE(level, 2);
      ++per_level[level + 1];
      if (!fine.contains(q)) {
        ++outside_fine;
        EXPECT_NE(level, 0);
      }
      // Inside the 3-radius cube every cell is listed by some level.
      if ((q - c).cwiseAbs().maxCoeff() < 2.99 * R) {
        EXPECT_GE(level, 0) << k;
      }
      EXPECT_NEAR((m.closest(q).point - q).norm(), brute_force(m, q, nullptr).distance, 1e-9) << k;
      const BruteResult vis = brute_force(m, q, &eye);
      const SurfacePoint vp = m.closest_visible(q, eye);
      ASSERT_EQ(vp.found, vis.triangle >= 0) << k;
      if (vp.found) {
        EXPECT_NEAR((vp.point - q).norm(), vis.distance, 1e-9) << k;
      }
    }
    EXPECT_GT(outside_fine, 2000);
    EXPECT_GT(per_level[2], 500);  // level 1
    EXPECT_GT(per_level[3], 500);  // level 2
    EXPECT_GT(per_level[0], 50);   // the tree, beyond 3 radii along an axis
    // Far beyond every level, and without the grid, the tree answers.
    EXPECT_EQ(m.candidate_grid_level(c + Vec3(10.0 * R, 0.0, 0.0)), -1);
    MeshOptions tree_only;
    tree_only.candidate_grid = false;
    const TriangleMesh tree(m.vertices(), m.triangles(), "tree", tree_only);
    EXPECT_EQ(tree.candidate_grid_level(c + Vec3(2.0 * R, 0.0, 0.0)), -1);
    EXPECT_EQ(tree.candidate_grid_level(m.vertices()[0]), -1);
    EXPECT_EQ(m.candidate_grid_level(m.vertices()[0]), 0);
    EXPECT_GT(m.index_bytes(), tree.index_bytes() + 1000000);  // the grid's lists
  }
}

TEST(MeshQueries, LeafSizesGiveTheSameAnswers) {
  Rng rng(4);
  std::vector<TriangleMesh> variants;
  const TriangleMesh base = blob(16, 12, 0.04, 0.3);
  for (int leaf : {1, 2, 8, 16}) {
    MeshOptions o;
    o.leaf_size = leaf;
    variants.emplace_back(base.vertices(), base.triangles(), "", o);
  }
  for (int k = 0; k < 1000; ++k) {
    const Vec3 q = rng.in_ball(0.08), eye = rng.unit_vector() * 0.5;
    const double d = (base.closest_visible(q, eye).point - q).norm();
    for (const auto& m : variants)
      EXPECT_NEAR((m.closest_visible(q, eye).point - q).norm(), d, 1e-12);
  }
}

TEST(MeshQueries, AvxAndSseLanesGiveTheSameBits) {
  // The same float operations lane by lane (no fused multiply-add): the same candidates in the
  // same order, so the same point, normal and triangle, tree and grid alike.
  Rng rng(9);
  for (const TriangleMesh& base :
       {io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj"), icosphere(3, 0.04)}) {
    MeshOptions narrow;
    narrow.wide_simd = false;
    const TriangleMesh sse(base.vertices(), base.triangles(), "", narrow);
    EXPECT_FALSE(sse.uses_avx());
    if (!base.uses_avx()) GTEST_SKIP() << "this CPU has no AVX: both use SSE";
    const Vec3 c = base.bounding_box().center();
    const double r = base.bounding_radius();
    for (int k = 0; k < 4000; ++k) {
      const Vec3 q = c + rng.in_ball(k % 2 ? 6.0 * r : 1.2 * r), eye = c + rng.unit_vector() * 0.5;
      const SurfacePoint a = base.closest_visible(q, eye), b = sse.closest_visible(q, eye);
      ASSERT_EQ(a.found, b.found);
      ASSERT_EQ(a.point, b.point) << k;
      ASSERT_EQ(a.normal, b.normal) << k;
      const SurfacePoint ca = base.closest(q), cb = sse.closest(q);
      ASSERT_EQ(ca.point, cb.point) << k;
    }
  }
}

TEST(MeshQueries, ConvexVisibilityFromManyViewpoints) {
  // On a convex mesh the closest visible point faces the viewpoint, is never nearer than the
  // closest point, and really is seen: the segment to the eye leaves the solid at once.
  const TriangleMesh m = icosphere(2, 0.04);
  Rng rng(5);
  for (int k = 0; k < 3000; ++k) {
    const Vec3 eye = rng.unit_vector() * rng.uniform(0.045, 2.0);
    const Vec3 q = rng.in_ball(0.08);
    const SurfacePoint p = m.closest_visible(q, eye);
    ASSERT_TRUE(p.found);
    EXPECT_GT(p.normal.dot(eye - p.point), -1e-15);
    EXPECT_GE((p.point - q).norm(), (m.closest(q).point - q).norm() - 1e-15);
    // Outside every face plane just off the surface toward the eye: not inside the solid.
    const Vec3 x = p.point + 1e-7 * (eye - p.point).normalized();
    double worst = -1;
    for (std::size_t i = 0; i < m.num_triangles(); ++i)
      worst = std::max(worst, m.face_normals()[i].dot(x - m.vertices()[m.triangles()[i][0]]));
    EXPECT_GT(worst, 0.0);
  }
  // From inside, nothing is visible.
  EXPECT_FALSE(m.closest_visible(Vec3(0.1, 0, 0), Vec3(0.001, 0.002, 0)).found);
}

// ---------------------------------------------------------------------------------------------
// Construction

TEST(MeshBuild, WeldsAnSTLStyleCubeAndKeepsOutwardWinding) {
  const TriangleMesh m = cube_soup(0.02, false);
  const MeshReport& r = m.report();
  EXPECT_EQ(r.input_vertices, 36u);
  EXPECT_EQ(r.vertices, 8u);
  EXPECT_EQ(r.triangles, 12u);
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.patches, 1u);
  EXPECT_EQ(r.flipped_triangles, 0u);
  EXPECT_EQ(r.degenerate_triangles, 0u);
  EXPECT_NEAR(m.area(), 6 * 4e-4, 1e-15);
  EXPECT_NEAR(m.volume(), 8e-6, 1e-18);
  EXPECT_NEAR(m.bounding_radius(), std::sqrt(3.0) * 0.01, 1e-15);
  for (std::size_t i = 0; i < 12; ++i) {  // each normal points away from the centre
    const Vec3 centroid = (m.vertices()[m.triangles()[i][0]] + m.vertices()[m.triangles()[i][1]] +
                           m.vertices()[m.triangles()[i][2]]) /
                          3.0;
    EXPECT_NEAR(m.face_normals()[i].dot(centroid), 0.01, 1e-15);
  }
}

TEST(MeshBuild, FlipsAnInwardCube) {
  const TriangleMesh m = cube_soup(0.02, true);
  EXPECT_EQ(m.report().flipped_triangles, 12u);
  EXPECT_NEAR(m.volume(), 8e-6, 1e-18);
  EXPECT_GT(m.closest(Vec3(0.05, 0, 0)).normal.x(), 0.99);
}

TEST(MeshBuild, MakesMixedWindingConsistent) {
  // Reverse a random half of a closed blob's triangles: all come back outward.
  const TriangleMesh ref = blob(12, 10, 0.03, 0.2);
  Rng rng(6);
  auto tris = ref.triangles();
  std::size_t reversed = 0;
  for (auto& t : tris)
    if (rng.uniform() < 0.4) std::swap(t[1], t[2]), ++reversed;
  const TriangleMesh m(ref.vertices(), tris, "mixed");
  EXPECT_EQ(m.report().flipped_triangles, reversed);
  EXPECT_EQ(m.report().orientation_conflicts, 0u);
  EXPECT_NEAR(m.volume(), ref.volume(), 1e-15);
  EXPECT_GT(ref.volume(), 0.0);
  for (std::size_t i = 0; i < m.num_triangles(); ++i)
    EXPECT_LT((m.face_normals()[i] - ref.face_normals()[i]).norm(), 1e-12);
}

TEST(MeshBuild, DropsAndCountsDegenerateTriangles) {
  const TriangleMesh ref = cube_soup(1.0, false);
  auto v = ref.vertices();
  auto t = ref.triangles();
  t.push_back({0, 0, 1});  // repeated vertex
  v.push_back(0.5 * (v[0] + v[1]));
  t.push_back({0, 1, static_cast<int>(v.size()) - 1});  // collinear: zero area
  v.push_back(v[3]);                                    // a duplicate that welds onto vertex 3
  t.push_back({2, 3, static_cast<int>(v.size()) - 1});  // repeated after welding
  const TriangleMesh m(v, t, "degenerate");
  EXPECT_EQ(m.report().degenerate_triangles, 3u);
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_EQ(m.report().unreferenced_vertices, 1u);  // the midpoint
  EXPECT_TRUE(m.report().closed());
  EXPECT_NE(m.report().summary().find("3 degenerate dropped"), std::string::npos);
}

TEST(MeshBuild, WeldToleranceMergesNearDuplicates) {
  const TriangleMesh ref = cube_soup(1.0, false);
  std::vector<Vec3> v;
  std::vector<TriangleMesh::Triangle> t;
  Rng rng(7);
  for (const auto& tri : ref.triangles()) {
    const int b = static_cast<int>(v.size());
    for (int k : tri) v.push_back(ref.vertices()[k] + rng.in_ball(1e-7));
    t.push_back({b, b + 1, b + 2});
  }
  EXPECT_EQ(TriangleMesh(v, t).report().vertices, 36u);  // exact welding: nothing shared
  MeshOptions o;
  o.weld_tolerance = 1e-6;
  const TriangleMesh m(v, t, "", o);
  EXPECT_EQ(m.report().vertices, 8u);
  EXPECT_TRUE(m.report().closed());
}

TEST(MeshBuild, OpenSheetKeepsTheFileWinding) {
  const std::vector<Vec3> v{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const TriangleMesh m(v, {{0, 1, 2}, {0, 2, 3}});
  EXPECT_EQ(m.report().boundary_edges, 4u);
  EXPECT_FALSE(m.report().closed());
  EXPECT_EQ(m.report().flipped_triangles, 0u);
  EXPECT_GT(m.face_normals()[0].z(), 0.99);
  // Seen from below (z < 0) the sheet is back-facing: nothing visible.
  EXPECT_FALSE(m.closest_visible(Vec3(0.5, 0.5, 0), Vec3(0.5, 0.5, -1)).found);
  EXPECT_TRUE(m.closest_visible(Vec3(0.5, 0.5, 0), Vec3(0.5, 0.5, 1)).found);
}

TEST(MeshBuild, ScaledAndWithSymmetry) {
  const TriangleMesh m = blob(10, 9, 0.03, 0.25, "blob");
  const TriangleMesh s = m.scaled(2.0);
  EXPECT_NEAR(s.area(), 4 * m.area(), 1e-15);
  EXPECT_NEAR(s.volume(), 8 * m.volume(), 1e-15);
  EXPECT_NEAR(s.bounding_radius(), 2 * m.bounding_radius(), 1e-15);
  EXPECT_EQ(s.scale(), 2.0);
  EXPECT_EQ(s.report().triangles, m.report().triangles);
  const Vec3 q(0.1, 0.02, -0.03);
  EXPECT_NEAR((s.closest(2 * q).point - 2 * q).norm(), 2 * (m.closest(q).point - q).norm(), 1e-15);
  EXPECT_NE(error_of([&] { m.scaled(0.0); }).find("scale"), std::string::npos);
  EXPECT_NE(error_of([&] { m.scaled(NAN); }).find("scale"), std::string::npos);
  Symmetry sym;
  sym.rotations.push_back(Quat(0, 0, 0, 1));
  const TriangleMesh w = m.with_symmetry(sym);
  EXPECT_EQ(w.symmetry().rotations.size(), 2u);
  EXPECT_EQ(m.symmetry().rotations.size(), 1u);
  EXPECT_EQ(&w.vertices(), &m.vertices());  // geometry shared, not copied
}

TEST(MeshBuild, RejectsBadMeshesNamingTheSource) {
  const std::vector<Vec3> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<TriangleMesh::Triangle> t{{0, 1, 2}, {0, 1, 3}};
  auto msg = [](auto&& f) { return error_of(f); };
  EXPECT_EQ(msg([] { TriangleMesh({}, {}, "a.stl"); }), "a.stl: mesh has no vertices");
  EXPECT_EQ(msg([&] { TriangleMesh(v, {}, "b.stl"); }), "b.stl: mesh has no triangles");
  auto bad = v;
  bad[2].y() = NAN;
  EXPECT_NE(msg([&] { TriangleMesh(bad, t, "c.stl"); }).find("c.stl: vertex 2 has a non-finite"),
            std::string::npos);
  bad = v;
  bad[3].x() = INFINITY;
  EXPECT_NE(msg([&] { TriangleMesh(bad, t, "d.stl"); }).find("vertex 3"), std::string::npos);
  EXPECT_NE(msg([&] {
              TriangleMesh(v, {{0, 1, 4}}, "e.stl");
            }).find("e.stl: triangle 0 refers to vertex 4"),
            std::string::npos);
  EXPECT_NE(msg([&] {
              TriangleMesh(v, {{0, 1, -1}}, "e.stl");
            }).find("triangle 0"),
            std::string::npos);
  EXPECT_NE(msg([&] {
              TriangleMesh(v, {{0, 0, 1}, {1, 2, 2}}, "f.stl");
            }).find("f.stl: all 2 triangles are degenerate"),
            std::string::npos);
  EXPECT_THROW(TriangleMesh({}, {}, "a.stl"), InputError);
}

// ---------------------------------------------------------------------------------------------
// Sampling

TEST(MeshSampling, UniformByAreaPerTriangle) {
  // An irregular blob: each triangle's count within 4.5 binomial standard deviations of
  // N * area_i / area, and the points lie on their triangles.
  const TriangleMesh m = blob(8, 6, 0.03, 0.35);
  std::vector<double> area(m.num_triangles());
  for (std::size_t i = 0; i < area.size(); ++i) {
    const auto& t = m.triangles()[i];
    const auto& v = m.vertices();
    area[i] = 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm();
  }
  Rng rng(8);
  const int n = 400000;
  std::vector<int> count(area.size(), 0);
  for (int k = 0; k < n; ++k) {
    const SurfacePoint p = m.sample_surface(rng);
    const MeshHit h = m.closest_hit(p.point);
    ASSERT_LT((h.surface.point - p.point).norm(), 1e-12);
    // Attribute the sample to the triangle whose normal it carries.
    int tri = -1;
    for (std::size_t i = 0; i < area.size() && tri < 0; ++i)
      if (m.face_normals()[i] == p.normal && distance_to_triangle(m, i, p.point) < 1e-12) tri = i;
    ASSERT_GE(tri, 0);
    ++count[tri];
  }
  for (std::size_t i = 0; i < area.size(); ++i) {
    const double pr = area[i] / m.area();
    EXPECT_NEAR(count[i], n * pr, 4.5 * std::sqrt(n * pr * (1 - pr))) << "triangle " << i;
  }
}

TEST(MeshSampling, UniformWithinATriangle) {
  // One triangle: the barycentric coordinates of samples have mean 1/3 each.
  const TriangleMesh m({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  Rng rng(9);
  Vec3 mean = Vec3::Zero();
  const int n = 100000;
  for (int k = 0; k < n; ++k) mean += m.sample_surface(rng).point;
  mean /= n;
  EXPECT_NEAR(mean.x(), 2.0 / 3.0, 4 * std::sqrt(2.0 / 9.0 / n));  // Var(x) = 2/9 for this one
  EXPECT_NEAR(mean.y(), 1.0 / 3.0, 4 * std::sqrt(1.0 / 18.0 / n));
  EXPECT_EQ(mean.z(), 0.0);
}
