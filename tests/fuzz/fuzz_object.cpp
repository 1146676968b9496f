// The object file (ugrasp.object/1, io::load_object_file). The loader takes a path, so each input
// is written to object.yaml in a temporary folder of this process that also holds a tetrahedron,
// tetra.obj: a `{type: mesh, file: tetra.obj}` shape resolves to a real mesh. (Not the bundled
// 152-triangle horse: its candidate grid takes 0.45 s to build here, 20 times the YAML's work.)
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fuzz_input.hpp"
#include "ugrasp/io/object_file.hpp"

namespace {

namespace fs = std::filesystem;

// Made once per process, removed at exit.
struct ObjectFolder {
  fs::path dir = fs::temp_directory_path() / ("ugrasp_fuzz_object_" + std::to_string(::getpid()));
  fs::path yaml = dir / "object.yaml";
  ObjectFolder() {
    fs::create_directories(dir);
    std::ofstream(dir / "tetra.obj") << "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\n"
                                        "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  }
  ~ObjectFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  static const ObjectFolder folder;
  {
    std::ofstream out(folder.yaml, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  return fuzz::expect_result_or_input_error([&] { io::load_object_file(folder.yaml.string()); });
}
