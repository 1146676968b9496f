// The scene file (ugrasp.scene/1). It is parsed as if it sat in the bundled glue-stick scene's
// folder, so its relative robot and calibration paths resolve there.
#include "fuzz_input.hpp"
#include "ugrasp/io/scene_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  const std::string yaml = fuzz::text(data, size);
  return fuzz::expect_result_or_input_error([&] {
    io::parse_scene(yaml, std::string(UGRASP_DATA_DIR) + "/scenes/glue_stick_front/scene.yaml");
  });
}
