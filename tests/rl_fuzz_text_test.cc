// Fuzz-style robustness of the text loaders: stunt files and their points CSV, UMV parameter
// files, training configurations (the rules: tests/fuzz_util.h).
#include <cstring>
#include <set>
#include <string_view>

#include "fuzz_util.h"
#include "rl/guideline.h"
#include "rl/runner.h"
#include "umv_model/params.h"

namespace rl {
namespace {

using namespace fuzz;  // NOLINT(google-build-using-namespace): the test's own helpers

// ---- block YAML, line by line (the shipped files' style: one key or list item a line,
// flow collections on one line, "# " comments) --------------------------------------------

struct YamlLine {
  std::size_t begin = 0, end = 0;  // [begin, end), without the '\n'
  std::size_t lead = 0;            // first non-space character
  bool item = false;               // "- " list item
  std::size_t key_begin = npos, colon = npos;        // "key:" is [key_begin, colon]
  std::size_t value_begin = npos, value_end = npos;  // trimmed, comment excluded
  std::string key, path;           // the key and its dotted path (block maps only)
  bool header() const { return colon != npos && value_begin == npos; }
  bool has_value() const { return value_begin != npos; }
};

constexpr const char* kKeyChars =
    "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.";

// the key, the value and the comment of the line [l.begin, l.end) (l.lead is set)
void AnalyzeLine(const std::string& text, YamlLine& l) {
  const std::size_t e = l.end;
  std::size_t p = l.lead;
  if (text.compare(p, 2, "- ") == 0) {
    l.item = true;
    p = std::min(text.find_first_not_of(' ', p + 2), e);
  }
  const std::size_t k = std::min(text.find_first_not_of(kKeyChars, p), e);
  std::size_t v = p;
  if (k > p && k < e && text[k] == ':' && (k + 1 == e || text[k + 1] == ' ')) {
    l.key_begin = p;
    l.colon = k;
    l.key = text.substr(p, k - p);
    v = k + 1;
  }
  v = std::min(text.find_first_not_of(' ', v), e);
  std::size_t ve = e;
  bool quoted = false;
  for (std::size_t i = v; i < e; ++i) {
    if (text[i] == '"') quoted = !quoted;
    if (!quoted && text[i] == '#' && (i == v || text[i - 1] == ' ')) {
      ve = i;
      break;
    }
  }
  while (ve > v && text[ve - 1] == ' ') --ve;
  if (ve > v) {
    l.value_begin = v;
    l.value_end = ve;
  }
}

std::vector<YamlLine> AnalyzeYaml(const std::string& text) {
  std::vector<YamlLine> lines;
  std::vector<std::pair<std::size_t, std::string>> open;  // sections: key column, path
  for (std::size_t b = 0; b < text.size();) {
    YamlLine l;
    l.begin = b;
    l.end = std::min(text.find('\n', b), text.size());
    l.lead = std::min(text.find_first_not_of(' ', b), l.end);
    if (l.lead < l.end && text[l.lead] != '#') AnalyzeLine(text, l);
    if (l.colon != npos) {
      const std::size_t column = l.key_begin - b;
      while (!open.empty() && open.back().first >= column) open.pop_back();
      l.path = open.empty() ? l.key : open.back().second + "." + l.key;
      if (l.header()) open.emplace_back(column, l.path);
    }
    lines.push_back(l);
    b = l.end + 1;
  }
  return lines;
}

bool IsNumberToken(std::string_view t) {
  if (t.empty() || !std::strchr("+-.0123456789", t[0]) ||
      t.find_first_not_of("+-.0123456789eE") != npos)
    return false;
  const std::string s(t);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

using Spans = std::vector<std::pair<std::size_t, std::size_t>>;  // [begin, end) of each

// the numbers (or the booleans) in the values, outside comments and the given free-text keys
Spans ValueTokens(const std::string& text, const std::vector<YamlLine>& lines, bool booleans,
                  const std::set<std::string>& skip_keys = {}) {
  Spans out;
  for (const YamlLine& l : lines) {
    if (!l.has_value() || skip_keys.count(l.key)) continue;
    for (std::size_t p = l.value_begin; p < l.value_end;) {
      p = std::min(text.find_first_not_of(" ,[]{}:", p), l.value_end);
      const std::size_t q = std::min(text.find_first_of(" ,[]{}:", p), l.value_end);
      const std::string_view t(text.data() + p, q - p);
      if (booleans ? (t == "true" || t == "false") : IsNumberToken(t)) out.push_back({p, q});
      p = q;
    }
  }
  return out;
}

// What cutting the text at `c` leaves: a complete document (whole lines, or a line whose value
// is complete), a broken one (inside a key, a flow collection, a quoted or plain word value, or
// a key left without its value), or a shorter number or free text (undetectable).
enum Cut { kComplete, kBroken, kPrefix };

Cut ClassifyCut(const std::string& text, const std::vector<YamlLine>& lines, std::size_t c,
                const std::set<std::string>& free_text) {
  const auto it = std::find_if(lines.begin(), lines.end(),
                               [&](const YamlLine& l) { return l.begin <= c && c <= l.end; });
  if (it == lines.end() || c <= it->lead) return kComplete;
  const YamlLine& l = *it;
  if (l.colon == npos && !l.has_value()) return kComplete;  // a comment line
  if (l.has_value() && c >= l.value_end) return kComplete;
  if (l.header()) return c > l.colon ? kComplete : kBroken;
  if (l.colon != npos && c <= l.colon) return kBroken;  // inside the key
  if (c <= l.value_begin) return kBroken;  // the key keeps no value, or "-" alone
  const char first = text[l.value_begin];
  if (first == '[' || first == '{' || first == '"' || first == '\'') return kBroken;
  if (free_text.count(l.key)) return kPrefix;
  const std::string_view value(text.data() + l.value_begin, l.value_end - l.value_begin);
  if (IsNumberToken(value)) return kPrefix;
  return kBroken;  // true/false, hermite, backflip.csv: no prefix of them is valid
}

// the bad values every number is replaced with
const std::vector<std::string> kBadNumbers = {"nan", ".nan", ".inf", "-.inf", "1e309", "1e308",
                                              "-1e308", "abc", "[1, 2]", "{a: 1}"};
const std::vector<std::string> kBadBooleans = {"2", "abc", "nan", "[1, 2]", "{a: 1}"};

// a document that must be refused, and what the message must name besides the origin
struct Case {
  std::string what, text, also;
};

// One YAML loader under test.
struct YamlSubject {
  std::string name;                 // for the messages, e.g. "umv.yaml"
  std::string text;                 // the base file
  fs::path dir;                     // where mutated files go
  std::set<std::string> free_text;  // keys whose values are free text
  std::function<void(const std::string& text, const std::string& origin)> parse;
  std::function<void(const std::string& path)> load;
  // a complete truncation that loaded: "" or what is wrong (kept: the keys whose values are
  // wholly in the kept text)
  std::function<std::string(const std::string& kept, const std::set<std::string>& kept_keys)>
      check_kept = nullptr;
  bool names_key_line = false;     // a key that is a list or a map: ": line N: " in the message
  std::vector<Case> refused = {};  // the loader's own cases, parsed
};

// Numbers, booleans, truncations, duplicate and unknown keys, keys spelt twice (nested and
// dotted), keys that are not words, whole-document shapes, the size limit.
class YamlFuzz {
 public:
  YamlFuzz(const YamlSubject& s, Tally& tally)
      : s_(s), tally_(tally), lines_(AnalyzeYaml(s.text)),
        file_{tally, s.dir / ("mutated_" + s.name), s.load} {}
  void Values() {
    const auto numbers = ValueTokens(s_.text, lines_, false, s_.free_text);
    EXPECT_GT(numbers.size(), 3u) << s_.name;
    for (const bool booleans : {false, true})
      for (const auto& [b, e] : booleans ? ValueTokens(s_.text, lines_, true) : numbers)
        for (const std::string& bad : booleans ? kBadBooleans : kBadNumbers)
          Parse(At(b) + " " + s_.text.substr(b, e - b) + " -> " + bad, Splice(s_.text, b, e, bad));
  }

  // truncations: of each kind, points spread over the file
  void Cuts() {
    std::vector<std::size_t> cuts[3];  // by Cut
    for (std::size_t c = 0; c < s_.text.size(); ++c)
      cuts[ClassifyCut(s_.text, lines_, c, s_.free_text)].push_back(c);
    const auto what = [&](std::size_t c, const char* kind) {
      return "cut at byte " + std::to_string(c) + " (" + At(c) + ", " + kind + ")";
    };
    for (std::size_t c : Spread(cuts[kBroken], 24))
      file_(what(c, "inside a key or value"), s_.text.substr(0, c));
    for (std::size_t c : Spread(cuts[kPrefix], 6))
      file_(what(c, "a shorter number: undetectable"), s_.text.substr(0, c), Expect::kEither);
    std::set<std::size_t> boundaries = {0};  // the empty file too
    for (std::size_t c : Spread(cuts[kComplete], 10)) boundaries.insert(c);
    for (std::size_t c : boundaries) KeptCut(c);
  }

  // a key twice: each key line repeated, each section repeated whole; and each nested key
  // given again dotted at the top level, after the file and before it (a duplicate for
  // common::ParseFields, an unknown key for the stunt loader: the message names it)
  void Duplicates() {
    const std::string& t = s_.text;
    for (std::size_t i = 0; i < lines_.size(); ++i) {
      const YamlLine& l = lines_[i];
      if (l.colon == npos || l.item) continue;
      std::size_t block_end = l.end;  // a section: its header and every deeper line
      for (std::size_t j = i + 1; l.header() && j < lines_.size(); ++j) {
        const YamlLine& m = lines_[j];
        if (m.lead != m.end && m.lead - m.begin <= l.lead - l.begin) break;
        block_end = m.end;
      }
      const std::string block = t.substr(l.begin, block_end - l.begin);
      file_(At(l.begin) + " " + l.path + (l.header() ? " (section)" : "") + " given twice",
            Splice(t, block_end, block_end, "\n" + block));
    }
    for (const YamlLine& l : lines_) {
      if (!l.has_value() || l.colon == npos || l.item || l.path.find('.') == npos) continue;
      const std::string dotted =
          l.path + ": " + t.substr(l.value_begin, l.value_end - l.value_begin) + "\n";
      file_(At(l.begin) + " " + l.path + " given dotted after the file too", t + dotted,
            Expect::kRefuse, l.path);
      file_(At(l.begin) + " " + l.path + " given dotted before the file too", dotted + t,
            Expect::kRefuse, l.path);
    }
  }

  // unknown keys (every loader here refuses them): a sibling of every key, a misspelt key, in
  // flow maps (with a key twice there too); keys that are not words: the first key line of each
  // section level
  void Keys() {
    const std::string& t = s_.text;
    for (std::size_t i = 0; i < lines_.size(); ++i) {
      const YamlLine& l = lines_[i];
      if (l.colon == npos) continue;
      const std::string indent(l.key_begin - l.begin, ' ');
      if (!l.item)
        file_(At(l.begin) + " unknown key beside " + l.path,
              Splice(t, l.begin, l.begin, indent + "fuzz_unknown: 1\n"));
      if (i % 2 == 0)
        file_(At(l.begin) + " misspelt key " + l.path + "x", Splice(t, l.colon, l.colon, "x"));
    }
    for (const YamlLine& l : lines_) {  // in flow maps: a key twice, an unknown key
      if (!l.has_value() || t[l.value_begin] != '{') continue;
      const std::string inner = t.substr(l.value_begin + 1, l.value_end - l.value_begin - 2);
      const std::size_t close = l.value_end - 1;
      file_(At(l.begin) + " flow map key given twice",
            Splice(t, close, close, ", " + inner.substr(0, inner.find(','))));
      file_(At(l.begin) + " unknown key in a flow map",
            Splice(t, close, close, ", fuzz_unknown: 1"));
    }
    std::set<std::size_t> columns;
    for (const YamlLine& l : lines_) {
      if (l.colon == npos || l.item || !columns.insert(l.key_begin - l.begin).second) continue;
      const std::string line = ": line " + std::to_string(LineNumber(t, l.begin)) + ": ";
      for (const std::string key : {"[1, 2]", "{a: 1}", "~", "\"\""}) {
        const bool flow = key[0] == '[' || key[0] == '{';
        file_(At(l.begin) + " key " + l.key + " -> " + key, Splice(t, l.key_begin, l.colon, key),
              Expect::kRefuse, flow && s_.names_key_line ? line : "");
      }
    }
  }

  // other document shapes, the loader's own cases and the size limit
  void Documents() {
    for (const std::string doc : {"[1, 2]\n", "abc\n", "{a: 1}\n", "- a\n- b\n", "\"\n", "[\n",
                                   "{\n", "a: b: c\n", "\t- x\n", "[1, 2]: 0.2\n", "{a: 1}: 0.2\n"})
      file_("the whole document is " + doc.substr(0, doc.size() - 1), doc);
    file_(s_.name + " written twice", s_.text + "\n" + s_.text);
    for (const Case& c : s_.refused) Parse(c.what, c.text, c.also);
    file_.Oversized(s_.name, s_.text, common::kTextFileLimit);
  }

 private:
  void Parse(const std::string& what, const std::string& text, const std::string& also = "") {
    const std::string origin = "fuzz:" + s_.name + "#" + std::to_string(++serial_);
    tally_.Check(what, Try([&] { s_.parse(text, origin); }), origin, Expect::kRefuse, also);
  }
  std::string At(std::size_t offset) const {
    return s_.name + ":" + std::to_string(LineNumber(s_.text, offset));
  }
  // a cut that keeps whole keys: refused properly, or loaded with exactly the keys kept
  void KeptCut(std::size_t c) {
    const std::string kept = s_.text.substr(0, c);
    const std::string what =
        "cut at byte " + std::to_string(c) + " (" + At(c) + ", whole keys kept)";
    if (file_(what, kept, Expect::kEither).kind != Verdict::kAccepted || !s_.check_kept) return;
    std::set<std::string> kept_keys;
    for (const YamlLine& l : lines_)
      if (l.has_value() && l.colon != npos && l.value_end <= c) kept_keys.insert(l.path);
    const std::string wrong = s_.check_kept(kept, kept_keys);
    if (!wrong.empty()) tally_.Problem(what + ": loaded, but " + wrong);
  }

  const YamlSubject& s_;
  Tally& tally_;
  const std::vector<YamlLine> lines_;
  const FileLoader file_;
  int serial_ = 0;
};

void FuzzYaml(const YamlSubject& s, Tally& tally) {
  // the base loads (else every refusal below would mean nothing)
  ASSERT_EQ(Try([&] { s.parse(s.text, "base"); }).kind, Verdict::kAccepted) << s.name;
  YamlFuzz f(s, tally);
  f.Values();
  f.Cuts();
  f.Duplicates();
  f.Keys();
  f.Documents();
}

// `text` with one replacement each ({anchor, from, to}: the first `from` after `anchor`),
// refused by `file`
void ReplacedRefused(const FileLoader& file, const std::string& label, const std::string& text,
                     const std::vector<std::vector<std::string>>& cases) {
  for (const auto& c : cases) {
    const std::string replaced = ReplaceAfter(text, c[0], c[1], c[2]);
    ASSERT_FALSE(replaced.empty()) << c[1];
    file(label + ": " + c[0] + " " + c[2], replaced);
  }
}

// ---- fields (params and training configs) --------------------------------------------------

// `cases` and keys that are lists or maps (common::ParseFields names their line): at the top
// level, in a section, and for `key` in `section` of the base file
std::vector<Case> FieldCases(const std::string& text, const std::string& section,
                             const std::string& key, std::vector<Case> cases) {
  const std::string flow = ReplaceAfter(text, section + ":", key, "[1, 2]");
  const std::string line = std::to_string(LineNumber(flow, flow.find("[1, 2]")));
  cases.insert(cases.end(),
               {{"a top-level key [1, 2]", "[1, 2]: 0.2\n", ": line 1: the key [1, 2] is a list"},
                {"a top-level key {a: 1}", "{a: 1}: 0.2\n", ": line 1: the key {a: 1} is a map"},
                {"a nested key [1, 2]", "geometry:\n  [1, 2]: 0.2\n", ": line 2: geometry: "},
                {"[1, 2] for the key " + section + "." + key, flow,
                 ": line " + line + ": " + section + ": the key [1, 2]"}});
  return cases;
}

// a configuration read through common::ParseFields (parameters, training configurations)
template <class Config>
YamlSubject FieldsSubject(const std::string& file, const fs::path& dir,
                          Config (*parse)(const std::string&, const std::string&),
                          Config (*load)(const std::string&), common::Fields (*fields)(Config&)) {
  YamlSubject s;
  s.name = fs::path(file).filename().string();
  s.text = Slurp(file);
  s.dir = dir;
  s.parse = [parse](const std::string& text, const std::string& origin) { parse(text, origin); };
  s.load = [load](const std::string& path) { load(path); };
  // every kept key has the full file's value, every other its default
  s.check_kept = [parse, fields, full = parse(s.text, "full")](
                     const std::string& kept, const std::set<std::string>& keys) -> std::string {
    Config got = parse(kept, "kept"), f = full, d{};
    const common::Fields g = fields(got), from_file = fields(f), from_defaults = fields(d);
    const auto text = [](const common::Field& field) {  // as FormatFields writes it
      const std::string t = common::FormatFields({field}, "");
      return t.substr(t.rfind('\n', t.size() - 2) + 1);
    };
    for (std::size_t i = 0; i < g.size(); ++i) {
      const bool in = keys.count(g[i].key) > 0;
      const std::string want = text(in ? from_file[i] : from_defaults[i]);
      if (text(g[i]) != want)
        return g[i].key + " is " + text(g[i]) + ", expected " + want +
               (in ? " (kept)" : " (the default)");
    }
    return "";
  };
  s.names_key_line = true;
  return s;
}

// ---- stunt files ---------------------------------------------------------------------------

std::string CheckKeptStunt(const StuntSpec& got, const StuntSpec& full,
                           const std::set<std::string>& kept) {
  if (got.name != full.name) return "the name is " + got.name;
  if (kept.count("margin") && got.margin != full.margin) return "the margin changed";
  if (!kept.count("margin") && got.margin != 0.30) return "the margin is not the default";
  if (kept.count("waypoints") && kept.count("margin")) {  // the guideline came before both
    if (got.waypoints.size() != full.waypoints.size()) return "the waypoint count changed";
    for (std::size_t i = 0; i < got.waypoints.size(); ++i)
      if ((got.waypoints[i].p - full.waypoints[i].p).norm() > 1e-12) return "a waypoint moved";
  }
  if (got.key_orientations.size() > full.key_orientations.size())
    return "key orientations appeared";
  return "";
}

// The points CSV of a copied stunt file (backflip.yaml names backflip.csv in its folder):
// every refusal names the stunt file and the CSV.
struct PointsCsv {
  struct Row {
    std::size_t begin, end;
    bool data;
  };
  PointsCsv(Tally& tally, const fs::path& dir)
      : text(Slurp("stunts/backflip.csv")), stunt((dir / "backflip.yaml").string()),
        file{tally, dir / "backflip.csv", [this](const std::string&) { LoadStunt(stunt); }, stunt} {
    Spit(stunt, Slurp("stunts/backflip.yaml"));
    for (std::size_t b = 0, e; b < text.size(); b = e + 1) {
      e = std::min(text.find('\n', b), text.size());
      rows.push_back({b, e, e > b && std::strchr("-0123456789", text[b])});
      if (rows.back().data) data.push_back(rows.back());
    }
  }
  Verdict operator()(const std::string& what, const std::string& csv,
                     Expect expect = Expect::kRefuse) const {
    return file("backflip.csv " + what, csv, expect, "backflip.csv");
  }
  std::string Line(const Row& r) const {
    return "line " + std::to_string(LineNumber(text, r.begin));
  }

  const std::string text, stunt;
  const FileLoader file;
  std::vector<Row> rows, data;
};

// cells replaced (the first, second and last point and four between, each column once), lines
// twice, the header missing or wider, a wider or narrower row, the size limit
void FuzzCsvContent(const PointsCsv& csv) {
  const std::string& t = csv.text;
  for (std::size_t k = 0; k < 7; ++k) {
    const PointsCsv::Row& r = csv.data[k < 2 ? k : k * (csv.data.size() - 1) / 6];
    std::size_t a = r.begin;
    for (std::size_t c = 0; c < k % 3; ++c) a = t.find(',', a) + 1;
    for (const std::string bad : {"nan", "inf", "-inf", ".inf", "-.inf", "1e309", "1e308",
                                  "-1e308", "abc", "[1, 2]", "{a: 1}", ""})
      csv(csv.Line(r) + " column " + std::to_string(k % 3) + " -> \"" + bad + "\"",
          Splice(t, a, std::min(t.find(',', a), r.end), bad));
  }
  const PointsCsv::Row& header = csv.rows[0];
  csv("header twice", Splice(t, header.end, header.end, "\nx,y,z"));
  csv("header missing", t.substr(header.end + 1));
  csv("header x,y,z,w", Splice(t, header.begin, header.end, "x,y,z,w"));
  csv("header x,z,y", Splice(t, header.begin, header.end, "x,z,y"));
  for (std::size_t k : {std::size_t{0}, std::size_t{1}, csv.data.size() / 2, csv.data.size() - 1}) {
    const PointsCsv::Row& r = csv.data[k];
    const std::string row = t.substr(r.begin, r.end - r.begin);
    csv(csv.Line(r) + " twice", Splice(t, r.end, r.end, "\n" + row));
    csv(csv.Line(r) + " with a fourth cell", Splice(t, r.end, r.end, ",0"));
    csv(csv.Line(r) + " with two cells", Splice(t, t.rfind(',', r.end), r.end, ""));
  }
  csv("a second copy appended", t + t);
  csv("empty", "");
  csv.file.Oversized("backflip.csv", t, common::kDataFileLimit);
}

// truncations: inside the header, before a line's third cell or just after a comma (refused),
// inside the third cell (a shorter number), at line ends (fewer points: loads with exactly the
// points kept, or is refused for too few)
void FuzzCsvCuts(const PointsCsv& csv) {
  const std::string& t = csv.text;
  std::vector<std::size_t> must, either, whole;
  for (const PointsCsv::Row& r : csv.rows) {
    whole.push_back(r.begin);
    for (std::size_t c = r.begin + 1; c < r.end; ++c) {
      const auto commas = std::count(&t[r.begin], &t[c], ',');
      if (r.data)
        (commas < 2 || t[c - 1] == ',' ? must : either).push_back(c);
      else if (t[r.begin] != '#')
        must.push_back(c);
    }
  }
  const auto at = [](std::size_t c) { return "cut at byte " + std::to_string(c); };
  for (std::size_t c : Spread(must, 20)) csv(at(c), t.substr(0, c));
  for (std::size_t c : Spread(either, 5))
    csv(at(c) + " (a shorter number: undetectable)", t.substr(0, c), Expect::kEither);
  for (std::size_t c : Spread(whole, 8)) {
    if (csv(at(c) + " (a line start)", t.substr(0, c), Expect::kEither).kind != Verdict::kAccepted)
      continue;
    const auto points = std::count_if(csv.data.begin(), csv.data.end(),
                                      [&](const PointsCsv::Row& r) { return r.end <= c; });
    const auto got = static_cast<long>(LoadStunt(csv.stunt).dense.points.size());
    if (got != points)
      csv.file.tally.Problem("backflip.csv " + at(c) + ": loaded " + std::to_string(got) +
                             " points, the file kept " + std::to_string(points));
  }
  Spit(csv.file.path, t);  // the original loads again, as before
  EXPECT_EQ(LoadStunt(csv.stunt).waypoints.size(),
            LoadStunt("stunts/backflip.yaml").waypoints.size());
}

TEST(FuzzTest, StuntFiles) {
  Tally tally("stunt");
  const fs::path dir = FuzzDir("stunt");
  Spit(dir / "backflip.csv", Slurp("stunts/backflip.csv"));
  for (const std::string name : {"minihop.yaml", "backflip.yaml"}) {
    YamlSubject s{name, Slurp("stunts/" + name), dir, {"name", "description"},
                  [&](const std::string& text, const std::string& origin) {
                    ParseStunt(text, origin, dir.string());
                  },
                  [](const std::string& path) { LoadStunt(path); }};
    ASSERT_FALSE(s.text.empty()) << name;
    const StuntSpec full = ParseStunt(s.text, "full", dir.string());
    s.check_kept = [&, full](const std::string& kept, const std::set<std::string>& keys) {
      return CheckKeptStunt(ParseStunt(kept, "kept", dir.string()), full, keys);
    };
    FuzzYaml(s, tally);
  }
  const PointsCsv csv(tally, dir);
  ASSERT_GT(csv.data.size(), 10u);
  FuzzCsvContent(csv);
  FuzzCsvCuts(csv);
  tally.Finish();
  fs::remove_all(dir);
}

// ---- UMV parameter files -------------------------------------------------------------------

TEST(FuzzTest, ParamFiles) {
  Tally tally("params");
  const fs::path dir = FuzzDir("params");
  YamlSubject s = FieldsSubject("umv_model/params/umv.yaml", dir, &umv::ParseParams,
                                &umv::LoadParams, &umv::ParamFields);
  ASSERT_FALSE(s.text.empty());
  s.refused = FieldCases(
      s.text, "geometry", "wheel_radius",
      {{"geometry.wheel_radius given nested and dotted", s.text + "geometry.wheel_radius: 0.3\n",
        "given as geometry: wheel_radius (line 4) and as geometry.wheel_radius (line " +
            std::to_string(LineNumber(s.text, s.text.size())) + ")"},
       {"mass.frame given dotted, then nested", "mass.frame: 4\nmass:\n  frame: 5\n",
        "mass.frame: duplicate key, given as mass.frame (line 1) and as mass: frame (line 3)"}});
  FuzzYaml(s, tally);
  // relations between fields (documented in ValidateParams): each broken on its own
  ReplacedRefused(FileLoader{tally, dir / "relation.yaml", s.load}, "relation broken", s.text,
                  {{"upper_body:", "lower_limit: 0 ", "lower_limit: 2.6 "},
                   {"upper_body:", "nominal: 1 ", "nominal: 2.6 "},
                   {"fork:", "upper_limit: 0.7 ", "upper_limit: -0.7 "},
                   {"geometry:", "tyre_tube_radius: 0.025 ", "tyre_tube_radius: 0.2 "},
                   {"geometry:", "head_height: 0.55 ", "head_height: 0.15 "}});
  tally.Finish();
  fs::remove_all(dir);
}

// ---- training configurations ---------------------------------------------------------------

// a file on a base (configs/*.yaml say base: train.yaml): its own errors name it
void FuzzDerivedConfigs(Tally& tally, const fs::path& dir, const std::string& base) {
  Spit(dir / "train.yaml", base);
  const FileLoader derived{tally, dir / "derived.yaml",
                           [](const std::string& path) { LoadTrainConfig(path); }};
  const std::vector<std::pair<std::string, std::string>> cases = {  // after "base: "
      {"nan", "train.yaml\nppo:\n  gamma: nan\n"},
      {".inf", "train.yaml\nppo:\n  gamma: .inf\n"},
      {"1e308", "train.yaml\nrunner:\n  num_envs: 1e308\n"},
      {"a list", "train.yaml\nppo:\n  gamma: [1, 2]\n"},
      {"a key twice", "train.yaml\nppo:\n  gamma: 0.9\n  gamma: 0.9\n"},
      {"a section twice", "train.yaml\nppo:\n  gamma: 0.9\nppo:\n  lambda: 0.9\n"},
      {"a key given nested and dotted", "train.yaml\nppo:\n  gamma: 0.9\nppo.gamma: 0.5\n"},
      {"a key [1, 2]", "train.yaml\n[1, 2]: 0\n"},
      {"a key {a: 1}", "train.yaml\nppo:\n  {a: 1}: 0\n"},
      {"base twice", "train.yaml\nbase: train.yaml\n"},
      {"an unknown key", "train.yaml\nppo:\n  gammma: 0.9\n"},
      {"cut inside a key", "train.yaml\nppo:\n  gam"},
      {"cut after a key", "train.yaml\nppo:\n  gamma:"},
      {"base a list", "[train.yaml]\n"},
      {"base a map", "{a: 1}\n"},
      {"base empty", "\"\"\n"},
      {"base itself", "derived.yaml\n"}};
  for (const auto& [what, text] : cases) derived("derived config: " + what, "base: " + text);
  FileLoader missing = derived;
  missing.origin = (dir / "nothere.yaml").string();
  missing("derived config: a missing base", "base: nothere.yaml\n");
}

TEST(FuzzTest, TrainConfigs) {
  Tally tally("train_config");
  const fs::path dir = FuzzDir("train");
  YamlSubject s = FieldsSubject("configs/train.yaml", dir, &ParseTrainConfig, &LoadTrainConfig,
                                &TrainFields);
  ASSERT_FALSE(s.text.empty());
  s.refused = FieldCases(s.text, "ppo", "gamma",
                         {{"ppo.gamma given nested and dotted", s.text + "ppo.gamma: 0.5\n",
                           "ppo.gamma: duplicate key, given as ppo: gamma (line " +
                               std::to_string(LineNumber(s.text, s.text.find("  gamma:"))) + ")"}});
  FuzzYaml(s, tally);
  // string values out of their sets, relations (min above max, init above max std)
  ReplacedRefused(FileLoader{tally, dir / "values.yaml", s.load}, "value", s.text,
                  {{"task:", "method: \"lineride\"", "method: \"linerides\""},
                   {"task:", "method: \"lineride\"", "method: 1"},
                   {"randomization:", "action_delay_unit: \"policy\"", "action_delay_unit: \"\""},
                   {"ppo:", "schedule: \"adaptive\"", "schedule: \"adaptiv\""},
                   {"ppo:", "schedule: \"adaptive\"", "schedule: [adaptive]"},
                   {"switch_s:", "min: 3 ", "min: 9 "},
                   {"approach_speed:", "max: 1.5 ", "max: 0.5 "},
                   {"ppo:", "init_noise_std: 1 ", "init_noise_std: 1.5 "},
                   {"ppo:", "min_noise_std: 0 ", "min_noise_std: 1.5 "}});
  FuzzDerivedConfigs(tally, dir, s.text);
  tally.Finish();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rl
