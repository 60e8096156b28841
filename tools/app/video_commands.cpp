// `tof video` and `tof streak`: transient videos, contact sheets and streak images of a
// `tof render --transient` folder (docs/videos.md). Option values are checked by CLI11 where
// they enter and again, all together, by the settings' validate() (tools/video).
#include "tools/app/cli_options.h"

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tof/conventions.h"
#include "tools/app/progress.h"
#include "tools/video/streak.h"
#include "tools/video/video.h"

namespace tof::app {
namespace {

const std::map<std::string, video::Colormap> kColormaps{{"gray", video::Colormap::Gray},
                                                        {"cubehelix", video::Colormap::Cubehelix}};
const std::map<std::string, video::ToneMap> kToneMaps{
    {"gamma", video::ToneMap::Gamma}, {"log", video::ToneMap::Log}, {"filmic", video::ToneMap::Filmic}};

// (0, 1]: CLI::Range would accept 0.
const CLI::Validator kFraction(
    [](std::string& s) {
      double v = 0;
      return CLI::detail::lexical_cast(s, v) && v > 0 && v <= 1 ? std::string() : "expected a number in (0, 1]";
    },
    "(0, 1]");

struct VideoOptions {
  std::string dir, out, png_dir;
  video::VideoSettings s;
  video::SheetSettings sheet;
};

struct StreakOptions {
  std::string dir, out;
  video::StreakSettings s;
};

// The tone map options of both commands; `of_what` names the values the percentile is taken of.
void add_tone_options(CLI::App* a, video::ToneSettings& t, CLI::Option*& exposure, const std::string& of_what) {
  a->add_option("--tone-map", t.map, "gamma, log or filmic (docs/videos.md)")
      ->transform(CLI::CheckedTransformer(kToneMaps))
      ->default_str("log");
  a->add_option("--decades", t.shape.decades, "decades shown by the log tone map")
      ->check(CLI::Range(1e-3, 30.0))
      ->capture_default_str();
  a->add_option("--gamma", t.shape.gamma, "display gamma of the gamma tone map")
      ->check(CLI::Range(1e-3, 10.0))
      ->capture_default_str();
  exposure = a->add_option("--exposure", t.exposure,
                           "fixed exposure E in the shown values' units (W m^-2 sr^-1 per frame or streak bin) "
                           "instead of the percentile")
                 ->check(CLI::PositiveNumber);
  a->add_option("--exposure-percentile", t.exposure_percentile,
                "percentile of the positive values of " + of_what + " mapped to E")
      ->check(CLI::Range(1e-6, 100.0))
      ->capture_default_str()
      ->excludes(exposure);
}

// "t = 1.234 .. 5.678 ns (L = ...), bins 12 .. 170 of 1024, 99.9 % of the total energy".
void print_range(const video::TransientVolume& vol, const video::TimeRange& r, double L0, double L1,
                 const std::string& what, bool unwarp) {
  const std::string bins = unwarp ? std::string()
                                  : ", bins " + std::to_string(r.first_bin) + " .. " +
                                        std::to_string(r.end_bin == 0 ? 0 : r.end_bin - 1) + " of " +
                                        std::to_string(vol.T);
  std::printf("time range: t = %.4f .. %.4f ns (L = %.4f .. %.4f m%s)%s: %.4g %% of %s\n",
              path_length_to_delay(L0) * 1e9, path_length_to_delay(L1) * 1e9, L0, L1, unwarp ? ", unwarped" : "",
              bins.c_str(), 100 * r.energy_kept, what.c_str());
  if (!r.any_light) std::printf("note: %s holds no light: the whole (dark) time axis is shown\n", vol.dir.c_str());
}

}  // namespace

void add_video_commands(CLI::App& app) {
  auto vo = std::make_shared<VideoOptions>();
  CLI::App* v = app.add_subcommand(
      "video", "transient of a `tof render --transient` folder as an H.264 video (ffmpeg) or a contact sheet (PNG)");
  v->add_option("dir", vo->dir, "render output folder")->required()->check(CLI::ExistingDirectory);
  v->add_option("--out", vo->out, "video file, e.g. transient.mp4 (with --sheet: a .png)")->required();
  auto* png = v->add_option("--png-dir", vo->png_dir, "also write every frame as frame_NNNNN.png here");
  v->add_option("--channels", vo->s.channels, "panels, e.g. total,direct (default: total and the path classes present)")
      ->delimiter(',');
  v->add_option("--colormap", vo->s.colormap, "gray or cubehelix")
      ->transform(CLI::CheckedTransformer(kColormaps))
      ->default_str("gray");
  v->add_flag("--unwarp", vo->s.unwarp, "remove each pixel's camera-to-surface time (distance_gt.npy)");
  v->add_option("--fps", vo->s.fps, "frames per second")->check(CLI::Range(1e-3, 1000.0))->capture_default_str();
  v->add_option("--scale", vo->s.scale, "integer upscaling of each panel")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  v->add_option("--bins-per-frame", vo->s.bins_per_frame, "time bins summed into one frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI::Option* exposure = nullptr;
  add_tone_options(v, vo->s.tone, exposure, "the first panel's frames");
  auto* per_frame = v->add_flag("--normalize-per-frame", vo->s.normalize_per_frame,
                                "exposure from each frame's own percentile (frames say \"per-frame normalised\")");
  per_frame->excludes(exposure);
  v->add_option("--energy-fraction", vo->s.energy_fraction,
                "the video ends where the first panel's cumulative energy reaches this fraction (1: all light)")
      ->check(kFraction)
      ->capture_default_str();
  v->add_flag("!--no-crop", vo->s.crop, "show the whole histogram axis, not only where the light is");
  auto* sheet = v->add_option("--sheet", vo->sheet.tiles,
                              "write a contact sheet of N evenly spaced frames to --out (a .png) instead of a video")
                    ->check(CLI::Range(1, 1024));
  sheet->excludes(png)->excludes(per_frame);
  v->add_option("--sheet-columns", vo->sheet.columns, "columns of the contact sheet (default ceil(sqrt(N)))")
      ->check(CLI::Range(1, 1024))
      ->needs(sheet);
  v->callback([vo, sheet] {
    const video::TransientVolume vol = video::read_transient(vo->dir);
    const video::VideoRenderer r(vol, vo->s);
    const double frame_ps = path_length_to_delay(r.frame_length_m()) * 1e12;
    const std::string first = r.channels()[0];
    if (*sheet) {
      video::write_sheet(r, vo->sheet, vo->out);
      const std::vector<int> idx = video::sheet_frames(r.frames(), vo->sheet.tiles);
      std::printf("%s: contact sheet of %d of the %d frames of %.4g ps each (frames", vo->out.c_str(), vo->sheet.tiles,
                  r.frames(), frame_ps);
      for (int i : idx) std::printf(" %d", i);
      std::printf(") from %s, exposure %.4g %s\n", vo->dir.c_str(), r.exposure(), r.unit().c_str());
    } else {
      ProgressBar bar("video");
      video::write_video(r, vo->out, vo->png_dir,
                         [&](std::int64_t done, std::int64_t total) { bar.update(done, total); });
      bar.finish();
      std::printf("%s: %d frames of %.4g ps each from %s (", vo->out.c_str(), r.frames(), frame_ps, vo->dir.c_str());
      if (vo->s.normalize_per_frame)
        std::printf("exposure per frame, the %.4gth percentile", vo->s.tone.exposure_percentile);
      else
        std::printf("exposure %.4g %s", r.exposure(), r.unit().c_str());
      std::printf(", %s, panels", video::describe(vo->s.tone.map, vo->s.tone.shape).c_str());
      for (const auto& n : r.channels()) std::printf(" %s", n.c_str());
      std::printf(")\n");
    }
    print_range(vol, r.range(), r.frame_path_length_m(0), r.frame_path_length_m(r.frames()),
                "the " + first + " panel's energy", vo->s.unwarp);
    for (const std::string& n : r.dark_channels())
      std::printf("note: channel %s holds no light: no panel (name it in --channels to show it)\n", n.c_str());
  });

  auto so = std::make_shared<StreakOptions>();
  CLI::App* s = app.add_subcommand("streak", "x-t image of one image row of a `tof render --transient` folder");
  s->add_option("dir", so->dir, "render output folder")->required()->check(CLI::ExistingDirectory);
  s->add_option("--out", so->out, "image file: .png (axes, tone-mapped) or .exr (raw values, axis attributes)")
      ->required();
  s->add_option("--row", so->s.row, "image row (default: the middle row)")->check(CLI::NonNegativeNumber);
  s->add_option("--channel", so->s.channel, "channel")->capture_default_str();
  s->add_option("--colormap", so->s.colormap, "gray or cubehelix")
      ->transform(CLI::CheckedTransformer(kColormaps))
      ->default_str("gray");
  s->add_flag("--unwarp", so->s.unwarp, "remove each pixel's camera-to-surface time");
  s->add_flag("!--no-crop", so->s.crop, "the whole histogram axis");
  CLI::Option* streak_exposure = nullptr;
  add_tone_options(s, so->s.tone, streak_exposure, "the streak");
  s->add_option("--energy-fraction", so->s.energy_fraction,
                "the streak ends where the row's cumulative energy reaches this fraction (1: all light)")
      ->check(kFraction)
      ->capture_default_str();
  s->add_option("--bin-width-ps", so->s.bin_width_ps, "time bin of the streak in ps (default: the render's bins)")
      ->check(CLI::PositiveNumber);
  s->add_option("--scale", so->s.scale, "integer upscaling of the PNG's plot")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  s->callback([so] {
    const video::TransientVolume vol = video::read_transient(so->dir);
    const video::Streak st = video::write_streak(vol, so->s, so->out);
    std::printf("%s: streak of row %d, channel %s, from %s: %d x %d (columns x bins of %.4g ps)", so->out.c_str(),
                st.row, st.channel.c_str(), so->dir.c_str(), st.W, st.T, path_length_to_delay(st.bin_width_m) * 1e12);
    std::printf(", exposure %.4g, %s\n", st.exposure, video::describe(so->s.tone.map, so->s.tone.shape).c_str());
    print_range(vol, st.range, st.start_m, st.start_m + st.T * st.bin_width_m, "the row's energy", so->s.unwarp);
  });
}

}  // namespace tof::app
