// NumPy .npy (format version 1.0) reading and writing, little-endian, C order.
// Contract: write_npy produces files numpy.load reads with the given dtype and shape;
// read_npy accepts what numpy.save writes for the supported dtypes.
#pragma once

#include <complex>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tof::io {

// numpy dtype descriptors of the supported element types.
template <class T>
struct NpyDtype;
template <>
struct NpyDtype<float> {
  static constexpr const char* descr = "<f4";
};
template <>
struct NpyDtype<double> {
  static constexpr const char* descr = "<f8";
};
template <>
struct NpyDtype<std::complex<float>> {
  static constexpr const char* descr = "<c8";
};
template <>
struct NpyDtype<std::int32_t> {
  static constexpr const char* descr = "<i4";
};
template <>
struct NpyDtype<std::uint8_t> {
  static constexpr const char* descr = "|u1";
};
template <>
struct NpyDtype<std::uint16_t> {
  static constexpr const char* descr = "<u2";
};
template <>
struct NpyDtype<std::uint32_t> {
  static constexpr const char* descr = "<u4";
};
template <>
struct NpyDtype<std::uint64_t> {
  static constexpr const char* descr = "<u8";
};

// Serialises the .npy header + data (the whole file) to a byte string.
std::string encode_npy(const char* descr, const std::vector<std::size_t>& shape, const void* data,
                       std::size_t element_size);

// Writes `data` with `shape` to `path` atomically (temporary name, then rename).
// Throws std::runtime_error naming the file on failure; the size must match the shape.
template <class T>
void write_npy(const std::string& path, const std::vector<std::size_t>& shape, const std::vector<T>& data);

// Writes an array of `shape` row by row without holding it: `fill(r, out)` writes row r (the
// last axis, shape.back() elements) into out, for r = 0 .. product of the other axes - 1 in
// order. Atomic like write_npy.
template <class T>
void write_npy_rows(const std::string& path, const std::vector<std::size_t>& shape,
                    const std::function<void(std::size_t row, T* out)>& fill);

// A .npy file read into memory: dtype descriptor, shape and raw little-endian bytes.
struct NpyArray {
  std::string path;  // the file read, named in as()'s errors
  std::string descr;
  std::vector<std::size_t> shape;
  std::vector<char> bytes;
  std::size_t count() const;
  // Copies the data converted to T; throws when the dtype is not exactly NpyDtype<T>.
  template <class T>
  std::vector<T> as() const;
};

// Reads a .npy file. Throws std::runtime_error "file: what" (naming the header field at fault)
// on a path that is not a regular file (FIFO, device), malformed headers, Fortran order,
// unsupported dtypes, or a shape whose byte count overflows or exceeds the file's data.
NpyArray read_npy(const std::string& path);

}  // namespace tof::io
