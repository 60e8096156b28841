#include "tools/io/npy.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include "tof/check.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tof/regular_file.h"
#include "tools/io/atomic_file.h"

namespace tof::io {

static_assert(sizeof(std::complex<float>) == 8, "complex64 layout");

namespace {

// The .npy header (magic, version, length, dict) of an array; `count` receives its element count.
std::string npy_header(const char* descr, const std::vector<std::size_t>& shape, std::size_t& count) {
  std::ostringstream dict;
  dict << "{'descr': '" << descr << "', 'fortran_order': False, 'shape': (";
  count = 1;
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
  return out;
}

}  // namespace

std::string encode_npy(const char* descr, const std::vector<std::size_t>& shape, const void* data,
                       std::size_t element_size) {
  std::size_t count = 0;
  std::string out = npy_header(descr, shape, count);
  out.append(static_cast<const char*>(data), count * element_size);
  return out;
}

template <class T>
void write_npy_rows(const std::string& path, const std::vector<std::size_t>& shape,
                    const std::function<void(std::size_t row, T* out)>& fill) {
  std::size_t count = 0;
  std::string header = npy_header(NpyDtype<T>::descr, shape, count);
  const std::size_t len = shape.empty() ? 1 : shape.back(), rows = len ? count / len : 0;
  // About 4 MiB of rows per chunk.
  const std::size_t per_chunk =
      std::max<std::size_t>(1, (std::size_t{4} << 20) / std::max<std::size_t>(1, len * sizeof(T)));
  std::vector<T> buf;
  std::size_t r = 0;
  bool first = true;
  write_file_atomic_chunks(path, [&](std::string& chunk) {
    if (first) {
      chunk.swap(header);
      first = false;
      return rows > 0;
    }
    const std::size_t n = std::min(per_chunk, rows - r);
    buf.assign(n * len, T{});
    for (std::size_t i = 0; i < n; ++i) fill(r + i, buf.data() + i * len);
    r += n;
    chunk.assign(reinterpret_cast<const char*>(buf.data()), buf.size() * sizeof(T));
    return r < rows;
  });
}
template void write_npy_rows(const std::string&, const std::vector<std::size_t>&,
                             const std::function<void(std::size_t, float*)>&);

template <class T>
void write_npy(const std::string& path, const std::vector<std::size_t>& shape, const std::vector<T>& data) {
  std::size_t count = 1;
  for (std::size_t s : shape) count *= s;
  TOF_CHECK_EQ(data.size(), count) << path << ": the array does not match its shape";
  write_file_atomic(path, encode_npy(NpyDtype<T>::descr, shape, data.data(), sizeof(T)));
}

template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<float>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<double>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::complex<float>>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::int32_t>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::uint8_t>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::uint16_t>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::uint32_t>&);
template void write_npy(const std::string&, const std::vector<std::size_t>&, const std::vector<std::uint64_t>&);

std::size_t NpyArray::count() const {
  // read_npy checked that the product fits (and matches the file's data size).
  std::size_t n = 1;
  for (std::size_t s : shape) n *= s;
  return n;
}

template <class T>
std::vector<T> NpyArray::as() const {
  if (descr != NpyDtype<T>::descr)
    throw std::runtime_error((path.empty() ? std::string("array") : path) + ": npy header 'descr' is " + descr +
                             ", expected " + NpyDtype<T>::descr);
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
template std::vector<std::uint32_t> NpyArray::as() const;
template std::vector<std::uint64_t> NpyArray::as() const;

namespace {
// Largest header accepted: numpy writes headers of a few hundred bytes; format 2.0 allows 4 GiB.
constexpr std::size_t kMaxHeader = 1 << 20;

// Finds the value text after 'key': in a numpy header dict.
std::string dict_value(const std::string& header, const std::string& key, const std::string& path) {
  const std::string k = "'" + key + "':";
  const auto pos = header.find(k);
  if (pos == std::string::npos) throw std::runtime_error(path + ": npy header has no '" + key + "'");
  std::size_t i = pos + k.size();
  while (i < header.size() && header[i] == ' ') ++i;
  if (i >= header.size()) throw std::runtime_error(path + ": npy header field '" + key + "' has no value");
  std::size_t end = std::string::npos;
  if (header[i] == '(')
    end = header.find(')', i);
  else if (header[i] == '\'')
    end = header.find('\'', i + 1);
  else
    end = header.find_first_of(",}", i);
  if (end == std::string::npos) throw std::runtime_error(path + ": npy header field '" + key + "' is not terminated");
  if (header[i] == '(' || header[i] == '\'') ++end;  // keep the closing bracket or quote
  if (end <= i) throw std::runtime_error(path + ": npy header field '" + key + "' is empty");
  return header.substr(i, end - i);
}

std::size_t element_size(const std::string& descr) {
  if (descr == "<f4" || descr == "<i4" || descr == "<u4") return 4;
  if (descr == "<f8" || descr == "<c8" || descr == "<u8") return 8;
  if (descr == "|u1") return 1;
  if (descr == "<u2") return 2;
  return 0;
}

// The dimensions of a shape tuple text "(3, 4)", "(3,)" or "()": decimal integers only.
std::vector<std::size_t> parse_shape(const std::string& text, const std::string& path) {
  const auto bad = [&](const std::string& why) {
    return std::runtime_error(path + ": npy header field 'shape' " + text + ": " + why);
  };
  if (text.size() < 2 || text.front() != '(' || text.back() != ')') throw bad("expected a tuple (d0, d1, ...)");
  std::vector<std::size_t> shape;
  const std::string body = text.substr(1, text.size() - 2);
  std::size_t i = 0;
  while (i < body.size()) {
    while (i < body.size() && body[i] == ' ') ++i;
    if (i >= body.size()) break;
    std::size_t v = 0;
    const char* b = body.data() + i;
    const auto [ptr, ec] = std::from_chars(b, body.data() + body.size(), v);
    if (ec == std::errc::result_out_of_range) throw bad("dimension " + std::to_string(shape.size()) + " overflows");
    if (ec != std::errc() || ptr == b)
      throw bad("dimension " + std::to_string(shape.size()) + " is not a non-negative integer");
    shape.push_back(v);
    i = static_cast<std::size_t>(ptr - body.data());
    while (i < body.size() && body[i] == ' ') ++i;
    if (i < body.size() && body[i] != ',')
      throw bad("expected ',' after dimension " + std::to_string(shape.size() - 1));
    ++i;
  }
  if (shape.size() > 32) throw bad("more than 32 dimensions");
  return shape;
}

using files::read_exact;

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};
}  // namespace

