// TriangleMesh construction: validation, welding, cleaning, orientation, and the BVH.
#include "ugrasp/shape/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "mesh_build.hpp"
#include "mesh_bvh.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp {

namespace detail {

struct MeshData {
  std::vector<Vec3> vertices;
  std::vector<TriangleMesh::Triangle> triangles;
  std::vector<Vec3> normals;
  std::vector<double> area_cdf;  // cumulative triangle areas
  double area = 0.0, volume = 0.0, bounding_radius = 0.0;
  Eigen::AlignedBox3d box;
  MeshReport report;
  std::string source;
  double scale = 1.0;
  MeshOptions options;
  Bvh bvh;
};

namespace {

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

struct ExactKey {
  std::uint64_t x, y, z;
  bool operator==(const ExactKey&) const = default;
};
struct ExactKeyHash {
  std::size_t operator()(const ExactKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= k.y + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h ^= k.z + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};
std::uint64_t bits(double d) {
  d += 0.0;  // -0.0 -> +0.0
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

/// Representative index for each input vertex (first occurrence wins: deterministic).
std::vector<std::int32_t> weld(const std::vector<Vec3>& v, double tol) {
  std::vector<std::int32_t> rep(v.size());
  if (tol <= 0.0) {
    std::unordered_map<ExactKey, std::int32_t, ExactKeyHash> seen;
    seen.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const ExactKey k{bits(v[i].x()), bits(v[i].y()), bits(v[i].z())};
      rep[i] = seen.try_emplace(k, static_cast<std::int32_t>(i)).first->second;
    }
    return rep;
  }
  // Grid of cells of side tol: a vertex within tol of another lies in one of the 27 cells around.
  std::unordered_map<ExactKey, std::vector<std::int32_t>, ExactKeyHash> grid;
  grid.reserve(v.size());
  auto cell = [&](const Vec3& p) {
    return Eigen::Vector3<long long>(static_cast<long long>(std::floor(p.x() / tol)),
                                     static_cast<long long>(std::floor(p.y() / tol)),
                                     static_cast<long long>(std::floor(p.z() / tol)));
  };
  auto key = [](const Eigen::Vector3<long long>& c) {
    return ExactKey{static_cast<std::uint64_t>(c.x()), static_cast<std::uint64_t>(c.y()),
                    static_cast<std::uint64_t>(c.z())};
  };
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto c = cell(v[i]);
    std::int32_t found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find(key(c + Eigen::Vector3<long long>(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (std::int32_t j : it->second)
            if ((v[j] - v[i]).norm() <= tol) {
              found = j;
              break;
            }
        }
    if (found >= 0) {
      rep[i] = found;
    } else {
      rep[i] = static_cast<std::int32_t>(i);
      grid[key(c)].push_back(static_cast<std::int32_t>(i));
    }
  }
  return rep;
}

/// Consistent, outward orientation (see the header). Reverses windings in `tris` and fills the
/// topology fields of `report`.
void orient(const std::vector<Vec3>& v, std::vector<TriangleMesh::Triangle>& tris, bool enabled,
            MeshReport& report) {
  const std::size_t n = tris.size();
  struct HalfEdge {
    std::int32_t lo, hi, tri;
    bool forward;  // traversed lo -> hi in the file's winding
  };
  std::vector<HalfEdge> edges;
  edges.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = tris[t][k], b = tris[t][(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), static_cast<std::int32_t>(t), a < b});
    }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.tri) < std::tie(y.lo, y.hi, y.tri);
  });
  // Manifold edges join two triangles; `same` means both traverse it in the same direction, so
  // exactly one of them must be reversed for a consistent orientation.
  struct Link {
    std::int32_t other;
    bool same;
  };
  std::vector<std::array<Link, 3>> links(n, {Link{-1, false}, Link{-1, false}, Link{-1, false}});
  std::vector<int> link_count(n, 0);
  struct Manifold {
    std::int32_t a, b;
    bool same;
  };
  std::vector<Manifold> manifold;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::size_t m = j - i;
    if (m == 1) {
      ++report.boundary_edges;
    } else if (m == 2 && edges[i].tri != edges[i + 1].tri) {
      const bool same = edges[i].forward == edges[i + 1].forward;
      const std::int32_t a = edges[i].tri, b = edges[i + 1].tri;
      manifold.push_back({a, b, same});
      if (link_count[a] < 3) links[a][link_count[a]++] = {b, same};
      if (link_count[b] < 3) links[b][link_count[b]++] = {a, same};
    } else {
      ++report.non_manifold_edges;
    }
    i = j;
  }
  // Patches by breadth-first search over manifold edges, propagating the flips.
  std::vector<std::int32_t> patch(n, -1);
  std::vector<char> flip(n, 0);
  std::vector<std::int32_t> queue;
  std::vector<std::vector<std::int32_t>> members;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (patch[seed] >= 0) continue;
    const std::int32_t id = static_cast<std::int32_t>(members.size());
    members.emplace_back();
    queue.assign(1, static_cast<std::int32_t>(seed));
    patch[seed] = id;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::int32_t t = queue[head];
      members[id].push_back(t);
      for (int k = 0; k < link_count[t]; ++k) {
        const Link& l = links[t][k];
        if (patch[l.other] >= 0) continue;
        patch[l.other] = id;
        flip[l.other] = static_cast<char>(flip[t] ^ (l.same ? 1 : 0));
        queue.push_back(l.other);
      }
    }
  }
  report.patches = members.size();
  if (enabled) {
    // Outward: a patch whose signed volume (about its own centroid, so that open patches get a
    // meaningful sign too) is negative is reversed; a patch with no volume to speak of (a flat
    // sheet) keeps the winding most of its triangles had in the file.
    for (const auto& mem : members) {
      Vec3 centroid = Vec3::Zero();
      double area = 0.0;
      for (std::int32_t t : mem) {
        const Vec3 &a = v[tris[t][0]], &b = v[tris[t][1]], &c = v[tris[t][2]];
        const double ar = 0.5 * (b - a).cross(c - a).norm();
        centroid += ar * (a + b + c) / 3.0;
        area += ar;
      }
      centroid /= area;
      double vol = 0.0;
      std::size_t flipped = 0;
      for (std::int32_t t : mem) {
        const Vec3 a = v[tris[t][0]] - centroid, b = v[tris[t][1]] - centroid,
                   c = v[tris[t][2]] - centroid;
        const double det = a.dot(b.cross(c)) / 6.0;
        vol += flip[t] ? -det : det;
        flipped += flip[t];
      }
      const bool reverse =
          std::abs(vol) > 1e-6 * std::pow(area, 1.5) ? vol < 0.0 : 2 * flipped > mem.size();
      if (reverse)
        for (std::int32_t t : mem) flip[t] ^= 1;
    }
    for (std::size_t t = 0; t < n; ++t)
      if (flip[t]) {
        std::swap(tris[t][1], tris[t][2]);
        ++report.flipped_triangles;
      }
  }
  // Manifold edges still traversed the same way by both triangles: the surface is not orientable
  // (or orientation was disabled).
  for (const Manifold& m : manifold)
    if (m.same != (flip[m.a] != flip[m.b])) ++report.orientation_conflicts;
}

}  // namespace

