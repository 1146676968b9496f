// Loader of "ugrasp.robot/1" model files (docs/robot.md, "Model file"). Every key is checked:
// missing, malformed and unknown keys raise InputError("<file>", "<key path>: <problem>").
#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "ugrasp/core/error.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::robot {
namespace {

constexpr const char* kFormat = "ugrasp.robot/1";

class Reader {
 public:
  explicit Reader(std::string label) : label_(std::move(label)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw InputError(label_, path + ": " + what);
  }
  // Same, with the line of `node` when it has one.
  [[noreturn]] void fail(const std::string& path, const std::string& what,
                         const YAML::Node& node) const {
    if (node.IsDefined() && !node.Mark().is_null())
      throw InputError(label_,
                       path + ": " + what + " (line " + std::to_string(node.Mark().line + 1) + ")");
    fail(path, what);
  }

  void expect_map(const YAML::Node& n, const std::string& path) const {
    if (!n.IsMap()) fail(path, "must be a mapping", n);
  }
  void expect_seq(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence()) fail(path, "must be a list", n);
  }

  // Fails on a key not in `allowed` (typos must not be silently ignored).
  void only_keys(const YAML::Node& map, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    expect_map(map, path);
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(join(path, key), "unknown key (allowed: " + list + ")", it->first);
      }
    }
  }

  YAML::Node need(const YAML::Node& map, const char* key, const std::string& path) const {
    expect_map(map, path);
    YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) fail(join(path, key), "missing");
    return n;
  }
  static YAML::Node maybe(const YAML::Node& map, const char* key) {
    YAML::Node n = map[key];
    // Absent (or null) -> an undefined node, which tests false; a default Node() would test true.
    return (n.IsDefined() && !n.IsNull()) ? n : YAML::Node(YAML::NodeType::Undefined);
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  std::string text(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(path, "must be a non-empty string", n);
    return n.Scalar();
  }

  // A finite number, or a fraction "p/q" of two (e.g. -1/3 for a tendon coupling).
  double number(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(path, "must be a number", n);
    const std::string& s = n.Scalar();
    const auto parse = [&](const std::string& t, double& v) {
      char* end = nullptr;
      errno = 0;
      v = std::strtod(t.c_str(), &end);
      return !t.empty() && end != t.c_str() && *end == '\0' && errno != ERANGE;
    };
    double v = 0.0;
    if (!parse(s, v)) {
      const std::size_t slash = s.find('/');
      double p = 0.0, q = 0.0;
      if (slash == std::string::npos || !parse(s.substr(0, slash), p) ||
          !parse(s.substr(slash + 1), q) || q == 0.0)
        fail(path, "'" + s + "' is not a number", n);
      v = p / q;
    }
    if (!std::isfinite(v)) fail(path, "must be finite", n);
    return v;
  }
  double positive(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (!(v > 0)) fail(path, "must be > 0", n);
    return v;
  }
  double angle(const YAML::Node& n, const std::string& path) const {
    return number(n, path) * angle_scale;
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& path, std::size_t count,
                              bool angles = false) const {
    expect_seq(n, path);
    if (count > 0 && n.size() != count)
      fail(path, "must have " + std::to_string(count) + " numbers, has " + std::to_string(n.size()),
           n);
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i)
      v.push_back(angles ? angle(n[i], index(path, i)) : number(n[i], index(path, i)));
    return v;
  }
  Vec3 vec3(const YAML::Node& n, const std::string& path) const {
    const auto v = numbers(n, path, 3);
    return {v[0], v[1], v[2]};
  }

  // 3x3 rows; must be a rotation to 2e-3 (tables printed with 4-6 digits), then projected onto
  // SO(3) (nearest rotation, SVD) so frames stay rigid.
  Mat3 rotation_rows(const YAML::Node& n, const std::string& path, int cols = 3) const {
    expect_seq(n, path);
    if (n.size() != 3) fail(path, "must have 3 rows", n);
    Mat3 r;
    for (int i = 0; i < 3; ++i) {
      const auto row = numbers(n[i], index(path, i), cols);
      for (int j = 0; j < 3; ++j) r(i, j) = row[j];
    }
    return to_rotation(r, path, n);
  }
  Mat3 to_rotation(const Mat3& r, const std::string& path, const YAML::Node& n) const {
    if ((r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() > 2e-3 || r.determinant() < 0)
      fail(path, "is not a rotation matrix (orthonormal, det +1)", n);
    Eigen::JacobiSVD<Mat3> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
    return svd.matrixU() * svd.matrixV().transpose();
  }

  // {rotation: 3x3 rows, translation: [x, y, z]} or {matrix: 3x4 or 4x4 rows}.
  Transform transform(const YAML::Node& n, const std::string& path) const {
    only_keys(n, path, {"rotation", "translation", "matrix"});
    Transform t = Transform::Identity();
    if (YAML::Node m = maybe(n, "matrix")) {
      if (maybe(n, "rotation") || maybe(n, "translation"))
        fail(path, "give either matrix or rotation/translation", n);
      const std::string mp = join(path, "matrix");
      expect_seq(m, mp);
      if (m.size() != 3 && m.size() != 4) fail(mp, "must have 3 or 4 rows", m);
      Mat3 r;
      for (int i = 0; i < 3; ++i) {
        const auto row = numbers(m[i], index(mp, i), 4);
        for (int j = 0; j < 3; ++j) r(i, j) = row[j];
        t.translation()[i] = row[3];
      }
      if (m.size() == 4) {
        const auto last = numbers(m[3], index(mp, 3), 4);
        if (last[0] != 0 || last[1] != 0 || last[2] != 0 || last[3] != 1)
          fail(index(mp, 3), "must be [0, 0, 0, 1]", m[3]);
      }
      t.linear() = to_rotation(r, mp, m);
      return t;
    }
    if (YAML::Node r = maybe(n, "rotation")) t.linear() = rotation_rows(r, join(path, "rotation"));
    if (YAML::Node p = maybe(n, "translation"))
      t.translation() = vec3(p, join(path, "translation"));
    return t;
  }

  double angle_scale = 1.0;

 private:
  std::string label_;
};

