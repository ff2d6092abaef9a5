#pragma once
// NumPy arrays of the world's state for the module (cdem_module.cpp): read-only views of
// its own storage, and fresh copies for what it does not store as arrays (the contacts).
#include <pybind11/numpy.h>

#include <cstdint>
#include <type_traits>
#include <vector>

#include "cdem/common.h"

namespace cdem::python {

namespace py = pybind11;

/// A read-only view of `count` rows of `columns` values of T, `rowBytes` apart, kept alive
/// by `owner`. The world's arrays never move while it lives (World::particles).
template <class T>
py::array view(py::handle owner, const T* data, std::size_t count, std::size_t columns, std::size_t rowBytes,
               const char* dtype = nullptr) {
  const py::dtype type = dtype ? py::dtype(dtype) : py::dtype::of<T>();
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)}, strides{static_cast<py::ssize_t>(rowBytes)};
  if (columns > 1) {
    shape.push_back(static_cast<py::ssize_t>(columns));
    strides.push_back(static_cast<py::ssize_t>(sizeof(T)));
  }
  if (count == 0) return py::array(type, shape, strides);
  py::array a(type, shape, strides, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

inline py::array vec3View(py::handle owner, const std::vector<Vec3>& v) {
  return view(owner, v.empty() ? nullptr : v.data()->data(), v.size(), 3, sizeof(Vec3));
}

template <class T>
py::array scalarView(py::handle owner, const std::vector<T>& v, const char* dtype = nullptr) {
  return view(owner, v.data(), v.size(), 1, sizeof(T), dtype);
}

/// A fresh (M, 3) array filled by f(i, row).
template <class F>
py::array_t<double> vec3Copy(std::size_t m, F&& f) {
  py::array_t<double> a({static_cast<py::ssize_t>(m), static_cast<py::ssize_t>(3)});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec3 v = f(i);
    for (py::ssize_t k = 0; k < 3; ++k) r(static_cast<py::ssize_t>(i), k) = v[k];
  }
  return a;
}

template <class T, class F>
py::array_t<T> scalarCopy(std::size_t m, F&& f) {
  py::array_t<T> a(static_cast<py::ssize_t>(m));
  auto r = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < m; ++i) r(static_cast<py::ssize_t>(i)) = f(i);
  return a;
}

// A contact field's array of M rows: (M,) for numbers (uint8 for kinds), (M, 3) for vectors,
// (M, 3, 3) for tensors.
template <class T>
py::array fieldArray(std::size_t m) {
  const auto rows = static_cast<py::ssize_t>(m);
  if constexpr (std::is_same_v<T, Vec3>) return py::array_t<double>({rows, py::ssize_t{3}});
  else if constexpr (std::is_same_v<T, Mat3>) return py::array_t<double>({rows, py::ssize_t{3}, py::ssize_t{3}});
  else if constexpr (std::is_enum_v<T>) return py::array_t<std::uint8_t>(rows);
  else return py::array_t<T>(rows);
}

template <class T>
void setRow(py::array& a, std::size_t i, const T& v) {
  const auto row = static_cast<py::ssize_t>(i);
  if constexpr (std::is_same_v<T, Vec3>) {
    auto r = a.mutable_unchecked<double, 2>();
    for (py::ssize_t k = 0; k < 3; ++k) r(row, k) = v[k];
  } else if constexpr (std::is_same_v<T, Mat3>) {
    auto r = a.mutable_unchecked<double, 3>();
    for (py::ssize_t j = 0; j < 3; ++j)
      for (py::ssize_t k = 0; k < 3; ++k) r(row, j, k) = v(j, k);
  } else if constexpr (std::is_enum_v<T>) {
    a.mutable_unchecked<std::uint8_t, 1>()(row) = static_cast<std::uint8_t>(v);
  } else {
    a.mutable_unchecked<T, 1>()(row) = v;
  }
}

}  // namespace cdem::python
