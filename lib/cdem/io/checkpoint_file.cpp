#include "cdem/io/checkpoint_file.h"

#include <fstream>
#include <sstream>

#include "cdem/hash.h"
#include "cdem/io/atomic_file.h"
#include "cdem/world/byte_codec.h"

namespace cdem::io {

namespace {

constexpr char kMagic[8] = {'C', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};

std::uint64_t fnv1a(const std::string& bytes) {
  Fnv1a h;
  h.add(bytes.data(), bytes.size());
  return h.value();
}

void putString(ByteWriter& w, const std::string& s) {
  w.put(static_cast<std::uint64_t>(s.size()));
  for (char c : s) w.put(c);
}

std::string getString(ByteReader& r) {
  std::string s(r.count(1), '\0');
  for (char& c : s) c = r.get<char>();
  return s;
}

}  // namespace

std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "cannot open the file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeCheckpoint(const World& world, const std::string& scenePath,
                     const std::string& sceneText, const std::string& path) {
  std::string body;
  ByteWriter b(body);
  putString(b, scenePath);
  putString(b, sceneText);
  putString(b, world.saveState());
  std::string file(kMagic, sizeof(kMagic));
  ByteWriter h(file);
  h.put(static_cast<std::uint32_t>(kCheckpointFormat));
  h.put(static_cast<std::uint64_t>(body.size()));
  h.put(fnv1a(body));
  writeFileAtomic(path, file + body);
}

Checkpoint readCheckpoint(const std::string& path) {
  const std::string file = readTextFile(path);
  constexpr std::size_t header = sizeof(kMagic) + 4 + 8 + 8;
  if (file.size() < header || file.compare(0, sizeof(kMagic), kMagic, sizeof(kMagic)) != 0)
    throw InputError(path, 0, 0, "not a cdem checkpoint (it lacks the CDEMCKPT header); "
                                 "checkpoints are written by cdem run --checkpoint-every");
  const std::string head = file.substr(sizeof(kMagic), header - sizeof(kMagic));
  ByteReader h(head, path);
  const auto format = h.get<std::uint32_t>();
  const auto size = h.get<std::uint64_t>();
  const auto sum = h.get<std::uint64_t>();
  if (format != kCheckpointFormat)
    throw InputError(path, 0, 0, "checkpoint format " + std::to_string(format) +
                                     ", but this cdem reads format " +
                                     std::to_string(kCheckpointFormat));
  const std::string body = file.substr(header);
  if (body.size() != size)
    throw InputError(path, 0, 0, "the checkpoint is truncated or padded: its body has " +
                                     std::to_string(body.size()) + " bytes, the header says " +
                                     std::to_string(size));
  if (fnv1a(body) != sum)
    throw InputError(path, 0, 0, "the checkpoint is corrupt: its checksum does not match");
  try {
    ByteReader r(body, path);
    Checkpoint c;
    c.scenePath = getString(r);
    c.sceneText = getString(r);
    c.state = getString(r);
    return c;
  } catch (const Error& e) {
    throw InputError(path, 0, 0, e.what());
  }
}

}  // namespace cdem::io