std::shared_ptr<MeshData> build_mesh(std::vector<Vec3> in_v,
                                     std::vector<TriangleMesh::Triangle> in_t,
                                     const std::string& source, const MeshOptions& opt) {
  auto d = std::make_shared<MeshData>();
  d->source = source;
  d->options = opt;
  MeshReport& rep = d->report;
  rep.input_vertices = in_v.size();
  rep.input_triangles = in_t.size();
  if (in_v.empty()) throw InputError(source, "mesh has no vertices");
  if (in_t.empty()) throw InputError(source, "mesh has no triangles");
  if (!(opt.weld_tolerance >= 0.0) || !std::isfinite(opt.weld_tolerance))
    throw std::invalid_argument("mesh weld_tolerance must be >= 0 and finite");
  for (std::size_t i = 0; i < in_v.size(); ++i)
    if (!in_v[i].allFinite())
      throw InputError(source, "vertex " + std::to_string(i) + " has a non-finite coordinate " +
                                   vec_text(in_v[i]));
  for (std::size_t t = 0; t < in_t.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (in_t[t][k] < 0 || static_cast<std::size_t>(in_t[t][k]) >= in_v.size())
        throw InputError(source, "triangle " + std::to_string(t) + " refers to vertex " +
                                     std::to_string(in_t[t][k]) + " but there are only " +
                                     std::to_string(in_v.size()) + " vertices");

  // Weld, drop degenerate triangles, then keep only referenced vertices (in first-use order).
  const std::vector<std::int32_t> rep_of = weld(in_v, opt.weld_tolerance);
  std::vector<TriangleMesh::Triangle> tris;
  tris.reserve(in_t.size());
  for (const auto& t : in_t) {
    const TriangleMesh::Triangle w{rep_of[t[0]], rep_of[t[1]], rep_of[t[2]]};
    const Vec3 &a = in_v[w[0]], &b = in_v[w[1]], &c = in_v[w[2]];
    const double longest =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double doubled_area = (b - a).cross(c - a).norm();
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] ||
        !(doubled_area > opt.degenerate_relative_area * longest)) {
      ++rep.degenerate_triangles;
      continue;
    }
    tris.push_back(w);
  }
  if (tris.empty())
    throw InputError(source, "all " + std::to_string(in_t.size()) +
                                 " triangles are degenerate (zero area or repeated vertices)");
  std::vector<std::int32_t> new_index(in_v.size(), -1);
  for (auto& t : tris)
    for (auto& i : t) {
      if (new_index[i] < 0) {
        new_index[i] = static_cast<std::int32_t>(d->vertices.size());
        d->vertices.push_back(in_v[i]);
      }
      i = new_index[i];
    }
  rep.vertices = d->vertices.size();
  rep.triangles = tris.size();
  std::size_t distinct = 0;
  for (std::size_t i = 0; i < in_v.size(); ++i) distinct += rep_of[i] == static_cast<int>(i);
  rep.unreferenced_vertices = distinct - rep.vertices;

  orient(d->vertices, tris, opt.orient, rep);
  d->triangles = std::move(tris);

  // Normals, areas, volume, bounds.
  const std::size_t n = d->triangles.size();
  d->normals.resize(n);
  d->area_cdf.resize(n);
  for (const Vec3& p : d->vertices) {
    d->box.extend(p);
    d->bounding_radius = std::max(d->bounding_radius, p.norm());
  }
  const Vec3 ref = d->box.center();
  double acc = 0.0, vol = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    const auto& tri = d->triangles[t];
    const Vec3 a = d->vertices[tri[0]] - ref, b = d->vertices[tri[1]] - ref,
               c = d->vertices[tri[2]] - ref;
    const Vec3 cr = (b - a).cross(c - a);
    const double len = cr.norm();
    d->normals[t] = cr / len;
    acc += 0.5 * len;
    d->area_cdf[t] = acc;
    vol += a.dot(b.cross(c)) / 6.0;
  }
  d->area = acc;
  d->volume = vol;
  d->bvh.build(d->vertices, d->triangles, d->normals, opt.leaf_size, opt.candidate_grid,
               opt.outer_grid_levels, opt.wide_simd);
  return d;
}

