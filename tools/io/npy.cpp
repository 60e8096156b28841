#include "tools/io/npy.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/io/atomic_file.h"

namespace tof::io {

static_assert(sizeof(std::complex<float>) == 8, "complex64 layout");

std::string encode_npy(const char* descr, const std::vector<std::size_t>& shape, const void* data,
                       std::size_t element_size) {
  std::ostringstream dict;
  dict << "{'descr': '" << descr << "', 'fortran_order': False, 'shape': (";
  std::size_t count = 1;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict << shape[i] << (shape.size() == 1 ? "," : (i + 1 < shape.size() ? ", " : ""));
    count *= shape[i];
  }
  dict << "), }";
  std::string header = dict.str();
  // Magic (6) + version (2) + header length (2) + header, padded with spaces and a final
  // newline to a multiple of 64 bytes (format 1.0).
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>(header.size() & 0xff));
  out.push_back(static_cast<char>((header.size() >> 8) & 0xff));
  out += header;
  out.append(static_cast<const char*>(data), count * element_size);
  return out;
}

template <class T>
void write_npy(const std::string& path, const std::vector<std::size_t>& shape, const std::vector<T>& data) {
  std::size_t count = 1;
  for (std::size_t s : shape) count *= s;
  if (count != data.size())
    throw std::runtime_error(path + ": internal error: array of " + std::to_string(data.size()) +
                             " elements does not match its shape (" + std::to_string(count) + ")");
  write_file_atomic(path, encode_npy(NpyDtype<T>::descr, shape, data.data(), sizeof(T)));
}

template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<float>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<double>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&,
                        const std::vector<std::complex<float>>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::int32_t>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::uint8_t>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::uint16_t>&);

std::size_t NpyArray::count() const {
  std::size_t n = 1;
  for (std::size_t s : shape) n *= s;
  return n;
}

template <class T> std::vector<T> NpyArray::as() const {
  if (descr != NpyDtype<T>::descr)
    throw std::runtime_error("array has dtype " + descr + ", expected " + NpyDtype<T>::descr);
  std::vector<T> out(count());
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}
template std::vector<float> NpyArray::as() const;
template std::vector<double> NpyArray::as() const;
template std::vector<std::complex<float>> NpyArray::as() const;
template std::vector<std::int32_t> NpyArray::as() const;
template std::vector<std::uint8_t> NpyArray::as() const;
template std::vector<std::uint16_t> NpyArray::as() const;

namespace {
// Finds the value text after 'key': in a numpy header dict.
std::string dict_value(const std::string& header, const std::string& key, const std::string& path) {
  const std::string k = "'" + key + "':";
  const auto pos = header.find(k);
  if (pos == std::string::npos) throw std::runtime_error(path + ": npy header has no '" + key + "'");
  std::size_t i = pos + k.size();
  while (i < header.size() && header[i] == ' ') ++i;
  std::size_t end = i;
  if (header[i] == '(') end = header.find(')', i) + 1;
  else if (header[i] == '\'') end = header.find('\'', i + 1) + 1;
  else end = header.find_first_of(",}", i);
  if (end == std::string::npos || end <= i) throw std::runtime_error(path + ": malformed npy header");
  return header.substr(i, end - i);
}

std::size_t element_size(const std::string& descr) {
  if (descr == "<f4" || descr == "<i4") return 4;
  if (descr == "<f8" || descr == "<c8") return 8;
  if (descr == "|u1") return 1;
  if (descr == "<u2") return 2;
  return 0;
}
}  // namespace

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw std::runtime_error(path + ": not a .npy file (bad magic)");
  std::size_t header_len = 0;
  if (magic[6] == 1) {
    unsigned char l[2];
    if (!in.read(reinterpret_cast<char*>(l), 2)) throw std::runtime_error(path + ": truncated npy header");
    header_len = l[0] | (l[1] << 8);
  } else if (magic[6] == 2 || magic[6] == 3) {
    unsigned char l[4];
    if (!in.read(reinterpret_cast<char*>(l), 4)) throw std::runtime_error(path + ": truncated npy header");
    header_len = l[0] | (l[1] << 8) | (l[2] << 16) | (static_cast<std::size_t>(l[3]) << 24);
  } else {
    throw std::runtime_error(path + ": unsupported npy format version " + std::to_string(magic[6]));
  }
  std::string header(header_len, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(header_len)))
    throw std::runtime_error(path + ": truncated npy header");
  NpyArray a;
  std::string d = dict_value(header, "descr", path);
  a.descr = d.substr(1, d.size() - 2);
  if (a.descr == "<u1" || a.descr == "u1") a.descr = "|u1";
  if (dict_value(header, "fortran_order", path) != "False")
    throw std::runtime_error(path + ": Fortran-ordered arrays are not supported (save with C order)");
  const std::size_t es = element_size(a.descr);
  if (es == 0)
    throw std::runtime_error(path + ": unsupported dtype '" + a.descr +
                             "' (supported: <f4, <f8, <c8, <i4, |u1, <u2)");
  std::string shape = dict_value(header, "shape", path);
  std::istringstream ss(shape.substr(1, shape.size() - 2));
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.find_first_not_of(' ') == std::string::npos) continue;
    a.shape.push_back(static_cast<std::size_t>(std::stoull(item)));
  }
  a.bytes.resize(a.count() * es);
  if (!in.read(a.bytes.data(), static_cast<std::streamsize>(a.bytes.size())))
    throw std::runtime_error(path + ": truncated data (expected " + std::to_string(a.bytes.size()) + " bytes)");
  return a;
}

}  // namespace tof::io
