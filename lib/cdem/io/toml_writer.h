#pragma once
// TOML out, for the files cdem writes from a scene it has read (packings, a study's
// scenes): keys in the order of the file they came from, numbers in their shortest exact
// form. toml++'s own printer sorts the keys and writes 0.005 as 0.0050000000000000001.
#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

namespace cdem::io {

/// x as TOML reads it back exactly: the shortest round-trip form, with ".0" on an integral
/// value so that it stays a float.
std::string tomlNumber(double x);

/// A key, bare when TOML allows it, else quoted.
std::string tomlKey(const std::string& key);

/// A value as inline TOML (tables as { k = v }, in file order).
std::string tomlInline(const toml::node& value);

/// The table's entries in the order of the file they were read from; entries put in
/// afterwards go last, in the table's own order.
std::vector<std::pair<std::string, const toml::node*>> inFileOrder(const toml::table& t);

/// Appends table `t`, whose dotted path is `path` ("" for the root): its plain keys, then
/// its tables as [path.key] and its arrays of tables as [[path.key]]. At the root every
/// table and array of tables gets a header, so that more tables can be appended after it;
/// below, those written inline in the source stay inline.
void appendToml(std::string& out, const toml::table& t, const std::string& path = "");

}  // namespace cdem::io
