// The results of a study: results.csv (a row a case), summary.csv (a row a setting, over
// the seeds) and the charts, from the reports and analyses of the cases that finished.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

#include "cdem/io/atomic_file.h"
#include "packing_output.h"
#include "sweep_cases.h"

namespace cdem::app::sweep {

namespace {

using io::Json;

const char* const kReportColumns[] = {"time_s", "settled_at_s", "steps", "run_wall_s", "run_cpu_s",
                                      "particle_steps_per_s", "largest_overlap_fraction", "peak_memory_MB"};

struct Row {
  std::string status;
  std::map<std::string, double> values;
  bool analysed = false;
};

// The measures in the order they first appear; each case fills those it has.
class Measures {
 public:
  void add(const std::string& name) {
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  bool has(const std::string& name) const { return std::find(names.begin(), names.end(), name) != names.end(); }
  std::vector<std::string> names;
};

// A measure not taken (null: a bed without a core) keeps its column, empty.
void addScalar(const std::string& name, const Json& v, Row& r, Measures& m) {
  if (!v.is_number() && !v.is_null()) return;
  m.add(name);
  if (v.is_number()) r.values[name] = v.get<double>();
}

// Every scalar of the analysis's summary, by the names analysis.json gives them:
// "p2_vertical"'s axis 1 as p2_vertical_1, the contact types as contact_types.KIND, and
// whether the bed was at rest (settled: 1 or 0). The tables that repeat the top level's
// scalars (core, state, fabric) and the per-shape measures stay in the JSON, but for a bed
// of one shape its order parameter (order, order_error).
void addAnalysis(const Json& analysis, Row& r, Measures& m) {
  const Json* summary = member(analysis, "summary");
  if (!summary || !summary->is_object()) return;
  const Json* shapes = member(*summary, "by_shape");
  const bool oneShape = !shapes || !shapes->is_array() || shapes->size() < 2;
  for (const auto& [key, v] : summary->items()) {
    if (key == "settled" && v.is_boolean()) {
      m.add("settled");
      r.values["settled"] = v.get<bool>() ? 1.0 : 0.0;
    } else if (key == "by_shape" && v.is_array()) {
      if (!oneShape || v.empty()) continue;
      for (const char* name : {"order", "order_error"})
        if (const Json* x = member(v.front(), name)) addScalar(name, *x, r, m);
    } else if (key == "contact_types" && v.is_object()) {
      for (const auto& [kind, x] : v.items()) addScalar("contact_types." + kind, x, r, m);
    } else if (v.is_array()) {
      for (std::size_t k = 0; k < v.size(); ++k) addScalar(fmt::format("{}_{}", key, k + 1), v[k], r, m);
    } else if (!v.is_object()) {
      addScalar(key, v, r, m);
    }
  }
}

std::vector<Row> readRows(const io::Study& s, const fs::path& outDir, const std::vector<io::StudyCase>& cases,
                          Measures& m) {
  for (const char* c : kReportColumns) m.add(c);
  std::vector<Row> rows(cases.size());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path d = outDir / "runs" / cases[k].name;
    const Json report = readJson(d / "report.json");
    const Json analysis = readJson(d / "analysis" / "analysis.json");
    Row& r = rows[k];
    r.status = textField(report, "status", "not run");
    for (const char* c : kReportColumns)
      if (const Json* v = member(report, c); v && v->is_number()) r.values[c] = v->get<double>();
    // A study that asks no analysis counts every run as measured, by its report alone.
    r.analysed = !analysis.is_null() || !s.run.analyze;
    addAnalysis(analysis, r, m);
  }
  return rows;
}

std::string number(const std::map<std::string, double>& values, const std::string& k) {
  const auto it = values.find(k);
  return it == values.end() || !std::isfinite(it->second) ? std::string() : fmt::format("{:.6g}", it->second);
}

std::string label(const io::Study& s, const io::StudyCase& c, std::size_t axis) {
  return csvField(s.axes[axis].labels[c.step[axis]]);
}

std::string resultsCsv(const io::Study& s, const std::vector<io::StudyCase>& cases, const std::vector<Row>& rows,
                       const Measures& m) {
  std::string out = "case";
  for (const io::StudyAxis& a : s.axes) out += "," + csvField(a.name);
  out += ",status";
  for (const std::string& name : m.names) out += "," + name;
  out += "\n";
  for (std::size_t k = 0; k < cases.size(); ++k) {
    out += csvField(cases[k].name);
    for (std::size_t j = 0; j < s.axes.size(); ++j) out += "," + label(s, cases[k], j);
    out += "," + csvField(rows[k].status);
    for (const std::string& name : m.names) out += "," + number(rows[k].values, name);
    out += "\n";
  }
  return out;
}

// The analysed cases by the setting of the axes that are not the seed, in the cases' order.
std::vector<std::vector<std::size_t>> seedGroups(const std::vector<io::StudyCase>& cases, const std::vector<Row>& rows,
                                                 const std::vector<std::size_t>& groupAxes) {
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
  return groups;
}

// A measure with its own sampling error in each case (the core's solid fraction, the
// load-bearing coordination, ...) also gets that of the mean over the seeds,
// sqrt(sum of their squares) / n: apart from the seeds' spread, which holds it too.
std::string samplingOf(const Measures& m, const std::string& name) {
  for (const std::string& e : {name + "_error", name == "core_solid_fraction" ? std::string("core_standard_error") : ""})
    if (!e.empty() && m.has(e)) return e;
  return {};
}

// ",mean,std[,sampling]" of one measure over a group's cases.
std::string groupStatistics(const std::vector<Row>& rows, const std::vector<std::size_t>& group, const Measures& m,
                            const std::string& name) {
  std::vector<double> xs;
  for (std::size_t k : group)
    if (const auto it = rows[k].values.find(name); it != rows[k].values.end() && std::isfinite(it->second))
      xs.push_back(it->second);
  double mean = 0, var = 0;
  for (double x : xs) mean += x / static_cast<double>(xs.size());
  for (double x : xs) var += (x - mean) * (x - mean);
  std::string out = xs.empty() ? "," : fmt::format(",{:.6g}", mean);
  out += xs.size() < 2 ? "," : fmt::format(",{:.6g}", std::sqrt(var / static_cast<double>(xs.size() - 1)));
  if (const std::string e = samplingOf(m, name); !e.empty()) {
    double squares = 0;
    std::size_t n = 0;
    for (std::size_t k : group)
      if (const auto it = rows[k].values.find(e); it != rows[k].values.end() && std::isfinite(it->second)) {
        squares += it->second * it->second;
        ++n;
      }
    out += n == 0 ? "," : fmt::format(",{:.6g}", std::sqrt(squares) / static_cast<double>(n));
  }
  return out;
}

std::string summaryCsv(const io::Study& s, const std::vector<io::StudyCase>& cases, const std::vector<Row>& rows,
                       const Measures& m, const std::vector<std::vector<std::size_t>>& groups,
                       const std::vector<std::size_t>& groupAxes) {
  std::string out;
  for (std::size_t j : groupAxes) out += csvField(s.axes[j].name) + ",";
  out += "count";
  for (const std::string& name : m.names) {
    out += "," + name + "_mean," + name + "_std";
    if (!samplingOf(m, name).empty()) out += "," + name + "_sampling";
  }
  out += "\n";
  for (const std::vector<std::size_t>& g : groups) {
    for (std::size_t j : groupAxes) out += label(s, cases[g.front()], j) + ",";
    out += std::to_string(g.size());
    for (const std::string& name : m.names) out += groupStatistics(rows, g, m, name);
    out += "\n";
  }
  return out;
}

void printList(const std::string& head, const std::vector<std::string>& items) {
  if (items.empty()) return;
  std::cerr << fmt::format(fmt::runtime(head), items.size());
  for (const std::string& i : items) std::cerr << "  " << i << "\n";
}

void drawCharts(const fs::path& outDir, const std::vector<std::string>& measures) {
  const fs::path script = executableDir() / "plot_sweep.py";
  std::vector<std::string> args;
  if (!measures.empty()) {
    std::string list;
    for (const std::string& m : measures) list += (list.empty() ? "" : ",") + m;
    args = {"--measures", list};
  }
  if (!fs::exists(script))
    std::cerr << "warning: plot_sweep.py is not beside the cdem executable; no charts\n";
  else if (runPlots(script, outDir, args) != 0)
    std::cerr << "warning: the charts need python3 with matplotlib (Debian: python3-matplotlib); "
                 "the CSV files are written\n";
  else
    std::cerr << fmt::format("  charts: {}\n", (outDir / "charts").string());
}

}  // namespace

int collect(const io::Study& s, const fs::path& outDir, const std::vector<io::StudyCase>& cases, bool charts,
            const std::vector<std::string>& chartMeasures) {
  Measures m;
  const std::vector<Row> rows = readRows(s, outDir, cases, m);
  io::writeFileAtomic((outDir / "results.csv").string(), resultsCsv(s, cases, rows, m));
  std::vector<std::size_t> groupAxes;
  for (std::size_t j = 0; j < s.axes.size(); ++j)
    if (!s.axes[j].seed) groupAxes.push_back(j);
  const auto groups = seedGroups(cases, rows, groupAxes);
  io::writeFileAtomic((outDir / "summary.csv").string(), summaryCsv(s, cases, rows, m, groups, groupAxes));

  std::vector<std::string> missing, moving;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Row& r = rows[k];
    if (!finishedStatus(r.status) || !r.analysed)
      missing.push_back(fmt::format("{} ({}{})", cases[k].name, r.status, r.analysed ? "" : ", not analysed"));
    // A bed analysed while still moving: its measures are not those of a packing.
    if (const auto it = r.values.find("settled"); it != r.values.end() && it->second == 0.0)
      moving.push_back(cases[k].name);
  }
  std::cerr << fmt::format("{} of {} cases {}; results: {}, over the seeds: {}\n", cases.size() - missing.size(),
                           cases.size(), s.run.analyze ? "analysed" : "run", (outDir / "results.csv").string(),
                           (outDir / "summary.csv").string());
  printList("not finished ({}):\n", missing);
  printList("warning: not at rest when analysed ({}; results.csv: settled = 0):\n", moving);
  if (charts && !groups.empty()) drawCharts(outDir, chartMeasures);
  return missing.empty() ? 0 : 3;
}

}  // namespace cdem::app::sweep
