#include "cdem/io/json.h"

#include <fmt/format.h>

#include <cmath>

namespace cdem::io {

Json jsonNumber(double x, int digits) {
  if (!std::isfinite(x)) return nullptr;
  // Parsed back from its rounded text: the writer prints the shortest form of that double,
  // which is the rounded text itself.
  return std::stod(fmt::format("{:.{}g}", x, digits));
}

Json jsonDecimals(double x, int decimals) {
  if (!std::isfinite(x)) return nullptr;
  return std::stod(fmt::format("{:.{}f}", x, decimals));
}

Json jsonVector(const Vec3& v, int digits) {
  return Json::array({jsonNumber(v.x(), digits), jsonNumber(v.y(), digits), jsonNumber(v.z(), digits)});
}

Json jsonMatrix(const Mat3& m, int digits) {
  Json rows = Json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(jsonVector(m.row(r).transpose(), digits));
  return rows;
}

std::string jsonText(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

}  // namespace cdem::io
