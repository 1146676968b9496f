// The BVH behind TriangleMesh's queries (see mesh_bvh.hpp and docs/shapes.md).
#include "mesh_bvh.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// UGRASP_BVH_SCALAR (a compile definition) forces the portable lanes on x86 too, to test them.
#if defined(UGRASP_BVH_SCALAR)
#define UGRASP_BVH_AVX 0
#elif (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && defined(__SSE2__)
#include <immintrin.h>
#define UGRASP_BVH_AVX 1  // AVX kernels, chosen at run time (Bvh::uses_avx)
#else
#define UGRASP_BVH_AVX 0
#endif

#include "ugrasp/core/parallel.hpp"

namespace ugrasp::detail {

namespace {

constexpr int kGridMaxTriangles = 1024;  // candidate grid only for meshes up to this size
constexpr int kGridCellsPerTriangle = 128;
constexpr int kGridMaxCells = 32768;
constexpr int kGridMaxEntries = 24;   // per list, every level
constexpr double kGridMargin = 0.15;  // of the largest side: how far out the finest level reaches
// The coarser levels: cubes about the box centre with these half sides (in radii of the mesh
// about that centre), kGridOuterCellsPerTriangle cells per triangle each (at most kGridMaxCells:
// a few triangles need few distinct lists, and a 12-triangle box then builds in ~5 ms, not 0.1
// s). 1.5 and 3 radii cover the benchmark's spread queries (a ball of 2 radii) and ~85 % of the
// pose estimator's queries; a third level at 6 radii did not pay (its lists, cells ~1/3 of the
// object wide, rarely settle a query and only seed the tree: docs/history/shapes.md).
constexpr double kGridOuterReach[] = {1.5, 3.0};
constexpr double kGridOuterCellsPerTriangle = 256;  // up to kGridMaxCells
constexpr int kSweep = 256;       // full SAH sweep up to this many triangles, bins above
constexpr int kMedianDepth = 40;  // below this depth split at the median: depth stays bounded
constexpr int kMaxStack = 512;    // >= 7 * (kMedianDepth + 31) + 1 pending children
constexpr float kInf = std::numeric_limits<float>::infinity();

// The 8 lanes of the float filters, three ways with one interface (loads and stores are 32-byte
// aligned): SseLanes (two SSE registers, the x86-64 baseline), AvxLanes (one AVX register, for
// CPUs that have it; its functions are compiled for AVX only), ScalarLanes (anything else).
// Every lane goes through the same float operations in each, and no multiply-add is fused, so
// all three produce the same bits, candidates and answers.
struct ScalarLanes {
  // See query() in mesh_bvh_query.inc. Unused where another lane type is chosen (x86 without
  // UGRASP_BVH_SCALAR), which clang warns about.
  [[maybe_unused]] static constexpr bool kRankChildren = false;
  struct V {
    float x[kLanes];
  };
  template <class F>
  static V map(F f) {
    V r;
    for (int i = 0; i < kLanes; ++i) r.x[i] = f(i);
    return r;
  }
  static V load(const float* p) {
    return map([&](int i) { return p[i]; });
  }
  static void store(float* p, const V& a) {
    for (int i = 0; i < kLanes; ++i) p[i] = a.x[i];
  }
  static V set1(float f) {
    return map([&](int) { return f; });
  }
  static V zero() { return set1(0.0f); }
  static V add(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] + b.x[i]; });
  }
  static V sub(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] - b.x[i]; });
  }
  static V mul(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] * b.x[i]; });
  }
  // As the SSE/AVX instructions: the second operand when either is NaN.
  static V min(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] < b.x[i] ? a.x[i] : b.x[i]; });
  }
  static V max(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] > b.x[i] ? a.x[i] : b.x[i]; });
  }
  // Comparisons give 1 or 0 per lane; bit_and / select / mask read them as booleans.
  static V lt(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] < b.x[i] ? 1.0f : 0.0f; });
  }
  static V le(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] <= b.x[i] ? 1.0f : 0.0f; });
  }
  static V eq(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] == b.x[i] ? 1.0f : 0.0f; });
  }
  static V gt(const V& a, const V& b) { return lt(b, a); }
  static V ge(const V& a, const V& b) { return le(b, a); }
  static V bit_and(const V& a, const V& b) {
    return map([&](int i) { return a.x[i] != 0.0f && b.x[i] != 0.0f ? 1.0f : 0.0f; });
  }
  static V select(const V& m, const V& a, const V& b) {
    return map([&](int i) { return m.x[i] != 0.0f ? a.x[i] : b.x[i]; });
  }
  static int mask(const V& m) {
    int r = 0;
    for (int i = 0; i < kLanes; ++i) r |= (m.x[i] != 0.0f) << i;
    return r;
  }
};

