#pragma once
// Plain binary encoding of the world's state for checkpoints: fixed-width little-endian
// fields, written one by one (never as raw structs, whose padding bytes are undefined), so
// that the same state always gives the same bytes.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "cdem/common.h"
#include "cdem/contact/contact.h"

namespace cdem {

class ByteWriter {
 public:
  explicit ByteWriter(std::string& out) : out_(out) {}
  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic<T>::value || std::is_enum<T>::value, "a scalar");
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }
  void put(bool v) { put(static_cast<std::uint8_t>(v ? 1 : 0)); }
  void put(const Vec3& v) {
    for (int k = 0; k < 3; ++k) put(v[k]);
  }
  void put(const Quat& q) {
    for (int k = 0; k < 4; ++k) put(q.coeffs()[k]);
  }
  void put(const Mat3& m) {
    for (int k = 0; k < 9; ++k) put(m.data()[k]);
  }

 private:
  std::string& out_;
};

class ByteReader {
 public:
  ByteReader(const std::string& in, std::string what) : in_(in), what_(std::move(what)) {}
  template <class T>
  T get() {
    static_assert(std::is_arithmetic<T>::value || std::is_enum<T>::value, "a scalar");
    if (pos_ + sizeof(T) > in_.size()) throw Error(what_ + ": the state ends early (truncated file)");
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  Vec3 vec3() {
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = get<double>();
    return v;
  }
  Quat quat() {
    Quat q;
    for (int k = 0; k < 4; ++k) q.coeffs()[k] = get<double>();
    return q;
  }
  Mat3 mat3() {
    Mat3 m;
    for (int k = 0; k < 9; ++k) m.data()[k] = get<double>();
    return m;
  }
  /// Any field a ByteWriter puts, into v; a bool is a byte, true unless zero.
  template <class T>
  void read(T& v) {
    v = get<T>();
  }
  void read(bool& v) { v = get<std::uint8_t>() != 0; }
  void read(Vec3& v) { v = vec3(); }
  void read(Quat& q) { q = quat(); }
  void read(Mat3& m) { m = mat3(); }
  /// A count of elements that each take at least `minBytes`: refuses one the rest of the
  /// input cannot hold, so that a corrupt count cannot ask for gigabytes.
  std::size_t count(std::size_t minBytes) {
    const auto n = get<std::uint64_t>();
    if (n > (in_.size() - pos_) / std::max<std::size_t>(minBytes, 1))
      throw Error(what_ + ": a count of " + std::to_string(n) + " does not fit the file");
    return static_cast<std::size_t>(n);
  }
  bool atEnd() const { return pos_ == in_.size(); }

 private:
  const std::string& in_;
  std::string what_;
  std::size_t pos_ = 0;
};

/// A contact record field by field (forEachContactField), as the checkpoint holds it.
inline void putRecord(ByteWriter& w, const ContactRecord& c) {
  forEachContactField(c, [&](const char*, const auto& field, auto) { w.put(field); });
}

inline ContactRecord getRecord(ByteReader& r) {
  ContactRecord c;
  forEachContactField(c, [&](const char*, auto& field, auto) { r.read(field); });
  return c;
}

}  // namespace cdem
