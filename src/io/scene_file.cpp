// Scene files, `format: ugrasp.scene/1` (include/ugrasp/io/scene_file.hpp, docs/scenes.md).
#include "ugrasp/io/scene_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::io {
namespace {

namespace fs = std::filesystem;

// A quaternion whose squared norm is within this of 1 is kept as written, so that a unit
// quaternion (in particular one this reader normalised) reads back bit for bit; a normalised
// double quaternion is a few ulp (~1e-15) from unit norm.
constexpr double kUnitTolerance = 4e-15;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// A "mesh:PATH[,SCALE]" SPEC split as load_shape splits it: the text after the last comma is the
// scale when it reads as a number. Returns false for other SPECs.
bool split_mesh_spec(const std::string& spec, std::string& file, std::string& scale_suffix) {
  if (lower(spec.substr(0, 5)) != "mesh:") return false;
  file = spec.substr(5);
  scale_suffix.clear();
  const std::size_t comma = file.rfind(',');
  if (comma != std::string::npos) {
    const std::string tail = file.substr(comma + 1);
    double v = 0;
    const auto res = std::from_chars(tail.data(), tail.data() + tail.size(), v);
    if (!tail.empty() && res.ec == std::errc() && res.ptr == tail.data() + tail.size()) {
      scale_suffix = file.substr(comma);
      file.resize(comma);
    }
  }
  return true;
}

// Reads one scene; every message starts with the file and, when known, the line.
class SceneReader {
 public:
  explicit SceneReader(std::string path)
      : path_(std::move(path)), dir_(fs::path(path_).parent_path()) {}

  Scene read(const std::string& text) {
    try {
      return read_root(text);
    } catch (const YAML::Exception& e) {  // e.g. an alias to an unknown anchor
      if (e.mark.is_null()) throw InputError(path_, e.msg);
      throw InputError(path_, "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
  }

 private:
  Scene read_root(const std::string& text) const {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw InputError(path_, "line " + std::to_string(e.mark.line + 1) + ", column " +
                                  std::to_string(e.mark.column + 1) +
                                  ": YAML syntax error: " + e.msg);
    }
    if (!root.IsMap())
      fail(root, "",
           std::string("the file must be a YAML mapping (format: ") + kSceneFormat +
               ", robot:, arm:, table:, ...)");
    const YAML::Node format = root["format"];
    if (!format) fail_top("format", std::string("is missing (expected '") + kSceneFormat + "')");
    if (!format.IsScalar() || format.Scalar() != kSceneFormat)
      fail(format, "format",
           "is '" + (format.IsScalar() ? format.Scalar() : std::string("(not a string)")) +
               "', expected '" + kSceneFormat + "'");
    allow_keys(root, "",
               {"format", "robot", "arm", "start_joints", "table", "obstacles", "object", "camera",
                "truth"});

    Scene s;
    s.path = path_;
    s.robot = robot_file(required(root, "robot"));
    s.arm = arm_name(required(root, "arm"));
    if (const YAML::Node q = root["start_joints"]) s.start_joints = numbers(q, "start_joints");
    s.table = box(required(root, "table"), "table", false);
    s.table.name = "table";
    if (const YAML::Node obs = root["obstacles"]) s.obstacles = obstacles(obs);
    if (const YAML::Node o = root["object"]) s.object = object_spec(o);
    if (const YAML::Node c = root["camera"]) s.camera = camera(c);
    if (const YAML::Node t = root["truth"]) s.truth = pose(t, "truth");
    return s;
  }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& what) const {
    std::string msg;
    // A null value's mark is that of the token after it (often the next line): no line then.
    const YAML::Mark mark =
        node.IsDefined() && !node.IsNull() ? node.Mark() : YAML::Mark::null_mark();
    if (!mark.is_null()) msg = "line " + std::to_string(mark.line + 1) + ": ";
    msg += key.empty() ? what : "'" + key + "' " + what;
    throw InputError(path_, msg);
  }
  // A top-level key: the root map's line would point at the first key, not at the problem.
  [[noreturn]] void fail_top(const std::string& key, const std::string& what) const {
    throw InputError(path_, "'" + key + "' " + what);
  }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }
  static std::string index(const std::string& prefix, std::size_t i) {
    return prefix + "[" + std::to_string(i) + "]";
  }

