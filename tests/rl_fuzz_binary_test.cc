// Fuzz-style robustness of the other loaders: policy files, checkpoints, recordings and umv
// client scripts (the rules: tests/fuzz_util.h).
#include <bit>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string_view>
#include <tuple>

#include "fuzz_util.h"
#include "rl/binary_io.h"
#include "rl/evaluation.h"
#include "rl/policy.h"
#include "rl/recording.h"
#include "rl/runner.h"
#include "umv_cli.h"
#include "umv_model/params.h"

namespace rl {
namespace {

using namespace fuzz;  // NOLINT(google-build-using-namespace): the test's own helpers

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
std::uint64_t F32(float v) { return std::bit_cast<std::uint32_t>(v); }
std::uint64_t F64(double v) { return std::bit_cast<std::uint64_t>(v); }

// ---- binary files: shared mutations --------------------------------------------------------

// Truncations at many offsets, single-byte flips at ~60 offsets spread over the file (header
// bytes included), bytes appended or prepended, and the 8-byte length at `length_at` (the
// payload size after the header) inflated and deflated. Every one must be refused.
void BinaryMutants(const FileLoader& file, const std::string& base, std::size_t header_end,
                   std::size_t length_at, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const std::size_t n = base.size();
  const auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  std::set<std::size_t> cuts = {0, 1, 4, 7, 8, 9, 11, 12, 15, header_end - 1, header_end,
                                header_end + 1, header_end + 4, n / 4, n / 2, 3 * n / 4,
                                n - 9, n - 8, n - 7, n - 1};
  for (int i = 0; i < 16; ++i) cuts.insert(pick(0, n - 1));
  for (std::size_t c : cuts) file("cut at byte " + std::to_string(c), base.substr(0, c));
  std::set<std::size_t> flips = {0,         3,          7,          8,     11,
                                 length_at, length_at + 7, header_end, n - 8, n - 1};
  for (std::size_t b = 0; b < 50; ++b) flips.insert(pick(b * n / 50, (b + 1) * n / 50 - 1));
  for (std::size_t at : flips) {
    std::string m = base;
    const auto x = static_cast<char>(std::uniform_int_distribution<int>(1, 255)(rng));
    m[at] = static_cast<char>(m[at] ^ x);
    file("byte " + std::to_string(at) + " xor " + std::to_string(static_cast<unsigned char>(x)), m);
  }
  std::string noise(1000, '\0');
  for (char& c : noise) c = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
  file("1 byte appended", base + "x");
  file("8 zero bytes appended", base + std::string(8, '\0'));
  file("1000 random bytes appended", base + noise);
  file("a second copy appended", base + base);
  file("1 byte prepended", "x" + base);
  file("the first 1000 bytes replaced by noise", noise + base.substr(1000));
  const std::uint64_t length = GetLe(base, length_at, 8);
  const std::uint64_t one = 1;
  for (const std::uint64_t v : {length + 1, length + 8, length - 1, length - 8, one - 1, one << 40,
                                one << 63, ~(one - 1)}) {
    std::string m = base;
    SetLe(m, length_at, 8, v);
    file("payload length " + std::to_string(length) + " -> " + std::to_string(v), m);
  }
}

// One field of a file set to each of some values, with the checksum made to fit (a forged or
// a buggy writer's file, not random corruption: the checksum catches that).
struct FieldValues {
  std::string what;
  std::size_t at;
  int width;
  std::vector<std::uint64_t> values;
};

void Resealed(const FileLoader& file, const std::string& base,
              const std::vector<FieldValues>& fields, std::string (*reseal)(std::string)) {
  for (const FieldValues& f : fields)
    for (const std::uint64_t v : f.values) {
      std::string m = base;
      SetLe(m, f.at, f.width, v);
      file("resealed: " + f.what + (f.values.size() > 1 ? " -> " + std::to_string(v) : ""),
           reseal(m));
    }
}

// ---- policy files --------------------------------------------------------------------------

// field offsets of a policy file (format in rl/core/src/policy.cc)
struct PolicyLayout {
  std::size_t stunt_len = 0, config_len = 0, num_sizes = 0, sizes = 0, params = 0,
              log_std_count = 0, norm_count = 0, mean = 0, var = 0, count = 0, end = 0;
  std::vector<std::uint64_t> layer_sizes;
};

PolicyLayout LayoutOfPolicy(const std::string& f) {
  PolicyLayout l;
  l.stunt_len = 20;
  const std::size_t stunt_file_len = l.stunt_len + 4 + GetLe(f, l.stunt_len, 4);
  l.config_len = stunt_file_len + 4 + GetLe(f, stunt_file_len, 4);
  l.num_sizes = l.config_len + 4 + GetLe(f, l.config_len, 4) + 16;  // after the two counts
  l.sizes = l.num_sizes + 4;
  std::uint64_t params = 0;
  for (std::uint64_t i = 0; i < GetLe(f, l.num_sizes, 4); ++i) {
    l.layer_sizes.push_back(GetLe(f, l.sizes + 4 * i, 4));
    if (i > 0) params += l.layer_sizes[i] * (l.layer_sizes[i - 1] + 1);
  }
  l.params = l.sizes + 4 * l.layer_sizes.size();
  l.log_std_count = l.params + 4 * params;
  l.norm_count = l.log_std_count + 4 + 4 * GetLe(f, l.log_std_count, 4);
  const std::uint64_t n = GetLe(f, l.norm_count, 4);
  l.mean = l.norm_count + 4;
  l.var = l.mean + 8 * n;
  l.count = l.mean + 16 * n;
  l.end = l.count + 8;
  return l;
}

// the payload size and checksum made to fit the (changed) payload
std::string ResealPolicy(std::string f) {
  const std::size_t payload = f.size() - 28;
  SetLe(f, 12, 8, payload);
  SetLe(f, f.size() - 8, 8, Fnv1a64(std::string_view(f).substr(20, payload)));
  return f;
}

// lengths inflated, sizes that do not add up, numbers the loader documents as refused
// (non-finite, a negative variance, a non-finite normalizer count)
std::vector<FieldValues> PolicyFields(const std::string& base, const PolicyLayout& l) {
  const std::vector<std::uint64_t>& ls = l.layer_sizes;
  const std::uint64_t stunt_len = GetLe(base, l.stunt_len, 4);
  return {{"stunt name length", l.stunt_len, 4, {0xffffffff, 0x7fffffff, stunt_len + 1}},
          {"config length", l.config_len, 4, {0xffffffff, GetLe(base, l.config_len, 4) + 3}},
          {"layer count", l.num_sizes, 4, {0, 1, 3, 5, 0xffffffff}},
          {"hidden layer size", l.sizes + 4, 4, {0, 0xffffffff, 0x7fffffff, 1000000, ls[1] + 1}},
          {"input size + 1", l.sizes, 4, {ls[0] + 1}},
          {"output size + 1", l.sizes + 12, 4, {ls[3] + 1}},
          {"log_std count", l.log_std_count, 4, {0, ls[3] + 1, 0xffffffff}},
          {"normalizer size", l.norm_count, 4, {0, ls[0] - 1, ls[0] + 1, 0xffffffff}},
          {"first actor weight NaN", l.params, 4, {F32(kNanF)}},
          {"last actor weight +inf", l.log_std_count - 4, 4, {F32(kInfF)}},
          {"middle actor weight -inf", l.params + 4 * ((l.log_std_count - l.params) / 8), 4,
           {F32(-kInfF)}},
          {"log_std NaN", l.log_std_count + 4, 4, {F32(kNanF)}},
          {"log_std inf", l.log_std_count + 8, 4, {F32(kInfF)}},
          {"normalizer mean NaN", l.mean, 8, {F64(kNan)}},
          {"normalizer mean inf", l.mean + 8, 8, {F64(kInf)}},
          {"normalizer variance -1", l.var, 8, {F64(-1.0)}},
          {"normalizer variance NaN", l.var + 8, 8, {F64(kNan)}},
          {"normalizer variance inf", l.var + 16, 8, {F64(kInf)}},
          {"normalizer count NaN", l.count, 8, {F64(kNan)}},
          {"normalizer count inf", l.count, 8, {F64(kInf)}},
          {"normalizer count -1", l.count, 8, {F64(-1.0)}}};
}

TEST(FuzzTest, PolicyFiles) {
  Tally tally("policy");
  const fs::path dir = FuzzDir("policy");
  const std::string base = Slurp("policies/minihop/policy.bin");
  ASSERT_GT(base.size(), 1000u);
  const FileLoader file{tally, dir / "policy.bin",
                        [](const std::string& path) { LoadPolicy(path); }};
  Spit(file.path, base);
  ASSERT_EQ(Try([&] { LoadPolicy(file.path.string()); }).kind, Verdict::kAccepted);
  BinaryMutants(file, base, 20, 12, 20240601);
  const PolicyLayout l = LayoutOfPolicy(base);
  ASSERT_EQ(l.end, base.size() - 8) << "the policy layout of the test is out of date";
  ASSERT_EQ(l.layer_sizes.size(), 4u);
  Resealed(file, base, PolicyFields(base, l), &ResealPolicy);
  std::string m = base;
  m.insert(m.size() - 8, "abcd");
  file("resealed: 4 bytes after the normalizer", ResealPolicy(m));
  m = base;
  m.erase(l.count, 8);
  file("resealed: the normalizer count missing", ResealPolicy(m));
  file.Oversized("policy", base, common::kDataFileLimit);
  // service::LoadStuntPolicy (service/deployment.h) is not reachable from here: its header
  // needs the IDL types and the test links umv_rl only
  tally.Finish();
  fs::remove_all(dir);
}

// ---- checkpoints ---------------------------------------------------------------------------

TrainConfig TinyRun() {
  TrainConfig c;
  c.runner.num_envs = 8;
  c.runner.iterations = 1;
  c.runner.threads = 1;
  c.runner.checkpoint_every = 1000;
  c.ppo.steps_per_env = 8;
  c.ppo.actor_hidden = {16};
  c.ppo.critic_hidden = {16};
  return c;
}

std::string ResealCheckpoint(std::string f) {
  const std::size_t payload = f.size() - 28;
  SetLe(f, 12, 8, payload);
  SetLe(f, f.size() - 8, 8, Fnv1a64(std::string_view(f).substr(0, 20 + payload)));
  return f;
}

// Lengths and numbers inside the payload (u64 length + config, u64 length + stunt file, int
// iteration, int64 env steps, u64 count + actor weights, the same for the critic and log_std,
// the actor's normalizer: u64 count + means, u64 count + variances, the count, ...).
std::vector<FieldValues> CheckpointFields(const std::string& base, std::uint64_t weights) {
  const std::size_t config_len = 20, stunt_len = 28 + GetLe(base, 20, 8);
  const std::size_t actor = stunt_len + 8 + GetLe(base, stunt_len, 8) + 4 + 8;
  const std::size_t critic = actor + 8 + 4 * weights;
  const std::size_t log_std = critic + 8 + 4 * GetLe(base, critic, 8);
  const std::size_t mean = log_std + 8 + 4 * GetLe(base, log_std, 8);
  const std::size_t var = mean + 8 + 8 * GetLe(base, mean, 8);
  const std::size_t count = var + 8 + 8 * GetLe(base, var, 8);
  return {{"config length", config_len, 8, {~0ull, 1ull << 62, GetLe(base, config_len, 8) + 7}},
          {"stunt file length", stunt_len, 8, {~0ull, GetLe(base, stunt_len, 8) + 1}},
          {"actor weight count", actor, 8, {0, weights - 1, weights + 1, 1ull << 61, ~0ull}},
          {"the first actor weight NaN", actor + 8, 4, {F32(kNanF)}},
          {"the last actor weight -inf", critic - 4, 4, {F32(-kInfF)}},
          {"the first critic weight NaN", critic + 8, 4, {F32(kNanF)}},
          {"log_std +inf", log_std + 8, 4, {F32(kInfF)}},
          {"the actor normalizer's first mean NaN", mean + 8, 8, {F64(kNan)}},
          {"the actor normalizer's first variance -1", var + 8, 8, {F64(-1.0)}},
          {"the actor normalizer's count NaN", count, 8, {F64(kNan)}}};
}

TEST(FuzzTest, Checkpoints) {
  Tally tally("checkpoint");
  const fs::path dir = FuzzDir("checkpoint");
  OnPolicyRunner runner(TinyRun(), "stunts/minihop.yaml", umv::UmvParams{}, (dir / "run").string());
  runner.Learn();
  const std::string base = Slurp(dir / "run" / "checkpoint.bin");
  ASSERT_GT(base.size(), 1000u);
  const FileLoader file{tally, dir / "checkpoint.bin",
                        [&](const std::string& path) { runner.LoadCheckpoint(path); }};
  BinaryMutants(file, base, 20, 12, 20240602);
  const std::uint64_t weights = runner.ppo().model().actor.params().size();
  const std::size_t stunt_len = 28 + GetLe(base, 20, 8);
  ASSERT_EQ(GetLe(base, stunt_len + 8 + GetLe(base, stunt_len, 8) + 4 + 8, 8), weights)
      << "the test's checkpoint layout is out of date";
  Resealed(file, base, CheckpointFields(base, weights), &ResealCheckpoint);
  std::string m = base.substr(0, base.size() - 8 - 16);  // the last environment's state cut short
  file("resealed: the payload cut by 16 bytes", ResealCheckpoint(m + std::string(8, '\0')));
  m = base;
  m.insert(m.size() - 8, "abcd");
  file("resealed: 4 bytes after the environments' state", ResealCheckpoint(m));
  file.Oversized("checkpoint", base, common::kCheckpointFileLimit);
  // after all of that, the checkpoint itself still loads into the same runner
  Spit(file.path, base);
  EXPECT_EQ(Try([&] { runner.LoadCheckpoint(file.path.string()); }).kind, Verdict::kAccepted);
  EXPECT_EQ(runner.iteration(), 1);
  tally.Finish();
  fs::remove_all(dir);
}

// ---- umv client scripts (through the CLI: the service library is not linked here) ---------

// the umv binary (CTest sets UMV_BINARY; run by hand from the source folder, build/cli/umv)
bool HaveUmv() {
  if (std::getenv("UMV_BINARY") == nullptr && fs::exists("build/cli/umv"))
    ::setenv("UMV_BINARY", fs::absolute("build/cli/umv").c_str(), 0);
  return std::getenv("UMV_BINARY") != nullptr;
}

// A malformed script is refused before any DDS participant is made (exit 2, nothing on
// standard output, the file and the line named); every case here is malformed, so none
// reaches discovery (--connect-timeout keeps a wrongly accepted one short).
constexpr const char* kScriptOptions = " --domain 199 --connect-timeout 0.1";

struct ScriptFuzz {
  Tally& tally;
  fs::path dir;
  std::vector<std::string> base = {"# fuzz script", "drive 1.0 0 for 2",
                                   "drive 0.8 0.1 0.4 0.6 for 1.5", "stunt minihop",
                                   "wait result 30"};
  int serial = 0;

