// The bad-input catalogue (docs/hardening.md): every sub-command that reads a file, run through
// the built binary (UGRASP_CLI) on a table of broken inputs made here from small valid fixtures
// (bundled data, and clouds, particles and grasps made by the CLI itself): missing, empty,
// truncated, binary garbage, a wrong format tag, NaN/Inf, unknown YAML keys, out-of-range
// parameters, a shape that does not match the particles. Each row must exit 2 (3 where that is
// the contract) with a message naming the file and the field, and leave its output directory
// empty: no output file, no temporary file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lzf.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_run.hpp"

namespace ugrasp {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using ::testing::HasSubstr;

const std::string kData = UGRASP_DATA_DIR;
const std::string kBox = kData + "/objects/box.yaml";
const std::string kRobot = kData + "/robots/icub.yaml";
const std::string kCameraDir = kData + "/scenes/box_front";
const std::string kViewpoint = "-0.0564,-0.034,0.34685";
const std::string kTruth = "-0.30,0.10,-0.1075,1,0,0,0";

std::string at(const std::string& name) { return test::test_dir("ugrasp_cli_bad") + "/" + name; }

// The fixtures and their corruptions (copies of images among them) go when the tests are done.
class RemoveTestDirectory : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(test::test_dir("ugrasp_cli_bad"), ec);
  }
};
const ::testing::Environment* const kRemoveTestDirectory =
    ::testing::AddGlobalTestEnvironment(new RemoveTestDirectory);

std::string read_bytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("fixture missing: " + file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Writes `bytes` to the test directory as `name`; returns its path.
std::string put(const std::string& name, const std::string& bytes) {
  const std::string file = at(name);
  std::ofstream(file, std::ios::binary) << bytes;
  return file;
}

// `text` with the first `from` replaced by `to`; a fixture that lacks `from` is a test bug.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) throw std::logic_error("fixture has no '" + from + "'");
  return text.replace(pos, from.size(), to);
}

// Deterministic bytes of every value, NUL and high bytes included (an LCG).
std::string garbage(std::size_t n, std::uint32_t seed) {
  std::string out(n, '\0');
  for (char& c : out) {
    seed = seed * 1664525u + 1013904223u;
    c = static_cast<char>(seed >> 24);
  }
  return out;
}

// A directory in the test directory, named like a file.
std::string dir_named(const std::string& name) {
  fs::create_directories(at(name));
  return at(name);
}

std::string first_half(const std::string& bytes) { return bytes.substr(0, bytes.size() / 2); }

// One bad input: the command line ({OUT} is an empty directory made for the row), the words its
// message must contain (the file, the field), and the exit code.
struct Row {
  std::string label, args;
  std::vector<std::string> mentions;
  int code = 2;
};

// Runs every row; returns how many ran. Each row's {OUT} directory must stay empty.
int expect_rejected(const std::string& group, const std::vector<Row>& rows) {
  int i = 0;
  for (const Row& row : rows) {
    const std::string out = at("out_" + group + "_" + std::to_string(i++));
    fs::remove_all(out);
    fs::create_directories(out);
    std::string args = row.args;
    for (auto pos = args.find("{OUT}"); pos != std::string::npos; pos = args.find("{OUT}"))
      args.replace(pos, 5, out);
    SCOPED_TRACE(group + " / " + row.label + ": ugrasp " + args);
    const CliRun r = test::run_cli(args);
    EXPECT_EQ(r.code, row.code) << r.err;
    for (const std::string& m : row.mentions) EXPECT_THAT(r.err, HasSubstr(m));
    EXPECT_THAT(r.err, ::testing::Not(HasSubstr("internal error")));
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename().string());
    EXPECT_TRUE(left.empty()) << "left behind: " << ::testing::PrintToString(left);
  }
  ::testing::Test::RecordProperty("bad_inputs", i);
  return i;
}

// The valid fixtures, made once per test process.
const std::string& cloud_ply() {
  static const std::string file = [] {
    const std::string f = at("cloud.ply");
    const CliRun r = test::run_cli("synth --shape " + kBox + " --pose " + kTruth + " --viewpoint " +
                                   kViewpoint + " --points 20 --sigma 0.005 --seed 3 -o " + f);
    EXPECT_EQ(r.code, 0) << r.err;
    return f;
  }();
  return file;
}

// The same cloud in another format (ASCII unless binary).
std::string cloud_as(const std::string& name, bool binary = false) {
  const std::string f = at(name);
  if (!fs::exists(f)) {
    const CliRun r =
        test::run_cli("synth --shape " + kBox + " --pose " + kTruth + " --viewpoint " + kViewpoint +
                      " --points 20 --sigma 0.005 --seed 3 -o " + f + (binary ? "" : " --ascii"));
    EXPECT_EQ(r.code, 0) << r.err;
  }
  return f;
}

const std::string& particles() {
  static const std::string file = [] {
    const std::string f = at("particles.json");
    const CliRun r = test::run_cli("estimate --shape " + kBox + " --cloud " + cloud_ply() +
                                   " --viewpoint " + kViewpoint + " --seed 1 -o " + f);
    EXPECT_EQ(r.code, 0) << r.err;
    return f;
  }();
  return file;
}

// The bundled box scene with absolute paths, so that copies of it may live anywhere.
std::string scene_text() {
  std::string s = read_bytes(kData + "/scenes/box_front.yaml");
  s = replaced(s, "robot: ../robots/icub.yaml", "robot: " + kRobot);
  return replaced(s, "object: ../objects/box.yaml", "object: " + kBox);
}
const std::string& box_scene() {
  static const std::string file = put("scene.yaml", scene_text());
  return file;
}

const std::string& grasps() {
  static const std::string file = [] {
    const std::string f = at("grasps.json");
    const CliRun r = test::run_cli("grasp --shape " + kBox + " --particles " + particles() +
                                   " --scene " + box_scene() + " -o " + f);
    EXPECT_EQ(r.code, 0) << r.err;
    return f;
  }();
  return file;
}

