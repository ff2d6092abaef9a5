// The [[wall]]s of triangles in the step. Every particle near one touches its features
// (collision/mesh_contact.h); each contact is kept under its particle and feature, in one
// block per group of particles. Every process tests every particle against them, in the
// same order, after the shared forces: the walls are the same on every process, and so are
// the bits.
#include <algorithm>

#include "cdem/collision/mesh_contact.h"
#include "cdem/collision/triangle_box.h"
#include "cdem/world/world_impl.h"

namespace cdem {

namespace {

// A moving wall's contact found in its frame, into the world's.
void toWorldFrame(const WallMotion& motion, double t, ContactGeometry& g) {
  const Mat3 R = motion.turnAt(t).toRotationMatrix();
  g.normal = R * g.normal;
  g.point = motion.toWorld(t, g.point);
  g.rocking = R * g.rocking * R.transpose();
  g.springTilt = R * g.springTilt;
}

// Last step's record of particle p's contact with feature b, among p's records
// [from, to) of `old` (in feature order); else the record it moves on from: a touching
// contact with another feature of the same wall (b in [first, last)) that this step's
// `touched` features do not hold, nearest to `point` within `within` (m), not passed on
// already (`taken`, per record of p). So a body sliding from face to edge to face keeps its
// springs.
const StoredContact* historyOf(const StoreBlock& old, std::size_t from, std::size_t to, std::int32_t b,
                               std::int32_t first, std::int32_t last, const std::vector<std::int32_t>& touched,
                               const Vec3& point, double within, std::vector<std::uint8_t>& taken) {
  const auto begin = old.contacts.begin() + static_cast<std::ptrdiff_t>(from);
  const auto end = old.contacts.begin() + static_cast<std::ptrdiff_t>(to);
  const auto same = std::lower_bound(begin, end, b, [](const StoredContact& c, std::int32_t key) { return c.b < key; });
  if (same != end && same->b == b) return &*same;
  const StoredContact* best = nullptr;
  std::size_t bestAt = 0;
  double nearest = within * within;
  for (std::size_t k = from; k < to; ++k) {
    const StoredContact& c = old.contacts[k];
    if (c.b < first || c.b >= last || !c.touching || taken[k - from]) continue;
    if (std::binary_search(touched.begin(), touched.end(), c.b)) continue;
    const double d = (c.point - point).squaredNorm();
    if (d < nearest) {
      nearest = d;
      best = &c;
      bestAt = k - from;
    }
  }
  if (best) taken[bestAt] = 1;
  return best;
}

}  // namespace

void WorldImpl::stageMeshWalls() {
  if (meshWalls.empty()) return;
  ScopedStageTimer t(profile, Stage::Walls);
  const std::size_t groups = (particles.size() + kGroup - 1) / kGroup;
  meshStore.resize(groups);  // an insertion adds groups
  nextMeshStore.resize(groups);
  meshTallies.assign(groups, MeshTally{});
  meshNear.resize(particles.size());
  meshNearUntil.resize(particles.size(), 0.0);
  // A wall taken away at this step leaves with the energy its contacts' springs held at the
  // last one: work done on the bodies from outside, as the ledger counts it.
  if (stepping) ledger.external -= meshReleasing;
  meshReleasing = 0.0;
  const auto n = static_cast<std::int64_t>(groups);
#pragma omp parallel for schedule(static) num_threads(threadCount()) \
    if (static_cast<std::int64_t>(particles.size()) > kParallelMinPairs)
  for (std::int64_t g = 0; g < n; ++g) meshWallGroup(static_cast<std::size_t>(g), meshTallies[static_cast<std::size_t>(g)]);
  std::swap(meshStore, nextMeshStore);
  // In group order: the same sums on any thread count.
  for (const MeshTally& tally : meshTallies) {
    ledger.step += tally.energy;
    meshReleasing += tally.releasing;
    if (stepping) ledger.external += tally.wallWork;
    stats.centroidFallbacks += tally.fallbacks;
    if (distributed()) touchingCount += static_cast<std::size_t>(tally.touching);
    if (tally.deepest > maxOverlapRatio) {
      maxOverlapRatio = tally.deepest;
      maxOverlapA = tally.deepestA;
      maxOverlapB = tally.deepestB;
    }
  }
}

void WorldImpl::meshWallGroup(std::size_t g, MeshTally& tally) {
  const StoreBlock& old = meshStore[g];
  StoreBlock& out = nextMeshStore[g];
  out.clear();
  std::size_t from = 0;
  const std::size_t end = std::min(particles.size(), (g + 1) * kGroup);
  for (std::size_t i = g * kGroup; i < end; ++i) {
    std::size_t to = from;
    while (to < old.contacts.size() && static_cast<std::size_t>(old.contacts[to].a) == i) ++to;
    meshWallsOf(static_cast<ParticleId>(i), old, from, to, out, tally);
    from = to;
  }
}

void WorldImpl::meshWallsOf(ParticleId p, const StoreBlock& old, std::size_t from, std::size_t to, StoreBlock& out,
                            MeshTally& tally) {
  const auto i = static_cast<std::size_t>(p);
  // The triangles of the walls that stand still within the skin of its box when last looked
  // up hold all those within reach until its points have moved by the skin: its box lies
  // inside the one looked up. A moving wall's are looked up in its own frame every step.
  std::vector<NearTriangle>& cached = meshNear[i];
  const bool known = travel[i] + reach < meshNearUntil[i];
  if (known && cached.empty() && !anyMeshWallMoves) return;
  const Pose pose = poseOf(p);
  collision::Aabb box = tightBox(pose);
  box.lo -= Vec3::Constant(reach);
  box.hi += Vec3::Constant(reach);
  if (!known) lookUpNearTriangles(i, box);
  thread_local std::vector<int> near;
  thread_local std::vector<collision::MeshHit> hits;
  thread_local std::vector<std::int32_t> touched;
  thread_local std::vector<std::uint8_t> taken;
  taken.assign(to - from, 0);
  // The forces are those of the next time (as gravity's); the next step's after that.
  const double now = static_cast<double>(steps + 1) * dt, next = static_cast<double>(steps + (stepping ? 2 : 1)) * dt;
  auto it = cached.begin();
  for (std::size_t w = 0; w < meshWalls.size(); ++w) {
    const MeshWallInfo& wall = *meshWalls[w];
    near.clear();
    Pose local = pose;
    if (wall.motion.moving()) {
      // The body in the wall's frame, where its triangles stand as placed at t = 0.
      local.position = wall.motion.toPlaced(now, pose.position);
      local.orientation = wall.motion.turnAt(now).conjugate() * pose.orientation;
      collision::Aabb inWall = tightBox(local);
      inWall.lo -= Vec3::Constant(reach);
      inWall.hi += Vec3::Constant(reach);
      if (inWall.overlaps(wall.bounds)) wall.tree.query(inWall, near);
    } else {
      // Its triangles within reach, ascending: those the tree gives for `box` that meet the
      // box its skin around (none that does not meet `box` can touch the body).
      for (; it != cached.end() && static_cast<std::size_t>(it->wall) == w; ++it)
        if (box.overlaps(wall.boxes[static_cast<std::size_t>(it->triangle)])) near.push_back(it->triangle);
    }
    if (near.empty() || !wall.presentAt(now)) continue;
    collision::collideWithMesh(local, wall.mesh, near, reach, hits, scene.contactPoint);
    if (wall.motion.moving())
      for (collision::MeshHit& h : hits) toWorldFrame(wall.motion, now, h.geometry);
    const std::int32_t first = kMeshFeatureBase + wall.firstFeature;
    const std::int32_t last = first + wall.mesh.featureCount();
    touched.clear();
    for (const collision::MeshHit& h : hits) touched.push_back(first + h.feature);
    const MeshWallTouch touch{law(particles.material[i], wall.material), wall.motion, now, !wall.presentAt(next)};
    for (const collision::MeshHit& h : hits) {
      const std::int32_t b = first + h.feature;
      const StoredContact* before = historyOf(old, from, to, b, first, last, touched, h.geometry.point,
                                              particles.boundingRadius[i], taken);
      const StoredRef history =
          before ? StoredRef{before, &old.extras[static_cast<std::size_t>(before->extras)]} : StoredRef{};
      meshWallContact(p, b, h.geometry, history, touch, out, tally);
    }
  }
}

void WorldImpl::lookUpNearTriangles(std::size_t i, const collision::Aabb& box) {
  collision::Aabb wide = box;
  wide.lo -= Vec3::Constant(skin);
  wide.hi += Vec3::Constant(skin);
  std::vector<NearTriangle>& cached = meshNear[i];
  cached.clear();
  thread_local std::vector<int> found;
  for (std::size_t w = 0; w < meshWalls.size(); ++w) {
    const collision::MeshWall& mesh = meshWalls[w]->mesh;
    if (meshWalls[w]->motion.moving() || !wide.overlaps(meshWalls[w]->bounds)) continue;
    meshWalls[w]->tree.query(wide, found);
    // Only those that meet the box: of a fan of long triangles round a floor's centre,
    // every one's box meets a body's near the centre, but few of the triangles do.
    for (const int t : found) {
      const auto& c = mesh.triangles[static_cast<std::size_t>(t)];
      if (collision::triangleMeetsBox(mesh.vertices[static_cast<std::size_t>(c[0])],
                                      mesh.vertices[static_cast<std::size_t>(c[1])],
                                      mesh.vertices[static_cast<std::size_t>(c[2])], wide))
        cached.push_back({static_cast<std::int32_t>(w), t});
    }
  }
  meshNearUntil[i] = countsTravel() ? travel[i] + reach + skin - travelSlack() : 0.0;
}

void WorldImpl::meshWallContact(ParticleId p, std::int32_t b, const ContactGeometry& geometry, const StoredRef& before,
                                const MeshWallTouch& touch, StoreBlock& out, MeshTally& tally) {
  const auto i = static_cast<std::size_t>(p);
  out.extras.emplace_back();
  StoredContact& c = out.contacts.emplace_back();
  ContactExtras& x = out.extras.back();
  c.a = p;
  c.b = b;
  c.extras = static_cast<std::int32_t>(out.extras.size() - 1);
  setGeometry(geometry, c, &x);
  c.active = true;
  c.touching = c.overlap > 0;
  if (before.contact) {
    c.tangentialSpring = before.contact->tangentialSpring;
    x.rollingSpring = before.extras->rollingSpring;
    x.twistingSpring = before.extras->twistingSpring;
  }
  const Vec3 wallVelocity = touch.motion.velocityAt(touch.time, c.point);
  const ContactKinematics kin{wallVelocity - contactVelocity(p, c.point), contactMass(p, b, c.point, c.normal),
                              contactRadius(p)};
  ContactEnergy energy;
  applyLaw(touch.law, kin, particles.position[i], omegaWorld[i], c.point, touch.motion.angularVelocity, c, &x, energy);
  tally.energy += energy;
  if (touch.leaving) tally.releasing += energy.elastic();
  // A moving wall works on the bodies: minus what the contact's force and torque on it do.
  if (touch.motion.moving()) tally.wallWork -= (c.force.dot(wallVelocity) + c.torqueB.dot(touch.motion.angularVelocity)) * dt;
  c.torqueB = Vec3::Zero();  // the wall's is not kept
  particles.force[i] -= c.force;
  particles.torque[i] += c.torqueA;
  if (!c.touching) return;
  ++tally.touching;
  tally.fallbacks += x.centroidFallback ? 1 : 0;
  const double ratio = c.overlap / size(p);
  if (ratio > tally.deepest) {
    tally.deepest = ratio;
    tally.deepestA = p;
    tally.deepestB = b;
  }
}

World::WallFeature WorldImpl::wallFeatureOf(std::int32_t b) const {
  if (!isWall(b)) return {};
  if (!isMeshFeature(b)) return {b - kWallBase, -1};
  const std::int32_t f = b - kMeshFeatureBase;
  for (std::size_t k = meshWalls.size(); k-- > 0;)
    if (f >= meshWalls[k]->firstFeature) return {static_cast<int>(walls.size() + k), f - meshWalls[k]->firstFeature};
  return {};
}

World::WallFeature World::wallFeature(std::int32_t b) const { return impl_->wallFeatureOf(b); }

std::size_t World::outsideMeshWalls() const {
  const WorldImpl& m = *impl_;
  collision::Aabb box;
  bool any = false;
  for (const auto& wall : m.meshWalls) {
    if (!wall->presentAt(m.time)) continue;
    box = any ? collision::Aabb{box.lo.cwiseMin(wall->bounds.lo), box.hi.cwiseMax(wall->bounds.hi)} : wall->bounds;
    any = true;
  }
  if (!any) return 0;
  std::size_t n = 0;
  for (const Vec3& x : m.particles.position)
    n += (x.array() < box.lo.array()).any() || (x.array() > box.hi.array()).any() ? 1 : 0;
  return n;
}

const std::vector<std::shared_ptr<const MeshWallInfo>>& World::meshWalls() const { return impl_->meshWalls; }

}  // namespace cdem
