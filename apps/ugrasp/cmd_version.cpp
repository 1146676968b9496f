// `ugrasp version`: the library version and the versions of what it was built with, as JSON.
#include <Eigen/Core>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "ugrasp/version.hpp"

namespace ugrasp::cli {
namespace {
CommandRegistration reg_version(
    "version", "Print version information as JSON",
    [](CLI::App&) -> RunFn {
      return [] {
        nlohmann::json j;
        j["format"] = "ugrasp.version/1";
        j["ugrasp"] = kVersion;
        j["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." +
                     std::to_string(EIGEN_MAJOR_VERSION) + "." +
                     std::to_string(EIGEN_MINOR_VERSION);
        std::cout << j.dump(2) << "\n";
        return 0;
      };
    },
    1000);
}  // namespace
}  // namespace ugrasp::cli