// The recorded box pair's scene (camera block) with absolute paths; `calib`, `left`, `right`
// replace its files.
std::string camera_scene_text(const std::string& calib = kCameraDir + "/calib.yaml",
                              const std::string& left = kCameraDir + "/left.png",
                              const std::string& right = kCameraDir + "/right.png") {
  std::string s = read_bytes(kCameraDir + "/scene.yaml");
  s = replaced(s, "robot: ../../robots/icub.yaml", "robot: " + kRobot);
  s = replaced(s, "object: ../../objects/box.yaml", "object: " + kBox);
  s = replaced(s, "calibration: calib.yaml", "calibration: " + calib);
  return replaced(s, "images: {left: left.png, right: right.png}",
                  "images: {left: " + left + ", right: " + right + "}");
}

// -------------------------------------------------------------------------------------------

TEST(CliBadInputs, Synth) {
  const std::string box = read_bytes(kBox);
  const std::string cmd = " --pose " + kTruth + " --viewpoint " + kViewpoint +
                          " --points 20 -o {OUT}/c.ply --truth {OUT}/truth.json";
  const auto shape = [&](const std::string& file) { return "synth --shape " + file + cmd; };
  const std::vector<Row> rows = {
      {"missing object file", shape(at("no_such.yaml")), {"no_such.yaml"}},
      {"empty object file", shape(put("empty.yaml", "")), {"empty.yaml"}},
      {"truncated object file", shape(put("half_box.yaml", first_half(box))), {"half_box.yaml"}},
      {"garbage object file", shape(put("garbage.yaml", garbage(600, 1))), {"garbage.yaml"}},
      {"wrong format tag",
       shape(put("tag.yaml", replaced(box, "ugrasp.object/1", "ugrasp.scene/1"))),
       {"tag.yaml", "format"}},
      {"unknown key", shape(put("key.yaml", box + "colour: brown\n")), {"key.yaml", "colour"}},
      {"NaN size",
       shape(put("nan_size.yaml", replaced(box, "[0.055, 0.035, 0.085]", "[.nan, 0.035, 0.085]"))),
       {"nan_size.yaml", "size"}},
      {"negative size",
       shape(
           put("neg_size.yaml", replaced(box, "[0.055, 0.035, 0.085]", "[-0.055, 0.035, 0.085]"))),
       {"neg_size.yaml", "size"}},
      {"a directory as the object file", shape(dir_named("object_dir.yaml")), {"object_dir.yaml"}},
      {"missing mesh", shape("mesh:" + at("no_such.obj")), {"no_such.obj"}},
      {"empty mesh", shape("mesh:" + put("empty.obj", "")), {"empty.obj"}},
      {"garbage mesh", shape("mesh:" + put("garbage.stl", garbage(900, 2))), {"garbage.stl"}},
      {"mesh with NaN vertex",
       shape("mesh:" + put("nan.obj", "v 0 0 0\nv 0.01 0 0\nv nan 0.01 0\nf 1 2 3\n")),
       {"nan.obj"}},
      {"out-of-range --points",
       "synth --shape " + kBox + " --pose " + kTruth + " --viewpoint " + kViewpoint +
           " --points 0 -o {OUT}/c.ply",
       {"--points"}},
      {"NaN --pose",
       "synth --shape " + kBox + " --pose nan,0,0,1,0,0,0 --viewpoint " + kViewpoint +
           " --points 20 -o {OUT}/c.ply",
       {"--pose"}},
      {"unknown output format",
       "synth --shape " + kBox + " --pose " + kTruth + " --viewpoint " + kViewpoint +
           " --points 20 -o {OUT}/c.txt",
       {"c.txt"}},
  };
  expect_rejected("synth", rows);
}

