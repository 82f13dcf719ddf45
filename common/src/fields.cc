#include "common/fields.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace common {
namespace {

// "line N" of a node, for messages
std::string LineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? "line ?" : "line " + std::to_string(m.line + 1);
}

// a key that is a list or a map, as one line of YAML, shortened for a message
std::string FlowText(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  std::string s = e.good() ? std::string(e.c_str()) : std::string("?");
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

// One flattened value, with where and how its key was written: a dotted key at the top level
// ("geometry.wheel_radius: 0.3") and the same key in its section name one field.
struct FlatValue {
  YAML::Node node;
  std::string spelling;  // e.g. "geometry.wheel_radius" or "geometry: wheel_radius"
  std::string line;      // "line N"
};

struct FlattenContext {
  const std::string& origin;
  const std::string& see;
  std::map<std::string, FlatValue>& out;
};

// the text of a map key; a list or a map ("[1, 2]: 0.2") names no field
std::string KeyName(const YAML::Node& key, const std::string& section, const FlattenContext& c) {
  if (key.IsSequence() || key.IsMap())
    throw ConfigError(c.origin + ": " + LineOf(key) + ": " +
                      (section.empty() ? "" : section + ": ") + "the key " + FlowText(key) +
                      " is a " + (key.IsSequence() ? "list" : "map") +
                      ", not a name; write the key's name (see " + c.see + ")");
  return key.as<std::string>();
}

// flattens a YAML map into dotted keys; lists are errors (no field holds one)
void Flatten(const YAML::Node& node, const std::string& prefix, const std::string& spelt,
             const FlattenContext& c) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = KeyName(it->first, prefix, c);
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    // yaml-cpp keeps the last of two equal keys; a file that says two things is refused
    for (auto other = node.begin(); other != it; ++other)
      if (other->first.as<std::string>() == name)
        throw ConfigError(c.origin + ": " + key + ": duplicate key; keep only one");
    const std::string spelling = spelt.empty() ? name : spelt + ": " + name;
    if (it->second.IsMap()) {
      Flatten(it->second, key, spelling, c);
    } else if (it->second.IsScalar() || it->second.IsSequence()) {
      // the same key written two ways: dotted at the top level and inside its section
      const FlatValue here{it->second, spelling, LineOf(it->first)};
      const auto [at, inserted] = c.out.emplace(key, here);
      if (!inserted)
        throw ConfigError(c.origin + ": " + key + ": duplicate key, given as " +
                          at->second.spelling + " (" + at->second.line + ") and as " +
                          here.spelling + " (" + here.line + "); keep only one");
    } else {
      throw ConfigError(c.origin + ": " + key + ": expected a value or a section, got nothing");
    }
  }
}

std::string TypeName(const Field& f) {
  if (std::holds_alternative<double*>(f.value)) return "a number";
  if (std::holds_alternative<int*>(f.value)) return "a whole number";
  if (std::holds_alternative<bool*>(f.value)) return "true or false";
  if (std::holds_alternative<std::vector<int>*>(f.value)) return "a list of whole numbers";
  return "a string";
}

