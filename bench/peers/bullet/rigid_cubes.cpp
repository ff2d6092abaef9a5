// Bullet's own rigid-body pipeline (btDiscreteDynamicsWorld with the sequential-impulse
// solver, as Blender runs it) on the cuboids of a cdem packing: cdem writes the initial
// state of data/scenes/bench/bullet_cubes.toml, this program steps it with Bullet for a
// fixed number of steps, times the stepping, and writes the final state as a packing that
// `cdem analyze` measures like one of cdem's own. See ../README.md.
//
//   cdem_peer_bullet [options] INITIAL_PACKING      (--help lists the options)
//
// Units inside Bullet: millimetres, kilograms, seconds. Bullet's tolerances are absolute
// lengths meant for bodies of 0.05 to 10 units; the 2 mm cubes are 2 units, the vessel's
// radius 20. Files and the JSON result are in SI units.
#include <btBulletDynamicsCommon.h>

#include <toml++/toml.h>

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cdem/io/quoted.h"  // the escaping cdem writes packings with

// Debian ships Bullet in single and double precision; only the -float64 libraries with
// BT_USE_DOUBLE_PRECISION agree with each other, and a packing wants doubles.
static_assert(sizeof(btScalar) == 8, "build against Bullet's double-precision (-float64) libraries");

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMm = 1000.0;  // Bullet length unit per metre

// ---------------------------------------------------------------------------------------
// Settings

struct Options {
  std::string input;
  std::string output = "out/peers-bullet/bullet/packing.toml";
  std::string json;  // default: bench/results/peers-bullet-<scene>-1t.json
  long steps = 10000;
  double dt = 1e-4;            // s
  int iterations = 20;         // sequential-impulse sweeps per step
  int wallSides = 64;          // boxes in the ring that stands in for the cylinder
  double wallThickness = 4.0;  // mm, two cube edges: no cube goes through in a step
  double margin = -1.0;        // mm; < 0: the shape's rounding as cdem has it
  // mm/s: Bullet drops restitution below this normal speed, so that a body resting under
  // gravity (g dt = 0.98 mm/s a step here) does not bounce. Its default, 0.2 units/s, is
  // 1.2 g dt at Bullet's design point (9.81 m/s^2, 60 Hz); 0.2 mm/s would be 0.2 g dt here.
  double restitutionThreshold = 10.0;
  // mm: overlaps deeper than this are pushed out by a split impulse, which adds no
  // velocity; shallower ones through the velocity (Baumgarte), which adds bounce. Bullet's
  // default, 0.04 mm here, let a cube dropped flat at 0.28 m/s (0.026 mm deep after its
  // step) rebound with e = 0.68 instead of 0.5. 0 (all split) left the bed jittering and
  // creeping; 0.005 mm splits impacts faster than 0.05 m/s and keeps resting contacts
  // (under 0.001 mm deep) on Baumgarte, which holds them still.
  double splitDepth = 0.005;
  bool planeFloor = false;  // Bullet's btStaticPlaneShape instead of a static box
  bool allowSleep = false;
  long progress = 1000;  // steps between progress lines; 0: none
  std::vector<std::string> argv;
};

const char* kUsage =
    "usage: cdem_peer_bullet [options] INITIAL_PACKING\n"
    "Steps the cuboids of a cdem packing.toml with Bullet's btDiscreteDynamicsWorld and\n"
    "sequential-impulse solver; writes the final state as a packing and a JSON result.\n"
    "  --steps N                 steps (default 10000)\n"
    "  --dt S                    fixed time step in s, one substep each (default 1e-4)\n"
    "  --iterations N            solver iterations per step (default 20)\n"
    "  --out FILE                final packing (default out/peers-bullet/bullet/packing.toml)\n"
    "  --json FILE               JSON result (default bench/results/peers-bullet-SCENE-1t.json;\n"
    "                            'none': do not write one); a one-line copy goes to stdout\n"
    "  --wall-sides N            boxes of the cylinder wall (default 64)\n"
    "  --margin MM               collision margin in mm (default: the cube's rounding in cdem,\n"
    "                            1 % of its equivalent diameter unless the shape gives one)\n"
    "  --restitution-threshold V normal speed in mm/s below which restitution is 0 (default 10)\n"
    "  --split-depth MM          overlaps deeper than this are resolved by split impulse\n"
    "                            (default 0.005; 0: all; Bullet's default is 0.04)\n"
    "  --floor box|plane         the floor: a static box (default) or a btStaticPlaneShape\n"
    "  --allow-sleep             let resting bodies deactivate (off: every body stays awake)\n"
    "  --progress N              steps between progress lines on stderr (default 1000, 0: none)\n";