TEST(CliBadInputs, EstimateClouds) {
  const std::string ply = read_bytes(cloud_ply());
  const std::string ascii_ply = read_bytes(cloud_as("cloud_ascii.ply"));
  const std::string pcd = read_bytes(cloud_as("cloud.pcd"));
  const std::string bin_pcd = read_bytes(cloud_as("cloud_bin.pcd", true));
  const std::string xyz = read_bytes(cloud_as("cloud.xyz"));
  const auto est = [&](const std::string& cloud) {
    return "estimate --shape " + kBox + " --cloud " + cloud + " --viewpoint " + kViewpoint +
           " --iterations 4 -o {OUT}/p.json --ply {OUT}/p.ply";
  };
  // The third vertex line of an ASCII file (after the header).
  const auto corrupt_point = [](const std::string& text, const std::string& end_of_header,
                                const std::string& value) {
    std::string t = text;
    auto pos = t.find(end_of_header);
    if (pos == std::string::npos) throw std::logic_error("no " + end_of_header);
    pos = t.find('\n', pos) + 1;
    for (int line = 0; line < 2; ++line) pos = t.find('\n', pos) + 1;
    return t.replace(pos, t.find(' ', pos) - pos, value);
  };
  const std::vector<Row> rows = {
      {"missing cloud", est(at("no_such.ply")), {"no_such.ply"}},
      {"a directory as the cloud", est(dir_named("cloud_dir.ply")), {"cloud_dir.ply"}},
      {"PCD of 10^7 points with no body",
       est(put("huge.pcd",
               "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10000000\n"
               "HEIGHT 1\nPOINTS 10000000\nDATA binary\n")),
       {"huge.pcd", "truncated"}},
      {"PLY declaring 10^18 vertices",
       est(put("huge.ply",
               replaced(ply, "element vertex 20", "element vertex 1000000000000000000"))),
       {"huge.ply", "truncated"}},
      {"empty PLY", est(put("empty.ply", "")), {"empty.ply"}},
      {"empty PCD", est(put("empty.pcd", "")), {"empty.pcd"}},
      {"empty XYZ", est(put("empty.xyz", "")), {"empty.xyz"}},
      {"truncated binary PLY", est(put("half.ply", first_half(ply))), {"half.ply", "truncated"}},
      {"truncated binary PCD",
       est(put("half_bin.pcd", first_half(bin_pcd))),
       {"half_bin.pcd", "truncated"}},
      {"truncated ASCII PCD",
       est(put("half.pcd", pcd.substr(0, pcd.size() - 40))),
       {"half.pcd", "POINTS"}},
      {"header only PLY",
       est(put("header.ply", ply.substr(0, ply.find("end_header") + 11))),
       {"header.ply"}},
      {"garbage PLY", est(put("garbage.ply", garbage(800, 3))), {"garbage.ply"}},
      {"garbage PCD", est(put("garbage.pcd", garbage(800, 4))), {"garbage.pcd"}},
      {"garbage XYZ", est(put("garbage.xyz", garbage(800, 5))), {"garbage.xyz"}},
      {"garbage after a PLY header",
       est(put("tail.ply", ply.substr(0, ply.find("end_header") + 11) + garbage(5, 6))),
       {"tail.ply"}},
      {"wrong magic", est(put("magic.ply", replaced(ply, "ply\n", "plx\n"))), {"magic.ply"}},
      {"unknown PLY format",
       est(put("format.ply",
               replaced(ply, "format binary_little_endian 1.0", "format ebcdic 1.0"))),
       {"format.ply", "format"}},
      {"PCD version 0.5",
       est(put("version.pcd", replaced(pcd, "VERSION 0.7", "VERSION 0.5"))),
       {"version.pcd", "VERSION"}},
      {"PCD unknown DATA",
       est(put("data.pcd", replaced(pcd, "DATA ascii", "DATA zipped"))),
       {"data.pcd", "DATA"}},
      {"a cloud that is a PCD named .ply", est(put("pcd_as.ply", pcd)), {"pcd_as.ply"}},
      {"unknown extension", est(put("cloud.txt", xyz)), {"cloud.txt", ".xyz"}},
      {"NaN in XYZ",
       est(put("nan.xyz", corrupt_point("\n" + xyz, "\n", "nan"))),
       {"nan.xyz", "NaN"}},
      {"Inf in ASCII PLY",
       est(put("inf.ply", corrupt_point(ascii_ply, "end_header", "inf"))),
       {"inf.ply", "Inf"}},
      {"NaN x only in PCD",
       est(put("nan_x.pcd", corrupt_point(pcd, "DATA ascii", "nan"))),
       {"nan_x.pcd", "NaN"}},
      {"text in XYZ",
       est(put("word.xyz", corrupt_point("\n" + xyz, "\n", "zero"))),
       {"word.xyz", "line"}},
      {"two points",
       est(put("two.xyz", "-0.3 0.1 -0.1\n-0.31 0.1 -0.1\n")),
       {"two.xyz", "at least 3"}},
      {"PCD POINTS disagreeing with WIDTH",
       est(put("points.pcd", replaced(pcd, "POINTS 20", "POINTS 21"))),
       {"points.pcd", "POINTS"}},
      {"PLY vertex count too large",
       est(put("count.ply", replaced(ascii_ply, "element vertex 20", "element vertex 10000000"))),
       {"count.ply"}},
      {"-o in a missing directory (--ply fine)",
       "estimate --shape " + kBox + " --cloud " + cloud_ply() + " --viewpoint " + kViewpoint +
           " --iterations 4 --ply {OUT}/p.ply -o {OUT}/no_dir/p.json",
       {"no_dir"}},
      {"--ply in a missing directory",
       "estimate --shape " + kBox + " --cloud " + cloud_ply() + " --viewpoint " + kViewpoint +
           " --iterations 4 -o {OUT}/p.json --ply {OUT}/no_dir/p.ply",
       {"no_dir"}},
      {"out-of-range --sigma", est(cloud_ply()) + " --sigma -1", {"--sigma"}},
      {"NaN --viewpoint",
       "estimate --shape " + kBox + " --cloud " + cloud_ply() +
           " --viewpoint nan,0,0 -o {OUT}/p.json",
       {"--viewpoint"}},
  };
  expect_rejected("estimate_clouds", rows);
}

TEST(CliBadInputs, EstimateShapesAndScenes) {
  const std::string scene = scene_text();
  const auto est = [&](const std::string& shape, const std::string& extra = "") {
    return "estimate --shape " + shape + " --cloud " + cloud_ply() + " --viewpoint " + kViewpoint +
           " --iterations 4 -o {OUT}/p.json" + extra;
  };
  const std::vector<Row> rows = {
      {"missing object file", est(at("no_such.yaml")), {"no_such.yaml"}},
      {"garbage object file", est(put("garbage2.yaml", garbage(300, 7))), {"garbage2.yaml"}},
      {"zero box", est("box:0,0.03,0.08"), {"--shape"}},
      {"missing scene", est(kBox, " --scene " + at("no_scene.yaml")), {"no_scene.yaml"}},
      {"empty scene", est(kBox, " --scene " + put("empty_scene.yaml", "")), {"empty_scene.yaml"}},
      {"garbage scene",
       est(kBox, " --scene " + put("garbage_scene.yaml", garbage(500, 8))),
       {"garbage_scene.yaml"}},
      {"scene with an unknown key",
       est(kBox, " --scene " + put("key_scene.yaml", replaced(scene, "table:", "tabel:"))),
       {"key_scene.yaml", "tabel"}},
      {"scene with a NaN table",
       est(kBox,
           " --scene " + put("nan_scene.yaml", replaced(scene, "position: [-0.45, 0.0, -0.165]",
                                                        "position: [.nan, 0.0, -0.165]"))),
       {"nan_scene.yaml", "table"}},
  };
  expect_rejected("estimate_shapes", rows);
}

