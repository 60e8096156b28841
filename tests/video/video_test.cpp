// Transient videos and streaks (tools/video). Expected values follow from the definitions of
// docs/formats.md (bin t holds start + t w <= L < start + (t + 1) w) and of camera unwarping
// (L' = L - d, d the camera-to-surface distance), not from the code's output.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tof/conventions.h"
#include "tools/io/atomic_file.h"
#include "tools/io/exr.h"
#include "tools/io/npy.h"
#include "tools/video/video.h"

namespace fs = std::filesystem;
using namespace tof;

namespace {

// A render folder as `tof render --transient` writes it, with hand-placed light: pixel (0, 0)
// holds weight 1 in bin 5 and pixel (0, 1) weight 2 in bin 12 of channel 0; channel 1 holds
// pixel (1, 0)'s weight 4 in bin 8. start 1 m, bins of 0.1 m, 20 bins.
struct FakeRender {
  fs::path dir;
  static constexpr std::size_t C = 2, H = 2, W = 2, T = 20;
  explicit FakeRender(const std::string& name, bool with_transient = true) {
    dir = fs::temp_directory_path() / ("tof_video_test_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    nlohmann::json meta = {{"width", W}, {"height", H}, {"channels", {"total", "direct"}}};
    meta["transient"] = with_transient ? nlohmann::json{{"start_m", 1.0}, {"bin_width_m", 0.1}, {"bins", T}} : nullptr;
    io::write_file_atomic((dir / "meta.json").string(), meta.dump());
    std::vector<float> t(C * H * W * T, 0.0f);
    auto at = [&](std::size_t c, std::size_t y, std::size_t x, std::size_t b) -> float& {
      return t[((c * H + y) * W + x) * T + b];
    };
    at(0, 0, 0, 5) = 1;
    at(0, 0, 1, 12) = 2;
    at(1, 1, 0, 8) = 4;
    io::write_npy((dir / "transient.npy").string(), {C, H, W, T}, t);
    io::write_npy((dir / "distance_gt.npy").string(), {H, W}, std::vector<float>{0.25f, 0.5f, 0.4f, 0.0f});
  }
  ~FakeRender() { fs::remove_all(dir); }
};

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  return out;
}

}  // namespace

TEST(Video, FramesIntegrateTheHistogramExactly) {
  FakeRender r("frames");
  const auto vol = video::read_transient(r.dir.string());
  video::VideoSettings s;
  s.channels = {"total"};
  s.bins_per_frame = 3;
  const video::VideoRenderer v(vol, s);
  // Light occupies bins 5..12 of the total channel: 8 bins, so ceil(8 / 3) = 3 frames from bin 5.
  ASSERT_EQ(v.frames(), 3);
  EXPECT_NEAR(v.frame_time_s(0), (1.0 + 5 * 0.1) / kSpeedOfLight, 1e-18);
  const double w3 = 0.3;
  auto frame_value = [&](int i, std::size_t y, std::size_t x) {
    const double L0 = v.frame_time_s(i) * kSpeedOfLight;
    return v.value_at(y, x, L0, L0 + w3);
  };
  EXPECT_NEAR(frame_value(0, 0, 0), 1.0, 1e-6);  // bin 5 in frame 0 (bins 5-7)
  EXPECT_NEAR(frame_value(1, 0, 0), 0.0, 1e-6);
  EXPECT_NEAR(frame_value(2, 0, 1), 2.0, 1e-6);  // bin 12 in frame 2 (bins 11-13)
  // Half a bin: the density is constant within a bin, so half the weight.
  EXPECT_NEAR(v.value_at(0, 0, 1.5, 1.55), 0.5, 1e-6);
}

TEST(Video, UnwarpRemovesTheCameraLeg) {
  FakeRender r("unwarp");
  const auto vol = video::read_transient(r.dir.string());
  video::VideoSettings s;
  s.channels = {"total"};
  s.unwarp = true;
  const video::VideoRenderer v(vol, s);
  // Pixel (0,0): L in [1.5, 1.6), d = 0.25 -> L' in [1.25, 1.35). Pixel (0,1): [2.2, 2.3) - 0.5.
  EXPECT_NEAR(v.value_at(0, 0, 1.25, 1.35), 1.0, 1e-6);
  EXPECT_NEAR(v.value_at(0, 0, 1.5, 1.6), 0.0, 1e-6);
  EXPECT_NEAR(v.value_at(0, 1, 1.7, 1.8), 2.0, 1e-6);
  // Frame 0 starts at the earliest unwarped light: L(bin 5) - max d = 1.5 - 0.5.
  EXPECT_NEAR(v.frame_time_s(0) * kSpeedOfLight, 1.0, 1e-12);
  // A pixel without a surface (d = 0) shows nothing when unwarped.
  EXPECT_EQ(v.value_at(1, 1, 0.0, 10.0), 0.0f);
}