#if defined(__SSE2__) && !defined(UGRASP_BVH_SCALAR)
struct SseLanes {
  static constexpr bool kRankChildren = false;
  struct V {
    __m128 lo, hi;
  };
  static V load(const float* p) { return {_mm_load_ps(p), _mm_load_ps(p + 4)}; }
  static void store(float* p, V a) {
    _mm_store_ps(p, a.lo);
    _mm_store_ps(p + 4, a.hi);
  }
  static V set1(float f) {
    const __m128 x = _mm_set1_ps(f);
    return {x, x};
  }
  static V zero() { return {_mm_setzero_ps(), _mm_setzero_ps()}; }
  static V add(V a, V b) { return {_mm_add_ps(a.lo, b.lo), _mm_add_ps(a.hi, b.hi)}; }
  static V sub(V a, V b) { return {_mm_sub_ps(a.lo, b.lo), _mm_sub_ps(a.hi, b.hi)}; }
  static V mul(V a, V b) { return {_mm_mul_ps(a.lo, b.lo), _mm_mul_ps(a.hi, b.hi)}; }
  static V min(V a, V b) { return {_mm_min_ps(a.lo, b.lo), _mm_min_ps(a.hi, b.hi)}; }
  static V max(V a, V b) { return {_mm_max_ps(a.lo, b.lo), _mm_max_ps(a.hi, b.hi)}; }
  static V lt(V a, V b) { return {_mm_cmplt_ps(a.lo, b.lo), _mm_cmplt_ps(a.hi, b.hi)}; }
  static V le(V a, V b) { return {_mm_cmple_ps(a.lo, b.lo), _mm_cmple_ps(a.hi, b.hi)}; }
  static V eq(V a, V b) { return {_mm_cmpeq_ps(a.lo, b.lo), _mm_cmpeq_ps(a.hi, b.hi)}; }
  static V gt(V a, V b) { return {_mm_cmpgt_ps(a.lo, b.lo), _mm_cmpgt_ps(a.hi, b.hi)}; }
  static V ge(V a, V b) { return {_mm_cmpge_ps(a.lo, b.lo), _mm_cmpge_ps(a.hi, b.hi)}; }
  static V bit_and(V a, V b) { return {_mm_and_ps(a.lo, b.lo), _mm_and_ps(a.hi, b.hi)}; }
  static V select(V m, V a, V b) {
    return {_mm_or_ps(_mm_and_ps(m.lo, a.lo), _mm_andnot_ps(m.lo, b.lo)),
            _mm_or_ps(_mm_and_ps(m.hi, a.hi), _mm_andnot_ps(m.hi, b.hi))};
  }
  static int mask(V m) { return _mm_movemask_ps(m.lo) | _mm_movemask_ps(m.hi) << 4; }
};
using BaseLanes = SseLanes;
#else
using BaseLanes = ScalarLanes;
#endif

#if UGRASP_BVH_AVX
#define UGRASP_AVX __attribute__((target("avx,popcnt")))
struct AvxLanes {
  static constexpr bool kRankChildren = true;  // POPCNT comes with every AVX CPU
  struct V {
    __m256 x;
  };
  UGRASP_AVX static V load(const float* p) { return {_mm256_load_ps(p)}; }
  UGRASP_AVX static void store(float* p, V a) { _mm256_store_ps(p, a.x); }
  UGRASP_AVX static V set1(float f) { return {_mm256_set1_ps(f)}; }
  UGRASP_AVX static V zero() { return {_mm256_setzero_ps()}; }
  UGRASP_AVX static V add(V a, V b) { return {_mm256_add_ps(a.x, b.x)}; }
  UGRASP_AVX static V sub(V a, V b) { return {_mm256_sub_ps(a.x, b.x)}; }
  UGRASP_AVX static V mul(V a, V b) { return {_mm256_mul_ps(a.x, b.x)}; }
  UGRASP_AVX static V min(V a, V b) { return {_mm256_min_ps(a.x, b.x)}; }
  UGRASP_AVX static V max(V a, V b) { return {_mm256_max_ps(a.x, b.x)}; }
  // The predicates of SSE's cmplt/cmple/cmpgt/cmpge: ordered (false on NaN).
  UGRASP_AVX static V lt(V a, V b) { return {_mm256_cmp_ps(a.x, b.x, _CMP_LT_OS)}; }
  UGRASP_AVX static V le(V a, V b) { return {_mm256_cmp_ps(a.x, b.x, _CMP_LE_OS)}; }
  UGRASP_AVX static V eq(V a, V b) { return {_mm256_cmp_ps(a.x, b.x, _CMP_EQ_OQ)}; }
  UGRASP_AVX static V gt(V a, V b) { return {_mm256_cmp_ps(a.x, b.x, _CMP_GT_OS)}; }
  UGRASP_AVX static V ge(V a, V b) { return {_mm256_cmp_ps(a.x, b.x, _CMP_GE_OS)}; }
  UGRASP_AVX static V bit_and(V a, V b) { return {_mm256_and_ps(a.x, b.x)}; }
  UGRASP_AVX static V select(V m, V a, V b) { return {_mm256_blendv_ps(b.x, a.x, m.x)}; }
  UGRASP_AVX static int mask(V m) { return _mm256_movemask_ps(m.x); }
};
#undef UGRASP_AVX
#endif