// A cloud in millimetres runs (exit 0), with a warning that its extent does not fit the object.
TEST(CliBadInputs, EstimateWarnsOnACloudInMillimetres) {
  std::string xyz;
  {
    std::ifstream in(cloud_as("cloud.xyz"));
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;  // the viewpoint comment, in metres
      std::istringstream values(line);
      double x, y, z;
      values >> x >> y >> z;
      xyz += std::to_string(1000 * x) + " " + std::to_string(1000 * y) + " " +
             std::to_string(1000 * z) + "\n";
    }
  }
  const std::string mm = put("mm.xyz", xyz);
  const CliRun r =
      test::run_cli("estimate --shape " + kBox + " --cloud " + mm +
                    " --viewpoint -56.4,-34,346.85 --iterations 4 -o " + at("mm.json"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("mm.xyz"));
  EXPECT_THAT(r.err, HasSubstr("warning: the cloud's extent"));
  EXPECT_THAT(r.err, HasSubstr("millimetres"));
  // The metre cloud does not get it.
  const CliRun m =
      test::run_cli("estimate --shape " + kBox + " --cloud " + cloud_ply() + " --viewpoint " +
                    kViewpoint + " --iterations 4 -o " + at("m.json"));
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_THAT(m.err, ::testing::Not(HasSubstr("extent")));
}

// An organised PCD (WIDTH x HEIGHT) with pixels without depth (x y z all NaN): estimate runs on
// the other points and says how many it skipped.
TEST(CliBadInputs, EstimateSkipsTheMissingPointsOfAnOrganisedPcd) {
  std::string pcd = read_bytes(cloud_as("cloud.pcd"));
  pcd = replaced(pcd, "WIDTH 20", "WIDTH 6");
  pcd = replaced(pcd, "HEIGHT 1", "HEIGHT 4");
  pcd = replaced(pcd, "POINTS 20", "POINTS 24");
  for (int i = 0; i < 4; ++i) pcd += "nan nan nan\n";
  const std::string file = put("organised.pcd", pcd);
  const CliRun r = test::run_cli("estimate --shape " + kBox + " --cloud " + file + " --viewpoint " +
                                 kViewpoint + " --iterations 4 -o " + at("organised.json"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("organised.pcd: skipped 4 of 24 points with x, y and z all NaN"));
  const auto j = nlohmann::json::parse(read_bytes(at("organised.json")));
  EXPECT_EQ(j.at("input").at("points"), 20);
}

// The binary PCD fixture (FIELDS x y z, float) as PCL writes DATA binary_compressed: the sizes
// (compressed, uncompressed; uint32 little-endian) then the LZF data of the columns x..., y...,
// z... (docs/io.md).
std::string compressed_pcd(const std::string& binary_pcd) {
  const std::string data_line = "DATA binary\n";
  const std::size_t body = binary_pcd.find(data_line) + data_line.size();
  const std::string records = binary_pcd.substr(body);
  const std::size_t n = records.size() / 12;
  std::string columns;
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t i = 0; i < n; ++i) columns += records.substr(12 * i + 4 * a, 4);
  std::string lzf_data(columns.size() + 64, '\0');
  const unsigned size = lzf_compress(columns.data(), unsigned(columns.size()), lzf_data.data(),
                                     unsigned(lzf_data.size()));
  lzf_data.resize(size);
  const std::uint32_t sizes[2] = {size, std::uint32_t(columns.size())};
  std::string sizes_bytes(8, '\0');
  std::memcpy(sizes_bytes.data(), sizes, 8);  // the test machines are little-endian
  return replaced(binary_pcd.substr(0, body), data_line, "DATA binary_compressed\n") + sizes_bytes +
         lzf_data;
}

TEST(CliBadInputs, EstimateCompressedPcd) {
  const std::string pcd = compressed_pcd(read_bytes(cloud_as("cloud_bin.pcd", true)));
  const std::size_t body = pcd.find("binary_compressed\n") + 18;
  const auto est = [&](const std::string& cloud) {
    return "estimate --shape " + kBox + " --cloud " + cloud + " --viewpoint " + kViewpoint +
           " --iterations 4 -o {OUT}/p.json";
  };
  // The valid file reads as the same 20 points.
  const CliRun ok =
      test::run_cli("estimate --shape " + kBox + " --cloud " + put("lzf.pcd", pcd) +
                    " --viewpoint " + kViewpoint + " --iterations 4 -o " + at("lzf.json"));
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(read_bytes(at("lzf.json"))).at("input").at("points"), 20);
  const auto with_byte = [&](std::size_t at_offset, char value) {
    std::string t = pcd;
    t[body + at_offset] = value;
    return t;
  };
  const std::vector<Row> rows = {
      {"compressed PCD without its sizes",
       est(put("lzf_nosizes.pcd", pcd.substr(0, body + 6))),
       {"lzf_nosizes.pcd", "DATA binary_compressed", "two 4-byte sizes"}},
      {"compressed PCD with a wrong uncompressed size",
       est(put("lzf_usize.pcd", with_byte(4, char(pcd[body + 4] + 12)))),
       {"lzf_usize.pcd", "DATA binary_compressed: uncompressed size", "POINTS"}},
      {"truncated compressed PCD",
       est(put("lzf_half.pcd", pcd.substr(0, pcd.size() - 20))),
       {"lzf_half.pcd", "truncated", "compressed size"}},
      {"compressed PCD with bytes after the data",
       est(put("lzf_tail.pcd", pcd + "tail")),
       {"lzf_tail.pcd", "4 bytes after", "compressed size"}},
      {"corrupt LZF data",
       est(put("lzf_corrupt.pcd", with_byte(8, '\x20'))),
       {"lzf_corrupt.pcd", "DATA binary_compressed", "LZF data is corrupt"}},
  };
  expect_rejected("estimate_lzf", rows);
}

