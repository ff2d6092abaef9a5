// The statics suite's table: the comfortable scene files and the built near-limit cases, and
// the contact-point methods the suite compares.
#include <fmt/format.h>

#include <algorithm>

#include "cdem/validation/statics_scenes.h"

namespace cdem::validation {

namespace {
using namespace detail;

constexpr double kMargin = 0.5;           // deg on either side of an angle threshold
constexpr double kSceneMotionLimit = 0.02;  // a comfortable slide's or stop's relative error
// 0.5 deg past the friction angle, the acceleration is a hundredth of g: the same error of
// the friction force is about fifteen times as large against it as against the comfortable
// slide's (0.16 g).
constexpr double kLimitSlideLimit = 0.05;

StaticsCase sceneCase(const std::string& sceneDir, const std::string& name, Outcome o) {
  StaticsCase c;
  c.name = name;
  c.family = "scene";
  c.sceneFile = sceneDir + "/" + name + ".toml";
  c.outcome = o;
  if (o == Outcome::Slide || o == Outcome::Stop) c.tolerance = kSceneMotionLimit;
  return c;
}

StaticsCase builtCase(std::string name, std::string family, double parameter, Outcome o, double value,
                      double threshold, std::string quantity) {
  StaticsCase c;
  c.name = std::move(name);
  c.family = std::move(family);
  c.parameter = parameter;
  c.outcome = o;
  if (o == Outcome::Slide) c.tolerance = kLimitSlideLimit;
  c.value = value;
  c.threshold = threshold;
  c.quantity = std::move(quantity);
  return c;
}

}  // namespace

const char* outcomeName(Outcome o) {
  switch (o) {
    case Outcome::Stand: return "stand";
    case Outcome::Tip: return "tip";
    case Outcome::Slide: return "slide";
    case Outcome::Stop: return "stop";
    case Outcome::Settle: return "settle";
    case Outcome::Conserve: return "conserve";
    case Outcome::Rest: return "rest";
  }
  return "?";
}

std::vector<StaticsCase> comfortableCases(const std::string& sceneDir) {
  using O = Outcome;
  std::vector<StaticsCase> cases;
  for (const char* name : {"tower_cubes", "offset_cube", "cylinder_stack", "cylinder_side", "tet_on_plane",
                           "tet_on_tet", "incline_rest"})
    cases.push_back(sceneCase(sceneDir, name, O::Stand));
  cases.push_back(sceneCase(sceneDir, "incline_slide", O::Slide));
  cases.push_back(sceneCase(sceneDir, "incline_narrow", O::Stand));
  cases.push_back(sceneCase(sceneDir, "incline_tip", O::Tip));
  cases.push_back(sceneCase(sceneDir, "push_cube", O::Stop));
  cases.push_back(sceneCase(sceneDir, "cube_on_plane", O::Stand));
  return cases;
}

std::vector<double> limitStiffnesses() { return {5e-4, 1e-4, 2e-5}; }

std::vector<StaticsCase> limitCases() {
  using O = Outcome;
  std::vector<StaticsCase> cases;
  for (double ratio : {0.25, 0.5, 0.7, 1.0}) {
    const double tip = tipAngle(ratio), slide = slideAngle(kBlockFriction);
    const double threshold = std::min(tip, slide);
    const O above = tip < slide ? O::Tip : O::Slide;
    const std::string base = fmt::format("block_{}", ratio);
    cases.push_back(builtCase(base + "_below", "block", ratio, O::Stand, threshold - kMargin, threshold, "deg"));
    cases.push_back(builtCase(base + "_above", "block", ratio, above, threshold + kMargin, threshold, "deg"));
  }
  for (int cubes : {2, 3})
    for (double f : {0.97, 1.03})
      cases.push_back(builtCase(fmt::format("overhang{}_{}", cubes, f), "overhang", cubes, f < 1 ? O::Stand : O::Tip,
                                f, 1.0, "of the critical overhang"));
  for (double f : {0.8, 1.25})
    cases.push_back(builtCase(fmt::format("edge_to_face_{}", f), "edge_to_face", 0, O::Settle, f, 1.0,
                              "of the feature angle"));
  const double face = slideAngle(kFaceFriction);
  cases.push_back(builtCase("tilted_face_below", "tilted_face", 0, O::Stand, face - kMargin, face, "deg"));
  cases.push_back(builtCase("tilted_face_above", "tilted_face", 0, O::Slide, face + kMargin, face, "deg"));
  cases.push_back(builtCase("rocking_cube", "rocking", 0, O::Conserve, 0, 0, ""));
  cases.push_back(builtCase("rocking_tetrahedron", "rocking", 1, O::Conserve, 0, 0, ""));
  return cases;
}

std::vector<StaticsCase> impactCases() {
  using O = Outcome;
  return {builtCase("impact_cube", "impact", 0, O::Conserve, 0, 0, ""),
          builtCase("impact_tetrahedron", "impact", 1, O::Conserve, 0, 0, "")};
}

std::vector<ContactPointOptions> comparedMethods() {
  ContactPointOptions crowned, depth, area, epa, manifold;
  crowned.method = ContactPointMethod::Crowned;
  depth.method = area.method = ContactPointMethod::FaceCentroid;
  area.weight = CentroidWeight::Area;
  epa.method = ContactPointMethod::Epa;
  manifold.method = ContactPointMethod::BulletManifold;
  return {crowned, depth, area, epa, manifold};
}

std::string methodName(const ContactPointOptions& o) {
  switch (o.method) {
    case ContactPointMethod::FaceCentroid:
      return o.weight == CentroidWeight::Depth ? "face_centroid" : "face_centroid_area";
    case ContactPointMethod::Epa:
      return "epa";
    case ContactPointMethod::BulletManifold:
      return "bullet_manifold";
    case ContactPointMethod::Crowned:
      return "crowned";
  }
  return "?";
}

}  // namespace cdem::validation
