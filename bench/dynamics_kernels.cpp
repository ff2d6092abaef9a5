// The force law per contact, the integrator per particle, and whole time steps of small
// scenes per particle.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <omp.h>
#include <string>
#include <vector>

#include "cdem/contact/force_law.h"
#include "cdem/dynamics/integrator.h"
#include "cdem/io/scene_file.h"
#include "cdem/random.h"
#include "cdem/world/world.h"
#include "fixtures.h"

#ifndef CDEM_SOURCE_DIR
#error "CDEM_SOURCE_DIR must name the source tree (the scenes are read from it)"
#endif

namespace cdem::bench {
namespace {

// A glass grain of the test size, and the time step the test scenes get for it.
constexpr double kDensity = 2500.0;
constexpr double kDt = 5e-6;
double grainMass() { return kDensity * kPi / 6 * kSize * kSize * kSize; }

// ---------------------------------------------------------------------------------------------
// Force law per contact.

// Contacts per iteration: many, so that the loop's overhead is small against calls of tens of
// nanoseconds, and varied, so that the branches (touching or not, sliding or sticking, face or
// point) are not all predicted.
constexpr std::size_t kContacts = 256;

struct ContactSet {
  std::vector<ContactGeometry> geometry;
  std::vector<ContactKinematics> kinematics;
  std::vector<Vec3> xa, xb, omegaA, omegaB;
  std::vector<Vec3> tangentialSpring, rollingSpring;
  std::vector<double> twistingSpring;
};

// Glass on glass as the test scenes have it: t_c = 1e-4 s, e = 0.3, mu = 0.4.
ContactLaw linearLaw(double rollingFriction) {
  const double mEff = 0.5 * grainMass();
  ContactLaw law;
  law.beta = dampingRatioFromRestitution(0.3);
  law.kn = stiffnessFromCollisionTime(1e-4, mEff, 0.3);
  law.kt = 2.0 / 7.0 * law.kn;
  law.tangentialDampingRatio = 1.0;
  law.mu = 0.4;
  law.muRolling = rollingFriction;
  return law;
}

// Soda-lime glass: E = 63 GPa, nu = 0.25, both bodies.
ContactLaw hertzLaw() {
  const double E = 63e9, nu = 0.25;
  ContactLaw law;
  law.model = ContactModel::HertzMindlin;
  law.eStar = E / (2 * (1 - nu * nu));
  law.gStar = E / (4 * (2 - nu) * (1 + nu));
  law.alpha = hertzDampingFromRestitution(0.3);
  law.tangentialDampingRatio = 1.0;
  law.mu = 0.4;
  return law;
}

ContactSet makeContacts() {
  ContactSet c;
  Random rng(17);
  const double d = kSize, mEff = 0.5 * grainMass();
  for (std::size_t k = 0; k < kContacts; ++k) {
    ContactGeometry g;
    g.normal = rng.rotation() * Vec3::UnitX();
    // Four in five touch (up to 1% of d); the rest are within the dashpot's reach.
    g.overlap = rng.uniform() < 0.8 ? rng.uniform(0, 0.01 * d) : rng.uniform(-0.002 * d, 0);
    const Vec3 xa = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 10 * d;
    const Vec3 xb = xa + (d - g.overlap) * g.normal;
    g.point = xa + (0.5 * d - 0.5 * g.overlap) * g.normal;
    if (k % 2 == 0) {
      // A crowned face contact: a rocking matrix, and the crown's rocking radius (a cube's
      // circumradius over the crown angle).
      g.featureA = g.featureB = FeatureKind::Face;
      const Mat3 tangent = Mat3::Identity() - g.normal * g.normal.transpose();
      g.rocking = (d * d / 50) * tangent;
      g.rockingRadius = 0.87 * d / 1e-4;
    }
    c.geometry.push_back(g);
    const Vec3 v = 0.05 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    c.kinematics.push_back(ContactKinematics{v, mEff, 0.25 * d});
    c.xa.push_back(xa);
    c.xb.push_back(xb);
    c.omegaA.push_back(5 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    c.omegaB.push_back(5 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    c.tangentialSpring.push_back(Vec3::Zero());
    c.rollingSpring.push_back(Vec3::Zero());
    c.twistingSpring.push_back(0.0);
  }
  return c;
}

// contactForce alone.
void forceOnly(benchmark::State& state, const ContactLaw& law) {
  ContactSet c = makeContacts();
  for (auto _ : state) {
    for (std::size_t k = 0; k < kContacts; ++k) {
      Vec3 f = contactForce(law, c.geometry[k], c.kinematics[k], kDt, c.tangentialSpring[k]);
      benchmark::DoNotOptimize(f);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kContacts));
}

// Everything the force stage does per contact: the force, the dashpot against rocking,
// rolling resistance, twisting friction, and the torques about both centres.
void forceAndTorques(benchmark::State& state, const ContactLaw& law) {
  ContactSet c = makeContacts();
  for (auto _ : state) {
    for (std::size_t k = 0; k < kContacts; ++k) {
      const ContactGeometry& g = c.geometry[k];
      const ContactKinematics& kin = c.kinematics[k];
      const Vec3 f = contactForce(law, g, kin, kDt, c.tangentialSpring[k]);
      const double fn = f.dot(g.normal);
      const Vec3 rocking = rockingTorque(law, g.rocking, g.rockingRadius, 1e-7, fn, g.overlap, g.springDepth, kin,
                                         c.omegaB[k] - c.omegaA[k], 1e-8 / kDt);
      const Vec3 rolling = rollingTorque(law, g, kin, c.omegaA[k] - c.omegaB[k], fn, kDt, c.rollingSpring[k]);
      const Vec3 twisting = twistingTorque(law, g.normal, g.overlap, g.springDepth, g.rocking.trace(), kin,
                                           c.omegaA[k] - c.omegaB[k], fn, kDt, c.twistingSpring[k]);
      Vec3 torqueA = (g.point - c.xa[k]).cross(-f) - rocking + rolling + twisting;
      Vec3 torqueB = (g.point - c.xb[k]).cross(f) + rocking - rolling - twisting;
      benchmark::DoNotOptimize(torqueA);
      benchmark::DoNotOptimize(torqueB);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kContacts));
}

// ---------------------------------------------------------------------------------------------
// Integrator per particle.

// Tumbling grains (unequal moments, so Euler's equations do work) under gravity and a random
// torque: the state changes every step, but far too little over a benchmark run for the
// fixed-point iteration to need more passes.
Particles makeParticles(std::size_t n) {
  Particles p;
  Random rng(23);
  const double m = grainMass();
  const Vec3 moments = m * kSize * kSize * Vec3(0.08, 0.1, 0.12);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x(rng.uniform(0, 0.1), rng.uniform(0, 0.1), rng.uniform(0, 0.1));
    const Vec3 v = 0.5 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 w = 50 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    p.add(0, 0, m, moments, 0.6 * kSize, x, rng.rotation(), v, w);
    p.force.back() = m * Vec3(0, 0, -9.81);
    const Vec3 t(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    p.torque.back() = 1e-3 * m * kSize * t;
  }
  initialiseHalfStep(p, kDt);
  return p;
}

enum class IntegratorStage { KickDrift, Kick, Both };

void integrate(benchmark::State& state, IntegratorStage stage) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Particles p = makeParticles(n);
  for (auto _ : state) {
    if (stage != IntegratorStage::Kick) kickDrift(p, kDt, 0, n);
    if (stage != IntegratorStage::KickDrift) kick(p, kDt, 0, n);
    benchmark::DoNotOptimize(p.position.data());
    benchmark::DoNotOptimize(p.omegaBody.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  if (!std::isfinite(p.position[0].x()) || !std::isfinite(p.omegaBody[0].x()))
    state.SkipWithError("the integrated state is not finite");
}

// ---------------------------------------------------------------------------------------------
// World::step per particle.

// A scene advanced into its pour once; every run of a benchmark restarts from this state.
struct SceneState {
  SceneDef scene;
  std::string state;
  std::string error;
};

// Test scenes, and how far into the pour they are taken before the timing (s of simulated
// time), where both have particles falling, landing and lying on the floor at once.
struct SceneSpec {
  const char* name;
  double time;
};
// core_pour: 400 spheres, the second batch of 200 inserted at 0.05 s onto the first, which
// lands from 0.08 s. small_pour: 100 spheres, cubes and tetrahedra, landing from 0.05 s.
constexpr SceneSpec kScenes[] = {{"core_pour", 0.12}, {"small_pour", 0.08}};

std::unique_ptr<SceneState> advanceScene(const SceneSpec& spec) {
  auto s = std::make_unique<SceneState>();
  try {
    s->scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/" + spec.name +
                             ".toml");
    World world(s->scene);
    world.setThreads(1);
    while (world.time() < spec.time) world.step();
    s->state = world.saveState();
  } catch (const Error& e) {
    s->error = e.what();
  }
  return s;
}

void worldStep(benchmark::State& state, const SceneSpec& spec) {
  static Cache<SceneState> cache;
  const SceneState& s = cache.get(spec.name, [&] { return advanceScene(spec); });
  if (!s.error.empty()) {
    state.SkipWithError(s.error.c_str());
    return;
  }
  std::unique_ptr<World> world;
  try {
    world = std::make_unique<World>(s.scene);
    world->restoreState(s.state);
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  world->setThreads(static_cast<int>(state.range(0)));
  const std::size_t n = world->particles().size();
  if (n == 0 || world->contacts().empty()) {
    state.SkipWithError("the scene has no particles or no contacts at the chosen time");
    return;
  }
  const double t0 = world->time();
  for (auto _ : state) {
    try {
      world->step();
    } catch (const Error& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["particles"] = static_cast<double>(n);
  // Touching contacts of the last step (World::contacts), per particle.
  state.counters["contacts_per_particle"] =
      static_cast<double>(world->contacts().size()) / static_cast<double>(n);
  state.counters["sim_time_ms"] = 1e3 * t0;
}

// Handing particle arrays from thread to thread. A World step runs parallel loops over the
// particles, each thread on its block, and serial stages that read every particle (the
// broad phase's boxes, the force sum in key order). Reading what another core just wrote
// moves its cache lines across; this prices that on the machine at hand: 10 000 particles'
// positions and velocities updated in parallel, alone or followed by a serial read of
// every position.
void threadHandoff(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const bool serialRead = state.range(1) != 0;
  constexpr std::int64_t n = 10000;
  std::vector<Vec3> x(n, Vec3::Zero()), v(n, Vec3::Ones());
  double sum = 0;
  for (auto _ : state) {
#pragma omp parallel num_threads(threads)
    {
      const std::int64_t t = omp_get_thread_num(), nt = omp_get_num_threads();
      for (std::int64_t i = n * t / nt; i < n * (t + 1) / nt; ++i) {
        v[static_cast<std::size_t>(i)] *= 0.999999;
        x[static_cast<std::size_t>(i)] += 1e-6 * v[static_cast<std::size_t>(i)];
      }
    }
    if (serialRead)
      for (const Vec3& p : x) sum += p.x();
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * n);
}

}  // namespace

void registerDynamicsBenchmarks() {
  benchmark::RegisterBenchmark("Threads/handoff", threadHandoff)
      ->ArgNames({"threads", "serial_read"})
      ->ArgsProduct({{1, 2}, {0, 1}})
      ->UseRealTime();

  benchmark::RegisterBenchmark("Force/linear/contactForce",
                               [](benchmark::State& s) { forceOnly(s, linearLaw(0.0)); });
  benchmark::RegisterBenchmark("Force/hertz-mindlin/contactForce",
                               [](benchmark::State& s) { forceOnly(s, hertzLaw()); });
  benchmark::RegisterBenchmark("Force/linear/force+torques",
                               [](benchmark::State& s) { forceAndTorques(s, linearLaw(0.0)); });
  // Rolling friction as in core_pour: its spring and dashpot add to the torques.
  benchmark::RegisterBenchmark("Force/linear+rolling/force+torques",
                               [](benchmark::State& s) { forceAndTorques(s, linearLaw(0.05)); });

  for (auto [name, stage] : {std::pair{"kickDrift", IntegratorStage::KickDrift},
                             std::pair{"kick", IntegratorStage::Kick},
                             std::pair{"kickDrift+kick", IntegratorStage::Both}}) {
    const IntegratorStage st = stage;
    benchmark::RegisterBenchmark((std::string("Integrate/") + name).c_str(),
                                 [st](benchmark::State& s) { integrate(s, st); })
        ->ArgName("n")
        ->Arg(1000)
        ->Arg(10000);
  }

  for (const SceneSpec& spec : kScenes) {
    const SceneSpec* sp = &spec;
    // Real time: with two threads the main thread's CPU time would leave out the other's work.
    benchmark::RegisterBenchmark((std::string("World/step/") + spec.name).c_str(),
                                 [sp](benchmark::State& s) { worldStep(s, *sp); })
        ->ArgName("threads")
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace cdem::bench