  // Keys must be plain names from `allowed`, each once (YAML readers disagree on which of two
  // equal keys wins; yaml-cpp keeps both).
  void allow_keys(const YAML::Node& map, const std::string& prefix,
                  std::initializer_list<const char*> allowed) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const YAML::Mark m = kv.first.Mark();
      const std::string at = m.is_null() ? "" : "line " + std::to_string(m.line + 1) + ": ";
      if (!kv.first.IsScalar())
        throw InputError(path_, at + "a key " + (prefix.empty() ? "" : "in '" + prefix + "' ") +
                                    "must be a plain name, not a list or mapping");
      const std::string key = kv.first.Scalar();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        throw InputError(path_,
                         at + "unknown key '" + join(prefix, key) + "' (allowed: " + list + ")");
      }
      if (!seen.insert(key).second)
        throw InputError(path_, at + "duplicate key '" + join(prefix, key) + "'");
    }
  }

  YAML::Node required(const YAML::Node& map, const char* key) const {
    const YAML::Node n = map[key];
    if (!n) fail_top(key, "is missing");
    return n;
  }
  YAML::Node required(const YAML::Node& map, const char* key, const std::string& prefix) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, join(prefix, key), "is missing");
    return n;
  }

  void expect_map(const YAML::Node& n, const std::string& key, const char* keys) const {
    if (!n.IsMap()) fail(n, key, std::string("must be a mapping (") + keys + ")");
  }
  void expect_list(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key, "must be a list");
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (n.IsNull()) fail(n, key, "has no value");
    if (!n.IsScalar()) fail(n, key, "must be a string");
    if (n.Scalar().empty()) fail(n, key, "must not be empty");
    return n.Scalar();
  }

  // The same number syntax as object files: decimal (optionally signed) with an optional
  // exponent, locale-independent; YAML's .inf/.nan are named as not finite.
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "must be a number");
    const std::string& s = n.Scalar();
    const std::string l = lower(s);
    if (l == ".inf" || l == "+.inf" || l == "-.inf" || l == ".nan")
      fail(n, key, "must be finite (got '" + s + "')");
    std::string_view digits(s);
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    if (!digits.empty() && (digits.front() == '+' || digits.front() == '-') && s.front() == '+')
      fail(n, key, "must be a number (got '" + s + "')");
    double v = 0;
    const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || res.ptr != digits.data() + digits.size() ||
        (res.ec != std::errc() && res.ec != std::errc::result_out_of_range))
      fail(n, key, "must be a number (got '" + s + "')");
    if (res.ec == std::errc::result_out_of_range) {
      // Overflow is an error; an underflow reads as the nearest double (as on the command line).
      errno = 0;
      v = std::strtod(std::string(digits).c_str(), nullptr);
      if (std::abs(v) == HUGE_VAL) fail(n, key, "is out of range (got '" + s + "')");
    }
    if (!std::isfinite(v)) fail(n, key, "must be finite (got '" + s + "')");
    return v;
  }

  int whole_number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "must be a whole number");
    const std::string& s = n.Scalar();
    long long v = 0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size())
      fail(n, key, "must be a whole number of pixels (got '" + s + "')");
    if (v < 0 || v > INT_MAX) fail(n, key, "must be in 0.." + std::to_string(INT_MAX));
    return static_cast<int>(v);
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& key) const {
    expect_list(n, key);
    std::vector<double> v;
    v.reserve(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) v.push_back(number(n[i], index(key, i)));
    return v;
  }

  std::vector<double> fixed_numbers(const YAML::Node& n, const std::string& key, std::size_t count,
                                    const char* what) const {
    if (!n.IsSequence() || n.size() != count) fail(n, key, std::string("must be ") + what);
    return numbers(n, key);
  }

  Vec3 vec3(const YAML::Node& n, const std::string& key) const {
    const auto v = fixed_numbers(n, key, 3, "a list of 3 numbers [x, y, z]");
    return {v[0], v[1], v[2]};
  }

  // [w, x, y, z], normalised; zero rejected.
  Quat quaternion(const YAML::Node& n, const std::string& key) const {
    const auto v = fixed_numbers(n, key, 4, "a quaternion [w, x, y, z]");
    Quat q(v[0], v[1], v[2], v[3]);
    const double n2 = q.squaredNorm();
    if (!(n2 > 1e-24)) fail(n, key, "must not be the zero quaternion");
    if (!std::isfinite(n2)) fail(n, key, "is too large to normalise");
    if (std::abs(n2 - 1.0) > kUnitTolerance) q.coeffs() /= std::sqrt(n2);
    return q;
  }

  // position: [x, y, z] (required) and orientation: [w, x, y, z] (optional: identity) of map n.
  Pose pose_fields(const YAML::Node& n, const std::string& key) const {
    Pose p;
    p.translation = vec3(required(n, "position", key), join(key, "position"));
    if (const YAML::Node o = n["orientation"])
      p.rotation = quaternion(o, join(key, "orientation"));  // assigned: Pose() would renormalise
    return p;
  }

  Pose pose(const YAML::Node& n, const std::string& key) const {
    expect_map(n, key, "position:, orientation:");
    allow_keys(n, key, {"position", "orientation"});
    return pose_fields(n, key);
  }

  SceneBox box(const YAML::Node& n, const std::string& key, bool named) const {
    expect_map(n, key, "position:, orientation:, size:");
    if (named)
      allow_keys(n, key, {"name", "position", "orientation", "size"});
    else
      allow_keys(n, key, {"position", "orientation", "size"});
    SceneBox b;
    b.pose = pose_fields(n, key);
    const YAML::Node size = required(n, "size", key);
    b.size = vec3(size, join(key, "size"));
    for (std::size_t i = 0; i < 3; ++i)
      if (!(b.size[static_cast<Eigen::Index>(i)] > 0.0))
        fail(size, index(join(key, "size"), i), "must be a positive length in metres");
    if (named) {
      if (const YAML::Node name = n["name"]) b.name = text(name, join(key, "name"));
    }
    return b;
  }

  std::vector<SceneBox> obstacles(const YAML::Node& n) const {
    expect_list(n, "obstacles");
    std::vector<SceneBox> out;
    std::set<std::string> names{"table"};
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string key = index("obstacles", i);
      SceneBox b = box(n[i], key, true);
      if (b.name.empty()) b.name = key;
      if (!names.insert(b.name).second)
        fail(n[i]["name"], join(key, "name"),
             "'" + b.name + "' is already used (names must differ from each other and 'table')");
      out.push_back(std::move(b));
    }
    return out;
  }

  std::string resolve(const std::string& file) const {
    const fs::path p(file);
    return (p.is_relative() ? dir_ / p : p).lexically_normal().string();
  }

  std::string path_field(const YAML::Node& n, const std::string& key) const {
    return resolve(text(n, key));
  }

  std::string robot_file(const YAML::Node& n) const {
    const std::string file = path_field(n, "robot");
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      fail(n, "robot",
           "names '" + file + "', which " +
               (fs::exists(file, ec) ? "is not a regular file" : "does not exist"));
    return file;
  }

  std::string arm_name(const YAML::Node& n) const {
    const std::string arm = text(n, "arm");
    for (unsigned char c : arm)
      if (!std::isalnum(c) && c != '_' && c != '-')
        fail(n, "arm",
             "is '" + arm + "': use letters, digits, '_' and '-' (the chain is '<arm>_arm')");
    return arm;
  }

  // Paths inside the SPEC are resolved. An inline SPEC must build a shape; a file the SPEC names
  // must exist, and is read (with its own messages) when the shape is loaded: reading a mesh
  // here would double the cost of every scene that names one (~20 ms for the 152-triangle horse).
  std::string object_spec(const YAML::Node& n) const {
    std::string spec = text(n, "object");
    std::string file, scale;
    std::string named;  // the file the SPEC names, if any
    if (split_mesh_spec(spec, file, scale)) {
      if (file.empty()) fail(n, "object", "'" + spec + "' needs a file path (mesh:PATH[,SCALE])");
      named = resolve(file);
      spec = spec.substr(0, 5) + named + scale;
      if (!scale.empty()) {
        double v = 0;
        std::from_chars(scale.data() + 1, scale.data() + scale.size(), v);
        if (!(v > 0.0) || !std::isfinite(v))
          fail(n, "object", "'" + spec + "': mesh SCALE must be a positive number");
      }
    } else if (is_object_file_spec(spec)) {
      named = spec = resolve(spec);
    }
    if (!named.empty()) {
      std::error_code ec;
      if (!fs::is_regular_file(named, ec))
        fail(n, "object",
             "names '" + named + "', which " +
                 (fs::exists(named, ec) ? "is not a regular file" : "does not exist"));
      return spec;
    }
    try {
      load_shape(spec, "object");
    } catch (const InputError& e) {
      fail(n, "", e.what());
    } catch (const std::invalid_argument& e) {
      fail(n, "object", std::string("cannot be used: ") + e.what());
    }
    return spec;
  }

  SceneCamera camera(const YAML::Node& n) const {
    expect_map(n, "camera", "calibration:, images:, roi:, left_pose: or head_joints:");
    allow_keys(n, "camera", {"calibration", "images", "roi", "left_pose", "head_joints"});
    SceneCamera c;
    // A camera to render from gives only where it is: none of calibration, images and roi.
    if (n["calibration"] || n["images"] || n["roi"]) recording(n, c);
    pose_or_joints(n, c);
    return c;
  }

  void recording(const YAML::Node& n, SceneCamera& c) const {
    c.calibration = path_field(required(n, "calibration", "camera"), "camera.calibration");
    const YAML::Node images = required(n, "images", "camera");
    expect_map(images, "camera.images", "left:, right:");
    allow_keys(images, "camera.images", {"left", "right"});
    c.left_image = path_field(required(images, "left", "camera.images"), "camera.images.left");
    c.right_image = path_field(required(images, "right", "camera.images"), "camera.images.right");

    const YAML::Node roi = required(n, "roi", "camera");
    if (!roi.IsSequence() || roi.size() != 4)
      fail(roi, "camera.roi", "must be [x, y, w, h], whole numbers of pixels");
    for (std::size_t i = 0; i < 4; ++i) c.roi[i] = whole_number(roi[i], index("camera.roi", i));
    for (std::size_t i : {2, 3})
      if (c.roi[i] == 0)
        fail(roi[i], index("camera.roi", i),
             std::string("(") + (i == 2 ? "w" : "h") + ") must be > 0");
    if (c.roi[2] > INT_MAX - c.roi[0] || c.roi[3] > INT_MAX - c.roi[1])
      fail(roi, "camera.roi", "is too large (x + w and y + h must fit an int)");
  }

  void pose_or_joints(const YAML::Node& n, SceneCamera& c) const {
    const YAML::Node lp = n["left_pose"], hj = n["head_joints"];
    if (lp && hj) fail(n, "camera", "gives both 'left_pose' and 'head_joints': give one of them");
    if (!lp && !hj) fail(n, "camera", "needs 'left_pose' or 'head_joints'");
    if (lp) c.left_pose = pose(lp, "camera.left_pose");
    if (hj) {
      c.head_joints = numbers(hj, "camera.head_joints");
      if (c.head_joints.empty()) fail(hj, "camera.head_joints", "must not be empty");
    }
  }

  std::string path_;
  fs::path dir_;
};

