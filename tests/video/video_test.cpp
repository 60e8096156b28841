// Transient videos and contact sheets (tools/video). Expected values follow from the
// definitions of docs/formats.md (bin t holds start + t w <= L < start + (t + 1) w), of
// camera unwarping (L' = L - d, d the camera-to-surface distance), of the time range and of
// the layout constants (tools/video/layout.h, docs/videos.md), not from the code's output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "tests/video/fake_render.h"
#include "tof/conventions.h"
#include "tools/io/atomic_file.h"
#include "tools/video/layout.h"
#include "tools/video/video.h"

namespace fs = std::filesystem;
using namespace tof;
using tof_test::FakeRender;
using tof_test::RampRender;
namespace L = tof::video::layout;

namespace {

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  return out;
}

int even(int v) { return v + v % 2; }

// The message of what `f` throws, or "" when it does not.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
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
  // Frame 0 starts at the earliest unwarped light: pixel (0,0)'s bin 5 minus its d, 1.5 - 0.25
  // (pixel (0,1) starts at 2.2 - 0.5 = 1.7).
  EXPECT_NEAR(v.frame_time_s(0) * kSpeedOfLight, 1.25, 1e-12);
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
  // Light in bins 5..12 (the total panel's energy ends in bin 12): 8 bins / 2 = 4 frames.
  ASSERT_EQ(v.frames(), 4);
  const fs::path mp4 = r.dir / "t.mp4", png = r.dir / "png";
  video::write_video(v, mp4.string(), png.string());
  ASSERT_TRUE(fs::exists(mp4));
  // Two panels of 2 x 3 = 6 pixels and a gap: narrower than kMinWidth, so kMinWidth wide; the
  // label bar, 6 panel rows, the time bar and the colour bar block high, both rounded to even.
  const int width = even(std::max(2 * 6 + L::kGap, L::kMinWidth));
  const int height = even(L::kLabelBar + 6 + L::kTimeBar + L::kBarBlock);
  const std::string probe =
      run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
          "stream=nb_read_frames,width,height -of csv=p=0 '" +
          mp4.string() + "'");
  EXPECT_EQ(probe, std::to_string(width) + "," + std::to_string(height) + ",4\n");
  std::size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(png)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 4u);
  // The PNG frames are the frames, byte for byte.
  const auto f2 = tof_test::read_image(png / "frame_00002.png");
  const video::Rgb8Image want = v.frame(2);
  ASSERT_EQ(f2.width, want.width);
  ASSERT_EQ(f2.height, want.height);
  EXPECT_TRUE(std::memcmp(f2.pixels.data(), want.rgb.data(), want.rgb.size()) == 0);
  for (const auto& e : fs::directory_iterator(r.dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Video, FrameShowsThePanelStripAtTheDocumentedOffset) {
  RampRender r("layout");
  const auto vol = video::read_transient(r.dir.string());
  video::VideoSettings s;
  s.scale = 3;  // panels 9 x 6 pixels
  const video::VideoRenderer v(vol, s);
  for (int i : {0, v.frames() / 2}) {
    const video::Rgb8Image f = v.frame(i), strip = v.panels(i);
    ASSERT_EQ(strip.width, 2 * 9 + L::kGap);
    ASSERT_EQ(strip.height, 6);
    EXPECT_EQ(video::crop(f, {0, L::kLabelBar, strip.width, L::kLabelBar + strip.height}).rgb, strip.rgb) << i;
  }
  s.scale = 1;  // 2 panel rows
  EXPECT_EQ(video::VideoRenderer(vol, s).frame(0).height, even(L::kLabelBar + 2 + L::kTimeBar + L::kBarBlock));
  // Panel pixels are the tone curve of the frame values: the total panel's pixel (0, 0) in
  // frame 3 (bin 4 + 3 = 7 from the first lit bin 4) holds (t + 1) = 8 at x = 0, y = 0.
  s.scale = 1;
  s.tone.exposure = 100;
  const video::VideoRenderer fixed(vol, s);
  EXPECT_NEAR(fixed.frame_path_length_m(3), RampRender::kStart + 7 * RampRender::kBin, 1e-12);
  const video::Rgb8Image strip = fixed.panels(3);
  const double D = s.tone.shape.decades;                                             // the default log map's decades
  EXPECT_EQ(strip.at(0, 0)[0], std::lround(255 * (1 + std::log10(8.0 / 100) / D)));  // gray: 255 y
}

TEST(Video, TimeRangeEndsWhereTheEnergyFractionIsReached) {
  // Total: weight 1 in each of bins 2, 3, 4 of pixel (0, 0) and a faint tail 1e-4 in bin 18;
  // direct: light in bin 1 (the first bin holding light of the shown channels).
  const fs::path dir = tof_test::fresh_dir("range");
  std::vector<float> t(2 * 1 * 1 * 20, 0.0f);
  t[2] = t[3] = t[4] = 1;
  t[18] = 1e-4f;
  t[20 + 1] = 0.5f;
  tof_test::write_render(dir, 1, 1, 20, 0.0, 0.03, {"total", "direct"}, t, {1.0f});
  const auto vol = video::read_transient(dir.string());
  video::VideoSettings s;
  // Cumulative total energy 1, 2, 3 after bins 2, 3, 4, of 3.0001: 0.999 of it (2.9997) is
  // reached in bin 4, so the range is bins [1, 5).
  const video::VideoRenderer v(vol, s);
  EXPECT_EQ(v.range().first_bin, 1u);
  EXPECT_EQ(v.range().end_bin, 5u);
  EXPECT_EQ(v.frames(), 4);
  EXPECT_NEAR(v.range().energy_kept, 3.0 / (3.0 + 1e-4), 1e-7);
  EXPECT_NEAR(v.frame_path_length_m(0), 0.03, 1e-12);
  s.energy_fraction = 0.5;  // 1.50005: reached in bin 3
  EXPECT_EQ(video::VideoRenderer(vol, s).range().end_bin, 4u);
  s.energy_fraction = 1;  // every bin holding light: up to the tail in bin 18
  const video::VideoRenderer all(vol, s);
  EXPECT_EQ(all.range().end_bin, 19u);
  EXPECT_EQ(all.frames(), 18);
  EXPECT_NEAR(all.range().energy_kept, 1.0, 1e-12);
  s.crop = false;  // the whole axis
  EXPECT_EQ(video::VideoRenderer(vol, s).frames(), 20);
  fs::remove_all(dir);
}

TEST(Video, ExposureIsGlobalFixedOrPerFrame) {
  FakeRender r("exposure");
  const auto vol = video::read_transient(r.dir.string());
  video::VideoSettings s;
  s.channels = {"total"};
  // 8 frames (bins 5..12). The positive frame values of the video are {1, 2}: the 99.5th
  // percentile (nearest rank below, index floor(0.995 (2 - 1)) = 0) is 1.
  const video::VideoRenderer global(vol, s);
  ASSERT_EQ(global.frames(), 8);
  EXPECT_EQ(global.exposure(), 1.0);
  EXPECT_EQ(global.frame_exposure(7), 1.0);
  EXPECT_EQ(global.colour_bar(0).note.find("per-frame"), std::string::npos);
  s.normalize_per_frame = true;  // frame 0 holds {1}, frame 7 {2}, frames 1..6 nothing (1)
  const video::VideoRenderer per(vol, s);
  EXPECT_EQ(per.frame_exposure(0), 1.0);
  EXPECT_EQ(per.frame_exposure(3), 1.0);
  EXPECT_EQ(per.frame_exposure(7), 2.0);
  for (int i = 0; i < per.frames(); ++i)
    EXPECT_NE(per.colour_bar(i).note.find("per-frame normalised"), std::string::npos) << i;
  // Frame 7's pixel (0, 1) is its own exposure: white (log map, tone 1); globally also white.
  EXPECT_EQ(per.panels(7).at(2, 0)[0], 255);
  s.normalize_per_frame = false;
  s.tone.exposure = 20;  // fixed: 2 is one decade below, tone 1 - 1/D
  const video::VideoRenderer fixed(vol, s);
  EXPECT_EQ(fixed.frame_exposure(7), 20.0);
  EXPECT_EQ(fixed.panels(7).at(2, 0)[0], std::lround(255 * (1 - 1.0 / s.tone.shape.decades)));
  EXPECT_EQ(fixed.unit(), "W m^-2 sr^-1 per 334 ps");  // 0.1 m / c = 333.56 ps
}

TEST(VideoSheet, FramesAreEvenlySpaced) {
  // i_k = round(k (F - 1) / (N - 1)), halves up; N = 1: round((F - 1) / 2).
  EXPECT_EQ(video::sheet_frames(8, 4), (std::vector<int>{0, 2, 5, 7}));   // 0, 2.33, 4.67, 7
  EXPECT_EQ(video::sheet_frames(100, 3), (std::vector<int>{0, 50, 99}));  // 49.5 rounds up
  EXPECT_EQ(video::sheet_frames(5, 5), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(video::sheet_frames(10, 1), (std::vector<int>{5}));  // 4.5
  EXPECT_EQ(video::sheet_frames(9, 1), (std::vector<int>{4}));
  EXPECT_EQ(video::sheet_frames(1, 1), (std::vector<int>{0}));
}

TEST(VideoSheet, TilesEqualTheFramesPanelsByteForByte) {
  RampRender r("sheet");
  const auto vol = video::read_transient(r.dir.string());
  video::VideoSettings s;
  s.scale = 4;  // two panels of 12 x 8
  const video::VideoRenderer v(vol, s);
  const int F = v.frames();
  // Total's light in bins 4 .. 22 (pixel (1, 2): t < 20 + 2 + 1); the last bin's 6 x 23 = 138
  // is more than 0.1 % of the total energy, so all 19 bins are kept.
  ASSERT_EQ(F, 19);
  video::SheetSettings sh;
  sh.tiles = 5;  // ceil(sqrt(5)) = 3 columns, 2 rows; frames round(k 18 / 4) = 0, 5, 9, 14, 18
  const fs::path out = r.dir / "sheet.png";
  video::write_sheet(v, sh, out.string());
  const auto img = tof_test::read_image(out);
  const int tw = 2 * 12 + L::kGap, th = 8, cell = std::max(tw, L::kMinCellWidth), C = 3, R = 2;
  ASSERT_EQ(img.width, std::max(C * cell + (C - 1) * L::kSheetGap, L::kMinWidth));
  ASSERT_EQ(img.height, L::kLabelBar + R * (th + L::kTimeBar) + L::kBarBlock);
  ASSERT_EQ(img.channels, 3);
  const int frames[5] = {0, 5, 9, 14, 18};
  for (int k = 0; k < 5; ++k) {
    const video::Rgb8Image f = v.frame(frames[k]);
    const int x0 = (k % C) * (cell + L::kSheetGap), y0 = L::kLabelBar + (k / C) * (th + L::kTimeBar);
    int differing = 0;
    for (int y = 0; y < th; ++y)
      for (int x = 0; x < tw; ++x) differing += std::memcmp(img.at(x0 + x, y0 + y), f.at(x, L::kLabelBar + y), 3) != 0;
    EXPECT_EQ(differing, 0) << "tile " << k << " (frame " << frames[k] << ")";
  }
  // The sheet's tiles are not blank: frame 9 (bin 13) is lit.
  EXPECT_GT(v.frame(9).at(0, L::kLabelBar)[0], 0);
  sh.columns = 5;  // one row
  EXPECT_EQ(video::contact_sheet(v, sh).height, L::kLabelBar + (th + L::kTimeBar) + L::kBarBlock);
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
  s.fps = 30;
  // Each bad setting is named with its option.
  auto message = [&](auto change) {
    video::VideoSettings b = s;
    change(b);
    return error_of([&] { video::VideoRenderer(vol, b); });
  };
  EXPECT_NE(message([](auto& b) { b.energy_fraction = 0; }).find("--energy-fraction"), std::string::npos);
  EXPECT_NE(message([](auto& b) { b.energy_fraction = 1.5; }).find("--energy-fraction"), std::string::npos);
  EXPECT_NE(message([](auto& b) { b.tone.shape.decades = 0; }).find("--decades"), std::string::npos);
  EXPECT_NE(message([](auto& b) { b.tone.exposure = -1; }).find("--exposure"), std::string::npos);
  EXPECT_NE(message([](auto& b) { b.tone.exposure = 1, b.normalize_per_frame = true; }).find("--normalize-per-frame"),
            std::string::npos);
  const video::VideoRenderer v(vol, s);
  video::SheetSettings sh;
  EXPECT_NE(error_of([&] { video::contact_sheet(v, sh); }).find("--sheet"), std::string::npos);  // 0 tiles
  sh.tiles = 40;
  EXPECT_NE(error_of([&] { video::contact_sheet(v, sh); }).find("only 8 frames"), std::string::npos);
  sh.tiles = 2;
  sh.columns = 3;
  EXPECT_NE(error_of([&] { video::contact_sheet(v, sh); }).find("--sheet-columns"), std::string::npos);
  sh.columns = 0;
  EXPECT_NE(error_of([&] { video::write_sheet(v, sh, (ok.dir / "sheet.mp4").string()); }).find("PNG"),
            std::string::npos);
  video::VideoSettings pf = s;
  pf.normalize_per_frame = true;
  EXPECT_NE(error_of([&] { video::contact_sheet(video::VideoRenderer(vol, pf), sh); }).find("--normalize-per-frame"),
            std::string::npos);
  // An output folder that is a file: an error naming it, and no final or temporary file.
  io::write_file_atomic((ok.dir / "blocker").string(), "x");
  const fs::path out = ok.dir / "blocker" / "t.mp4";
  try {
    video::write_video(v, out.string(), "");
    FAIL() << "wrote into a file";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos) << e.what();
  }
  EXPECT_NE(error_of([&] { video::write_sheet(v, sh, (ok.dir / "blocker" / "s.png").string()); }).find("blocker"),
            std::string::npos);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(ok.dir))
    entries += e.path().filename().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(entries, 0u);
}

TEST(Video, DefaultPanelsLeaveOutChannelsWithoutLight) {
  // total and direct hold light, subsurface (a scene without media) none: the default panels
  // are total and direct, and subsurface is reported; asked for by name it is shown.
  const fs::path dir = tof_test::fresh_dir("dark");
  std::vector<float> t(3 * 1 * 1 * 4, 0.0f);
  t[1] = 1;      // total, bin 1
  t[4 + 1] = 1;  // direct, bin 1
  tof_test::write_render(dir, 1, 1, 4, 0.0, 0.1, {"total", "direct", "subsurface"}, t, {1.0f});
  const auto vol = video::read_transient(dir.string());
  video::VideoSettings s;
  const video::VideoRenderer v(vol, s);
  EXPECT_EQ(v.channels(), (std::vector<std::string>{"total", "direct"}));
  EXPECT_EQ(v.dark_channels(), (std::vector<std::string>{"subsurface"}));
  s.channels = {"total", "subsurface"};
  const video::VideoRenderer named(vol, s);
  EXPECT_EQ(named.channels(), s.channels);
  EXPECT_TRUE(named.dark_channels().empty());
  fs::remove_all(dir);
}
