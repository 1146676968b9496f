// SPEC strings -> shape models (include/ugrasp/io/shape_spec.hpp).
#include "ugrasp/io/shape_spec.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/io/parse.hpp"

namespace ugrasp::io {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

const char* const kExpected =
    "expected box:SX,SY,SZ, cylinder:R,H, sphere:R, mesh:PATH[,SCALE] or an object .yaml file";

std::string number_text(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// Every dimension must be a positive, finite length.
void require_positive(const std::string& where, const std::string& field, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw InputError(where,
                     field + " must be a positive length in metres (got " + number_text(v) + ")");
}

AnyShape load_mesh(const std::string& args, const std::string& where) {
  std::string file = args;
  double scale = 1.0;
  const std::size_t comma = args.rfind(',');
  if (comma != std::string::npos) {
    const std::string tail = args.substr(comma + 1);
    double v = 0;
    const auto res = std::from_chars(tail.data(), tail.data() + tail.size(), v);
    if (!tail.empty() && res.ec == std::errc() && res.ptr == tail.data() + tail.size()) {
      file = args.substr(0, comma);
      if (!(v > 0.0) || !std::isfinite(v))
        throw InputError(where, "mesh SCALE must be a positive number (got " + tail + ")");
      scale = v;
    }
  }
  if (file.empty()) throw InputError(where, "mesh needs a file path (mesh:PATH[,SCALE])");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(where, "mesh file '" + file + "' " +
                                (std::filesystem::exists(file, ec) ? "is not a regular file"
                                                                   : "does not exist"));
  try {
    return read_triangle_mesh(file, scale);
  } catch (const InputError& e) {
    throw InputError(where, e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(where, e.what());
  }
}

}  // namespace

bool is_object_file_spec(const std::string& spec) {
  const std::string l = lower(spec);
  for (const char* kind : {"box:", "cylinder:", "sphere:", "mesh:"})
    if (l.rfind(kind, 0) == 0) return false;
  return ends_with(l, ".yaml") || ends_with(l, ".yml");
}

AnyShape load_shape(const std::string& spec, const std::string& what) {
  const std::string where = what + " '" + spec + "'";
  if (spec.empty()) throw InputError(what, std::string("empty shape spec (") + kExpected + ")");
  const std::size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? "" : lower(spec.substr(0, colon));
  const std::string args = colon == std::string::npos ? "" : spec.substr(colon + 1);
  try {
    if (kind == "box") {
      const auto v = parse_numbers(args, 3, where);
      require_positive(where, "box side SX", v[0]);
      require_positive(where, "box side SY", v[1]);
      require_positive(where, "box side SZ", v[2]);
      return Box(v[0], v[1], v[2]);
    }
    if (kind == "cylinder") {
      const auto v = parse_numbers(args, 2, where);
      require_positive(where, "cylinder radius R", v[0]);
      require_positive(where, "cylinder height H", v[1]);
      return Cylinder(v[0], v[1]);
    }
    if (kind == "sphere") {
      const auto v = parse_numbers(args, 1, where);
      require_positive(where, "sphere radius R", v[0]);
      return Sphere(v[0]);
    }
    if (kind == "mesh") return load_mesh(args, where);
  } catch (const std::invalid_argument& e) {  // a model's own check (should not be reached)
    throw InputError(where, e.what());
  }
  if (is_object_file_spec(spec)) {
    try {
      return load_object_file(spec).shape;
    } catch (const InputError& e) {
      throw InputError(what, e.what());
    }
  }
  if (colon != std::string::npos)
    throw InputError(where,
                     "unknown shape kind '" + spec.substr(0, colon) + "' (" + kExpected + ")");
  throw InputError(where, std::string("not a shape spec (") + kExpected + ")");
}

}  // namespace ugrasp::io
