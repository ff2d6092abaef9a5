#include "cdem/io/toml_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <tuple>

#include "cdem/common.h"
#include "cdem/io/quoted.h"

namespace cdem::io {

std::string tomlNumber(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string tomlKey(const std::string& key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  return bare ? key : quoted(key);
}

std::vector<std::pair<std::string, const toml::node*>> inFileOrder(const toml::table& t) {
  std::vector<std::tuple<std::uint32_t, std::uint32_t, std::string, const toml::node*>> keys;
  for (const auto& [k, v] : t) {
    const auto& b = k.source().begin;
    keys.emplace_back(b.line ? b.line : ~0u, b.column, std::string(k.str()), &v);
  }
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a)) < std::tie(std::get<0>(b), std::get<1>(b));
  });
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (auto& k : keys) out.emplace_back(std::get<2>(k), std::get<3>(k));
  return out;
}

std::string tomlInline(const toml::node& n) {
  if (const auto* s = n.as_string()) return quoted(s->get());
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = n.as_floating_point()) return tomlNumber(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + tomlInline((*a)[i]);
    return out + "]";
  }
  if (const auto* t = n.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [k, v] : inFileOrder(*t)) {
      out += fmt::format("{} {} = {}", first ? "" : ",", tomlKey(k), tomlInline(*v));
      first = false;
    }
    return out + (first ? "}" : " }");
  }
  // Dates and times have no meaning in a scene; the scene reader refuses them.
  throw Error("TOML out: a value of an unexpected type (date or time)");
}

namespace {

bool isSection(const toml::node& n, bool root) {
  return n.is_table() && (root || !n.as_table()->is_inline());
}
bool isSectionArray(const toml::node& n, bool root) {
  const auto* a = n.as_array();
  return a && !a->empty() && a->is_array_of_tables() &&
         (root || std::any_of(a->begin(), a->end(), [](const toml::node& e) { return isSection(e, false); }));
}

}  // namespace

void appendToml(std::string& out, const toml::table& t, const std::string& path) {
  const bool root = path.empty();
  const auto entries = inFileOrder(t);
  for (const auto& [k, v] : entries)
    if (!isSection(*v, root) && !isSectionArray(*v, root)) out += fmt::format("{} = {}\n", tomlKey(k), tomlInline(*v));
  for (const auto& [k, v] : entries) {
    const std::string sub = (root ? "" : path + ".") + tomlKey(k);
    if (isSection(*v, root)) {
      out += fmt::format("\n[{}]\n", sub);
      appendToml(out, *v->as_table(), sub);
    } else if (isSectionArray(*v, root)) {
      for (const toml::node& e : *v->as_array()) {
        out += fmt::format("\n[[{}]]\n", sub);
        appendToml(out, *e.as_table(), sub);
      }
    }
  }
}

}  // namespace cdem::io
