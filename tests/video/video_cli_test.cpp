// `tof video` and `tof streak` through the executable: a rendered transient video decodes
// (ffprobe, an independent reader) with the frame count `tof video` reports and the size the
// layout constants give (tools/video/layout.h); contact sheets need no ffmpeg; streaks have
// the documented size; bad options are refused naming the option.
#include <iterator>
#include <regex>

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include "tests/cli_util.h"
#include "tools/video/layout.h"

namespace fs = std::filesystem;
namespace L = tof::video::layout;
using tof_test::run_shell;
using tof_test::run_tof;

namespace {

// A 20 x 14 transient render of the corner scene (64 bins), made once per test process and
// removed when it exits.
struct SharedRender {
  fs::path root = tof_test::temp_dir("video_cli_render");
  SharedRender() {
    const auto r = run_tof("render " + tof_test::source("scenes/corner.gltf") +
                           " --width 20 --height 14 --spp 2 --transient --bins 64 --out " + (root / "r").string());
    EXPECT_EQ(r.status, 0) << r.output;
  }
  ~SharedRender() { fs::remove_all(root); }
};

fs::path render_dir() {
  static const SharedRender render;
  return render.root / "r";
}

bool image_size(const fs::path& p, int& w, int& h) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return false;
  w = in->spec().width;
  h = in->spec().height;
  return true;
}

int even(int v) { return v + v % 2; }

}  // namespace

TEST(Video, RenderedTransientDecodesWithTheReportedFramesAndSize) {
  const fs::path dir = tof_test::temp_dir("video_cli");
  fs::create_directories(dir);
  const fs::path mp4 = dir / "t.mp4";
  const auto v = run_tof("video " + render_dir().string() + " --out " + mp4.string() + " --scale 2 --bins-per-frame 2");
  ASSERT_EQ(v.status, 0) << v.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(v.output, m, std::regex("(\\d+) frames"))) << v.output;
  const int frames = std::stoi(m[1]);
  EXPECT_GE(frames, 1);
  EXPECT_LE(frames, 32);  // at most 64 bins / 2
  EXPECT_NE(v.output.find("time range: t = "), std::string::npos) << v.output;
  const auto probe = run_shell(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height -of csv=p=0 " +
      mp4.string());
  // Three panels (total, direct, inter_reflection) of 40 x 28 with two gaps; at least
  // kMinWidth wide; label bar + 28 + time bar + colour bar block high; both even.
  const int width = even(std::max(3 * 40 + 2 * L::kGap, L::kMinWidth));
  const int height = even(L::kLabelBar + 28 + L::kTimeBar + L::kBarBlock);
  EXPECT_EQ(probe.output, std::to_string(width) + "," + std::to_string(height) + "," + std::to_string(frames) + "\n");
  const auto s = run_tof("streak " + render_dir().string() + " --row 7 --out " + (dir / "s.png").string());
  EXPECT_EQ(s.status, 0) << s.output;
  EXPECT_TRUE(fs::exists(dir / "s.png"));
  fs::remove_all(dir);
}

TEST(Video, SheetIsOnePngMadeWithoutFfmpeg) {
  const fs::path dir = tof_test::temp_dir("video_sheet");
  fs::create_directories(dir);
  const fs::path png = dir / "sheet.png";
  // No ffmpeg on PATH: the sheet must not need it.
  const auto v = run_shell("PATH=/nonexistent " + std::string(TOF_BIN) + " video " + render_dir().string() +
                           " --channels total,direct --sheet 4 --scale 3 --tone-map filmic --out " + png.string());
  ASSERT_EQ(v.status, 0) << v.output;
  EXPECT_NE(v.output.find("contact sheet of 4"), std::string::npos) << v.output;
  int w = 0, h = 0;
  ASSERT_TRUE(image_size(png, w, h));
  // 2 columns x 2 rows of tiles (2 panels of 60 x 42 and a gap) in cells at least kMinCellWidth wide.
  const int tw = 2 * 60 + L::kGap, cell = std::max(tw, L::kMinCellWidth);
  EXPECT_EQ(w, std::max(2 * cell + L::kSheetGap, L::kMinWidth));
  EXPECT_EQ(h, L::kLabelBar + 2 * (42 + L::kTimeBar) + L::kBarBlock);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // the sheet only
  fs::remove_all(dir);
}

