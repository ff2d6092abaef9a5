// cdem._core, the compiled part of the Python module: scenes, worlds, checkpoints and the
// packing analysis over the library, with its exceptions as Python's. The package around it
// (cdem/__init__.py) adds the scene from a dict and the analysis as a dict of arrays;
// docs/python.md is the reference.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cdem/analysis/packing.h"
#include "cdem/analysis/packing_json.h"
#include "cdem/io/atomic_file.h"
#include "cdem/io/checkpoint_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"
#include "arrays.h"

namespace py = pybind11;

namespace cdem::python {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------
// Exceptions: the library's classes as Python's, with the same messages.

PyObject* g_error = nullptr;
PyObject* g_inputError = nullptr;
PyObject* g_writeError = nullptr;

PyObject* newException(const char* name, const char* doc, PyObject* bases) {
  PyObject* type = PyErr_NewExceptionWithDoc(name, doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  return type;
}

// An instance of `type` with the message and attributes, raised.
void raise(PyObject* type, const char* message, const std::vector<std::pair<const char*, py::object>>& attrs) {
  py::object e = py::reinterpret_borrow<py::object>(type)(message);
  for (const auto& [name, value] : attrs) e.attr(name) = value;
  PyErr_SetObject(type, e.ptr());
}

void translateException(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const io::WriteError& e) {
    raise(g_writeError, e.what(), {{"filename", py::str(e.path())}});
  } catch (const InputError& e) {
    raise(g_inputError, e.what(),
          {{"file", py::str(e.file())}, {"line", py::int_(e.line())}, {"column", py::int_(e.column())}});
  } catch (const Error& e) {
    PyErr_SetString(g_error, e.what());
  }
}

// ---------------------------------------------------------------------------------------
// Scenes

/// A scene read and compiled once; each World made from it copies the compiled model.
struct Scene {
  std::string text;
  std::string source;          ///< the name in messages; its folder holds the mesh files
  std::string checkpointPath;  ///< what a checkpoint records: a file's absolute path
  std::shared_ptr<const Model> model;
};

Scene sceneFromText(std::string text, std::string source, std::string checkpointPath) {
  Scene s;
  {
    py::gil_scoped_release free;
    s.model = std::make_shared<const Model>(io::compileScene(text, source));
  }
  s.text = std::move(text);
  s.source = std::move(source);
  s.checkpointPath = std::move(checkpointPath);
  return s;
}

Scene sceneFromFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, 0, "is a directory, not a scene file");
  // As `cdem run` does: messages name the path as given, a checkpoint the absolute one, so
  // that a restart finds the meshes from any folder.
  return sceneFromText(io::readTextFile(path), path,
                       std::filesystem::absolute(path).lexically_normal().string());
}

// ---------------------------------------------------------------------------------------
// Worlds

struct PyWorld {
  std::shared_ptr<const Scene> scene;
  std::unique_ptr<World> world;
  /// A call is using the world without the GIL (run, step, ...): another thread's call
  /// would race with it.
  std::atomic<bool> busy{false};
};

/// Marks the world in use for the scope of a call that releases the GIL.
class InUse {
 public:
  explicit InUse(PyWorld& w) : w_(w) {
    if (w_.busy.exchange(true))
      throw Error("this World is in use by another thread (run, step, save_state, restore_state, checkpoint, "
                  "contacts or analyze); one World takes one call at a time");
  }
  ~InUse() { w_.busy = false; }
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;

 private:
  PyWorld& w_;
};

std::unique_ptr<World> makeWorld(const Scene& scene, int threads) {
  py::gil_scoped_release free;
  auto w = std::make_unique<World>(Model(*scene.model));
  w->setThreads(threads);
  return w;
}