bool cpu_has_avx() {
#if UGRASP_BVH_AVX
  static const bool has = __builtin_cpu_supports("avx") && __builtin_cpu_supports("popcnt");
  return has;
#else
  return false;
#endif
}

float round_down(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -kInf);
  return f;
}
float round_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, kInf);
  return f;
}

double half_area(const Eigen::AlignedBox3d& b) {
  if (b.isEmpty()) return 0.0;
  const Vec3 e = b.sizes();
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

/// Offset from t.a of the point of triangle t closest to a + ap (Ericson 2005, 5.1.5, with the
/// dot products of bp = ap - ab and cp = ap - ac expanded through the precomputed edge products).
// always_inline: also into the AVX queries, where the inliner would otherwise call it.
__attribute__((always_inline)) inline Vec3 closest_offset(const BvhTriangle& t, const Vec3& ap) {
  const double d1 = t.ab.dot(ap), d2 = t.ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return Vec3::Zero();  // vertex a
  const double d3 = d1 - t.ab2, d4 = d2 - t.ab_ac;
  if (d3 >= 0.0 && d4 <= d3) return t.ab;  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (d1 / (d1 - d3)) * t.ab;  // edge ab
  const double d5 = d1 - t.ab_ac, d6 = d2 - t.ac2;
  if (d6 >= 0.0 && d5 <= d6) return t.ac;  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (d2 / (d2 - d6)) * t.ac;  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return t.ab + w * (t.ac - t.ab);
  }
  const double denom = 1.0 / (va + vb + vc);  // interior
  return (vb * denom) * t.ab + (vc * denom) * t.ac;
}

struct BinaryNode {
  Eigen::AlignedBox3d box;
  int begin = 0, end = 0;     // triangle range in the build order
  int left = -1, right = -1;  // -1: leaf
};

}  // namespace

struct BvhBuilder {
  Bvh& bvh;
  const std::vector<Vec3>& vertices;
  const std::vector<TriangleMesh::Triangle>& tris;
  const std::vector<Vec3>& normals;
  int leaf_size;
  std::vector<std::int32_t> order;
  std::vector<Vec3> centroids;
  std::vector<Eigen::AlignedBox3d> boxes;
  std::vector<BinaryNode> bin;

  void run() {
    const int n = static_cast<int>(tris.size());
    order.resize(n);
    centroids.resize(n);
    boxes.resize(n);
    for (int i = 0; i < n; ++i) {
      order[i] = i;
      Eigen::AlignedBox3d b;
      for (int k = 0; k < 3; ++k) b.extend(vertices[tris[i][k]]);
      boxes[i] = b;
      centroids[i] = b.center();
    }
    bin.clear();
    bin.reserve(2 * n / leaf_size + 2);
    build_binary(0, n, 1);
    bvh.extent_ =
        std::max(bin[0].box.min().cwiseAbs().maxCoeff(), bin[0].box.max().cwiseAbs().maxCoeff());
    bvh.nodes_.clear();
    bvh.packets_.clear();
    bvh.tris_.clear();
    bvh.depth_ = 0;
    if (bin[0].left < 0) {  // a single leaf: one node with one child
      bvh.nodes_.emplace_back();
      clear_node(0);
      set_child(0, 0, 0);
    } else {
      emit(0, 1);
    }
  }

