// umv client's script language and the service's command-line errors (no DDS needed).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "service/script.h"
#include "umv_cli.h"

namespace {

using service::ParseScriptLine;
using service::ScriptCommand;
using service::ScriptError;

TEST(ServiceScript, ParsesEveryForm) {
  const auto d = ParseScriptLine("drive 1.5 -0.25 for 3", 1, "s");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ScriptCommand::Kind::kDrive);
  EXPECT_DOUBLE_EQ(d->speed, 1.5);
  EXPECT_DOUBLE_EQ(d->yaw_rate, -0.25);
  EXPECT_FALSE(d->rho);
  EXPECT_DOUBLE_EQ(d->seconds, 3.0);

  const auto r = ParseScriptLine("  drive 0 0 0.3 0.9 for 0.5  # boing low", 2, "s");
  ASSERT_TRUE(r && r->rho);
  EXPECT_DOUBLE_EQ((*r->rho)[0], 0.3);
  EXPECT_DOUBLE_EQ((*r->rho)[1], 0.9);
  EXPECT_DOUBLE_EQ(r->seconds, 0.5);

  const auto s = ParseScriptLine("stunt MiniHop", 3, "s");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind, ScriptCommand::Kind::kStunt);
  EXPECT_EQ(s->stunt, "MiniHop");

  const auto w = ParseScriptLine("wait result", 4, "s");
  ASSERT_TRUE(w);
  EXPECT_EQ(w->kind, ScriptCommand::Kind::kWaitResult);
  EXPECT_DOUBLE_EQ(w->timeout_s, 60.0);
  EXPECT_DOUBLE_EQ(ParseScriptLine("wait result 2.5", 5, "s")->timeout_s, 2.5);

  EXPECT_FALSE(ParseScriptLine("", 6, "s"));
  EXPECT_FALSE(ParseScriptLine("   # only a comment", 7, "s"));
}

TEST(ServiceScript, PassesNanThroughForTheServiceToRefuse) {
  const auto d = ParseScriptLine("drive nan inf for 1", 1, "s");
  ASSERT_TRUE(d);
  EXPECT_TRUE(std::isnan(d->speed));
  EXPECT_TRUE(std::isinf(d->yaw_rate));
}

// the error names the origin and line, what was expected and what was found
void ExpectError(const std::string& line, const std::string& fragment) {
  try {
    ParseScriptLine(line, 12, "demo.txt");
    ADD_FAILURE() << "no error for: " << line;
  } catch (const ScriptError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("demo.txt:12"), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(ServiceScript, MalformedLinesNameLineAndFix) {
  ExpectError("drive 1 0", "expected 'drive V W [RHO1 RHO2] for SECONDS'");
  ExpectError("drive 1 0 0.5 for 2", "expected 'drive V W [RHO1 RHO2] for SECONDS'");
  ExpectError("drive fast 0 for 2", "drive V (speed, m/s): expected a number, got \"fast\"");
  ExpectError("drive 1 0 for -2", "expected 0 to 3600 s");
  ExpectError("stunt", "expected 'stunt NAME'");
  ExpectError("wait states", "expected 'wait result [TIMEOUT]'");
  ExpectError("wait result 0", "expected a positive number of seconds");
  ExpectError("jump 3", "unknown command \"jump\"");
}

TEST(ServiceCli, BadScriptFileIsRefusedBeforeConnecting) {
  const auto path = std::filesystem::temp_directory_path() / "umv_bad_script.txt";
  std::ofstream(path) << "drive 1 0 for 1\nstunt\n";
  const umv_test::UmvRun r =
      umv_test::RunUmv("client --domain 231 --connect-timeout 0.5 " + path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(path.string() + ":2: expected 'stunt NAME'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was sent"), std::string::npos) << r.err;
}

TEST(ServiceCli, NoServiceIsARuntimeFailure) {
  const umv_test::UmvRun r =
      umv_test::RunUmv("client --domain 231 --connect-timeout 0.5 < /dev/null");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("no umv serve answered on DDS domain 231"), std::string::npos) << r.err;
}

TEST(ServiceCli, CorruptPolicyIsBadInput) {
  const auto path = std::filesystem::temp_directory_path() / "umv_corrupt_policy.bin";
  std::ofstream(path) << "not a policy";
  const umv_test::UmvRun r = umv_test::RunUmv("serve --domain 231 --policy " + path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(path.string()), std::string::npos) << r.err;
}

}  // namespace