[[noreturn]] void usageError(const std::string& what) {
  std::cerr << "cdem_peer_bullet: " << what << "\n" << kUsage;
  std::exit(2);
}

template <typename T>
T parseArg(const std::string& flag, const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) usageError(flag + ": not a number: '" + text + "'");
  return value;
}

Options parseOptions(int argc, char** argv) {
  Options o;
  o.argv.assign(argv, argv + argc);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--steps") {
      o.steps = parseArg<long>(a, next());
    } else if (a == "--dt") {
      o.dt = parseArg<double>(a, next());
    } else if (a == "--iterations") {
      o.iterations = parseArg<int>(a, next());
    } else if (a == "--out") {
      o.output = next();
    } else if (a == "--json") {
      o.json = next();
    } else if (a == "--wall-sides") {
      o.wallSides = parseArg<int>(a, next());
    } else if (a == "--margin") {
      o.margin = parseArg<double>(a, next());
    } else if (a == "--restitution-threshold") {
      o.restitutionThreshold = parseArg<double>(a, next());
    } else if (a == "--split-depth") {
      o.splitDepth = parseArg<double>(a, next());
    } else if (a == "--floor") {
      const std::string f = next();
      if (f != "box" && f != "plane") usageError("--floor: box or plane, not '" + f + "'");
      o.planeFloor = f == "plane";
    } else if (a == "--allow-sleep") {
      o.allowSleep = true;
    } else if (a == "--progress") {
      o.progress = parseArg<long>(a, next());
    } else if (!a.empty() && a[0] == '-') {
      usageError("unknown option " + a);
    } else if (o.input.empty()) {
      o.input = a;
    } else {
      usageError("one packing only (got '" + o.input + "' and '" + a + "')");
    }
  }
  if (o.input.empty()) usageError("no packing given");
  if (o.steps < 1) usageError("--steps must be >= 1");
  if (!(o.dt > 0)) usageError("--dt must be > 0");
  if (o.iterations < 1) usageError("--iterations must be >= 1");
  if (o.wallSides < 8) usageError("--wall-sides must be >= 8");
  if (o.restitutionThreshold < 0) usageError("--restitution-threshold must be >= 0");
  if (o.splitDepth < 0) usageError("--split-depth must be >= 0");
  return o;
}

// ---------------------------------------------------------------------------------------
// The packing file: a TOML scene as cdem writes it (lib/cdem/io/packing_file.cpp), parsed
// with toml++. Only the tables and keys used here are read; the scene's own tables are
// copied into the output as they stand in the input's text.

struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void failAt(const std::string& path, int line, const std::string& what) {
  throw ParseError(path + ":" + std::to_string(line) + ": " + what);
}

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

int lineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

std::string typeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

