// `cdem sweep`: the command, its options, and the order of its parts (sweep_cases.h).
#include "sweep_command.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cdem/io/atomic_file.h"
#include "cdem/io/study_file.h"
#include "sweep_cases.h"

namespace cdem::app {

namespace fs = std::filesystem;
using sweep::csvField;
using sweep::readText;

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
  const io::Study s = io::readStudy(o.studyPath);
  // Absolute from here on: each case runs in this folder, and its scene names its own.
  const fs::path outDir = fs::absolute(o.outDir.empty() ? fs::path(s.outDir) : fs::path(o.outDir)).lexically_normal();
  const std::vector<io::StudyCase> cases = io::makeCases(s, outDir.string());
  if (o.collect) return sweep::collect(s, outDir, cases, !o.noCharts, o.chartMeasures);
  io::checkCases(s, cases, outDir.string());
  // A case's folder holds the results of its scene: a study edited since must not mix them.
  std::error_code ec;
  for (const io::StudyCase& c : cases) {
    const fs::path scene = outDir / "runs" / c.name / "scene.toml";
    if (fs::exists(scene, ec) && readText(scene.string()) != c.sceneText)
      throw InputError(s.path, 0, 0, fmt::format("case {}: {} holds another scene than the study now makes (the study "
                                                 "or its base changed): remove that folder to run the case anew, "
                                                 "or give --out another folder", c.name, scene.string()));
  }
  fs::create_directories(outDir / "runs", ec);
  if (ec) throw Error(fmt::format("cannot make the output folder '{}': {}", outDir.string(), ec.message()));
  std::string index = "index,case";
  for (const io::StudyAxis& a : s.axes) index += "," + csvField(a.name);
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
    sweep::writeSlurm(s, o, outDir, cases);
    return 0;
  }
  const sweep::Outcome r = sweep::runCases(s, outDir, cases, o.jobs);
  const int collected = sweep::collect(s, outDir, cases, !o.noCharts, o.chartMeasures);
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
