#include "sweep_command.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "cdem/io/atomic_file.h"
#include "cdem/io/quoted.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/toml_schema.h"
#include "cdem/io/toml_writer.h"
#include "cdem/world/world.h"
#include "packing_output.h"

extern char** environ;

namespace cdem::app {

namespace {

namespace fs = std::filesystem;
namespace schema = io::schema;

volatile std::sig_atomic_t g_stopSignal = 0;
extern "C" void onSweepStop(int sig) { g_stopSignal = sig; }

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------
// JSON in: the reports and analyses cdem writes, flattened to "a.b[1]" -> value.

struct JsonValue {
  bool isNumber = false;
  bool isNull = false;
  double number = 0;
  std::string text;  // strings, and booleans as "true"/"false"
};

class JsonFlattener {
 public:
  explicit JsonFlattener(const std::string& text) : s_(text) {}
  /// False if the text is not JSON (a file cut short, say).
  bool run(std::vector<std::pair<std::string, JsonValue>>& out) {
    out_ = &out;
    try {
      value("");
      skip();
      return i_ == s_.size();
    } catch (const std::exception&) {
      return false;
    }
  }

 private:
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  char peek() {
    skip();
    if (i_ >= s_.size()) throw std::runtime_error("end");
    return s_[i_];
  }
  void expect(char c) {
    if (peek() != c) throw std::runtime_error("syntax");
    ++i_;
  }
  std::string string() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) {
        const char c = s_[++i_];
        if (c == 'u' && i_ + 4 < s_.size()) {
          out += static_cast<char>(std::stoi(s_.substr(i_ + 1, 4), nullptr, 16));
          i_ += 4;
        } else {
          out += c == 'n' ? '\n' : c == 't' ? '\t' : c;
        }
      } else {
        out += s_[i_];
      }
      ++i_;
    }
    expect('"');
    return out;
  }
  void value(const std::string& path) {
    const char c = peek();
    if (c == '{') {
      ++i_;
      if (peek() == '}') { ++i_; return; }
      for (;;) {
        const std::string key = string();
        expect(':');
        value(path.empty() ? key : path + "." + key);
        if (peek() == ',') { ++i_; continue; }
        expect('}');
        return;
      }
    }
    if (c == '[') {
      ++i_;
      if (peek() == ']') { ++i_; return; }
      for (std::size_t k = 0;; ++k) {
        value(fmt::format("{}[{}]", path, k));
        if (peek() == ',') { ++i_; continue; }
        expect(']');
        return;
      }
    }
    JsonValue v;
    if (c == '"') {
      v.text = string();
    } else if (s_.compare(i_, 4, "null") == 0) {
      v.isNull = true;
      i_ += 4;
    } else if (s_.compare(i_, 4, "true") == 0 || s_.compare(i_, 5, "false") == 0) {
      v.text = s_[i_] == 't' ? "true" : "false";
      i_ += v.text.size();
    } else {
      std::size_t used = 0;
      v.number = std::stod(s_.substr(i_, 40), &used);
      v.isNumber = true;
      i_ += used;
    }
    out_->emplace_back(path, v);
  }

  const std::string& s_;
  std::size_t i_ = 0;
  std::vector<std::pair<std::string, JsonValue>>* out_ = nullptr;
};

std::vector<std::pair<std::string, JsonValue>> readJson(const std::string& path) {
  std::vector<std::pair<std::string, JsonValue>> out;
  std::error_code ec;
  if (!fs::exists(path, ec)) return out;
  if (!JsonFlattener(readText(path)).run(out)) out.clear();
  return out;
}

const JsonValue* jsonGet(const std::vector<std::pair<std::string, JsonValue>>& j, const std::string& key) {
  for (const auto& [k, v] : j)
    if (k == key) return &v;
  return nullptr;
}

// ---------------------------------------------------------------------------------------
// The study

struct Axis {
  std::string name;                  // column and case-name key
  std::vector<std::string> keys;     // key paths into the scene, changed together
  std::vector<toml::array> values;   // per key, one value per step
  std::vector<std::string> labels;   // per step: the case name's and the charts' value
  bool seed = false;
  std::size_t size() const { return labels.size(); }
};

struct RunSettings {
  double endTime = 0;  // s; 0: the scene's
  int threads = 1;
  std::int64_t checkpointEvery = 0;
  std::int64_t samples = 0;  // 0: cdem analyze's default
  double bottom = -1, wall = -1, top = -1;  // diameters; < 0: the default
  std::int64_t analysisSeed = -1;
  bool plots = false;  // each case's own profile plots
};

struct Study {
  std::string path, name, basePath, outDir;
  toml::table base;
  std::vector<Axis> axes;  // the seed, if any, last
  RunSettings run;
};

struct Case {
  std::string name;
  std::vector<std::size_t> step;  // per axis
  std::string sceneText;
};


std::string valueLabel(const toml::node& n) {
  if (const auto* s = n.as_string()) return s->get();
  if (n.is_table() || n.is_array()) return "";
  return io::tomlInline(n);
}

// Letters, digits and ._+- stay: a case's name is a folder's name, typed in a shell.
std::string fileSafe(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-') ? c : '_';
  return out;
}

class StudyReader {
 public:
  explicit StudyReader(std::string path) : path_(std::move(path)), rep_(path_) {}

