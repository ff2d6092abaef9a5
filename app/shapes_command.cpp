#include "shapes_command.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "cdem/io/quoted.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/atomic_file.h"

namespace cdem::app {

namespace {

// Twelve digits: the mass properties are exact integrals (or converged to 1e-10), and a
// reader comparing them with closed forms should not be limited by the printout.
std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.12g}", x) : "null"; }

std::string vec(const Vec3& v) { return fmt::format("[{}, {}, {}]", num(v.x()), num(v.y()), num(v.z())); }

std::string meshJson(const analysis::ShapeRow& r, const std::string& pad) {
  if (!r.mesh.present) return "null";
  const MeshQualityDef& q = r.mesh;
  return fmt::format(
      "{{\n{0}  \"file\": {1},\n{0}  \"scale\": {2},\n{0}  \"triangles\": {3},\n"
      "{0}  \"degenerate_triangles\": {4},\n{0}  \"weld_tolerance_m\": {5},\n{0}  \"parts\": {6},\n"
      "{0}  \"misoriented_edges\": {7},\n{0}  \"mesh_volume_m3\": {8},\n{0}  \"hull_volume_m3\": {9},\n"
      "{0}  \"hull_ratio\": {10},\n{0}  \"extent_m\": {11},\n{0}  \"units\": {12}\n{0}}}",
      pad, io::quoted(r.meshFile), num(q.scale), q.triangles, q.degenerateTriangles, num(q.weldTolerance),
      q.parts, q.misorientedEdges, num(q.meshVolume), num(q.hullVolume), num(q.hullVolume / q.meshVolume),
      num(q.extent), io::quoted(q.units));
}

std::string countText(int n) { return n < 0 ? "null" : std::to_string(n); }

}  // namespace

CLI::App* addShapesCommand(CLI::App& app, ShapesOptions& options) {
  CLI::App* c = app.add_subcommand(
      "shapes", "List a scene's shapes as built: volume, centroid, principal moments and axes, "
                "sizes, surface mass ratio, mesh quality; write them as JSON");
  c->add_option("scene", options.scenePath, "Scene file (TOML)")->required();
  c->add_option("--out", options.outPath, "JSON file (default: shapes.json in the scene's output directory)");
  return c;
}

std::string shapeTableJson(const std::vector<analysis::ShapeRow>& rows, int indent) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const std::string in = pad + "    ";
  std::string out = "[";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const analysis::ShapeRow& r = rows[k];
    std::string materials = "[";
    for (std::size_t m = 0; m < r.materials.size(); ++m)
      materials += fmt::format("{}{{ \"name\": {}, \"density_kg_m3\": {}, \"mass_kg\": {}, "
                               "\"principal_moments_kg_m2\": {} }}",
                               m ? ", " : "", io::quoted(r.materials[m].material), num(r.materials[m].density),
                               num(r.materials[m].mass), vec(r.materials[m].moments));
    materials += "]";
    out += fmt::format(
        "{0}\n{1}  {{\n{2}\"name\": {3},\n{2}\"type\": {4},\n{2}\"kind\": {5},\n{2}\"volume_m3\": {6},\n"
        "{2}\"centroid_m\": {7},\n{2}\"principal_moments_per_mass_m2\": {8},\n"
        "{2}\"principal_axes\": [{9}, {10}, {11}],\n{2}\"rounding_m\": {12},\n"
        "{2}\"bounding_radius_m\": {13},\n{2}\"equivalent_diameter_m\": {14},\n{2}\"extents_m\": {20},\n"
        "{2}\"elongation\": {21},\n{2}\"flatness\": {22},\n{2}\"vertices\": {15},\n"
        "{2}\"faces\": {16},\n{2}\"surface_mass_ratio\": {17},\n{2}\"materials\": {18},\n{2}\"mesh\": {19}\n{1}  }}",
        k ? "," : "", pad, in, io::quoted(r.name), io::quoted(r.type), io::quoted(r.kind), num(r.volume),
        vec(r.centroid), vec(r.momentsPerMass), vec(r.axes.col(0)), vec(r.axes.col(1)), vec(r.axes.col(2)),
        num(r.rounding), num(r.boundingRadius), num(r.equivalentDiameter), countText(r.vertices),
        countText(r.faces), num(r.surfaceMassRatio), materials, meshJson(r, in), vec(r.extents), num(r.elongation),
        num(r.flatness));
  }
  return out + (rows.empty() ? "]" : "\n" + pad + "]");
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
  io::writeFileAtomic(out.string(), fmt::format("{{\n  \"scene\": {},\n  \"shapes\": {}\n}}\n",
                                                io::quoted(options.scenePath), shapeTableJson(rows, 2)));
  std::cerr << fmt::format("{}: {} shapes; JSON: {}\n", options.scenePath, rows.size(), out.string());
  return 0;
}

}  // namespace cdem::app
