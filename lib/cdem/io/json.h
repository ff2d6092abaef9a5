#pragma once
// The JSON files cdem writes and reads (reports, analyses, shape tables, benchmarks) go
// through one library, nlohmann's: its objects keep the order their members were set in.
#include <nlohmann/json.hpp>

#include <string>

#include "cdem/common.h"

namespace cdem::io {

using Json = nlohmann::ordered_json;

/// x rounded to `digits` significant digits, which is what a measure is worth; null when it
/// is not finite (JSON has no NaN or infinity).
Json jsonNumber(double x, int digits = 6);
/// x rounded to `decimals` places after the point; null when it is not finite.
Json jsonDecimals(double x, int decimals);
/// [x, y, z], each as jsonNumber.
Json jsonVector(const Vec3& v, int digits = 6);
/// Rows of a matrix, each as jsonNumber.
Json jsonMatrix(const Mat3& m, int digits = 6);

/// A file's text: two spaces a level and a closing newline. Bytes that are not UTF-8 (a
/// path, say) are written as U+FFFD instead of failing.
std::string jsonText(const Json& j);

}  // namespace cdem::io
