// PLY, PCD v0.7 and .xyz readers and writers (include/ugrasp/io/point_cloud.hpp, docs/io.md).
//
// Files are read whole into memory and parsed from a string_view; every error names the file
// and the 1-based header/body line, the header field, or the 0-based point index.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <lzf.h>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/point_cloud.hpp"

namespace ugrasp::io {
namespace {

// ---------------------------------------------------------------------------------------------
// Text helpers

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Whitespace-separated tokens of a line, into `out` (reused across lines to avoid allocations).
void split_tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
}

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> out;
  split_tokens(line, out);
  return out;
}

// Reads lines one at a time from a buffer, counting them (1-based) and stripping '\r'.
class LineReader {
 public:
  explicit LineReader(std::string_view text, std::size_t start = 0, int first_line = 1)
      : text_(text), pos_(start), line_(first_line - 1) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    ++line_;
    return true;
  }
  int line_number() const { return line_; }
  std::size_t position() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_;
  int line_;
};

bool is_blank(std::string_view line) {
  return std::all_of(line.begin(), line.end(), [](char c) { return is_space(c); });
}

// A number as text: accepts a leading '+', "nan", "inf" (as strtod does), no trailing junk.
// Parsed directly in the target precision (T = float for float properties), so that text
// written as the shortest round-trip representation reads back bit-exactly. Out-of-range
// magnitudes become +-Inf or 0, as strtod does, for the finiteness checks to report.
template <class T>
bool parse_fp(std::string_view tok, T& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (res.ptr != tok.data() + tok.size()) return false;
  if (res.ec == std::errc::result_out_of_range) {
    const std::string s(tok);
    const double mag = std::strtod(s.c_str(), nullptr);
    if (std::abs(mag) > static_cast<double>(std::numeric_limits<T>::max()))
      v = mag < 0 ? -std::numeric_limits<T>::infinity() : std::numeric_limits<T>::infinity();
    else
      v = static_cast<T>(mag);
    return true;
  }
  return res.ec == std::errc();
}

bool parse_double(std::string_view tok, double& v) { return parse_fp<double>(tok, v); }

// A value of a property of type `as_float ? float : double`.
bool parse_real(std::string_view tok, bool as_float, double& v) {
  if (!as_float) return parse_fp<double>(tok, v);
  float f = 0;
  if (!parse_fp<float>(tok, f)) return false;
  v = f;
  return true;
}

bool parse_u64(std::string_view tok, std::uint64_t& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return res.ec == std::errc() && res.ptr == tok.data() + tok.size();
}

std::string quoted(std::string_view s) {
  std::string out = "'";
  // Control and non-ASCII bytes (binary garbage, broken UTF-8) print as '?'.
  for (char c : s.substr(0, 40)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u < 32 || u > 126) ? '?' : c;
  }
  if (s.size() > 40) out += "...";
  return out + "'";
}

std::string line_prefix(int line) { return "line " + std::to_string(line) + ": "; }

const char* axis_name(int k) { return k == 0 ? "x" : (k == 1 ? "y" : "z"); }

// Shortest text that reads back to the same value.
void append_number(std::string& out, double v, bool as_float) {
  char buf[64];
  const auto res = as_float ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(v))
                            : std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

// ---------------------------------------------------------------------------------------------
// Binary helpers (files are little-endian, but for PLY binary_big_endian; the host may be
// either).

template <class T>
T load(const char* p, std::endian order) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (sizeof(T) > 1 && order != std::endian::native) {
    auto* b = reinterpret_cast<unsigned char*>(&v);
    std::reverse(b, b + sizeof(T));
  }
  return v;
}

template <class T>
void append_le(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1)
    std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

// The points of a PLY or PCD body (x y z per point, nothing else) and .xyz lines: little-endian
// float/double records, or one text line per point in the shortest round-trip form.
void append_xyz_body(std::string& out, const PointCloud& cloud, const CloudWriteOptions& options) {
  const bool dbl = options.double_precision;
  if (options.binary) {
    out.reserve(out.size() + cloud.size() * (dbl ? 24 : 12));
    for (const Vec3& p : cloud.points)
      for (int k = 0; k < 3; ++k) {
        if (dbl)
          append_le<double>(out, p[k]);
        else
          append_le<float>(out, static_cast<float>(p[k]));
      }
    return;
  }
  for (const Vec3& p : cloud.points) {
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_number(out, p[k], !dbl);
    }
    out += '\n';
  }
}

// " tx ty tz qw qx qy qz" (PCD VIEWPOINT order, also ugrasp's PLY viewpoint comment).
void append_pose(std::string& out, const Pose& v) {
  const double vals[7] = {v.translation.x(), v.translation.y(), v.translation.z(), v.rotation.w(),
                          v.rotation.x(),    v.rotation.y(),    v.rotation.z()};
  for (double x : vals) {
    out += ' ';
    append_number(out, x, false);
  }
}

// ---------------------------------------------------------------------------------------------
// Scalar types shared by PLY and PCD.

enum class Scalar { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64, kF32, kF64 };

// Calls f(T{}) with the C++ type stored as t: the one switch over the scalar types.
template <class F>
decltype(auto) with_scalar_type(Scalar t, F&& f) {
  switch (t) {
    case Scalar::kInt8:
      return f(std::int8_t{});
    case Scalar::kUint8:
      return f(std::uint8_t{});
    case Scalar::kInt16:
      return f(std::int16_t{});
    case Scalar::kUint16:
      return f(std::uint16_t{});
    case Scalar::kInt32:
      return f(std::int32_t{});
    case Scalar::kUint32:
      return f(std::uint32_t{});
    case Scalar::kInt64:
      return f(std::int64_t{});
    case Scalar::kUint64:
      return f(std::uint64_t{});
    case Scalar::kF32:
      return f(float{});
    case Scalar::kF64:
      break;
  }
  return f(double{});
}

int scalar_size(Scalar t) {
  return with_scalar_type(t, [](auto x) { return static_cast<int>(sizeof(x)); });
}

bool is_float(Scalar t) { return t == Scalar::kF32 || t == Scalar::kF64; }

double load_scalar(const char* p, Scalar t, std::endian order = std::endian::little) {
  return with_scalar_type(
      t, [p, order](auto x) { return static_cast<double>(load<decltype(x)>(p, order)); });
}

