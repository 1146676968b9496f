// Runs the built command line (UGRASP_CLI) from a test and captures what it did: exit code,
// stdout, stderr. Shared by every test of the CLI (tests/cli, tests/robot, tests/synth).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace ugrasp::test {

struct CliRun {
  int code = -1;  // exit code; -1 if the program did not exit normally (a crash)
  std::string out, err;
};

/// `ugrasp ARGS` through the shell (ARGS are shell words), in directory `cwd` when given.
/// stderr goes to a file outside `cwd`, so a test can check that `cwd` holds only what the
/// command wrote.
inline CliRun run_cli(const std::string& args, const std::string& cwd = "") {
  const std::string err_file =
      testing::TempDir() + "ugrasp_cli_stderr_" + std::to_string(::getpid()) + ".txt";
  std::string cmd = std::string("'") + UGRASP_CLI + "' " + args + " 2>'" + err_file + "'";
  if (!cwd.empty()) cmd = "cd '" + cwd + "' && " + cmd;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  {
    std::ifstream in(err_file);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::error_code ec;
  std::filesystem::remove(err_file, ec);
  return r;
}

/// A directory for one test binary's files: <gtest temp dir>/<prefix>_<pid>, created once.
inline const std::string& test_dir(const std::string& prefix) {
  static const std::string dir = [&] {
    const std::string d = testing::TempDir() + prefix + "_" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// The whole file, or "" when it cannot be read.
inline std::string read_text(const std::string& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_text(const std::string& file, const std::string& text) {
  std::ofstream(file) << text;
}

}  // namespace ugrasp::test