// Writing.

// `file` as written into a scene in directory `base`: relative to it, unless the two share no
// top-level directory (a path climbing to the root is no more portable than the absolute one).
std::string relative_to(const std::string& file, const fs::path& base) {
  fs::path p(file), b(base);
  if (p.is_absolute() || b.is_absolute()) {
    std::error_code ec;
    p = fs::absolute(p, ec).lexically_normal();
    b = fs::absolute(b, ec).lexically_normal();
    const fs::path rp = p.relative_path(), rb = b.relative_path();
    if (rp.empty() || rb.empty() || *rp.begin() != *rb.begin()) return p.string();
  }
  const fs::path r = p.lexically_relative(b);
  return r.empty() ? p.string() : r.string();
}

void emit_numbers(YAML::Emitter& out, const double* v, std::size_t n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (std::size_t i = 0; i < n; ++i) out << detail::format_number(v[i]);
  out << YAML::EndSeq;
}

void emit_pose_fields(YAML::Emitter& out, const Pose& p) {
  const double q[4] = {p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z()};
  out << YAML::Key << "position" << YAML::Value;
  emit_numbers(out, p.translation.data(), 3);
  out << YAML::Key << "orientation" << YAML::Value;
  emit_numbers(out, q, 4);
}

void emit_pose(YAML::Emitter& out, const Pose& p) {
  out << YAML::Flow << YAML::BeginMap;
  emit_pose_fields(out, p);
  out << YAML::EndMap;
}