  Study read() {
    Study s;
    s.path = path_;
    std::error_code ec;
    if (!fs::is_regular_file(path_, ec)) throw InputError(path_, 0, 0, "no such study file");
    toml::table root;
    try {
      root = toml::parse(readText(path_), path_);
    } catch (const toml::parse_error& e) {
      rep_.fail(e.source(), std::string(e.description()));
    }
    const schema::TableReader r(rep_, root, "", {"base", "name", "directory", "parameters", "seeds", "run"},
                                "the study");
    const fs::path base = fs::path(path_).parent_path() / r.requiredString("base");
    s.basePath = base.lexically_normal().string();
    if (!fs::is_regular_file(s.basePath, ec))
      rep_.fail(r.required("base").source(),
                fmt::format("base: the scene '{}' (relative to the study's folder) is not there", s.basePath));
    s.name = r.string("name", fs::path(path_).stem().string());
    if (s.name.empty() || fileSafe(s.name) != s.name)
      rep_.fail(r.get("name")->source(), fmt::format("name: '{}' must be letters, digits and . _ + - only "
                                                     "(it names the cases' folders)", s.name));
    s.outDir = r.string("directory", (fs::path("out") / "sweeps" / s.name).string());
    try {
      s.base = toml::parse(readText(s.basePath), s.basePath);
    } catch (const toml::parse_error& e) {
      throw InputError(s.basePath, static_cast<int>(e.source().begin.line),
                       static_cast<int>(e.source().begin.column), std::string(e.description()));
    }
    base_ = &s.base;
    basePath_ = s.basePath;

    const toml::table* params = r.subTable("parameters");
    if (!params || params->empty())
      rep_.fail(params ? params->source() : root.source(),
                "the study varies nothing: give [parameters] with at least one key path and its values, "
                "e.g. \"interaction[0].friction\" = [0.1, 0.3]");
    for (const auto& [key, node] : io::inFileOrder(*params)) {
      const auto it = params->find(key);
      if (node->is_table() && !node->as_table()->contains("from"))
        s.axes.push_back(group(key, *node->as_table(), "parameters." + schema::displayKey(key)));
      else
        s.axes.push_back(single(it->first, *node, "parameters"));
    }
    if (const toml::table* seeds = r.subTable("seeds")) {
      if (seeds->empty()) rep_.fail(seeds->source(), "[seeds] is empty: give the seed's key path and its values, "
                                                     "e.g. \"insertion[0].seed\" = [1, 2, 3]");
      Axis a = group("seed", *seeds, "seeds");
      a.seed = true;
      s.axes.push_back(std::move(a));
    }
    std::set<std::string> names, keys;
    for (const Axis& a : s.axes) {
      if (!names.insert(a.name).second)
        rep_.fail(params->source(), fmt::format("two parameters are named '{}': name a group of keys that change "
                                                "together as [parameters.NAME]", a.name));
      for (const std::string& k : a.keys)
        if (!keys.insert(k).second)
          rep_.fail(params->source(), fmt::format("the key path \"{}\" is varied twice", k));
    }
    if (const toml::table* run = r.subTable("run")) readRun(*run, s.run);
    return s;
  }

 private:
  // "interaction[0].friction" = [...] or { from, to, steps | step }.
  Axis single(const toml::key& key, const toml::node& node, const std::string& where) {
    Axis a;
    a.keys.push_back(std::string(key.str()));
    a.values.push_back(valuesOf(node, fmt::format("{}: \"{}\"", where, key.str())));
    resolve(a.keys[0], key.source(), where);
    const auto dot = a.keys[0].find_last_of('.');
    a.name = a.keys[0].substr(dot == std::string::npos ? 0 : dot + 1);
    a.name = a.name.substr(0, a.name.find('['));
    labelsOf(a, nullptr, node.source(), where);
    return a;
  }

  // [parameters.NAME]: key paths whose lists go step by step together, and `labels`.
  Axis group(const std::string& name, const toml::table& t, const std::string& where) {
    Axis a;
    a.name = name;
    if (fileSafe(name) != name)
      rep_.fail(t.source(), fmt::format("{}: the name '{}' must be letters, digits and . _ + - only", where, name));
    const toml::node* labels = nullptr;
    for (const auto& [k, v] : io::inFileOrder(t)) {
      if (k == "labels") {
        labels = v;
        continue;
      }
      const auto it = t.find(k);
      a.keys.push_back(k);
      a.values.push_back(valuesOf(*v, fmt::format("{}: \"{}\"", where, k)));
      resolve(k, it->first.source(), where);
      if (a.values.back().size() != a.values.front().size())
        rep_.fail(v->source(), fmt::format("{}: \"{}\" has {} values and \"{}\" {}: the keys of a group change "
                                           "together, so give each as many", where, k, a.values.back().size(),
                                           a.keys.front(), a.values.front().size()));
    }
    if (a.keys.empty()) rep_.fail(t.source(), fmt::format("{}: no key paths, only labels", where));
    labelsOf(a, labels, t.source(), where);
    return a;
  }

  toml::array valuesOf(const toml::node& node, const std::string& what) {
    if (const auto* list = node.as_array()) {
      if (list->empty())
        rep_.fail(node.source(), fmt::format("{}: the list of values is empty; give at least one", what));
      return *list;
    }
    const auto* t = node.as_table();
    if (!t)
      rep_.fail(node.source(), fmt::format("{}: expected a list of values, or a range {{ from = A, to = B, "
                                           "steps = N }} or {{ from = A, to = B, step = S }}; got {}",
                                           what, schema::describeType(node.type())));
    const schema::TableReader r(rep_, *t, what, {"from", "to", "steps", "step"}, "a range");
    const bool ints = r.required("from").is_integer() && r.required("to").is_integer() &&
                      (!r.has("step") || r.required("step").is_integer());
    const double from = r.requiredNumber("from", schema::anyFinite());
    const double to = r.requiredNumber("to", schema::anyFinite());
    if (r.has("steps") == r.has("step"))
      rep_.fail(t->source(), fmt::format("{}: give the range either steps (how many values) or step (the "
                                         "spacing), one of them", what));
    std::vector<double> xs;
    if (r.has("steps")) {
      const std::int64_t n = r.integer("steps", 2, 1, 10000);
      if (n == 1 && from != to)
        rep_.fail(r.required("steps").source(), fmt::format("{}: one step cannot span {} to {}; give steps >= 2", what, from, to));
      for (std::int64_t k = 0; k < n; ++k) xs.push_back(n == 1 ? from : from + (to - from) * static_cast<double>(k) / static_cast<double>(n - 1));
    } else {
      const double step = r.requiredNumber("step", schema::positive());
      if ((to - from) / step > 10000)
        rep_.fail(r.required("step").source(), fmt::format("{}: more than 10000 values", what));
      for (double x = from; x <= to + 1e-9 * std::abs(step); x = from + step * static_cast<double>(xs.size())) xs.push_back(x);
      if (xs.empty())
        rep_.fail(t->source(), fmt::format("{}: the range from {} to {} is empty (from must not exceed to)", what, from, to));
    }
    toml::array out;
    for (double x : xs) {
      // 0.1 + 2 * 0.1 is 0.30000000000000004: rounded to 12 digits, it is the 0.3 meant.
      const double rounded = std::stod(fmt::format("{:.12g}", x));
      if (ints && std::abs(rounded - std::round(rounded)) < 1e-9)
        out.push_back(static_cast<std::int64_t>(std::llround(rounded)));
      else
        out.push_back(rounded);
    }
    return out;
  }