TEST(CliBadInputs, GraspParticlesAndScenes) {
  const std::string p = read_bytes(particles());
  const std::string scene = scene_text();
  const auto grasp = [&](const std::string& particles_file, const std::string& scene_file,
                         const std::string& shape = kBox) {
    return "grasp --shape " + shape + " --particles " + particles_file + " --scene " + scene_file +
           " --representatives 20 -o {OUT}/g.json";
  };
  const auto with_particles = [&](const std::string& file) { return grasp(file, box_scene()); };
  const auto with_scene = [&](const std::string& file) { return grasp(particles(), file); };
  nlohmann::json j = nlohmann::json::parse(p);
  const auto variant = [&](const std::string& name, auto edit) {
    nlohmann::json v = j;
    edit(v);
    return put(name, v.dump(1));
  };
  const std::vector<Row> rows = {
      {"missing particles", with_particles(at("no_such.json")), {"no_such.json"}},
      {"a directory as the particles",
       with_particles(dir_named("particles_dir.json")),
       {"particles_dir.json"}},
      {"empty particles", with_particles(put("empty.json", "")), {"empty.json"}},
      {"truncated particles",
       with_particles(put("half_p.json", first_half(p))),
       {"half_p.json", "JSON"}},
      {"garbage particles", with_particles(put("garbage.json", garbage(700, 9))), {"garbage.json"}},
      {"particles with the grasps format tag",
       with_particles(variant("tag.json", [](auto& v) { v["format"] = "ugrasp.grasps/1"; })),
       {"tag.json", "format"}},
      {"a JSON array", with_particles(put("array.json", "[1, 2, 3]")), {"array.json"}},
      {"a weight of 1e999",
       with_particles(put("big.json", replaced(p, "\"weight\": ", "\"weight\": 1e999, \"w\": "))),
       {"big.json", "1e999"}},
      {"a weight as text",
       with_particles(variant("text_w.json", [](auto& v) { v["particles"][2]["weight"] = "0.1"; })),
       {"text_w.json", "particles[2].weight"}},
      {"no particles",
       with_particles(
           variant("none.json", [](auto& v) { v["particles"] = nlohmann::json::array(); })),
       {"none.json", "particles"}},
      {"a zero quaternion",
       with_particles(variant("zero_q.json",
                              [](auto& v) {
                                v["particles"][1]["orientation"] = {0, 0, 0, 0};
                              })),
       {"zero_q.json", "orientation"}},
      {"a 2-vector position",
       with_particles(variant("pos2.json",
                              [](auto& v) {
                                v["particles"][0]["position"] = {0, 0};
                              })),
       {"pos2.json", "position"}},
      {"shape does not match the particles",
       grasp(particles(), box_scene(), "sphere:0.03"),
       {"particles.json", "shape"}},
      {"missing scene", with_scene(at("no_scene.yaml")), {"no_scene.yaml"}},
      {"truncated scene",
       with_scene(put("half_scene.yaml", first_half(scene))),
       {"half_scene.yaml"}},
      {"scene with the object format tag",
       with_scene(put("tag_scene.yaml", replaced(scene, "ugrasp.scene/1", "ugrasp.object/1"))),
       {"tag_scene.yaml", "format"}},
      {"scene with an unknown key",
       with_scene(put("key_scene2.yaml", scene + "lighting: dim\n")),
       {"key_scene2.yaml", "lighting"}},
      {"scene with a missing robot file",
       with_scene(put("robotless.yaml",
                      replaced(scene, "robot: " + kRobot, "robot: " + at("no_robot.yaml")))),
       {"no_robot.yaml"}},
      {"scene with an Inf table size",
       with_scene(put("inf_table.yaml",
                      replaced(scene, "size: [0.6, 1.2, 0.03]", "size: [.inf, 1.2, 0.03]"))),
       {"inf_table.yaml", "table"}},
      {"out-of-range --representatives",
       grasp(particles(), box_scene()) + " --representatives 0",
       {"--representatives"}},
      {"out-of-range --mu", grasp(particles(), box_scene()) + " --mu 3", {"--mu"}},
      {"-o in a missing directory",
       "grasp --shape " + kBox + " --particles " + particles() + " --scene " + box_scene() +
           " -o {OUT}/no_dir/g.json",
       {"no_dir"}},
  };
  expect_rejected("grasp", rows);
}

TEST(CliBadInputs, GraspCheck) {
  const std::string scene = scene_text();
  const auto check = [&](const std::string& scene_file, const std::string& object_pose = kTruth,
                         const std::string& shape = kBox) {
    return "grasp-check --shape " + shape + " --object-pose " + object_pose +
           " --hand-pose -0.3,0.1,0.2,0,1,0,0 --scene " + scene_file + " -o {OUT}/c.json";
  };
  const std::vector<Row> rows = {
      {"missing scene", check(at("no_scene.yaml")), {"no_scene.yaml"}},
      {"garbage scene",
       check(put("garbage_scene2.yaml", garbage(400, 10))),
       {"garbage_scene2.yaml"}},
      {"scene without arm",
       check(put("armless.yaml", replaced(scene, "arm: right", "arm: tentacle"))),
       {"armless.yaml", "arm"}},
      {"a zero truth quaternion",
       check(put("zero_truth.yaml", replaced(scene, "-0.1075], orientation: [1, 0, 0, 0]",
                                             "-0.1075], orientation: [0, 0, 0, 0]"))),
       {"zero_truth.yaml", "orientation"}},
      {"Inf object pose", check(box_scene(), "inf,0,0,1,0,0,0"), {"--object-pose"}},
      {"garbage object file",
       check(box_scene(), kTruth, put("garbage3.yaml", garbage(300, 11))),
       {"garbage3.yaml"}},
  };
  expect_rejected("grasp_check", rows);
}

