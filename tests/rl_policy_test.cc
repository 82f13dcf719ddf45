// rl/policy and ONNX export: the file layout byte for byte, a bit-exact save/load round trip,
// every damaged file with its exact error, and `umv export --onnx` checked by Debian's
// python3-onnx checker and evaluated from the file's own weights against Policy::Act.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rl/nn.h"
#include "rl/onnx_export.h"
#include "rl/binary_io.h"
#include "umv_cli.h"
#include "rl/policy.h"
#include "rl/random.h"

namespace rl {
namespace {

using umv_test::RunUmv;

namespace fs = std::filesystem;

constexpr int kObs = 25;
constexpr int kActions = 4;
constexpr std::size_t kHeader = 20;  // magic, version, payload size

// A policy with every field non-trivial: orthogonal weights, nonzero biases, a normalizer
// fitted to data with means in [-2, 2] and standard deviations in [0.1, 3].
Policy MakePolicy() {
  Policy p;
  Rng rng(20240611);
  p.actor = Mlp({kObs, 32, 16, kActions});
  p.actor.InitOrthogonal(rng, std::sqrt(2.0f), 1.0f);
  for (int l = 0; l < p.actor.num_layers(); ++l)
    for (float& b : p.actor.bias(l)) b = static_cast<float>(rng.Normal(0.3));
  VecF mu(kObs), sigma(kObs);
  for (int i = 0; i < kObs; ++i) {
    mu[i] = static_cast<float>(rng.Uniform(-2.0, 2.0));
    sigma[i] = static_cast<float>(rng.Uniform(0.1, 3.0));
  }
  p.normalizer = Normalizer(kObs);
  for (int batch = 0; batch < 3; ++batch) {
    MatF x(kObs, 200);
    for (int c = 0; c < x.cols(); ++c)
      for (int r = 0; r < kObs; ++r) x(r, c) = mu[r] + sigma[r] * static_cast<float>(rng.Normal());
    p.normalizer.Update(x);
  }
  p.log_std = VecF(kActions);
  p.log_std << -0.5f, -0.25f, 0.0f, 0.125f;
  p.stunt = "MiniHop";
  p.stunt_file = "stunts/minihop.yaml";
  p.config_yaml = "ppo:\n  learning_rate: 0.001\n  clip: 0.2\n# a \"quoted\" comment\n";
  p.iterations = 1234;
  p.env_steps = 5'000'000'123;  // needs 64 bits
  return p;
}

// Raw observations around the normalizer's statistics, one per column.
MatF MakeObservations(int n, std::uint64_t seed) {
  Rng rng(seed);
  MatF obs(kObs, n);
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < kObs; ++r) obs(r, c) = static_cast<float>(rng.Uniform(-4.0, 4.0));
  return obs;
}

fs::path TempPath(const std::string& name) {
  return fs::temp_directory_path() / ("umv_policy_" + std::to_string(getpid()) + "_" + name);
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::uint64_t ReadLe(const std::string& bytes, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  return v;
}

void PatchLe(std::string& bytes, std::size_t at, int width, std::uint64_t v) {
  for (int i = 0; i < width; ++i) bytes[at + i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}


// Replaces the stored checksum with the right one for the (edited) payload.
void Reseal(std::string& bytes) {
  const std::size_t n = bytes.size() - kHeader - 8;
  PatchLe(bytes, kHeader + n, 8, Fnv1a64(bytes.substr(kHeader, n)));
}

std::string ErrorOf(const fs::path& path) {
  try {
    LoadPolicy(path.string());
  } catch (const PolicyError& e) {
    return e.what();
  }
  return "(no error)";
}

class PolicyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    policy_ = MakePolicy();
    path_ = TempPath("good.policy");
    SavePolicy(policy_, path_.string());
    bytes_ = ReadBytes(path_);
  }
  void TearDown() override {
    fs::remove(path_);
    fs::remove(bad_);
  }
  // Writes damaged bytes to bad_ and returns LoadPolicy's error for them.
  std::string ErrorFor(const std::string& bytes) {
    WriteBytes(bad_, bytes);
    return ErrorOf(bad_);
  }

  Policy policy_;
  fs::path path_;
  fs::path bad_ = TempPath("bad.policy");
  std::string bytes_;
};

// ---- layout and round trip ----------------------------------------------------------------

TEST(PolicyChecksumTest, Fnv1a64KnownValues) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST_F(PolicyFileTest, HeaderPayloadSizeAndChecksumAreAsDocumented) {
  EXPECT_EQ(bytes_.substr(0, 8), "UMVPOLCY");
  EXPECT_EQ(ReadLe(bytes_, 8, 4), kPolicyFormatVersion);
  EXPECT_EQ(kPolicyFormatVersion, 1u);
  // params: 32 x (25 + 1) + 16 x (32 + 1) + 4 x (16 + 1) = 832 + 528 + 68 = 1428
  ASSERT_EQ(policy_.actor.num_params(), 1428);
  const std::size_t strings = (4 + 7) + (4 + 19) + (4 + policy_.config_yaml.size());
  const std::size_t expected_payload =
      strings + 8 + 8 + (4 + 4 * 4) + 4 * 1428 + (4 + 4 * kActions) + (4 + 16 * kObs + 8);
  EXPECT_EQ(ReadLe(bytes_, 12, 8), expected_payload);
  ASSERT_EQ(bytes_.size(), kHeader + expected_payload + 8);
  EXPECT_EQ(ReadLe(bytes_, kHeader + expected_payload, 8),
            Fnv1a64(bytes_.substr(kHeader, expected_payload)));
  // the first string: uint32 length 7, then "MiniHop"
  EXPECT_EQ(ReadLe(bytes_, kHeader, 4), 7u);
  EXPECT_EQ(bytes_.substr(kHeader + 4, 7), "MiniHop");
  // saving again gives the same bytes
  const fs::path again = TempPath("again.policy");
  SavePolicy(policy_, again.string());
  EXPECT_EQ(ReadBytes(again), bytes_);
  fs::remove(again);
  EXPECT_FALSE(fs::exists(path_.string() + ".tmp"));
}

TEST_F(PolicyFileTest, RoundTripIsBitExact) {
  const Policy back = LoadPolicy(path_.string());
  EXPECT_EQ(back.stunt, policy_.stunt);
  EXPECT_EQ(back.stunt_file, policy_.stunt_file);
  EXPECT_EQ(back.config_yaml, policy_.config_yaml);
  EXPECT_EQ(back.iterations, 1234);
  EXPECT_EQ(back.env_steps, 5'000'000'123);
  EXPECT_EQ(back.actor.sizes(), (std::vector<int>{25, 32, 16, 4}));
  ASSERT_EQ(back.actor.num_params(), policy_.actor.num_params());
  for (int i = 0; i < back.actor.num_params(); ++i)
    ASSERT_EQ(back.actor.params()[i], policy_.actor.params()[i]) << "param " << i;
  ASSERT_EQ(back.log_std.size(), kActions);
  for (int i = 0; i < kActions; ++i) EXPECT_EQ(back.log_std[i], policy_.log_std[i]);
  ASSERT_EQ(back.normalizer.size(), kObs);
  for (int i = 0; i < kObs; ++i) {
    EXPECT_EQ(back.normalizer.mean()[i], policy_.normalizer.mean()[i]) << i;
    EXPECT_EQ(back.normalizer.var()[i], policy_.normalizer.var()[i]) << i;
  }
  EXPECT_EQ(back.normalizer.count(), 600.0);
  const MatF obs = MakeObservations(16, 3);
  MatF a, b;
  policy_.Act(obs, a);
  back.Act(obs, b);
  ASSERT_EQ(a.rows(), kActions);
  ASSERT_EQ(a.cols(), 16);
  for (int c = 0; c < 16; ++c)
    for (int r = 0; r < kActions; ++r) EXPECT_EQ(a(r, c), b(r, c));
}

TEST_F(PolicyFileTest, ActNormalizesThenRunsTheActor) {
  const MatF obs = MakeObservations(5, 4);
  MatF by_hand = obs, expected, actions;
  for (int r = 0; r < kObs; ++r)
    for (int c = 0; c < obs.cols(); ++c)
      by_hand(r, c) = static_cast<float>((obs(r, c) - policy_.normalizer.mean()[r]) /
                                         std::sqrt(policy_.normalizer.var()[r] + Normalizer::kEps));
  policy_.actor.Forward(by_hand, expected);
  policy_.Act(obs, actions);
  for (int c = 0; c < obs.cols(); ++c)
    for (int r = 0; r < kActions; ++r)
      EXPECT_NEAR(actions(r, c), expected(r, c), 1e-5f * std::max(1.0f, std::abs(expected(r, c))));
  EXPECT_THROW(policy_.Act(MatF::Zero(kObs - 1, 2), actions), std::invalid_argument);
}

// ---- damaged files ------------------------------------------------------------------------

TEST_F(PolicyFileTest, TruncatedFilesSayTruncated) {
  const std::string p = bad_.string();
  const std::string restore = "; re-train or restore the file";
  EXPECT_EQ(ErrorFor(""), p + ": truncated: 0 bytes, shorter than the 20-byte header" + restore);
  EXPECT_EQ(ErrorFor(bytes_.substr(0, 5)),
            p + ": truncated: 5 bytes, shorter than the 20-byte header" + restore);
  EXPECT_EQ(ErrorFor(bytes_.substr(0, 19)),
            p + ": truncated: 19 bytes, shorter than the 20-byte header" + restore);
  const std::string payload = std::to_string(bytes_.size() - kHeader - 8);
  for (const std::size_t len :
       {kHeader, kHeader + 1, bytes_.size() / 2, bytes_.size() - 8, bytes_.size() - 1}) {
    EXPECT_EQ(ErrorFor(bytes_.substr(0, len)),
              p + ": truncated: the header promises a " + payload +
                  "-byte payload and a checksum, the file has only " + std::to_string(len) +
                  " bytes" + restore)
        << "cut at " << len;
  }
}

TEST_F(PolicyFileTest, FlippedPayloadByteFailsTheChecksum) {
  const std::string p = bad_.string();
  for (const std::size_t at : {kHeader, kHeader + 100, bytes_.size() - 9}) {
    std::string bytes = bytes_;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
    EXPECT_EQ(ErrorFor(bytes),
              p + ": corrupted: the checksum does not match; re-train or restore the file")
        << "byte " << at;
  }
  std::string longer = bytes_ + "x";
  EXPECT_EQ(ErrorFor(longer),
            p + ": corrupted: 1 byte(s) after the checksum; re-train or restore the file");
}

TEST_F(PolicyFileTest, OtherFormatVersionNamesBothVersions) {
  std::string bytes = bytes_;
  PatchLe(bytes, 8, 4, 2);
  EXPECT_EQ(ErrorFor(bytes), bad_.string() +
                                 ": written by format version 2, this build reads version 1: "
                                 "re-export it or use a matching build");
  PatchLe(bytes, 8, 4, 0);
  EXPECT_EQ(ErrorFor(bytes), bad_.string() +
                                 ": written by format version 0, this build reads version 1: "
                                 "re-export it or use a matching build");
}

TEST_F(PolicyFileTest, WrongMagicIsNotAPolicyFile) {
  const std::string expected =
      bad_.string() +
      ": not a policy file (it does not start with \"UMVPOLCY\"; umv train writes policy files)";
  std::string bytes = bytes_;
  bytes[3] = 'X';
  EXPECT_EQ(ErrorFor(bytes), expected);
  EXPECT_EQ(ErrorFor("ppo:\n  learning_rate: 0.001\n"), expected);
  EXPECT_EQ(ErrorFor("UMVX"), expected);
}

TEST_F(PolicyFileTest, MissingFileAndFolder) {
  EXPECT_EQ(ErrorOf("/nonexistent/minihop.policy"),
            "/nonexistent/minihop.policy: cannot open policy file (check the path; umv train "
            "writes policy files into its run folder)");
  EXPECT_EQ(ErrorOf(fs::temp_directory_path()),
            fs::temp_directory_path().string() + ": is a folder, not a policy file");
}

TEST_F(PolicyFileTest, InconsistentSizesWithAValidChecksum) {
  const std::string restore = "; re-train or restore the file";
  // from the end: checksum 8, count 8, var and mean 16 x 25, normalizer size 4
  const std::size_t norm_size_at = bytes_.size() - 8 - 8 - 16 * kObs - 4;
  // before it: log_std 4 x 4, its size 4
  const std::size_t log_std_size_at = norm_size_at - 4 * kActions - 4;
  ASSERT_EQ(ReadLe(bytes_, norm_size_at, 4), static_cast<std::uint64_t>(kObs));
  ASSERT_EQ(ReadLe(bytes_, log_std_size_at, 4), static_cast<std::uint64_t>(kActions));

  std::string bytes = bytes_;
  PatchLe(bytes, norm_size_at, 4, 24);
  Reseal(bytes);
  EXPECT_EQ(ErrorFor(bytes), bad_.string() +
                                 ": inconsistent: the normalizer has 24 entries, the actor "
                                 "takes 25 inputs" +
                                 restore);
  bytes = bytes_;
  PatchLe(bytes, log_std_size_at, 4, 3);
  Reseal(bytes);
  EXPECT_EQ(ErrorFor(bytes), bad_.string() +
                                 ": inconsistent: log_std has 3 entries, the actor has 4 "
                                 "outputs" +
                                 restore);
  // a payload that ends inside a field (its checksum sealed for the short payload)
  bytes = bytes_.substr(0, norm_size_at + 4 + 100) + std::string(8, '\0');
  PatchLe(bytes, 12, 8, bytes.size() - kHeader - 8);
  Reseal(bytes);
  EXPECT_EQ(ErrorFor(bytes),
            bad_.string() + ": truncated: the payload ends inside the normalizer" + restore);
  // a NaN weight
  bytes = bytes_;
  const std::size_t params_at =
      kHeader + 4 + 7 + 4 + 19 + 4 + policy_.config_yaml.size() + 16 + 4 + 4 * 4;
  PatchLe(bytes, params_at, 4, 0x7fc00000u);
  Reseal(bytes);
  EXPECT_EQ(ErrorFor(bytes),
            bad_.string() + ": inconsistent: an actor weight is not finite" + restore);
}

// ---- umv export --onnx ----------------------------------------------------------------------

// Evaluates the ONNX graph from the file's initializers with numpy, walking its nodes.
constexpr const char* kEvaluator = R"PY(
import sys
import numpy as np
import onnx
from onnx import helper, numpy_helper

model = onnx.load(sys.argv[1])
onnx.checker.check_model(model, full_check=True)
g = model.graph
print("producer", model.producer_name)
print("opset", " ".join(f"{o.domain or 'ai.onnx'}:{o.version}" for o in model.opset_import))
for kind, values in (("input", g.input), ("output", g.output)):
    for v in values:
        dims = [d.dim_param or str(d.dim_value) for d in v.type.tensor_type.shape.dim]
        print(kind, v.name, v.type.tensor_type.elem_type, " ".join(dims))
for p in model.metadata_props:
    print("meta", p.key, p.value)
print("nodes", " ".join(n.op_type for n in g.node))

values = {t.name: numpy_helper.to_array(t).astype(np.float64) for t in g.initializer}
x = np.loadtxt(sys.argv[2], ndmin=2).astype(np.float32).astype(np.float64)
values[g.input[0].name] = x
for n in g.node:
    attrs = {a.name: helper.get_attribute_value(a) for a in n.attribute}
    if n.op_type == "Gemm":
        a, b, c = (values[name] for name in n.input)
        if attrs.get("transA", 0):
            a = a.T
        if attrs.get("transB", 0):
            b = b.T
        y = attrs.get("alpha", 1.0) * (a @ b) + attrs.get("beta", 1.0) * c
    elif n.op_type == "Elu":
        z = values[n.input[0]]
        y = np.where(z > 0, z, attrs.get("alpha", 1.0) * np.expm1(np.minimum(z, 0)))
    else:
        sys.exit("unexpected node " + n.op_type)
    values[n.output[0]] = y
for row in values[g.output[0].name]:
    print("row", " ".join(repr(float(v)) for v in row))
)PY";

// Debian's interpreter first: python3-onnx installs for /usr/bin/python3, and a PATH python3
// (pyenv, venv) may lack it. UMV_PYTHON overrides.
std::string Python() {
  if (const char* env = std::getenv("UMV_PYTHON")) return env;
  if (fs::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

TEST(OnnxExportTest, CheckerPassesAndOutputsMatchTheActor) {
  const std::string py = Python();
  const bool has_onnx = std::system((py + " -c 'import onnx, numpy' 2>/dev/null").c_str()) == 0;
  ASSERT_TRUE(has_onnx) << py << " cannot import onnx and numpy (Debian's python3-onnx and "
                        << "python3-numpy): run scripts/setup.sh";
  ASSERT_NE(std::getenv("UMV_BINARY"), nullptr) << "UMV_BINARY not set: run through ctest";

  const Policy policy = MakePolicy();
  const fs::path policy_path = TempPath("export.policy"), onnx_path = TempPath("export.onnx");
  const fs::path script = TempPath("eval.py"), inputs = TempPath("inputs.txt");
  const fs::path outputs = TempPath("outputs.txt"), errors = TempPath("python_err.txt");
  SavePolicy(policy, policy_path.string());
  const auto [code, stdout_text, err] =
      RunUmv("export --onnx " + policy_path.string() + " " + onnx_path.string());
  ASSERT_EQ(code, 0) << err;
  EXPECT_EQ(err, "");

  // 8 fixed rows, as text with float round-trip precision
  constexpr int kRows = 8;
  const MatF obs = MakeObservations(kRows, 8);
  {
    std::ofstream out(inputs);
    out.precision(9);
    for (int c = 0; c < kRows; ++c) {
      for (int r = 0; r < kObs; ++r) out << (r ? " " : "") << obs(r, c);
      out << "\n";
    }
    std::ofstream(script) << kEvaluator;
  }
  const std::string cmd = py + " " + script.string() + " " + onnx_path.string() + " " +
                          inputs.string() + " >" + outputs.string() + " 2>" + errors.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadBytes(errors);

  std::istringstream lines(ReadBytes(outputs));
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("row ", 0) == 0) {
      std::istringstream in(line.substr(4));
      rows.emplace_back();
      for (double v; in >> v;) rows.back().push_back(v);
    } else {
      header.push_back(line);
    }
  }
  EXPECT_EQ(header, (std::vector<std::string>{
                        "producer LineRides-CPU",
                        "opset ai.onnx:13",
                        "input obs 1 batch 25",
                        "output actions 1 batch 4",
                        "meta stunt MiniHop",
                        "meta stunt_file stunts/minihop.yaml",
                        "meta iterations 1234",
                        "meta env_steps 5000000123",
                        "meta command_feedforward false",
                        "nodes Gemm Elu Gemm Elu Gemm",
                    }));

  MatF actions, unnormalized;
  policy.Act(obs, actions);
  policy.actor.Forward(obs, unnormalized);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kRows));
  float largest = 0.0f, fold_matters = 0.0f;
  double worst = 0.0;
  for (int c = 0; c < kRows; ++c) {
    ASSERT_EQ(rows[c].size(), static_cast<std::size_t>(kActions)) << "row " << c;
    for (int r = 0; r < kActions; ++r) {
      const double want = actions(r, c);
      EXPECT_NEAR(rows[c][r], want, 1e-4 * std::max(1.0, std::abs(want)))
          << "row " << c << " action " << r;
      worst = std::max(worst, std::abs(rows[c][r] - want));
      largest = std::max(largest, std::abs(actions(r, c)));
      fold_matters = std::max(fold_matters, std::abs(actions(r, c) - unnormalized(r, c)));
    }
  }
  std::printf("onnx (numpy) vs Policy::Act: max |difference| %.3g, max |action| %.3g\n", worst,
              largest);
  // the comparison means something: outputs of order 1, and the normalizer changes them
  EXPECT_GT(largest, 0.5f);
  EXPECT_GT(fold_matters, 0.1f);

  for (const fs::path& f : {policy_path, onnx_path, script, inputs, outputs, errors}) fs::remove(f);
}

