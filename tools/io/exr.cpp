#include "tools/io/exr.h"

#include <cstdio>
#include <stdexcept>

#include <OpenImageIO/imageio.h>

#include "tools/io/atomic_file.h"

namespace tof::io {

void write_exr(const std::string& path, int width, int height, const std::vector<std::string>& channel_names,
               const std::vector<float>& planar) {
  const std::size_t nc = channel_names.size();
  const std::size_t npix = static_cast<std::size_t>(width) * height;
  if (nc == 0 || planar.size() != nc * npix)
    throw std::runtime_error(path + ": internal error: " + std::to_string(planar.size()) +
                             " floats do not make " + std::to_string(nc) + " channels of " +
                             std::to_string(width) + "x" + std::to_string(height));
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
  bool ok = out->open(tmp, spec) && out->write_image(OIIO::TypeDesc::FLOAT, interleaved.data());
  std::string err = ok ? "" : out->geterror();
  ok = out->close() && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": EXR write failed: " + err);
  }
  commit_temporary(tmp, path);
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