/// While the GIL is released: every `every` of wall time, takes it back to let Python see
/// signals (Ctrl-C raises KeyboardInterrupt) and to call `progress(world)`, whose False
/// stops the run. What either raises passes out through the step loop.
class Watch {
 public:
  Watch(py::handle self, py::handle progress, double every)
      : self_(self), progress_(progress), every_(std::chrono::duration<double>(every)), last_(Clock::now()) {}
  void afterStep() {
    const auto now = Clock::now();
    if (now - last_ < every_) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (progress_.is_none()) return;
    const py::object answer = progress_(self_);
    if (!answer.is_none() && !answer.cast<bool>()) stop_ = true;
  }
  bool stopped() const { return stop_; }

 private:
  py::handle self_, progress_;
  std::chrono::duration<double> every_;
  Clock::time_point last_;
  bool stop_ = false;
};

std::string runWorldFor(py::object self, std::optional<double> endTime, py::object progress,
                        bool stopWhenSettled, double progressEvery, std::optional<std::int64_t> maxSteps) {
  PyWorld& w = self.cast<PyWorld&>();
  if (progressEvery <= 0) throw py::value_error("progress_every must be > 0 (s)");
  if (maxSteps && *maxSteps < 1) throw py::value_error("max_steps must be >= 1, or None");
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw py::type_error("progress must be a callable progress(world), or None");
  const InUse inUse(w);
  World& world = *w.world;
  RunLimits limits;
  limits.endTime = endTime ? *endTime : world.scene().endTime;
  limits.maxSteps = maxSteps ? world.stepCount() + *maxSteps : 0;
  limits.stopWhenSettled = stopWhenSettled;
  Watch watch(self, progress, progressEvery);
  RunHooks hooks;
  hooks.beforeStep = [&] { return !watch.stopped(); };
  hooks.afterStep = [&] { watch.afterStep(); };
  RunEnd end;
  {
    py::gil_scoped_release free;
    end = runWorld(world, limits, hooks);
  }
  switch (end) {
    case RunEnd::Settled: return "settled";
    case RunEnd::StepLimit: return "step_limit";
    case RunEnd::Interrupted: return "stopped";
    case RunEnd::EndTime: break;
  }
  return "end_time";
}

void stepWorld(py::object self, std::int64_t n) {
  if (n < 0) throw py::value_error("n must be >= 0");
  PyWorld& w = self.cast<PyWorld&>();
  const InUse inUse(w);
  World& world = *w.world;
  Watch watch(self, py::none(), 0.5);
  py::gil_scoped_release free;
  for (std::int64_t i = 0; i < n; ++i) {
    world.step();
    watch.afterStep();
  }
}

// The touching contacts: every field of the contact schema (forEachContactField) as an array,
// the bodies in the module's convention (b = -1 and `wall` for a wall, with the `feature` of
// a [[wall]] of triangles, else -1) and the contact's type.
py::dict contactArrays(PyWorld& w) {
  const InUse inUse(w);
  const std::vector<ContactRecord>& cs = w.world->contacts();
  const std::size_t m = cs.size();
  py::dict d;
  d["a"] = scalarCopy<std::int32_t>(m, [&](std::size_t i) { return cs[i].a; });
  d["b"] = scalarCopy<std::int32_t>(m, [&](std::size_t i) { return isWall(cs[i].b) ? -1 : cs[i].b; });
  d["wall"] = scalarCopy<std::int32_t>(m, [&](std::size_t i) { return w.world->wallFeature(cs[i].b).wall; });
  d["feature"] = scalarCopy<std::int32_t>(m, [&](std::size_t i) { return w.world->wallFeature(cs[i].b).feature; });
  d["type"] = scalarCopy<std::uint8_t>(
      m, [&](std::size_t i) { return static_cast<std::uint8_t>(contactType(cs[i].geometry)); });
  auto skipped = [](const char* name) {
    return std::strcmp(name, "key") == 0 || std::strcmp(name, "a") == 0 || std::strcmp(name, "b") == 0;
  };
  std::vector<std::pair<const char*, py::array>> arrays;
  const ContactRecord blank;
  forEachContactField(blank, [&](const char* name, const auto& field, auto) {
    if (!skipped(name)) arrays.emplace_back(name, fieldArray<std::decay_t<decltype(field)>>(m));
  });
  for (std::size_t i = 0; i < m; ++i) {
    std::size_t k = 0;
    forEachContactField(cs[i], [&](const char* name, const auto& field, auto) {
      if (!skipped(name)) setRow(arrays[k++].second, i, field);
    });
  }
  for (auto& [name, a] : arrays) d[name] = a;
  return d;
}

