// Policy files. Every number is little-endian, whatever the machine:
//
//   offset  size  field
//   0       8     magic "UMVPOLCY"
//   8       4     uint32 format version (kPolicyFormatVersion, now 1)
//   12      8     uint64 payload size P
//   20      P     payload (below)
//   20 + P  8     uint64 FNV-1a-64 checksum of the P payload bytes
//
// Payload of version 1, in this order (a string is a uint32 byte count, then its bytes):
//   string  stunt                  e.g. "MiniHop"
//   string  stunt_file             the stunt file it was trained on
//   string  config_yaml            the full training configuration
//   int64   iterations, int64 env_steps
//   uint32  L + 1, int32 sizes[L + 1]   actor layer sizes [inputs, hidden..., outputs]
//   float32 params[...]            the actor's flat parameters (Mlp order: per layer the
//                                  weights out x in column-major, then the bias); the count
//                                  follows from the sizes
//   uint32  k, float32 log_std[k]  k = actor outputs
//   uint32  n, float64 mean[n], float64 var[n], float64 count   the normalizer, n = inputs
//
// The file size must be exactly 28 + P and the payload must be consumed exactly.
#include "rl/policy.h"

#include "rl/binary_io.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rl {

void Policy::Act(const MatF& obs, MatF& actions) const {
  if (obs.rows() != num_obs())
    throw std::invalid_argument("Policy::Act: observation has " + std::to_string(obs.rows()) +
                                " rows, the policy takes " + std::to_string(num_obs()));
  MatF x = obs;
  normalizer.Apply(x);
  actor.Forward(x, actions);
}

std::span<const float> EnvActor::Act(const Policy& policy, const Env& env, bool leading) {
  obs_.resize(static_cast<std::size_t>(env.num_obs()));
  privileged_.resize(static_cast<std::size_t>(env.num_privileged()));
  env.Observe(obs_, privileged_);
  const int rows = leading ? std::min(policy.num_obs(), env.num_obs()) : env.num_obs();
  x_ = Eigen::Map<const MatF>(obs_.data(), rows, 1);
  policy.Act(x_, action_);
  return {action_.data(), static_cast<std::size_t>(action_.size())};
}

namespace {

constexpr std::string_view kMagic = "UMVPOLCY";
constexpr std::size_t kHeaderSize = 8 + 4 + 8;  // magic, version, payload size
constexpr std::size_t kChecksumSize = 8;
constexpr std::string_view kRestore = "re-train or restore the file";


// little-endian appends
void PutU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}
void PutU64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}
void PutI32(std::string& out, std::int32_t v) { PutU32(out, static_cast<std::uint32_t>(v)); }
void PutI64(std::string& out, std::int64_t v) { PutU64(out, static_cast<std::uint64_t>(v)); }
void PutF32(std::string& out, float v) { PutU32(out, std::bit_cast<std::uint32_t>(v)); }
void PutF64(std::string& out, double v) { PutU64(out, std::bit_cast<std::uint64_t>(v)); }
void PutString(std::string& out, const std::string& s) {
  if (s.size() > 0xffffffffull) throw std::length_error("SavePolicy: a string exceeds 4 GiB");
  PutU32(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}
void PutCount(std::string& out, Eigen::Index n) { PutU32(out, static_cast<std::uint32_t>(n)); }

std::uint64_t GetLe(std::string_view bytes, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i)
    v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(bytes[at + i])) << (8 * i);
  return v;
}

// Reads the payload front to back; running past its end is a truncated file.
class PayloadReader {
 public:
  PayloadReader(std::string_view bytes, const std::string& path) : bytes_(bytes), path_(path) {}