std::optional<double> asNumber(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// The keys of one table; an error names the file, the value's line and where it is, e.g.
// "packing.toml:57: particle[3].position: expected an array of 3 numbers, got a string".
class Fields {
 public:
  Fields(const std::string& path, const toml::table& table, std::string where)
      : path_(path), table_(table), where_(std::move(where)) {}

  int line() const { return lineOf(table_); }

  const toml::node* get(const std::string& key) const { return table_.get(key); }

  [[noreturn]] void fail(const toml::node& at, const std::string& key, const std::string& what) const {
    failAt(path_, lineOf(at), where_ + "." + key + ": " + what);
  }

  std::optional<double> number(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const std::optional<double> x = asNumber(*n);
    if (!x) fail(*n, key, "expected a number, got " + typeName(*n));
    return x;
  }

  std::optional<long> integer(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const auto* i = n->as_integer();
    if (!i) fail(*n, key, "expected an integer, got " + typeName(*n));
    return static_cast<long>(i->get());
  }

  template <std::size_t N>
  std::optional<std::array<double, N>> numbers(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const std::string expected = "expected an array of " + std::to_string(N) + " numbers, got ";
    const toml::array* a = n->as_array();
    if (!a) fail(*n, key, expected + typeName(*n));
    if (a->size() != N) fail(*n, key, expected + "an array of " + std::to_string(a->size()));
    std::array<double, N> out{};
    for (std::size_t k = 0; k < N; ++k) {
      const std::optional<double> x = asNumber(*a->get(k));
      if (!x) fail(*n, key, expected + typeName(*a->get(k)) + " at [" + std::to_string(k) + "]");
      out[k] = *x;
    }
    return out;
  }

  std::optional<std::string> string(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const auto* s = n->as_string();
    if (!s) fail(*n, key, "expected a string, got " + typeName(*n));
    return s->get();
  }

  std::optional<bool> boolean(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const auto* b = n->as_boolean();
    if (!b) fail(*n, key, "expected true or false, got " + typeName(*n));
    return b->get();
  }

 private:
  std::string path_;
  const toml::table& table_;
  std::string where_;
};

struct Cuboid {
  std::string name;
  std::array<double, 3> edges{};  // m
  double rounding = -1.0;         // m; < 0: cdem's default
  int line = 0;
};

struct Interaction {
  std::string a, b;
  double friction = 0.5, restitution = 0.5;  // cdem's defaults when the keys are absent
  int line = 0;
};

struct MaterialIn {
  std::string name;
  double density = -1;  // kg/m^3
  int line = 0;
};

struct ParticleIn {
  std::string shape, material;
  std::array<double, 3> position{}, velocity{}, omega{};  // m, m/s, rad/s (world)
  std::array<double, 4> orientation{1, 0, 0, 0};          // w, x, y, z: body -> world
  bool hasPosition = false;
  bool fixed = false;
  int line = 0;
};

struct Packing {
  std::string path;
  std::vector<std::string> tables;  // the scene's tables, copied into the output
  int format = 0;
  std::string source;
  double time = 0;  // s
  bool vessel = false;
  double vesselRadius = 0, vesselHeight = 0;  // m
  std::string vesselMaterial;
  std::vector<Cuboid> shapes;
  std::vector<MaterialIn> materials;
  std::map<std::string, double> density;  // kg/m^3, by material name
  std::vector<Interaction> interactions;
  std::vector<ParticleIn> particles;
};

template <typename F>
void forEachNode(const toml::node& n, const F& f) {
  f(n);
  if (const toml::table* t = n.as_table())
    for (const auto& kv : *t) forEachNode(kv.second, f);
  else if (const toml::array* a = n.as_array())
    for (const toml::node& e : *a) forEachNode(e, f);
}

// The tables of an array such as [[particle]]; an absent key gives none.
std::vector<const toml::table*> tablesOf(const std::string& path, const toml::table& root, const std::string& key) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) failAt(path, lineOf(*n), key + ": expected [[" + key + "]] tables, got " + typeName(*n));
  for (const toml::node& e : *a) {
    if (!e.is_table())
      failAt(path, lineOf(e), key + "[" + std::to_string(out.size()) + "]: expected a table, got " + typeName(e));
    out.push_back(e.as_table());
  }
  return out;
}