void Assign(const Field& f, const YAML::Node& node, const std::string& origin) {
  const bool is_list = std::holds_alternative<std::vector<int>*>(f.value);
  if (node.IsSequence() != is_list)
    throw ConfigError(origin + ": " + f.key + ": expected " + TypeName(f) + ", got " +
                      (node.IsSequence() ? "a list" : "\"" + node.Scalar() + "\""));
  const std::string text = node.IsScalar() ? node.Scalar() : "[...]";
  try {
    if (auto* d = std::get_if<double*>(&f.value)) {
      **d = node.as<double>();
    } else if (auto* i = std::get_if<int*>(&f.value)) {
      const double v = node.as<double>();
      if (v != std::floor(v)) throw YAML::BadConversion(node.Mark());
      **i = node.as<int>();
    } else if (auto* b = std::get_if<bool*>(&f.value)) {
      **b = node.as<bool>();
    } else if (auto* l = std::get_if<std::vector<int>*>(&f.value)) {
      std::vector<int> values;
      for (const auto& item : node) {
        const double v = item.as<double>();
        if (v != std::floor(v)) throw YAML::BadConversion(item.Mark());
        values.push_back(item.as<int>());
      }
      **l = values;
    } else if (const auto* e = std::get_if<EnumRef>(&f.value)) {
      const auto it = std::find(e->names.begin(), e->names.end(), text);
      if (it == e->names.end()) {
        std::string expected;
        for (std::size_t k = 0; k < e->names.size(); ++k)
          expected += (k == 0 ? "" : k + 1 == e->names.size() ? " or " : ", ") + e->names[k];
        throw ConfigError(origin + ": " + f.key + ": expected " + expected + ", got \"" + text + "\"");
      }
      e->set(static_cast<int>(it - e->names.begin()));
    } else {
      *std::get<std::string*>(f.value) = text;
    }
  } catch (const YAML::Exception&) {
    throw ConfigError(origin + ": " + f.key + ": expected " + TypeName(f) +
                      (f.unit.empty() || f.unit == "-" ? "" : " [" + f.unit + "]") +
                      ", got \"" + text + "\"");
  }
}

}  // namespace

std::string FormatNumber(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? ".nan" : (v > 0 ? ".inf" : "-.inf");
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}

// A key given twice is refused, also when written once dotted above its section
// ("geometry.wheel_radius: 0.3" beside "geometry:" with "wheel_radius: 0.2"), and so is a key
// that is a list or a map ("[1, 2]: 0.2", named with its line).
void ParseFields(const std::string& yaml_text, const Fields& fields, const std::string& origin,
                 const std::string& see) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": not valid YAML (line " + std::to_string(e.mark.line + 1) +
                      "): " + e.msg);
  }
  if (root.IsNull()) return;  // an empty file changes nothing
  if (!root.IsMap()) throw ConfigError(origin + ": expected a map of sections at the top level");
  std::map<std::string, FlatValue> values;
  Flatten(root, "", "", FlattenContext{origin, see, values});

  std::map<std::string, const Field*> by_key;
  for (const auto& f : fields) by_key[f.key] = &f;
  for (const auto& [key, value] : values) {
    const YAML::Node& node = value.node;
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      // a section given a value or a list
      std::string section_keys;
      for (const auto& f : fields)
        if (f.key.rfind(key + ".", 0) == 0) {
          const std::string rest = f.key.substr(key.size() + 1);
          const std::string first = rest.substr(0, rest.find('.'));
          if (section_keys.find(first) == std::string::npos)
            section_keys += (section_keys.empty() ? "" : ", ") + first;
        }
      if (!section_keys.empty())
        throw ConfigError(origin + ": " + key + ": expected a section with the keys " +
                          section_keys + ", got " + (node.IsSequence() ? "a list" : "a value"));
      // suggest the keys of the same section
      const std::string section = key.substr(0, key.rfind('.') + 1);
      std::string known;
      for (const auto& f : fields)
        if (!section.empty() && f.key.rfind(section, 0) == 0 &&
            f.key.find('.', section.size()) == std::string::npos)
          known += (known.empty() ? "" : ", ") + f.key.substr(section.size());
      throw ConfigError(origin + ": " + key + ": unknown key" +
                        (known.empty() ? " (see " + see + ")" : " (known keys here: " + known + ")"));
    }
    Assign(*it->second, node, origin);
  }
  CheckFieldRanges(fields, origin);
}

