// grasps.json (ugrasp.grasps/1), as `ugrasp plan` reads it (apps/ugrasp/grasps_file.cpp).
#include "fuzz_input.hpp"
#include "grasps_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  const std::string json = fuzz::text(data, size);
  return fuzz::expect_result_or_input_error([&] { cli::parse_grasps_json(json, "fuzz.json"); });
}