void check_limits(const Reader& rd, double lo, double hi, const std::string& path,
                  const YAML::Node& n) {
  if (!(lo <= hi)) rd.fail(path, "min > max", n);
}

std::vector<JointSpec> read_joints(const Reader& rd, const YAML::Node& n, const std::string& path) {
  rd.expect_seq(n, path);
  if (n.size() == 0) rd.fail(path, "must list at least one joint", n);
  if (n.size() > static_cast<std::size_t>(kMaxJoints))
    rd.fail(path, "more than " + std::to_string(kMaxJoints) + " joints", n);
  std::vector<JointSpec> joints;
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = Reader::index(path, i);
    rd.only_keys(n[i], p, {"name", "min", "max", "description"});
    JointSpec j;
    j.name = rd.text(rd.need(n[i], "name", p), Reader::join(p, "name"));
    j.min = rd.angle(rd.need(n[i], "min", p), Reader::join(p, "min"));
    j.max = rd.angle(rd.need(n[i], "max", p), Reader::join(p, "max"));
    check_limits(rd, j.min, j.max, p, n[i]);
    if (!names.insert(j.name).second)
      rd.fail(Reader::join(p, "name"), "duplicate joint '" + j.name + "'", n[i]);
    joints.push_back(std::move(j));
  }
  return joints;
}

int find_joint(const std::vector<JointSpec>& joints, const std::string& name) {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

// {joint_name: coefficient, ...} -> dense row.
std::vector<double> read_coefficients(const Reader& rd, const YAML::Node& n,
                                      const std::vector<JointSpec>& joints,
                                      const std::string& path) {
  rd.expect_map(n, path);
  std::vector<double> row(joints.size(), 0.0);
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string name = it->first.Scalar();
    const int j = find_joint(joints, name);
    if (j < 0) rd.fail(Reader::join(path, name), "not a joint of this chain", it->first);
    row[j] = rd.number(it->second, Reader::join(path, name));
  }
  return row;
}