// ---------------------------------------------------------------------------------------
// Analysis

/// analysis.json's text and the per-particle measures, of a world or of a file.
py::tuple analyze(py::object source, double bottom, double wall, double top, int samples, std::uint64_t seed,
                  int threads, double binWidth, double orderBinWidth, int minBinParticles,
                  int minOrderBinParticles) {
  analysis::PackingOptions o;
  o.bottomExclusion = bottom;
  o.wallExclusion = wall;
  o.topExclusion = top;
  o.samples = samples;
  o.seed = seed;
  o.threads = threads;
  o.binWidth = binWidth;
  o.orderBinWidth = orderBinWidth;
  o.minBinParticles = minBinParticles;
  o.minOrderBinParticles = minOrderBinParticles;
  if (bottom < 0 || wall < 0 || top < 0) throw py::value_error("bottom, wall and top must be >= 0 (diameters)");
  if (samples < 1000) throw py::value_error("samples must be >= 1000");
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
  if (binWidth <= 0 || orderBinWidth <= 0) throw py::value_error("bin widths must be > 0 (diameters)");
  std::unique_ptr<World> own;
  std::optional<InUse> inUse;
  const World* world = nullptr;
  std::string packingPath;
  if (py::isinstance<PyWorld>(source)) {
    PyWorld& w = source.cast<PyWorld&>();
    inUse.emplace(w);
    world = w.world.get();
    packingPath = w.scene->source;
  } else {
    packingPath = py::str(py::module_::import("os").attr("fspath")(source));
  }
  std::string json;
  analysis::PackingAnalysis a;
  {
    py::gil_scoped_release free;
    if (!world) {
      own = std::make_unique<World>(io::loadModel(packingPath));
      world = own.get();
    }
    a = analysis::analyzePacking(*world, o);
    json = analysis::analysisJson(*world, a, o, packingPath);
  }
  const std::size_t n = a.order.size();
  py::dict perParticle;
  perParticle["coordination"] = scalarCopy<std::int32_t>(n, [&](std::size_t i) { return a.coordination[i]; });
  perParticle["wall_contacts"] = scalarCopy<std::int32_t>(n, [&](std::size_t i) { return a.wallContacts[i]; });
  auto axes = [&](const std::array<double, 3> analysis::ParticleOrder::*axis) {
    return vec3Copy(n, [&](std::size_t i) {
      const std::array<double, 3>& v = a.order[i].*axis;
      return Vec3(v[0], v[1], v[2]);
    });
  };
  perParticle["p2_vertical"] = axes(&analysis::ParticleOrder::vertical);
  perParticle["p2_wall"] = axes(&analysis::ParticleOrder::wall);
  perParticle["cubatic"] = scalarCopy<double>(n, [&](std::size_t i) { return a.order[i].cubatic; });
  perParticle["wall_distance"] = scalarCopy<double>(n, [&](std::size_t i) { return a.order[i].wallDistance; });
  return py::make_tuple(py::str(json), perParticle);
}

// The exceptions: cdem.Error, cdem.InputError, cdem.WriteError.
void bindErrors(py::module_& m) {
  g_error = newException("cdem.Error",
                         "A scene that cannot run, a run that must stop (a NaN, a particle leaving the "
                         "vessel, an overlap beyond max_overlap_fraction), a foreign checkpoint state.",
                         PyExc_RuntimeError);
  py::object bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_inputError = newException("cdem.InputError",
                              "Bad input: the message names the file (or '<dict>', '<string>'), line, "
                              "column and key, and what would be valid. Attributes: file, line, column "
                              "(0 when unknown).",
                              bases.ptr());
  g_writeError = newException("cdem.WriteError",
                              "A file could not be written (a full disk, a read-only folder); filename is "
                              "the file, which holds what it held before or does not exist.",
                              PyExc_OSError);
  m.attr("Error") = py::handle(g_error);
  m.attr("InputError") = py::handle(g_inputError);
  m.attr("WriteError") = py::handle(g_writeError);
  py::register_exception_translator(&translateException);
}

