// A translation-only spatial hash for neighbour queries among particle positions (private to
// src/estimate). Points are bucketed in cubic cells of side `cell` and stored sorted by cell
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
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::estimate {

class TranslationHash {
 public:
  TranslationHash(const std::vector<Vec3>& points, double cell)
      : inv_cell_(cell > 0.0 ? 1.0 / cell : 1.0) {
    const std::size_t n = points.size();
    std::vector<std::uint64_t> keys(n);
    for (std::size_t i = 0; i < n; ++i) keys[i] = key_of(points[i]);
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), 0u);
    std::stable_sort(order_.begin(), order_.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
    std::size_t capacity = 16;
    while (capacity < 2 * n) capacity <<= 1;
    mask_ = capacity - 1;
    table_.assign(capacity, Slot{});
    for (std::size_t b = 0; b < n;) {
      std::size_t e = b;
      const std::uint64_t k = keys[order_[b]];
      while (e < n && keys[order_[e]] == k) ++e;
      std::size_t h = mix(k) & mask_;
      while (table_[h].end != 0) h = (h + 1) & mask_;
      table_[h] = Slot{k, static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e)};
      b = e;
    }
  }

  const std::vector<std::uint32_t>& order() const { return order_; }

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
};

}  // namespace ugrasp::estimate