// An integer list length stored with type t; negative lengths are reported by the caller. The
// header parser only admits integer types of up to 32 bits for list counts (-1 otherwise).
std::int64_t load_count(const char* p, Scalar t, std::endian order) {
  return with_scalar_type(t, [p, order](auto x) -> std::int64_t {
    using T = decltype(x);
    if constexpr (std::is_integral_v<T> && sizeof(T) <= 4)
      return static_cast<std::int64_t>(load<T>(p, order));
    else
      return -1;
  });
}

// Integer range check for text values of integer properties (always true for float types).
// The bounds are compared as doubles: hi + 1 is exact or rounds to 2^63 / 2^64, so `v < hi + 1`
// admits exactly the representable integers.
bool fits_integer(double v, Scalar t) {
  if (!std::isfinite(v) || v != std::floor(v)) return false;
  return with_scalar_type(t, [v](auto x) {
    using T = decltype(x);
    if constexpr (std::is_floating_point_v<T>) {
      return true;
    } else {
      return v >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
             v < static_cast<double>(std::numeric_limits<T>::max()) + 1.0;
    }
  });
}

// Adds a decoded point, rejecting (or dropping) non-finite coordinates. `where()` names the
// point in an error message; it is only called on error (no string work per point). With
// `nan_means_missing` (PCD) a point whose x, y and z are all NaN is a pixel without depth of an
// organised cloud: it is left out and counted in cloud.skipped_nan_points.
template <class Where>
void add_point(PointCloud& cloud, const double xyz[3], const CloudReadOptions& options,
               const std::string& name, Where&& where, bool nan_means_missing = false) {
  if (std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2])) {
    cloud.points.emplace_back(xyz[0], xyz[1], xyz[2]);
    return;
  }
  if (nan_means_missing && std::isnan(xyz[0]) && std::isnan(xyz[1]) && std::isnan(xyz[2])) {
    ++cloud.skipped_nan_points;
    return;
  }
  if (options.skip_non_finite) return;
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(xyz[k]))
      throw InputError(name, where() + ": coordinate " + axis_name(k) + " is not finite (" +
                                 (std::isnan(xyz[k]) ? "NaN" : "Inf") + ")");
  }
}

// The largest count we pre-allocate for: a header may lie about its counts.
std::size_t safe_reserve(std::uint64_t declared, std::size_t bytes_left, std::size_t min_bytes) {
  const std::uint64_t cap = bytes_left / std::max<std::size_t>(1, min_bytes) + 1;
  return static_cast<std::size_t>(std::min<std::uint64_t>(declared, cap));
}

Pose viewpoint_from_numbers(const std::vector<double>& v, const std::string& what) {
  return Pose(make_unit_quaternion(v[3], v[4], v[5], v[6], what), Vec3(v[0], v[1], v[2]));
}

// ---------------------------------------------------------------------------------------------
// PLY

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::kF32;
  bool is_list = false;
  Scalar count_type = Scalar::kUint8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  int line = 0;
  bool fixed_size() const {
    return std::none_of(properties.begin(), properties.end(),
                        [](const PlyProperty& p) { return p.is_list; });
  }
  std::size_t fixed_stride() const {
    std::size_t s = 0;
    for (const auto& p : properties) s += static_cast<std::size_t>(scalar_size(p.type));
    return s;
  }
};

bool ply_scalar(std::string_view name, Scalar& t) {
  struct Entry {
    std::string_view name;
    Scalar type;
  };
  static constexpr Entry kTypes[] = {
      {"char", Scalar::kInt8},     {"int8", Scalar::kInt8},     {"uchar", Scalar::kUint8},
      {"uint8", Scalar::kUint8},   {"short", Scalar::kInt16},   {"int16", Scalar::kInt16},
      {"ushort", Scalar::kUint16}, {"uint16", Scalar::kUint16}, {"int", Scalar::kInt32},
      {"int32", Scalar::kInt32},   {"uint", Scalar::kUint32},   {"uint32", Scalar::kUint32},
      {"float", Scalar::kF32},     {"float32", Scalar::kF32},   {"double", Scalar::kF64},
      {"float64", Scalar::kF64},
  };
  for (const auto& e : kTypes) {
    if (e.name == name) {
      t = e.type;
      return true;
    }
  }
  return false;
}

struct PlyHeader {
  enum class Format { kAscii, kBinaryLittleEndian, kBinaryBigEndian } format = Format::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_start = 0;  // byte offset of the first body byte
  int body_first_line = 0;     // line number of the first body line (ascii)
  std::size_t vertex_element = 0;
  std::size_t xyz_property[3] = {0, 0, 0};
  // A PCL-style "camera" element with view_px, view_py, view_pz: its first record is the
  // viewpoint (orientation not read).
  std::size_t camera_element = std::numeric_limits<std::size_t>::max();
  std::size_t camera_property[3] = {0, 0, 0};
  std::optional<Pose> viewpoint;

  // The property indices captured from element `ei` (x/y/z or view_p*), or nullptr.
  const std::size_t* captured(std::size_t ei) const {
    if (ei == vertex_element) return xyz_property;
    if (ei == camera_element) return camera_property;
    return nullptr;
  }
};

// A PCL-style camera element gives the viewpoint unless ugrasp's own comment already did.
void set_camera_viewpoint(PointCloud& cloud, const double v[3]) {
  if (!cloud.viewpoint && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))
    cloud.viewpoint = Pose(Quat::Identity(), Vec3(v[0], v[1], v[2]));
}

