// The robot model file (chains, hands, cameras).
#include "fuzz_input.hpp"
#include "ugrasp/robot/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  const std::string yaml = fuzz::text(data, size);
  return fuzz::expect_result_or_input_error([&] { robot::parse_robot_model(yaml, "fuzz.yaml"); });
}
