#pragma once
// FNV-1a, 64 bit: a fingerprint of raw bytes, for checksums and for "the same bits" checks
// (determinism, restart). Not for security.
#include <cstddef>
#include <cstdint>

namespace cdem {

class Fnv1a {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) h_ = (h_ ^ b[k]) * 1099511628211ull;
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

}  // namespace cdem
