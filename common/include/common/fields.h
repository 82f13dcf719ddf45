// Strict YAML configuration through a table of fields: each dotted key is bound to one
// struct member with its range, unit and doc. One table drives loading (unknown keys,
// wrong types and out-of-range values are errors naming the file, the key and the fix),
// validation, and saving with units as comments. Used by umv_model's parameters and rl's
// task and training configs.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace common {

/// A bad configuration file or value; what() names the file, the key and the fix.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An enum member, read and written by name: names[i] is the enumerator of value i.
struct EnumRef {
  std::function<int()> get;
  std::function<void(int)> set;
  std::vector<std::string> names;
};
/// `*e` as an EnumRef; `names` in the enumerators' order (0, 1, ...).
template <typename E>
EnumRef BindEnum(E* e, std::vector<std::string> names) {
  return {[e] { return static_cast<int>(*e); }, [e](int v) { *e = static_cast<E>(v); },
          std::move(names)};
}

/// One configuration value bound to a member.
struct Field {
  std::string key;                                       ///< e.g. "actuators.fork.kp"
  std::variant<double*, int*, bool*, std::string*, std::vector<int>*, EnumRef> value;
  double min = 0.0;  ///< inclusive range for numbers and list entries (not bool, string)
  double max = 0.0;
  std::string unit;  ///< "m", "kg", "-", ...
  std::string doc;
};
using Fields = std::vector<Field>;

/// Reads YAML text into the bound members; keys absent from the text keep their values.
/// Throws ConfigError naming `origin` and the key. `see` tells where the keys are listed.
void ParseFields(const std::string& yaml_text, const Fields& fields, const std::string& origin,
                 const std::string& see);
/// Checks every number is finite and inside its range; throws ConfigError.
void CheckFieldRanges(const Fields& fields, const std::string& origin);
/// YAML text of every field, grouped in sections, with "# [unit] doc" comments.
std::string FormatFields(const Fields& fields, const std::string& header);
/// Shortest decimal text that reads back to the same double (".nan", ".inf" for those).
std::string FormatNumber(double v);

/// Writes a file atomically: a temporary file beside it, then a rename. Throws
/// std::runtime_error naming the path.
void WriteFileAtomic(const std::string& path, const std::string& text);
/// Size limits of the files the tools read, checked before reading [bytes].
inline constexpr std::uintmax_t kTextFileLimit = 4u << 20;     ///< YAML, JSON, scripts
inline constexpr std::uintmax_t kDataFileLimit = 64u << 20;    ///< point lists, policies
inline constexpr std::uintmax_t kStateFileLimit = 1024u << 20; ///< recordings
/// checkpoints: 65536 environments (umv train's most) take about 150 MB
inline constexpr std::uintmax_t kCheckpointFileLimit = 256u << 20;

/// Checks that `path` is a regular file (not a directory, FIFO or device) of at most
/// `max_bytes`, and returns its size; throws ConfigError naming the path, what it should be,
/// the limit and `hint`.
std::uintmax_t CheckRegularFile(const std::string& path, const std::string& what, const std::string& hint,
                      std::uintmax_t max_bytes);
/// Reads a whole file after CheckRegularFile, at most max_bytes of it (a file growing while it
/// is read is refused); throws ConfigError "<path>: cannot open <what> (<hint>)".
std::string ReadFile(const std::string& path, const std::string& what, const std::string& hint,
                     std::uintmax_t max_bytes);

}  // namespace common