  std::uint32_t U32(const char* what) { return static_cast<std::uint32_t>(Take(4, what)); }
  std::int32_t I32(const char* what) { return static_cast<std::int32_t>(U32(what)); }
  std::int64_t I64(const char* what) { return static_cast<std::int64_t>(Take(8, what)); }
  float F32(const char* what) { return std::bit_cast<float>(U32(what)); }
  double F64(const char* what) { return std::bit_cast<double>(Take(8, what)); }
  std::string String(const char* what) {
    const std::uint32_t n = U32(what);
    Need(n, what);
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  // Fails early (before allocating) when `count` items of `width` bytes cannot fit.
  void Need(std::uint64_t count, const char* what, std::uint64_t width = 1) const {
    if (count > (bytes_.size() - pos_) / width)
      throw PolicyError(path_ + ": truncated: the payload ends inside " + what + "; " +
                        std::string(kRestore));
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  std::uint64_t Take(int width, const char* what) {
    Need(static_cast<std::uint64_t>(width), what);
    const std::uint64_t v = GetLe(bytes_, pos_, width);
    pos_ += static_cast<std::size_t>(width);
    return v;
  }

  std::string_view bytes_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

std::string Inconsistent(const std::string& path, const std::string& what) {
  return path + ": inconsistent: " + what + "; " + std::string(kRestore);
}

// The payload of the policy file `bytes` after its header, size and checksum are checked.
std::string_view CheckedPayload(std::string_view bytes, const std::string& path) {
  // header: magic first, so that any other file is "not a policy file"
  const std::size_t magic_len = std::min(bytes.size(), kMagic.size());
  if (bytes.substr(0, magic_len) != kMagic.substr(0, magic_len))
    throw PolicyError(path +
                      ": not a policy file (it does not start with \"UMVPOLCY\"; "
                      "umv train writes policy files)");
  if (bytes.size() < kHeaderSize)
    throw PolicyError(path + ": truncated: " + std::to_string(bytes.size()) +
                      " bytes, shorter than the " + std::to_string(kHeaderSize) + "-byte header; " +
                      std::string(kRestore));
  const auto version = static_cast<std::uint32_t>(GetLe(bytes, 8, 4));
  if (version != kPolicyFormatVersion)
    throw PolicyError(path + ": written by format version " + std::to_string(version) +
                      ", this build reads version " + std::to_string(kPolicyFormatVersion) +
                      ": re-export it or use a matching build");
  const std::uint64_t payload_size = GetLe(bytes, 12, 8);
  const std::uint64_t available = bytes.size() - kHeaderSize;
  if (payload_size > available || available - payload_size < kChecksumSize)
    throw PolicyError(path + ": truncated: the header promises a " + std::to_string(payload_size) +
                      "-byte payload and a checksum, the file has only " +
                      std::to_string(bytes.size()) + " bytes; " + std::string(kRestore));
  if (available - payload_size > kChecksumSize)
    throw PolicyError(path +
                      ": corrupted: " + std::to_string(available - payload_size - kChecksumSize) +
                      " byte(s) after the checksum; " + std::string(kRestore));
  const std::string_view payload = bytes.substr(kHeaderSize, payload_size);
  if (GetLe(bytes, kHeaderSize + payload_size, 8) != Fnv1a64(payload))
    throw PolicyError(path + ": corrupted: the checksum does not match; " + std::string(kRestore));
  return payload;
}

// A policy with a NaN, a negative variance or a bad count would act wrongly without a sound
// (acting does not read the count, but SavePolicy writes it back).
void CheckNumbers(const Policy& p, const std::string& path) {
  for (const float v : p.actor.params())
    if (!std::isfinite(v)) throw PolicyError(Inconsistent(path, "an actor weight is not finite"));
  if (!p.log_std.allFinite()) throw PolicyError(Inconsistent(path, "log_std is not finite"));
  const Normalizer& n = p.normalizer;
  if (!n.mean().allFinite() || !n.var().allFinite() || (n.var().array() < 0.0).any())
    throw PolicyError(Inconsistent(path, "the normalizer has a non-finite mean or a bad variance"));
  if (!std::isfinite(n.count()) || n.count() < 0.0)
    throw PolicyError(Inconsistent(path, "the normalizer's sample count is " +
                                             common::FormatNumber(n.count()) +
                                             ", not a finite number >= 0"));
}

}  // namespace

void SavePolicy(const Policy& policy, const std::string& path) {
  const Mlp& actor = policy.actor;
  if (actor.num_layers() < 1)
    throw std::invalid_argument("SavePolicy: the policy has no actor network");
  if (policy.normalizer.size() != actor.num_inputs() ||
      policy.log_std.size() != actor.num_outputs())
    throw std::invalid_argument("SavePolicy: normalizer or log_std size does not match the actor");

  std::string payload;
  PutString(payload, policy.stunt);
  PutString(payload, policy.stunt_file);
  PutString(payload, policy.config_yaml);
  PutI64(payload, policy.iterations);
  PutI64(payload, policy.env_steps);
  PutU32(payload, static_cast<std::uint32_t>(actor.sizes().size()));
  for (const int s : actor.sizes()) PutI32(payload, s);
  for (const float v : actor.params()) PutF32(payload, v);
  PutCount(payload, policy.log_std.size());
  for (const float v : policy.log_std) PutF32(payload, v);
  const Normalizer& norm = policy.normalizer;
  PutCount(payload, norm.size());
  for (const double v : norm.mean()) PutF64(payload, v);
  for (const double v : norm.var()) PutF64(payload, v);
  PutF64(payload, norm.count());

  std::string file(kMagic);
  PutU32(file, kPolicyFormatVersion);
  PutU64(file, payload.size());
  file += payload;
  PutU64(file, Fnv1a64(payload));
  common::WriteFileAtomic(path, file);
}

Policy LoadPolicy(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw PolicyError(path + ": is a folder, not a policy file");
  const std::string file = common::ReadFile(
      path, "policy file", "check the path; umv train writes policy files into its run folder",
      common::kDataFileLimit);
  // the header, then the payload
  PayloadReader in(CheckedPayload(file, path), path);
  Policy p;
  p.stunt = in.String("the stunt name");
  p.stunt_file = in.String("the stunt file name");
  p.config_yaml = in.String("the training configuration");
  p.iterations = in.I64("the iteration count");
  p.env_steps = in.I64("the env step count");
  const std::uint32_t num_sizes = in.U32("the actor layer count");
  in.Need(num_sizes, "the actor layer sizes", 4);
  if (num_sizes < 2)
    throw PolicyError(Inconsistent(path, "the actor has " + std::to_string(num_sizes) +
                                             " layer sizes, at least 2 are needed"));
  std::vector<int> sizes;
  std::uint64_t num_params = 0;
  for (std::uint32_t i = 0; i < num_sizes; ++i) {
    const std::int32_t s = in.I32("the actor layer sizes");
    if (s < 1)
      throw PolicyError(Inconsistent(path, "actor layer size " + std::to_string(s) + " < 1"));
    if (i > 0)
      num_params += static_cast<std::uint64_t>(s) * (static_cast<std::uint64_t>(sizes.back()) + 1);
    if (num_params > 0x7fffffffull)
      throw PolicyError(Inconsistent(path, "the actor layer sizes are implausibly large"));
    sizes.push_back(s);
  }
  in.Need(num_params, "the actor parameters", 4);
  p.actor = Mlp(sizes);
  for (float& v : p.actor.params()) v = in.F32("the actor parameters");

  const std::uint32_t num_log_std = in.U32("the log_std size");
  in.Need(num_log_std, "log_std", 4);
  if (static_cast<int>(num_log_std) != p.actor.num_outputs())
    throw PolicyError(Inconsistent(path, "log_std has " + std::to_string(num_log_std) +
                                             " entries, the actor has " +
                                             std::to_string(p.actor.num_outputs()) + " outputs"));
  p.log_std.resize(num_log_std);
  for (float& v : p.log_std) v = in.F32("log_std");

  const std::uint32_t n = in.U32("the normalizer size");
  in.Need(n, "the normalizer", 16);
  if (static_cast<int>(n) != p.actor.num_inputs())
    throw PolicyError(Inconsistent(path, "the normalizer has " + std::to_string(n) +
                                             " entries, the actor takes " +
                                             std::to_string(p.actor.num_inputs()) + " inputs"));
  Eigen::VectorXd mean(n), var(n);
  for (double& v : mean) v = in.F64("the normalizer mean");
  for (double& v : var) v = in.F64("the normalizer variance");
  const double count = in.F64("the normalizer count");
  p.normalizer.Set(mean, var, count);
  if (in.remaining() != 0)
    throw PolicyError(Inconsistent(
        path, std::to_string(in.remaining()) + " unread bytes at the end of the payload"));

  CheckNumbers(p, path);
  return p;
}

}  // namespace rl
