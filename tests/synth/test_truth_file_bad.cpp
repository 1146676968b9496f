// read_truth_file on JSON that nlohmann rejects without a parse_error (a number too large for a
// double throws out_of_range): still an InputError naming the file (docs/hardening.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "ugrasp/core/error.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::synth {
namespace {

TEST(TruthFile, ANumberTooLargeForADoubleIsAnInputError) {
  const std::string file = ::testing::TempDir() + "ugrasp_truth_1e999_" +
                           std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                           ".json";
  std::ofstream(file) << "{\"format\": \"ugrasp.synth_truth/1\", \"pose\": {\"position\": [1e999, "
                         "0, 0]}}\n";
  try {
    read_truth_file(file);
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(file));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("1e999"));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace ugrasp::synth