// cdem.Scene: a scene read and compiled.
void bindScene(py::module_& m) {
  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene",
      "A scene read, checked against the schema and compiled (its shapes built). Make one with "
      "Scene.from_file, Scene.from_toml or Scene.from_dict; each World made from it starts from "
      "the same state. Bad input raises cdem.InputError with the message `cdem run` gives.")
      .def_static("from_file",
                  [](const std::filesystem::path& path) {
                    return std::make_shared<Scene>(sceneFromFile(path.string()));
                  },
                  py::arg("path"),
                  "Scene.from_file(path) -> Scene\n\n"
                  "path: a TOML scene file, or a packing.toml a run wrote (str or path-like). Mesh files "
                  "are found relative to its folder.")
      .def_static("from_toml",
                  [](std::string text, std::string source) {
                    // A checkpoint records the scene's name; a file's name as an absolute path.
                    std::string path = !source.empty() && source.front() == '<'
                                           ? source
                                           : std::filesystem::absolute(source).lexically_normal().string();
                    return std::make_shared<Scene>(sceneFromText(std::move(text), std::move(source), std::move(path)));
                  },
                  py::arg("text"), py::arg("source") = "<string>",
                  "Scene.from_toml(text, source='<string>') -> Scene\n\n"
                  "text: the scene as TOML (the format of data/scenes/demo.toml).\n"
                  "source: the name messages give for it (default '<string>'); mesh files are found "
                  "relative to its folder (default: the current folder).")
      .def_property_readonly("text", [](const Scene& s) { return s.text; }, "The scene's TOML text.")
      .def_property_readonly("source", [](const Scene& s) { return s.source; },
                             "The name messages give: the path as given, '<string>' or '<dict>'.")
      .def_property_readonly("warnings", [](const Scene& s) { return s.model->scene.warnings; },
                             "Notes that do not stop a run (a non-convex mesh), as 'file:line: key: message'.")
      .def_property_readonly("end_time", [](const Scene& s) { return s.model->scene.endTime; },
                             "simulation.end_time (s).")
      .def_property_readonly("time_step", [](const Scene& s) { return s.model->dt; }, "The time step (s).")
      .def_property_readonly("min_collision_time", [](const Scene& s) { return s.model->tcMin; },
                             "The shortest binary collision time of the scene (s).")
      .def_property_readonly("shape_names",
                             [](const Scene& s) {
                               std::vector<std::string> names;
                               for (const geometry::Shape& sh : s.model->shapes) names.push_back(sh.name);
                               return names;
                             },
                             "The shapes as built, in id order (World.shape_ids index it); a population's "
                             "members are 'name#k'.")
      .def("__repr__", [](const Scene& s) { return "<cdem.Scene " + s.source + ">"; });
}

