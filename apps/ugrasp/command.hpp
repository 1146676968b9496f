// Sub-command registry of the ugrasp command line.
//
// Each sub-command lives in its own cmd_<name>.cpp and registers itself with a static
// `CommandRegistration`, so stages can be added without touching main.cpp. A command's `setup`
// adds its options to the CLI11 sub-app and returns the function to run after parsing.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace ugrasp::cli {

using RunFn = std::function<int()>;
using SetupFn = std::function<RunFn(CLI::App&)>;

struct CommandInfo {
  std::string name;
  std::string description;
  SetupFn setup;
  int order;  // position in --help
};

std::vector<CommandInfo>& command_registry();

struct CommandRegistration {
  CommandRegistration(std::string name, std::string description, SetupFn setup, int order = 100) {
    command_registry().push_back(
        {std::move(name), std::move(description), std::move(setup), order});
  }
};

}  // namespace ugrasp::cli