TEST(CliBadInputs, Plan) {
  const std::string g = read_bytes(grasps());
  const std::string scene = scene_text();
  const auto plan = [&](const std::string& grasps_file, const std::string& scene_file,
                        const std::string& particles_file) {
    return "plan --scene " + scene_file + " --particles " + particles_file + " --grasps " +
           grasps_file + " --time-limit 2 -o {OUT}/path.json";
  };
  const auto with_grasps = [&](const std::string& file) {
    return plan(file, box_scene(), particles());
  };
  nlohmann::json j = nlohmann::json::parse(g);
  const auto variant = [&](const std::string& name, auto edit) {
    nlohmann::json v = j;
    edit(v);
    return put(name, v.dump(1));
  };
  const std::vector<Row> rows = {
      {"missing grasps", with_grasps(at("no_such_g.json")), {"no_such_g.json"}},
      {"a directory as the grasps", with_grasps(dir_named("grasps_dir.json")), {"grasps_dir.json"}},
      {"empty grasps", with_grasps(put("empty_g.json", "")), {"empty_g.json"}},
      {"truncated grasps", with_grasps(put("half_g.json", first_half(g))), {"half_g.json", "JSON"}},
      {"garbage grasps", with_grasps(put("garbage_g.json", garbage(900, 12))), {"garbage_g.json"}},
      {"particles given as grasps", with_grasps(particles()), {"particles.json", "format"}},
      {"no grasps",
       with_grasps(variant("none_g.json", [](auto& v) { v["grasps"] = nlohmann::json::array(); })),
       {"none_g.json", "grasps"}},
      {"a position of 1e999",
       with_grasps(put("big_g.json", replaced(g, "\"position\": [", "\"position\": [1e999, "))),
       {"big_g.json", "1e999"}},
      {"a non-unit approach",
       with_grasps(variant("approach.json",
                           [](auto& v) {
                             v["grasps"][0]["approach"] = {0, 0, 2};
                           })),
       {"approach.json", "grasps[0].approach"}},
      {"arm joints of the wrong count",
       with_grasps(variant("joints_g.json",
                           [](auto& v) {
                             v["grasps"][0]["arm_joints"] = {0.1, 0.2, 0.3};
                           })),
       {"joints_g.json", "grasps[0].arm_joints"}},
      {"a joint as text",
       with_grasps(variant("text_g.json", [](auto& v) { v["grasps"][1]["arm_joints"][4] = "x"; })),
       {"text_g.json", "grasps[1].arm_joints"}},
      {"garbage particles",
       plan(grasps(), box_scene(), put("garbage_p2.json", garbage(500, 13))),
       {"garbage_p2.json"}},
      {"scene object does not match the particles",
       plan(grasps(),
            put("ball_scene.yaml",
                replaced(scene, "object: " + kBox, "object: " + kData + "/objects/ball.yaml")),
            particles()),
       {"particles.json", "shape"}},
      {"scene with an unknown key",
       plan(grasps(), put("key_scene3.yaml", replaced(scene, "obstacles:", "obstacle:")),
            particles()),
       {"key_scene3.yaml", "obstacle"}},
      {"start joints of the wrong count",
       plan(grasps(),
            put("joints.yaml",
                replaced(scene, "start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]",
                         "start_joints: [0, 0, 0]")),
            particles()),
       {"joints.yaml", "start_joints"}},
      {"out-of-range --time-limit", with_grasps(grasps()) + " --time-limit -1", {"--time-limit"}},
      {"out-of-range --max-grasps", with_grasps(grasps()) + " --max-grasps 0", {"--max-grasps"}},
  };
  expect_rejected("plan", rows);
}