void set_mesh_scale(MeshData& data, double scale) { data.scale = scale; }

}  // namespace detail

std::string MeshReport::summary() const {
  std::ostringstream s;
  s << triangles << " triangles, " << vertices << " vertices, " << (closed() ? "closed" : "open")
    << " (" << boundary_edges << " boundary, " << non_manifold_edges << " non-manifold edges), "
    << patches << " patch(es), " << degenerate_triangles << " degenerate dropped, "
    << flipped_triangles << " flipped";
  if (orientation_conflicts > 0) s << ", " << orientation_conflicts << " orientation conflicts";
  return s.str();
}

TriangleMesh::TriangleMesh(std::vector<Vec3> vertices, std::vector<Triangle> triangles,
                           std::string source, const MeshOptions& options, double source_scale) {
  if (!(source_scale > 0.0) || !std::isfinite(source_scale))
    throw std::invalid_argument("mesh scale must be positive and finite (got " +
                                std::to_string(source_scale) + ")");
  auto data = detail::build_mesh(std::move(vertices), std::move(triangles), source, options);
  detail::set_mesh_scale(*data, source_scale);
  data_ = std::move(data);
}

SurfacePoint TriangleMesh::sample_surface(Rng& rng) const {
  const auto& cdf = data_->area_cdf;
  const double u = rng.uniform() * data_->area;
  const std::size_t t = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
      cdf.size() - 1);
  const auto& tri = data_->triangles[t];
  const Vec3 &a = data_->vertices[tri[0]], &b = data_->vertices[tri[1]],
             &c = data_->vertices[tri[2]];
  // Uniform in a triangle: sqrt of one variate for the distance from a (Osada et al. 2002).
  const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
  return {(1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c, data_->normals[t], true};
}

MeshHit TriangleMesh::closest_hit(const Vec3& q) const { return data_->bvh.closest(q); }
MeshHit TriangleMesh::closest_visible_hit(const Vec3& q, const Vec3& viewpoint) const {
  return data_->bvh.closest_visible(q, viewpoint);
}

int TriangleMesh::candidate_grid_level(const Vec3& q) const { return data_->bvh.grid_level_of(q); }
std::size_t TriangleMesh::index_bytes() const { return data_->bvh.memory_bytes(); }
bool TriangleMesh::uses_avx() const { return data_->bvh.uses_avx(); }

double TriangleMesh::area() const { return data_->area; }
double TriangleMesh::bounding_radius() const { return data_->bounding_radius; }
Eigen::AlignedBox3d TriangleMesh::bounding_box() const { return data_->box; }

TriangleMesh TriangleMesh::scaled(double factor) const {
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("mesh scale must be positive and finite (got " +
                                std::to_string(factor) + ")");
  std::vector<Vec3> v = data_->vertices;
  for (Vec3& p : v) p *= factor;
  MeshOptions opt = data_->options;
  opt.weld_tolerance *= factor;
  auto d = detail::build_mesh(std::move(v), data_->triangles, data_->source, opt);
  // Same topology: keep what the original construction found and did.
  d->report = data_->report;
  d->scale = data_->scale * factor;
  return TriangleMesh(std::move(d), symmetry_);
}

TriangleMesh TriangleMesh::with_symmetry(Symmetry symmetry) const {
  return TriangleMesh(data_, std::move(symmetry));
}

const std::vector<Vec3>& TriangleMesh::vertices() const { return data_->vertices; }
const std::vector<TriangleMesh::Triangle>& TriangleMesh::triangles() const {
  return data_->triangles;
}
const std::vector<Vec3>& TriangleMesh::face_normals() const { return data_->normals; }
std::size_t TriangleMesh::num_triangles() const { return data_->triangles.size(); }
double TriangleMesh::volume() const { return data_->volume; }
const MeshReport& TriangleMesh::report() const { return data_->report; }
const std::string& TriangleMesh::source() const { return data_->source; }
double TriangleMesh::scale() const { return data_->scale; }

}  // namespace ugrasp