void CheckFieldRanges(const Fields& fields, const std::string& origin) {
  for (const Field& f : fields) {
    double v = 0.0;
    if (auto* l = std::get_if<std::vector<int>*>(&f.value)) {
      if ((*l)->empty())
        throw ConfigError(origin + ": " + f.key + ": the list must not be empty");
      for (int item : **l)
        if (item < f.min || item > f.max)
          throw ConfigError(origin + ": " + f.key + ": entry " + std::to_string(item) +
                            " is out of range [" + FormatNumber(f.min) + ", " +
                            FormatNumber(f.max) + "]");
      continue;
    }
    if (auto* d = std::get_if<double*>(&f.value))
      v = **d;
    else if (auto* i = std::get_if<int*>(&f.value))
      v = static_cast<double>(**i);
    else
      continue;
    if (!std::isfinite(v))
      throw ConfigError(origin + ": " + f.key + ": must be a finite number, got " + FormatNumber(v));
    if (v < f.min || v > f.max)
      throw ConfigError(origin + ": " + f.key + ": " + FormatNumber(v) + " is out of range [" +
                        FormatNumber(f.min) + ", " + FormatNumber(f.max) + "]" +
                        (f.unit.empty() || f.unit == "-" ? "" : " " + f.unit));
  }
}

std::string FormatFields(const Fields& fields, const std::string& header) {
  std::ostringstream out;
  out << header;
  std::vector<std::string> open;  // current section path
  for (const Field& f : fields) {
    std::vector<std::string> parts;
    std::stringstream ks(f.key);
    for (std::string part; std::getline(ks, part, '.');) parts.push_back(part);
    const std::string leaf = parts.back();
    parts.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common])
      ++common;
    for (std::size_t d = common; d < parts.size(); ++d) {
      if (d == 0) out << "\n";
      out << std::string(2 * d, ' ') << parts[d] << ":\n";
    }
    open = parts;
    std::string value;
    if (auto* d = std::get_if<double*>(&f.value))
      value = FormatNumber(**d);
    else if (auto* i = std::get_if<int*>(&f.value))
      value = std::to_string(**i);
    else if (auto* b = std::get_if<bool*>(&f.value))
      value = **b ? "true" : "false";
    else if (auto* l = std::get_if<std::vector<int>*>(&f.value)) {
      value = "[";
      for (std::size_t k = 0; k < (*l)->size(); ++k)
        value += (k ? ", " : "") + std::to_string((**l)[k]);
      value += "]";
    } else if (const auto* e = std::get_if<EnumRef>(&f.value))
      value = "\"" + e->names.at(static_cast<std::size_t>(e->get())) + "\"";
    else
      value = "\"" + *std::get<std::string*>(f.value) + "\"";
    std::string line = std::string(2 * parts.size(), ' ') + leaf + ": " + value;
    if (line.size() < 40) line.resize(40, ' ');
    out << line << " # [" << f.unit << "] " << f.doc << "\n";
  }
  return out.str();
}

void WriteFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    if (!out) throw std::runtime_error(path + ": cannot write (does the folder exist and is it writable?)");
    out << text;
    if (!out.flush()) {
      out.close();
      std::filesystem::remove(tmp, ec);  // no half-written leftovers; the old file stays
      throw std::runtime_error(path + ": write failed (disk full?); the file was left as it was");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot replace the file: " + why);
  }
}

std::uintmax_t CheckRegularFile(const std::string& path, const std::string& what,
                                const std::string& hint, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw ConfigError(path + ": cannot open " + what + " (" + hint + ")");
  if (!fs::is_regular_file(st))
    throw ConfigError(path + ": " + what + " must be a regular file, not " +
                      (fs::is_directory(st) ? "a directory" : "a device, FIFO or socket") + " (" +
                      hint + ")");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw ConfigError(path + ": cannot open " + what + " (" + hint + ")");
  if (size > max_bytes)
    throw ConfigError(path + ": " + std::to_string(size) + " bytes, more than " + what +
                      " may have (" + std::to_string(max_bytes) + "); is this the right file?");
  return size;
}

std::string ReadFile(const std::string& path, const std::string& what, const std::string& hint,
                     std::uintmax_t max_bytes) {
  const std::uintmax_t size = CheckRegularFile(path, what, hint, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open " + what + " (" + hint + ")");
  // one byte more than its size: a file that grows while it is read is seen
  std::string text(static_cast<std::size_t>(size) + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > size)
    throw ConfigError(path + ": changed while it was read; read it again when it is written");
  return text;
}

}  // namespace common