TEST(CliBadInputs, CloudAndCalibrate) {
  const std::string calib = read_bytes(kCameraDir + "/calib.yaml");
  const std::string png = read_bytes(kCameraDir + "/left.png");
  const auto cloud = [&](const std::string& scene_file) {
    return "cloud --scene " + scene_file + " -o {OUT}/c.ply";
  };
  const auto with_calib = [&](const std::string& name, const std::string& text) {
    return cloud(put(name + "_scene.yaml", camera_scene_text(put(name, text))));
  };
  const auto with_left = [&](const std::string& name, const std::string& bytes) {
    return cloud(
        put(name + "_scene.yaml", camera_scene_text(kCameraDir + "/calib.yaml", put(name, bytes))));
  };
  // A PNG signature and IHDR chunk stating 20000 x 20000 pixels, nothing after them.
  const std::string huge_png_header = std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16) +
                                      std::string("\0\0\x4e\x20\0\0\x4e\x20\x08\0\0\0\0", 13);
  const std::string matrix_m1 = calib.substr(calib.find("M1:"));
  const std::string first_m1_value = "4.4359548999999998e+02";
  const auto calibrate = [&](const std::string& left, const std::string& extra = "") {
    return "calibrate --left " + left + " --right " + kCameraDir +
           "/right.png --board 9x6 --square 0.025 -o {OUT}/calib.yaml" + extra;
  };
  const std::vector<Row> rows = {
      {"a directory as the scene", cloud(dir_named("scene_dir.yaml")), {"scene_dir.yaml"}},
      {"a directory as the calibration",
       cloud(put("dircalib_scene.yaml", camera_scene_text(dir_named("calib_dir.yaml")))),
       {"calib_dir.yaml", "not a regular file"}},
      {"missing calibration",
       cloud(put("nocalib_scene.yaml", camera_scene_text(at("no.yaml")))),
       {"no.yaml"}},
      {"empty calibration", with_calib("empty_calib.yaml", ""), {"empty_calib.yaml"}},
      {"truncated calibration",
       with_calib("half_calib.yaml", first_half(calib)),
       {"half_calib.yaml"}},
      {"garbage calibration",
       with_calib("garbage_calib.yaml", garbage(700, 14)),
       {"garbage_calib.yaml"}},
      {"calibration with NaN",
       with_calib("nan_calib.yaml", replaced(calib, first_m1_value, ".nan")),
       {"nan_calib.yaml", "M1"}},
      {"calibration of another image size",
       with_calib("size_calib.yaml", replaced(calib, "image_width: 640", "image_width: 320")),
       {"size_calib.yaml"}},
      {"missing image",
       cloud(put("noimg_scene.yaml", camera_scene_text(kCameraDir + "/calib.yaml", at("no.png")))),
       {"no.png"}},
      {"empty image", with_left("empty.png", ""), {"empty.png"}},
      {"truncated image", with_left("half.png", first_half(png)), {"half.png"}},
      {"garbage image", with_left("garbage.png", garbage(2000, 15)), {"garbage.png"}},
      {"a 20000 x 20000 image (its header: refused before decoding)",
       with_left("huge.png", huge_png_header),
       {"huge.png", "20000 x 20000"}},
      {"scene with an ROI off the image",
       cloud(put("roi_scene.yaml", replaced(camera_scene_text(), "roi: [16, 56, 509, 234]",
                                            "roi: [600, 56, 509, 234]"))),
       {"roi"}},
      {"scene with an unknown camera key",
       cloud(put("camkey_scene.yaml", replaced(camera_scene_text(), "roi:", "region:"))),
       {"camkey_scene.yaml", "region"}},
      {"head joints of the wrong count",
       cloud(put("head_scene.yaml",
                 replaced(camera_scene_text(),
                          "head_joints: [0, 0, 0, -0.4887, 0, -0.2269, -0.61, 0, 0.1396]",
                          "head_joints: [0, 0]"))),
       {"head_joints"}},
      {"calibrate: missing image", calibrate(at("no_left.png")), {"no_left.png"}},
      {"calibrate: garbage image",
       calibrate(put("garbage_left.png", garbage(1500, 16))),
       {"garbage_left.png"}},
      {"calibrate: empty image", calibrate(put("empty_left.png", "")), {"empty_left.png"}},
      {"calibrate: a 20000 x 20000 image",
       calibrate(put("huge_left.png", huge_png_header)),
       {"huge_left.png", "20000 x 20000"}},
      {"calibrate: out-of-range --square",
       "calibrate --left " + kCameraDir + "/left.png --right " + kCameraDir +
           "/right.png --board 9x6 --square 0 -o {OUT}/calib.yaml",
       {"--square"}},
  };
  expect_rejected("cloud", rows);
}

TEST(CliBadInputs, RenderEvalRun) {
  const std::string render_scene = [] {
    std::string s = read_bytes(kCameraDir + "/render.yaml");
    s = replaced(s, "robot: ../../robots/icub.yaml", "robot: " + kRobot);
    return replaced(s, "object: ../../objects/box.yaml", "object: " + kBox);
  }();
  const auto render = [&](const std::string& scene_file) {
    return "render --scene " + scene_file + " --supersampling 1 -o {OUT}/pair";
  };
  // An eval directory whose rows.json is `text`.
  const auto eval_dir = [&](const std::string& name, const std::string& text) {
    fs::create_directories(at(name));
    put(name + "/rows.json", text);
    return at(name);
  };
  const std::string cam_scene = put("cam_scene.yaml", camera_scene_text());
  const auto run = [&](const std::string& extra) {
    return "run " + cam_scene + " -o {OUT}/run --no-pictures" + extra;
  };
  const std::vector<Row> rows = {
      {"render: missing scene", render(at("no_render.yaml")), {"no_render.yaml"}},
      {"render: garbage scene",
       render(put("garbage_render.yaml", garbage(600, 17))),
       {"garbage_render.yaml"}},
      {"render: scene without truth",
       render(put("notruth_render.yaml", replaced(render_scene, "truth:", "# truth:"))),
       {"notruth_render.yaml", "truth"}},
      {"render: unknown key",
       render(put("key_render.yaml", render_scene + "sun: bright\n")),
       {"key_render.yaml", "sun"}},
      {"render: head joints out of limits",
       render(put("limits_render.yaml", replaced(render_scene, "head_joints: [0, 0, 0, -0.4887",
                                                 "head_joints: [0, 0, 0, -3.0"))),
       {"limits_render.yaml", "head_joints"}},
      {"render: out-of-range --supersampling",
       "render --scene " + put("ok_render.yaml", render_scene) + " --supersampling 9 -o {OUT}/pair",
       {"--supersampling"}},
      {"eval: missing directory",
       "eval --merge " + at("no_eval") + " -o {OUT}/merged",
       {"no_eval"}},
      {"eval: directory without rows.json",
       "eval --merge " + (fs::create_directories(at("bare_eval")), at("bare_eval")) +
           " -o {OUT}/merged",
       {"rows.json"}},
      {"eval: empty rows.json",
       "eval --merge " + eval_dir("empty_eval", "") + " -o {OUT}/merged",
       {"empty_eval/rows.json"}},
      {"eval: garbage rows.json",
       "eval --merge " + eval_dir("garbage_eval", garbage(600, 18)) + " -o {OUT}/merged",
       {"garbage_eval/rows.json"}},
      {"eval: wrong format tag",
       "eval --merge " + eval_dir("tag_eval", "{\"format\": \"ugrasp.particles/1\"}") +
           " -o {OUT}/merged",
       {"tag_eval/rows.json", "format"}},
      {"eval: missing parameters",
       "eval --merge " + eval_dir("param_eval", "{\"format\": \"ugrasp.eval_rows/1\"}") +
           " -o {OUT}/merged",
       {"param_eval/rows.json", "parameters"}},
      {"eval: a seed of 1e999",
       "eval --merge " +
           eval_dir("big_eval",
                    "{\"format\": \"ugrasp.eval_rows/1\", \"parameters\": {\"seed\": 1e999}}") +
           " -o {OUT}/merged",
       {"big_eval/rows.json", "1e999"}},
      {"eval: --merge with --scenes",
       "eval --merge " + eval_dir("opt_eval", "{}") + " --scenes 3 -o {OUT}/merged",
       {"--scenes"}},
      {"run: missing scene", "run " + at("no_run.yaml") + " -o {OUT}/run", {"no_run.yaml"}},
      {"run: garbage scene",
       "run " + put("garbage_run.yaml", garbage(500, 19)) + " -o {OUT}/run",
       {"garbage_run.yaml"}},
      {"run: scene without camera or --cloud", "run " + box_scene() + " -o {OUT}/run", {"camera"}},
      {"run: garbage --cloud",
       run(" --cloud " + put("garbage_run.ply", garbage(500, 20))),
       {"garbage_run.ply"}},
      {"run: NaN in --cloud",
       run(" --cloud " + put("nan_run.xyz", "-0.3 0.1 -0.1\nnan 0 0\n")),
       {"nan_run.xyz"}},
      {"run: empty config",
       run(" --config " + put("empty_config.yaml", "")),
       {"empty_config.yaml"}},
      {"run: garbage config",
       run(" --config " + put("garbage_config.yaml", garbage(400, 21))),
       {"garbage_config.yaml"}},
      {"run: config with an unknown stage",
       run(" --config " + put("stage_config.yaml", "estimat: {sigma: 0.004}\n")),
       {"stage_config.yaml", "estimat"}},
      {"run: config with an unknown option",
       run(" --config " + put("option_config.yaml", "estimate: {sigmaa: 0.004}\n")),
       {"option_config.yaml", "sigmaa"}},
      {"run: config with a sequence as a key",
       run(" --config " + put("seqkey_config.yaml", "? [estimate, grasp]\n: {sigma: 0.004}\n")),
       {"seqkey_config.yaml"}},
      {"run: config with an out-of-range option",
       run(" --config " + put("range_config.yaml", "estimate: {sigma: -1}\n")),
       {"range_config.yaml", "estimate: --sigma"}},
      {"run: config with a wrong format tag",
       run(" --config " + put("tag_config.yaml", "format: ugrasp.scene/1\n")),
       {"tag_config.yaml", "format"}},
  };
  expect_rejected("render_eval_run", rows);
}