  // Packs binary leaf b's triangles into a new packet; returns packet * 256 + lane mask.
  int make_packet(int b) {
    const int p = static_cast<int>(bvh.packets_.size());
    bvh.packets_.emplace_back();
    bvh.tris_.resize(kLanes * bvh.packets_.size());
    TrianglePacket& pk = bvh.packets_[p];
    std::memset(static_cast<void*>(&pk), 0, sizeof pk);
    for (int lane = 0; lane < bin[b].end - bin[b].begin; ++lane) {
      const int f = order[bin[b].begin + lane];
      const auto& tri = tris[f];
      BvhTriangle& t = bvh.tris_[kLanes * p + lane];
      t.a = vertices[tri[0]];
      t.ab = vertices[tri[1]] - t.a;
      t.ac = vertices[tri[2]] - t.a;
      t.n = normals[f];
      t.ab2 = t.ab.squaredNorm();
      t.ab_ac = t.ab.dot(t.ac);
      t.ac2 = t.ac.squaredNorm();
      t.face = f;
      // Barycentric gradients: g_b . ab = 1, g_b . ac = 0, g_b . n = 0, and likewise g_c.
      const double det = t.ab2 * t.ac2 - t.ab_ac * t.ab_ac;
      const Vec3 g_b = (t.ac2 * t.ab - t.ab_ac * t.ac) / det;
      const Vec3 g_c = (t.ab2 * t.ac - t.ab_ac * t.ab) / det;
      for (int k = 0; k < 3; ++k) {
        pk.a[k][lane] = static_cast<float>(t.a[k]);
        pk.ab[k][lane] = static_cast<float>(t.ab[k]);
        pk.ac[k][lane] = static_cast<float>(t.ac[k]);
        pk.n[k][lane] = static_cast<float>(t.n[k]);
        pk.g_b[k][lane] = static_cast<float>(g_b[k]);
        pk.g_c[k][lane] = static_cast<float>(g_c[k]);
      }
      pk.inv_len2[0][lane] = static_cast<float>(1.0 / t.ab2);
      pk.inv_len2[1][lane] = static_cast<float>(1.0 / t.ac2);
      pk.inv_len2[2][lane] = static_cast<float>(1.0 / (t.ac - t.ab).squaredNorm());
    }
    return p * 256 + ((1 << (bin[b].end - bin[b].begin)) - 1);
  }

  // Binary tree over order[begin, end); returns its index in `bin`.
  int build_binary(int begin, int end, int depth) {
    const int index = static_cast<int>(bin.size());
    bin.emplace_back();
    Eigen::AlignedBox3d box, cbox;
    for (int i = begin; i < end; ++i) {
      box.extend(boxes[order[i]]);
      cbox.extend(centroids[order[i]]);
    }
    bin[index].box = box;
    bin[index].begin = begin;
    bin[index].end = end;
    if (end - begin > leaf_size) {
      const int mid = split(begin, end, cbox, depth);
      const int l = build_binary(begin, mid, depth + 1);
      const int r = build_binary(mid, end, depth + 1);
      bin[index].left = l;
      bin[index].right = r;
    }
    return index;
  }