  void labelsOf(Axis& a, const toml::node* labels, const toml::source_region& where, const std::string& what) {
    const std::size_t n = a.values.front().size();
    if (labels) {
      const auto* list = labels->as_array();
      if (!list || list->size() != n || !list->is_homogeneous(toml::node_type::string))
        rep_.fail(labels->source(), fmt::format("{}: labels: expected a list of {} strings, one for each value", what, n));
      for (const toml::node& l : *list) a.labels.push_back(l.as_string()->get());
    } else {
      for (const toml::node& v : a.values.front()) {
        const std::string l = valueLabel(v);
        if (l.empty())
          rep_.fail(where, fmt::format("{}: the values of \"{}\" are {}: name them with labels = [...] in a table "
                                       "[parameters.NAME] that holds the key path", what, a.keys.front(),
                                       schema::describeType(v.type()) + std::string("s")));
        a.labels.push_back(l);
      }
    }
    std::set<std::string> seen;
    for (const std::string& l : a.labels)
      if (l.empty() || !seen.insert(fileSafe(l)).second)
        rep_.fail(where, fmt::format("{}: the value '{}' appears twice (or is empty); each case needs a name of "
                                     "its own", what, l));
  }

  // The key path must lead to a key the base scene has: a study changes values, it does not
  // add keys that the scene reader might take differently.
  void resolve(const std::string& path, const toml::source_region& at, const std::string& where) {
    const toml::node* node = base_;
    std::string walked;
    std::size_t i = 0;
    auto fail = [&](const std::string& why) {
      rep_.fail(at, fmt::format("{}: \"{}\": {}", where, path, why));
    };
    while (i < path.size()) {
      if (path[i] == '[') {
        const std::size_t close = path.find(']', i);
        const std::string digits = close == std::string::npos ? "" : path.substr(i + 1, close - i - 1);
        if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
          fail("an index is written [N], N = 0, 1, ...");
        const auto* a = node->as_array();
        if (!a) fail(fmt::format("{} in the base scene {} is {}, not a list", walked, base(), schema::describeType(node->type())));
        const std::size_t k = std::stoul(digits);
        if (k >= a->size())
          fail(fmt::format("{} in the base scene {} has {} entries: valid indices are 0 to {}", walked, base(), a->size(), a->size() - 1));
        node = &(*a)[k];
        walked += "[" + digits + "]";
        i = close + 1;
        continue;
      }
      if (path[i] == '.') {
        if (walked.empty()) fail("a key path starts with a key");
        ++i;
      }
      std::size_t end = path.find_first_of(".[", i);
      if (end == std::string::npos) end = path.size();
      const std::string key = path.substr(i, end - i);
      if (key.empty()) fail("an empty key in the path");
      if (const auto* a = node->as_array(); a && a->is_array_of_tables()) {
        // shape.cube.edges: the [[shape]] whose name is "cube".
        const toml::node* named = nullptr;
        std::vector<std::string> names;
        for (const toml::node& e : *a)
          if (const auto* n = e.as_table()->get_as<std::string>("name")) {
            names.push_back(n->get());
            if (n->get() == key) named = &e;
          }
        if (!named)
          fail(fmt::format("{} in the base scene {} is a list of tables: pick one as {}[N] or by its name ({})",
                           walked, base(), walked, names.empty() ? "none has one" : schema::join(names)));
        node = named;
        walked += "." + key;
        i = end;
        continue;
      }
      const auto* t = node->as_table();
      if (!t) fail(fmt::format("{} in the base scene {} is {}, which has no keys", walked, base(), schema::describeType(node->type())));
      const toml::node* next = t->get(key);
      if (!next) {
        std::vector<std::string> keys;
        for (const auto& [k, v] : *t) keys.emplace_back(k.str());
        fail(fmt::format("the base scene {} has no key '{}' in {}; its keys there: {}{}", base(), key,
                         walked.empty() ? "its top level" : walked, schema::join(keys), io::didYouMean(key, keys)));
      }
      node = next;
      walked += (walked.empty() ? "" : ".") + key;
      i = end;
    }
  }

  void readRun(const toml::table& t, RunSettings& run) {
    const schema::TableReader r(rep_, t, "run",
                                {"end_time", "threads", "checkpoint_every", "samples", "bottom", "wall", "top",
                                 "analysis_seed", "plots"},
                                "[run]");
    run.endTime = r.number("end_time", 0, schema::positive());
    run.threads = static_cast<int>(r.integer("threads", 1, 1, 1024));
    run.checkpointEvery = r.integer("checkpoint_every", 0, 0, std::numeric_limits<std::int64_t>::max());
    run.samples = r.integer("samples", 0, 1000, 100000000);
    run.bottom = r.number("bottom", -1, schema::nonNegative());
    run.wall = r.number("wall", -1, schema::nonNegative());
    run.top = r.number("top", -1, schema::nonNegative());
    run.analysisSeed = r.integer("analysis_seed", -1, 0, std::numeric_limits<std::int64_t>::max());
    run.plots = r.boolean("plots", false);
  }

  const std::string& base() const { return basePath_; }

  std::string path_;
  schema::Reporter rep_;
  const toml::table* base_ = nullptr;
  std::string basePath_;
};

// Puts `value` at `path` in `root` (the path was resolved against the same base).
void assign(toml::table& root, const std::string& path, const toml::node& value) {
  toml::node* node = &root;
  toml::node* parent = nullptr;
  std::string lastKey;
  std::size_t lastIndex = 0;
  std::size_t i = 0;
  while (i < path.size()) {
    parent = node;
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      lastIndex = std::stoul(path.substr(i + 1, close - i - 1));
      lastKey.clear();
      node = &(*node->as_array())[lastIndex];
      i = close + 1;
      continue;
    }
    if (path[i] == '.') ++i;
    std::size_t end = path.find_first_of(".[", i);
    if (end == std::string::npos) end = path.size();
    const std::string key = path.substr(i, end - i);
    if (auto* a = node->as_array()) {
      for (std::size_t k = 0; k < a->size(); ++k)
        if (const auto* n = (*a)[k].as_table()->get_as<std::string>("name"); n && n->get() == key) {
          node = &(*a)[k];
          lastIndex = k;
          lastKey.clear();
        }
    } else {
      node = node->as_table()->get(key);
      lastKey = key;
    }
    i = end;
  }
  const bool section = node->is_table() && !node->as_table()->is_inline();  // keeps its form
  value.visit([&](const auto& v) {
    using T = std::decay_t<decltype(v)>;
    T copy = v;
    if constexpr (std::is_same_v<T, toml::table>) copy.is_inline(!section);
    if (!lastKey.empty())
      parent->as_table()->insert_or_assign(lastKey, std::move(copy));
    else
      parent->as_array()->replace(parent->as_array()->cbegin() + static_cast<std::ptrdiff_t>(lastIndex), std::move(copy));
  });
}

