#pragma once
// Reading TOML through a schema: each table's keys are checked first (a misspelt key is
// reported as such, with a suggestion, rather than as a missing one), then each value is
// read with its type and range. Errors carry the position of the offending key or value,
// its dotted path ("material[1].density") and what would be valid. Arrays of tables are
// indexed from 0 in paths. The scene and packing readers use it; not part of the library's
// interface.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "cdem/common.h"
#include "cdem/io/did_you_mean.h"

namespace cdem::io::schema {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Messages

/// Throws InputError at a position of the document being parsed.
class Reporter {
 public:
  explicit Reporter(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const toml::source_region& where, const std::string& message) const {
    throw InputError(source_, static_cast<int>(where.begin.line),
                     static_cast<int>(where.begin.column), message);
  }
  /// For problems of the scene as a whole (no single place to point at).
  [[noreturn]] void failScene(const std::string& message) const {
    throw InputError(source_, 0, 0, message);
  }

 private:
  std::string source_;
};

const char* describeType(toml::node_type t);
std::string join(const std::vector<std::string>& items);
/// A key as it would be written in the file: bare if possible, quoted otherwise.
std::string displayKey(std::string_view key);
std::string joinPath(const std::string& parent, std::string_view key);
std::string indexPath(const std::string& parent, std::size_t i);
bool before(const toml::source_region& a, const toml::source_region& b);

// ---------------------------------------------------------------------------------------
// Values

/// An interval of allowed values; each end open or closed, infinite ends are omitted.
struct Range {
  double lo = -kInf, hi = kInf;
  bool loClosed = true, hiClosed = true;

  bool contains(double x) const {
    const bool aboveLo = loClosed ? x >= lo : x > lo;
    const bool belowHi = hiClosed ? x <= hi : x < hi;
    return aboveLo && belowHi;
  }
  std::string text() const {
    const bool hasLo = lo > -kInf, hasHi = hi < kInf;
    if (hasLo && hasHi)
      return fmt::format("in {}{}, {}{}", loClosed ? '[' : '(', lo, hi, hiClosed ? ']' : ')');
    if (hasLo) return fmt::format("{} {}", loClosed ? ">=" : ">", lo);
    if (hasHi) return fmt::format("{} {}", hiClosed ? "<=" : "<", hi);
    return "a finite number";
  }
};

inline Range anyFinite() { return {}; }
inline Range positive() { return {0.0, kInf, false, true}; }
inline Range nonNegative() { return {0.0, kInf, true, true}; }
inline Range closed(double lo, double hi) { return {lo, hi, true, true}; }
inline Range leftOpen(double lo, double hi) { return {lo, hi, false, true}; }

double readNumber(const Reporter& rep, const toml::node& node, const std::string& path, const Range& range);
std::int64_t readInteger(const Reporter& rep, const toml::node& node, const std::string& path, std::int64_t lo,
                         std::int64_t hi);
std::string readString(const Reporter& rep, const toml::node& node, const std::string& path);
bool readBool(const Reporter& rep, const toml::node& node, const std::string& path);
Vec3 readVec3(const Reporter& rep, const toml::node& node, const std::string& path, const Range& component);
/// The node as an array of exactly `size` elements; otherwise fails with
/// "PATH: expected WHAT, got ..." (the type, or the array's length).
const toml::array& readArray(const Reporter& rep, const toml::node& node, const std::string& path,
                             std::size_t size, const std::string& what);

/// One table of the document with its schema: the keys it may hold.
class TableReader {
 public:
  /// `path`: dotted path of the table ("" for the root); `written`: how the table is
  /// written in a file, for messages ("[simulation]", "[[material]]").
  TableReader(const Reporter& rep, const toml::table& table, std::string path,
              std::vector<std::string> keys, std::string written)
      : rep_(rep), table_(table), path_(std::move(path)), keys_(std::move(keys)),
        written_(std::move(written)) {
    checkKeys();
  }

  const Reporter& reporter() const { return rep_; }
  const toml::table& table() const { return table_; }
  const std::string& path() const { return path_; }
  std::string path(std::string_view key) const { return joinPath(path_, key); }
  const toml::node* get(std::string_view key) const { return table_.get(key); }
  bool has(std::string_view key) const { return get(key) != nullptr; }

