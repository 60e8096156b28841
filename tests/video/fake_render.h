// Render folders as `tof render --transient` writes them (meta.json, transient.npy,
// distance_gt.npy), with hand-placed light, for the tests of tools/video.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "tools/io/atomic_file.h"
#include "tools/io/npy.h"

namespace tof_test {

namespace fs = std::filesystem;

inline fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tof_video_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline void write_render(const fs::path& dir, std::size_t H, std::size_t W, std::size_t T, double start_m, double bin_m,
                         const std::vector<std::string>& channels, const std::vector<float>& transient,
                         const std::vector<float>& distance_gt, bool with_transient = true) {
  nlohmann::json meta = {{"width", W}, {"height", H}, {"channels", channels}};
  meta["transient"] =
      with_transient ? nlohmann::json{{"start_m", start_m}, {"bin_width_m", bin_m}, {"bins", T}} : nullptr;
  tof::io::write_file_atomic((dir / "meta.json").string(), meta.dump());
  tof::io::write_npy((dir / "transient.npy").string(), {channels.size(), H, W, T}, transient);
  tof::io::write_npy((dir / "distance_gt.npy").string(), {H, W}, distance_gt);
}

// Pixel (0, 0) holds weight 1 in bin 5 and pixel (0, 1) weight 2 in bin 12 of channel 0
// ("total"); channel 1 ("direct") holds pixel (1, 0)'s weight 4 in bin 8. Start 1 m, bins of
// 0.1 m, 20 bins; distances 0.25, 0.5, 0.4 m and no surface at (1, 1).
struct FakeRender {
  fs::path dir;
  static constexpr std::size_t C = 2, H = 2, W = 2, T = 20;
  explicit FakeRender(const std::string& name, bool with_transient = true) : dir(fresh_dir(name)) {
    std::vector<float> t(C * H * W * T, 0.0f);
    auto at = [&](std::size_t c, std::size_t y, std::size_t x, std::size_t b) -> float& {
      return t[((c * H + y) * W + x) * T + b];
    };
    at(0, 0, 0, 5) = 1;
    at(0, 0, 1, 12) = 2;
    at(1, 1, 0, 8) = 4;
    write_render(dir, H, W, T, 1.0, 0.1, {"total", "direct"}, t, {0.25f, 0.5f, 0.4f, 0.0f}, with_transient);
  }
  ~FakeRender() { fs::remove_all(dir); }
};

// Light in many bins: total(y, x, t) = (1 + x + 3 y) (t + 1) for 4 + x <= t < 20 + x + y, and
// direct = total / 2 for t < 12 (0 after). Start 0.5 m, bins of 0.01 m, 40 bins, 2 x 3 pixels.
struct RampRender {
  fs::path dir;
  static constexpr std::size_t C = 2, H = 2, W = 3, T = 40;
  static constexpr double kStart = 0.5, kBin = 0.01;
  static double total(std::size_t y, std::size_t x, std::size_t t) {
    return t >= 4 + x && t < 20 + x + y ? (1.0 + x + 3.0 * y) * (t + 1.0) : 0.0;
  }
  static double value(std::size_t c, std::size_t y, std::size_t x, std::size_t t) {
    return c == 0 ? total(y, x, t) : (t < 12 ? 0.5 * total(y, x, t) : 0.0);
  }
  explicit RampRender(const std::string& name) : dir(fresh_dir(name)) {
    std::vector<float> v(C * H * W * T);
    for (std::size_t c = 0; c < C; ++c)
      for (std::size_t y = 0; y < H; ++y)
        for (std::size_t x = 0; x < W; ++x)
          for (std::size_t t = 0; t < T; ++t) v[((c * H + y) * W + x) * T + t] = static_cast<float>(value(c, y, x, t));
    write_render(dir, H, W, T, kStart, kBin, {"total", "direct"}, v, std::vector<float>(H * W, 1.0f));
  }
  ~RampRender() { fs::remove_all(dir); }
};

// An 8-bit RGB image file read back with OpenImageIO's reader; width 0 when it cannot be read.
struct ReadImage {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;  // row-major, `channels` bytes per pixel
  const unsigned char* at(int x, int y) const { return &pixels[(static_cast<std::size_t>(y) * width + x) * channels]; }
};

inline ReadImage read_image(const fs::path& path) {
  ReadImage r;
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return r;
  r.width = in->spec().width;
  r.height = in->spec().height;
  r.channels = in->spec().nchannels;
  r.pixels.resize(static_cast<std::size_t>(r.width) * r.height * r.channels);
  if (!in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::UINT8, r.pixels.data())) r.width = 0;
  return r;
}

}  // namespace tof_test