  // Partition point of order[begin, end) (strictly inside), chosen by the surface-area
  // heuristic (cost = halfarea(L) |L| + halfarea(R) |R|) among the split positions that leave
  // the left part a multiple of leaf_size: leaves then come out full (every packet holds
  // leaf_size triangles but at most one per subtree), so fewer are visited. Up to kSweep
  // triangles, every such position along each axis's centroid order is tried; above, 16 bins per
  // axis pick the axis and position, rounded to a multiple of leaf_size (linear time per level).
  // From kMedianDepth on, the middle position on the longest axis (bounded depth).
  int split(int begin, int end, const Eigen::AlignedBox3d& cbox, int depth) {
    const int count = end - begin;
    const int slots = (count + leaf_size - 1) / leaf_size;  // leaves needed
    auto less_on = [&](int axis) {
      return [this, axis](std::int32_t a, std::int32_t b) {
        return centroids[a][axis] < centroids[b][axis] ||
               (centroids[a][axis] == centroids[b][axis] && a < b);
      };
    };
    auto select = [&](int axis, int k) {  // left = the k smallest on `axis`
      std::nth_element(order.begin() + begin, order.begin() + begin + k, order.begin() + end,
                       less_on(axis));
      return begin + k;
    };
    auto snap = [&](int k) {  // nearest multiple of leaf_size strictly inside (0, count)
      const int m = std::clamp((k + leaf_size / 2) / leaf_size, 1, slots - 1);
      return m * leaf_size;
    };
    int axis = 0;
    cbox.sizes().maxCoeff(&axis);
    if (depth >= kMedianDepth || !(cbox.sizes()[axis] > 0.0))
      return select(axis, leaf_size * ((slots + 1) / 2));
    double best = std::numeric_limits<double>::infinity();
    int best_axis = axis, best_k = leaf_size * ((slots + 1) / 2);
    if (count > kSweep) {
      for (int a = 0; a < 3; ++a) {
        const double extent = cbox.sizes()[a];
        if (!(extent > 0.0)) continue;
        std::array<Eigen::AlignedBox3d, 16> bin_box;
        std::array<int, 16> bin_count{};
        for (int i = begin; i < end; ++i) {
          const int b = std::min(
              15, static_cast<int>((centroids[order[i]][a] - cbox.min()[a]) * (16.0 / extent)));
          bin_box[b].extend(boxes[order[i]]);
          ++bin_count[b];
        }
        std::array<double, 16> right_cost{};
        Eigen::AlignedBox3d acc;
        int acc_count = 0;
        for (int b = 15; b > 0; --b) {
          acc.extend(bin_box[b]);
          acc_count += bin_count[b];
          right_cost[b] = half_area(acc) * acc_count;
        }
        acc.setEmpty();
        acc_count = 0;
        for (int b = 1; b < 16; ++b) {
          acc.extend(bin_box[b - 1]);
          acc_count += bin_count[b - 1];
          if (acc_count == 0 || acc_count == count) continue;
          const double cost = half_area(acc) * acc_count + right_cost[b];
          if (cost < best) best = cost, best_axis = a, best_k = acc_count;
        }
      }
      return select(best_axis, snap(best_k));
    }
    std::vector<double> right_area(count + 1, 0.0);
    for (int a = 0; a < 3; ++a) {
      std::sort(order.begin() + begin, order.begin() + end, less_on(a));
      Eigen::AlignedBox3d acc;
      for (int i = count - 1; i >= 1; --i) {
        acc.extend(boxes[order[begin + i]]);
        right_area[i] = half_area(acc);
      }
      acc.setEmpty();
      for (int i = 1; i < count; ++i) {  // left = first i triangles
        acc.extend(boxes[order[begin + i - 1]]);
        if (i % leaf_size != 0) continue;
        const double cost = half_area(acc) * i + right_area[i] * (count - i);
        if (cost < best) best = cost, best_axis = a, best_k = i;
      }
    }
    if (best_axis != 2) std::sort(order.begin() + begin, order.begin() + end, less_on(best_axis));
    return begin + best_k;
  }

  void clear_node(int node) {
    BvhNode8& nd = bvh.nodes_[node];
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < kLanes; ++i) {
        nd.lo[a][i] = nd.hi[a][i] = FLT_MAX;  // unreachable: the distance overflows to +inf
        nd.nlo[a][i] = nd.nhi[a][i] = nd.centre[a][i] = 0.0f;
      }
    for (int i = 0; i < kLanes; ++i) nd.slack[i] = 0.0f, nd.child[i] = Bvh::kEmpty;
  }

  // Fills slot `slot` of `node` with binary node `b`'s box and normal bounds (the child code is
  // set by the caller for inner nodes; leaves are encoded here).
  void set_child(int node, int slot, int b) {
    const BinaryNode& bn = bin[b];
    Vec3 nlo = Vec3::Constant(std::numeric_limits<double>::infinity()), nhi = -nlo;
    for (int i = bn.begin; i < bn.end; ++i) {
      nlo = nlo.cwiseMin(normals[order[i]]);
      nhi = nhi.cwiseMax(normals[order[i]]);
    }
    BvhNode8& nd = bvh.nodes_[node];
    Vec3 centre;
    for (int a = 0; a < 3; ++a) {
      nd.lo[a][slot] = round_down(bn.box.min()[a]);
      nd.hi[a][slot] = round_up(bn.box.max()[a]);
      nd.nlo[a][slot] = round_down(nlo[a]);
      nd.nhi[a][slot] = round_up(nhi[a]);
      nd.centre[a][slot] = 0.5f * (nd.lo[a][slot] + nd.hi[a][slot]);
      centre[a] = static_cast<double>(nd.centre[a][slot]);  // exactly the float the query uses
    }
    double slack = -std::numeric_limits<double>::infinity();
    for (int i = bn.begin; i < bn.end; ++i) {
      const int t = order[i];
      slack = std::max(slack, normals[t].dot(centre - vertices[tris[t][0]]));
    }
    nd.slack[slot] = round_up(slack);
    if (bn.left < 0) nd.child[slot] = ~make_packet(b);
  }

  // Collapses binary inner node b (and its descendants) into 8-wide nodes; returns the index.
  int emit(int b, int depth) {
    bvh.depth_ = std::max(bvh.depth_, depth);
    std::array<int, kLanes> kids{};
    kids[0] = bin[b].left;
    kids[1] = bin[b].right;
    int n = 2;
    while (n < kLanes) {  // open the inner child with the largest surface area
      int pick = -1;
      double area = -1.0;
      for (int i = 0; i < n; ++i)
        if (bin[kids[i]].left >= 0 && half_area(bin[kids[i]].box) > area)
          area = half_area(bin[kids[i]].box), pick = i;
      if (pick < 0) break;
      const int k = kids[pick];
      kids[pick] = bin[k].left;
      kids[n++] = bin[k].right;
    }
    const int node = static_cast<int>(bvh.nodes_.size());
    bvh.nodes_.emplace_back();
    clear_node(node);
    for (int i = 0; i < n; ++i) {
      set_child(node, i, kids[i]);
      if (bin[kids[i]].left >= 0) {
        const int c = emit(kids[i], depth + 1);
        bvh.nodes_[node].child[i] = c;
      }
    }
    return node;
  }
};