  /// The key itself (for errors about the key rather than its value).
  const toml::source_region& keySource(std::string_view key) const {
    const auto it = table_.find(key);
    return it != table_.end() ? it->first.source() : table_.source();
  }

  [[noreturn]] void missing(std::string_view key, const std::string& extra = "") const {
    const std::string where = path_.empty() ? std::string("the scene") : path_;
    rep_.fail(table_.source(), fmt::format("{}: missing required key '{}' in {}{}", where, key,
                                           written_, extra));
  }
  const toml::node& required(std::string_view key) const {
    const toml::node* n = get(key);
    if (!n) missing(key);
    return *n;
  }

  /// Rejects keys of the schema that this particular table may not use (e.g. a sphere's
  /// `rounding`); `why` says which variant the table is.
  void restrictTo(const std::vector<std::string>& allowed, const std::string& why) const {
    for (const auto& [key, node] : table_) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end())
        rep_.fail(key.source(), fmt::format("{}: not used by {}; its keys are: {}",
                                            path(key.str()), why, join(allowed)));
    }
  }

  double number(std::string_view key, double fallback, const Range& range) const {
    const toml::node* n = get(key);
    return n ? readNumber(rep_, *n, path(key), range) : fallback;
  }
  double requiredNumber(std::string_view key, const Range& range) const {
    return readNumber(rep_, required(key), path(key), range);
  }
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi) const {
    const toml::node* n = get(key);
    return n ? readInteger(rep_, *n, path(key), lo, hi) : fallback;
  }
  std::string string(std::string_view key, const std::string& fallback) const {
    const toml::node* n = get(key);
    return n ? readString(rep_, *n, path(key)) : fallback;
  }
  std::string requiredString(std::string_view key) const {
    return readString(rep_, required(key), path(key));
  }
  bool boolean(std::string_view key, bool fallback) const {
    const toml::node* n = get(key);
    return n ? readBool(rep_, *n, path(key)) : fallback;
  }
  Vec3 vec3(std::string_view key, const Vec3& fallback, const Range& component) const {
    const toml::node* n = get(key);
    return n ? readVec3(rep_, *n, path(key), component) : fallback;
  }

  /// A sub-table written as [name] (or inline, or with dotted keys); nullptr if absent.
  const toml::table* subTable(std::string_view key) const {
    const toml::node* n = get(key);
    if (!n) return nullptr;
    if (const auto* t = n->as_table()) return t;
    const std::string hint =
        n->is_array_of_tables() ? fmt::format(" (write [{0}], not [[{0}]])", key) : "";
    rep_.fail(n->source(), fmt::format("{}: expected a table, got {}{}", path(key),
                                       describeType(n->type()), hint));
  }

  /// An array of tables written as [[name]]; empty if absent.
  std::vector<const toml::table*> tableArray(std::string_view key) const {
    std::vector<const toml::table*> out;
    const toml::node* n = get(key);
    if (!n) return out;
    const auto* a = n->as_array();
    if (!a) {
      const std::string hint =
          n->is_table() ? fmt::format(" (write [[{0}]], not [{0}])", key) : "";
      rep_.fail(n->source(), fmt::format("{}: expected an array of tables, got {}{}", path(key),
                                         describeType(n->type()), hint));
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      const auto* t = (*a)[i].as_table();
      if (!t)
        rep_.fail((*a)[i].source(), fmt::format("{}: expected a table, got {}",
                                                indexPath(path(key), i),
                                                describeType((*a)[i].type())));
      out.push_back(t);
    }
    return out;
  }

 private:
  /// Reports the first unknown key in file order, with the closest valid one.
  void checkKeys() const {
    const toml::key* first = nullptr;
    for (const auto& [key, node] : table_) {
      if (std::find(keys_.begin(), keys_.end(), key.str()) != keys_.end()) continue;
      if (!first || before(key.source(), first->source())) first = &key;
    }
    if (!first) return;
    rep_.fail(first->source(), fmt::format("{}: unknown key in {}{} (valid keys: {})",
                                           path(first->str()), written_,
                                           didYouMean(first->str(), keys_), join(keys_)));
  }

  const Reporter& rep_;
  const toml::table& table_;
  std::string path_;
  std::vector<std::string> keys_;
  std::string written_;
};

}  // namespace cdem::io::schema
