// The query kernels, included twice by mesh_bvh.cpp: once for the baseline lanes (SSE or
// scalar) and once for AVX. Every function here carries UGRASP_Q_ATTR (the AVX target in the
// second copy), so the 8-lane values only ever pass between functions compiled for the same
// instruction set: inlined or not (sanitizer builds at -O1), the calling convention agrees.
//
//   UGRASP_Q_NS    the namespace of this copy
//   UGRASP_Q_L     its lanes type (mesh_bvh.cpp)
//   UGRASP_Q_ATTR  its function attributes
namespace UGRASP_Q_NS {

using L = UGRASP_Q_L;
using V = L::V;

UGRASP_Q_ATTR inline V dot3(V ax, V ay, V az, V bx, V by, V bz) {
  return L::add(L::add(L::mul(ax, bx), L::mul(ay, by)), L::mul(az, bz));
}

// Segment e from the point w is measured from: |w - clamp(e . w / |e|^2) e|^2.
UGRASP_Q_ATTR inline V seg2(V ex, V ey, V ez, V wx, V wy, V wz, V inv) {
  const V t = L::min(L::max(L::mul(dot3(ex, ey, ez, wx, wy, wz), inv), L::zero()), L::set1(1.0f));
  const V rx = L::sub(wx, L::mul(t, ex)), ry = L::sub(wy, L::mul(t, ey)),
          rz = L::sub(wz, L::mul(t, ez));
  return dot3(rx, ry, rz, rx, ry, rz);
}

// Distance lower bounds (squared, float) to the eight children of nd, and the bit mask of those
// below `threshold` and (kVisible) not proven back-facing: max over normals in the child's box of
// n . (v - centre), plus the plane slack, bounds n_t . (v - a_t) for every triangle t below.
template <bool kVisible>
UGRASP_Q_ATTR inline int child_test(const BvhNode8& nd, const float* q, const float* v,
                                    float margin, float threshold, float* d2) {
  const V zero = L::zero();
  V dist2 = zero;
  for (int a = 0; a < 3; ++a) {
    const V p = L::set1(q[a]);
    const V d = L::max(L::max(L::sub(L::load(nd.lo[a]), p), L::sub(p, L::load(nd.hi[a]))), zero);
    dist2 = L::add(dist2, L::mul(d, d));
  }
  L::store(d2, dist2);
  int live = L::mask(L::lt(dist2, L::set1(threshold)));
  if constexpr (kVisible) {
    V reach = L::load(nd.slack);
    for (int a = 0; a < 3; ++a) {
      const V w = L::sub(L::set1(v[a]), L::load(nd.centre[a]));
      reach = L::add(reach, L::max(L::mul(L::load(nd.nlo[a]), w), L::mul(L::load(nd.nhi[a]), w)));
    }
    live &= ~L::mask(L::lt(reach, L::set1(-margin)));
  }
  return live;
}

// Squared distances (float) from q to the packet's 8 triangles, and the bit mask of the lanes
// that hold a triangle, are below `threshold`, and (kVisible) may face v (n . (v - a) > -margin;
// `surely_visible` gets those with n . (v - a) > margin). Branch-free: the distance is the plane's
// when q projects inside (barycentric s, t >= 0, s + t <= 1), otherwise the smallest of the three
// clamped segment distances. A projection misclassified within rounding of an edge changes the
// result by about that rounding only (|grad s| = 1 / height, so the error in s times the height
// is ~ float epsilon * |q - a|), since the two formulas agree on the edge.
template <bool kVisible>
UGRASP_Q_ATTR inline int packet_test(const TrianglePacket& p, int valid, const float* q,
                                     const float* v, float margin, float threshold, float* d2,
                                     int* surely_visible) {
  const V zero = L::zero(), one = L::set1(1.0f);
  const V ax = L::load(p.a[0]), ay = L::load(p.a[1]), az = L::load(p.a[2]);
  const V nx = L::load(p.n[0]), ny = L::load(p.n[1]), nz = L::load(p.n[2]);
  // Visibility first: a packet whose triangles all face away costs no distance computation.
  int facing_mask = valid;
  if constexpr (kVisible) {
    const V facing = dot3(nx, ny, nz, L::sub(L::set1(v[0]), ax), L::sub(L::set1(v[1]), ay),
                          L::sub(L::set1(v[2]), az));
    facing_mask &= L::mask(L::gt(facing, L::set1(-margin)));
    *surely_visible = L::mask(L::gt(facing, L::set1(margin)));
    if (facing_mask == 0) return 0;
  } else {
    *surely_visible = (1 << kLanes) - 1;
  }
  const V apx = L::sub(L::set1(q[0]), ax), apy = L::sub(L::set1(q[1]), ay),
          apz = L::sub(L::set1(q[2]), az);
  const V sb = dot3(L::load(p.g_b[0]), L::load(p.g_b[1]), L::load(p.g_b[2]), apx, apy, apz);
  const V sc = dot3(L::load(p.g_c[0]), L::load(p.g_c[1]), L::load(p.g_c[2]), apx, apy, apz);
  const V inside =
      L::bit_and(L::bit_and(L::ge(sb, zero), L::ge(sc, zero)), L::le(L::add(sb, sc), one));
  const V plane = dot3(nx, ny, nz, apx, apy, apz);
  const V abx = L::load(p.ab[0]), aby = L::load(p.ab[1]), abz = L::load(p.ab[2]);
  const V acx = L::load(p.ac[0]), acy = L::load(p.ac[1]), acz = L::load(p.ac[2]);
  const V e_ab = seg2(abx, aby, abz, apx, apy, apz, L::load(p.inv_len2[0]));
  const V e_ac = seg2(acx, acy, acz, apx, apy, apz, L::load(p.inv_len2[1]));
  const V e_bc = seg2(L::sub(acx, abx), L::sub(acy, aby), L::sub(acz, abz), L::sub(apx, abx),
                      L::sub(apy, aby), L::sub(apz, abz), L::load(p.inv_len2[2]));
  const V edge = L::min(L::min(e_ab, e_ac), e_bc);
  const V dist2 = L::select(inside, L::mul(plane, plane), edge);
  L::store(d2, dist2);
  return facing_mask & L::mask(L::lt(dist2, L::set1(threshold)));
}

// Branch and bound, nearest child first, on single-precision distances compared with thresholds
// inflated by `tol` (1e-5 of the coordinates' magnitude, while float rounding is ~1e-7 of it), so
// no triangle that could be nearer than the best so far is skipped. A triangle that passes joins a
// short candidate list and, if it surely faces the viewpoint, lowers the threshold to its float
// distance + tol; at the end (or when the list fills up) the candidates still under the threshold
// are measured in double, with the exact visibility test, and the nearest wins (ties: the first).
template <bool kVisible>
UGRASP_Q_ATTR MeshHit query(const Bvh& bvh, const Vec3& q, const Vec3& viewpoint, double best2_in,
                            int best_tri_in, const Vec3& best_offset_in) {
  MeshHit hit;
  hit.surface.found = false;
  if (bvh.nodes().empty()) return hit;
  const float qf[3] = {static_cast<float>(q.x()), static_cast<float>(q.y()),
                       static_cast<float>(q.z())};
  const double tol = 1e-5 * (q.cwiseAbs().maxCoeff() + bvh.extent());
  float vf[3] = {0.0f, 0.0f, 0.0f}, margin = 0.0f;
  if constexpr (kVisible) {
    for (int k = 0; k < 3; ++k) vf[k] = static_cast<float>(viewpoint[k]);
    margin = static_cast<float>(1e-5 * (viewpoint.cwiseAbs().maxCoeff() + bvh.extent()));
  }
  auto threshold_for = [tol](double distance) __attribute__((always_inline)) {
    // Rounding to float moves a value by at most 2^-24 of it: the extra factor keeps it above
    // (distance + tol)^2 without a call to nextafter.
    const double bound = (distance + tol) * (1.0 + 1e-6);
    return static_cast<float>(bound * bound * (1.0 + 1e-6));
  };
  float threshold = kInf;   // prune a box or triangle whose float distance^2 is >= this
  double best2 = best2_in;  // exact, over resolved candidates (and the caller's seed)
  int best_tri = best_tri_in;
  Vec3 best_offset = best_offset_in;
  if (best_tri >= 0) threshold = threshold_for(std::sqrt(best2));

  struct Candidate {
    std::int32_t tri;
    float d2;
  };
  constexpr int kMaxCandidates = 32;
  Candidate cand[kMaxCandidates];
  int n_cand = 0;
  // Exact distances of the candidates still under the threshold.
  auto resolve = [&]() __attribute__((always_inline)) {
    for (int c = 0; c < n_cand; ++c) {
      if (!(cand[c].d2 < threshold)) continue;
      const BvhTriangle& t = bvh.tris()[cand[c].tri];
      if constexpr (kVisible) {
        if (!(t.n.dot(viewpoint - t.a) > 0.0))
          continue;  // back-facing (docs/design.md "Visibility")
      }
      const Vec3 ap = q - t.a;
      const Vec3 off = closest_offset(t, ap);
      const double dd = (ap - off).squaredNorm();
      if (dd < best2) best2 = dd, best_tri = cand[c].tri, best_offset = off;
    }
    n_cand = 0;
    if (best_tri >= 0) threshold = std::min(threshold, threshold_for(std::sqrt(best2)));
  };

  struct Entry {
    std::int32_t code;
    float d2;
  };
  Entry stack[kMaxStack];
  int sp = 0;
  std::int32_t code = 0;
  for (;;) {
    alignas(32) float d2[kLanes];
    if (code >= 0) {
      const BvhNode8& nd = bvh.nodes()[code];
      int live = child_test<kVisible>(nd, qf, vf, margin, threshold, d2);
      if (live != 0) {
        const int first = __builtin_ctz(static_cast<unsigned>(live));
        live &= live - 1;
        if (live == 0) {  // one live child (the commonest case): descend
          code = nd.child[first];
          continue;
        }
        const int second = __builtin_ctz(static_cast<unsigned>(live));
        live &= live - 1;
        if (live == 0) {  // two: push the farther (the later one on a tie), descend the nearer
          const bool swap = d2[second] < d2[first];
          const int near = swap ? second : first, far = swap ? first : second;
          stack[sp++] = {nd.child[far], d2[far]};
          code = nd.child[near];
          continue;
        }
        if constexpr (L::kRankChildren) {
          // Three or more: each child's rank by (distance, lane) from two lane comparisons
          // (branch-free, the order a stable sort gives); the nearest is descended, the others
          // pushed farthest first.
          const int all = live | (1 << first) | (1 << second);
          const int n = __builtin_popcount(static_cast<unsigned>(all));
          const auto dv = L::load(d2);
          for (int rest = all; rest != 0; rest &= rest - 1) {
            const int i = __builtin_ctz(static_cast<unsigned>(rest));
            const auto x = L::set1(d2[i]);
            const int rank =
                __builtin_popcount(static_cast<unsigned>(L::mask(L::lt(dv, x)) & all)) +
                __builtin_popcount(
                    static_cast<unsigned>(L::mask(L::eq(dv, x)) & all & ((1 << i) - 1)));
            if (rank == 0)
              code = nd.child[i];
            else
              stack[sp + n - 1 - rank] = {nd.child[i], d2[i]};
          }
          sp += n - 1;
          continue;
        } else {  // insertion sort, nearest first (without POPCNT the ranking costs more)
          Entry kids[kLanes] = {{nd.child[first], d2[first]}, {nd.child[second], d2[second]}};
          int n = 2;
          while (live != 0) {
            const int i = __builtin_ctz(static_cast<unsigned>(live));
            live &= live - 1;
            kids[n++] = {nd.child[i], d2[i]};
          }
          for (int i = 1; i < n; ++i)
            for (int j = i; j > 0 && kids[j].d2 < kids[j - 1].d2; --j)
              std::swap(kids[j], kids[j - 1]);
          for (int i = n - 1; i >= 1; --i) stack[sp++] = kids[i];
          code = kids[0].code;
          continue;
        }
      }
    } else {
      const int packet = (~code) >> 8;
      int sure = 0;
      int live = packet_test<kVisible>(bvh.packets()[packet], (~code) & 255, qf, vf, margin,
                                       threshold, d2, &sure);
      float lowest = kInf;
      while (live != 0) {
        const int i = __builtin_ctz(static_cast<unsigned>(live));
        live &= live - 1;
        if (n_cand == kMaxCandidates) resolve();
        cand[n_cand++] = {kLanes * packet + i, d2[i]};
        if (sure >> i & 1) lowest = std::min(lowest, d2[i]);
      }
      if (lowest < kInf) threshold = std::min(threshold, threshold_for(std::sqrt(lowest) + tol));
    }
    for (;;) {  // next pending child that can still hold a nearer triangle
      if (sp == 0) {
        resolve();
        if (best_tri >= 0) {
          const BvhTriangle& t = bvh.tris()[best_tri];
          hit.surface = {t.a + best_offset, t.n, true};
          hit.triangle = t.face;
        }
        return hit;
      }
      --sp;
      if (stack[sp].d2 < threshold) break;
    }
    code = stack[sp].code;
  }
}

// The finest level with a list at q: scan its candidates in order of their lower bound
// d(c, t) - |q - c| until that reaches the best distance so far (exact: no later candidate can be
// nearer); if the list runs out first, the answer is exact when it is within reach - |q - c|, and
// otherwise the tree resumes from it. No level: the tree.
template <bool kVisible>
UGRASP_Q_ATTR MeshHit grid_query(const Bvh& bvh, const Vec3& q, const Vec3& viewpoint) {
  const double inf = std::numeric_limits<double>::infinity();
  const GridCell* cell = nullptr;
  const GridLevel* level = nullptr;
  Vec3 c;
  for (const GridLevel& l : bvh.grid_levels())
    if ((cell = bvh.grid_cell(l, q, &c)) != nullptr) {
      level = &l;
      break;
    }
  if (cell == nullptr) return query<kVisible>(bvh, q, viewpoint, inf, -1, Vec3::Zero());
  const double dq = (q - c).norm();
  const double unit = level->unit;
  double best2 = inf, best = inf;
  int best_tri = -1;
  Vec3 best_offset = Vec3::Zero();
  bool done = false;
  for (std::uint32_t k = cell->first, e = cell->first + cell->count; k < e; ++k) {
    const GridEntry& entry = bvh.entries()[k];
    if (entry.lower * unit - dq >= best) {  // lower * unit never exceeds d(c, t)
      done = true;
      break;
    }
    const BvhTriangle& t = bvh.tris()[entry.tri];
    if constexpr (kVisible) {
      if (!(t.n.dot(viewpoint - t.a) > 0.0)) continue;  // back-facing (docs/design.md "Visibility")
    }
    const Vec3 ap = q - t.a;
    const double plane = t.n.dot(ap);
    if (plane * plane >= best2) continue;  // the triangle's plane is already too far
    const Vec3 off = closest_offset(t, ap);
    const double dd = (ap - off).squaredNorm();
    if (dd < best2)
      best2 = dd, best = std::sqrt(dd), best_tri = static_cast<int>(entry.tri), best_offset = off;
  }
  if (!done && !(best <= cell->reach - dq))
    return query<kVisible>(bvh, q, viewpoint, best2, best_tri, best_offset);
  MeshHit hit;
  hit.surface.found = false;
  if (best_tri >= 0) {
    const BvhTriangle& t = bvh.tris()[best_tri];
    hit.surface = {t.a + best_offset, t.n, true};
    hit.triangle = t.face;
  }
  return hit;
}

}  // namespace UGRASP_Q_NS
