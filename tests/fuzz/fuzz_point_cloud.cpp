// PLY, PCD (ascii, binary, binary_compressed) and XYZ readers. The first byte picks the format and
// whether non-finite points are skipped; the rest is the file.
#include "fuzz_input.hpp"
#include "ugrasp/io/point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ugrasp;
  if (size == 0) return 0;
  const io::CloudFormat formats[] = {io::CloudFormat::kPly, io::CloudFormat::kPcd,
                                     io::CloudFormat::kXyz};
  const io::CloudFormat format = formats[data[0] % 3];
  io::CloudReadOptions options;
  options.skip_non_finite = (data[0] / 3) % 2 == 1;
  const std::string contents = fuzz::text(data + 1, size - 1);
  return fuzz::expect_result_or_input_error(
      [&] { io::parse_point_cloud(contents, format, "fuzz", options); });
}
