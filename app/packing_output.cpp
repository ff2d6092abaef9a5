#include "packing_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <spawn.h>
#include <sys/wait.h>
#include <filesystem>
#include <iostream>

#include "cdem/analysis/packing_json.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/vtk_frames.h"
#include "cdem/io/atomic_file.h"

extern char** environ;

namespace cdem::app {

namespace {

namespace fs = std::filesystem;

}  // namespace

fs::path executableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// Debian's interpreter first: python3-matplotlib installs for it, while a python3 earlier
// on PATH (a virtual environment, pyenv) may lack matplotlib. Run without a shell, so
// that no path needs quoting.
int runPlots(const fs::path& script, const fs::path& dir, const std::vector<std::string>& extra) {
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    if (python[0] == '/' && !fs::exists(python)) continue;
    std::vector<std::string> words = {python, script.string(), dir.string()};
    words.insert(words.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawnp(&pid, python, nullptr, nullptr, argv.data(), environ) != 0) continue;
    int status = 0;
    if (waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  }
  return 1;
}


namespace {

// Profiles and distributions as CSV, which the plot script reads. A sparse bin stays in,
// marked, so that a reader sees what was left out of the plots and why.
void writeCsvFiles(const analysis::PackingAnalysis& a, const fs::path& dir) {
  auto profileCsv = [](const char* x, const analysis::Profile& pr) {
    std::string out = fmt::format("{},solid_fraction,standard_error,particles,sparse\n", x);
    for (std::size_t i = 0; i < pr.x.size(); ++i)
      out += fmt::format("{:.4f},{:.5f},{:.5f},{},{}\n", pr.x[i], pr.solidFraction[i], pr.standardError[i],
                         pr.particles[i], pr.sparse[i]);
    return out;
  };
  std::string order = "distance_from_wall_d,particles,p2_vertical_1,p2_vertical_2,p2_vertical_3,"
                      "p2_wall_1,p2_wall_2,p2_wall_3,p2_vertical_1_error,p2_vertical_2_error,"
                      "p2_vertical_3_error,p2_wall_1_error,p2_wall_2_error,p2_wall_3_error,sparse,order,order_error,"
                      "mechanical_coordination,mechanical_coordination_error,contacts,fabric_anisotropy,"
                      "fabric_anisotropy_error\n";
  auto csvNumber = [](double x) { return std::isfinite(x) ? fmt::format("{:.5f}", x) : std::string("nan"); };
  for (const analysis::OrderBin& b : a.orderRadial)
    order += fmt::format("{:.4f},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                         b.x, b.particles, b.vertical[0], b.vertical[1], b.vertical[2], b.wall[0], b.wall[1],
                         b.wall[2], csvNumber(b.verticalError[0]), csvNumber(b.verticalError[1]),
                         csvNumber(b.verticalError[2]), csvNumber(b.wallError[0]), csvNumber(b.wallError[1]),
                         csvNumber(b.wallError[2]), b.sparse ? 1 : 0, csvNumber(b.order), csvNumber(b.orderError),
                         csvNumber(b.mechanicalCoordination), csvNumber(b.mechanicalCoordinationError), b.contacts,
                         csvNumber(b.anisotropy), csvNumber(b.anisotropyError));
  std::string coordination = "contacts,particles,fraction\n";
  for (std::size_t k = 0; k < a.coordinationHistogram.size(); ++k)
    coordination += fmt::format("{},{},{:.5f}\n", k, a.coordinationHistogram[k],
                                a.coordinationHistogram[k] / static_cast<double>(std::max(a.particles, 1)));
  io::writeFileAtomic((dir / "radial_fraction.csv").string(), profileCsv("distance_from_wall_d", a.radial));
  io::writeFileAtomic((dir / "axial_fraction.csv").string(), profileCsv("height_d", a.axial));
  io::writeFileAtomic((dir / "radial_order.csv").string(), order);
  io::writeFileAtomic((dir / "coordination.csv").string(), coordination);
  std::string forces = "force_over_mean,density\n";
  for (std::size_t k = 0; k < a.fabric.forceBins.size(); ++k)
    forces += fmt::format("{:.3f},{:.6g}\n", a.fabric.forceBins[k], a.fabric.forceDensity[k]);
  io::writeFileAtomic((dir / "normal_forces.csv").string(), forces);
}

// ParaView: the particles with the measures as fields, the contacts and the walls.
void writeParaViewFiles(const World& world, const analysis::PackingAnalysis& a, const fs::path& dir) {
  const double time = world.scene().packing.time;
  std::vector<io::ParticleField> fields;
  auto field = [&](const std::string& name, auto&& value) {
    io::ParticleField f{name, {}};
    for (std::size_t i = 0; i < world.particles().size(); ++i) f.values.push_back(value(i));
    fields.push_back(std::move(f));
  };
  field("wall_contacts", [&](std::size_t i) { return static_cast<double>(a.wallContacts[i]); });
  for (std::size_t k = 0; k < 3; ++k) {
    field(fmt::format("p2_vertical_{}", k + 1), [&](std::size_t i) { return a.order[i].vertical[k]; });
    field(fmt::format("p2_wall_{}", k + 1), [&](std::size_t i) { return a.order[i].wall[k]; });
  }
  field("cubatic", [&](std::size_t i) { return a.order[i].cubatic; });
  field("distance_from_wall_d", [&](std::size_t i) { return a.order[i].wallDistance / a.meanDiameter; });
  io::writeParticlesVtp((dir / "particles.vtp").string(), world.particles(), world.shapes(),
                        a.coordination, time, fields);
  io::writeContactsVtp((dir / "contacts.vtp").string(), world.particles(), world.contacts(),
                       time);
  io::writeWallsVtp((dir / "walls.vtp").string(), world.scene(), world.particles(), world.time());
}

std::string plusMinus(double x) { return std::isfinite(x) ? fmt::format(" ± {:.3f}", x) : std::string(); }

// The bed's measures as the command prints them: the solid fraction, the coordination, the
// contacts and the order.
void printSummary(const std::string& packingPath, const SceneDef& scene, const analysis::PackingAnalysis& a) {
  const std::string core =
      a.coreMeasured ? fmt::format("core {:.4f} ± {:.4f}", a.coreSolidFraction, a.coreStandardError)
                     : "core not measured: " + a.coreReason;
  std::cerr << fmt::format(
      "{}: {} particles, d = {:.4g} m, bed top {:.4g} m ({:.1f} d)\n"
      "  solid fraction: {}; overall {:.4f}\n"
      "  coordination: {:.3f} particle contacts and {:.3f} wall contacts per particle\n"
      "  contacts: {} face-face, {} edge-face, {} edge-edge, {} point\n"
      "  P2 vertical [{:.3f}, {:.3f}, {:.3f}], wall [{:.3f}, {:.3f}, {:.3f}], cubatic {:.3f}\n",
      packingPath, a.particles, a.meanDiameter, a.bedTop, a.bedTop / a.meanDiameter, core,
      a.overallSolidFraction, a.meanCoordination, a.wallContactsPerParticle, a.contactTypes.faceFace,
      a.contactTypes.edgeFace, a.contactTypes.edgeEdge, a.contactTypes.point, a.p2Vertical[0],
      a.p2Vertical[1], a.p2Vertical[2], a.p2Wall[0], a.p2Wall[1], a.p2Wall[2], a.cubatic);
  if (!a.cylindrical)
    std::cerr << fmt::format("  measured inside the walls ({}){}\n",
                             a.wallTriangles > 0 ? fmt::format("{} triangles of [[wall]] meshes", a.wallTriangles)
                                                 : std::string("the [[plane]]s"),
                             a.particlesOutside > 0
                                 ? fmt::format("; {} particles outside them are not bed", a.particlesOutside)
                                 : std::string());
  const analysis::ContactFabric& f = a.fabric;
  std::cerr << fmt::format("  load-bearing: {:.3f}{} contacts per particle without the {:.1f} % rattlers (< {} "
                           "contacts); fabric anisotropy {:.3f}{}, eigenvalues [{:.3f}, {:.3f}, {:.3f}]; normal "
                           "forces: mean {:.3g} N, spread {:.3f} of it\n",
                           f.mechanicalCoordination, plusMinus(f.mechanicalCoordinationError), 100.0 * f.rattlerFraction,
                           analysis::loadBearingContacts(scene), f.anisotropy, plusMinus(f.anisotropyError), f.eigenvalues(0), f.eigenvalues(1),
                           f.eigenvalues(2), f.meanNormalForce, f.forceSpread);
}

// Each shape's measures, whether the bed was at rest, and the radial profile's sparse bins.
void printDetails(const analysis::PackingAnalysis& a, const analysis::PackingOptions& o) {
  const std::string radialReason = analysis::radialProfileReason(a);
  for (const analysis::ShapeMeasures& m : a.byShape)
    std::cerr << fmt::format("  {}: {} particles, coordination {:.3f}{}, P2 vertical [{:.3f}, {:.3f}, {:.3f}], "
                             "{}{}\n",
                             m.shape, m.particles, m.meanCoordination, plusMinus(m.coordinationError), m.p2Vertical[0],
                             m.p2Vertical[1], m.p2Vertical[2],
                             m.orderKind == analysis::OrderKind::None
                                 ? std::string("no axis to order")
                                 : fmt::format("{} order {:.3f}", analysis::orderKindName(m.orderKind), m.order),
                             m.orderKind == analysis::OrderKind::None ? "" : plusMinus(m.orderError));
  const analysis::BedState& st = a.state;
  std::cerr << fmt::format("  at rest: {} (kinetic energy {:.2g} of sum(m g d), below {:.2g}; largest speed {:.2g} "
                           "sqrt(g d), below {:.2g}){}\n",
                           st.settled ? "yes" : "no", st.energyRatio, st.energyLimit, st.speedRatio, st.speedLimit,
                           st.runStatus.empty() ? "" : "; the run ended " + st.runStatus);
  if (!st.warning.empty()) std::cerr << "warning: " << st.warning << "\n";
  if (!radialReason.empty()) {
    std::cerr << "  radial profiles: not measured (they span the core's height)\n";
  } else {
    const auto sparse = std::count(a.radial.sparse.begin(), a.radial.sparse.end(), 1);
    // The sparse bins are the thin shells near the axis, farthest from the wall: within
    // which distance of the farthest point.
    double within = 0;
    const double reach = a.wallReach / a.meanDiameter;
    for (std::size_t i = 0; i < a.radial.x.size(); ++i)
      if (a.radial.sparse[i]) within = std::max(within, reach - a.radial.x[i] + 0.5 * o.binWidth);
    if (sparse > 0)
      std::cerr << fmt::format("  radial profile: {} of {} bins, within {:.2f} d of the {}, are reached by fewer "
                               "than {} particles; marked sparse and left out of the plots\n",
                               sparse, a.radial.x.size(), within,
                               a.cylindrical ? "axis" : "point farthest from the walls", o.minBinParticles);
  }
}

void drawPlots(const fs::path& dir) {
  const fs::path script = executableDir() / "plot_packing.py";
  if (!fs::exists(script))
    std::cerr << "warning: plot_packing.py is not beside the cdem executable; no plots\n";
  else if (runPlots(script, dir) != 0)
    std::cerr << "warning: the plots need python3 with matplotlib (Debian: python3-matplotlib); "
                 "the CSV files are written\n";
}

}  // namespace

int analyzeCommand(const std::string& packingPath, const std::string& outDir,
                   const AnalyzeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Model model = io::loadModel(packingPath);
  if (!model.scene.vessel.present && model.scene.planes.empty() && model.scene.meshWalls.empty())
    throw InputError(packingPath, 0, 0, "cdem analyze measures a packing inside its walls; this scene has "
                                        "no [vessel], [[plane]] or [[wall]]");
  if (!model.scene.packing.present)
    std::cerr << "warning: " << packingPath << " has no [packing] table: analysing the "
              << "scene's initial state, not a settled packing (a run writes packing.toml)\n";
  const World world(std::move(model));
  const analysis::PackingAnalysis a = analysis::analyzePacking(world, options.packing);
  fs::create_directories(outDir);
  const fs::path dir(outDir);
  writeCsvFiles(a, dir);
  io::writeFileAtomic((dir / "analysis.json").string(), analysis::analysisJson(world, a, options.packing, packingPath));
  writeParaViewFiles(world, a, dir);
  printSummary(packingPath, world.scene(), a);
  printDetails(a, options.packing);
  if (options.plots) drawPlots(dir);
  std::cerr << fmt::format("  {:.1f} s; results in {}\n",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                           outDir);
  return 0;
}

CLI::App* addAnalyzeCommand(CLI::App& app, AnalyzeArgs& args) {
  CLI::App* analyze = app.add_subcommand(
      "analyze", "Measure a packing: solid fraction, profiles, order, coordination");
  analyze->add_option("packing", args.packingPath, "Packing file (packing.toml from a run) or scene")
      ->required();
  analyze->add_option("--out", args.outDir, "Output folder (default: analysis/ beside the packing)");
  analyze->add_option("--bottom", args.options.packing.bottomExclusion,
                      "Core: diameters left out at the bottom")->check(CLI::NonNegativeNumber);
  analyze->add_option("--wall", args.options.packing.wallExclusion,
                      "Core: diameters left out at the wall")->check(CLI::NonNegativeNumber);
  analyze->add_option("--top", args.options.packing.topExclusion,
                      "Core: diameters left out below the bed's top")->check(CLI::NonNegativeNumber);
  analyze->add_option("--samples", args.options.packing.samples,
                      "Sample points per solid-fraction estimate (standard error <= 0.5/sqrt(N))")
      ->check(CLI::Range(1000, 100000000));
  analyze->add_option("--seed", args.options.packing.seed, "Seed of the sample points");
  analyze->add_option("--threads", args.options.packing.threads,
                      "Threads testing the sample points (default 1; 0 = all cores; the same answer on any)")
      ->check(CLI::Range(0, 1024));
  analyze->add_flag("--no-plots", args.noPlots, "CSV, JSON and ParaView files only");
  return analyze;
}

int analyzeCommand(const AnalyzeArgs& args) {
  AnalyzeOptions options = args.options;
  options.plots = !args.noPlots;
  const std::string outDir = args.outDir.empty()
                                 ? (std::filesystem::path(args.packingPath).parent_path() / "analysis").string()
                                 : args.outDir;
  return analyzeCommand(args.packingPath, outDir, options);
}

}  // namespace cdem::app