PlyHeader parse_ply_header(std::string_view text, const std::string& name) {
  PlyHeader h;
  LineReader lines(text);
  std::string_view line;
  if (!lines.next(line) || line != "ply")
    throw InputError(name, "line 1: not a PLY file (the first line must be 'ply')");
  bool have_format = false, have_end = false;
  while (lines.next(line)) {
    const int ln = lines.line_number();
    const auto tok = split_tokens(line);
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") {
      // ugrasp writes "comment ugrasp_viewpoint X Y Z QW QX QY QZ".
      if (tok.size() >= 2 && tok[1] == "ugrasp_viewpoint") {
        if (tok.size() != 9)
          throw InputError(name, line_prefix(ln) + "ugrasp_viewpoint needs 7 numbers");
        std::vector<double> v(7);
        for (int k = 0; k < 7; ++k) {
          if (!parse_double(tok[static_cast<std::size_t>(k) + 2], v[static_cast<std::size_t>(k)]) ||
              !std::isfinite(v[static_cast<std::size_t>(k)]))
            throw InputError(name, line_prefix(ln) + "ugrasp_viewpoint value " +
                                       std::to_string(k + 1) + " is not a finite number");
        }
        h.viewpoint = viewpoint_from_numbers(v, name + ": " + line_prefix(ln) + "viewpoint");
      }
      continue;
    }
    if (key == "format") {
      if (have_format) throw InputError(name, line_prefix(ln) + "second 'format' line");
      if (tok.size() != 3)
        throw InputError(name, line_prefix(ln) +
                                   "malformed format line (expected 'format "
                                   "ascii|binary_little_endian|binary_big_endian 1.0')");
      if (tok[1] == "ascii") {
        h.format = PlyHeader::Format::kAscii;
      } else if (tok[1] == "binary_little_endian") {
        h.format = PlyHeader::Format::kBinaryLittleEndian;
      } else if (tok[1] == "binary_big_endian") {
        h.format = PlyHeader::Format::kBinaryBigEndian;
      } else {
        throw InputError(name, line_prefix(ln) + "unknown format " + quoted(tok[1]));
      }
      if (tok[2] != "1.0")
        throw InputError(name, line_prefix(ln) + "unsupported PLY version " + quoted(tok[2]) +
                                   " (expected 1.0)");
      have_format = true;
      continue;
    }
    if (key == "element") {
      if (tok.size() != 3)
        throw InputError(name, line_prefix(ln) +
                                   "malformed element line (expected 'element "
                                   "NAME COUNT')");
      PlyElement e;
      e.name = std::string(tok[1]);
      e.line = ln;
      if (!parse_u64(tok[2], e.count))
        throw InputError(name, line_prefix(ln) + "element " + quoted(tok[1]) + " count " +
                                   quoted(tok[2]) + " is not a non-negative integer");
      for (const auto& other : h.elements)
        if (other.name == e.name)
          throw InputError(name,
                           line_prefix(ln) + "element " + quoted(tok[1]) + " is declared twice");
      h.elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (h.elements.empty())
        throw InputError(name, line_prefix(ln) + "property before any element");
      PlyProperty p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5)
          throw InputError(name, line_prefix(ln) +
                                     "malformed list property (expected "
                                     "'property list COUNT_TYPE ITEM_TYPE NAME')");
        if (!ply_scalar(tok[2], p.count_type))
          throw InputError(name, line_prefix(ln) + "unknown property type " + quoted(tok[2]));
        if (!ply_scalar(tok[3], p.type))
          throw InputError(name, line_prefix(ln) + "unknown property type " + quoted(tok[3]));
        if (is_float(p.count_type))
          throw InputError(name, line_prefix(ln) + "list count type " + quoted(tok[2]) +
                                     " must be an integer type");
        p.is_list = true;
        p.name = std::string(tok[4]);
      } else {
        if (tok.size() != 3)
          throw InputError(name, line_prefix(ln) +
                                     "malformed property line (expected 'property TYPE "
                                     "NAME')");
        if (!ply_scalar(tok[1], p.type))
          throw InputError(name, line_prefix(ln) + "unknown property type " + quoted(tok[1]));
        p.name = std::string(tok[2]);
      }
      auto& props = h.elements.back().properties;
      for (const auto& other : props)
        if (other.name == p.name)
          throw InputError(name, line_prefix(ln) + "property " + quoted(p.name) +
                                     " is declared twice in element " +
                                     quoted(h.elements.back().name));
      props.push_back(std::move(p));
      continue;
    }
    if (key == "end_header") {
      if (tok.size() != 1) throw InputError(name, line_prefix(ln) + "junk after end_header");
      have_end = true;
      break;
    }
    throw InputError(name, line_prefix(ln) + "unknown header keyword " + quoted(key));
  }
  if (!have_end)
    throw InputError(name, "malformed header: no 'end_header' line (file ends at line " +
                               std::to_string(lines.line_number()) + ")");
  if (!have_format) throw InputError(name, "malformed header: no 'format' line");
  h.body_start = lines.position();
  h.body_first_line = lines.line_number() + 1;

  // The vertex element and its x, y, z.
  std::size_t vi = h.elements.size();
  for (std::size_t i = 0; i < h.elements.size(); ++i)
    if (h.elements[i].name == "vertex") vi = i;
  if (vi == h.elements.size()) throw InputError(name, "header has no 'vertex' element");
  h.vertex_element = vi;
  const PlyElement& ve = h.elements[vi];
  for (int k = 0; k < 3; ++k) {
    std::size_t found = ve.properties.size();
    for (std::size_t j = 0; j < ve.properties.size(); ++j)
      if (ve.properties[j].name == axis_name(k)) found = j;
    if (found == ve.properties.size())
      throw InputError(name, "line " + std::to_string(ve.line) + ": element 'vertex' has no '" +
                                 axis_name(k) + "' property");
    const PlyProperty& p = ve.properties[found];
    if (p.is_list || !is_float(p.type))
      throw InputError(name, "vertex property '" + std::string(axis_name(k)) +
                                 "' must be a float or double scalar");
    h.xyz_property[k] = found;
  }
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    const PlyElement& ce = h.elements[i];
    if (ce.name != "camera" || ce.count == 0) continue;
    int have = 0;
    for (int k = 0; k < 3; ++k) {
      const std::string want = std::string("view_p") + axis_name(k);
      for (std::size_t j = 0; j < ce.properties.size(); ++j)
        if (ce.properties[j].name == want && !ce.properties[j].is_list) {
          h.camera_property[k] = j;
          ++have;
        }
    }
    if (have == 3) h.camera_element = i;
  }
  return h;
}

