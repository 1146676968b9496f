// The top level of the command line (apps/ugrasp/main.cpp) through the built binary
// (UGRASP_CLI): --version, --help, and the exit code 2 for every usage error (docs/design.md "Exit
// codes").
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <string>

#include "cli/cli_run.hpp"
#include "ugrasp/version.hpp"

namespace ugrasp {
namespace {

using test::CliRun;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

CliRun run(const std::string& args) { return test::run_cli(args); }

TEST(CliMain, VersionPrintsTheVersionAndExitsZero) {
  const CliRun r = run("--version");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("ugrasp ") + kVersion + "\n");
  EXPECT_THAT(std::string(kVersion), MatchesRegex("[0-9]+\\.[0-9]+\\.[0-9]+"));
}

TEST(CliMain, HelpListsTheSubCommands) {
  const CliRun r = run("--help");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* sub : {"synth", "estimate", "fk", "ik", "version"})
    EXPECT_THAT(r.out, MatchesRegex("(.|\n)*\n  " + std::string(sub) + " +[A-Z](.|\n)*")) << sub;
  EXPECT_THAT(r.out, HasSubstr("--version"));
  // A sub-command's own help lists its options and exits 0 as well.
  const CliRun fk = run("fk --help");
  EXPECT_EQ(fk.code, 0) << fk.err;
  EXPECT_THAT(fk.out, HasSubstr("--chain"));
  EXPECT_THAT(fk.out, HasSubstr("--joints"));
}

TEST(CliMain, NoSubCommandExitsTwo) {
  const CliRun r = run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("sub-command"));
  EXPECT_THAT(r.err, HasSubstr("--help"));
}

TEST(CliMain, UnknownSubCommandExitsTwoAndNamesIt) {
  const CliRun r = run("frobnicate --x 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("frobnicate"));
}

TEST(CliMain, UnknownOptionExitsTwoAndNamesIt) {
  CliRun r = run("--frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--frobnicate"));
  // ... also after a sub-command, before it runs (nothing printed on stdout).
  r = run("fk --chain right_arm --joints 0,0,0,0,0,0,0.5,0,0,0 --frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("--frobnicate"));
  // A required option missing, or an option without its value: usage errors too.
  r = run("ik --chain right_arm");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--pose"));
  r = run("synth --shape");
  EXPECT_EQ(r.code, 2);
}

}  // namespace
}  // namespace ugrasp