__attribute__((always_inline)) inline const GridCell* Bvh::grid_cell(const GridLevel& level,
                                                                     const Vec3& q,
                                                                     Vec3* centre) const {
  const Vec3 u = (q - level.origin) / level.h;
  if (!(u.minCoeff() >= 0.0 && u.x() < level.n[0] && u.y() < level.n[1] && u.z() < level.n[2]))
    return nullptr;
  const int x = static_cast<int>(u.x()), y = static_cast<int>(u.y()), z = static_cast<int>(u.z());
  const GridCell& cell =
      level.cells[(static_cast<std::size_t>(z) * level.n[1] + y) * level.n[0] + x];
  if (cell.count == 0) return nullptr;
  *centre = level.origin + level.h * Vec3(x + 0.5, y + 0.5, z + 0.5);
  return &cell;
}

void Bvh::build(const std::vector<Vec3>& vertices, const std::vector<TriangleMesh::Triangle>& tris,
                const std::vector<Vec3>& normals, int leaf_size, bool grid, int outer_grid_levels,
                bool wide_simd) {
  BvhBuilder builder{*this, vertices, tris, normals, std::clamp(leaf_size, 1, kLanes),
                     {},    {},       {},   {}};
  builder.run();
  avx_ = wide_simd && cpu_has_avx();
  grid_.clear();
  entries_.clear();
  if (grid)
    build_grid(std::clamp(outer_grid_levels, 0, static_cast<int>(std::size(kGridOuterReach))));
}

// The query kernels: the baseline copy, and the AVX one (compiled for AVX only, called only
// when the CPU has it; the rest of the library keeps the baseline instruction set).
#define UGRASP_Q_NS query_base
#define UGRASP_Q_L BaseLanes
#define UGRASP_Q_ATTR
#include "mesh_bvh_query.inc"
#undef UGRASP_Q_NS
#undef UGRASP_Q_L
#undef UGRASP_Q_ATTR
#if UGRASP_BVH_AVX
#define UGRASP_Q_NS query_avx
#define UGRASP_Q_L AvxLanes
#define UGRASP_Q_ATTR __attribute__((target("avx,popcnt")))
#include "mesh_bvh_query.inc"
#undef UGRASP_Q_NS
#undef UGRASP_Q_L
#undef UGRASP_Q_ATTR
#endif

MeshHit Bvh::closest(const Vec3& q) const {
  const double inf = std::numeric_limits<double>::infinity();
#if UGRASP_BVH_AVX
  if (avx_) {
    if (!grid_.empty()) return query_avx::grid_query<false>(*this, q, Vec3::Zero());
    return query_avx::query<false>(*this, q, Vec3::Zero(), inf, -1, Vec3::Zero());
  }
#endif
  if (!grid_.empty()) return query_base::grid_query<false>(*this, q, Vec3::Zero());
  return query_base::query<false>(*this, q, Vec3::Zero(), inf, -1, Vec3::Zero());
}

MeshHit Bvh::closest_visible(const Vec3& q, const Vec3& viewpoint) const {
  const double inf = std::numeric_limits<double>::infinity();
#if UGRASP_BVH_AVX
  if (avx_) {
    if (!grid_.empty()) return query_avx::grid_query<true>(*this, q, viewpoint);
    return query_avx::query<true>(*this, q, viewpoint, inf, -1, Vec3::Zero());
  }
#endif
  if (!grid_.empty()) return query_base::grid_query<true>(*this, q, viewpoint);
  return query_base::query<true>(*this, q, viewpoint, inf, -1, Vec3::Zero());
}