void read_ply_ascii(std::string_view text, const PlyHeader& h, const std::string& name,
                    const CloudReadOptions& options, PointCloud& cloud) {
  LineReader lines(text, h.body_start, h.body_first_line);
  std::string_view line;
  const std::size_t bytes_left = text.size() - h.body_start;
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool is_vertex = ei == h.vertex_element;
    const std::size_t* capture = h.captured(ei);
    if (is_vertex) cloud.points.reserve(safe_reserve(e.count, bytes_left, 6));
    std::vector<std::string_view> tok;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      bool got = false;
      while (lines.next(line)) {
        if (!is_blank(line)) {
          got = true;
          break;
        }
      }
      if (!got)
        throw InputError(name, "truncated body: the header declares " + std::to_string(e.count) +
                                   " " + quoted(e.name) + " elements but the file ends after " +
                                   std::to_string(i) + " of them (line " +
                                   std::to_string(lines.line_number()) + ")");
      const int ln = lines.line_number();
      split_tokens(line, tok);
      std::size_t t = 0;
      double xyz[3] = {0, 0, 0};
      const auto which = [&] { return quoted(e.name) + " " + std::to_string(i); };
      auto need = [&](std::size_t n) {
        if (t + n > tok.size())
          throw InputError(name, line_prefix(ln) + which() + " has " + std::to_string(tok.size()) +
                                     " values, fewer than its properties need");
      };
      for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
        const PlyProperty& p = e.properties[pi];
        std::uint64_t n_items = 1;
        if (p.is_list) {
          need(1);
          double c = 0;
          if (!parse_double(tok[t], c) || !fits_integer(c, p.count_type) || c < 0)
            throw InputError(name, line_prefix(ln) + which() + ": list '" + p.name + "' length " +
                                       quoted(tok[t]) + " is not a valid count");
          ++t;
          n_items = static_cast<std::uint64_t>(c);
          if (n_items > tok.size() - t)
            throw InputError(name, line_prefix(ln) + which() + ": list '" + p.name + "' declares " +
                                       std::to_string(n_items) + " items but the line has only " +
                                       std::to_string(tok.size() - t));
        }
        for (std::uint64_t k = 0; k < n_items; ++k) {
          need(1);
          double v = 0;
          if (!parse_real(tok[t], p.type == Scalar::kF32, v) ||
              (!is_float(p.type) && !fits_integer(v, p.type)))
            throw InputError(name, line_prefix(ln) + which() + ": property '" + p.name +
                                       "' value " + quoted(tok[t]) + " is not a valid number");
          ++t;
          if (capture && !p.is_list) {
            for (int a = 0; a < 3; ++a)
              if (pi == capture[a]) xyz[a] = v;
          }
        }
      }
      if (t != tok.size())
        throw InputError(name, line_prefix(ln) + which() + " has " + std::to_string(tok.size()) +
                                   " values but its properties take " + std::to_string(t) +
                                   " (one element per line)");
      if (is_vertex)
        add_point(cloud, xyz, options, name,
                  [&] { return line_prefix(ln) + "vertex " + std::to_string(i); });
      else if (capture && i == 0)
        set_camera_viewpoint(cloud, xyz);
    }
  }
  while (lines.next(line)) {
    if (!is_blank(line))
      throw InputError(name, line_prefix(lines.line_number()) +
                                 "data after the last declared element (the header's element "
                                 "counts do not match the body)");
  }
}

void read_ply_binary(std::string_view text, const PlyHeader& h, const std::string& name,
                     const CloudReadOptions& options, PointCloud& cloud) {
  const char* data = text.data();
  std::size_t pos = h.body_start;
  const std::size_t end = text.size();
  const std::endian order =
      h.format == PlyHeader::Format::kBinaryBigEndian ? std::endian::big : std::endian::little;
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool is_vertex = ei == h.vertex_element;
    const std::size_t* capture = h.captured(ei);
    auto truncated = [&](std::uint64_t i) {
      return InputError(name, "truncated body: " + quoted(e.name) + " " + std::to_string(i) +
                                  " of " + std::to_string(e.count) +
                                  " extends past the end of the file (byte offset " +
                                  std::to_string(pos) + " of " + std::to_string(end) + ")");
    };
    if (e.fixed_size() && (is_vertex || !capture)) {
      const std::size_t stride = e.fixed_stride();
      const std::size_t left = end - pos;
      if (stride > 0 && e.count > left / stride) throw truncated(left / stride);
      if (is_vertex) {
        std::size_t offset[3] = {0, 0, 0};
        Scalar type[3] = {Scalar::kF32, Scalar::kF32, Scalar::kF32};
        std::size_t off = 0;
        for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
          for (int a = 0; a < 3; ++a)
            if (pi == h.xyz_property[a]) {
              offset[a] = off;
              type[a] = e.properties[pi].type;
            }
          off += static_cast<std::size_t>(scalar_size(e.properties[pi].type));
        }
        cloud.points.reserve(static_cast<std::size_t>(e.count));
        for (std::uint64_t i = 0; i < e.count; ++i) {
          const char* rec = data + pos + i * stride;
          const double xyz[3] = {load_scalar(rec + offset[0], type[0], order),
                                 load_scalar(rec + offset[1], type[1], order),
                                 load_scalar(rec + offset[2], type[2], order)};
          add_point(cloud, xyz, options, name, [&] { return "vertex " + std::to_string(i); });
        }
      }
      pos += static_cast<std::size_t>(e.count) * stride;
      continue;
    }
    // Elements with list properties: walk record by record.
    if (is_vertex) cloud.points.reserve(safe_reserve(e.count, end - pos, 12));
    for (std::uint64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
        const PlyProperty& p = e.properties[pi];
        const std::size_t item = static_cast<std::size_t>(scalar_size(p.type));
        if (p.is_list) {
          const std::size_t cs = static_cast<std::size_t>(scalar_size(p.count_type));
          if (end - pos < cs) throw truncated(i);
          const std::int64_t n = load_count(data + pos, p.count_type, order);
          if (n < 0)
            throw InputError(name, quoted(e.name) + " " + std::to_string(i) + ": list '" + p.name +
                                       "' has a negative length (" + std::to_string(n) + ")");
          pos += cs;
          const auto un = static_cast<std::uint64_t>(n);
          if (item > 0 && un > (end - pos) / item) throw truncated(i);
          pos += static_cast<std::size_t>(un) * item;
        } else {
          if (end - pos < item) throw truncated(i);
          if (capture)
            for (int a = 0; a < 3; ++a)
              if (pi == capture[a]) xyz[a] = load_scalar(data + pos, p.type, order);
          pos += item;
        }
      }
      if (is_vertex)
        add_point(cloud, xyz, options, name, [&] { return "vertex " + std::to_string(i); });
      else if (capture && i == 0)
        set_camera_viewpoint(cloud, xyz);
    }
  }
  if (pos != end)
    throw InputError(name, std::to_string(end - pos) +
                               " bytes after the last declared element (the header's element "
                               "counts do not match the body)");
}

