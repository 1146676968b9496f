// ugrasp: the command line (docs/design.md "Command line"). A thin layer: parse, call the library,
// write JSON. Exit codes: 0 ok, 1 internal error, 2 bad input or usage, 3 no solution.
#include <algorithm>
#include <exception>
#include <iostream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "command.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/version.hpp"

namespace ugrasp::cli {
std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}
}  // namespace ugrasp::cli

int main(int argc, char** argv) {
  using namespace ugrasp::cli;
#if defined(__GLIBC__)
  // A short-lived process: glibc serves even multi-MB blocks from its heap and keeps what is
  // freed, instead of mapping fresh zeroed pages for each block and returning them (the
  // estimate frees and allocates buffers of 0.1-1.5 MB every iteration). A page fault costs
  // ~10 us on the VMs this was measured on (docs/cli.md "Memory").
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  CLI::App app{"ugrasp: grasp planning robust to the object's pose uncertainty"};
  app.set_version_flag("--version", std::string("ugrasp ") + ugrasp::kVersion);
  // At most one sub-command; none is reported below. (require_subcommand(1) would answer an
  // unknown word or option with "A subcommand is required" instead of naming it.)
  app.require_subcommand(0, 1);

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(), [](const CommandInfo& a, const CommandInfo& b) {
    return a.order != b.order ? a.order < b.order : a.name < b.name;
  });
  std::vector<std::pair<CLI::App*, RunFn>> subs;
  for (auto& c : registry) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    subs.emplace_back(sub, c.setup(*sub));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version or the usage error
    return rc == 0 ? 0 : 2;
  }
  try {
    for (auto& [sub, run] : subs)
      if (sub->parsed()) return run();
    std::cerr << "ugrasp: error: a sub-command is required (ugrasp --help lists them)\n";
    return 2;
  } catch (const ugrasp::InputError& e) {
    std::cerr << "ugrasp: error: " << e.what() << "\n";
    return 2;
  } catch (const ugrasp::NoSolution& e) {
    std::cerr << "ugrasp: no solution: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "ugrasp: internal error: " << e.what() << "\n";
    return 1;
  }
}
