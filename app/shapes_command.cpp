#include "shapes_command.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cdem/io/json.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/atomic_file.h"

namespace cdem::app {

namespace {

using io::Json;

// Twelve digits: the mass properties are exact integrals (or converged to 1e-10), and a
// reader comparing them with closed forms should not be limited by the printout.
Json num(double x) { return io::jsonNumber(x, 12); }
Json vec(const Vec3& v) { return io::jsonVector(v, 12); }
Json count(int n) { return n < 0 ? Json() : Json(n); }

Json meshJson(const analysis::ShapeRow& r) {
  if (!r.mesh.present) return nullptr;
  const MeshQualityDef& q = r.mesh;
  return {{"file", r.meshFile},
          {"scale", num(q.scale)},
          {"triangles", q.triangles},
          {"degenerate_triangles", q.degenerateTriangles},
          {"weld_tolerance_m", num(q.weldTolerance)},
          {"parts", q.parts},
          {"misoriented_edges", q.misorientedEdges},
          {"mesh_volume_m3", num(q.meshVolume)},
          {"hull_volume_m3", num(q.hullVolume)},
          {"hull_ratio", num(q.hullVolume / q.meshVolume)},
          {"extent_m", num(q.extent)},
          {"units", q.units}};
}

Json shapeJson(const analysis::ShapeRow& r) {
  Json materials = Json::array();
  for (const analysis::ShapeMaterial& m : r.materials)
    materials.push_back({{"name", m.material},
                         {"density_kg_m3", num(m.density)},
                         {"mass_kg", num(m.mass)},
                         {"principal_moments_kg_m2", vec(m.moments)}});
  return {{"name", r.name},
          {"type", r.type},
          {"kind", r.kind},
          {"volume_m3", num(r.volume)},
          {"centroid_m", vec(r.centroid)},
          {"principal_moments_per_mass_m2", vec(r.momentsPerMass)},
          {"principal_axes", Json::array({vec(r.axes.col(0)), vec(r.axes.col(1)), vec(r.axes.col(2))})},
          {"rounding_m", num(r.rounding)},
          {"bounding_radius_m", num(r.boundingRadius)},
          {"equivalent_diameter_m", num(r.equivalentDiameter)},
          {"extents_m", vec(r.extents)},
          {"elongation", num(r.elongation)},
          {"flatness", num(r.flatness)},
          {"vertices", count(r.vertices)},
          {"faces", count(r.faces)},
          {"surface_mass_ratio", num(r.surfaceMassRatio)},
          {"materials", materials},
          {"mesh", meshJson(r)}};
}

}  // namespace

CLI::App* addShapesCommand(CLI::App& app, ShapesOptions& options) {
  CLI::App* c = app.add_subcommand(
      "shapes", "List a scene's shapes as built: volume, centroid, principal moments and axes, "
                "sizes, surface mass ratio, mesh quality; write them as JSON");
  c->add_option("scene", options.scenePath, "Scene file (TOML)")->required();
  c->add_option("--out", options.outPath, "JSON file (default: shapes.json in the scene's output directory)");
  return c;
}

io::Json shapeTableJson(const std::vector<analysis::ShapeRow>& rows) {
  Json out = Json::array();
  for (const analysis::ShapeRow& r : rows) out.push_back(shapeJson(r));
  return out;
}

int shapesCommand(const ShapesOptions& options) {
  const Model model = io::loadModel(options.scenePath);
  for (const std::string& w : model.scene.warnings) std::cerr << "warning: " << w << "\n";
  const std::vector<analysis::ShapeRow> rows = analysis::shapeTable(model.scene, model.shapes);

  std::cout << fmt::format("{:<16} {:<11} {:<10} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9} {:>9} {:>6} {:>6} {:>9} "
                           "{:>7} {:>4}\n",
                           "shape", "type", "kind", "V (m^3)", "I1/m", "I2/m", "I3/m (m^2)", "rounding",
                           "R_bound", "d_eq (m)", "I/L", "S/I", "core v/f", "m_surf", "mats");
  for (const analysis::ShapeRow& r : rows)
    std::cout << fmt::format("{:<16} {:<11} {:<10} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {:>9.3g} {:>9.4g} {:>9.4g} "
                             "{:>6.3f} {:>6.3f} {:>9} {:>7.4f} {:>4}\n",
                             r.name, r.type, r.kind, r.volume, r.momentsPerMass.x(), r.momentsPerMass.y(),
                             r.momentsPerMass.z(), r.rounding, r.boundingRadius, r.equivalentDiameter, r.elongation,
                             r.flatness, r.vertices < 0 ? "curved" : fmt::format("{}/{}", r.vertices, r.faces),
                             r.surfaceMassRatio, r.materials.size());
  std::cout << "V: volume; I1/m..I3/m: principal moments per unit mass; R_bound: bounding radius about the "
               "centroid;\nd_eq: diameter of the sphere of the same volume; I/L (elongation) and S/I (flatness): "
               "ratios of the extents\nalong the principal axes, S <= I <= L; core v/f: vertices and faces of the "
               "polytope the rounding is swept\nover (a mesh's convex hull, moved in by the rounding: cut corners "
               "can add vertices); m_surf: the least\nfraction of the mass a surface point presents to a contact "
               "(1 for a sphere, 1/4 for a sharp cube's corner),\nwhich sets the shortest contact; mats: materials "
               "used with it.\n";
  // The frames and the masses, for the shapes that have them.
  for (const analysis::ShapeRow& r : rows) {
    if (!r.centroid.isZero() || !r.axes.isIdentity(1e-12)) {
      const Mat3& a = r.axes;
      std::cout << fmt::format("{}: centroid [{:.4g}, {:.4g}, {:.4g}] m; principal axes [{:.3f}, {:.3f}, {:.3f}], "
                               "[{:.3f}, {:.3f}, {:.3f}], [{:.3f}, {:.3f}, {:.3f}] (input frame)\n",
                               r.name, r.centroid.x(), r.centroid.y(), r.centroid.z(), a(0, 0), a(1, 0), a(2, 0),
                               a(0, 1), a(1, 1), a(2, 1), a(0, 2), a(1, 2), a(2, 2));
    }
    for (const analysis::ShapeMaterial& m : r.materials)
      std::cout << fmt::format("{}: of {} ({:g} kg/m^3): mass {:.4g} kg, principal moments [{:.4g}, {:.4g}, {:.4g}] kg m^2\n",
                               r.name, m.material, m.density, m.mass, m.moments.x(), m.moments.y(), m.moments.z());
    if (r.mesh.present) {
      const MeshQualityDef& q = r.mesh;
      std::cout << fmt::format("{}: mesh {}: {} triangles ({} degenerate, dropped), {} part{}, {} misoriented edges, "
                               "hull / mesh volume {:.5f}; units {}\n",
                               r.name, r.meshFile, q.triangles, q.degenerateTriangles, q.parts, q.parts == 1 ? "" : "s",
                               q.misorientedEdges, q.hullVolume / q.meshVolume, q.units);
    }
  }

  const std::filesystem::path out = options.outPath.empty()
                                        ? std::filesystem::path(model.scene.outputDirectory) / "shapes.json"
                                        : std::filesystem::path(options.outPath);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  io::writeFileAtomic(out.string(), io::jsonText(Json{{"scene", options.scenePath}, {"shapes", shapeTableJson(rows)}}));
  std::cerr << fmt::format("{}: {} shapes; JSON: {}\n", options.scenePath, rows.size(), out.string());
  return 0;
}

}  // namespace cdem::app
