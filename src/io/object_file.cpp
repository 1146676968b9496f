// Object files, `format: ugrasp.object/1` (include/ugrasp/io/object_file.hpp, docs/objects.md).
#include "ugrasp/io/object_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/io/output_file.hpp"

namespace ugrasp::io {

bool TexturePatch::covers(const Vec3& n) const {
  return n.dot(direction) >= std::cos(angle_deg * kPi / 180.0);
}

namespace {

constexpr const char* kFormat = "ugrasp.object/1";

// Reads one object file; every message starts with the file and, when known, the line.
class ObjectReader {
 public:
  explicit ObjectReader(std::string path) : path_(std::move(path)) {}

  ObjectModel read() {
    const std::string text = read_text_file(path_);
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw InputError(path_,
                       "line " + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    }
    if (!root.IsMap()) fail(root, "", "the file must be a YAML mapping (format:, name:, shape:)");
    allow_keys(root, "", {"format", "name", "description", "shape", "texture"});
    const std::string format = text_field(root, "format", true);
    if (format != kFormat)
      fail(root["format"], "format", "is '" + format + "', expected '" + kFormat + "'");
    const std::string name = text_field(root, "name", true);
    if (name.empty()) fail(root["name"], "name", "must not be empty");
    const std::string description = text_field(root, "description", false);
    if (!root["shape"]) fail(root, "shape", "is missing");
    AnyShape shape = read_shape(root["shape"]);
    TextureHints texture;
    if (root["texture"]) texture = read_texture(root["texture"]);
    return ObjectModel{path_, name, description, std::move(shape), std::move(texture)};
  }

 private:
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& what) const {
    std::string msg;
    const YAML::Mark mark = node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
    if (mark.line >= 0) msg = "line " + std::to_string(mark.line + 1) + ": ";
    msg += key.empty() ? what : "'" + key + "' " + what;
    throw InputError(path_, msg);
  }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