  static std::string Text(const std::vector<std::string>& lines) {
    std::string t;
    for (const std::string& l : lines) t += l + "\n";
    return t;
  }
  void Run(const std::string& what, const std::string& text, int line) {
    const fs::path file = dir / ("script_" + std::to_string(++serial) + ".txt");
    Spit(file, text);
    const auto r = umv_test::RunUmv("client " + file.string() + kScriptOptions);
    Verdict v;
    if (r.code == 2 && r.out.empty() && r.err.find("(nothing was sent)") != npos)
      v = {Verdict::kRefused, r.err};
    else if (r.code == 2 || (r.code == 1 && r.err.find("no umv serve answered") == npos))
      v = {Verdict::kForeign, "exit " + std::to_string(r.code) + ": " + r.err + r.out};
    tally.Check(what, v, file.string() + ":" + std::to_string(line) + ":", Expect::kRefuse);
  }
  // the base with word `token` of line `line` replaced
  std::string Replaced(std::size_t line, std::size_t token, const std::string& with) const {
    std::vector<std::string> lines = base, words;
    std::istringstream in(lines[line]);
    for (std::string w; in >> w;) words.push_back(w);
    words[token] = with;
    lines[line].clear();
    for (const std::string& w : words) lines[line] += (lines[line].empty() ? "" : " ") + w;
    return Text(lines);
  }
};

TEST(FuzzTest, ClientScripts) {
  if (!HaveUmv()) GTEST_SKIP() << "UMV_BINARY not set and build/cli/umv missing";
  Tally tally("client_script");
  const fs::path dir = FuzzDir("script");
  ScriptFuzz s{tally, dir};
  // numbers: the documented pass-through values (nan, inf and overflow in V, W, RHO are sent
  // and refused by the service; a huge TIMEOUT is a valid wait) are not run
  using Role = std::tuple<const char*, std::size_t, std::size_t, std::vector<std::string>>;
  const std::vector<Role> roles = {
      {"V", 1, 1, {".inf", "-.inf", "abc", "[1, 2]", "{a: 1}", ""}},
      {"W", 2, 2, {".inf", "abc", "[1, 2]"}},
      {"RHO1", 2, 3, {"-.inf", "{a: 1}", "1,5"}},
      {"SECONDS", 1, 4,
       {"nan", ".inf", "-.inf", "inf", "1e309", "1e308", "3601", "-1", "abc", "[1, 2]", "{a: 1}"}},
      {"TIMEOUT", 4, 2,
       {"nan", "inf", ".inf", "-.inf", "1e309", "0", "-1", "abc", "[1, 2]", "{a: 1}"}}};
  for (const auto& [name, line, token, refused] : roles)
    for (const std::string& bad : refused)
      s.Run(std::string(name) + " -> \"" + bad + "\"", s.Replaced(line, token, bad),
            static_cast<int>(line) + 1);
  // cuts inside a command (at a line end the rest is a valid shorter script: not run)
  const std::string whole = ScriptFuzz::Text(s.base);
  for (const std::string cut : {"drive 1.0 0 fo", "drive 1.0 0 for", "drive 0.8 0.1 0.4 0.6 fo",
                                "stunt", "wait res", "drive 1.0 0 for 2\ndri", "drive 1.0"}) {
    const std::size_t at = whole.find(cut);
    ASSERT_NE(at, npos) << cut;
    const std::string text = whole.substr(0, at + cut.size());
    s.Run("cut after \"" + cut + "\"", text, LineNumber(text, text.size() - 1));
  }
  // words twice, unknown commands (a script written twice is valid: not run)
  s.Run("for twice", s.Replaced(1, 3, "for for"), 2);
  s.Run("drive twice", s.Replaced(1, 0, "drive drive"), 2);
  s.Run("stunt with two names", s.Replaced(3, 1, "minihop minihop"), 4);
  s.Run("result twice", s.Replaced(4, 1, "result result"), 5);
  s.Run("unknown command", ScriptFuzz::Text({"drive 1 0 for 1", "jump 3"}), 2);
  s.Run("upper-case command", ScriptFuzz::Text({"DRIVE 1 0 for 1"}), 1);
  const fs::path big = dir / "big.txt";
  Spit(big, whole);
  fs::resize_file(big, common::kTextFileLimit + 1);
  const auto r = umv_test::RunUmv("client " + big.string() + kScriptOptions);
  tally.Check("script of kTextFileLimit + 1 bytes",
              r.code == 2 ? Verdict{Verdict::kRefused, r.err} : Verdict{Verdict::kAccepted, ""},
              big.string(), Expect::kRefuse);
  tally.Finish();
  fs::remove_all(dir);
}

// ---- recordings ----------------------------------------------------------------------------

// one short recorded evaluation episode of the shipped MiniHop policy (one stunt)
std::string MakeRecording(const fs::path& path) {
  const Policy policy = LoadPolicy("policies/minihop/policy.bin");
  const StuntSpec stunt = LoadStunt("stunts/minihop.yaml");
  EvalConfig c;
  c.episodes = 1;
  c.stunts_per_episode = 1;
  c.threads = 1;
  c.seed = 4242;
  c.record = true;
  c.randomize = false;
  EvalResult r = Evaluate(policy, stunt, PolicyTask(policy, "policies/minihop/policy.bin"),
                          umv::UmvParams{}, c);
  r.recording.source = "fuzz";
  WriteRecording(path.string(), r.recording);
  return Slurp(path);
}

// the [begin, end) of the value of the first "key" at or after `from` (compact JSON)
std::pair<std::size_t, std::size_t> JsonValue(const std::string& text, const std::string& key,
                                              std::size_t from) {
  const std::size_t k = text.find("\"" + key + "\":", from);
  if (k == npos) return {npos, npos};
  const std::size_t b = k + key.size() + 3;
  std::size_t e = b;
  int depth = 0;
  for (bool quoted = false; e < text.size(); ++e) {
    const char c = text[e];
    if (quoted || c == '"') {
      quoted = quoted ? c != '"' : true;
      continue;
    }
    if (c == '[' || c == '{') ++depth;
    if (((c == ']' || c == '}') && depth-- == 0) || (c == ',' && depth == 0) || c == '\n') break;
  }
  return {b, e};
}

// A recording (the base) and ReadRecording: every refusal names the file.
struct RecordingFuzz {
  Tally& tally;
  FileLoader file;
  std::string base;
  std::size_t frame = 0;  // a frame of the stunt

