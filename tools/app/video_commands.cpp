#include "tools/app/cli_options.h"

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tof/conventions.h"
#include "tools/app/progress.h"
#include "tools/video/video.h"

namespace tof::app {
namespace {

const std::map<std::string, video::Colormap> kColormaps{{"gray", video::Colormap::Gray},
                                                        {"cubehelix", video::Colormap::Cubehelix}};

struct VideoOptions {
  std::string dir, out, png_dir;
  video::VideoSettings s;
};

struct StreakOptions {
  std::string dir, out;
  video::StreakSettings s;
};

}  // namespace

void add_video_commands(CLI::App& app) {
  auto vo = std::make_shared<VideoOptions>();
  CLI::App* v =
      app.add_subcommand("video", "transient of a `tof render --transient` folder as an H.264 video (ffmpeg)");
  v->add_option("dir", vo->dir, "render output folder")->required()->check(CLI::ExistingDirectory);
  v->add_option("--out", vo->out, "video file, e.g. transient.mp4")->required();
  v->add_option("--png-dir", vo->png_dir, "also write every frame as frame_NNNNN.png here");
  v->add_option("--channels", vo->s.channels, "panels, e.g. total,direct (default: total and the path classes present)")
      ->delimiter(',');
  v->add_option("--colormap", vo->s.colormap, "gray or cubehelix")->transform(CLI::CheckedTransformer(kColormaps));
  v->add_flag("--unwarp", vo->s.unwarp, "remove each pixel's camera-to-surface time (distance_gt.npy)");
  v->add_option("--fps", vo->s.fps, "frames per second")->capture_default_str();
  v->add_option("--scale", vo->s.scale, "integer upscaling of each panel")->capture_default_str();
  v->add_option("--bins-per-frame", vo->s.bins_per_frame, "time bins summed into one frame")->capture_default_str();
  v->add_option("--exposure-percentile", vo->s.exposure_percentile,
                "percentile of the total panel's positive values shown as white, fixed over the video")
      ->capture_default_str();
  v->add_flag("!--no-crop", vo->s.crop, "show the whole histogram axis, not only the bins holding light");
  v->callback([vo] {
    const video::TransientVolume vol = video::read_transient(vo->dir);
    const video::VideoRenderer r(vol, vo->s);
    ProgressBar bar("video");
    video::write_video(r, vo->out, vo->png_dir,
                       [&](std::int64_t done, std::int64_t total) { bar.update(done, total); });
    bar.finish();
    std::printf("%s: %d frames of %.4g ps each from %s (exposure %.4g, panels", vo->out.c_str(), r.frames(),
                path_length_to_delay(vo->s.bins_per_frame * vol.bin_width_m) * 1e12, vo->dir.c_str(), r.exposure());
    for (const auto& n : r.channels()) std::printf(" %s", n.c_str());
    std::printf(")\n");
  });

  auto so = std::make_shared<StreakOptions>();
  CLI::App* s = app.add_subcommand("streak", "x-t image of one image row of a `tof render --transient` folder");
  s->add_option("dir", so->dir, "render output folder")->required()->check(CLI::ExistingDirectory);
  s->add_option("--out", so->out, "image file: .png (tone-mapped) or .exr (raw values)")->required();
  s->add_option("--row", so->s.row, "image row (default: the middle row)");
  s->add_option("--channel", so->s.channel, "channel")->capture_default_str();
  s->add_option("--colormap", so->s.colormap, "gray or cubehelix")->transform(CLI::CheckedTransformer(kColormaps));
  s->add_flag("--unwarp", so->s.unwarp, "remove each pixel's camera-to-surface time");
  s->add_flag("!--no-crop", so->s.crop, "the whole histogram axis");
  s->callback([so] {
    const video::TransientVolume vol = video::read_transient(so->dir);
    video::write_streak(vol, so->s, so->out);
    std::printf("%s: streak of row %d, channel %s, from %s\n", so->out.c_str(),
                so->s.row < 0 ? static_cast<int>(vol.H / 2) : so->s.row, so->s.channel.c_str(), so->dir.c_str());
  });
}

}  // namespace tof::app