Packing readPacking(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path + ": cannot open the packing for reading");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ParseError(path + ": a directory, not a packing file");
  std::string text;
  try {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception&) {  // libstdc++ throws on a read error here
    throw ParseError(path + ": error while reading");
  }
  if (in.bad()) throw ParseError(path + ": error while reading");
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte order mark

  std::vector<std::string> lines;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  const int lastLine = std::max(1, static_cast<int>(lines.size()));

  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const toml::source_position& at = e.source().begin;
    throw ParseError(path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " +
                     std::string(e.description()));
  }

  Packing p;
  p.path = path;
  const toml::node* packingNode = root.get("packing");
  if (!packingNode) failAt(path, lastLine, "no [packing] table: give the packing.toml a cdem run wrote");
  if (!packingNode->is_table())
    failAt(path, lineOf(*packingNode), "packing: expected a [packing] table, got " + typeName(*packingNode));
  const std::vector<const toml::table*> particleTables = tablesOf(path, root, "particle");

  // The scene's tables are the text before the packing's own: what follows [packing] and
  // [[particle]] is rewritten, so nothing of the scene may come after them.
  int cut = lastLine + 1;
  auto earliest = [&](const toml::node& n) {
    if (lineOf(n) > 0) cut = std::min(cut, lineOf(n));
  };
  forEachNode(*packingNode, earliest);
  if (const toml::node* n = root.get("particle")) forEachNode(*n, earliest);
  for (const auto& kv : root) {
    const std::string key(kv.first.str());
    if (key == "packing" || key == "particle") continue;
    forEachNode(kv.second, [&](const toml::node& n) {
      if (lineOf(n) >= cut)
        failAt(path, lineOf(n), "'" + key + "' after [packing] (line " + std::to_string(cut) +
                                    "): the scene's tables come first in a packing as cdem writes one");
    });
  }
  std::size_t first = 0;  // past cdem's own comment header
  while (first < lines.size() && (trim(lines[first]).empty() || trim(lines[first])[0] == '#')) ++first;
  for (std::size_t i = first; i + 1 < static_cast<std::size_t>(cut) && i < lines.size(); ++i)
    p.tables.push_back(lines[i]);

  const Fields packing(path, *packingNode->as_table(), "packing");
  if (const auto v = packing.integer("format")) p.format = static_cast<int>(*v);
  if (const auto v = packing.string("source")) p.source = *v;
  if (const auto v = packing.number("time")) p.time = *v;

  if (const toml::node* n = root.get("vessel")) {
    if (!n->is_table()) failAt(path, lineOf(*n), "vessel: expected a [vessel] table, got " + typeName(*n));
    const Fields vessel(path, *n->as_table(), "vessel");
    p.vessel = true;
    if (const auto v = vessel.number("radius")) p.vesselRadius = *v;
    if (const auto v = vessel.number("height")) p.vesselHeight = *v;
    if (const auto v = vessel.string("material")) p.vesselMaterial = *v;
  }

  for (const toml::table* t : tablesOf(path, root, "shape")) {
    const Fields f(path, *t, "shape[" + std::to_string(p.shapes.size()) + "]");
    Cuboid& s = p.shapes.emplace_back();
    s.line = f.line();
    if (const auto v = f.string("name")) s.name = *v;
    if (const auto v = f.string("type"); v && *v != "cuboid")
      f.fail(*f.get("type"), "type", "'" + *v + "': Bullet's peer runs cuboids only (type = \"cuboid\")");
    if (const auto v = f.numbers<3>("edges")) s.edges = *v;
    if (const auto v = f.number("rounding")) s.rounding = *v;
  }

  for (const toml::table* t : tablesOf(path, root, "material")) {
    const Fields f(path, *t, "material[" + std::to_string(p.materials.size()) + "]");
    MaterialIn& m = p.materials.emplace_back();
    m.line = f.line();
    if (const auto v = f.string("name")) m.name = *v;
    if (const auto v = f.number("density")) m.density = *v;
  }

  for (const toml::table* t : tablesOf(path, root, "interaction")) {
    const Fields f(path, *t, "interaction[" + std::to_string(p.interactions.size()) + "]");
    Interaction& d = p.interactions.emplace_back();
    d.line = f.line();
    if (const toml::node* n = f.get("materials")) {
      const toml::array* a = n->as_array();
      if (!a || a->size() != 2 || !a->get(0)->is_string() || !a->get(1)->is_string())
        f.fail(*n, "materials", "expected an array of 2 material names, [\"a\", \"b\"]");
      d.a = a->get(0)->as_string()->get();
      d.b = a->get(1)->as_string()->get();
    }
    if (const auto v = f.number("friction")) d.friction = *v;
    if (const auto v = f.number("restitution")) d.restitution = *v;
  }

  for (const toml::table* t : particleTables) {
    const Fields f(path, *t, "particle[" + std::to_string(p.particles.size()) + "]");
    ParticleIn& q = p.particles.emplace_back();
    q.line = f.line();
    if (const auto v = f.string("shape")) q.shape = *v;
    if (const auto v = f.string("material")) q.material = *v;
    if (const auto v = f.numbers<3>("position")) {
      q.position = *v;
      q.hasPosition = true;
    }
    if (const auto v = f.numbers<4>("orientation")) q.orientation = *v;
    if (const auto v = f.numbers<3>("velocity")) q.velocity = *v;
    if (const auto v = f.numbers<3>("angular_velocity")) q.omega = *v;
    if (const auto v = f.boolean("fixed")) q.fixed = *v;
  }

  if (!p.vessel || !(p.vesselRadius > 0)) failAt(path, lastLine, "no [vessel] with a radius > 0");
  if (p.particles.empty()) failAt(path, lastLine, "no [[particle]] entries");
  for (const MaterialIn& m : p.materials) {
    if (m.name.empty() || !(m.density > 0)) failAt(path, m.line, "a [[material]] without a name and a density > 0");
    p.density[m.name] = m.density;
  }
  for (const Cuboid& s : p.shapes) {
    if (s.name.empty()) failAt(path, s.line, "a [[shape]] without a name");
    if (!(std::min({s.edges[0], s.edges[1], s.edges[2]}) > 0)) failAt(path, s.line, "shape '" + s.name + "': no edges > 0");
  }
  for (const ParticleIn& q : p.particles) {
    if (!q.hasPosition) failAt(path, q.line, "a [[particle]] without a position");
    if (q.fixed) failAt(path, q.line, "a fixed particle: not supported here");
    const bool known = std::any_of(p.shapes.begin(), p.shapes.end(), [&](const Cuboid& s) { return s.name == q.shape; });
    if (!known) failAt(path, q.line, "particle shape '" + q.shape + "' is not a cuboid [[shape]] of this file");
    if (!p.density.count(q.material)) failAt(path, q.line, "particle material '" + q.material + "' has no [[material]]");
  }
  return p;
}

// ---------------------------------------------------------------------------------------
// Output helpers

