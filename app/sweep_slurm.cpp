// The cases as a Slurm job array: slurm.sh, one case a task, and parallel.txt for GNU parallel.
#include <fmt/format.h>

#include <iostream>

#include "cdem/io/atomic_file.h"
#include "sweep_cases.h"

namespace cdem::app::sweep {

namespace {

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

// The analysis of a run that left its packing, unless the study asks none.
std::string analysisLines(const io::Study& s, const CaseFiles& f) {
  if (!s.run.analyze) return "";
  return fmt::format(
      "if [ ! -f \"$dir/analysis/analysis.json\" ] && [ -f \"$dir/packing.toml\" ]; then\n"
      "  \"$CDEM\"{} > \"$dir/analysis.log\" 2>&1 || {{ echo \"$name: cdem analyze failed, see $dir/analysis.log\"; exit 3; }}\n"
      "fi\n",
      shellLine(s.run.analyzeArguments(f.dir.string())));
}

}  // namespace

void writeSlurm(const io::Study& s, const SweepOptions& o, const fs::path& outDir, const std::vector<io::StudyCase>& cases) {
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
      "{3}"
      "echo \"$name: $(sed -n 's/^  \"status\": \"\\(.*\\)\",$/\\1/p' \"$dir/report.json\")\"\n"
      "exit $rc\n",
      cases.size() - 1, shellLine(s.run.runArguments(f.dir.string(), true)), shellLine(s.run.runArguments(f.dir.string(), false)), analysisLines(s, f),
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

}  // namespace cdem::app::sweep
