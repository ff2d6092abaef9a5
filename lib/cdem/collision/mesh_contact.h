#pragma once
// A body against a mesh wall's features (mesh_wall.h). A flat patch is touched as its plane
// is: the same support query and contact point as a [[plane]], so that a body on a floor of
// triangles has the plane's bits, however the floor is cut.
#include <vector>

#include "cdem/collision/mesh_wall.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"

namespace cdem::collision {

/// The patch's plane as a plane wall: free space where normal . x >= offset.
inline PlaneWall planeOf(const MeshWall::Patch& p) { return {p.normal, p.offset}; }

/// A patch triangle that `point` lies over (projected along the patch's normal), its edges
/// included to within `slack` (m); -1 when over none. The triangles `near` (a body's, from
/// TriangleTree::query) are looked at first, then the patch's in order, so that a large
/// patch costs its near triangles alone when the point lies over one of them: the answer
/// is -1 or not whatever `near` holds, and without it the lowest triangle id.
int triangleUnder(const MeshWall& wall, int patch, const Vec3& point, double slack,
                  const std::vector<int>* near = nullptr);

/// What a body does against one patch.
enum class PatchTouch {
  Apart,    ///< beyond `reach` of its plane (out.apartBy says by how much)
  Inside,   ///< touching, its contact point over the patch: `out` is collidePlane's answer
  Rim,      ///< a face across the patch's rim, its contact point beyond: moved onto the rim
  Outside,  ///< touching the plane, but beside the patch: the patch's edges decide
};

/// The body against patch `patch` of `wall`, as collidePlane against the patch's plane;
/// Inside when the contact point lies over one of the patch's triangles. A face lying
/// across the patch's rim with its contact point beyond it (a cube overhanging a table's
/// edge by more than half) is held at the patch's point nearest that contact point, at the
/// face's depth there: Rim. So the support moves to the rim, and the weight beyond it tips
/// the body, as statics says. A body touching a floor's plane beside the floor is Outside,
/// with no contact. A body whose centre is behind the plane has passed through the wall:
/// Apart (walls are one-sided). `near`: as for triangleUnder.
PatchTouch collidePatch(const Pose& body, const MeshWall& wall, int patch, double reach, ContactGeometry& out,
                        const ContactPointOptions& options = {}, const std::vector<int>* near = nullptr);

/// A wall feature touched: its key (MeshWall::patchFeature, edgeFeature, vertexFeature)
/// and the contact.
struct MeshHit {
  int feature = -1;
  ContactGeometry geometry;
};

/// A sphere against the wall's triangles `near` (every triangle whose box meets the
/// sphere's grown by `reach`, as TriangleTree::query gives them): one hit per feature it
/// touches within reach, by feature. A patch is touched as its plane (collidePatch). A
/// ridge, a rim or a vertex is touched at its point nearest the centre, only where that
/// point is nearer than the faces and edges beside it (the centre within the feature's
/// normal cone, strictly, so that a patch and its rim never both hold a contact). Grooves
/// and flat edges are never touched on their own: a sphere in a groove touches both faces,
/// or in a crease shallower than kShallowCrease the deeper alone (mergeShallowCreases).
void collideSphereWithMesh(const Pose& sphere, const MeshWall& wall, const std::vector<int>& near, double reach,
                           std::vector<MeshHit>& hits, const ContactPointOptions& options = {});

/// Any body against ridge or rim `edge`: the depth along the directions of the edge's
/// normal cone (from one face's normal round to the other's, or for a rim from the face's
/// round the outside to its back), n . a + h(-n) from support queries, least at n; touched
/// when that least depth lies strictly inside the cone, beyond -reach, and the body's
/// deepest point along -n projects onto the edge between its ends. The point is the middle
/// of the stretch of the edge the body's touching feature (a face, an edge, a point) covers,
/// midway through the overlap, so that a flat face across a ridge is held under its
/// middle. False for flat edges and grooves.
bool collideEdge(const Pose& body, const MeshWall& wall, int edge, double reach, ContactGeometry& out,
                 const ContactPointOptions& options = {});

/// Any body against corner `vertex` (convex, saddle or on the rim; never one inside a patch
/// or a hollow): the least depth n . p + h(-n) over every direction, from support queries
/// (seeds, then a compass search); touched when n lies strictly inside the corner's normal
/// cone (the directions away from every edge at it) and the depth beyond -reach, at the
/// corner, midway through the overlap. Elsewhere an edge or a face is as deep, and holds it.
bool collideVertex(const Pose& body, const MeshWall& wall, int vertex, double reach, ContactGeometry& out,
                   const ContactPointOptions& options = {});

/// Patches whose planes meet at less than this (rad) are one curved surface cut into facets
/// (a cylinder of 36 facets or more): a body in the shallow groove between two of them
/// overlaps both planes by nearly the same depth, and two contacts would press it about
/// twice as hard as the surface does, for as long as it lies over both.
constexpr double kShallowCrease = 10.0 * kPi / 180.0;

/// Of the patches' contacts in `hits` whose normals lie within kShallowCrease of each other,
/// the deepest alone (of equal depths, the first): as a body moves across such a crease its
/// contact passes from one facet to the next where the two are as deep, so that its force
/// keeps its size and turns by the crease's angle.
void mergeShallowCreases(const MeshWall& wall, std::vector<MeshHit>& hits);

/// Any body against the wall's triangles `near` (TriangleTree::query of its box grown by
/// `reach`): a sphere as collideSphereWithMesh; another shape touches patches
/// (collidePatch), ridges and rims (collideEdge) and corners (collideVertex), one hit per
/// feature, by feature; shallow creases merged (mergeShallowCreases), as for a sphere.
void collideWithMesh(const Pose& body, const MeshWall& wall, const std::vector<int>& near, double reach,
                     std::vector<MeshHit>& hits, const ContactPointOptions& options = {});

}  // namespace cdem::collision
