#include "cdem/io/toml_schema.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

namespace cdem::io::schema {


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