TEST(Video, StreakWithAxesHasTheDocumentedSize) {
  const fs::path dir = tof_test::temp_dir("video_streak_axes");
  fs::create_directories(dir);
  const auto s = run_tof("streak " + render_dir().string() + " --row 7 --scale 3 --bin-width-ps 50 --out " +
                         (dir / "s.png").string());
  ASSERT_EQ(s.status, 0) << s.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.output, m, std::regex("(\\d+) x (\\d+) \\(columns x bins of 50 ps\\)"))) << s.output;
  const int W = std::stoi(m[1]), T = std::stoi(m[2]);
  EXPECT_EQ(W, 20);
  int w = 0, h = 0;
  ASSERT_TRUE(image_size(dir / "s.png", w, h));
  EXPECT_EQ(w, std::max(L::kStreakLeft + 3 * W + L::kStreakRight, L::kMinWidth));
  EXPECT_EQ(h, L::kStreakHeader + 3 * T + L::kStreakBottom + L::kBarBlock);
  EXPECT_NE(s.output.find("time range: t = "), std::string::npos) << s.output;
  fs::remove_all(dir);
}

TEST(Video, BadOptionsAreRefusedNamingTheOption) {
  const fs::path dir = tof_test::temp_dir("video_bad");
  fs::create_directories(dir);
  const std::string video = "video " + render_dir().string() + " --out " + (dir / "x.png").string();
  const struct {
    std::string args, expect;
  } cases[] = {
      {video + " --sheet 0", "--sheet"},
      {video + " --energy-fraction 0", "--energy-fraction"},
      {video + " --energy-fraction 1.5", "--energy-fraction"},
      {video + " --decades 0", "--decades"},
      {video + " --tone-map sigmoid", "--tone-map"},
      {video + " --exposure 1 --normalize-per-frame", "--normalize-per-frame"},
      {video + " --sheet-columns 2", "--sheet"},
      {"video " + render_dir().string() + " --sheet 2 --out " + (dir / "x.mp4").string(), "PNG"},
      {"streak " + render_dir().string() + " --out " + (dir / "s.png").string() + " --bin-width-ps 0",
       "--bin-width-ps"},
      {"streak " + render_dir().string() + " --out " + (dir / "s.png").string() + " --row 99", "row 99"},
  };
  for (const auto& c : cases) {
    const auto r = run_tof(c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

// A render that kept only the sparse histogram rows (--transient-format sparse) gives the same
// streak image, byte for byte, as the same render's dense transient.npy.
TEST(Video, SparseOnlyRenderGivesTheSameStreak) {
  const fs::path dir = tof_test::temp_dir("video_sparse");
  const std::string render = "render " + tof_test::source("scenes/corner.gltf") +
                             " --width 20 --height 14 --spp 2 --transient --bins 64 --seed 4 --out ";
  ASSERT_EQ(run_tof(render + (dir / "d").string()).status, 0);
  const auto r = run_tof(render + (dir / "s").string() + " --transient-format sparse");
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_FALSE(fs::exists(dir / "s" / "transient.npy"));
  for (const char* f : {"d", "s"}) {
    const auto s = run_tof("streak " + (dir / f).string() + " --row 7 --out " + (dir / f).string() + "/streak.exr");
    ASSERT_EQ(s.status, 0) << s.output;
  }
  const auto cmp = run_shell("cmp " + (dir / "d" / "streak.exr").string() + " " + (dir / "s" / "streak.exr").string());
  EXPECT_EQ(cmp.status, 0) << cmp.output;
  fs::remove_all(dir);
}
