#include "ugrasp/io/parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "ugrasp/core/error.hpp"

namespace ugrasp::io {

std::vector<double> parse_numbers(const std::string& text, int expected, const std::string& what) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string field =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const int index = static_cast<int>(out.size());
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end == field.c_str() || *end != '\0')
      throw InputError(what,
                       "value " + std::to_string(index + 1) + " ('" + field + "') is not a number");
    if (errno == ERANGE && std::abs(v) == HUGE_VAL)  // overflow; underflow keeps the tiny value
      throw InputError(what,
                       "value " + std::to_string(index + 1) + " ('" + field + "') is out of range");
    if (!std::isfinite(v))
      throw InputError(what, "value " + std::to_string(index + 1) + " is not finite");
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (expected >= 0 && static_cast<int>(out.size()) != expected)
    throw InputError(what, "expected " + std::to_string(expected) +
                               " comma-separated numbers, got " + std::to_string(out.size()));
  return out;
}

double parse_number(const std::string& text, const std::string& what) {
  return parse_numbers(text, 1, what)[0];
}

std::uint64_t parse_count(const std::string& text, std::uint64_t lo, std::uint64_t hi,
                          const std::string& what) {
  const auto range = [&] { return " (" + std::to_string(lo) + ".." + std::to_string(hi) + ")"; };
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
    throw InputError(what, "'" + text + "' is not a whole number" + range());
  std::uint64_t v = 0;
  for (char c : text) {
    const auto digit = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - digit) / 10)
      throw InputError(what, "'" + text + "' is out of range" + range());
    v = 10 * v + digit;
  }
  if (v < lo || v > hi) throw InputError(what, "'" + text + "' is out of range" + range());
  return v;
}

Vec3 parse_vec3(const std::string& text, const std::string& what) {
  const auto v = parse_numbers(text, 3, what);
  return {v[0], v[1], v[2]};
}

Quat make_unit_quaternion(double w, double x, double y, double z, const std::string& what) {
  Quat q(w, x, y, z);
  const double n = q.norm();
  if (!(n > 1e-12) || !std::isfinite(n))
    throw InputError(what, "quaternion (qw, qx, qy, qz) is zero or not finite");
  q.coeffs() /= n;
  return q;
}

Pose parse_pose(const std::string& text, const std::string& what) {
  const auto v = parse_numbers(text, 7, what);
  return Pose(make_unit_quaternion(v[3], v[4], v[5], v[6], what), Vec3(v[0], v[1], v[2]));
}

}  // namespace ugrasp::io