// A mesh is found relative to its scene: the generated scene is elsewhere, so it names the
// file by its absolute path.
void anchorMeshes(toml::table& scene, const fs::path& baseFolder) {
  auto* shapes = scene["shape"].as_array();
  if (!shapes) return;
  for (toml::node& s : *shapes) {
    auto* t = s.as_table();
    if (!t) continue;
    if (const auto* file = t->get_as<std::string>("file"); file && fs::path(file->get()).is_relative())
      t->insert_or_assign("file", fs::absolute(baseFolder / file->get()).lexically_normal().string());
  }
}

std::string caseSetting(const Axis& a, std::size_t step) {
  std::string out;
  for (std::size_t k = 0; k < a.keys.size(); ++k)
    out += fmt::format("{}{} = {}", k ? "\n#   " : "", a.keys[k], io::tomlInline(a.values[k][step]));
  return out;
}

std::vector<Case> makeCases(const Study& s, const std::string& outDir) {
  std::size_t total = 1;
  for (const Axis& a : s.axes) total *= a.size();
  if (total > 100000) throw InputError(s.path, 0, 0, fmt::format("{} cases: more than 100000", total));
  std::vector<Case> cases;
  std::set<std::string> names;
  for (std::size_t index = 0; index < total; ++index) {
    Case c;
    c.step.resize(s.axes.size());
    std::size_t rest = index;
    for (std::size_t k = s.axes.size(); k-- > 0;) {
      c.step[k] = rest % s.axes[k].size();
      rest /= s.axes[k].size();
    }
    c.name = s.name;
    toml::table scene = s.base;
    std::string settings;
    for (std::size_t k = 0; k < s.axes.size(); ++k) {
      const Axis& a = s.axes[k];
      c.name += "__" + a.name + "=" + fileSafe(a.labels[c.step[k]]);
      for (std::size_t j = 0; j < a.keys.size(); ++j) assign(scene, a.keys[j], a.values[j][c.step[k]]);
      settings += fmt::format("\n#   {}", caseSetting(a, c.step[k]));
    }
    if (!names.insert(c.name).second)
      throw InputError(s.path, 0, 0, fmt::format("two cases would both be named {}", c.name));
    anchorMeshes(scene, fs::path(s.basePath).parent_path());
    const fs::path runDir = fs::path(outDir) / "runs" / c.name;
    if (auto* output = scene["output"].as_table())
      output->insert_or_assign("directory", runDir.string());
    else
      scene.insert_or_assign("output", toml::table{{"directory", runDir.string()}});
    // Absolute paths, so that the same study makes the same case files from any folder.
    c.sceneText = fmt::format("# Case {} of the study {} (cdem sweep):\n# the scene {} with{}\n", c.name,
                              fs::absolute(s.path).lexically_normal().string(),
                              fs::absolute(s.basePath).lexically_normal().string(), settings);
    io::appendToml(c.sceneText, scene);
    cases.push_back(std::move(c));
  }
  return cases;
}

// The scene reader checks every case, and its world is made (the placement at the start that
// `cdem run` makes), before anything is written or run.
void validateCases(const Study& s, const std::vector<Case>& cases, const std::string& outDir) {
  for (const Case& c : cases) {
    const std::string scenePath = (fs::path(outDir) / "runs" / c.name / "scene.toml").string();
    try {
      Model model = io::compileScene(c.sceneText, scenePath);
      try {
        const World world(std::move(model));
      } catch (const SceneError& e) {
        io::throwAtKey(e, c.sceneText, scenePath);
      }
    } catch (const InputError& e) {
      std::string what = e.what();
      const std::string prefix = e.file() + (e.line() > 0 ? ":" + std::to_string(e.line()) : "") +
                                 (e.column() > 0 ? ":" + std::to_string(e.column()) : "") + ": ";
      if (what.compare(0, prefix.size(), prefix) == 0) what = what.substr(prefix.size());
      std::string line;
      if (e.line() > 0) {
        std::istringstream in(c.sceneText);
        for (int k = 0; k < e.line() && std::getline(in, line);) ++k;
        line = fmt::format(" (its line {}: {})", e.line(), line);
      }
      throw InputError(s.path, 0, 0, fmt::format("case {}: the scene reader refuses the scene it makes{}: {}",
                                                 c.name, line, what));
    } catch (const Error& e) {
      throw InputError(s.path, 0, 0, fmt::format("case {}: the scene it makes cannot be built: {}", c.name, e.what()));
    }
  }
}

// ---------------------------------------------------------------------------------------
// A case on disk

enum class State { Done, Analyse, Stopped, Restart, Fresh };

struct CaseFiles {
  fs::path dir;  // relative to the study's output folder
  std::string status;
  State state = State::Fresh;
};

bool finishedStatus(const std::string& s) { return s == "settled" || s == "end_time"; }

CaseFiles caseFiles(const fs::path& outDir, const Case& c) {
  CaseFiles f;
  f.dir = fs::path("runs") / c.name;
  const fs::path d = outDir / f.dir;
  std::error_code ec;
  const auto report = readJson((d / "report.json").string());
  if (const JsonValue* st = jsonGet(report, "status")) f.status = st->text;
  const bool analysed = fs::exists(d / "analysis" / "analysis.json", ec);
  if (finishedStatus(f.status))
    f.state = analysed ? State::Done : State::Analyse;
  else if (f.status.rfind("stopped", 0) == 0)
    f.state = analysed || !fs::exists(d / "packing.toml", ec) ? State::Stopped : State::Analyse;
  else if (fs::exists(d / "checkpoint.bin", ec) &&
           (f.status.rfind("interrupted", 0) == 0 || (f.status.empty() && !fs::exists(d / "packing.toml", ec))))
    f.state = State::Restart;  // saved on a signal, or by --checkpoint-every before a kill
  else
    f.state = State::Fresh;
  return f;
}

// The command lines, run in the study's output folder: the same locally and on a cluster.
std::vector<std::string> runArgs(const Study& s, const CaseFiles& f, bool restart) {
  std::vector<std::string> a = {"run"};
  if (restart) {
    a.insert(a.end(), {"--restart", (f.dir / "checkpoint.bin").string()});
  } else {
    a.insert(a.end(), {(f.dir / "scene.toml").string(), "--out", f.dir.string(), "--overwrite"});
  }
  a.insert(a.end(), {"--threads", std::to_string(s.run.threads)});
  if (s.run.endTime > 0) a.insert(a.end(), {"--end-time", io::tomlNumber(s.run.endTime)});
  if (s.run.checkpointEvery > 0) a.insert(a.end(), {"--checkpoint-every", std::to_string(s.run.checkpointEvery)});
  return a;
}

