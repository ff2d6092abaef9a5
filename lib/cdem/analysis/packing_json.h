#pragma once
// A packing's analysis as JSON: the summary every run report holds, and the whole of
// analysis.json, which `cdem analyze` writes and the Python module's cdem.analyze returns.
#include <string>

#include "cdem/analysis/packing.h"
#include "cdem/io/json.h"

namespace cdem::analysis {

/// The scalar measures as a JSON object.
io::Json packingSummary(const World& world, const PackingAnalysis& a, const PackingOptions& o);

/// Why the radial profiles were not measured (they span the core's height), or "".
std::string radialProfileReason(const PackingAnalysis& a);

/// analysis.json's text: the packing's origin (its [packing] table: source scene, time, status),
/// the summary, the profiles with their standard errors and sparse bins, the order against
/// the wall distance and the coordination histogram. `packingPath` is the file measured
/// (the plots' title comes from the source scene, else from it).
std::string analysisJson(const World& world, const PackingAnalysis& a, const PackingOptions& o,
                         const std::string& packingPath);

}  // namespace cdem::analysis
