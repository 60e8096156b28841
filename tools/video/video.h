// Transient videos and streak images from a `tof render --transient` folder.
//
// Contract: every frame of one video uses one exposure (fixed before the first frame is drawn,
// so the video does not flicker); panels are the requested channels side by side, each labelled,
// with the frame's time stamp. Time is optical path length L over c (docs/conventions.md); with
// `unwarp` each pixel's camera-to-surface leg (distance_gt.npy) is removed, so a frame shows
// light arriving at the surfaces at one world time instead of reaching the camera.
// Outputs are written to temporary names and renamed when complete (tools/io/atomic_file.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tof::video {

// The transient of a render folder: transient.npy (C, H, W, T) and its time axis from meta.json.
struct TransientVolume {
  std::string dir;
  std::vector<std::string> channels;
  std::size_t H = 0, W = 0, T = 0;
  double start_m = 0, bin_width_m = 0;  // bin t holds start + t w <= L < start + (t + 1) w
  std::vector<float> data;              // (C, H, W, T)
  std::vector<float> distance_gt;       // (H, W) camera centre to visible surface, m; 0 = miss
  const float* pixel(std::size_t c, std::size_t y, std::size_t x) const { return &data[((c * H + y) * W + x) * T]; }
  int channel_index(const std::string& name) const;  // -1 when absent
};

// Reads DIR/meta.json, DIR/transient.npy and DIR/distance_gt.npy. Throws std::runtime_error
// (or json::JsonError) naming the file and what was expected, e.g. a render without --transient.
TransientVolume read_transient(const std::string& dir);

enum class Colormap { Gray, Cubehelix };

struct VideoSettings {
  std::vector<std::string> channels;  // empty: total, then direct, inter_reflection, subsurface,
                                      // fluorescence, whichever the render has
  Colormap colormap = Colormap::Gray;
  bool unwarp = false;
  double fps = 30;
  int scale = 2;                      // integer upscaling of each panel (nearest neighbour)
  int bins_per_frame = 1;             // time bins summed into one frame
  double exposure_percentile = 99.5;  // of the positive values of the total (first) panel
  double gamma = 2.2;                 // display gamma of the tone curve
  bool crop = true;                   // time range = the bins holding light (any shown channel),
                                      // not the whole histogram axis
  void validate() const;              // throws std::invalid_argument naming the field
};

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel
};

// Draws the frames of one video. Construction fixes the channels, the time range and the
// exposure; frame(i) is a pure function of i.
class VideoRenderer {
 public:
  VideoRenderer(const TransientVolume& vol, const VideoSettings& s);
  int frames() const { return frames_; }
  double exposure() const { return exposure_; }
  double frame_time_s(int i) const;  // start of frame i (unwarped time with `unwarp`)
  Rgb8Image frame(int i) const;
  const std::vector<std::string>& channels() const { return names_; }
  double fps() const { return s_.fps; }
  // The first panel's weight of pixel (y, x) over (unwarped) path lengths [L0, L1), metres.
  float value_at(std::size_t y, std::size_t x, double L0, double L1) const { return value(0, y, x, L0, L1); }

 private:
  float value(int panel, std::size_t y, std::size_t x, double L0, double L1) const;
  const TransientVolume& vol_;
  VideoSettings s_;
  std::vector<int> panels_;  // channel indices
  std::vector<std::string> names_;
  double L_start_ = 0;  // path length of frame 0, m
  int frames_ = 0;
  double exposure_ = 1;
};

using ProgressFn = std::function<void(std::int64_t done, std::int64_t total)>;

// Encodes the video with Debian's ffmpeg (H.264, yuv420p) to `out_mp4` and, when `png_dir` is
// not empty, also writes frame_00000.png... there. Throws naming ffmpeg's exit status.
void write_video(const VideoRenderer& r, const std::string& out_mp4, const std::string& png_dir,
                 const ProgressFn& progress = {});

struct StreakSettings {
  int row = -1;  // image row; < 0: the middle row
  std::string channel = "total";
  Colormap colormap = Colormap::Gray;
  bool unwarp = false;
  bool crop = true;
  double exposure_percentile = 99.5;
  double gamma = 2.2;
  void validate() const;
};

// The x-t image of one row: width W, height T (time grows downwards). `out` ending in .exr gets
// the raw float values (one channel "Y"); any other extension OpenImageIO writes gets the
// tone-mapped image.
void write_streak(const TransientVolume& vol, const StreakSettings& s, const std::string& out);

// Perceptual colour of v in [0, 1]: gray, or cubehelix (D. A. Green 2011, Bull. Astr. Soc.
// India 39, 289, eq. 2; start 0.5, rotations -1.5, hue 1.2), whose luminance rises monotonically.
void colormap(Colormap m, double v, std::uint8_t rgb[3]);

}  // namespace tof::video