void emit_box(YAML::Emitter& out, const SceneBox& b, bool named) {
  out << YAML::Flow << YAML::BeginMap;
  if (named) out << YAML::Key << "name" << YAML::Value << b.name;
  emit_pose_fields(out, b.pose);
  out << YAML::Key << "size" << YAML::Value;
  emit_numbers(out, b.size.data(), 3);
  out << YAML::EndMap;
}

}  // namespace

Scene parse_scene(const std::string& yaml_text, const std::string& path) {
  return SceneReader(path).read(yaml_text);
}

Scene load_scene_file(const std::string& path) { return parse_scene(read_text_file(path), path); }

std::string scene_yaml(const Scene& s) {
  const fs::path base = fs::path(s.path).parent_path();
  YAML::Emitter out;
  out << YAML::Comment("ugrasp scene; paths are relative to this file's directory");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kSceneFormat;
  out << YAML::Key << "robot" << YAML::Value << relative_to(s.robot, base);
  out << YAML::Key << "arm" << YAML::Value << s.arm;
  if (!s.start_joints.empty()) {
    out << YAML::Key << "start_joints" << YAML::Value;
    emit_numbers(out, s.start_joints.data(), s.start_joints.size());
  }
  out << YAML::Key << "table" << YAML::Value;
  emit_box(out, s.table, false);
  if (!s.obstacles.empty()) {
    out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
    for (const SceneBox& b : s.obstacles) emit_box(out, b, true);
    out << YAML::EndSeq;
  }
  if (!s.object.empty()) {
    std::string spec = s.object, file, scale;
    if (split_mesh_spec(spec, file, scale))
      spec = spec.substr(0, 5) + relative_to(file, base) + scale;
    else if (is_object_file_spec(spec))
      spec = relative_to(spec, base);
    out << YAML::Key << "object" << YAML::Value << spec;
  }
  if (s.camera) {
    const SceneCamera& c = *s.camera;
    out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
    if (c.recorded()) {
      out << YAML::Key << "calibration" << YAML::Value << relative_to(c.calibration, base);
      out << YAML::Key << "images" << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "left" << YAML::Value << relative_to(c.left_image, base);
      out << YAML::Key << "right" << YAML::Value << relative_to(c.right_image, base);
      out << YAML::EndMap;
      out << YAML::Key << "roi" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int v : c.roi) out << v;
      out << YAML::EndSeq;
    }
    if (c.left_pose) {
      out << YAML::Key << "left_pose" << YAML::Value;
      emit_pose(out, *c.left_pose);
    } else {
      out << YAML::Key << "head_joints" << YAML::Value;
      emit_numbers(out, c.head_joints.data(), c.head_joints.size());
    }
    out << YAML::EndMap;
  }
  if (s.truth) {
    out << YAML::Key << "truth" << YAML::Value;
    emit_pose(out, *s.truth);
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("scene_yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace ugrasp::io