// Every triangle (index into tris_) whose exact distance from c is at most `radius`, with it.
void Bvh::collect_within(const Vec3& c, double radius,
                         std::vector<std::pair<double, std::uint32_t>>& out) const {
  out.clear();
  const float cf[3] = {static_cast<float>(c.x()), static_cast<float>(c.y()),
                       static_cast<float>(c.z())};
  const float none[3] = {0.0f, 0.0f, 0.0f};
  const double tol = 1e-5 * (c.cwiseAbs().maxCoeff() + extent_);
  const double bound = (radius + tol) * (1.0 + 1e-6);
  const float threshold = round_up(bound * bound);
  std::vector<std::int32_t> stack{0};
  while (!stack.empty()) {
    const std::int32_t code = stack.back();
    stack.pop_back();
    alignas(32) float d2[kLanes];
    if (code >= 0) {
      int live = query_base::child_test<false>(nodes_[code], cf, none, 0.0f, threshold, d2);
      for (int i = 0; i < kLanes; ++i)
        if (live >> i & 1) stack.push_back(nodes_[code].child[i]);
    } else {
      const int packet = (~code) >> 8;
      int sure = 0;
      int live = query_base::packet_test<false>(packets_[packet], (~code) & 255, cf, none, 0.0f,
                                                threshold, d2, &sure);
      for (int i = 0; i < kLanes; ++i) {
        if (!(live >> i & 1)) continue;
        const BvhTriangle& t = tris_[kLanes * packet + i];
        const Vec3 ap = c - t.a;
        const double d = (ap - closest_offset(t, ap)).norm();
        if (d <= radius) out.push_back({d, static_cast<std::uint32_t>(kLanes * packet + i)});
      }
    }
  }
}

// The levels of the candidate grid. Level 0: cells of side h over the bounding box grown by
// kGridMargin of its largest side (about kGridCellsPerTriangle cells per triangle), listed where
// their centre lies within that margin of the surface. Levels 1, 2: cubes of
// kGridOuterCellsPerTriangle cells per triangle (at most kGridMaxCells) about the box centre,
// reaching kGridOuterReach radii, listed where no finer level lists the whole cell.
void Bvh::build_grid(int outer_levels) {
  grid_.clear();
  entries_.clear();
  int real = 0;
  for (const auto& t : tris_) real += t.ab2 > 0.0;
  if (real > kGridMaxTriangles || tris_.size() > 65535) return;
  Eigen::AlignedBox3d box;
  for (const auto& t : tris_) {
    if (!(t.ab2 > 0.0)) continue;  // unused lane
    box.extend(t.a);
    box.extend(t.a + t.ab);
    box.extend(t.a + t.ac);
  }
  const Vec3 centre = box.center();
  double radius = 0.0;  // of the triangles about the box centre
  for (const auto& t : tris_) {
    if (!(t.ab2 > 0.0)) continue;
    for (const Vec3& p : {t.a, Vec3(t.a + t.ab), Vec3(t.a + t.ac)})
      radius = std::max(radius, (p - centre).norm());
  }
  const double margin = kGridMargin * box.sizes().maxCoeff();
  Eigen::AlignedBox3d fine = box;
  fine.min().array() -= margin;
  fine.max().array() += margin;
  build_grid_level(
      fine, std::min<double>(static_cast<double>(kGridCellsPerTriangle) * real, kGridMaxCells),
      kGridMaxEntries, margin, 1.0);
  for (int level = 0; level < outer_levels; ++level) {
    const double reach = kGridOuterReach[level];
    const Eigen::AlignedBox3d outer(centre - Vec3::Constant(reach * radius),
                                    centre + Vec3::Constant(reach * radius));
    build_grid_level(outer, std::min<double>(kGridOuterCellsPerTriangle * real, kGridMaxCells),
                     kGridMaxEntries, std::numeric_limits<double>::infinity(), 0.0);
  }
}

std::size_t Bvh::memory_bytes() const {
  std::size_t bytes = nodes_.size() * sizeof(BvhNode8) + packets_.size() * sizeof(TrianglePacket) +
                      tris_.size() * sizeof(BvhTriangle) + entries_.size() * sizeof(GridEntry);
  for (const GridLevel& level : grid_) bytes += level.cells.size() * sizeof(GridCell);
  return bytes;
}

int Bvh::grid_level_of(const Vec3& q) const {
  Vec3 c;
  for (std::size_t k = 0; k < grid_.size(); ++k)
    if (grid_cell(grid_[k], q, &c) != nullptr) return static_cast<int>(k);
  return -1;
}