TEST(Video, CubehelixLuminanceRisesWithTheValue) {
  // Green 2011: the perturbation has zero luminance with weights (0.30, 0.59, 0.11), so the
  // perceived brightness of the colour for v is v itself.
  double prev = -1;
  for (int i = 0; i <= 255; ++i) {
    std::uint8_t c[3];
    video::colormap(video::Colormap::Cubehelix, i / 255.0, c);
    const double Y = (0.30 * c[0] + 0.59 * c[1] + 0.11 * c[2]) / 255.0;
    EXPECT_NEAR(Y, i / 255.0, 0.01) << i;
    EXPECT_GE(Y, prev - 0.004) << i;  // 8-bit rounding
    prev = Y;
  }
}

TEST(Video, EncodesTheExpectedFramesAndSize) {
  FakeRender r("encode");
  const auto vol = video::read_transient(r.dir.string());
  video::VideoSettings s;  // default channels: total, direct (the render has no others)
  s.bins_per_frame = 2;
  s.scale = 3;
  const video::VideoRenderer v(vol, s);
  // Light in bins 5..12 over both channels: 8 bins / 2 = 4 frames.
  ASSERT_EQ(v.frames(), 4);
  const fs::path mp4 = r.dir / "t.mp4", png = r.dir / "png";
  video::write_video(v, mp4.string(), png.string());
  ASSERT_TRUE(fs::exists(mp4));
  // Two panels of 2 x 3 = 6 pixels, a 4-pixel gap (16 wide); 18-pixel label bar + 6 + 20-pixel
  // time bar = 44 high (tools/video/video.cpp layout constants; both even).
  const std::string probe =
      run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
          "stream=nb_read_frames,width,height -of csv=p=0 '" +
          mp4.string() + "'");
  EXPECT_EQ(probe, "16,44,4\n");
  std::size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(png)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 4u);
  for (const auto& e : fs::directory_iterator(r.dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Video, StreakConservesEachPixelsWeight) {
  FakeRender r("streak");
  const auto vol = video::read_transient(r.dir.string());
  video::StreakSettings s;
  s.row = 0;
  const fs::path exr = r.dir / "streak.exr";
  video::write_streak(vol, s, exr.string());
  int w = 0, h = 0;
  std::vector<std::string> names;
  const auto xt = io::read_exr(exr.string(), w, h, names);
  ASSERT_EQ(w, 2);
  ASSERT_EQ(h, 8);  // bins 5..12 of row 0
  double col0 = 0, col1 = 0;
  for (int t = 0; t < h; ++t)
    col0 += xt[static_cast<std::size_t>(t) * 2], col1 += xt[static_cast<std::size_t>(t) * 2 + 1];
  EXPECT_NEAR(col0, 1.0, 1e-6);
  EXPECT_NEAR(col1, 2.0, 1e-6);
  EXPECT_NEAR(xt[0], 1.0, 1e-6);          // bin 5 is the first row
  EXPECT_NEAR(xt[7 * 2 + 1], 2.0, 1e-6);  // bin 12 the last
  EXPECT_NO_THROW(video::write_streak(vol, s, (r.dir / "streak.png").string()));
}

TEST(Video, BadInputNamesTheProblemAndLeavesNothing) {
  FakeRender r("bad", /*with_transient=*/false);
  try {
    video::read_transient(r.dir.string());
    FAIL() << "no transient accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("meta.json: /transient"), std::string::npos) << e.what();
  }
  FakeRender ok("bad2");
  const auto vol = video::read_transient(ok.dir.string());
  video::VideoSettings s;
  s.channels = {"subsurface"};
  EXPECT_THROW(video::VideoRenderer(vol, s), std::invalid_argument);
  s.channels = {};
  s.fps = 0;
  EXPECT_THROW(video::VideoRenderer(vol, s), std::invalid_argument);
  // An output folder that is a file: an error naming it, and no final or temporary file.
  s.fps = 30;
  const video::VideoRenderer v(vol, s);
  io::write_file_atomic((ok.dir / "blocker").string(), "x");
  const fs::path out = ok.dir / "blocker" / "t.mp4";
  try {
    video::write_video(v, out.string(), "");
    FAIL() << "wrote into a file";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos) << e.what();
  }
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(ok.dir))
    entries += e.path().filename().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(entries, 0u);
}
