// Shared by the fuzz-style robustness tests of every file loader (rl_fuzz_text_test.cc:
// stunts, parameters, training configurations; rl_fuzz_binary_test.cc: policies,
// checkpoints, recordings, client scripts). Mutated copies of the shipped files (made by the
// tests, none stored) must be refused with common::ConfigError (or the loader's documented
// error type) whose message names the file or origin; never a crash, a hang, another exception
// type or silent acceptance. Mutations are deterministic (fixed seeds). Where a mutation
// cannot be detected by the format (a shorter number left by a cut, a digit changed in a JSON
// line), the case is checked only for "refused properly or loaded", and says so.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include "common/fields.h"

namespace rl::fuzz {

namespace fs = std::filesystem;
inline constexpr std::size_t npos = std::string::npos;

// ---- files ---------------------------------------------------------------------------------

inline std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void Spit(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// a fresh folder for one loader's mutated files
inline fs::path FuzzDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("umv_fuzz_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// ---- verdicts ------------------------------------------------------------------------------

struct Verdict {
  enum Kind { kAccepted, kRefused, kForeign } kind = kAccepted;
  std::string message;
};

template <class F>
Verdict Try(F&& f) {
  try {
    f();
    return {Verdict::kAccepted, ""};
  } catch (const common::ConfigError& e) {
    return {Verdict::kRefused, e.what()};
  } catch (const std::exception& e) {
    return {Verdict::kForeign, std::string(typeid(e).name()) + ": " + e.what()};
  } catch (...) {
    return {Verdict::kForeign, "an exception not derived from std::exception"};
  }
}

enum class Expect {
  kRefuse,  ///< must be refused, naming the origin
  kEither,  ///< undetectable or legitimately valid: refused properly, or loaded
};

// Counts one loader's mutations and collects every problem; Finish() reports them at once.
class Tally {
 public:
  explicit Tally(std::string loader) : loader_(std::move(loader)) {}

  // `origin` (and `also`, when given) must appear in the message of a refusal
  void Check(const std::string& what, const Verdict& v, const std::string& origin, Expect expect,
             const std::string& also = "") {
    ++mutations_;
    if (v.kind == Verdict::kForeign) {
      problems_.push_back(what + ": not a ConfigError: " + v.message);
    } else if (v.kind == Verdict::kAccepted) {
      ++loaded_;
      if (expect == Expect::kRefuse) problems_.push_back(what + ": ACCEPTED");
    } else if (v.message.empty()) {
      problems_.push_back(what + ": refused with an empty message");
    } else {
      for (const std::string& name : {origin, also})
        if (v.message.find(name) == npos)
          problems_.push_back(what + ": the message does not name \"" + name + "\": " + v.message);
    }
  }
  // a loaded mutation whose content is wrong
  void Problem(const std::string& what) { problems_.push_back(what); }

  void Finish() const {
    ::testing::Test::RecordProperty(loader_ + "_mutations", mutations_);
    ::testing::Test::RecordProperty(loader_ + "_loaded", loaded_);
    std::string list;
    for (std::size_t i = 0; i < problems_.size() && i < 30; ++i) list += "  " + problems_[i] + "\n";
    EXPECT_TRUE(problems_.empty()) << problems_.size() << " problem(s) in " << mutations_
                                   << " mutations of " << loader_ << ":\n"
                                   << list;
  }

 private:
  std::string loader_;
  int mutations_ = 0, loaded_ = 0;
  std::vector<std::string> problems_;
};

// One loader of the files at one path: each call writes the bytes there, loads them and
// checks the verdict (a refusal names `origin`, the path unless given).
struct FileLoader {
  Tally& tally;
  fs::path path;
  std::function<void(const std::string& path)> load;
  std::string origin = "";

  Verdict operator()(const std::string& what, const std::string& bytes,
                     Expect expect = Expect::kRefuse, const std::string& also = "") const {
    Spit(path, bytes);
    return Check(what, expect, also);
  }
  // loads what is at the path now
  Verdict Check(const std::string& what, Expect expect = Expect::kRefuse,
                const std::string& also = "") const {
    const Verdict v = Try([&] { load(path.string()); });
    tally.Check(what, v, origin.empty() ? path.string() : origin, expect, also);
    return v;
  }
  // `start` made one byte longer than `limit` (sparse: nothing more is written), refused
  void Oversized(const std::string& name, const std::string& start, std::uintmax_t limit) const {
    Spit(path, start);
    fs::resize_file(path, limit + 1);
    Check(name + " of one byte over the limit (" + std::to_string(limit) + ")");
  }
};

// ---- text and bytes ------------------------------------------------------------------------

inline std::string Splice(const std::string& text, std::size_t begin, std::size_t end,
                          const std::string& with) {
  return text.substr(0, begin) + with + text.substr(end);
}

// `text` with the first `from` after `anchor` replaced by `to`; "" when either is missing
inline std::string ReplaceAfter(const std::string& text, const std::string& anchor,
                                const std::string& from, const std::string& to) {
  const std::size_t a = text.find(anchor);
  const std::size_t at = a == npos ? npos : text.find(from, a);
  return at == npos ? "" : Splice(text, at, at + from.size(), to);
}

inline int LineNumber(const std::string& text, std::size_t at) {
  return static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n')) + 1;
}

// up to `n` points of `points`, evenly spread
inline std::vector<std::size_t> Spread(const std::vector<std::size_t>& points, std::size_t n) {
  if (points.size() <= n) return points;
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(points[i * (points.size() - 1) / (n - 1)]);
  return out;
}

inline std::uint64_t GetLe(const std::string& s, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]))
         << (8 * i);
  return v;
}

inline void SetLe(std::string& s, std::size_t at, int width, std::uint64_t v) {
  for (int i = 0; i < width; ++i)
    s[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xffu);
}

}  // namespace rl::fuzz