PointCloud parse_ply(std::string_view text, const std::string& name,
                     const CloudReadOptions& options) {
  const PlyHeader h = parse_ply_header(text, name);
  PointCloud cloud;
  cloud.viewpoint = h.viewpoint;
  if (h.format == PlyHeader::Format::kAscii)
    read_ply_ascii(text, h, name, options, cloud);
  else
    read_ply_binary(text, h, name, options, cloud);
  return cloud;
}

std::string format_ply(const PointCloud& cloud, const CloudWriteOptions& options) {
  const bool dbl = options.double_precision;
  std::string out = "ply\nformat ";
  out += options.binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  out += "comment written by ugrasp\n";
  if (cloud.viewpoint) {
    const Pose& v = *cloud.viewpoint;
    out += "comment ugrasp_viewpoint";
    append_pose(out, v);
    out += '\n';
  }
  out += "element vertex " + std::to_string(cloud.size()) + "\n";
  for (const char* a : {"x", "y", "z"})
    out += std::string("property ") + (dbl ? "double " : "float ") + a + "\n";
  out += "end_header\n";
  append_xyz_body(out, cloud, options);
  return out;
}

// ---------------------------------------------------------------------------------------------
// PCD v0.7

struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  std::uint64_t count = 1;
  Scalar scalar = Scalar::kF32;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  bool binary = false;
  bool compressed = false;  // DATA binary_compressed (LZF, fields column-wise)
  std::optional<Pose> viewpoint;
  std::size_t body_start = 0;
  int body_first_line = 0;
  std::size_t xyz_field[3] = {0, 0, 0};
};

PcdHeader parse_pcd_header(std::string_view text, const std::string& name) {
  PcdHeader h;
  LineReader lines(text);
  std::string_view line;
  bool have_fields = false, have_size = false, have_type = false, have_count = false;
  bool have_width = false, have_height = false, have_points = false, have_data = false;
  int fields_line = 0;
  std::vector<std::string_view> size_tok, type_tok, count_tok;
  int size_line = 0, type_line = 0, count_line = 0;
  while (lines.next(line)) {
    const int ln = lines.line_number();
    const auto tok = split_tokens(line);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string_view key = tok[0];
    auto once = [&](bool& seen) {
      if (seen)
        throw InputError(name,
                         line_prefix(ln) + "header field " + std::string(key) + " appears twice");
      seen = true;
    };
    auto unsigned_value = [&](std::uint64_t& v) {
      if (tok.size() != 2 || !parse_u64(tok[1], v))
        throw InputError(name, line_prefix(ln) + "header field " + std::string(key) +
                                   " needs one non-negative integer");
    };
    if (key == "VERSION") {
      if (tok.size() != 2 || (tok[1] != "0.7" && tok[1] != ".7"))
        throw InputError(name, line_prefix(ln) +
                                   "header field VERSION: only PCD v0.7 is "
                                   "supported (got " +
                                   (tok.size() > 1 ? quoted(tok[1]) : std::string("nothing")) +
                                   ")");
    } else if (key == "FIELDS") {
      once(have_fields);
      fields_line = ln;
      if (tok.size() < 2) throw InputError(name, line_prefix(ln) + "header field FIELDS is empty");
      for (std::size_t i = 1; i < tok.size(); ++i) {
        PcdField f;
        f.name = std::string(tok[i]);
        h.fields.push_back(f);
      }
    } else if (key == "SIZE") {
      once(have_size);
      size_tok.assign(tok.begin() + 1, tok.end());
      size_line = ln;
    } else if (key == "TYPE") {
      once(have_type);
      type_tok.assign(tok.begin() + 1, tok.end());
      type_line = ln;
    } else if (key == "COUNT") {
      once(have_count);
      count_tok.assign(tok.begin() + 1, tok.end());
      count_line = ln;
    } else if (key == "WIDTH") {
      once(have_width);
      unsigned_value(h.width);
    } else if (key == "HEIGHT") {
      once(have_height);
      unsigned_value(h.height);
    } else if (key == "POINTS") {
      once(have_points);
      unsigned_value(h.points);
    } else if (key == "VIEWPOINT") {
      if (tok.size() != 8)
        throw InputError(name, line_prefix(ln) +
                                   "header field VIEWPOINT needs 7 numbers "
                                   "(tx ty tz qw qx qy qz)");
      std::vector<double> v(7);
      for (std::size_t k = 0; k < 7; ++k)
        if (!parse_double(tok[k + 1], v[k]) || !std::isfinite(v[k]))
          throw InputError(name, line_prefix(ln) + "header field VIEWPOINT value " +
                                     std::to_string(k + 1) + " is not a finite number");
      h.viewpoint = viewpoint_from_numbers(v, name + ": " + line_prefix(ln) + "VIEWPOINT");
    } else if (key == "DATA") {
      if (tok.size() != 2)
        throw InputError(name, line_prefix(ln) + "header field DATA needs one value");
      if (tok[1] == "ascii") {
        h.binary = false;
      } else if (tok[1] == "binary") {
        h.binary = true;
      } else if (tok[1] == "binary_compressed") {
        h.binary = true;
        h.compressed = true;
      } else {
        throw InputError(name,
                         line_prefix(ln) + "header field DATA: unknown encoding " + quoted(tok[1]));
      }
      have_data = true;
      break;
    } else {
      throw InputError(name, line_prefix(ln) + "unknown header field " + quoted(key));
    }
  }
  if (!have_data)
    throw InputError(name, "malformed header: no DATA line (file ends at line " +
                               std::to_string(lines.line_number()) + ")");
  if (!have_fields) throw InputError(name, "malformed header: no FIELDS line");
  if (!have_size) throw InputError(name, "malformed header: no SIZE line");
  if (!have_type) throw InputError(name, "malformed header: no TYPE line");
  if (!have_width) throw InputError(name, "malformed header: no WIDTH line");
  if (!have_points) throw InputError(name, "malformed header: no POINTS line");
  const std::size_t n = h.fields.size();
  auto check_len = [&](const std::vector<std::string_view>& t, const char* what, int ln) {
    if (t.size() != n)
      throw InputError(name, line_prefix(ln) + "header field " + what + " has " +
                                 std::to_string(t.size()) + " entries but FIELDS has " +
                                 std::to_string(n) + " (line " + std::to_string(fields_line) + ")");
  };
  check_len(size_tok, "SIZE", size_line);
  check_len(type_tok, "TYPE", type_line);
  if (have_count) check_len(count_tok, "COUNT", count_line);
  for (std::size_t i = 0; i < n; ++i) {
    PcdField& f = h.fields[i];
    std::uint64_t s = 0;
    if (!parse_u64(size_tok[i], s) || (s != 1 && s != 2 && s != 4 && s != 8))
      throw InputError(name, line_prefix(size_line) + "header field SIZE of '" + f.name + "' is " +
                                 quoted(size_tok[i]) + " (expected 1, 2, 4 or 8)");
    f.size = static_cast<int>(s);
    if (type_tok[i].size() != 1 ||
        (type_tok[i][0] != 'F' && type_tok[i][0] != 'I' && type_tok[i][0] != 'U'))
      throw InputError(name, line_prefix(type_line) + "header field TYPE of '" + f.name + "' is " +
                                 quoted(type_tok[i]) + " (expected F, I or U)");
    f.type = type_tok[i][0];
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      throw InputError(name, line_prefix(size_line) + "header field SIZE of float field '" +
                                 f.name + "' must be 4 or 8");
    if (f.type == 'F') {
      f.scalar = f.size == 4 ? Scalar::kF32 : Scalar::kF64;
    } else {
      static constexpr Scalar kSigned[] = {Scalar::kInt8, Scalar::kInt16, Scalar::kInt32,
                                           Scalar::kInt64};
      static constexpr Scalar kUnsigned[] = {Scalar::kUint8, Scalar::kUint16, Scalar::kUint32,
                                             Scalar::kUint64};
      const int idx = f.size == 1 ? 0 : f.size == 2 ? 1 : f.size == 4 ? 2 : 3;
      f.scalar = f.type == 'I' ? kSigned[idx] : kUnsigned[idx];
    }
    if (have_count) {
      if (!parse_u64(count_tok[i], f.count) || f.count == 0 || f.count > (1u << 20))
        throw InputError(name, line_prefix(count_line) + "header field COUNT of '" + f.name +
                                   "' is " + quoted(count_tok[i]) +
                                   " (expected a positive integer)");
    }
  }
  if (!have_height) h.height = 1;
  if (h.width != 0 && h.height > std::numeric_limits<std::uint64_t>::max() / h.width)
    throw InputError(name, "header fields WIDTH x HEIGHT overflow");
  if (h.width * h.height != h.points)
    throw InputError(name, "header field POINTS (" + std::to_string(h.points) +
                               ") does not match WIDTH x HEIGHT (" + std::to_string(h.width) +
                               " x " + std::to_string(h.height) + ")");
  for (int k = 0; k < 3; ++k) {
    std::size_t found = n;
    for (std::size_t i = 0; i < n; ++i)
      if (h.fields[i].name == axis_name(k)) {
        if (found != n)
          throw InputError(name,
                           "header field FIELDS names '" + std::string(axis_name(k)) + "' twice");
        found = i;
      }
    if (found == n)
      throw InputError(name,
                       "header field FIELDS has no '" + std::string(axis_name(k)) + "' field");
    if (h.fields[found].type != 'F' || h.fields[found].count != 1)
      throw InputError(name,
                       "field '" + std::string(axis_name(k)) + "' must have TYPE F and COUNT 1");
    h.xyz_field[k] = found;
  }
  h.body_start = lines.position();
  h.body_first_line = lines.line_number() + 1;
  return h;
}