// One level over `box` with about `cells` cells. A cell whose centre c is within max_nearest of the
// surface, and that no finer level lists entirely, lists the triangles within
// nearest + 2 hd + extra h of c (hd: half its diagonal) sorted by d(c, t), at most max_entries of
// them, with `reach` bounding d(c, t) from below for the unlisted ones. The closest triangle to
// a point q of the cell is within nearest + 2 |q - c| <= nearest + 2 hd of c, so a complete list
// up to there always settles a closest() query; a list cut short is still exact (the query checks
// its answer against reach and otherwise resumes in the tree from it), just less often final.
void Bvh::build_grid_level(const Eigen::AlignedBox3d& box, double cells, int max_entries,
                           double max_nearest, double extra) {
  GridLevel level;
  level.h = std::cbrt(box.sizes().prod() / cells);
  for (int a = 0; a < 3; ++a)
    level.n[a] = std::max(1, static_cast<int>(std::ceil(box.sizes()[a] / level.h)));
  level.origin = box.min();
  level.unit = level.h / 256.0;
  level.cells.assign(static_cast<std::size_t>(level.n[0]) * level.n[1] * level.n[2], GridCell{});
  const double hd = 0.5 * std::sqrt(3.0) * level.h;
  // Whether every point of the cube [lo, hi] lies in a listed cell of a finer level.
  auto covered = [&](const Vec3& lo, const Vec3& hi) {
    for (const GridLevel& finer : grid_) {
      int from[3], to[3];
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        from[a] = static_cast<int>(std::floor((lo[a] - finer.origin[a]) / finer.h));
        to[a] = static_cast<int>(std::floor((hi[a] - finer.origin[a]) / finer.h));
        inside = inside && from[a] >= 0 && to[a] < finer.n[a];
      }
      if (!inside) continue;
      bool all = true;
      for (int z = from[2]; all && z <= to[2]; ++z)
        for (int y = from[1]; all && y <= to[1]; ++y)
          for (int x = from[0]; all && x <= to[0]; ++x)
            all =
                finer.cells[(static_cast<std::size_t>(z) * finer.n[1] + y) * finer.n[0] + x].count >
                0;
      if (all) return true;
    }
    return false;
  };
  // Slabs of constant z are independent: built in parallel into their own entry lists, then
  // appended in z order (the same grid for any thread count).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<GridEntry>> slab_entries(static_cast<std::size_t>(level.n[2]));
  parallel_for(slab_entries.size(), 0, [&](std::size_t slab) {
    const int z = static_cast<int>(slab);
    std::vector<std::pair<double, std::uint32_t>> near;
    std::vector<GridEntry>& out = slab_entries[slab];
    for (int y = 0; y < level.n[1]; ++y)
      for (int x = 0; x < level.n[0]; ++x) {
        const Vec3 lo = level.origin + level.h * Vec3(x, y, z);
        const Vec3 c = lo + Vec3::Constant(0.5 * level.h);
        if (covered(lo, lo + Vec3::Constant(level.h))) continue;
        const MeshHit h = query_base::query<false>(*this, c, Vec3::Zero(), inf, -1, Vec3::Zero());
        const double nearest = (h.surface.point - c).norm();
        if (nearest > max_nearest) continue;  // far from the surface: a coarser level answers
        const double radius = nearest + 2.0 * hd + extra * level.h;
        collect_within(c, radius, near);
        const int m = static_cast<int>(near.size());
        const int keep = std::min(m, max_entries);
        if (keep < m)  // near[keep]: the nearest unlisted one
          std::nth_element(near.begin(), near.begin() + keep, near.end());
        std::sort(near.begin(), near.begin() + keep);
        GridCell& cell =
            level.cells[(static_cast<std::size_t>(z) * level.n[1] + y) * level.n[0] + x];
        cell.first = static_cast<std::uint32_t>(out.size());  // within the slab, for now
        cell.count = static_cast<std::uint32_t>(keep);
        for (int k = 0; k < keep; ++k)
          out.push_back({static_cast<std::uint16_t>(near[k].second),
                         static_cast<std::uint16_t>(
                             std::min(65535.0, std::floor(near[k].first / level.unit)))});
        cell.reach = round_down(keep < m ? near[keep].first : radius);
      }
  });
  bool any = false;
  const std::size_t per_slab = static_cast<std::size_t>(level.n[0]) * level.n[1];
  for (std::size_t slab = 0; slab < slab_entries.size(); ++slab) {
    const auto base = static_cast<std::uint32_t>(entries_.size());
    for (std::size_t k = slab * per_slab; k < (slab + 1) * per_slab; ++k)
      if (level.cells[k].count > 0) level.cells[k].first += base, any = true;
    entries_.insert(entries_.end(), slab_entries[slab].begin(), slab_entries[slab].end());
  }
  if (any) grid_.push_back(std::move(level));
}

}  // namespace ugrasp::detail