  void operator()(const std::string& what, const std::string& bytes,
                  Expect e = Expect::kRefuse) const {
    file(what, bytes, e);
  }
  // the base with the first `key` at or after `from` given the value `with`; a refusal names
  // the file and the line
  void Value(const std::string& what, const std::string& key, std::size_t from,
             const std::string& with, Expect expect = Expect::kRefuse) const {
    const auto [b, e] = JsonValue(base, key, from);
    if (b == npos) return tally.Problem(what + ": no \"" + key + "\" in the base");
    file(what + ": \"" + key + "\" " + base.substr(b, e - b) + " -> " + with,
         Splice(base, b, e, with), expect, ":" + std::to_string(LineNumber(base, b)) + ": ");
  }
  std::string Line(std::size_t at) const { return base.substr(at, base.find('\n', at) + 1 - at); }
};

// truncations (every cut but the last newline's loses the end line or cuts a line short);
// flips: a byte's top bit (never valid JSON nor UTF-8 text), JSON punctuation to a letter
// (always breaks the line), any value at all (may leave valid JSON: a digit, a letter in a
// text; checked for a proper error only); bytes appended or prepended
void FuzzRecordingBytes(const RecordingFuzz& rec) {
  const std::string& base = rec.base;
  std::mt19937 rng(20240603);
  const std::size_t n = base.size(), header_end = base.find('\n') + 1;
  auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  std::set<std::size_t> cuts = {0, 1, header_end / 2, header_end - 2, header_end - 1, header_end,
                                header_end + 1, base.find('\n', n / 2) + 1, n / 2, n - 30, n - 2};
  for (int i = 0; i < 16; ++i) cuts.insert(pick(0, n - 2));
  for (std::size_t c : cuts) rec("cut at byte " + std::to_string(c), base.substr(0, c));
  rec("cut at byte " + std::to_string(n - 1) + " (only the last newline: still whole)",
      base.substr(0, n - 1), Expect::kEither);
  std::vector<std::size_t> punctuation;
  for (std::size_t i = 0; i < n; ++i)
    if (std::strchr("{}[]:,\"", base[i])) punctuation.push_back(i);
  std::string m;
  for (std::size_t b = 0; b < 50; ++b) {
    const std::size_t at = pick(b * n / 50, (b + 1) * n / 50 - 1);
    (m = base)[at] = static_cast<char>(base[at] ^ 0x80);
    rec("byte " + std::to_string(at) + " xor 0x80", m);
  }
  for (int i = 0; i < 30; ++i) {
    const std::size_t at = punctuation[pick(0, punctuation.size() - 1)];
    (m = base)[at] = 'x';
    rec("byte " + std::to_string(at) + " ('" + std::string(1, base[at]) + "') -> 'x'", m);
  }
  for (std::size_t b = 0; b < 50; ++b) {
    const std::size_t at = pick(b * n / 50, (b + 1) * n / 50 - 1);
    (m = base)[at] = static_cast<char>(base[at] ^ std::uniform_int_distribution<int>(1, 127)(rng));
    rec("byte " + std::to_string(at) + " changed (undetectable in a digit or a text)", m,
        Expect::kEither);
  }
  for (const std::string tail :
       {"\n", "x", "{}\n", "{\"type\":\"end\",\"episodes\":1}\n", "\x80\n"})
    rec("appended \"" + tail.substr(0, tail.find('\n')) + "\"", base + tail);
  rec("a second copy appended", base + base);
  rec("a blank first line", "\n" + base);
}

// counts and sizes that disagree with the file, values of the wrong type or beyond the range
// of a double, counts of reached waypoints and met keys beyond the stunt's
void FuzzRecordingValues(const RecordingFuzz& rec) {
  const std::string& base = rec.base;
  const std::size_t end_line = base.rfind("{\"type\":\"end\"");
  const std::size_t episode_end = base.rfind("{\"type\":\"episode_end\"");
  for (const std::string v : {"2", "0", "-1", "1000000", "2147483648", "1.0", "\"1\"", "null"})
    rec.Value("end line", "episodes", end_line, v);
  const auto [fb, fe] = JsonValue(base, "frames", episode_end);
  const long frames = std::stol(base.substr(fb, fe - fb));
  for (const long v : {frames + 1, frames - 1, 0L, 1000000000L})
    rec.Value("episode_end", "frames", episode_end, std::to_string(v));
  for (const std::string v : {"2", "0", "1.0", "\"1\"", "null", "[1]"})
    rec.Value("header", "version", 0, v);
  for (const std::string v : {"\"abc\"", "[1]", "-1", "1.5", "1e20", "18446744073709551616"})
    rec.Value("an episode", "seed", 0, v);
  rec.Value("an episode", "episode", 0, "10000000000");
  rec.Value("header", "joints", 0, "[1, 2, 3, 4]");
  rec.Value("header", "joints", 0, "\"upper_body\"");
  rec.Value("header", "bodies", 0, "3");
  rec.Value("header", "policy_dt", 0, "1e309");
  rec.Value("header", "size", 0, "[1e309, 1, 1]");
  rec.Value("a frame", "t", rec.frame, "1e309");
  rec.Value("a frame", "t", rec.frame, "-1e309");
  const std::size_t waypoint = base.find("\"event\":\"waypoint\"");
  // (MiniHop: 16 waypoints, 1 key orientation; a huge count is tried through umv replay only,
  // with its address space limited: a reader that took it would allocate 16 GB)
  for (const std::string v : {"0", "17", "1000", "-1"})
    rec.Value("a waypoint event", "reached", waypoint, v);
  for (const std::string v : {"0", "2", "1000"})
    rec.Value("a key event", "met", base.find("\"event\":\"key\""), v);
  // numbers of a frame: the bad values (JSON has no nan, inf, unquoted keys: not JSON); 1e308 is
  // a valid JSON number and the format documents no range
  for (const std::string k : {"t", "bodies", "mode"})
    for (const std::string v : {"nan", "NaN", "Infinity", "-Infinity", "abc", "[1, 2]", "{a: 1}",
                                "{\"a\": 1}", "\"1\"", "null", "true"})
      rec.Value("a frame", k, rec.frame, k == "bodies" ? "[" + v + "]" : v);
  rec.Value("a frame", "t", rec.frame, "1e308", Expect::kEither);
  rec.Value("a frame", "mode", rec.frame, "1.5");
  const auto [bb, be] = JsonValue(base, "bodies", rec.frame);
  for (const std::string v : {"nan", "abc", "[1, 2]", "{\"a\": 1}", "\"1\"", "null"})
    rec("a frame: first body x -> " + v, Splice(base, bb + 1, base.find(',', bb), v));
  rec("a frame: one number more", Splice(base, be - 1, be - 1, ",0"));
  rec.Value("a frame", "joints", rec.frame, "[0]");
  // accepted, and the format documents nothing against them (reported, not asserted): a
  // negative policy_dt
  rec.Value("header", "policy_dt", 0, "-1", Expect::kEither);
}

// bodies and joints more or less, lines out of place, unknown types, events of attempts never
// triggered, keys unknown or twice
void FuzzRecordingLines(const RecordingFuzz& rec) {
  const std::string& base = rec.base;
  const std::size_t header_end = base.find('\n') + 1, frame = rec.frame;
  const auto [bb, be] = JsonValue(base, "bodies", 0);  // the header's list of bodies
  const std::string first = base.substr(bb + 1, base.find('}', bb) - bb);
  rec("header: a body more", Splice(base, bb + 1, bb + 1, first + ","));
  rec("header: a body less", Splice(base, bb + 1, bb + 1 + first.size() + 1, ""));
  const auto [jb, je] = JsonValue(base, "joints", 0);
  rec("header: a joint more", Splice(base, jb + 1, jb + 1, "\"extra\","));
  rec("header: a joint less", Splice(base, jb + 1, base.find(',', jb) + 1, ""));
  const std::size_t trigger = base.rfind('\n', base.find("\"event\":\"triggered\"")) + 1;
  const std::string trigger_line = rec.Line(trigger);
  rec("the triggered event removed", Splice(base, trigger, trigger + trigger_line.size(), ""));
  rec("a frame before the first episode", Splice(base, header_end, header_end, rec.Line(frame)));
  rec("the header twice", Splice(base, header_end, header_end, base.substr(0, header_end)));
  const std::vector<std::pair<std::string, std::string>> inserted = {
      {"an unknown line type", "{\"type\":\"bogus\"}"},
      {"an unknown event", "{\"type\":\"event\",\"event\":\"bogus\",\"t\":0,\"attempt\":0}"},
      {"an event of attempt 7",
       "{\"type\":\"event\",\"event\":\"succeeded\",\"t\":0,\"attempt\":7}"},
      {"a line without a type", "{\"t\":0}"},
      {"a line that is a list", "[1, 2]"}};
  for (const auto& [what, line] : inserted) rec(what, Splice(base, frame, frame, line + "\n"));
  const std::size_t name = trigger_line.find("\"name\"");
  rec("a stunt without a name", Splice(base, trigger, trigger + trigger_line.size(),
                                       Splice(trigger_line, name, name + 6, "\"nom\"")));
  // the loader reads the keys it knows and ignores others (JSON lines): not refused; a key
  // twice in a line is accepted (JSON parsers keep the last; reported, not asserted)
  rec("an unknown key in a frame (ignored by design)",
      Splice(base, frame + 1, frame + 1, "\"extra\":1,"), Expect::kEither);
  rec("a frame's t twice (the last is kept)", Splice(base, frame + 1, frame + 1, "\"t\":5,"),
      Expect::kEither);
}

TEST(FuzzTest, Recordings) {
  Tally tally("recording");
  const fs::path dir = FuzzDir("recording");
  const std::string base = MakeRecording(dir / "base.jsonl");
  ASSERT_GT(base.size(), 1000u);
  const std::size_t trigger = base.find("\"event\":\"triggered\"");
  ASSERT_NE(trigger, npos) << "the episode triggered no stunt";
  ASSERT_NE(base.find("\"event\":\"key\""), npos) << "the episode met no key orientation";
  const FileLoader file{tally, dir / "recording.jsonl",
                        [](const std::string& path) { ReadRecording(path); }};
  const RecordingFuzz rec{tally, file, base, base.find("{\"type\":\"frame\"", trigger)};
  Spit(rec.file.path, base);
  ASSERT_EQ(Try([&] { ReadRecording(rec.file.path.string()); }).kind, Verdict::kAccepted);
  FuzzRecordingBytes(rec);
  FuzzRecordingValues(rec);
  FuzzRecordingLines(rec);
  rec.file.Oversized("recording", base, common::kStateFileLimit);
  // huge counts of reached waypoints and met keys through umv replay, the address space
  // limited (no risk to the machine): they used to allocate 16 GB
  for (const char* key : {"reached", "met"}) {
    if (!HaveUmv()) break;
    const std::string event = key == std::string("met") ? "key" : "waypoint";
    const auto [b, e] = JsonValue(base, key, base.find("\"event\":\"" + event + "\""));
    Spit(rec.file.path, Splice(base, b, e, "2147483647"));
    const auto r = umv_test::RunUmv(
        "replay " + rec.file.path.string() + " --side " + (dir / "side.svg").string(),
        "ulimit -v 3000000; ");
    tally.Check("\"" + std::string(key) + "\":2147483647 through umv replay",
                r.code == 2 ? Verdict{Verdict::kRefused, r.err}
                            : Verdict{Verdict::kForeign, "exit " + std::to_string(r.code) +
                                                             ": " + r.err},
                rec.file.path.string(), Expect::kRefuse);
  }
  tally.Finish();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rl
