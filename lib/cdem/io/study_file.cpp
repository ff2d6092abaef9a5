// The study file: read, its cases made and checked.
#include "cdem/io/study_file.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "cdem/io/checkpoint_file.h"
#include "cdem/io/did_you_mean.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/toml_schema.h"
#include "cdem/io/toml_writer.h"
#include "cdem/world/world.h"

namespace cdem::io {

namespace {

namespace fs = std::filesystem;

struct Axis {
  std::string name;                  // column and case-name key
  std::vector<std::string> keys;     // key paths into the scene, changed together
  std::vector<toml::array> values;   // per key, one value per step
  std::vector<std::string> labels;   // per step: the case name's and the charts' value
  bool seed = false;
  std::size_t size() const { return labels.size(); }
};

}  // namespace

struct Study::Document {
  toml::table base;
  std::vector<Axis> axes;  // the seed's, if any, last
};

namespace {

std::string valueLabel(const toml::node& n) {
  if (const auto* s = n.as_string()) return s->get();
  if (n.is_table() || n.is_array()) return "";
  return tomlInline(n);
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
    auto doc = std::make_shared<Study::Document>();
    s.path = path_;
    std::error_code ec;
    if (!fs::is_regular_file(path_, ec)) throw InputError(path_, 0, 0, "no such study file");
    toml::table root;
    try {
      root = toml::parse(readTextFile(path_), path_);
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
      doc->base = toml::parse(readTextFile(s.basePath), s.basePath);
    } catch (const toml::parse_error& e) {
      throw InputError(s.basePath, static_cast<int>(e.source().begin.line),
                       static_cast<int>(e.source().begin.column), std::string(e.description()));
    }
    base_ = &doc->base;
    basePath_ = s.basePath;

    const toml::table* params = r.subTable("parameters");
    if (!params || params->empty())
      rep_.fail(params ? params->source() : root.source(),
                "the study varies nothing: give [parameters] with at least one key path and its values, "
                "e.g. \"interaction[0].friction\" = [0.1, 0.3]");
    for (const auto& [key, node] : inFileOrder(*params)) {
      const auto it = params->find(key);
      if (node->is_table() && !node->as_table()->contains("from"))
        doc->axes.push_back(group(key, *node->as_table(), "parameters." + schema::displayKey(key)));
      else
        doc->axes.push_back(single(it->first, *node, "parameters"));
    }
    if (const toml::table* seeds = r.subTable("seeds")) {
      if (seeds->empty()) rep_.fail(seeds->source(), "[seeds] is empty: give the seed's key path and its values, "
                                                     "e.g. \"insertion[0].seed\" = [1, 2, 3]");
      Axis a = group("seed", *seeds, "seeds");
      a.seed = true;
      doc->axes.push_back(std::move(a));
    }
    std::set<std::string> names, keys;
    for (const Axis& a : doc->axes) {
      if (!names.insert(a.name).second)
        rep_.fail(params->source(), fmt::format("two parameters are named '{}': name a group of keys that change "
                                                "together as [parameters.NAME]", a.name));
      for (const std::string& k : a.keys)
        if (!keys.insert(k).second)
          rep_.fail(params->source(), fmt::format("the key path \"{}\" is varied twice", k));
    }
    if (const toml::table* run = r.subTable("run")) readRun(*run, s.run);
    for (const Axis& a : doc->axes) s.axes.push_back(StudyAxis{a.name, a.keys, a.labels, a.seed});
    s.document = std::move(doc);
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
    for (const auto& [k, v] : inFileOrder(t)) {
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
                         walked.empty() ? "its top level" : walked, schema::join(keys), didYouMean(key, keys)));
      }
      node = next;
      walked += (walked.empty() ? "" : ".") + key;
      i = end;
    }
  }

  void readRun(const toml::table& t, StudyRun& run) {
    const schema::TableReader r(rep_, t, "run",
                                {"end_time", "threads", "checkpoint_every", "samples", "bottom", "wall", "top",
                                 "analysis_seed", "plots", "analyze"},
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
    run.analyze = r.boolean("analyze", true);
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
    out += fmt::format("{}{} = {}", k ? "\n#   " : "", a.keys[k], tomlInline(a.values[k][step]));
  return out;
}

}  // namespace

std::vector<StudyCase> makeCases(const Study& s, const std::string& outDir) {
  const std::vector<Axis>& axes = s.document->axes;
  std::size_t total = 1;
  for (const Axis& a : axes) total *= a.size();
  if (total > 100000) throw InputError(s.path, 0, 0, fmt::format("{} cases: more than 100000", total));
  std::vector<StudyCase> cases;
  std::set<std::string> names;
  for (std::size_t index = 0; index < total; ++index) {
    StudyCase c;
    c.step.resize(axes.size());
    std::size_t rest = index;
    for (std::size_t k = axes.size(); k-- > 0;) {
      c.step[k] = rest % axes[k].size();
      rest /= axes[k].size();
    }
    c.name = s.name;
    toml::table scene = s.document->base;
    std::string settings;
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const Axis& a = axes[k];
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
    appendToml(c.sceneText, scene);
    cases.push_back(std::move(c));
  }
  return cases;
}

// The scene reader checks every case, and its world is made (the placement at the start that
// `cdem run` makes), before anything is written or run.
void checkCases(const Study& s, const std::vector<StudyCase>& cases, const std::string& outDir) {
  for (const StudyCase& c : cases) {
    const std::string scenePath = (fs::path(outDir) / "runs" / c.name / "scene.toml").string();
    try {
      Model model = compileScene(c.sceneText, scenePath);
      try {
        const World world(std::move(model));
      } catch (const SceneError& e) {
        throwAtKey(e, c.sceneText, scenePath);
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

std::vector<std::string> StudyRun::runArguments(const std::string& caseDir, bool restart) const {
  const fs::path dir(caseDir);
  std::vector<std::string> a = {"run"};
  if (restart) {
    a.insert(a.end(), {"--restart", (dir / "checkpoint.bin").string()});
  } else {
    a.insert(a.end(), {(dir / "scene.toml").string(), "--out", dir.string(), "--overwrite"});
  }
  a.insert(a.end(), {"--threads", std::to_string(threads)});
  if (endTime > 0) a.insert(a.end(), {"--end-time", tomlNumber(endTime)});
  if (checkpointEvery > 0) a.insert(a.end(), {"--checkpoint-every", std::to_string(checkpointEvery)});
  return a;
}

std::vector<std::string> StudyRun::analyzeArguments(const std::string& caseDir) const {
  const fs::path dir(caseDir);
  std::vector<std::string> a = {"analyze", (dir / "packing.toml").string(), "--out", (dir / "analysis").string(),
                                "--threads", std::to_string(threads)};
  if (samples > 0) a.insert(a.end(), {"--samples", std::to_string(samples)});
  if (bottom >= 0) a.insert(a.end(), {"--bottom", tomlNumber(bottom)});
  if (wall >= 0) a.insert(a.end(), {"--wall", tomlNumber(wall)});
  if (top >= 0) a.insert(a.end(), {"--top", tomlNumber(top)});
  if (analysisSeed >= 0) a.insert(a.end(), {"--seed", std::to_string(analysisSeed)});
  if (!plots) a.push_back("--no-plots");
  return a;
}

Study readStudy(const std::string& path) { return StudyReader(path).read(); }

}  // namespace cdem::io