std::string num(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), x);  // shortest round trip
  std::string s(buf, ec == std::errc() ? ptr : buf);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string vec3(double x, double y, double z) { return "[" + num(x) + ", " + num(y) + ", " + num(z) + "]"; }

std::string firstLine(const std::string& command) {
  std::string out;
  if (FILE* f = popen(command.c_str(), "r")) {
    char buf[256];
    if (std::fgets(buf, sizeof(buf), f)) out = buf;
    pclose(f);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) return trim(line.substr(colon + 1));
    }
  return "";
}

int processorCount() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(u.ru_utime) + s(u.ru_stime);
}

// ---------------------------------------------------------------------------------------
// The Bullet world

struct Sim {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // in the packing's particle order
  std::vector<double> massKg;
  Sim() = default;
  Sim(const Sim&) = delete;
  Sim& operator=(const Sim&) = delete;
  ~Sim() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
    for (auto& b : statics) world.removeRigidBody(b.get());
  }
};

// Per-body coefficients whose products (btManifoldResult's default combination) give each
// [[interaction]]: particle p with the vessel v needs c_p c_v = x_pv, two particles c_p^2 = x_pp.
struct Coefficients {
  double particleFriction = 0, particleRestitution = 0, wallFriction = 0, wallRestitution = 0;
};

Coefficients coefficients(const Packing& p) {
  const std::string& mat = p.particles.front().material;
  for (const ParticleIn& q : p.particles)
    if (q.material != mat)
      failAt(p.path, q.line, "a second particle material '" + q.material +
                                 "': one friction and restitution per body cannot give every pair its own");
  auto find = [&](const std::string& a, const std::string& b) -> const Interaction* {
    for (const Interaction& d : p.interactions)
      if ((d.a == a && d.b == b) || (d.a == b && d.b == a)) return &d;
    return nullptr;
  };
  const Interaction* pp = find(mat, mat);
  const Interaction* pv = find(mat, p.vesselMaterial);
  if (!pp || !pv)
    throw ParseError(p.path + ": no [[interaction]] for '" + mat + "' with '" + (pp ? p.vesselMaterial : mat) + "'");
  Coefficients c;
  c.particleFriction = std::sqrt(pp->friction);
  c.particleRestitution = std::sqrt(pp->restitution);
  c.wallFriction = c.particleFriction > 0 ? pv->friction / c.particleFriction : 0;
  c.wallRestitution = c.particleRestitution > 0 ? pv->restitution / c.particleRestitution : 0;
  return c;
}

// cdem's default rounding of a polyhedron: 1 % of its equivalent diameter, at most a quarter
// of the inradius (lib/cdem/geometry/shape.cpp).
double cdemRounding(const Cuboid& s) {
  if (s.rounding >= 0) return s.rounding;
  const double volume = s.edges[0] * s.edges[1] * s.edges[2];
  const double d = std::cbrt(6.0 * volume / kPi);
  return std::min(0.01 * d, 0.25 * 0.5 * std::min({s.edges[0], s.edges[1], s.edges[2]}));
}

std::unique_ptr<btRigidBody> staticBody(btCollisionShape* shape, const btTransform& pose, const Coefficients& c) {
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape);
  info.m_startWorldTransform = pose;
  info.m_friction = c.wallFriction;
  info.m_restitution = c.wallRestitution;
  return std::make_unique<btRigidBody>(info);
}