void read_pcd_ascii(std::string_view text, const PcdHeader& h, const std::string& name,
                    const CloudReadOptions& options, PointCloud& cloud) {
  std::size_t values_per_point = 0;
  for (const auto& f : h.fields) values_per_point += static_cast<std::size_t>(f.count);
  LineReader lines(text, h.body_start, h.body_first_line);
  std::string_view line;
  cloud.points.reserve(safe_reserve(h.points, text.size() - h.body_start, 6));
  std::uint64_t i = 0;
  std::vector<std::string_view> tok;
  while (lines.next(line)) {
    if (is_blank(line)) continue;
    const int ln = lines.line_number();
    if (i == h.points)
      throw InputError(name, line_prefix(ln) + "more data lines than the header's POINTS (" +
                                 std::to_string(h.points) + ")");
    split_tokens(line, tok);
    if (tok.size() != values_per_point)
      throw InputError(name, line_prefix(ln) + "point " + std::to_string(i) + " has " +
                                 std::to_string(tok.size()) +
                                 " values, the header's FIELDS/COUNT "
                                 "need " +
                                 std::to_string(values_per_point));
    double xyz[3] = {0, 0, 0};
    std::size_t t = 0;
    for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
      const PcdField& f = h.fields[fi];
      for (std::uint64_t c = 0; c < f.count; ++c, ++t) {
        double v = 0;
        // PCL writes integer fields as integers and may write "nan" for float fields.
        if (!parse_real(tok[t], f.scalar == Scalar::kF32, v) ||
            (f.type != 'F' && !fits_integer(v, f.scalar)))
          throw InputError(name, line_prefix(ln) + "point " + std::to_string(i) + ": field '" +
                                     f.name + "' value " + quoted(tok[t]) +
                                     " is not a valid number");
        for (int a = 0; a < 3; ++a)
          if (fi == h.xyz_field[a]) xyz[a] = v;
      }
    }
    add_point(
        cloud, xyz, options, name, [&] { return line_prefix(ln) + "point " + std::to_string(i); },
        true);
    ++i;
  }
  if (i != h.points)
    throw InputError(name, "truncated body: the header's POINTS is " + std::to_string(h.points) +
                               " but the file has " + std::to_string(i) + " data lines");
}

