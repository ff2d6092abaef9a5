#include "cdem/io/toml_schema.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

namespace cdem::io::schema {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// Optimal string alignment distance, ignoring case: insertions, deletions, substitutions
/// and swaps of two adjacent letters each cost 1, so "desnity" is one edit from "density".
std::size_t editDistance(std::string_view aIn, std::string_view bIn) {
  const std::string a = lower(aIn), b = lower(bIn);
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

}  // namespace

const char* describeType(toml::node_type t) {
  switch (t) {
    case toml::node_type::none: return "nothing";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
  }
  return "an unknown type";
}

/// "; did you mean 'x'?" for the closest candidate, or "" when none is close. "Close"
/// grows with the length of the words (about one edit per three letters, at most three)
/// and never means replacing a whole word, so that short words do not match everything.
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates) {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  const std::string* bestName = nullptr;
  for (const std::string& c : candidates) {
    const std::size_t longer = std::max(word.size(), c.size());
    const std::size_t shorter = std::min(word.size(), c.size());
    const std::size_t limit = std::max<std::size_t>(1, std::min<std::size_t>(3, (longer + 2) / 3));
    const std::size_t dist = editDistance(word, c);
    if (dist <= limit && dist < shorter && dist < best) {
      best = dist;
      bestName = &c;
    }
  }
  return bestName ? fmt::format("; did you mean '{}'?", *bestName) : std::string();
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s.empty() ? std::string("(none)") : s;
}

/// A key as it would be written in the file: bare if possible, quoted otherwise.
std::string displayKey(std::string_view key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  return bare ? std::string(key) : fmt::format("\"{}\"", key);
}

std::string joinPath(const std::string& parent, std::string_view key) {
  return parent.empty() ? displayKey(key) : parent + "." + displayKey(key);
}

std::string indexPath(const std::string& parent, std::size_t i) {
  return fmt::format("{}[{}]", parent, i);
}

bool before(const toml::source_region& a, const toml::source_region& b) {
  return std::make_pair(a.begin.line, a.begin.column) <
         std::make_pair(b.begin.line, b.begin.column);
}

double readNumber(const Reporter& rep, const toml::node& node, const std::string& path,
                  const Range& range) {
  double x = 0.0;
  if (const auto* i = node.as_integer()) {
    x = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    x = f->get();
    if (!std::isfinite(x))
      rep.fail(node.source(), fmt::format("{}: must be a finite number (got {}); "
                                          "nan and inf are not accepted", path, x));
  } else {
    rep.fail(node.source(), fmt::format("{}: expected a number, got {}", path,
                                        describeType(node.type())));
  }
  if (!range.contains(x))
    rep.fail(node.source(), fmt::format("{}: must be {} (got {})", path, range.text(), x));
  return x;
}

std::int64_t readInteger(const Reporter& rep, const toml::node& node, const std::string& path,
                         std::int64_t lo, std::int64_t hi) {
  const auto* i = node.as_integer();
  if (!i) {
    const std::string hint = node.is_floating_point()
                                 ? " (write whole numbers without a decimal point or exponent)"
                                 : "";
    rep.fail(node.source(), fmt::format("{}: expected an integer, got {}{}", path,
                                        describeType(node.type()), hint));
  }
  const std::int64_t v = i->get();
  if (v < lo || v > hi)
    rep.fail(node.source(), fmt::format("{}: must be an integer in [{}, {}] (got {})", path, lo,
                                        hi, v));
  return v;
}

std::string readString(const Reporter& rep, const toml::node& node, const std::string& path) {
  const auto* s = node.as_string();
  if (!s)
    rep.fail(node.source(), fmt::format("{}: expected a string, got {}", path,
                                        describeType(node.type())));
  if (s->get().empty())
    rep.fail(node.source(), fmt::format("{}: must not be empty", path));
  return s->get();
}

bool readBool(const Reporter& rep, const toml::node& node, const std::string& path) {
  const auto* b = node.as_boolean();
  if (!b)
    rep.fail(node.source(), fmt::format("{}: expected a boolean (true or false), got {}", path,
                                        describeType(node.type())));
  return b->get();
}

const toml::array& readArray(const Reporter& rep, const toml::node& node, const std::string& path,
                             std::size_t size, const std::string& what) {
  const auto* a = node.as_array();
  if (!a || a->size() != size)
    rep.fail(node.source(), fmt::format("{}: expected {}, got {}", path, what,
                                        a ? fmt::format("an array of {} elements", a->size())
                                          : std::string(describeType(node.type()))));
  return *a;
}

Vec3 readVec3(const Reporter& rep, const toml::node& node, const std::string& path,
              const Range& component) {
  const toml::array& a = readArray(rep, node, path, 3, "an array of 3 numbers [x, y, z]");
  Vec3 v;
  for (std::size_t k = 0; k < 3; ++k)
    v[static_cast<Eigen::Index>(k)] = readNumber(rep, a[k], indexPath(path, k), component);
  return v;
}

// ---------------------------------------------------------------------------------------
// Tables

}  // namespace cdem::io::schema
