// `tof video` and `tof streak` through the executable: a rendered transient video decodes
// (ffprobe, an independent reader) with the frame count and size `tof video` reports.
#include <regex>

#include <gtest/gtest.h>

#include "tests/cli_util.h"

namespace fs = std::filesystem;
using tof_test::run_shell;
using tof_test::run_tof;

TEST(Video, RenderedTransientDecodesWithTheReportedFramesAndSize) {
  const fs::path dir = tof_test::temp_dir("video_cli");
  const auto r = run_tof("render " + tof_test::source("scenes/corner.gltf") +
                         " --width 20 --height 14 --spp 2 --transient --bins 64 --out " + (dir / "r").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path mp4 = dir / "t.mp4";
  const auto v = run_tof("video " + (dir / "r").string() + " --out " + mp4.string() + " --scale 2 --bins-per-frame 2");
  ASSERT_EQ(v.status, 0) << v.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(v.output, m, std::regex("(\\d+) frames"))) << v.output;
  const int frames = std::stoi(m[1]);
  EXPECT_GE(frames, 1);
  EXPECT_LE(frames, 32);  // at most 64 bins / 2
  const auto probe = run_shell(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height -of csv=p=0 " +
      mp4.string());
  // Three panels (total, direct, inter_reflection) of 40 x 28 with 4-pixel gaps: 128 wide;
  // 18 + 28 + 20 = 66 high (tools/video/video.cpp layout).
  EXPECT_EQ(probe.output, "128,66," + std::to_string(frames) + "\n");
  const auto s = run_tof("streak " + (dir / "r").string() + " --row 7 --out " + (dir / "s.png").string());
  EXPECT_EQ(s.status, 0) << s.output;
  EXPECT_TRUE(fs::exists(dir / "s.png"));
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