// Making a world, stepping it, saving and restoring its state.
void bindWorldRuns(py::class_<PyWorld>& world) {
  world.def(py::init([](std::shared_ptr<Scene> scene, int threads) {
             if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
             auto w = std::make_unique<PyWorld>();
             w->world = makeWorld(*scene, threads);
             w->scene = std::move(scene);
             return w;
           }),
           py::arg("scene"), py::arg("threads") = 1)
      .def_static("from_checkpoint",
                  [](const std::filesystem::path& path, int threads) {
                    if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
                    const io::Checkpoint c = io::readCheckpoint(path.string());
                    auto scene = std::make_shared<Scene>(sceneFromText(c.sceneText, c.scenePath, c.scenePath));
                    auto w = std::make_unique<PyWorld>();
                    w->world = makeWorld(*scene, threads);
                    w->scene = std::move(scene);
                    py::gil_scoped_release free;
                    w->world->restoreState(c.state);
                    return w;
                  },
                  py::arg("path"), py::arg("threads") = 1,
                  "World.from_checkpoint(path, threads=1) -> World\n\n"
                  "path: a checkpoint.bin written by World.checkpoint or by `cdem run`; it carries its "
                  "scene. The world continues bit for bit as the one that wrote it would have.\n"
                  "threads: as for World (default 1).")
      .def("run", &runWorldFor, py::arg("end_time") = py::none(), py::arg("progress") = py::none(),
           py::arg("stop_when_settled") = true, py::arg("progress_every") = 0.5, py::arg("max_steps") = py::none(),
           "run(end_time=None, progress=None, stop_when_settled=True, progress_every=0.5, max_steps=None) -> str\n\n"
           "Steps the world as `cdem run` does (without writing files) and returns why it ended: "
           "'end_time', 'settled', 'step_limit' or 'stopped' (by progress).\n"
           "end_time: simulated time to stop at (s); None: the scene's simulation.end_time. The run "
           "ends at the first step that reaches it; a world already there does not step.\n"
           "progress: None, or a callable progress(world) called every progress_every seconds of "
           "wall time, with the GIL held; returning False stops the run after the current step, and "
           "an exception it raises ends the run and passes out of run().\n"
           "stop_when_settled: end early once the scene's [settle] criterion holds (tested every "
           "50 steps; default True).\n"
           "progress_every: s of wall time between calls of progress (default 0.5); signals "
           "(Ctrl-C) are seen as often.\n"
           "max_steps: at most this many steps in this call; None: no limit.")
      .def("step", &stepWorld, py::arg("n") = 1,
           "step(n=1): advances by n time steps (GIL released). Raises cdem.Error when a step fails "
           "(a NaN, a particle leaving the vessel, an overlap beyond max_overlap_fraction); the "
           "world then holds the state that step left.")
      .def("save_state",
           [](PyWorld& w) {
             const InUse inUse(w);
             std::string s;
             {
               py::gil_scoped_release free;
               s = w.world->saveState();
             }
             return py::bytes(s);
           },
           "save_state() -> bytes: the whole dynamic state (as a checkpoint holds it, without the "
           "scene). restore_state on a world of the same scene continues bit for bit from it.")
      .def("restore_state",
           [](PyWorld& w, const py::bytes& state) {
             const InUse inUse(w);
             std::string s = state;
             py::gil_scoped_release free;
             w.world->restoreState(s);
           },
           py::arg("state"),
           "restore_state(state): goes back to a state from save_state of a world of the same "
           "scene. Raises cdem.Error, leaving the world unchanged, for a state of another scene.")
      .def("checkpoint",
           [](PyWorld& w, const std::filesystem::path& path) {
             const InUse inUse(w);
             py::gil_scoped_release free;
             io::writeCheckpoint(*w.world, w.scene->checkpointPath, w.scene->text, path.string());
           },
           py::arg("path"),
           "checkpoint(path): writes the state and the scene's text to path (atomically), in the "
           "format of `cdem run`'s checkpoint.bin: `cdem run --restart path` and "
           "World.from_checkpoint(path) continue from it bit for bit. Raises cdem.WriteError.");
}

