#pragma once
// Reading .vtp files back with VTK's own reader, for checks of written output (tests,
// tools) by code that does not link VTK itself.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cdem/common.h"

namespace cdem::io {

/// A data array: `components` values per cell (or point), cell-major.
struct VtpArray {
  int components = 0;
  std::vector<double> values;
};

/// What a .vtp file holds.
struct VtpContents {
  std::vector<Vec3> points;                  ///< m
  std::int64_t cells = 0;                    ///< polygons + lines + vertices + strips
  std::vector<int> cellSizes;                ///< points per cell, in cell order
  std::map<std::string, VtpArray> cellData;  ///< by array name
  std::map<std::string, VtpArray> pointData; ///< by array name, one tuple per point
  std::map<std::string, VtpArray> fieldData; ///< by array name (e.g. TimeValue)
};

/// Reads a .vtp file (any encoding and compression VTK writes).
/// Throws cdem::Error if it cannot be read.
VtpContents readVtp(const std::string& path);

}  // namespace cdem::io
