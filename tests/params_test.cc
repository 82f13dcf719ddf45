// umv_model/params: the shipped file, round trips, and every malformed case with its error,
// both from the library and from the umv command line (exit code 2).
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "umv_cli.h"
#include "umv_model/params.h"

namespace umv {
namespace {

using umv_test::RunUmv;

namespace fs = std::filesystem;

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseParams(yaml, "bad.yaml");
  } catch (const ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamsTest, ShippedFileEqualsTheCompiledDefaults) {
  const UmvParams loaded = LoadParams("umv_model/params/umv.yaml");
  EXPECT_EQ(FormatParams(loaded), FormatParams(UmvParams{}));
  // and every field is present in the file (no silent defaults)
  std::ifstream in("umv_model/params/umv.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  UmvParams p;
  for (const auto& f : ParamFields(p)) {
    const std::string leaf = f.key.substr(f.key.rfind('.') + 1);
    EXPECT_NE(text.find(leaf + ":"), std::string::npos) << f.key;
  }
}

TEST(ParamsTest, SaveThenLoadIsLossless) {
  UmvParams p;
  p.geometry.trail = 0.05 + 0.02;  // 0.07000000000000001: needs all 17 digits
  p.actuators.fork.kp = 1.0 / 3.0;
  p.sim.decimation = 5;
  p.contact.rear_tyre.mu_lateral = 0.123456789012345;
  const fs::path path = fs::temp_directory_path() / "umv_params_roundtrip.yaml";
  SaveParams(p, path.string());
  const UmvParams back = LoadParams(path.string());
  UmvParams a = p, b = back;
  const auto fa = ParamFields(a), fb = ParamFields(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    if (auto* d = std::get_if<double*>(&fa[i].value))
      EXPECT_EQ(**d, *std::get<double*>(fb[i].value)) << fa[i].key;
    else
      EXPECT_EQ(*std::get<int*>(fa[i].value), *std::get<int*>(fb[i].value)) << fa[i].key;
  }
  fs::remove(path);
}

TEST(ParamsTest, PartialFileKeepsDefaults) {
  const UmvParams p = ParseParams("mass:\n  boing_upper: 11.5\n", "partial.yaml");
  EXPECT_EQ(p.mass.boing_upper, 11.5);
  EXPECT_EQ(p.mass.frame, UmvParams{}.mass.frame);
  EXPECT_EQ(FormatParams(ParseParams("", "empty.yaml")), FormatParams(UmvParams{}));
}

TEST(ParamsTest, MalformedFilesNameFileKeyAndFix) {
  EXPECT_EQ(ErrorOf("mass:\n  boing_uper: 12\n"),
            "bad.yaml: mass.boing_uper: unknown key (known keys here: frame, fork, "
            "front_wheel, rear_wheel, boing_lower, boing_upper)");
  EXPECT_EQ(ErrorOf("geometry:\n  wheel_radius: abc\n"),
            "bad.yaml: geometry.wheel_radius: expected a number [m], got \"abc\"");
  EXPECT_EQ(ErrorOf("sim:\n  decimation: 2.5\n"),
            "bad.yaml: sim.decimation: expected a whole number, got \"2.5\"");
  EXPECT_EQ(ErrorOf("mass:\n  frame: -1\n"),
            "bad.yaml: mass.frame: -1 is out of range [0.01, 200] kg");
  EXPECT_EQ(ErrorOf("sim:\n  dt: .nan\n"), "bad.yaml: sim.dt: must be a finite number, got .nan");
  EXPECT_EQ(ErrorOf("mass:\n  frame: 5\n  fork: 1\n  frame: 6\n"),
            "bad.yaml: mass.frame: duplicate key; keep only one");
  EXPECT_EQ(ErrorOf("mass:\n  frame: 5\nmass:\n  fork: 1\n"),
            "bad.yaml: mass: duplicate key; keep only one");
  EXPECT_EQ(ErrorOf("actuators:\n  fork:\n    lower_limit: 0.5\n    upper_limit: 0.2\n"),
            "bad.yaml: actuators.fork.lower_limit (0.5) must be below upper_limit (0.2)");
  EXPECT_EQ(ErrorOf("mass: [1, 2]\n"),
            "bad.yaml: mass: expected a section with the keys frame, fork, front_wheel, "
            "rear_wheel, boing_lower, boing_upper, got a list");
  EXPECT_EQ(ErrorOf("- 1\n- 2\n"),
            "bad.yaml: expected a map of sections at the top level");
  EXPECT_NE(ErrorOf("mass: {frame: 1\n").find("bad.yaml: not valid YAML (line"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("wheels: 2\n"),
            "bad.yaml: wheels: unknown key (see umv_model/params/umv.yaml)");
  EXPECT_THROW(LoadParams("/nonexistent/umv.yaml"), ParamError);
}

TEST(ParamsCliTest, MalformedFileExitsWithCodeTwoAndTheError) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const fs::path bad = fs::temp_directory_path() / "umv_cli_bad.yaml";
  {
    std::ofstream out(bad);
    out << "actuators:\n  lower_body:\n    torque_limit: lots\n";
  }
  const auto [code, out, err] = RunUmv("params check " + bad.string());
  EXPECT_EQ(code, 2);
  EXPECT_EQ(err, "error: " + bad.string() +
                     ": actuators.lower_body.torque_limit: expected a number [N m], got "
                     "\"lots\"\n");
  fs::remove(bad);
  EXPECT_EQ(RunUmv("params check umv_model/params/umv.yaml").code, 0);
  EXPECT_EQ(RunUmv("sim --scenario nosuch").code, 2);
  EXPECT_EQ(RunUmv("params check /nonexistent.yaml").code, 2);
}

// Every loader checks that its input is a regular file of a sane size before reading it: a
// directory, a FIFO, a device and a 2 GB (sparse) file are refused with exit 2 and a message
// naming the path, at once (timeout 20 s: a hang or a read of /dev/zero fails the case)
TEST(LoaderCliTest, EveryLoaderRefusesWhatIsNotARegularFileOfSaneSize) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const fs::path dir = fs::temp_directory_path() / ("umv_loader_" + std::to_string(getpid()));
  fs::create_directories(dir / "a_directory");
  const fs::path fifo = dir / "a_fifo", huge = dir / "huge.yaml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  { std::ofstream(huge.string()); }
  fs::resize_file(huge, 2ull << 30);
  const std::string out = (dir / "out").string();
  const std::array<std::string, 8> commands = {
      "params check {}",
      "guideline check {}",
      "train --stunt stunts/minihop.yaml --config {} --out " + out,
      "train --stunt {} --out " + out,
      "eval --policy {} --episodes 1",
      "export --onnx {} " + out + ".onnx",
      "client {}",
      "replay {} --out " + out + ".html",
  };
  for (const std::string& input :
       {(dir / "a_directory").string(), fifo.string(), std::string("/dev/zero"), huge.string()})
    for (std::string c : commands) {
      c.replace(c.find("{}"), 2, input);
      const auto [code, stdout_text, err] = RunUmv(c + " </dev/null");
      EXPECT_EQ(code, 2) << c << "\n" << err;
      EXPECT_NE(err.find(input), std::string::npos) << c << "\n" << err;
    }
  EXPECT_FALSE(fs::exists(out));  // nothing was started
  fs::remove_all(dir);
}

// --client-id travels in every DDS command and names the participant: a 100 KB one broke
// discovery silently; it is refused before anything starts
TEST(LoaderCliTest, AnOverlongClientIdIsRefused) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const auto [code, out, err] = RunUmv("client --client-id " + std::string(100000, 'a') + " -");
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--client-id: at most 64 printable ASCII characters, got 100000 bytes"),
            std::string::npos)
      << err.substr(0, 200);
  const auto tab = RunUmv("client --client-id \"$(printf 'bad\\tid')\" -");
  EXPECT_EQ(tab.code, 2);
  EXPECT_NE(tab.err.find("at most 64 printable"), std::string::npos) << tab.err;
}

}  // namespace
}  // namespace umv