// What the world measures now: time, energies, settling.
void bindWorldMeasures(py::class_<PyWorld>& world) {
  world.def_property_readonly("scene", [](const PyWorld& w) { return std::const_pointer_cast<Scene>(w.scene); },
                             "The Scene the world was made from.")
      .def_property_readonly("time", [](const PyWorld& w) { return w.world->time(); }, "Simulated time (s).")
      .def_property_readonly("step_count", [](const PyWorld& w) { return w.world->stepCount(); },
                             "Steps taken since t = 0.")
      .def_property_readonly("time_step", [](const PyWorld& w) { return w.world->timeStep(); }, "The step (s).")
      .def_property_readonly("min_collision_time", [](const PyWorld& w) { return w.world->minCollisionTime(); },
                             "The shortest binary collision time of the scene (s).")
      .def_property_readonly("settled", [](const PyWorld& w) { return w.world->settled(); },
                             "True when the scene's [settle] criterion holds now.")
      .def_property_readonly("kinetic_energy", [](const PyWorld& w) { return w.world->kineticEnergy(); },
                             "Translational plus rotational kinetic energy (J).")
      .def_property_readonly("potential_energy", [](const PyWorld& w) { return w.world->potentialEnergy(); },
                             "Gravitational potential energy -sum m g . x (J), zero at the origin.")
      .def_property_readonly("energy",
                             [](const PyWorld& w) {
                               const EnergyLedger e = w.world->energy();
                               py::dict d;
                               d["kinetic"] = e.kinetic;
                               d["potential"] = e.potential;
                               d["elastic_normal"] = e.contacts.normalElastic;
                               d["elastic_tangential"] = e.contacts.tangentialElastic;
                               d["elastic_rolling"] = e.contacts.rollingElastic;
                               d["normal_dashpot"] = e.contacts.normalDashpot;
                               d["tangential_dashpot"] = e.contacts.tangentialDashpot;
                               d["friction"] = e.contacts.friction;
                               d["rocking_dashpot"] = e.contacts.rocking;
                               d["rolling"] = e.contacts.rolling;
                               d["local_damping"] = e.localDamping;
                               d["external_work"] = e.externalWork;
                               d["inserted"] = e.inserted;
                               d["elastic"] = e.elastic();
                               d["dissipated"] = e.dissipated();
                               d["residual"] = e.residual;
                               return d;
                             },
                             "The energy ledger now (J), a dict: kinetic, potential, the springs' elastic "
                             "energy, what each loss dissipated since the start, the outside work, the "
                             "inserted energy, and the residual of the balance (docs/method.md).");
}