void build(Sim& sim, const Packing& p, const Options& o, const Coefficients& c, double& marginMm) {
  sim.world.setGravity(btVector3(0, 0, -9.81 * kMm));  // mm/s^2
  btContactSolverInfo& solver = sim.world.getSolverInfo();
  solver.m_numIterations = o.iterations;
  solver.m_restitutionVelocityThreshold = o.restitutionThreshold;  // mm/s
  solver.m_splitImpulsePenetrationThreshold = -o.splitDepth;        // mm, as a distance

  // Floor, top at z = 0. The box goes to the same box-box detector as the cube pairs,
  // which finds a face's corners at once; the plane algorithm adds one point a step, so a
  // cube dropped flat lands on one corner first and spins off (e = 0.2 and 50 rad/s).
  const double R = p.vesselRadius * kMm, t = o.wallThickness;
  btCollisionShape* floor = nullptr;
  btTransform floorPose;
  floorPose.setIdentity();
  if (o.planeFloor) {
    sim.shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0));
  } else {
    sim.shapes.push_back(std::make_unique<btBoxShape>(btVector3(R + 2 * t, R + 2 * t, 0.5 * t)));
    floorPose.setOrigin(btVector3(0, 0, -0.5 * t));
  }
  floor = sim.shapes.back().get();
  sim.statics.push_back(staticBody(floor, floorPose, c));

  // Wall: N boxes whose inner faces are tangent to the circle; each is as wide as the outer
  // polygon's side, so that the part beyond an inner corner hides inside the neighbour.
  const double height = std::max(p.vesselHeight * kMm, 10.0);
  const double half = kPi / o.wallSides;
  sim.shapes.push_back(std::make_unique<btBoxShape>(btVector3(0.5 * t, (R + t) * std::tan(half), 0.5 * height)));
  btCollisionShape* slab = sim.shapes.back().get();
  for (int k = 0; k < o.wallSides; ++k) {
    const double phi = 2.0 * half * k;
    btTransform pose;
    pose.setIdentity();
    pose.setRotation(btQuaternion(btVector3(0, 0, 1), phi));
    pose.setOrigin(btVector3((R + 0.5 * t) * std::cos(phi), (R + 0.5 * t) * std::sin(phi), 0.5 * height));
    sim.statics.push_back(staticBody(slab, pose, c));
  }
  for (auto& b : sim.statics) sim.world.addRigidBody(b.get());

  // One btBoxShape per cuboid shape. cdem's principal frame of a box has its longest edge
  // on x and its shortest on z (moments ascending), so the half extents are sorted so too.
  std::map<std::string, btBoxShape*> byName;
  std::map<std::string, double> volumeOf;  // m^3
  marginMm = -1;
  for (const Cuboid& s : p.shapes) {
    std::array<double, 3> e = s.edges;
    std::sort(e.begin(), e.end(), [](double x, double y) { return x > y; });
    auto box = std::make_unique<btBoxShape>(btVector3(0.5 * e[0] * kMm, 0.5 * e[1] * kMm, 0.5 * e[2] * kMm));
    const double m = o.margin >= 0 ? o.margin : cdemRounding(s) * kMm;
    box->setMargin(m);
    marginMm = std::max(marginMm, m);
    byName[s.name] = box.get();
    volumeOf[s.name] = s.edges[0] * s.edges[1] * s.edges[2];
    sim.shapes.push_back(std::move(box));
  }
  slab->setMargin(marginMm);  // btBoxShape keeps its outer faces where they are
  if (!o.planeFloor) floor->setMargin(marginMm);

  for (const ParticleIn& q : p.particles) {
    btBoxShape* shape = byName.at(q.shape);
    const double mass = p.density.at(q.material) * volumeOf.at(q.shape);  // kg
    btVector3 inertia(0, 0, 0);
    shape->calculateLocalInertia(mass, inertia);  // kg mm^2
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    btQuaternion rotation(q.orientation[1], q.orientation[2], q.orientation[3], q.orientation[0]);
    rotation.normalize();
    info.m_startWorldTransform = btTransform(rotation, btVector3(q.position[0], q.position[1], q.position[2]) * kMm);
    info.m_friction = c.particleFriction;
    info.m_restitution = c.particleRestitution;
    auto body = std::make_unique<btRigidBody>(info);
    body->setLinearVelocity(btVector3(q.velocity[0], q.velocity[1], q.velocity[2]) * kMm);
    body->setAngularVelocity(btVector3(q.omega[0], q.omega[1], q.omega[2]));
    if (!o.allowSleep) body->setActivationState(DISABLE_DEACTIVATION);
    sim.world.addRigidBody(body.get());
    sim.massKg.push_back(mass);
    sim.bodies.push_back(std::move(body));
  }
}

struct State {
  double kineticJ = 0, maxSpeed = 0, top = 0;  // J, m/s, m (highest centre)
  double deepest = 0;                          // m: the deepest contact penetration (>= 0)
  long manifolds = 0, points = 0;              // touching pairs and their contact points
  long asleep = 0;
};

State measure(Sim& sim) {
  State s;
  s.top = -HUGE_VAL;
  for (std::size_t i = 0; i < sim.bodies.size(); ++i) {
    const btRigidBody& b = *sim.bodies[i];
    const double v = b.getLinearVelocity().length() / kMm;
    const btVector3 w = b.getAngularVelocity();
    const btVector3 Iw = b.getInvInertiaTensorWorld().inverse() * w;  // kg mm^2 / s
    s.kineticJ += 0.5 * sim.massKg[i] * v * v + 0.5 * w.dot(Iw) / (kMm * kMm);
    s.maxSpeed = std::max(s.maxSpeed, v);
    s.top = std::max(s.top, b.getCenterOfMassPosition().z() / kMm);
    if (b.getActivationState() == ISLAND_SLEEPING) ++s.asleep;
  }
  btDispatcher& d = *sim.world.getDispatcher();
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold& pm = *d.getManifoldByIndexInternal(m);
    bool touching = false;
    for (int k = 0; k < pm.getNumContacts(); ++k) {
      const double dist = pm.getContactPoint(k).getDistance();
      if (dist <= 0) {
        touching = true;
        ++s.points;
        s.deepest = std::max(s.deepest, -dist / kMm);
      }
    }
    if (touching) ++s.manifolds;
  }
  return s;
}