  void allow_keys(const YAML::Node& map, const std::string& prefix,
                  std::initializer_list<const char*> allowed) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        const YAML::Mark m = kv.first.Mark();
        throw InputError(path_, "line " + std::to_string(m.line + 1) + ": unknown key '" +
                                    join(prefix, key) + "' (allowed: " + list + ")");
      }
    }
  }

  std::string text_field(const YAML::Node& map, const char* key, bool required) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) fail(map, key, "is missing");
      return "";
    }
    if (!n.IsScalar()) fail(n, key, "must be a string");
    return n.Scalar();
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n) fail(n, key, "is missing");
    if (!n.IsScalar()) fail(n, key, "must be a number");
    const std::string& s = n.Scalar();
    std::string_view digits(s);
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    double v = 0;
    const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || res.ec != std::errc() || res.ptr != digits.data() + digits.size())
      fail(n, key, "must be a number (got '" + s + "')");
    if (!std::isfinite(v)) fail(n, key, "must be finite");
    return v;
  }

  double positive(const YAML::Node& map, const std::string& prefix, const char* key) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, join(prefix, key), "is missing");
    const double v = number(n, join(prefix, key));
    if (!(v > 0.0)) fail(n, join(prefix, key), "must be a positive length in metres");
    return v;
  }

  Vec3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, key, "must be a list of 3 numbers");
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i)
      v[static_cast<Eigen::Index>(i)] = number(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  Vec3 color(const YAML::Node& n, const std::string& key) const {
    const Vec3 c = vec3(n, key);
    if (c.minCoeff() < 0.0 || c.maxCoeff() > 1.0)
      fail(n, key, "must be an RGB triple with components in [0, 1]");
    return c;
  }

  AnyShape read_shape(const YAML::Node& s) const {
    if (!s.IsMap()) fail(s, "shape", "must be a mapping with a 'type'");
    const std::string type = text_field(s, "type", true);
    if (type == "box") {
      allow_keys(s, "shape", {"type", "size"});
      if (!s["size"]) fail(s, "shape.size", "is missing");
      const Vec3 size = vec3(s["size"], "shape.size");
      for (int i = 0; i < 3; ++i)
        if (!(size[i] > 0.0))
          fail(s["size"], "shape.size[" + std::to_string(i) + "]",
               "must be a positive length in metres");
      return Box(size.x(), size.y(), size.z());
    }
    if (type == "cylinder") {
      allow_keys(s, "shape", {"type", "radius", "height"});
      const double r = positive(s, "shape", "radius");
      const double h = positive(s, "shape", "height");
      return Cylinder(r, h);
    }
    if (type == "sphere") {
      allow_keys(s, "shape", {"type", "radius"});
      return Sphere(positive(s, "shape", "radius"));
    }
    if (type == "mesh") {
      allow_keys(s, "shape", {"type", "file", "scale"});
      const std::string file = text_field(s, "file", true);
      if (file.empty()) fail(s["file"], "shape.file", "must not be empty");
      const double scale = s["scale"] ? number(s["scale"], "shape.scale") : 1.0;
      if (!(scale > 0.0)) fail(s["scale"], "shape.scale", "must be positive");
      namespace fs = std::filesystem;
      fs::path mesh_path(file);
      if (mesh_path.is_relative()) mesh_path = fs::path(path_).parent_path() / mesh_path;
      std::error_code ec;
      if (!fs::is_regular_file(mesh_path, ec))
        fail(s["file"], "shape.file",
             "names '" + mesh_path.string() + "', which " +
                 (fs::exists(mesh_path, ec) ? "is not a regular file" : "does not exist"));
      try {
        return read_triangle_mesh(mesh_path.string(), scale);
      } catch (const InputError& e) {
        fail(s["file"], "shape.file", std::string("cannot be used: ") + e.what());
      } catch (const std::invalid_argument& e) {
        fail(s["file"], "shape.file", std::string("cannot be used: ") + e.what());
      }
    }
    fail(s["type"], "shape.type", "is '" + type + "', expected one of box, cylinder, sphere, mesh");
  }

  TextureHints read_texture(const YAML::Node& t) const {
    if (!t.IsMap()) fail(t, "texture", "must be a mapping (color:, patches:)");
    allow_keys(t, "texture", {"color", "patches"});
    TextureHints hints;
    if (t["color"]) hints.color = color(t["color"], "texture.color");
    if (const YAML::Node ps = t["patches"]) {
      if (!ps.IsSequence()) fail(ps, "texture.patches", "must be a list");
      for (std::size_t i = 0; i < ps.size(); ++i) {
        const YAML::Node p = ps[i];
        const std::string key = "texture.patches[" + std::to_string(i) + "]";
        if (!p.IsMap()) fail(p, key, "must be a mapping");
        allow_keys(p, key, {"pattern", "direction", "angle", "cell", "colors"});
        TexturePatch patch;
        patch.pattern = text_field(p, "pattern", true);
        if (patch.pattern != "checker" && patch.pattern != "stripes" && patch.pattern != "noise" &&
            patch.pattern != "print")
          fail(p["pattern"], key + ".pattern",
               "is '" + patch.pattern + "', expected checker, stripes, noise or print");
        if (p["direction"]) {
          const Vec3 d = vec3(p["direction"], key + ".direction");
          if (!(d.norm() > 1e-12)) fail(p["direction"], key + ".direction", "must not be zero");
          patch.direction = d.normalized();
        }
        if (p["angle"]) {
          patch.angle_deg = number(p["angle"], key + ".angle");
          if (!(patch.angle_deg > 0.0 && patch.angle_deg <= 180.0))
            fail(p["angle"], key + ".angle", "must be in (0, 180] degrees");
        }
        if (p["cell"]) patch.cell = positive(p, key, "cell");
        if (const YAML::Node cs = p["colors"]) {
          if (!cs.IsSequence() || cs.size() != 2)
            fail(cs, key + ".colors", "must be a list of two RGB triples");
          for (std::size_t k = 0; k < 2; ++k)
            patch.colors[k] = color(cs[k], key + ".colors[" + std::to_string(k) + "]");
        }
        hints.patches.push_back(patch);
      }
    }
    return hints;
  }

  std::string path_;
};

}  // namespace

ObjectModel load_object_file(const std::string& path) { return ObjectReader(path).read(); }

}  // namespace ugrasp::io
