// OFF and PLY, read directly (see mesh_readers.h for why not through assimp).
//
// Both readers take the whole file into memory (mesh_file.cpp has already refused files
// over kMaxMeshFileBytes) and walk it once. Every count a header declares is compared with
// the bytes left before anything is reserved, so a corrupt count costs an error, not
// gigabytes; every loop is bounded by the bytes it consumes.
#include "cdem/io/mesh_readers.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <system_error>

#include "cdem/io/mesh_file.h"

namespace cdem::io::detail {

void fail(const std::string& path, const std::string& message) {
  throw Error(fmt::format("{}: {}", path, message));
}

std::string tooManyTriangles(std::size_t n) {
  return fmt::format("has {} triangles, more than the {} allowed for a particle mesh; "
                     "simplify it (a particle needs a few hundred to a few thousand) and try "
                     "again",
                     n, kMaxMeshTriangles);
}

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened for reading (check its permissions)");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// The words of one line (split at blanks, tabs and carriage returns).
void split(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  std::size_t k = 0;
  while (true) {
    while (k < line.size() && isSpace(line[k])) ++k;
    if (k == line.size()) return;
    const std::size_t start = k;
    while (k < line.size() && !isSpace(line[k])) ++k;
    words.push_back(line.substr(start, k - start));
  }
}

/// Walks a text line by line; lines count from 1.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  int number() const { return number_; }           ///< of the line last returned
  std::size_t offset() const { return pos_; }      ///< the first byte after it
 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

/// Walks a text word by word across lines, knowing the line of the last word.
class Words {
 public:
  Words(std::string_view text, std::size_t from, int line) : text_(text), pos_(from), line_(line) {}
  bool next(std::string_view& word) {
    while (pos_ < text_.size() && (isSpace(text_[pos_]) || text_[pos_] == '\n')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ == text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '\n') ++pos_;
    word = text_.substr(start, pos_ - start);
    return true;
  }
  int line() const { return line_; }
 private:
  std::string_view text_;
  std::size_t pos_;
  int line_;
};

/// The whole word as a number of type T (a leading '+' allowed). For doubles, "nan" and
/// "inf" are read, so that readMesh can refuse them with the message it gives for every
/// format.
template <class T>
bool parseWhole(std::string_view w, T& out) {
  if (!w.empty() && w[0] == '+') w.remove_prefix(1);
  const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
  return !w.empty() && r.ec == std::errc() && r.ptr == w.data() + w.size();
}

/// A header that promises more than the rest of the file could hold is corrupt; saying so
/// before reserving keeps a hostile count from asking for gigabytes.
void refuseUnholdable(const std::string& path, long double needed, std::size_t left,
                      const std::string& what) {
  if (needed > static_cast<long double>(left))
    fail(path, fmt::format("its header declares {}, more than the {} bytes after the header "
                           "can hold: the file is corrupt or truncated",
                           what, left));
}

// ---- PLY ----------------------------------------------------------------------------

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool plyType(std::string_view w, PlyType& out) {
  struct Named {
    const char* name;
    PlyType type;
  };
  static const Named kTypes[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Named& t : kTypes)
    if (w == t.name) {
      out = t.type;
      return true;
    }
  return false;
}

std::size_t byteSize(PlyType t) {
  switch (t) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 8;
}

bool isIntegerType(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

/// One binary value, in the file's byte order, as a double (every PLY type fits exactly).
double decode(const unsigned char* p, PlyType t, bool bigEndian) {
  const std::size_t n = byteSize(t);
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < n; ++k)
    u |= static_cast<std::uint64_t>(p[bigEndian ? n - 1 - k : k]) << (8 * k);
  switch (t) {
    case PlyType::Int8: return static_cast<std::int8_t>(static_cast<std::uint8_t>(u));
    case PlyType::UInt8: return static_cast<double>(u);
    case PlyType::Int16: return static_cast<std::int16_t>(static_cast<std::uint16_t>(u));
    case PlyType::UInt16: return static_cast<double>(u);
    case PlyType::Int32: return static_cast<std::int32_t>(static_cast<std::uint32_t>(u));
    case PlyType::UInt32: return static_cast<double>(u);
    case PlyType::Float32: {
      const std::uint32_t bits = static_cast<std::uint32_t>(u);
      float f = 0.0f;
      std::memcpy(&f, &bits, sizeof f);
      return static_cast<double>(f);
    }
    case PlyType::Float64: {
      double d = 0.0;
      std::memcpy(&d, &u, sizeof d);
      return d;
    }
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  ///< of the value, or of a list's items
  bool list = false;
  PlyType countType = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  int line = 0;  ///< of its header line
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

/// What readPly takes from the elements it walks through.
struct PlyTargets {
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  int x = -1, y = -1, z = -1;  ///< property indices in the vertex element
  int corners = -1;            ///< the index list in the face element
};

PlyTargets findTargets(const std::string& path, const std::vector<PlyElement>& elements) {
  PlyTargets t;
  for (const PlyElement& e : elements) {
    const PlyElement** slot = e.name == "vertex" ? &t.vertex : e.name == "face" ? &t.face : nullptr;
    if (!slot) continue;
    if (*slot)
      fail(path, fmt::format("line {} of the PLY header declares a second '{}' element",
                             e.line, e.name));
    *slot = &e;
  }
  if (!t.vertex)
    fail(path, "the PLY header has no vertex element; expected 'element vertex N' with "
               "properties x, y and z");
  for (std::size_t k = 0; k < t.vertex->properties.size(); ++k) {
    const PlyProperty& p = t.vertex->properties[k];
    int* slot = p.name == "x" ? &t.x : p.name == "y" ? &t.y : p.name == "z" ? &t.z : nullptr;
    if (slot && !p.list) *slot = static_cast<int>(k);
  }
  if (t.x < 0 || t.y < 0 || t.z < 0)
    fail(path, fmt::format("the vertex element (line {} of the PLY header) needs the scalar "
                           "properties x, y and z",
                           t.vertex->line));
  if (t.face) {
    for (std::size_t k = 0; k < t.face->properties.size(); ++k) {
      const PlyProperty& p = t.face->properties[k];
      if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        t.corners = static_cast<int>(k);
    }
    if (t.corners < 0)
      fail(path, fmt::format("the face element (line {} of the PLY header) needs a list "
                             "property vertex_indices",
                             t.face->line));
  }
  return t;
}

/// Parses the header up to end_header; `body` is then the offset of the first data byte
/// and `bodyLine` the number of the line it starts.
std::vector<PlyElement> readPlyHeader(const std::string& path, const std::string& text,
                                      PlyFormat& format, std::size_t& body, int& bodyLine) {
  Lines lines(text);
  std::string_view line;
  std::vector<std::string_view> words;
  const auto bad = [&](const std::string& what) {
    fail(path, fmt::format("line {} of the PLY header {}", lines.number(), what));
  };
  if (!lines.next(line) || (split(line, words), words.size() != 1 || words[0] != "ply"))
    fail(path, "line 1: a PLY file starts with the line 'ply'");
  bool haveFormat = false;
  std::vector<PlyElement> elements;
  while (true) {
    if (!lines.next(line))
      fail(path, "the PLY header has no end_header line: the file is truncated or not PLY");
    split(line, words);
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (!haveFormat && key != "format") bad("comes before the format line (line 2 of a PLY file)");
    if (key == "format") {
      if (haveFormat) bad("is a second format line");
      if (words.size() != 3 || words[2] != "1.0")
        bad("must read 'format ascii 1.0', 'format binary_little_endian 1.0' or "
            "'format binary_big_endian 1.0'");
      if (words[1] == "ascii") format = PlyFormat::Ascii;
      else if (words[1] == "binary_little_endian") format = PlyFormat::BinaryLittleEndian;
      else if (words[1] == "binary_big_endian") format = PlyFormat::BinaryBigEndian;
      else bad(fmt::format("names the format '{}'; PLY is ascii, binary_little_endian or "
                           "binary_big_endian", words[1]));
      haveFormat = true;
    } else if (key == "element") {
      long long count = -1;
      if (words.size() != 3 || !parseWhole(words[2], count) || count < 0)
        bad("must read 'element NAME COUNT', with a count of 0 or more");
      elements.push_back({std::string(words[1]), static_cast<std::uint64_t>(count),
                          lines.number(), {}});
    } else if (key == "property") {
      if (elements.empty()) bad("declares a property before any element");
      PlyProperty p;
      const bool scalar = words.size() == 3 && plyType(words[1], p.type);
      const bool list = words.size() == 5 && words[1] == "list" && plyType(words[2], p.countType) &&
                        isIntegerType(p.countType) && plyType(words[3], p.type);
      if (!scalar && !list)
        bad("is not 'property TYPE NAME' or 'property list COUNTTYPE TYPE NAME' with PLY "
            "types (char, uchar, short, ushort, int, uint, float, double, or int8 ... "
            "float64; a list's count takes an integer type): the file is corrupt");
      p.list = list;
      p.name = std::string(words.back());
      elements.back().properties.push_back(std::move(p));
    } else {
      bad("is not a header line (format, element, property, comment, obj_info or "
          "end_header): the file is corrupt");
    }
  }
  if (!haveFormat) fail(path, "the PLY header has no format line");
  body = lines.offset();
  bodyLine = lines.number() + 1;
  return elements;
}

// A binary record takes at least its fixed bytes, an ASCII one a byte per value, and each
// at least one byte: no count can run a loop that the file, with `left` bytes after its
// header, cannot feed.
void refuseCountsBeyondTheFile(const std::string& path, const std::vector<PlyElement>& elements, const PlyTargets& t,
                               bool ascii, std::size_t left) {
  long double needed = 0;
  for (const PlyElement& e : elements) {
    std::size_t record = 0;
    for (const PlyProperty& p : e.properties) record += ascii ? 1 : byteSize(p.list ? p.countType : p.type);
    needed += static_cast<long double>(e.count) * static_cast<long double>(std::max<std::size_t>(record, 1));
    refuseUnholdable(path, needed, left, fmt::format("{} '{}' elements (line {})", e.count, e.name, e.line));
  }
  if (t.face && t.face->count > kMaxMeshTriangles) fail(path, tooManyTriangles(t.face->count));
}

}  // namespace

PolygonMesh readPly(const std::string& path) {
  const std::string text = slurp(path);
  PlyFormat format = PlyFormat::Ascii;
  std::size_t body = 0;
  int bodyLine = 0;
  const std::vector<PlyElement> elements = readPlyHeader(path, text, format, body, bodyLine);
  const PlyTargets t = findTargets(path, elements);
  const bool ascii = format == PlyFormat::Ascii;
  const bool bigEndian = format == PlyFormat::BinaryBigEndian;
  const std::size_t left = text.size() - std::min(body, text.size());

  refuseCountsBeyondTheFile(path, elements, t, ascii, left);

  const long long vertexCount = static_cast<long long>(t.vertex->count);
  PolygonMesh mesh;
  // Grown as records are read; the reserve is what a minimal record of the rest could hold.
  mesh.points.reserve(std::min<std::size_t>(t.vertex->count, left / 6));
  if (t.face) mesh.sizes.reserve(std::min<std::size_t>(t.face->count, left / 8));

  // One value at a time, in either encoding; `where` names it for messages.
  Words words(text, body, bodyLine);
  const unsigned char* at = reinterpret_cast<const unsigned char*>(text.data()) + std::min(body, text.size());
  const unsigned char* const end = reinterpret_cast<const unsigned char*>(text.data()) + text.size();
  std::string_view word;
  const auto next = [&](PlyType type, const auto& where) -> double {
    if (ascii) {
      if (!words.next(word)) fail(path, fmt::format("the file ends inside {}: it is truncated", where()));
      double v = 0.0;
      if (!parseWhole(word, v))
        fail(path, fmt::format("line {}: '{}' is not a number ({})", words.line(), word, where()));
      return v;
    }
    const std::size_t n = byteSize(type);
    if (static_cast<std::size_t>(end - at) < n)
      fail(path, fmt::format("the file ends inside {}: it is truncated", where()));
    const double v = decode(at, type, bigEndian);
    at += n;
    return v;
  };
  const auto lineNote = [&]() { return ascii ? fmt::format("line {}: ", words.line()) : std::string(); };

  for (const PlyElement& e : elements) {
    for (std::uint64_t r = 0; r < e.count; ++r) {
      if (&e == t.vertex) mesh.points.emplace_back(Vec3::Zero());
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        const auto where = [&]() { return fmt::format("{} {} of {}, property {}", e.name, r, e.count, p.name); };
        if (!p.list) {
          const double v = next(p.type, where);
          if (&e == t.vertex) {
            const int slot = static_cast<int>(k);
            if (slot == t.x) mesh.points.back().x() = v;
            if (slot == t.y) mesh.points.back().y() = v;
            if (slot == t.z) mesh.points.back().z() = v;
          }
          continue;
        }
        const double n = next(p.countType, where);
        if (!(n >= 0 && n == std::floor(n)))
          fail(path, fmt::format("{}the list length {} is not a count ({})", lineNote(), n, where()));
        const auto items = static_cast<std::uint64_t>(n);
        // Binary lists are checked whole here; ASCII ones run out of words at the end.
        if (!ascii && static_cast<long double>(items) * byteSize(p.type) > static_cast<long double>(end - at))
          fail(path, fmt::format("the file ends inside {}: it is truncated", where()));
        const bool corners = &e == t.face && static_cast<int>(k) == t.corners;
        for (std::uint64_t c = 0; c < items; ++c) {
          const double v = next(p.type, where);
          if (!corners) continue;
          if (!(v >= 0 && v < static_cast<double>(vertexCount) && v == std::floor(v)))
            fail(path, fmt::format("{}face {} has the corner {}, which is not a vertex index "
                                   "from 0 to {}",
                                   lineNote(), r, v, vertexCount - 1));
          mesh.corners.push_back(static_cast<int>(v));
        }
        if (corners) mesh.sizes.push_back(static_cast<std::uint32_t>(items));
      }
    }
  }
  return mesh;
}

PolygonMesh readOff(const std::string& path) {
  const std::string text = slurp(path);
  Lines lines(text);
  std::vector<std::string_view> words;
  // The words of the next line that has any, comments cut.
  const auto nextLine = [&]() {
    std::string_view line;
    while (lines.next(line)) {
      split(line.substr(0, line.find('#')), words);
      if (!words.empty()) return true;
    }
    return false;
  };
  const auto bad = [&](const std::string& what) {
    fail(path, fmt::format("line {}: {}", lines.number(), what));
  };
  if (!nextLine() || words[0] != "OFF")
    bad("an OFF file starts with the word OFF (other variants, such as COFF or NOFF, are not "
        "read)");
  words.erase(words.begin());  // the counts may follow "OFF" on its line or stand on the next
  if (words.empty() && !nextLine()) bad("the file ends before the counts line");
  long long vertices = 0, faces = 0, edges = 0;
  if (words.size() < 2 || !parseWhole(words[0], vertices) || !parseWhole(words[1], faces) ||
      (words.size() > 2 && !parseWhole(words[2], edges)) || vertices < 0 || faces < 0)
    bad("the counts line must hold the numbers of vertices, faces and edges");
  if (static_cast<std::size_t>(faces) > kMaxMeshTriangles)
    fail(path, tooManyTriangles(static_cast<std::size_t>(faces)));

  // Every line is read before it is stored, so a count larger than the file only ends in
  // "the file ends after ..."; the reserve is what minimal lines of the rest could hold
  // ("0 0 0\n", "3 0 1 2\n").
  const std::size_t left = text.size() - std::min(lines.offset(), text.size());
  PolygonMesh mesh;
  mesh.points.reserve(std::min(static_cast<std::size_t>(vertices), left / 6));
  for (long long v = 0; v < vertices; ++v) {
    if (!nextLine()) bad(fmt::format("the file ends after {} of its {} vertices", v, vertices));
    Vec3 p;
    if (words.size() < 3 || !parseWhole(words[0], p.x()) || !parseWhole(words[1], p.y()) ||
        !parseWhole(words[2], p.z()))
      bad("a vertex line must start with three numbers, x y z");
    mesh.points.push_back(p);
  }
  mesh.sizes.reserve(std::min(static_cast<std::size_t>(faces), left / 8));
  for (long long f = 0; f < faces; ++f) {
    if (!nextLine()) bad(fmt::format("the file ends after {} of its {} faces", f, faces));
    long long n = 0;
    if (!parseWhole(words[0], n) || n < 3 || words.size() < static_cast<std::size_t>(n) + 1)
      bad("a face line must give its number of corners (3 or more), then that many vertex "
          "indices");
    for (long long c = 1; c <= n; ++c) {
      const std::string_view w = words[static_cast<std::size_t>(c)];
      long long index = 0;
      if (!parseWhole(w, index) || index < 0 || index >= vertices)
        bad(fmt::format("face corner '{}' is not a vertex index from 0 to {}", w, vertices - 1));
      mesh.corners.push_back(static_cast<int>(index));
    }
    mesh.sizes.push_back(static_cast<std::uint32_t>(n));
  }
  return mesh;
}

}  // namespace cdem::io::detail
