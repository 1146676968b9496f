// The particle set of `ugrasp estimate` (ugrasp.particles/1), as `grasp` and `plan` read it.
#include "fuzz_input.hpp"
#include "ugrasp/estimate/particles_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  const std::string json = fuzz::text(data, size);
  return fuzz::expect_result_or_input_error(
      [&] { estimate::parse_particles_json(json, "fuzz.json"); });
}