std::vector<std::string> analyzeArgs(const Study& s, const CaseFiles& f) {
  std::vector<std::string> a = {"analyze", (f.dir / "packing.toml").string(), "--out", (f.dir / "analysis").string(),
                                "--threads", std::to_string(s.run.threads)};
  if (s.run.samples > 0) a.insert(a.end(), {"--samples", std::to_string(s.run.samples)});
  if (s.run.bottom >= 0) a.insert(a.end(), {"--bottom", io::tomlNumber(s.run.bottom)});
  if (s.run.wall >= 0) a.insert(a.end(), {"--wall", io::tomlNumber(s.run.wall)});
  if (s.run.top >= 0) a.insert(a.end(), {"--top", io::tomlNumber(s.run.top)});
  if (s.run.analysisSeed >= 0) a.insert(a.end(), {"--seed", std::to_string(s.run.analysisSeed)});
  if (!s.run.plots) a.push_back("--no-plots");
  return a;
}

std::string shellWord(const std::string& w) {
  // slurm.sh's paths name the case as $name (a file-safe name), which the shell expands.
  if (w.rfind("runs/$name", 0) == 0) return "\"" + w + "\"";
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._+-=/,:") ==
                        std::string::npos)
    return w;
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string shellLine(const std::vector<std::string>& args) {
  std::string out;
  for (const std::string& a : args) out += " " + shellWord(a);
  return out;
}

fs::path executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("cdem") : exe;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// ---------------------------------------------------------------------------------------
// Running the cases here

struct Child {
  pid_t pid = 0;
  std::size_t index = 0;
  bool analysing = false;
};

// The log's last "error:" line, else its last line: what a failed case reports.
std::string errorLine(const fs::path& log) {
  std::istringstream in(readText(log.string()));
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto cr = line.rfind('\r');  // a progress line rewritten in place
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.rfind("error:", 0) == 0) error = line;
    if (!line.empty()) last = line;
  }
  return !error.empty() ? error : last.empty() ? "(the log is empty)" : last;
}

pid_t spawnIn(const fs::path& dir, const std::vector<std::string>& args, const fs::path& log, bool append) {
  std::vector<std::string> words = {executable().string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error(fmt::format("cannot start {}: {}", words[0], std::strerror(rc)));
  return pid;
}

struct Outcome {
  int failed = 0, stopped = 0, done = 0;
  bool interrupted = false;
};

Outcome runCases(const Study& s, const fs::path& outDir, const std::vector<Case>& cases, int jobs) {
  Outcome o;
  std::vector<std::size_t> todo;
  std::vector<CaseFiles> files;
  int restarts = 0, analyses = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    files.push_back(caseFiles(outDir, cases[k]));
    const State st = files.back().state;
    if (st == State::Done) ++o.done;
    if (st == State::Stopped) {
      ++o.stopped;
      std::cerr << fmt::format("{}: {} (not rerun: a run is deterministic; remove {} to run it again)\n",
                               cases[k].name, files.back().status, (outDir / files.back().dir).string());
    }
    if (st == State::Restart) ++restarts;
    if (st == State::Analyse) ++analyses;
    if (st != State::Done && st != State::Stopped) todo.push_back(k);
  }
  std::cerr << fmt::format("{}: {} of {} cases done, {} to run", s.name, o.done + o.stopped, cases.size(), todo.size());
  if (restarts || analyses)
    std::cerr << fmt::format(" ({} continued from a checkpoint, {} to analyse only)", restarts, analyses);
  if (todo.empty()) {
    std::cerr << "\n";
    return o;
  }
  std::cerr << fmt::format(", {} at once\n", std::min(static_cast<std::size_t>(jobs), todo.size()));

  struct sigaction sa {};
  sa.sa_handler = onSweepStop;
  sigemptyset(&sa.sa_mask);
  struct sigaction oldInt {}, oldTerm {};
  sigaction(SIGINT, &sa, &oldInt);
  sigaction(SIGTERM, &sa, &oldTerm);
  setenv("OMP_NUM_THREADS", std::to_string(s.run.threads).c_str(), 1);

  std::vector<Child> running;
  std::size_t next = 0, finished = 0;
  bool forwarded = false;
  const std::size_t total = todo.size();
  auto startAnalysis = [&](Child& c) {
    const CaseFiles& f = files[c.index];
    c.pid = spawnIn(outDir, analyzeArgs(s, f), outDir / f.dir / "analysis.log", false);
    c.analysing = true;
  };
  auto fail = [&](std::size_t index, const std::string& what, const fs::path& log) {
    ++o.failed;
    ++finished;
    std::cerr << fmt::format("[{}/{}] {}: FAILED: {}\n    {}\n    log: {}\n", finished, total, cases[index].name, what,
                             errorLine(log), log.string());
  };
  while (next < todo.size() || !running.empty()) {
    if (g_stopSignal && !forwarded) {
      // The runs save their state and stop; the next call continues them.
      for (const Child& c : running) kill(c.pid, SIGTERM);
      forwarded = true;
      o.interrupted = true;
    }
    while (!g_stopSignal && next < todo.size() && running.size() < static_cast<std::size_t>(jobs)) {
      Child c;
      c.index = todo[next++];
      CaseFiles& f = files[c.index];
      std::error_code ec;
      fs::create_directories(outDir / f.dir, ec);
      if (f.state == State::Analyse) {
        startAnalysis(c);
      } else {
        const bool restart = f.state == State::Restart;
        c.pid = spawnIn(outDir, runArgs(s, f, restart), outDir / f.dir / "run.log", restart);
      }
      running.push_back(c);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      const timespec pause{0, 50'000'000};
      nanosleep(&pause, nullptr);
      continue;
    }
    const auto it = std::find_if(running.begin(), running.end(), [&](const Child& c) { return c.pid == pid; });
    if (it == running.end()) continue;
    Child c = *it;
    running.erase(it);
    const CaseFiles& f = files[c.index];
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const fs::path dir = outDir / f.dir;
    if (!c.analysing) {
      std::error_code ec;
      if (rc == 4 || (g_stopSignal && rc != 0)) {
        ++finished;
        std::cerr << fmt::format("[{}/{}] {}: interrupted; its checkpoint is kept\n", finished, total, cases[c.index].name);
        continue;
      }
      if (rc == 0 || (rc == 3 && fs::exists(dir / "packing.toml", ec))) {
        if (rc == 3) std::cerr << fmt::format("{}: the run stopped ({}); analysing its last good state\n",
                                              cases[c.index].name, errorLine(dir / "run.log"));
        if (g_stopSignal) continue;
        startAnalysis(c);
        running.push_back(c);
        continue;
      }
      fail(c.index, fmt::format("cdem run exited with {}", rc), dir / "run.log");
      continue;
    }
    if (rc != 0 && g_stopSignal) {
      // Its JSON may be written before the rest: without it, the next call analyses anew.
      std::error_code ec;
      fs::remove(dir / "analysis" / "analysis.json", ec);
      ++finished;
      std::cerr << fmt::format("[{}/{}] {}: interrupted while analysed; the next call analyses it\n", finished,
                               total, cases[c.index].name);
      continue;
    }
    if (rc != 0) {
      fail(c.index, fmt::format("cdem analyze exited with {}", rc), dir / "analysis.log");
      continue;
    }
    ++finished;
    const auto report = readJson((dir / "report.json").string());
    const auto analysis = readJson((dir / "analysis" / "analysis.json").string());
    const JsonValue* st = jsonGet(report, "status");
    const JsonValue* wall = jsonGet(report, "run_wall_s");
    const JsonValue* core = jsonGet(analysis, "summary.core_solid_fraction");
    if (st && finishedStatus(st->text)) ++o.done;
    if (st && st->text.rfind("stopped", 0) == 0) ++o.stopped;
    std::cerr << fmt::format("[{}/{}] {}: {}, {:.1f} s, core solid fraction {}\n", finished, total,
                             cases[c.index].name, st ? st->text : "?", wall && wall->isNumber ? wall->number : 0.0,
                             core && core->isNumber ? fmt::format("{:.4f}", core->number) : "not measured");
  }
  sigaction(SIGINT, &oldInt, nullptr);
  sigaction(SIGTERM, &oldTerm, nullptr);
  return o;
}

