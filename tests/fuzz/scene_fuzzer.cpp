// libFuzzer target: any bytes as a scene file. The parser must either return a scene or
// throw cdem::Error (with its message); anything else (a crash, a sanitizer report, another
// exception type) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cdem/io/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)cdem::io::readScene(text, "fuzz.toml");
  } catch (const cdem::Error&) {
  }
  return 0;
}