std::vector<DhLink> read_links(const Reader& rd, const YAML::Node& n,
                               const std::vector<JointSpec>& joints, const std::string& path) {
  rd.expect_seq(n, path);
  if (n.size() == 0) rd.fail(path, "must list at least one link", n);
  if (n.size() > static_cast<std::size_t>(kMaxJoints))
    rd.fail(path, "more than " + std::to_string(kMaxJoints) + " links", n);
  std::vector<DhLink> links;
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = Reader::index(path, i);
    const YAML::Node& l = n[i];
    rd.only_keys(l, p,
                 {"name", "a", "d", "alpha", "offset", "joint", "coupling", "bias", "min", "max",
                  "description"});
    DhLink link;
    link.a = rd.number(rd.need(l, "a", p), Reader::join(p, "a"));
    link.d = rd.number(rd.need(l, "d", p), Reader::join(p, "d"));
    link.alpha = rd.angle(rd.need(l, "alpha", p), Reader::join(p, "alpha"));
    link.offset = rd.angle(rd.need(l, "offset", p), Reader::join(p, "offset"));
    const YAML::Node joint = Reader::maybe(l, "joint"), coupling = Reader::maybe(l, "coupling");
    if (joint && coupling) rd.fail(p, "give either joint or coupling, not both", l);
    if (!joint && !coupling) rd.fail(Reader::join(p, "joint"), "missing (or give coupling)", l);
    if (joint) {
      const std::string jn = rd.text(joint, Reader::join(p, "joint"));
      const int j = find_joint(joints, jn);
      if (j < 0) rd.fail(Reader::join(p, "joint"), "'" + jn + "' is not a joint of this chain", l);
      link.coupling.assign(joints.size(), 0.0);
      link.coupling[j] = 1.0;
      if (Reader::maybe(l, "bias")) rd.fail(Reader::join(p, "bias"), "only with coupling", l);
      link.name = jn;
    } else {
      link.coupling = read_coefficients(rd, coupling, joints, Reader::join(p, "coupling"));
      if (YAML::Node b = Reader::maybe(l, "bias")) link.bias = rd.angle(b, Reader::join(p, "bias"));
    }
    if (YAML::Node nm = Reader::maybe(l, "name")) link.name = rd.text(nm, Reader::join(p, "name"));
    if (link.name.empty()) rd.fail(Reader::join(p, "name"), "missing (needed with coupling)", l);
    if (link.name == "base" || link.name == "tip")
      rd.fail(Reader::join(p, "name"), "'base' and 'tip' are reserved frame names", l);
    if (!names.insert(link.name).second)
      rd.fail(Reader::join(p, "name"), "duplicate link '" + link.name + "'", l);
    if (YAML::Node v = Reader::maybe(l, "min")) link.min = rd.angle(v, Reader::join(p, "min"));
    if (YAML::Node v = Reader::maybe(l, "max")) link.max = rd.angle(v, Reader::join(p, "max"));
    check_limits(rd, link.min, link.max, p, l);
    bool fixed = true;
    for (double c : link.coupling) fixed = fixed && c == 0.0;
    if (fixed && (link.bias < link.min - 1e-12 || link.bias > link.max + 1e-12))
      rd.fail(p, "a fixed link's bias lies outside its min/max", l);
    links.push_back(std::move(link));
  }
  return links;
}

std::vector<LinearConstraint> read_constraints(const Reader& rd, const YAML::Node& n,
                                               const std::vector<JointSpec>& joints,
                                               const std::string& path) {
  std::vector<LinearConstraint> out;
  if (!n) return out;
  rd.expect_seq(n, path);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = Reader::index(path, i);
    rd.only_keys(n[i], p, {"name", "coefficients", "min", "max", "description"});
    LinearConstraint c;
    c.name = rd.text(rd.need(n[i], "name", p), Reader::join(p, "name"));
    const auto row = read_coefficients(rd, rd.need(n[i], "coefficients", p), joints,
                                       Reader::join(p, "coefficients"));
    c.coefficients = Eigen::Map<const Eigen::VectorXd>(row.data(), row.size());
    if (c.coefficients.squaredNorm() == 0)
      rd.fail(Reader::join(p, "coefficients"), "all zero", n[i]);
    const YAML::Node lo = Reader::maybe(n[i], "min"), hi = Reader::maybe(n[i], "max");
    if (!lo && !hi) rd.fail(Reader::join(p, "min"), "missing (give min, max or both)", n[i]);
    if (lo) c.min = rd.angle(lo, Reader::join(p, "min"));
    if (hi) c.max = rd.angle(hi, Reader::join(p, "max"));
    check_limits(rd, c.min, c.max, p, n[i]);
    out.push_back(std::move(c));
  }
  return out;
}