// ---------------------------------------------------------------------------------------
// The cluster

void writeSlurm(const Study& s, const SweepOptions& o, const fs::path& outDir, const std::vector<Case>& cases) {
  const fs::path abs = fs::absolute(outDir).lexically_normal();
  std::error_code ec;
  fs::create_directories(outDir / "logs", ec);
  std::string text = fmt::format(
      "#!/bin/bash\n"
      "# The study {0} ({1} cases) as a Slurm job array: task i runs and analyses case i of\n"
      "# study.csv, as `cdem sweep` does locally. Submit with: sbatch {2}/slurm.sh\n"
      "# Without Slurm, `bash slurm.sh I` runs case I (GNU parallel: see parallel.txt). A task\n"
      "# whose case is done does nothing; one that was interrupted (Slurm's SIGTERM at the time\n"
      "# limit) continues from its checkpoint. Then: cdem sweep {3} --out {4} --collect\n"
      "#SBATCH --job-name={5}\n"
      "#SBATCH --array=0-{6}\n"
      "#SBATCH --ntasks={13}\n"
      "#SBATCH --cpus-per-task={7}\n"
      "#SBATCH --time={8}\n"
      "#SBATCH --mem={9}\n"
      "{10}"
      "#SBATCH --output={2}/logs/%x_%A_%a.out\n"
      "set -u\n"
      "cd {11} || exit 1\n"
      "CDEM=${{CDEM:-{12}}}\n"
      "export OMP_NUM_THREADS=${{OMP_NUM_THREADS:-{7}}}\n"
      "task=${{SLURM_ARRAY_TASK_ID:-${{1:?give the case number, 0 to {6}}}}}\n"
      "case \"$task\" in\n",
      s.name, cases.size(), shellWord(abs.string()), shellWord(s.path), shellWord(outDir.string()), s.name,
      cases.size() - 1, s.run.threads, o.slurmTime, o.slurmMem,
      o.slurmPartition.empty() ? "" : fmt::format("#SBATCH --partition={}\n", o.slurmPartition),
      shellWord(abs.string()), shellWord(executable().string()), o.slurmTasks);
  for (std::size_t k = 0; k < cases.size(); ++k) text += fmt::format("  {}) name={} ;;\n", k, shellWord(cases[k].name));
  CaseFiles f;
  f.dir = "runs/$name";
  // The same decision as caseFiles(): finished, stopped, continued, or from the start.
  text += fmt::format(
      "  *) echo \"no case $task: 0 to {0}\" >&2; exit 1 ;;\n"
      "esac\n"
      "dir=runs/$name\n"
      "status=$(sed -n 's/^  \"status\": \"\\(.*\\)\",$/\\1/p' \"$dir/report.json\" 2>/dev/null)\n"
      "case \"$status\" in\n"
      "  settled|end_time|stopped*) run=no ;;\n"
      "  interrupted*) run=restart ;;\n"
      "  '') if [ -f \"$dir/checkpoint.bin\" ] && [ ! -f \"$dir/packing.toml\" ]; then run=restart; else run=fresh; fi ;;\n"
      "  *) run=fresh ;;\n"
      "esac\n"
      "[ -f \"$dir/checkpoint.bin\" ] || [ \"$run\" != restart ] || run=fresh\n"
      "rc=0\n"
      "if [ \"$run\" = restart ]; then\n"
      "  {4}\"$CDEM\"{1} >> \"$dir/run.log\" 2>&1 || rc=$?\n"
      "elif [ \"$run\" = fresh ]; then\n"
      "  {4}\"$CDEM\"{2} > \"$dir/run.log\" 2>&1 || rc=$?\n"
      "fi\n"
      "if [ $rc -eq 4 ]; then echo \"$name: interrupted, its checkpoint is kept\"; exit 4; fi\n"
      "if [ $rc -ne 0 ] && [ $rc -ne 3 ]; then echo \"$name: cdem run failed ($rc), see $dir/run.log\"; exit $rc; fi\n"
      "if [ ! -f \"$dir/analysis/analysis.json\" ] && [ -f \"$dir/packing.toml\" ]; then\n"
      "  \"$CDEM\"{3} > \"$dir/analysis.log\" 2>&1 || {{ echo \"$name: cdem analyze failed, see $dir/analysis.log\"; exit 3; }}\n"
      "fi\n"
      "echo \"$name: $(sed -n 's/^  \"status\": \"\\(.*\\)\",$/\\1/p' \"$dir/report.json\")\"\n"
      "exit $rc\n",
      cases.size() - 1, shellLine(runArgs(s, f, true)), shellLine(runArgs(s, f, false)), shellLine(analyzeArgs(s, f)),
      // Several tasks share each case's run (docs/decomposition.md); its analysis is one process.
      o.slurmTasks > 1 ? "srun " : "");
  io::writeFileAtomic((outDir / "slurm.sh").string(), text);
  fs::permissions(outDir / "slurm.sh", fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add, ec);
  const std::string parallel = fmt::format("parallel --jobs {} bash {}/slurm.sh ::: $(seq 0 {})\n", o.jobs,
                                           shellWord(abs.string()), cases.size() - 1);
  io::writeFileAtomic((outDir / "parallel.txt").string(), parallel);
  std::cerr << fmt::format("{} cases; on Slurm: sbatch {}\n  with GNU parallel: {}  then: cdem sweep {} --out {} --collect\n",
                           cases.size(), (outDir / "slurm.sh").string(), parallel, s.path, outDir.string());
}