void read_pcd_binary(std::string_view text, const PcdHeader& h, const std::string& name,
                     const CloudReadOptions& options, PointCloud& cloud) {
  std::size_t record = 0;
  std::size_t offset[3] = {0, 0, 0};
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    for (int a = 0; a < 3; ++a)
      if (fi == h.xyz_field[a]) offset[a] = record;
    record += static_cast<std::size_t>(h.fields[fi].size) * h.fields[fi].count;
  }
  const std::size_t left = text.size() - h.body_start;
  if (h.points > left / record)
    throw InputError(name, "truncated body: point " + std::to_string(left / record) + " of " +
                               std::to_string(h.points) + " extends past the end of the file (" +
                               std::to_string(left) + " data bytes, " + std::to_string(record) +
                               " per point)");
  const std::size_t need = static_cast<std::size_t>(h.points) * record;
  if (need != left)
    throw InputError(name, std::to_string(left - need) +
                               " bytes after the last point (the header's POINTS does not match "
                               "the data)");
  const char* base = text.data() + h.body_start;
  Scalar type[3];
  for (int a = 0; a < 3; ++a) type[a] = h.fields[h.xyz_field[a]].scalar;
  cloud.points.reserve(static_cast<std::size_t>(h.points));
  for (std::uint64_t i = 0; i < h.points; ++i) {
    const char* rec = base + i * record;
    const double xyz[3] = {load_scalar(rec + offset[0], type[0]),
                           load_scalar(rec + offset[1], type[1]),
                           load_scalar(rec + offset[2], type[2])};
    add_point(
        cloud, xyz, options, name, [&] { return "point " + std::to_string(i); }, true);
  }
}

// DATA binary_compressed, as PCL writes it: uint32 compressed size, uint32 uncompressed size
// (little-endian), then that many bytes of LZF data. Decompressed, the fields are column-wise:
// all points' first field, then all points' second field, ... (a block of SIZE x COUNT x POINTS
// bytes each), the padding fields '_' left out.
void read_pcd_compressed(std::string_view text, const PcdHeader& h, const std::string& name,
                         const CloudReadOptions& options, PointCloud& cloud) {
  const std::string what = "DATA binary_compressed: ";
  const std::size_t left = text.size() - h.body_start;
  if (left < 8)
    throw InputError(name, "truncated body: " + what +
                               "the body must start with two 4-byte sizes (compressed, "
                               "uncompressed) but has " +
                               std::to_string(left) + " bytes");
  const char* body = text.data() + h.body_start;
  const std::uint64_t compressed = load<std::uint32_t>(body, std::endian::little);
  const std::uint64_t uncompressed = load<std::uint32_t>(body + 4, std::endian::little);
  std::uint64_t record = 0;  // bytes per point without padding
  std::uint64_t block_start[3] = {0, 0, 0};
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    const PcdField& f = h.fields[fi];
    if (f.name == "_") continue;
    for (int a = 0; a < 3; ++a)
      if (fi == h.xyz_field[a]) block_start[a] = record;  // times POINTS below
    record += static_cast<std::uint64_t>(f.size) * f.count;
  }
  if (h.points > std::numeric_limits<std::uint32_t>::max() / record)
    throw InputError(name, what + "POINTS (" + std::to_string(h.points) + ") x " +
                               std::to_string(record) +
                               " bytes per point does not fit the 4-byte uncompressed size");
  const std::uint64_t expected = h.points * record;
  if (uncompressed != expected)
    throw InputError(name, what + "uncompressed size " + std::to_string(uncompressed) +
                               " does not match POINTS x bytes per point (" +
                               std::to_string(h.points) + " x " + std::to_string(record) + " = " +
                               std::to_string(expected) + ")");
  if (compressed > left - 8)
    throw InputError(name, "truncated body: " + what + "compressed size " +
                               std::to_string(compressed) + " but the file has " +
                               std::to_string(left - 8) + " bytes after the sizes");
  if (compressed < left - 8)
    throw InputError(name, std::to_string(left - 8 - compressed) + " bytes after the " +
                               std::to_string(compressed) + " bytes of compressed data (" + what +
                               "compressed size)");
  if (expected == 0) {
    if (compressed != 0)
      throw InputError(name, what + "compressed size " + std::to_string(compressed) +
                                 " for an empty cloud (POINTS 0)");
    return;
  }
  // An LZF back-reference copies at most 264 bytes and takes 3: no stream expands more than 88
  // times, so a larger uncompressed size is corrupt and is refused before allocating it.
  constexpr std::uint64_t kMaxExpansion = 88;
  if (uncompressed > kMaxExpansion * compressed)
    throw InputError(name, what + "uncompressed size " + std::to_string(uncompressed) +
                               " is more than LZF can expand " + std::to_string(compressed) +
                               " bytes (compressed size) to");
  std::string columns(static_cast<std::size_t>(uncompressed), '\0');
  const unsigned got = lzf_decompress(body + 8, static_cast<unsigned>(compressed), columns.data(),
                                      static_cast<unsigned>(uncompressed));
  if (got != uncompressed)
    throw InputError(name, what + "the LZF data is corrupt: it does not decompress to the " +
                               std::to_string(uncompressed) + " bytes of the uncompressed size" +
                               (got == 0 ? "" : " (got " + std::to_string(got) + ")"));
  const char* column[3];
  Scalar type[3];
  std::size_t step[3];
  for (int a = 0; a < 3; ++a) {
    const PcdField& f = h.fields[h.xyz_field[a]];
    column[a] = columns.data() + block_start[a] * h.points;
    type[a] = f.scalar;
    step[a] = static_cast<std::size_t>(f.size);
  }
  cloud.points.reserve(static_cast<std::size_t>(h.points));
  for (std::uint64_t i = 0; i < h.points; ++i) {
    const double xyz[3] = {load_scalar(column[0] + i * step[0], type[0]),
                           load_scalar(column[1] + i * step[1], type[1]),
                           load_scalar(column[2] + i * step[2], type[2])};
    add_point(
        cloud, xyz, options, name, [&] { return "point " + std::to_string(i); }, true);
  }
}