// Shapes attached to frames of a chain (frame names: "base", link names, "tip"). `frame_of`
// resolves a name, or returns -1. A link_capsule is the DH segment from the previous frame's
// origin to this frame's origin; in frame k it runs from H_k⁻¹·0 = (-a, -d sinα, -d cosα) to 0.
std::vector<CollisionShape> read_collision(const Reader& rd, const YAML::Node& n,
                                           const std::string& path,
                                           const std::vector<DhLink>* links,
                                           const std::string& default_frame,
                                           const FrameList* zero_frames = nullptr) {
  std::vector<CollisionShape> out;
  if (!n) return out;
  rd.expect_seq(n, path);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = Reader::index(path, i);
    const YAML::Node& s = n[i];
    rd.only_keys(s, p,
                 {"name", "frame", "coordinates", "capsule", "link_capsule", "box", "description"});
    CollisionShape shape;
    shape.name = rd.text(rd.need(s, "name", p), Reader::join(p, "name"));
    std::string frame = default_frame;
    if (links)
      frame = rd.text(rd.need(s, "frame", p), Reader::join(p, "frame"));
    else if (YAML::Node f = Reader::maybe(s, "frame"))
      frame = rd.text(f, Reader::join(p, "frame"));
    if (links) {
      shape.frame = -1;
      if (frame == "base") shape.frame = 0;
      if (frame == "tip") shape.frame = static_cast<int>(links->size()) + 1;
      for (std::size_t k = 0; k < links->size(); ++k)
        if ((*links)[k].name == frame) shape.frame = static_cast<int>(k) + 1;
      if (shape.frame < 0)
        rd.fail(Reader::join(p, "frame"), "'" + frame + "' is not base, tip or a link name", s);
    } else if (frame != default_frame) {
      rd.fail(Reader::join(p, "frame"), "must be '" + default_frame + "'", s);
    }
    int kinds = 0;
    if (YAML::Node c = Reader::maybe(s, "capsule")) {
      ++kinds;
      const std::string cp = Reader::join(p, "capsule");
      rd.only_keys(c, cp, {"from", "to", "radius"});
      Capsule cap;
      cap.a = rd.vec3(rd.need(c, "from", cp), Reader::join(cp, "from"));
      cap.b = rd.vec3(rd.need(c, "to", cp), Reader::join(cp, "to"));
      cap.radius = rd.positive(rd.need(c, "radius", cp), Reader::join(cp, "radius"));
      shape.geometry = cap;
    }
    if (YAML::Node c = Reader::maybe(s, "link_capsule")) {
      ++kinds;
      const std::string cp = Reader::join(p, "link_capsule");
      rd.only_keys(c, cp, {"radius"});
      if (!links || shape.frame < 1 || shape.frame > static_cast<int>(links->size()))
        rd.fail(cp, "needs the frame of a link", s);
      const DhLink& l = (*links)[shape.frame - 1];
      Capsule cap;
      cap.a = Vec3(-l.a, -l.d * std::sin(l.alpha), -l.d * std::cos(l.alpha));
      cap.b = Vec3::Zero();
      cap.radius = rd.positive(rd.need(c, "radius", cp), Reader::join(cp, "radius"));
      shape.geometry = cap;
    }
    if (YAML::Node b = Reader::maybe(s, "box")) {
      ++kinds;
      const std::string bp = Reader::join(p, "box");
      rd.only_keys(b, bp, {"center", "size", "rotation"});
      Box box;
      box.pose.translation = rd.vec3(rd.need(b, "center", bp), Reader::join(bp, "center"));
      box.size = rd.vec3(rd.need(b, "size", bp), Reader::join(bp, "size"));
      for (int k = 0; k < 3; ++k)
        if (!(box.size[k] > 0)) rd.fail(Reader::join(bp, "size"), "sides must be > 0", b);
      if (YAML::Node r = Reader::maybe(b, "rotation"))
        box.pose.rotation = Quat(rd.rotation_rows(r, Reader::join(bp, "rotation")));
      shape.geometry = box;
    }
    if (kinds != 1) rd.fail(p, "needs exactly one of capsule, link_capsule, box", s);
    // coordinates: zero_pose -> the numbers are in the chain's root frame with every joint at
    // 0 (easier to author from a drawing of the robot); store them in the link's own frame.
    if (YAML::Node c = Reader::maybe(s, "coordinates")) {
      const std::string kind = rd.text(c, Reader::join(p, "coordinates"));
      if (kind == "zero_pose") {
        if (!zero_frames || Reader::maybe(s, "link_capsule"))
          rd.fail(Reader::join(p, "coordinates"),
                  "zero_pose needs a chain frame and no link_capsule", c);
        const Transform to_link = (*zero_frames)[shape.frame].inverse();
        if (auto* cap = std::get_if<Capsule>(&shape.geometry)) {
          cap->a = to_link * cap->a;
          cap->b = to_link * cap->b;
        } else if (auto* box = std::get_if<Box>(&shape.geometry)) {
          box->pose = Pose::from_isometry(to_link * box->pose.isometry());
        }
      } else if (kind != "link") {
        rd.fail(Reader::join(p, "coordinates"), "must be link or zero_pose, not '" + kind + "'", c);
      }
    }
    out.push_back(std::move(shape));
  }
  return out;
}

