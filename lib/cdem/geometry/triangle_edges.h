#pragma once
// The edges of a triangle mesh, each with the triangles that use it: what the mesh readers'
// topology (holes, shared edges, orientation) and a mesh wall's features are found from.
#include <array>
#include <vector>

namespace cdem::geometry {

/// One use of an undirected edge (lo, hi), lo < hi, by corner `corner` of `triangle` (the
/// triangle's edge from that corner to the next).
struct EdgeUse {
  int lo, hi;
  int triangle;
  int corner;
  bool forward;  ///< the triangle runs lo -> hi
};

/// Every edge use, sorted by (lo, hi, triangle): the uses of one edge are neighbours, in
/// triangle order.
std::vector<EdgeUse> sortedEdgeUses(const std::vector<std::array<int, 3>>& triangles);

/// Calls f(first, last) for each run [first, last) of uses of the same edge.
template <class F>
void forEachEdge(const std::vector<EdgeUse>& uses, F&& f) {
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i + 1;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    f(i, j);
    i = j;
  }
}

}  // namespace cdem::geometry
