#include "view_command.h"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "cdem/common.h"

extern char** environ;

namespace cdem::app {

namespace fs = std::filesystem;

namespace {

// A program on PATH, or "".
std::string onPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return "";
}

// Debian's python3-paraview conflicts with python3-vtk9, which the build needs, so `make
// deps` unpacks it into the build tree instead of installing it: ParaView's programs find it
// through PYTHONPATH. CDEM_PARAVIEW_PYTHON chooses another folder.
bool addParaViewPython() {
  std::vector<std::string> dirs;
  if (const char* own = std::getenv("CDEM_PARAVIEW_PYTHON")) dirs.push_back(own);
#ifdef CDEM_PARAVIEW_PYTHON_DIR
  dirs.push_back(CDEM_PARAVIEW_PYTHON_DIR);
#endif
  for (const std::string& d : dirs) {
    std::error_code ec;
    if (d.empty() || !fs::is_directory(fs::path(d) / "paraview", ec)) continue;
    const char* old = std::getenv("PYTHONPATH");
    setenv("PYTHONPATH", (old && *old ? d + ":" + old : d).c_str(), 1);
    return true;
  }
  return false;
}

int runAndWait(std::vector<std::string> words) {
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (rc != 0) throw Error(fmt::format("cannot start {}: {}", words[0], std::strerror(rc)));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

CLI::App* addViewCommand(CLI::App& app, ViewOptions& options) {
  CLI::App* c = app.add_subcommand(
      "view", "Show a run's frames in ParaView (each particle as its shape), or draw the last "
              "one into a PNG without a window");
  c->add_option("run", options.runDir, "A run's output folder (it holds view.py and series.pvd)")->required();
  c->add_option("--png", options.pngPath, "Draw the last frame into this PNG file (1280 x 960) instead");
  return c;
}

int viewCommand(const ViewOptions& o) {
  const fs::path script = fs::absolute(fs::path(o.runDir) / "view.py");
  std::error_code ec;
  if (!fs::is_regular_file(script, ec))
    throw InputError(o.runDir, 0, 0,
                     "no view.py here: give the output folder of a run (`cdem run` writes view.py "
                     "beside series.pvd)");
  const bool image = !o.pngPath.empty();
  const std::string program = onPath(image ? "pvbatch" : "paraview");
  if (program.empty())
    throw Error(fmt::format("{} is not on PATH: install Debian's paraview (`make deps` does), or with "
                            "a ParaView of your own run `{}`",
                            image ? "pvbatch" : "paraview",
                            image ? "pvbatch " + script.string() + " --png FILE"
                                  : "paraview --script=" + script.string()));
  const bool found = addParaViewPython();
  const std::string hint = found ? "" : "; no ParaView Python modules were found: `make deps` unpacks them into "
                                        "build/paraview-python, or set CDEM_PARAVIEW_PYTHON to their folder";
  if (!image) return runAndWait({program, "--script=" + script.string()});

  const fs::path png = fs::absolute(o.pngPath);
  std::vector<std::string> words = {program, script.string(), "--png", png.string()};
  // Debian's ParaView draws through GLX only: without a display, in a virtual one.
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    const std::string xvfb = onPath("xvfb-run");
    if (xvfb.empty())
      throw Error("no X display, and no xvfb-run to give pvbatch a virtual one: install Debian's xvfb "
                  "and xauth (`make deps` does), or run this where a display is");
    words.insert(words.begin(), {xvfb, "-a", "-s", "-screen 0 1280x960x24"});
  }
  fs::remove(png, ec);
  int rc = 0;
  // A virtual display started just after another one can lose its socket to the old
  // server's exit: a second and third try.
  for (int attempt = 0; attempt < 3; ++attempt) {
    rc = runAndWait(words);
    if (rc == 0 && fs::is_regular_file(png, ec)) break;
  }
  if (rc != 0 || !fs::is_regular_file(png, ec))
    throw Error(fmt::format("{} did not draw {} (exit {}); its messages are above{}", program, png.string(), rc, hint));
  std::cerr << fmt::format("{}: the last frame of {}\n", png.string(), (fs::path(o.runDir) / "series.pvd").string());
  return 0;
}

}  // namespace cdem::app