KinematicChain read_chain(const Reader& rd, const std::string& name, const YAML::Node& n,
                          const std::string& path, bool with_base_default,
                          const std::vector<JointSpec>* fixed_joints) {
  rd.only_keys(n, path,
               {"description", "base", "tool", "joints", "links", "constraints", "collision"});
  Transform base = Transform::Identity(), tool = Transform::Identity();
  if (YAML::Node b = Reader::maybe(n, "base"))
    base = rd.transform(b, Reader::join(path, "base"));
  else if (!with_base_default)
    rd.fail(Reader::join(path, "base"), "missing", n);
  if (YAML::Node t = Reader::maybe(n, "tool")) tool = rd.transform(t, Reader::join(path, "tool"));
  std::vector<JointSpec> joints;
  if (fixed_joints) {
    if (Reader::maybe(n, "joints"))
      rd.fail(Reader::join(path, "joints"), "a finger is driven by the hand's motors", n);
    joints = *fixed_joints;
  } else {
    joints = read_joints(rd, rd.need(n, "joints", path), Reader::join(path, "joints"));
  }
  auto links = read_links(rd, rd.need(n, "links", path), joints, Reader::join(path, "links"));
  auto constraints = read_constraints(rd, Reader::maybe(n, "constraints"), joints,
                                      Reader::join(path, "constraints"));
  try {
    // Frames at q = 0, for shapes given in zero-pose coordinates.
    const KinematicChain bare(name, base, joints, links, tool, constraints);
    const FrameList zero = bare.frames(JointVector::Zero(bare.num_joints()));
    auto collision = read_collision(rd, Reader::maybe(n, "collision"),
                                    Reader::join(path, "collision"), &links, "", &zero);
    return KinematicChain(name, base, std::move(joints), std::move(links), tool,
                          std::move(constraints), std::move(collision));
  } catch (const std::invalid_argument& e) {
    rd.fail(path, e.what(), n);
  }
}

// The hand's `grasp:` block (docs/robot.md): approach, closing axis, centre, the two postures of
// the simulated closing, and the motors of each finger.
HandGraspSpec read_hand_grasp(const Reader& rd, const YAML::Node& n, const std::string& path,
                              const std::vector<JointSpec>& motors,
                              const std::vector<Finger>& fingers,
                              const std::vector<HandPosture>& postures) {
  rd.only_keys(n, path, {"approach", "closing", "centre", "open", "closed", "finger_motors"});
  HandGraspSpec g;
  const auto unit = [&](const char* key) {
    const YAML::Node v = rd.need(n, key, path);
    const Vec3 u = rd.vec3(v, Reader::join(path, key));
    if (!(u.norm() > 1e-9)) rd.fail(Reader::join(path, key), "must not be zero", v);
    return Vec3(u.normalized());
  };
  g.approach = unit("approach");
  g.closing = unit("closing");
  if (std::abs(g.approach.dot(g.closing)) > 1e-6)
    rd.fail(Reader::join(path, "closing"), "must be perpendicular to approach", n);
  g.centre = rd.vec3(rd.need(n, "centre", path), Reader::join(path, "centre"));
  const auto posture_name = [&](const char* key) {
    const YAML::Node v = rd.need(n, key, path);
    const std::string name = rd.text(v, Reader::join(path, key));
    std::string known;
    for (const auto& p : postures) {
      if (p.name == name) return name;
      known += (known.empty() ? "" : ", ") + p.name;
    }
    rd.fail(Reader::join(path, key), "'" + name + "' is not a posture (known: " + known + ")", v);
  };
  g.open = posture_name("open");
  g.closed = posture_name("closed");
  const YAML::Node fm = rd.need(n, "finger_motors", path);
  const std::string fp = Reader::join(path, "finger_motors");
  rd.expect_map(fm, fp);
  for (auto it = fm.begin(); it != fm.end(); ++it) {
    const std::string fn = it->first.Scalar();
    bool known = false;
    for (const auto& f : fingers) known = known || f.name == fn;
    if (!known) rd.fail(Reader::join(fp, fn), "is not a finger of this hand", it->first);
  }
  for (const auto& f : fingers) {
    const YAML::Node list = Reader::maybe(fm, f.name.c_str());
    const std::string lp = Reader::join(fp, f.name);
    if (!list) rd.fail(lp, "missing (every finger lists its motors)", fm);
    rd.expect_seq(list, lp);
    std::vector<int> ids;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string mn = rd.text(list[i], Reader::index(lp, i));
      const int m = find_joint(motors, mn);
      if (m < 0) rd.fail(Reader::index(lp, i), "'" + mn + "' is not a motor of this hand", list[i]);
      ids.push_back(m);
    }
    for (const auto& link : f.chain.links())
      for (std::size_t m = 0; m < link.coupling.size(); ++m)
        if (link.coupling[m] != 0.0 && std::find(ids.begin(), ids.end(), int(m)) == ids.end())
          rd.fail(lp, "lacks motor " + motors[m].name + ", which drives link " + link.name, list);
    g.finger_motors.push_back(std::move(ids));
  }
  return g;
}