NpyArray read_npy(const std::string& path) {
  // Regular files only, of any size (an array may exceed files::kMaxFileBytes): a FIFO would
  // block, a device (/dev/zero) has no end (tof/regular_file.h).
  Fd f;
  std::uint64_t size = 0;
  std::string why;
  f.fd = files::open_regular(path, std::numeric_limits<std::uint64_t>::max(), &size, &why);
  if (f.fd < 0) throw std::runtime_error(why + " (a .npy file was expected)");
  const std::size_t file_size = static_cast<std::size_t>(size);
  char magic[8];
  if (!read_exact(f.fd, magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw std::runtime_error(path + ": not a .npy file (bad magic)");
  std::size_t header_len = 0, prefix = 10;
  if (magic[6] == 1) {
    unsigned char l[2];
    if (!read_exact(f.fd, reinterpret_cast<char*>(l), 2)) throw std::runtime_error(path + ": truncated npy header");
    header_len = l[0] | (l[1] << 8);
  } else if (magic[6] == 2 || magic[6] == 3) {
    unsigned char l[4];
    if (!read_exact(f.fd, reinterpret_cast<char*>(l), 4)) throw std::runtime_error(path + ": truncated npy header");
    header_len = l[0] | (l[1] << 8) | (l[2] << 16) | (static_cast<std::size_t>(l[3]) << 24);
    prefix = 12;
  } else {
    throw std::runtime_error(path + ": unsupported npy format version " +
                             std::to_string(static_cast<unsigned char>(magic[6])));
  }
  if (header_len > kMaxHeader || prefix + header_len > file_size)
    throw std::runtime_error(path + ": npy header length " + std::to_string(header_len) + " exceeds the file (" +
                             std::to_string(file_size) + " bytes) or the limit of " + std::to_string(kMaxHeader));
  std::string header(header_len, '\0');
  if (!read_exact(f.fd, header.data(), header_len)) throw std::runtime_error(path + ": truncated npy header");
  NpyArray a;
  a.path = path;
  std::string d = dict_value(header, "descr", path);
  if (d.size() < 2 || d.front() != '\'' || d.back() != '\'')
    throw std::runtime_error(path + ": npy header field 'descr' " + d + ": expected a quoted dtype such as '<f4'");
  a.descr = d.substr(1, d.size() - 2);
  if (a.descr == "<u1" || a.descr == "u1") a.descr = "|u1";
  if (dict_value(header, "fortran_order", path) != "False")
    throw std::runtime_error(path + ": Fortran-ordered arrays are not supported (save with C order)");
  const std::size_t es = element_size(a.descr);
  if (es == 0)
    throw std::runtime_error(path + ": unsupported dtype '" + a.descr +
                             "' (supported: <f4, <f8, <c8, <i4, |u1, <u2, <u4, <u8)");
  a.shape = parse_shape(dict_value(header, "shape", path), path);
  // Checked product: the byte count must not overflow and must be what the file holds.
  const std::size_t data_size = file_size - prefix - header_len;
  std::size_t bytes = es;
  for (std::size_t s : a.shape) {
    if (s != 0 && bytes > std::numeric_limits<std::size_t>::max() / s) {
      bytes = std::numeric_limits<std::size_t>::max();
      break;
    }
    bytes *= s;
  }
  if (bytes == std::numeric_limits<std::size_t>::max() || bytes > data_size)
    throw std::runtime_error(path + ": npy header field 'shape' asks for " +
                             (bytes == std::numeric_limits<std::size_t>::max()
                                  ? std::string("more bytes than addressable")
                                  : std::to_string(bytes) + " bytes") +
                             " but the file holds " + std::to_string(data_size) + " bytes of data (truncated data)");
  a.bytes.resize(bytes);
  if (!read_exact(f.fd, a.bytes.data(), bytes))
    throw std::runtime_error(path + ": truncated data (expected " + std::to_string(bytes) + " bytes)");
  return a;
}

}  // namespace tof::io
