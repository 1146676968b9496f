#include "ugrasp/io/json.hpp"

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/parse.hpp"

namespace ugrasp::io {

nlohmann::json vec_to_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json pose_to_json(const Pose& p) {
  const Quat& q = p.rotation;
  return {{"position", vec_to_json(p.translation)}, {"orientation", {q.w(), q.x(), q.y(), q.z()}}};
}

static std::vector<double> numbers(const nlohmann::json& j, const std::string& key, std::size_t n,
                                   const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where, "missing field '" + key + "'");
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != n)
    throw InputError(where,
                     "field '" + key + "' must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> v;
  for (std::size_t i = 0; i < n; ++i) {
    if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
      throw InputError(where,
                       "field '" + key + "'[" + std::to_string(i) + "] is not a finite number");
    v.push_back(a[i].get<double>());
  }
  return v;
}

Pose pose_from_json(const nlohmann::json& j, const std::string& where) {
  const auto t = numbers(j, "position", 3, where);
  const auto q = numbers(j, "orientation", 4, where);
  return Pose(make_unit_quaternion(q[0], q[1], q[2], q[3], where + " orientation"),
              Vec3(t[0], t[1], t[2]));
}

nlohmann::json matrix_to_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace ugrasp::io