TEST(CliBadInputs, RobotFiles) {
  const std::string robot = read_bytes(kRobot);
  const auto fk = [&](const std::string& file) {
    return "fk --robot " + file +
           " --chain right_arm --joints 0,0,0,-30,30,0,45,0,0,0 --degrees "
           "-o {OUT}/fk.json";
  };
  const auto ik = [&](const std::string& file) {
    return "ik --robot " + file +
           " --chain right_arm --pose -0.30,0.20,0.03,0,0,1,0 -o {OUT}/ik.json";
  };
  const std::vector<Row> rows = {
      {"fk: missing robot", fk(at("no_robot.yaml")), {"no_robot.yaml"}},
      {"fk: a directory as the robot", fk(dir_named("robot_dir.yaml")), {"robot_dir.yaml"}},
      {"fk: empty robot", fk(put("empty_robot.yaml", "")), {"empty_robot.yaml"}},
      {"fk: truncated robot", fk(put("half_robot.yaml", first_half(robot))), {"half_robot.yaml"}},
      {"fk: garbage robot",
       fk(put("garbage_robot.yaml", garbage(900, 22))),
       {"garbage_robot.yaml"}},
      {"fk: wrong format tag",
       fk(put("tag_robot.yaml",
              replaced(robot, "format: ugrasp.robot/1", "format: ugrasp.robot/9"))),
       {"tag_robot.yaml", "format"}},
      {"fk: unknown key",
       fk(put("key_robot.yaml", robot + "wheels: 4\n")),
       {"key_robot.yaml", "wheels"}},
      {"fk: NaN joint limit",
       fk(put("nan_robot.yaml", replaced(robot, "{name: torso_pitch, min: -22.0, max: 84.0}",
                                         "{name: torso_pitch, min: .nan, max: 84.0}"))),
       {"nan_robot.yaml", "min"}},
      {"fk: unknown chain", "fk --chain tail --joints 0 -o {OUT}/fk.json", {"tail"}},
      {"fk: joints of the wrong count",
       "fk --chain right_arm --joints 0,0,0 -o {OUT}/fk.json",
       {"--joints"}},
      {"fk: NaN joint",
       "fk --chain right_arm --joints 0,0,0,nan,0,0,0.5,0,0,0 -o {OUT}/fk.json",
       {"--joints"}},
      {"ik: garbage robot",
       ik(put("garbage_robot2.yaml", garbage(700, 23))),
       {"garbage_robot2.yaml"}},
      {"ik: unknown key",
       ik(put("key_robot2.yaml", replaced(robot, "angle_unit:", "angle_units:"))),
       {"key_robot2.yaml", "angle_units"}},
      {"ik: Inf pose",
       "ik --chain right_arm --pose inf,0.2,0.03,0,0,1,0 -o {OUT}/ik.json",
       {"--pose"}},
      {"ik: zero quaternion",
       "ik --chain right_arm --pose -0.3,0.2,0.03,0,0,0,0 -o {OUT}/ik.json",
       {"--pose"}},
      {"ik: out-of-range --solutions",
       "ik --chain right_arm --pose -0.30,0.20,0.03,0,0,1,0 --solutions 0 -o {OUT}/ik.json",
       {"--solutions"}},
      {"ik: unreachable pose (exit 3)",
       "ik --chain right_arm --pose -3,0.2,0.03,0,0,1,0 -o {OUT}/ik.json",
       {"unreachable"},
       3},
  };
  expect_rejected("robot", rows);
}

}  // namespace
}  // namespace ugrasp
