#pragma once
// Shared by the packing-analysis tests.
#include <gtest/gtest.h>

#include "cdem/analysis/packing.h"

namespace cdem::test {

/// A scene of glass grains of one shape, without walls.
inline SceneDef glassScene(const ShapeDef& shape) {
  SceneDef s;
  s.sourceFile = "test";
  s.materials = {MaterialDef{"glass", 2500.0}};
  InteractionDef d;
  d.materialA = d.materialB = "glass";
  s.interactions = {d};
  s.shapes = {shape};
  return s;
}

/// The sample points are drawn in one sequence and counted as integers: two threads must
/// give `a`'s numbers, bit for bit.
inline void expectTheSameOnTwoThreads(const World& w, const analysis::PackingOptions& o,
                                      const analysis::PackingAnalysis& a) {
  analysis::PackingOptions two = o;
  two.threads = 2;
  const analysis::PackingAnalysis b = analysis::analyzePacking(w, two);
  EXPECT_EQ(b.overallSolidFraction, a.overallSolidFraction);
  EXPECT_EQ(b.coreSolidFraction, a.coreSolidFraction);
  EXPECT_EQ(b.radial.solidFraction, a.radial.solidFraction);
  EXPECT_EQ(b.axial.solidFraction, a.axial.solidFraction);
}

}  // namespace cdem::test
