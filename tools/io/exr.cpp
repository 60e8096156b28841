#include "tools/io/exr.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <OpenImageIO/imageio.h>

#include "tools/io/atomic_file.h"

namespace tof::io {
namespace {

std::uint64_t get_u64(const std::string& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + k]);
  return v;
}

void put_u64(std::string& b, std::size_t at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) b[at + k] = static_cast<char>((v >> (8 * k)) & 0xff);
}

}  // namespace

bool strip_exr_attribute(std::string& file, const std::string& attribute) {
  // Single-part scanline layout (OpenEXR file layout): magic, version, attributes
  // (name\0 type\0 int32 size, value) up to an empty name, then one uint64 file offset per chunk.
  if (file.size() < 8 || std::memcmp(file.data(), "v/1\x01", 4) != 0) return false;
  const std::uint32_t version = static_cast<unsigned char>(file[4]) | static_cast<unsigned char>(file[5]) << 8 |
                                static_cast<unsigned char>(file[6]) << 16 | static_cast<unsigned char>(file[7]) << 24;
  if (version & (0x200u | 0x800u | 0x1000u)) return false;  // tiled, deep or multi-part: not ours
  std::size_t at = 8, cut_at = 0, cut_len = 0;
  while (true) {
    if (at >= file.size()) return false;
    if (file[at] == '\0') break;
    const std::size_t name_end = file.find('\0', at);
    if (name_end == std::string::npos) return false;
    const std::size_t type_end = file.find('\0', name_end + 1);
    if (type_end == std::string::npos || type_end + 5 > file.size()) return false;
    std::uint32_t size = 0;
    for (int k = 3; k >= 0; --k) size = (size << 8) | static_cast<unsigned char>(file[type_end + 1 + k]);
    const std::size_t next = type_end + 5 + size;
    if (next > file.size()) return false;
    if (file.compare(at, name_end - at, attribute) == 0 && name_end - at == attribute.size()) {
      cut_at = at;
      cut_len = next - at;
    }
    at = next;
  }
  if (cut_len == 0) return true;  // nothing to remove
  const std::size_t table = at + 1;
  if (table + 8 > file.size()) return false;
  const std::uint64_t first = get_u64(file, table);
  if (first <= table || (first - table) % 8 != 0 || first > file.size()) return false;
  const std::size_t chunks = (first - table) / 8;
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::uint64_t off = get_u64(file, table + 8 * c);
    if (off < first || off >= file.size()) return false;
    put_u64(file, table + 8 * c, off - cut_len);
  }
  file.erase(cut_at, cut_len);
  return true;
}

void write_exr(const std::string& path, int width, int height, const std::vector<std::string>& channel_names,
               const std::vector<float>& planar, const std::vector<ExrAttribute>& attributes) {
  const std::size_t nc = channel_names.size();
  const std::size_t npix = static_cast<std::size_t>(width) * height;
  if (nc == 0 || planar.size() != nc * npix)
    throw std::runtime_error(path + ": internal error: " + std::to_string(planar.size()) + " floats do not make " +
                             std::to_string(nc) + " channels of " + std::to_string(width) + "x" +
                             std::to_string(height));
  std::vector<float> interleaved(planar.size());
  for (std::size_t c = 0; c < nc; ++c)
    for (std::size_t i = 0; i < npix; ++i) interleaved[i * nc + c] = planar[c * npix + i];

  const std::string tmp = temporary_name(path);
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) throw std::runtime_error(path + ": OpenImageIO cannot create an EXR writer: " + OIIO::geterror());
  OIIO::ImageSpec spec(width, height, static_cast<int>(nc), OIIO::TypeDesc::FLOAT);
  spec.channelnames = channel_names;
  spec.alpha_channel = -1;
  spec.attribute("compression", "zip");
  for (const ExrAttribute& a : attributes) {
    if (const auto* text = std::get_if<std::string>(&a.value)) spec.attribute(a.name, *text);
    if (const auto* number = std::get_if<double>(&a.value)) spec.attribute(a.name, OIIO::TypeDesc::DOUBLE, number);
    if (const auto* integer = std::get_if<int>(&a.value)) spec.attribute(a.name, *integer);
  }
  bool ok = out->open(tmp, spec) && out->write_image(OIIO::TypeDesc::FLOAT, interleaved.data());
  std::string err = ok ? "" : out->geterror();
  ok = out->close() && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": EXR write failed: " + err);
  }
  // OpenImageIO stamps the wall-clock time as capDate; drop it so that the same pixels give
  // the same bytes (docs/formats.md: outputs are byte-reproducible for a seed).
  std::string bytes;
  {
    std::ifstream in(tmp, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    ok = static_cast<bool>(in) || in.eof();
  }
  if (!ok || !strip_exr_attribute(bytes, "capDate")) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": internal error: cannot remove capDate from the EXR header OpenImageIO wrote");
  }
  std::remove(tmp.c_str());
  write_file_atomic(path, bytes);
}

std::vector<float> read_exr(const std::string& path, int& width, int& height, std::vector<std::string>& channel_names) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot open EXR: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  width = spec.width;
  height = spec.height;
  channel_names = spec.channelnames;
  const std::size_t nc = spec.nchannels, npix = static_cast<std::size_t>(width) * height;
  std::vector<float> interleaved(nc * npix);
  if (!in->read_image(0, 0, 0, static_cast<int>(nc), OIIO::TypeDesc::FLOAT, interleaved.data()))
    throw std::runtime_error(path + ": EXR read failed: " + in->geterror());
  in->close();
  std::vector<float> planar(interleaved.size());
  for (std::size_t c = 0; c < nc; ++c)
    for (std::size_t i = 0; i < npix; ++i) planar[c * npix + i] = interleaved[i * nc + c];
  return planar;
}

}  // namespace tof::io