Hand read_hand(const Reader& rd, const std::string& name, const YAML::Node& n,
               const std::string& path, const std::vector<KinematicChain>& chains) {
  rd.only_keys(n, path, {"description", "arm", "motors", "postures", "palm", "fingers", "grasp"});
  const std::string arm = rd.text(rd.need(n, "arm", path), Reader::join(path, "arm"));
  bool found = false;
  for (const auto& c : chains) found = found || c.name() == arm;
  if (!found) rd.fail(Reader::join(path, "arm"), "'" + arm + "' is not a chain of this model", n);
  auto motors = read_joints(rd, rd.need(n, "motors", path), Reader::join(path, "motors"));
  std::vector<HandPosture> postures;
  if (YAML::Node ps = Reader::maybe(n, "postures")) {
    const std::string pp = Reader::join(path, "postures");
    rd.expect_map(ps, pp);
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      const std::string pn = it->first.Scalar(), ppp = Reader::join(pp, pn);
      const auto v = rd.numbers(it->second, ppp, motors.size(), true);
      HandPosture h{pn, Eigen::Map<const Eigen::VectorXd>(v.data(), v.size())};
      for (std::size_t j = 0; j < motors.size(); ++j)
        if (v[j] < motors[j].min - 1e-12 || v[j] > motors[j].max + 1e-12)
          rd.fail(Reader::index(ppp, j), "outside the limits of motor " + motors[j].name,
                  it->second);
      postures.push_back(std::move(h));
    }
  }
  auto palm =
      read_collision(rd, Reader::maybe(n, "palm"), Reader::join(path, "palm"), nullptr, "palm");
  std::vector<Finger> fingers;
  const YAML::Node fs = rd.need(n, "fingers", path);
  const std::string fp = Reader::join(path, "fingers");
  rd.expect_map(fs, fp);
  for (auto it = fs.begin(); it != fs.end(); ++it) {
    const std::string fn = it->first.Scalar();
    fingers.push_back(
        {fn, read_chain(rd, name + "." + fn, it->second, Reader::join(fp, fn), false, &motors)});
  }
  std::optional<HandGraspSpec> grasp;
  if (YAML::Node g = Reader::maybe(n, "grasp"))
    grasp = read_hand_grasp(rd, g, Reader::join(path, "grasp"), motors, fingers, postures);
  try {
    return Hand(name, arm, std::move(motors), std::move(fingers), std::move(palm),
                std::move(postures), std::move(grasp));
  } catch (const std::invalid_argument& e) {
    rd.fail(path, e.what(), n);
  }
}

