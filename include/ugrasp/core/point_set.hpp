// The point-set concept: what the later stages need from a measured cloud (nanoflann's adaptor
// idea, docs/design.md "Style"). A user can pass their own cloud type without copying it into a
// ugrasp::PointCloud, provided that either
//   - it has `size()` and `point(i)` returning something convertible to ugrasp::Vec3, or
//   - it is an indexable container of Vec3-convertible elements (`size()` and `c[i]`), such as
//     std::vector<Vec3>.
// Generic code reads a set only through ugrasp::point_count(c) and ugrasp::point_at(c, i).
//
// Thread-safety: the accessors are const; a set that is not modified may be read from many
// threads. Lifetime: stages take the set by const reference and do not keep it after they return.
#pragma once

#include <concepts>
#include <cstddef>

#include "ugrasp/core/pose.hpp"

namespace ugrasp {

/// A cloud type with members `size()` and `point(i)`.
template <class C>
concept PointAccessCloud = requires(const C& c, std::size_t i) {
  { c.size() } -> std::convertible_to<std::size_t>;
  { c.point(i) } -> std::convertible_to<Vec3>;
};

/// An indexable container of points, e.g. std::vector<Vec3>.
template <class C>
concept IndexablePointRange = requires(const C& c, std::size_t i) {
  { c.size() } -> std::convertible_to<std::size_t>;
  { c[i] } -> std::convertible_to<Vec3>;
};

/// Any point-cloud input accepted by the estimation stages.
template <class C>
concept PointSet = PointAccessCloud<C> || IndexablePointRange<C>;

/// Number of points of a PointSet.
template <PointSet C>
std::size_t point_count(const C& cloud) {
  return static_cast<std::size_t>(cloud.size());
}

/// Point i of a PointSet (0 <= i < point_count(cloud)), in metres.
template <PointSet C>
Vec3 point_at(const C& cloud, std::size_t i) {
  if constexpr (PointAccessCloud<C>) {
    return cloud.point(i);
  } else {
    return cloud[i];
  }
}

}  // namespace ugrasp
