// Streak images (tools/video/streak.h). Expected values follow from the definitions: bin t
// holds start + t w <= L < start + (t + 1) w (docs/formats.md), a streak row integrates the
// density exactly over its own bin, the log tone curve of docs/videos.md, and the layout
// constants (tools/video/layout.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <OpenImageIO/imageio.h>

#include "tests/video/fake_render.h"
#include "tof/conventions.h"
#include "tools/io/exr.h"
#include "tools/video/layout.h"
#include "tools/video/streak.h"

namespace fs = std::filesystem;
using namespace tof;
using tof_test::FakeRender;
using tof_test::RampRender;
namespace L = tof::video::layout;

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
  EXPECT_EQ(names, std::vector<std::string>{"Y"});
  double col0 = 0, col1 = 0;
  for (int t = 0; t < h; ++t)
    col0 += xt[static_cast<std::size_t>(t) * 2], col1 += xt[static_cast<std::size_t>(t) * 2 + 1];
  EXPECT_NEAR(col0, 1.0, 1e-6);
  EXPECT_NEAR(col1, 2.0, 1e-6);
  EXPECT_NEAR(xt[0], 1.0, 1e-6);          // bin 5 is the first row
  EXPECT_NEAR(xt[7 * 2 + 1], 2.0, 1e-6);  // bin 12 the last
  EXPECT_NO_THROW(video::write_streak(vol, s, (r.dir / "streak.png").string()));
}

TEST(VideoStreak, ExrAtTwiceTheBinSumsPairsOfBinsAndRecordsTheAxis) {
  RampRender r("rebin");
  const auto vol = video::read_transient(r.dir.string());
  video::StreakSettings s;
  s.row = 0;
  s.energy_fraction = 1;  // every bin holding light: 4 .. 21 in row 0 (x = 2: t < 20 + 2)
  const double bin_ps = RampRender::kBin / kSpeedOfLight * 1e12;
  s.bin_width_ps = 2 * bin_ps;
  const fs::path exr = r.dir / "rebin.exr";
  const video::Streak st = video::write_streak(vol, s, exr.string());
  int w = 0, h = 0;
  std::vector<std::string> names;
  const auto xt = io::read_exr(exr.string(), w, h, names);
  ASSERT_EQ(w, 3);
  ASSERT_EQ(h, 9);  // 18 bins in pairs
  EXPECT_EQ(st.T, 9);
  for (int x = 0; x < 3; ++x) {
    double sum = 0, want_sum = 0;
    for (int k = 0; k < h; ++k) {
      const double got = xt[static_cast<std::size_t>(k) * 3 + x];
      const double want = RampRender::total(0, x, 4 + 2 * k) + RampRender::total(0, x, 5 + 2 * k);
      EXPECT_NEAR(got, want, 1e-6 * std::max(1.0, want)) << "x " << x << " row " << k;
      sum += got;
    }
    for (std::size_t t = 0; t < RampRender::T; ++t) want_sum += RampRender::total(0, x, t);
    EXPECT_NEAR(sum, want_sum, 1e-6 * want_sum) << x;  // each pixel's weight is conserved
  }
  // The axis as header attributes, read with OpenImageIO.
  auto in = OIIO::ImageInput::open(exr.string());
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  double start_s = 0, bin_s = 0;
  ASSERT_TRUE(spec.getattribute("tof:start_s", OIIO::TypeDesc::DOUBLE, &start_s));
  ASSERT_TRUE(spec.getattribute("tof:bin_width_s", OIIO::TypeDesc::DOUBLE, &bin_s));
  EXPECT_NEAR(start_s, (RampRender::kStart + 4 * RampRender::kBin) / kSpeedOfLight, 1e-24);
  EXPECT_NEAR(bin_s, 2 * bin_ps * 1e-12, 1e-24);
  EXPECT_EQ(spec.get_int_attribute("tof:row", -1), 0);
  EXPECT_EQ(spec.get_string_attribute("tof:channel"), "total");
  EXPECT_EQ(spec.get_int_attribute("tof:unwarped", -1), 0);
}

TEST(VideoStreak, PngHasAxesAroundAPlotOfToneMappedValues) {
  RampRender r("png");
  const auto vol = video::read_transient(r.dir.string());
  video::StreakSettings s;
  s.row = 1;
  s.energy_fraction = 1;  // row 1: bins 4 .. 22
  s.scale = 2;
  s.tone.map = video::ToneMap::Log;
  s.tone.shape.decades = 2;
  s.tone.exposure = 60;
  const fs::path png = r.dir / "streak.png";
  video::write_streak(vol, s, png.string());
  const auto img = tof_test::read_image(png);
  const int W = 3, T = 19, sc = 2;
  ASSERT_EQ(img.channels, 3);
  ASSERT_EQ(img.width, std::max(L::kStreakLeft + W * sc + L::kStreakRight, L::kMinWidth));
  ASSERT_EQ(img.height, L::kStreakHeader + T * sc + L::kStreakBottom + L::kBarBlock);
  EXPECT_GT(img.width, W);
  EXPECT_GT(img.height, T);
  // Plot pixel (x, t) = gray 255 y, y = clamp(1 + log10(v / E) / D, 0, 1) of v = bin 4 + t.
  int wrong = 0;
  for (int t = 0; t < T; ++t)
    for (int x = 0; x < W; ++x) {
      const double v = RampRender::total(1, x, 4 + t);
      const double y = v > 0 ? std::clamp(1 + std::log10(v / 60) / 2, 0.0, 1.0) : 0.0;
      const long want = std::lround(255 * y);
      for (int dy = 0; dy < sc; ++dy)
        for (int dx = 0; dx < sc; ++dx) {
          const unsigned char* p = img.at(L::kStreakLeft + x * sc + dx, L::kStreakHeader + t * sc + dy);
          wrong += p[0] != want || p[1] != want || p[2] != want;
        }
    }
  EXPECT_EQ(wrong, 0);
  // Something (axes, labels) is drawn outside the plot area.
  int lit_outside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < L::kStreakLeft - 1; ++x) lit_outside += img.at(x, y)[0] > 0;
  EXPECT_GT(lit_outside, 0);
}

TEST(VideoStreak, BadSettingsNameTheirOption) {
  FakeRender r("streak_bad");
  const auto vol = video::read_transient(r.dir.string());
  auto message = [&](auto change) {
    video::StreakSettings s;
    change(s);
    try {
      video::make_streak(vol, s);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([](auto& s) { s.energy_fraction = 0; }).find("--energy-fraction"), std::string::npos);
  EXPECT_NE(message([](auto& s) { s.bin_width_ps = -1; }).find("--bin-width-ps"), std::string::npos);
  EXPECT_NE(message([](auto& s) { s.scale = 0; }).find("--scale"), std::string::npos);
  EXPECT_NE(message([](auto& s) { s.row = 2; }).find("row 2 outside"), std::string::npos);
  EXPECT_NE(message([](auto& s) { s.channel = "specular"; }).find("no channel \"specular\""), std::string::npos);
  EXPECT_NE(message([](auto& s) { s.bin_width_ps = 1e-9; }).find("--bin-width-ps"), std::string::npos);
}