// ---------------------------------------------------------------------------------------
// Results

const char* const kReportColumns[] = {"time_s", "settled_at_s", "steps", "run_wall_s", "particle_steps_per_s",
                                      "largest_overlap_fraction", "peak_memory_MB"};

std::vector<std::string> chartArguments(const std::vector<std::string>& measures) {
  if (measures.empty()) return {};
  std::string list;
  for (const std::string& m : measures) list += (list.empty() ? "" : ",") + m;
  return {"--measures", list};
}

int collect(const Study& s, const fs::path& outDir, const std::vector<Case>& cases, bool charts,
            const std::vector<std::string>& chartMeasures) {
  struct Row {
    std::string status;
    std::map<std::string, double> values;
    bool analysed = false;
  };
  std::vector<Row> rows(cases.size());
  std::vector<std::string> measures;
  for (const char* c : kReportColumns) measures.emplace_back(c);
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path d = outDir / "runs" / cases[k].name;
    const auto report = readJson((d / "report.json").string());
    const auto analysis = readJson((d / "analysis" / "analysis.json").string());
    Row& r = rows[k];
    const JsonValue* st = jsonGet(report, "status");
    r.status = st ? st->text : "not run";
    for (const char* c : kReportColumns)
      if (const JsonValue* v = jsonGet(report, c); v && v->isNumber) r.values[c] = v->number;
    r.analysed = !analysis.empty();
    // Every scalar of the summary: the same names as analysis.json's, "p2_vertical[0]" as
    // p2_vertical_1 (axis 1, as the analysis calls them). The tables that repeat the top
    // level's scalars (core, state, fabric) and the per-shape measures stay in the JSON, but
    // for a bed of one shape its order parameter (order, order_error), and whether the bed
    // was at rest (settled: 1 or 0).
    for (const auto& [key, v] : analysis) {
      if (key == "summary.settled") {
        r.values["settled"] = v.text == "true" ? 1.0 : 0.0;
        if (std::find(measures.begin(), measures.end(), "settled") == measures.end()) measures.push_back("settled");
        continue;
      }
      std::string flat = key;
      const bool oneShape = jsonGet(analysis, "summary.by_shape[1].shape") == nullptr;
      if (oneShape && (key == "summary.by_shape[0].order" || key == "summary.by_shape[0].order_error"))
        flat = "summary." + key.substr(key.rfind('.') + 1);
      // A measure not taken (null: a bed without a core) keeps its column, empty.
      const bool nested = flat.find('.', 8) != std::string::npos && flat.rfind("summary.contact_types.", 0) != 0;
      if (flat.rfind("summary.", 0) != 0 || nested || !(v.isNumber || v.isNull)) continue;
      std::string name = flat.substr(8);
      const auto open = name.find('[');
      if (open != std::string::npos)
        name = name.substr(0, open) + "_" + std::to_string(std::stoi(name.substr(open + 1)) + 1);
      if (std::find(measures.begin(), measures.end(), name) == measures.end()) measures.push_back(name);
      if (v.isNumber) r.values[name] = v.number;
    }
    if (!finishedStatus(r.status) || !r.analysed) missing.push_back(fmt::format("{} ({}{})", cases[k].name, r.status,
                                                                               r.analysed ? "" : ", not analysed"));
  }
  auto number = [](const std::map<std::string, double>& m, const std::string& k) {
    const auto it = m.find(k);
    return it == m.end() || !std::isfinite(it->second) ? std::string() : fmt::format("{:.6g}", it->second);
  };
  std::string head = "case";
  for (const Axis& a : s.axes) head += "," + csvField(a.name);
  std::string results = head + ",status";
  for (const std::string& m : measures) results += "," + m;
  results += "\n";
  for (std::size_t k = 0; k < cases.size(); ++k) {
    results += csvField(cases[k].name);
    for (std::size_t j = 0; j < s.axes.size(); ++j) results += "," + csvField(s.axes[j].labels[cases[k].step[j]]);
    results += "," + csvField(rows[k].status);
    for (const std::string& m : measures) results += "," + number(rows[k].values, m);
    results += "\n";
  }
  io::writeFileAtomic((outDir / "results.csv").string(), results);

  // Over the seeds: one row per setting of the other parameters, in the cases' order.
  std::vector<std::size_t> groupAxes;
  for (std::size_t j = 0; j < s.axes.size(); ++j)
    if (!s.axes[j].seed) groupAxes.push_back(j);
  std::vector<std::vector<std::size_t>> groups;
  std::map<std::vector<std::size_t>, std::size_t> groupOf;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    if (!rows[k].analysed) continue;
    std::vector<std::size_t> key;
    for (std::size_t j : groupAxes) key.push_back(cases[k].step[j]);
    const auto [it, fresh] = groupOf.emplace(key, groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(k);
  }
  std::string summary;
  for (std::size_t j : groupAxes) summary += csvField(s.axes[j].name) + ",";
  summary += "count";
  // A measure with its own sampling error in each case (the core's solid fraction, the
  // load-bearing coordination, ...) also gets that of the mean over the seeds,
  // sqrt(sum of their squares) / n: apart from the seeds' spread, which holds it too.
  auto samplingOf = [&](const std::string& m) {
    for (const std::string& e : {m + "_error", m == "core_solid_fraction" ? std::string("core_standard_error") : ""})
      if (!e.empty() && std::find(measures.begin(), measures.end(), e) != measures.end()) return e;
    return std::string();
  };
  for (const std::string& m : measures) {
    summary += "," + m + "_mean," + m + "_std";
    if (!samplingOf(m).empty()) summary += "," + m + "_sampling";
  }
  summary += "\n";
  for (const std::vector<std::size_t>& g : groups) {
    for (std::size_t j : groupAxes) summary += csvField(s.axes[j].labels[cases[g.front()].step[j]]) + ",";
    summary += std::to_string(g.size());
    for (const std::string& m : measures) {
      std::vector<double> xs;
      for (std::size_t k : g)
        if (const auto it = rows[k].values.find(m); it != rows[k].values.end() && std::isfinite(it->second))
          xs.push_back(it->second);
      double mean = 0, var = 0;
      for (double x : xs) mean += x / static_cast<double>(xs.size());
      for (double x : xs) var += (x - mean) * (x - mean);
      summary += xs.empty() ? "," : fmt::format(",{:.6g}", mean);
      summary += xs.size() < 2 ? "," : fmt::format(",{:.6g}", std::sqrt(var / static_cast<double>(xs.size() - 1)));
      if (const std::string e = samplingOf(m); !e.empty()) {
        double squares = 0;
        std::size_t n = 0;
        for (std::size_t k : g)
          if (const auto it = rows[k].values.find(e); it != rows[k].values.end() && std::isfinite(it->second)) {
            squares += it->second * it->second;
            ++n;
          }
        summary += n == 0 ? "," : fmt::format(",{:.6g}", std::sqrt(squares) / static_cast<double>(n));
      }
    }
    summary += "\n";
  }
  io::writeFileAtomic((outDir / "summary.csv").string(), summary);
  std::cerr << fmt::format("{} of {} cases analysed; results: {}, over the seeds: {}\n", cases.size() - missing.size(),
                           cases.size(), (outDir / "results.csv").string(), (outDir / "summary.csv").string());
  if (!missing.empty()) {
    std::cerr << fmt::format("not finished ({}):\n", missing.size());
    for (const std::string& m : missing) std::cerr << "  " << m << "\n";
  }
  // A bed analysed while still moving: its measures are not those of a packing.
  std::vector<std::string> moving;
  for (std::size_t k = 0; k < cases.size(); ++k)
    if (const auto it = rows[k].values.find("settled"); it != rows[k].values.end() && it->second == 0.0)
      moving.push_back(cases[k].name);
  if (!moving.empty()) {
    std::cerr << fmt::format("warning: not at rest when analysed ({}; results.csv: settled = 0):\n", moving.size());
    for (const std::string& m : moving) std::cerr << "  " << m << "\n";
  }
  if (charts && !groups.empty()) {
    const fs::path script = executableDir() / "plot_sweep.py";
    if (!fs::exists(script))
      std::cerr << "warning: plot_sweep.py is not beside the cdem executable; no charts\n";
    else if (runPlots(script, outDir, chartArguments(chartMeasures)) != 0)
      std::cerr << "warning: the charts need python3 with matplotlib (Debian: python3-matplotlib); "
                   "the CSV files are written\n";
    else
      std::cerr << fmt::format("  charts: {}\n", (outDir / "charts").string());
  }
  return missing.empty() ? 0 : 3;
}

}  // namespace

