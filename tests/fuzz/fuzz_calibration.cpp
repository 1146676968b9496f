// The stereo calibration (OpenCV FileStorage YAML/XML: M1, D1, M2, D2, R, T, image size).
#include "fuzz_input.hpp"
#include "ugrasp/vision/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  const std::string text = fuzz::text(data, size);
  return fuzz::expect_result_or_input_error(
      [&] { vision::parse_stereo_calibration(text, "fuzz.yaml"); });
}