Camera read_camera(const Reader& rd, const std::string& name, const YAML::Node& n,
                   const std::string& path, const std::vector<KinematicChain>& chains) {
  rd.only_keys(n, path,
               {"description", "chain", "width", "height", "fx", "fy", "cx", "cy", "distortion"});
  Camera cam;
  cam.name = name;
  cam.chain = rd.text(rd.need(n, "chain", path), Reader::join(path, "chain"));
  bool found = false;
  for (const auto& c : chains) found = found || c.name() == cam.chain;
  if (!found)
    rd.fail(Reader::join(path, "chain"), "'" + cam.chain + "' is not a chain of this model", n);
  auto& in = cam.intrinsics;
  const auto pixels = [&](const char* key) {
    const double v = rd.positive(rd.need(n, key, path), Reader::join(path, key));
    if (v != std::floor(v) || v > 1e6)
      rd.fail(Reader::join(path, key), "must be a whole number", n);
    return static_cast<int>(v);
  };
  in.width = pixels("width");
  in.height = pixels("height");
  in.fx = rd.positive(rd.need(n, "fx", path), Reader::join(path, "fx"));
  in.fy = rd.positive(rd.need(n, "fy", path), Reader::join(path, "fy"));
  in.cx = rd.number(rd.need(n, "cx", path), Reader::join(path, "cx"));
  in.cy = rd.number(rd.need(n, "cy", path), Reader::join(path, "cy"));
  if (YAML::Node d = Reader::maybe(n, "distortion")) {
    in.distortion = rd.numbers(d, Reader::join(path, "distortion"), 0);
    if (in.distortion.size() != 4 && in.distortion.size() != 5)
      rd.fail(Reader::join(path, "distortion"), "must have 4 (k1 k2 p1 p2) or 5 (.. k3) numbers",
              d);
  }
  return cam;
}

RobotModel read_model(const Reader& rd0, const YAML::Node& root, const std::string& label) {
  Reader rd = rd0;
  rd.only_keys(
      root, "(top level)",
      {"format", "name", "description", "angle_unit", "definitions", "chains", "hands", "cameras"});
  const std::string format = rd.text(rd.need(root, "format", ""), "format");
  if (format != kFormat) rd.fail("format", "'" + format + "' is not " + std::string(kFormat), root);
  RobotModel model;
  model.file = label;
  model.name = rd.text(rd.need(root, "name", ""), "name");
  const std::string unit = rd.text(rd.need(root, "angle_unit", ""), "angle_unit");
  if (unit == "deg")
    rd.angle_scale = kPi / 180.0;
  else if (unit == "rad")
    rd.angle_scale = 1.0;
  else
    rd.fail("angle_unit", "must be deg or rad, not '" + unit + "'", root);

  const YAML::Node chains = rd.need(root, "chains", "");
  rd.expect_map(chains, "chains");
  std::set<std::string> names;
  for (auto it = chains.begin(); it != chains.end(); ++it) {
    const std::string cn = it->first.Scalar();
    if (cn.find('.') != std::string::npos)
      rd.fail(Reader::join("chains", cn), "chain names may not contain '.'", it->first);
    names.insert(cn);
    model.chains.push_back(
        read_chain(rd, cn, it->second, Reader::join("chains", cn), true, nullptr));
  }
  if (YAML::Node hands = Reader::maybe(root, "hands")) {
    rd.expect_map(hands, "hands");
    for (auto it = hands.begin(); it != hands.end(); ++it) {
      const std::string hn = it->first.Scalar();
      if (names.count(hn) || hn.find('.') != std::string::npos)
        rd.fail(Reader::join("hands", hn), "hand names must be new and contain no '.'", it->first);
      model.hands.push_back(read_hand(rd, hn, it->second, Reader::join("hands", hn), model.chains));
    }
  }
  if (YAML::Node cams = Reader::maybe(root, "cameras")) {
    rd.expect_map(cams, "cameras");
    for (auto it = cams.begin(); it != cams.end(); ++it)
      model.cameras.push_back(read_camera(rd, it->first.Scalar(), it->second,
                                          Reader::join("cameras", it->first.Scalar()),
                                          model.chains));
  }
  return model;
}

}  // namespace

RobotModel parse_robot_model(const std::string& yaml_text, const std::string& label) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(label, "line " + std::to_string(e.mark.line + 1) + ", column " +
                                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw InputError(label, "not a YAML mapping (a robot model file)");
  try {
    return read_model(Reader(label), root, label);
  } catch (const YAML::Exception& e) {  // e.g. a bad alias: still the file's fault
    throw InputError(label, "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

RobotModel load_robot_model(const std::string& path) {
  // An ifstream opens a directory without complaint and reads nothing from it.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "not a regular file (a robot model file is YAML text)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read robot model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read robot model file");
  return parse_robot_model(ss.str(), path);
}

}  // namespace ugrasp::robot