CLI::App* addSweepCommand(CLI::App& app, SweepOptions& o) {
  CLI::App* c = app.add_subcommand(
      "sweep", "Run a parameter study: one scene per combination of the study's values, each run and "
               "analysed as its own process; results.csv, summary.csv (over the seeds) and charts");
  c->add_option("study", o.studyPath, "Study file (TOML, docs/sweeps.md)")->required();
  c->add_option("--out", o.outDir, "Output folder (default: the study's `directory`, else out/sweeps/NAME)");
  c->add_option("--jobs", o.jobs, "Cases run at once, each as its own process (default 1; [run] threads each)")
      ->check(CLI::Range(1, 1024));
  c->add_flag("--slurm", o.slurm,
              "Write the scenes, slurm.sh (a job array, one case a task) and parallel.txt; run nothing");
  c->add_option("--slurm-time", o.slurmTime, "Time limit of each task in slurm.sh (default 24:00:00)");
  c->add_option("--slurm-mem", o.slurmMem, "Memory of each task in slurm.sh (default 2G)");
  c->add_option("--slurm-partition", o.slurmPartition, "Partition in slurm.sh (default: the cluster's)");
  c->add_option("--slurm-tasks", o.slurmTasks,
                "Processes that share each case's run in slurm.sh, started by srun (default 1)")
      ->check(CLI::Range(1, 1 << 20));
  c->add_flag("--collect", o.collect, "Gather the cases that finished into the CSV files and charts; run nothing");
  c->add_flag("--no-charts", o.noCharts, "CSV files only");
  c->add_option("--measures", o.chartMeasures,
                "Measures to chart, as results.csv names them (default: core_solid_fraction, "
                "mean_coordination, mechanical_coordination, fabric_anisotropy and order)")
      ->delimiter(',');
  return c;
}

int sweepCommand(const SweepOptions& o) {
  StudyReader reader(o.studyPath);
  Study s = reader.read();
  // Absolute from here on: each case runs in this folder, and its scene names its own.
  const fs::path outDir = fs::absolute(o.outDir.empty() ? fs::path(s.outDir) : fs::path(o.outDir)).lexically_normal();
  const std::vector<Case> cases = makeCases(s, outDir.string());
  if (o.collect) return collect(s, outDir, cases, !o.noCharts, o.chartMeasures);
  validateCases(s, cases, outDir.string());
  // A case's folder holds the results of its scene: a study edited since must not mix them.
  std::error_code ec;
  for (const Case& c : cases) {
    const fs::path scene = outDir / "runs" / c.name / "scene.toml";
    if (fs::exists(scene, ec) && readText(scene.string()) != c.sceneText)
      throw InputError(s.path, 0, 0, fmt::format("case {}: {} holds another scene than the study now makes (the study "
                                                 "or its base changed): remove that folder to run the case anew, "
                                                 "or give --out another folder", c.name, scene.string()));
  }
  fs::create_directories(outDir / "runs", ec);
  if (ec) throw Error(fmt::format("cannot make the output folder '{}': {}", outDir.string(), ec.message()));
  std::string index = "index,case";
  for (const Axis& a : s.axes) index += "," + csvField(a.name);
  index += ",scene\n";
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path dir = outDir / "runs" / cases[k].name;
    fs::create_directories(dir, ec);
    if (readText((dir / "scene.toml").string()) != cases[k].sceneText)
      io::writeFileAtomic((dir / "scene.toml").string(), cases[k].sceneText);
    index += fmt::format("{},{}", k, csvField(cases[k].name));
    for (std::size_t j = 0; j < s.axes.size(); ++j) index += "," + csvField(s.axes[j].labels[cases[k].step[j]]);
    index += fmt::format(",{}\n", csvField((fs::path("runs") / cases[k].name / "scene.toml").string()));
  }
  io::writeFileAtomic((outDir / "study.csv").string(), index);
  if (o.slurm) {
    writeSlurm(s, o, outDir, cases);
    return 0;
  }
  const Outcome r = runCases(s, outDir, cases, o.jobs);
  const int collected = collect(s, outDir, cases, !o.noCharts, o.chartMeasures);
  if (r.interrupted) {
    std::cerr << "interrupted: the runs saved their state; the same command continues them\n";
    return 4;
  }
  if (r.failed > 0 || r.stopped > 0) {
    std::cerr << fmt::format("{} case{} failed, {} stopped\n", r.failed, r.failed == 1 ? "" : "s", r.stopped);
    return 3;
  }
  return collected;
}

}  // namespace cdem::app