// The contact-work diagnostic, the counts and the threads.
void bindWorldDiagnostics(py::class_<PyWorld>& world) {
  world.def("watch_contact_work",
           [](PyWorld& w, double seconds) {
             if (seconds < 0) throw py::value_error("the window must be >= 0 s (0: off)");
             const InUse inUse(w);
             w.world->watchContactWork(seconds);
           },
           py::arg("seconds"),
           "watch_contact_work(seconds): from now on, each contact's work, held energy and loss are "
           "summed over windows of `seconds` (0: off); contact_work gives the last whole window's.")
      .def_property_readonly(
          "contact_work",
          [](PyWorld& w) {
            const InUse inUse(w);
            const World::ContactWorkWindow& win = w.world->contactWork();
            const std::vector<ContactWork>& cs = win.contacts;
            const std::size_t rows = cs.size();
            py::dict d;
            d["start"] = win.start;
            d["end"] = win.end;
            d["a"] = scalarCopy<std::int32_t>(rows, [&](std::size_t i) { return cs[i].a; });
            d["b"] = scalarCopy<std::int32_t>(rows, [&](std::size_t i) { return isWall(cs[i].b) ? -1 : cs[i].b; });
            d["wall"] = scalarCopy<std::int32_t>(rows, [&](std::size_t i) { return isWall(cs[i].b) ? cs[i].b - kWallBase : -1; });
            d["work"] = scalarCopy<double>(rows, [&](std::size_t i) { return cs[i].work; });
            d["held"] = scalarCopy<double>(rows, [&](std::size_t i) { return cs[i].held; });
            d["dissipated"] = scalarCopy<double>(rows, [&](std::size_t i) { return cs[i].dissipated; });
            d["injected"] = scalarCopy<double>(rows, [&](std::size_t i) { return cs[i].injected(); });
            return d;
          },
          "The last whole window of the contact-work diagnostic (watch_contact_work), a dict: "
          "`start`, `end` (s), and arrays over the contacts that lived through it, the largest "
          "`injected` first: `a`, `b` (-1 for a wall), `wall`, `work` (what its forces did on the "
          "bodies), `held` (the change of its springs' energy), `dissipated`, and `injected` = "
          "work + held + dissipated, the energy it put in from nowhere (J). COPIES.")
      .def_property_readonly("max_overlap_ratio", [](const PyWorld& w) { return w.world->maxOverlapRatio(); },
                             "Largest overlap of the last step / the smaller equivalent diameter.")
      .def_property_readonly("pending_insertions", [](const PyWorld& w) { return w.world->pendingInsertions(); },
                             "Particles of the insertions not placed yet.")
      .def_property_readonly("particle_count", [](const PyWorld& w) { return w.world->particles().size(); },
                             "Particles placed so far (N, the arrays' first dimension).")
      .def_property_readonly("warnings", [](const PyWorld& w) { return w.world->warnings(); },
                             "Warnings from setting up the world (a time step above t_c / 10).")
      .def_property_readonly("shape_names",
                             [](const PyWorld& w) {
                               std::vector<std::string> names;
                               for (const geometry::Shape& s : w.world->shapes()) names.push_back(s.name);
                               return names;
                             },
                             "The shapes in id order (shape_ids index it).")
      .def("set_threads",
           [](PyWorld& w, int n) {
             if (n < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
             w.world->setThreads(n);
           },
           py::arg("n"), "set_threads(n): threads for the parallel stages (0: all cores); results do not depend on it.");
}

// The particles' state as views of the world's arrays.
void bindWorldArrays(py::class_<PyWorld>& world) {
  world.def_property_readonly("positions",
                             [](py::object self) {
                               return vec3View(self, self.cast<PyWorld&>().world->particles().position);
                             },
                             "(N, 3) float64 view: centres of mass (m).")
      .def_property_readonly("velocities",
                             [](py::object self) {
                               return vec3View(self, self.cast<PyWorld&>().world->particles().velocity);
                             },
                             "(N, 3) float64 view: velocities at the full step (m/s).")
      .def_property_readonly("orientations",
                             [](py::object self) {
                               const auto& q = self.cast<PyWorld&>().world->particles().orientation;
                               return view(self, q.empty() ? nullptr : q.data()->coeffs().data(), q.size(), 4,
                                           sizeof(Quat));
                             },
                             "(N, 4) float64 view: unit quaternions (x, y, z, w), the order Eigen stores "
                             "them in, turning the shape's principal frame into the world's.")
      .def_property_readonly("angular_velocities",
                             [](const PyWorld& w) {
                               const Particles& p = w.world->particles();
                               return vec3Copy(p.size(), [&](std::size_t i) {
                                 return p.omegaWorld(static_cast<ParticleId>(i));
                               });
                             },
                             "(N, 3) float64 COPY: angular velocities in the world frame (rad/s), "
                             "computed from the body-frame ones the world stores.")
      .def_property_readonly("angular_velocities_body",
                             [](py::object self) {
                               return vec3View(self, self.cast<PyWorld&>().world->particles().omegaBody);
                             },
                             "(N, 3) float64 view: angular velocities in the principal frame (rad/s).")
      .def_property_readonly("forces",
                             [](py::object self) {
                               return vec3View(self, self.cast<PyWorld&>().world->particles().force);
                             },
                             "(N, 3) float64 view: total force of the last step, gravity included (N).")
      .def_property_readonly("torques",
                             [](py::object self) {
                               return vec3View(self, self.cast<PyWorld&>().world->particles().torque);
                             },
                             "(N, 3) float64 view: total torque about the centre, world frame (N m).")
      .def_property_readonly("principal_moments",
                             [](py::object self) {
                               return vec3View(self, self.cast<PyWorld&>().world->particles().inertiaBody);
                             },
                             "(N, 3) float64 view: principal moments of inertia (kg m^2).")
      .def_property_readonly("masses",
                             [](py::object self) {
                               return scalarView(self, self.cast<PyWorld&>().world->particles().mass);
                             },
                             "(N,) float64 view: masses (kg).")
      .def_property_readonly("bounding_radii",
                             [](py::object self) {
                               return scalarView(self, self.cast<PyWorld&>().world->particles().boundingRadius);
                             },
                             "(N,) float64 view: radii of the bounding spheres about the centres (m).");
}

// Ids, the touching contacts, and how a world prints.
void bindWorldIds(py::class_<PyWorld>& world) {
  world.def_property_readonly("shape_ids",
                             [](py::object self) {
                               return scalarView(self, self.cast<PyWorld&>().world->particles().shape);
                             },
                             "(N,) int32 view: each particle's shape, an index into shape_names.")
      .def_property_readonly("material_ids",
                             [](py::object self) {
                               return scalarView(self, self.cast<PyWorld&>().world->particles().material);
                             },
                             "(N,) int32 view: each particle's material, in the scene's [[material]] order.")
      .def_property_readonly("fixed",
                             [](py::object self) {
                               return scalarView(self, self.cast<PyWorld&>().world->particles().fixed, "bool");
                             },
                             "(N,) bool view: True for a particle held in place.")
      .def_property_readonly("contacts", [](PyWorld& w) { return contactArrays(w); },
                             "The touching contacts of the last step, as a dict of COPIED arrays of M rows, "
                             "sorted by (a, b): a (int32) and b (int32, -1 for a wall) the particles, wall "
                             "(int32, the wall's index, -1 between particles), type (uint8, an index into "
                             "cdem.CONTACT_TYPES), and one array for every field of the contact schema "
                             "(cdem/contact/contact.h, the packing file's names), springs included: point "
                             "and normal (M, 3), overlap, force, torque_a, torque_b, tangential_spring, "
                             "rolling_spring, twisting_spring, ... (docs/python.md lists them with units).")
      .def("__repr__", [](const PyWorld& w) {
        return "<cdem.World " + w.scene->source + ": " + std::to_string(w.world->particles().size()) +
               " particles, t = " + formatNumber(w.world->time()) + " s>";
      });
}

// cdem.analyze's compiled part.
void bindAnalyze(py::module_& m) {
  const analysis::PackingOptions d;
  m.def("_analyze", &analyze, py::arg("source"), py::kw_only(), py::arg("bottom") = d.bottomExclusion,
        py::arg("wall") = d.wallExclusion, py::arg("top") = d.topExclusion, py::arg("samples") = d.samples,
        py::arg("seed") = d.seed, py::arg("threads") = d.threads, py::arg("bin_width") = d.binWidth,
        py::arg("order_bin_width") = d.orderBinWidth, py::arg("min_bin_particles") = d.minBinParticles,
        py::arg("min_order_bin_particles") = d.minOrderBinParticles,
        "analysis.json's text and the per-particle measures; cdem.analyze returns them as a dict.");
  m.attr("CONTACT_TYPES") = py::make_tuple(contactTypeName(ContactType::FaceFace), contactTypeName(ContactType::EdgeFace),
                                           contactTypeName(ContactType::EdgeEdge), contactTypeName(ContactType::Point));
}

}  // namespace
}  // namespace cdem::python

PYBIND11_MODULE(_core, m) {
  using namespace cdem::python;
  m.doc() = "The compiled part of cdem; use the package cdem, which documents it.";
  bindErrors(m);
  bindScene(m);
  py::class_<PyWorld> world(m, "World",
      "World(scene, threads=1): the simulation of a Scene, at its start (t = 0, the particles "
      "placed by hand and the insertions due at t = 0).\n\n"
      "scene: a cdem.Scene.\n"
      "threads: threads for the parallel stages (default 1; 0: all cores). Results do not depend "
      "on it; the scene's simulation.threads is not used.\n\n"
      "The GIL is released while it steps. The particle arrays are read-only views of the world's "
      "own storage (no copy), kept valid by the World they came from; see docs/python.md.");
  bindWorldRuns(world);
  bindWorldMeasures(world);
  bindWorldDiagnostics(world);
  bindWorldArrays(world);
  bindWorldIds(world);
  bindAnalyze(m);
}