// Particles whose centre lies in the wall or the floor, or is not finite: they went
// through (tunnelling) or the run blew up.
long lost(const Sim& sim, double radius) {
  long n = 0;
  for (const auto& b : sim.bodies) {
    const btVector3 x = b->getCenterOfMassPosition() / kMm;
    const bool finite = std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(x.z());
    if (!finite || std::hypot(x.x(), x.y()) > radius || x.z() < 0) ++n;
  }
  return n;
}

void writePacking(const Sim& sim, const Packing& p, const Options& o, double endTime) {
  const std::filesystem::path out(o.output);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  std::ostringstream s;
  s << "# A packing written by cdem_peer_bullet: Bullet's rigid-body solver ran " << o.steps << " steps of "
    << num(o.dt) << " s\n# from " << p.path << ". `cdem analyze` measures it like one of cdem's "
    << "packings;\n# it holds no contacts (Bullet's are not cdem's springs).\n\n";
  for (const std::string& line : p.tables) s << line << "\n";
  s << "[packing]\nformat = " << p.format << "\nsource = " << cdem::io::quoted(p.source.empty() ? p.path : p.source)
    << "\ntime = " << num(endTime) << "\nsteps = " << o.steps << "\nstatus = \"end_time\"\n";
  for (std::size_t i = 0; i < sim.bodies.size(); ++i) {
    const btRigidBody& b = *sim.bodies[i];
    const ParticleIn& q = p.particles[i];
    const btVector3 x = b.getCenterOfMassPosition() / kMm;
    btQuaternion r = b.getOrientation();
    r.normalize();
    const btVector3 v = b.getLinearVelocity() / kMm;
    const btVector3 w = b.getAngularVelocity();
    s << "\n[[particle]]\nshape = " << cdem::io::quoted(q.shape) << "\nmaterial = " << cdem::io::quoted(q.material)
      << "\nposition = " << vec3(x.x(), x.y(), x.z()) << "\norientation = [" << num(r.w()) << ", " << num(r.x())
      << ", " << num(r.y()) << ", " << num(r.z()) << "]\nvelocity = " << vec3(v.x(), v.y(), v.z())
      << "\nangular_velocity = " << vec3(w.x(), w.y(), w.z()) << "\n";
  }
  // Whole or not at all: write beside the target, then rename.
  const std::string tmp = o.output + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << s.str();
    if (!f) throw std::runtime_error(tmp + ": cannot write the packing");
  }
  std::filesystem::rename(tmp, o.output);
}

