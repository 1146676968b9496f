// A spatial hash of 3D keys for neighbour queries among particles (private to src/estimate): the
// keys are positions, or 3D images of rotations (scaling_series.cpp). Points are bucketed in cubic
// cells of side `cell` and stored sorted by cell
// (`order()`: position k of the sorted order holds point order()[k]; increasing index within a
// cell). for_each_range_near(p, f) calls f(begin, end) with the sorted-order range of each
// non-empty cell among the 27 around p, i.e. a superset of the points within `cell` of p;
// for_each_near(p, f) calls f(j) per point. Open addressing on the packed cell key, so a query
// costs 27 probes and no allocation.
//
// Thread-safety: immutable after construction; concurrent queries are safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

#include "ugrasp/core/parallel.hpp"
#include "ugrasp/core/pose.hpp"
#include "ugrasp/estimate/pose_ball.hpp"

namespace ugrasp::estimate {

class TranslationHash {
 public:
  TranslationHash(const std::vector<Vec3>& points, double cell)
      : inv_cell_(cell > 0.0 ? 1.0 / cell : 1.0) {
    const std::size_t n = points.size();
    // (cell key, index) pairs sorted: by cell, then by index within a cell.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
    for (std::size_t i = 0; i < n; ++i)
      sorted[i] = {key_of(points[i]), static_cast<std::uint32_t>(i)};
    std::sort(sorted.begin(), sorted.end());
    order_.resize(n);
    std::vector<std::uint64_t> keys(n);  // keys[k]: the cell of order_[k]
    std::size_t cells = 0;  // distinct keys: dense sets have far fewer cells than points
    for (std::size_t k = 0; k < n; ++k) {
      order_[k] = sorted[k].second;
      keys[k] = sorted[k].first;
      cells += k == 0 || keys[k] != keys[k - 1];
    }
    std::size_t capacity = 16;
    while (capacity < 2 * cells) capacity <<= 1;
    mask_ = capacity - 1;
    table_.assign(capacity, Slot{});
    for (std::size_t b = 0; b < n;) {
      std::size_t e = b;
      const std::uint64_t k = keys[b];
      while (e < n && keys[e] == k) ++e;
      std::size_t h = mix(k) & mask_;
      while (table_[h].end != 0) h = (h + 1) & mask_;
      table_[h] = Slot{k, static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e)};
      collisions_ += static_cast<std::uint64_t>(e - b) * static_cast<std::uint64_t>(e - b);
      b = e;
    }
  }

  const std::vector<std::uint32_t>& order() const { return order_; }

  /// Σ over cells of (points in the cell)²: how many pairs a neighbour scan would test, up to
  /// the 27-cell factor; used to pick the more selective of two hashes.
  std::uint64_t collisions() const { return collisions_; }

  template <class F>
  void for_each_near(const Vec3& p, F&& f) const {
    for_each_range_near(p, [&](std::uint32_t b, std::uint32_t e) {
      for (std::uint32_t i = b; i < e; ++i) f(order_[i]);
    });
  }

  template <class F>
  void for_each_range_near(const Vec3& p, F&& f) const {
    const std::int64_t cx = cell_coord(p.x()), cy = cell_coord(p.y()), cz = cell_coord(p.z());
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const std::uint64_t k = pack(cx + dx, cy + dy, cz + dz);
          std::size_t h = mix(k) & mask_;
          while (table_[h].end != 0) {
            if (table_[h].key == k) {
              f(table_[h].begin, table_[h].end);
              break;
            }
            h = (h + 1) & mask_;
          }
        }
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t begin = 0;
    std::uint32_t end = 0;  // 0 marks an empty slot (a used slot has end >= 1)
  };

  std::int64_t cell_coord(double x) const {
    const double c = std::floor(x * inv_cell_);
    return static_cast<std::int64_t>(std::clamp(c, -1.0e6, 1.0e6));
  }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    const auto u = [](std::int64_t v) {
      return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF;
    };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  }
  static std::uint64_t mix(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    k ^= k >> 33;
    return k;
  }
  std::uint64_t key_of(const Vec3& p) const {
    return pack(cell_coord(p.x()), cell_coord(p.y()), cell_coord(p.z()));
  }

  double inv_cell_;
  std::vector<std::uint32_t> order_;
  std::vector<Slot> table_;
  std::size_t mask_ = 0;
  std::uint64_t collisions_ = 0;
};

/// Candidate neighbours of poses within (radius_t, radius_r) under a PoseBallMetric: a hash on
/// translation (cell radius_t) or on the rotation image (cell image_cell(radius_r), sign-flipped
/// copies for quaternions near w = 0), whichever files fewer pairs together (Σ count² over
/// cells). The poses spread mostly in translation early in a run and mostly in rotation late
/// (the posterior is broad in orientation), so each choice wins somewhere; both give supersets
/// of the true neighbours, in increasing pose index within a cell.
class PoseNeighbourIndex {
 public:
  /// `threads`: the two candidate hashes are built concurrently (0 = hardware concurrency).
  PoseNeighbourIndex(const PoseBallMetric& metric, const std::vector<Vec3>& positions,
                     const std::vector<RotationKey>& keys, double radius_t, double radius_r,
                     unsigned threads = 1)
      : metric_(metric), positions_(positions), keys_(keys), hash_({}, radius_t) {
    const std::size_t n = positions.size();
    // Rotation images only pay when the rotation radius is small; with cell <= 0.4 a pose and
    // its sign-flipped copy (|image| >= 0.92) are never both near one query.
    const bool try_rotation =
        metric.fold() != RotationFold::kIsotropic && metric.image_cell(radius_r) <= 0.4;
    const double cell = metric.image_cell(radius_r);
    std::vector<std::uint32_t> ids;
    std::optional<TranslationHash> by_rotation;
    parallel_for(try_rotation ? 2 : 1, threads, [&](std::size_t task) {
      if (task == 0) {
        hash_ = TranslationHash(positions, radius_t);
        return;
      }
      std::vector<Vec3> images;
      images.reserve(n + n / 4);
      ids.reserve(n + n / 4);
      for (std::uint32_t i = 0; i < n; ++i) {
        const Vec3 image = metric.rotation_image(keys[i]);
        images.push_back(image);
        ids.push_back(i);
        if (metric.fold() == RotationFold::kNone && std::abs(keys[i].v[0]) <= cell) {
          images.push_back(-image);
          ids.push_back(i);
        }
      }
      by_rotation.emplace(images, cell);
    });
    if (by_rotation && by_rotation->collisions() < hash_.collisions()) {
      hash_ = std::move(*by_rotation);
      ids_ = std::move(ids);
      by_rotation_ = true;
    } else {
      ids_.resize(n);
      std::iota(ids_.begin(), ids_.end(), 0u);
    }
  }

  bool by_rotation() const { return by_rotation_; }
  /// Entries in hash order: entry k is pose id(k).
  std::size_t entries() const { return hash_.order().size(); }
  std::uint32_t id(std::size_t k) const { return ids_[hash_.order()[k]]; }

  /// f(begin, end) for the ranges of entries (hash order) near pose i.
  template <class F>
  void for_each_range_near(std::size_t i, F&& f) const {
    hash_.for_each_range_near(by_rotation_ ? metric_.rotation_image(keys_[i]) : positions_[i],
                              std::forward<F>(f));
  }

 private:
  const PoseBallMetric& metric_;
  const std::vector<Vec3>& positions_;
  const std::vector<RotationKey>& keys_;
  TranslationHash hash_;
  std::vector<std::uint32_t> ids_;
  bool by_rotation_ = false;
};

}  // namespace ugrasp::estimate