TEST(OnnxExportTest, LibraryExportWritesAtomicallyAndNamesBadPaths) {
  const fs::path a = TempPath("lib.onnx");
  ExportOnnx(MakePolicy(), a.string());
  const std::string bytes = ReadBytes(a);
  EXPECT_GT(bytes.size(), 4u * 1428u);  // the weights are in the file
  EXPECT_FALSE(fs::exists(a.string() + ".tmp"));
  fs::remove(a);
  EXPECT_THROW(ExportOnnx(MakePolicy(), "/nonexistent/dir/x.onnx"), std::runtime_error);
}

TEST(OnnxExportTest, BadInputExitsWithCodeTwo) {
  ASSERT_NE(std::getenv("UMV_BINARY"), nullptr) << "UMV_BINARY not set: run through ctest";
  const fs::path out = TempPath("never.onnx");
  auto [code, stdout_text, err] = RunUmv("export --onnx /nonexistent/minihop.policy " + out.string());
  EXPECT_EQ(code, 2);
  EXPECT_EQ(err,
            "error: /nonexistent/minihop.policy: cannot open policy file (check the path; umv "
            "train writes policy files into its run folder)\n");
  EXPECT_FALSE(fs::exists(out));

  // a corrupted file
  const fs::path bad = TempPath("cli_bad.policy");
  SavePolicy(MakePolicy(), bad.string());
  std::string bytes = ReadBytes(bad);
  bytes[kHeader + 50] = static_cast<char>(bytes[kHeader + 50] ^ 1);
  WriteBytes(bad, bytes);
  { const auto r = RunUmv("export --onnx " + bad.string() + " " + out.string()); code = r.code; err = r.err; }
  EXPECT_EQ(code, 2);
  EXPECT_EQ(err, "error: " + bad.string() +
                     ": corrupted: the checksum does not match; re-train or restore the file\n");
  EXPECT_FALSE(fs::exists(out));

  // no format chosen
  { const auto r = RunUmv("export " + bad.string() + " " + out.string()); code = r.code; err = r.err; }
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--onnx is required"), std::string::npos) << err;
  fs::remove(bad);
}

}  // namespace
}  // namespace rl
