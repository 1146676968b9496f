// AnyShape: one of the shipped shape models, for code that picks the shape at run time (the CLI's
// --shape SPEC, object files). Hot loops should std::visit once and run the templated code on the
// concrete type, not visit per query.
//
// Value type; the alternatives are immutable, so const use is thread-safe.
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <variant>

#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp {

static_assert(Shape<Sphere> && Shape<Cylinder> && Shape<Box> && Shape<TriangleMesh>);

using AnyShape = std::variant<Sphere, Cylinder, Box, TriangleMesh>;

namespace detail {
/// Shortest decimal text that reads back to the same double.
inline std::string format_number(double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}
}  // namespace detail

/// The kind's SPEC keyword (docs/design.md "Command line"): "sphere", "cylinder", "box", "mesh".
inline std::string_view kind_name(const Sphere&) { return "sphere"; }
inline std::string_view kind_name(const Cylinder&) { return "cylinder"; }
inline std::string_view kind_name(const Box&) { return "box"; }
inline std::string_view kind_name(const TriangleMesh&) { return "mesh"; }
inline std::string_view kind_name(const AnyShape& s) {
  return std::visit([](const auto& x) { return kind_name(x); }, s);
}

/// A SPEC-like description with exact dimensions, e.g. "box:0.055,0.035,0.085",
/// "cylinder:0.011,0.09", "sphere:0.02", "mesh:horse.stl,0.001" (the scale only when it is not 1;
/// "mesh:<152 triangles>" for a mesh built in memory without a source name).
// (Built by appending: GCC 12's -Wrestrict misfires on chains of std::string operator+.)
inline std::string describe(const Sphere& s) {
  std::string out = "sphere:";
  out += detail::format_number(s.radius());
  return out;
}
inline std::string describe(const Cylinder& c) {
  std::string out = "cylinder:";
  out += detail::format_number(c.radius());
  out += ',';
  out += detail::format_number(c.height());
  return out;
}
inline std::string describe(const Box& b) {
  const Vec3 s = b.sides();
  std::string out = "box:";
  for (int i = 0; i < 3; ++i) {
    if (i > 0) out += ',';
    out += detail::format_number(s[i]);
  }
  return out;
}
inline std::string describe(const TriangleMesh& m) {
  std::string out = "mesh:";
  if (m.source().empty()) {
    out += '<';
    out += std::to_string(m.num_triangles());
    out += " triangles>";
    return out;
  }
  out += m.source();
  if (m.scale() != 1.0) {
    out += ',';
    out += detail::format_number(m.scale());
  }
  return out;
}
inline std::string describe(const AnyShape& s) {
  return std::visit([](const auto& x) { return describe(x); }, s);
}

/// The symmetry of whichever shape is held (a reference into it: valid while `s` lives).
inline const Symmetry& symmetry_of(const AnyShape& s) {
  return std::visit([](const auto& x) -> const Symmetry& { return x.symmetry(); }, s);
}

}  // namespace ugrasp