PointCloud parse_pcd(std::string_view text, const std::string& name,
                     const CloudReadOptions& options) {
  const PcdHeader h = parse_pcd_header(text, name);
  PointCloud cloud;
  cloud.viewpoint = h.viewpoint;
  if (h.compressed)
    read_pcd_compressed(text, h, name, options, cloud);
  else if (h.binary)
    read_pcd_binary(text, h, name, options, cloud);
  else
    read_pcd_ascii(text, h, name, options, cloud);
  return cloud;
}

std::string format_pcd(const PointCloud& cloud, const CloudWriteOptions& options) {
  const bool dbl = options.double_precision;
  const std::string n = std::to_string(cloud.size());
  std::string out = "# .PCD v0.7 - Point Cloud Data file format (written by ugrasp)\n";
  out += "VERSION 0.7\nFIELDS x y z\n";
  out += dbl ? "SIZE 8 8 8\n" : "SIZE 4 4 4\n";
  out += "TYPE F F F\nCOUNT 1 1 1\n";
  out += "WIDTH " + n + "\nHEIGHT 1\nVIEWPOINT";
  append_pose(out, cloud.viewpoint.value_or(Pose::identity()));
  out += "\nPOINTS " + n + "\n";
  out += options.binary ? "DATA binary\n" : "DATA ascii\n";
  append_xyz_body(out, cloud, options);
  return out;
}

// ---------------------------------------------------------------------------------------------
// .xyz text: "x y z [more columns]" per line; '#' starts a comment; commas also separate.

PointCloud parse_xyz(std::string_view text, const std::string& name,
                     const CloudReadOptions& options) {
  PointCloud cloud;
  LineReader lines(text);
  std::string_view line;
  std::size_t columns = 0;  // the first data line fixes the column count
  std::size_t index = 0;    // data lines so far
  std::string buffer;
  std::vector<std::string_view> tok;
  while (lines.next(line)) {
    const int ln = lines.line_number();
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) {
      // ugrasp writes the viewpoint as "# viewpoint X Y Z" before the points.
      const auto comment = split_tokens(line.substr(hash + 1));
      if (cloud.empty() && comment.size() == 4 && comment[0] == "viewpoint") {
        double v[3];
        for (int k = 0; k < 3; ++k)
          if (!parse_double(comment[static_cast<std::size_t>(k) + 1], v[k]) || !std::isfinite(v[k]))
            throw InputError(name, line_prefix(ln) + "viewpoint value " + std::to_string(k + 1) +
                                       " is not a finite number");
        cloud.viewpoint = Pose(Quat::Identity(), Vec3(v[0], v[1], v[2]));
      }
      line = line.substr(0, hash);
    }
    std::string_view data = line;
    if (line.find(',') != std::string_view::npos) {
      buffer.assign(line);
      std::replace(buffer.begin(), buffer.end(), ',', ' ');
      data = buffer;
    }
    split_tokens(data, tok);
    if (tok.empty()) continue;
    const auto where = [&] { return line_prefix(ln) + "point " + std::to_string(index); };
    if (tok.size() < 3)
      throw InputError(
          name, where() + " has " + std::to_string(tok.size()) + " values (expected 'x y z')");
    if (columns == 0) columns = tok.size();
    if (tok.size() != columns)
      throw InputError(name, where() + " has " + std::to_string(tok.size()) +
                                 " columns but the first data line has " + std::to_string(columns));
    double xyz[3];
    for (std::size_t k = 0; k < tok.size(); ++k) {
      double v = 0;
      if (!parse_double(tok[k], v))
        throw InputError(name, where() + ": column " + std::to_string(k + 1) + " value " +
                                   quoted(tok[k]) + " is not a number");
      if (k < 3) xyz[k] = v;
    }
    add_point(cloud, xyz, options, name, where);
    ++index;
  }
  return cloud;
}

std::string format_xyz(const PointCloud& cloud, const CloudWriteOptions& options) {
  std::string out;
  if (cloud.viewpoint) {
    const Vec3& t = cloud.viewpoint->translation;
    out += "# viewpoint ";
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_number(out, t[k], false);
    }
    out += '\n';
  }
  CloudWriteOptions text = options;
  text.binary = false;  // .xyz is always text
  append_xyz_body(out, cloud, text);
  return out;
}

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

CloudFormat cloud_format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return CloudFormat::kPly;
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".xyz") return CloudFormat::kXyz;
  throw InputError(path, "unknown point-cloud file extension " +
                             (ext.empty() ? std::string("(none)") : quoted(ext)) +
                             " (expected .ply, .pcd or .xyz)");
}

PointCloud parse_point_cloud(std::string_view contents, CloudFormat format, const std::string& name,
                             const CloudReadOptions& options) {
  switch (format) {
    case CloudFormat::kPly:
      return parse_ply(contents, name, options);
    case CloudFormat::kPcd:
      return parse_pcd(contents, name, options);
    case CloudFormat::kXyz:
      return parse_xyz(contents, name, options);
  }
  throw InputError(name, "unknown cloud format");
}

PointCloud read_point_cloud(const std::string& path, const CloudReadOptions& options) {
  const CloudFormat format = cloud_format_from_path(path);
  const std::string contents = read_text_file(path);
  return parse_point_cloud(contents, format, path, options);
}

std::string format_point_cloud(const PointCloud& cloud, CloudFormat format,
                               const CloudWriteOptions& options) {
  const double float_max = static_cast<double>(std::numeric_limits<float>::max());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite())
      throw InputError("point cloud", "point " + std::to_string(i) + " is not finite");
    if (!options.double_precision && cloud.points[i].cwiseAbs().maxCoeff() > float_max)
      throw InputError("point cloud", "point " + std::to_string(i) +
                                          " does not fit in float; write double precision");
  }
  switch (format) {
    case CloudFormat::kPly:
      return format_ply(cloud, options);
    case CloudFormat::kPcd:
      return format_pcd(cloud, options);
    case CloudFormat::kXyz:
      return format_xyz(cloud, options);
  }
  throw InputError("point cloud", "unknown cloud format");
}

void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       const CloudWriteOptions& options) {
  const CloudFormat format = cloud_format_from_path(path);
  write_file_atomically(path, format_point_cloud(cloud, format, options));
}

}  // namespace ugrasp::io
