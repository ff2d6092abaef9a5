#include "packing_output.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <spawn.h>
#include <sys/wait.h>
#include <filesystem>
#include <iostream>

#include "cdem/io/quoted.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/vtk_frames.h"
#include "cdem/io/atomic_file.h"

extern char** environ;

namespace cdem::app {

namespace {

namespace fs = std::filesystem;

std::string jsonNumber(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : "null"; }

std::string jsonArray(const std::array<double, 3>& v) {
  return fmt::format("[{}, {}, {}]", jsonNumber(v[0]), jsonNumber(v[1]), jsonNumber(v[2]));
}

template <class T, class F>
std::string jsonList(const std::vector<T>& xs, F&& item) {
  std::string out = "[";
  for (std::size_t i = 0; i < xs.size(); ++i) out += (i ? ", " : "") + item(xs[i]);
  return out + "]";
}

/// Folder of the running executable, where the build puts plot_packing.py beside it.
fs::path executableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

/// Debian's interpreter first: python3-matplotlib installs for it, while a python3 earlier
/// on PATH (a virtual environment, pyenv) may lack matplotlib. Run without a shell, so
/// that no path needs quoting.
int runPlots(const fs::path& script, const fs::path& dir) {
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    if (python[0] == '/' && !fs::exists(python)) continue;
    std::string a0 = python, a1 = script.string(), a2 = dir.string();
    char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
    pid_t pid = 0;
    if (posix_spawnp(&pid, python, nullptr, nullptr, argv, environ) != 0) continue;
    int status = 0;
    if (waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  }
  return 1;
}

}  // namespace

std::string packingSummaryJson(const World& world, const analysis::PackingAnalysis& a,
                               const analysis::PackingOptions& o, int indent) {
  int wallContacts = 0;
  for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;
  const int particleContacts = static_cast<int>(world.contacts().size()) - wallContacts;
  const analysis::ContactTypes& t = a.contactTypes;
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  return fmt::format(
      "{{\n{0}  \"particles\": {1},\n{0}  \"bed_top_m\": {2:.6g},\n{0}  \"mean_diameter_m\": {3:.6g},\n"
      "{0}  \"overall_solid_fraction\": {4:.5f},\n{0}  \"core_solid_fraction\": {5},\n"
      "{0}  \"core_standard_error\": {6},\n{0}  \"core_excludes_diameters\": "
      "{{ \"bottom\": {7:g}, \"wall\": {8:g}, \"top\": {9:g} }},\n"
      "{0}  \"mean_coordination\": {10:.4f},\n{0}  \"wall_contacts_per_particle\": {11:.4f},\n"
      "{0}  \"particle_contacts\": {12},\n{0}  \"wall_contacts\": {13},\n"
      "{0}  \"contact_types\": {{ \"face_face\": {14}, \"edge_face\": {15}, \"edge_edge\": {16}, "
      "\"point\": {17} }},\n{0}  \"p2_vertical\": {18},\n{0}  \"p2_wall\": {19},\n"
      "{0}  \"cubatic\": {20:.5f}\n{0}}}",
      pad, a.particles, a.bedTop, a.meanDiameter, a.overallSolidFraction,
      jsonNumber(a.coreSolidFraction), jsonNumber(a.coreStandardError), o.bottomExclusion,
      o.wallExclusion, o.topExclusion, a.meanCoordination, a.wallContactsPerParticle,
      particleContacts, wallContacts, t.faceFace, t.edgeFace, t.edgeEdge, t.point,
      jsonArray(a.p2Vertical), jsonArray(a.p2Wall), a.cubatic);
}

int analyzeCommand(const std::string& packingPath, const std::string& outDir,
                   const AnalyzeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Model model = io::loadModel(packingPath);
  if (!model.scene.vessel.present)
    throw InputError(packingPath, 0, 0, "cdem analyze measures a packing in a [vessel]; this "
                                        "scene has none");
  if (!model.scene.packing.present)
    std::cerr << "warning: " << packingPath << " has no [packing] table: analysing the "
              << "scene's initial state, not a settled packing (a run writes packing.toml)\n";
  const World world(std::move(model));
  const SceneDef& scene = world.scene();
  const std::string& source = scene.packing.source;
  const std::string& status = scene.packing.status;
  const double time = scene.packing.time;
  const analysis::PackingAnalysis a = analysis::analyzePacking(world, options.packing);
  fs::create_directories(outDir);
  const fs::path dir(outDir);

  // Profiles and distributions as CSV, which the plot script reads.
  std::string radial = "distance_from_wall_d,solid_fraction\n";
  for (std::size_t i = 0; i < a.radial.x.size(); ++i)
    radial += fmt::format("{:.4f},{:.5f}\n", a.radial.x[i], a.radial.solidFraction[i]);
  std::string axial = "height_d,solid_fraction\n";
  for (std::size_t i = 0; i < a.axial.x.size(); ++i)
    axial += fmt::format("{:.4f},{:.5f}\n", a.axial.x[i], a.axial.solidFraction[i]);
  std::string order = "distance_from_wall_d,particles,p2_vertical_1,p2_vertical_2,p2_vertical_3,"
                      "p2_wall_1,p2_wall_2,p2_wall_3\n";
  for (const analysis::OrderBin& b : a.orderRadial)
    order += fmt::format("{:.4f},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f}\n", b.x, b.particles,
                         b.vertical[0], b.vertical[1], b.vertical[2], b.wall[0], b.wall[1], b.wall[2]);
  std::string coordination = "contacts,particles,fraction\n";
  for (std::size_t k = 0; k < a.coordinationHistogram.size(); ++k)
    coordination += fmt::format("{},{},{:.5f}\n", k, a.coordinationHistogram[k],
                                a.coordinationHistogram[k] / static_cast<double>(std::max(a.particles, 1)));
  io::writeFileAtomic((dir / "radial_fraction.csv").string(), radial);
  io::writeFileAtomic((dir / "axial_fraction.csv").string(), axial);
  io::writeFileAtomic((dir / "radial_order.csv").string(), order);
  io::writeFileAtomic((dir / "coordination.csv").string(), coordination);

  const std::string json = fmt::format(
      "{{\n  \"packing\": {},\n  \"source\": {},\n  \"time_s\": {},\n  \"status\": {},\n"
      "  \"samples\": {},\n  \"summary\": {},\n"
      "  \"radial_profile\": {{ \"distance_from_wall_d\": {}, \"solid_fraction\": {} }},\n"
      "  \"axial_profile\": {{ \"height_d\": {}, \"solid_fraction\": {} }},\n"
      "  \"radial_order\": {},\n  \"coordination_histogram\": {}\n}}\n",
      io::quoted(packingPath), io::quoted(source), jsonNumber(time), io::quoted(status),
      options.packing.samples, packingSummaryJson(world, a, options.packing, 2),
      jsonList(a.radial.x, jsonNumber), jsonList(a.radial.solidFraction, jsonNumber),
      jsonList(a.axial.x, jsonNumber), jsonList(a.axial.solidFraction, jsonNumber),
      jsonList(a.orderRadial,
               [](const analysis::OrderBin& b) {
                 return fmt::format("{{ \"x\": {}, \"particles\": {}, \"p2_vertical\": {}, "
                                    "\"p2_wall\": {} }}",
                                    jsonNumber(b.x), b.particles, jsonArray(b.vertical), jsonArray(b.wall));
               }),
      jsonList(a.coordinationHistogram, [](int k) { return std::to_string(k); }));
  io::writeFileAtomic((dir / "analysis.json").string(), json);

  // ParaView: the measures as fields on each particle.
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
  io::writeWallsVtp((dir / "walls.vtp").string(), scene, world.particles());

  std::cerr << fmt::format(
      "{}: {} particles, d = {:.4g} m, bed top {:.4g} m ({:.1f} d)\n"
      "  solid fraction: core {} ± {}, overall {:.4f}\n"
      "  coordination: {:.3f} particle contacts and {:.3f} wall contacts per particle\n"
      "  contacts: {} face-face, {} edge-face, {} edge-edge, {} point\n"
      "  P2 vertical [{:.3f}, {:.3f}, {:.3f}], wall [{:.3f}, {:.3f}, {:.3f}], cubatic {:.3f}\n",
      packingPath, a.particles, a.meanDiameter, a.bedTop, a.bedTop / a.meanDiameter,
      jsonNumber(a.coreSolidFraction), jsonNumber(a.coreStandardError), a.overallSolidFraction,
      a.meanCoordination, a.wallContactsPerParticle, a.contactTypes.faceFace,
      a.contactTypes.edgeFace, a.contactTypes.edgeEdge, a.contactTypes.point, a.p2Vertical[0],
      a.p2Vertical[1], a.p2Vertical[2], a.p2Wall[0], a.p2Wall[1], a.p2Wall[2], a.cubatic);

  if (options.plots) {
    const fs::path script = executableDir() / "plot_packing.py";
    if (!fs::exists(script))
      std::cerr << "warning: plot_packing.py is not beside the cdem executable; no plots\n";
    else if (runPlots(script, dir) != 0)
      std::cerr << "warning: the plots need python3 with matplotlib (Debian: python3-matplotlib); "
                   "the CSV files are written\n";
  }
  std::cerr << fmt::format("  {:.1f} s; results in {}\n",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                           outDir);
  return 0;
}

}  // namespace cdem::app