std::string sceneName(const Packing& p) {
  const std::string source = p.source.empty() ? p.path : p.source;
  return std::filesystem::path(source).stem().string();
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parseOptions(argc, argv);
  try {
    const auto setupStart = std::chrono::steady_clock::now();
    const Packing p = readPacking(o.input);
    const Coefficients c = coefficients(p);
    Sim sim;
    double marginMm = 0;
    build(sim, p, o, c, marginMm);
    const double setupWall = std::chrono::duration<double>(std::chrono::steady_clock::now() - setupStart).count();
    const std::size_t n = sim.bodies.size();
    std::cerr << "cdem_peer_bullet: " << n << " cuboids from " << o.input << ", " << o.steps << " steps of "
              << o.dt << " s, " << o.iterations << " solver iterations, margin " << marginMm << " mm, wall of "
              << o.wallSides << " boxes, floor " << (o.planeFloor ? "plane" : "box") << ", split depth "
              << o.splitDepth << " mm; body friction " << c.particleFriction << " (wall " << c.wallFriction
              << "), restitution " << c.particleRestitution << " (wall " << c.wallRestitution << ")\n";

    // Only stepSimulation is timed; the progress lines are taken between timed stretches.
    double wall = 0, cpu = 0;
    State deepestSeen;
    for (long done = 0; done < o.steps;) {
      const long chunk = o.progress > 0 ? std::min(o.progress, o.steps - done) : o.steps - done;
      const double cpu0 = cpuSeconds();
      const auto wall0 = std::chrono::steady_clock::now();
      for (long k = 0; k < chunk; ++k) sim.world.stepSimulation(o.dt, 0);  // one substep of dt
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      cpu += cpuSeconds() - cpu0;
      done += chunk;
      const State s = measure(sim);
      deepestSeen.deepest = std::max(deepestSeen.deepest, s.deepest);
      if (o.progress > 0)
        std::fprintf(stderr,
                     "  step %7ld  t = %.4f s  E_kin = %.3e J  v_max = %.3f m/s  top centre %.4f m  "
                     "contacts %ld (%ld points)  deepest %.2e m  asleep %ld  %.1f s cpu\n",
                     done, static_cast<double>(done) * o.dt, s.kineticJ, s.maxSpeed, s.top, s.manifolds, s.points,
                     s.deepest, s.asleep, cpu);
    }
    const State end = measure(sim);
    const long lostCount = lost(sim, p.vesselRadius);
    const double endTime = p.time + static_cast<double>(o.steps) * o.dt;
    writePacking(sim, p, o, endTime);

    const double particleSteps = static_cast<double>(n) * static_cast<double>(o.steps);
    const std::string scene = sceneName(p);
    std::string command = "cdem_peer_bullet";
    for (std::size_t i = 1; i < o.argv.size(); ++i) command += " " + o.argv[i];
    const int version = btGetVersion();
    const std::vector<std::pair<std::string, std::string>> fields = {
        {"code", cdem::io::quoted("bullet")},
        {"version", cdem::io::quoted("Bullet " + std::to_string(version / 100) + "." + std::to_string(version % 100))},
        {"package_version", cdem::io::quoted(firstLine("dpkg-query -W -f='${Version}' libbullet-dev 2>/dev/null"))},
        {"scene", cdem::io::quoted(scene)},
        {"particles", std::to_string(n)},
        {"steps", std::to_string(o.steps)},
        {"threads", "1"},
        {"wall_s", num(wall)},
        {"cpu_s", num(cpu)},
        {"particle_steps_per_s", num(particleSteps / wall)},
        {"particle_steps_per_cpu_s", num(particleSteps / cpu)},
        {"time_step_s", num(o.dt)},
        {"simulated_s", num(static_cast<double>(o.steps) * o.dt)},
        {"mode", cdem::io::quoted("bullet")},
        {"machine", "{\"cpu\": " + cdem::io::quoted(cpuModel()) + ", \"nproc\": " + std::to_string(processorCount()) + "}"},
        {"date", cdem::io::quoted(utcNow())},
        {"command", cdem::io::quoted(command)},
        {"solver_iterations", std::to_string(o.iterations)},
        {"margin_m", num(marginMm / kMm)},
        {"wall_sides", std::to_string(o.wallSides)},
        {"restitution_velocity_threshold_m_per_s", num(o.restitutionThreshold / kMm)},
        {"split_impulse_depth_m", num(o.splitDepth / kMm)},
        {"floor", cdem::io::quoted(o.planeFloor ? "plane" : "box")},
        {"sleeping", o.allowSleep ? "true" : "false"},
        {"setup_wall_s", num(setupWall)},
        {"lost_particles", std::to_string(lostCount)},
        {"kinetic_energy_J", num(end.kineticJ)},
        {"max_speed_m_per_s", num(end.maxSpeed)},
        {"contacts", std::to_string(end.manifolds)},
        {"contact_points", std::to_string(end.points)},
        {"deepest_penetration_m", num(deepestSeen.deepest)},
        {"packing", cdem::io::quoted(o.output)},
    };
    std::string line = "{", pretty = "{\n";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string sep = i + 1 < fields.size() ? "," : "";
      line += (i ? ", " : "") + cdem::io::quoted(fields[i].first) + ": " + fields[i].second;
      std::string value = fields[i].second;
      if (fields[i].first == "machine")  // laid out as the other peers' files have it
        value = "{\n    \"cpu\": " + cdem::io::quoted(cpuModel()) + ",\n    \"nproc\": " + std::to_string(processorCount()) + "\n  }";
      pretty += "  " + cdem::io::quoted(fields[i].first) + ": " + value + sep + "\n";
    }
    line += "}";
    pretty += "}\n";
    std::cout << line << std::endl;
    const std::string jsonPath = o.json.empty() ? "bench/results/peers-bullet-" + scene + "-1t.json" : o.json;
    if (jsonPath != "none") {
      const std::filesystem::path jp(jsonPath);
      if (jp.has_parent_path()) std::filesystem::create_directories(jp.parent_path());
      std::ofstream f(jsonPath);
      f << pretty;
      if (!f) throw std::runtime_error(jsonPath + ": cannot write the result");
    }
    std::cerr << "done: " << n << " cuboids x " << o.steps << " steps in " << wall << " s wall, " << cpu
              << " s cpu; " << lostCount << " outside the vessel; packing " << o.output << "\n";
    return lostCount > 0 ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "cdem_peer_bullet: " << e.what() << "\n";
    return 1;
  }
}
