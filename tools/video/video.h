// Transient videos and contact sheets from a `tof render --transient` folder (docs/videos.md).
//
// Contract: a frame is the requested channels' panels side by side (each labelled), the
// frame's time stamp and path length, and a colour bar in radiance units (layout.h). Unless
// the user asks for per-frame normalisation, every frame uses one exposure, fixed before the
// first frame is drawn, so the video does not flicker. Time is optical path length L over c
// (docs/conventions.md); with `unwarp` each pixel's camera-to-surface leg (distance_gt.npy) is
// removed, so a frame shows light arriving at the surfaces at one world time instead of
// reaching the camera. Outputs are written to temporary names and renamed when complete.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tools/video/colour_bar.h"
#include "tools/video/draw.h"
#include "tools/video/tone_map.h"
#include "tools/video/transient.h"

namespace tof::video {

struct VideoSettings {
  std::vector<std::string> channels;  // empty: total, then direct, inter_reflection, subsurface,
                                      // fluorescence, whichever the render has
  Colormap colormap = Colormap::Gray;
  bool unwarp = false;
  double fps = 30;
  int scale = 2;                     // integer upscaling of each panel (nearest neighbour)
  int bins_per_frame = 1;            // time bins summed into one frame
  ToneSettings tone;                 // exposure from the first panel's positive frame values
  bool normalize_per_frame = false;  // E = each frame's own percentile (frames say so)
  bool crop = true;                  // time range from where the light is (transient.h), not the whole axis
  double energy_fraction = 0.999;    // of the first panel's energy kept by the range, (0, 1]
  void validate() const;             // throws std::invalid_argument naming the field and option
};

// Draws the frames of one video. Construction fixes the channels, the time range and the
// exposure(s); panels(i) and frame(i) are pure functions of i.
class VideoRenderer {
 public:
  VideoRenderer(const TransientVolume& vol, const VideoSettings& s);
  int frames() const { return frames_; }
  // The exposure E of frame i (the same for every frame unless normalize_per_frame).
  double frame_exposure(int i) const {
    return s_.normalize_per_frame ? exposures_[static_cast<std::size_t>(i)] : exposure_;
  }
  double exposure() const { return exposure_; }  // the video's (global) exposure
  double frame_length_m() const { return s_.bins_per_frame * vol_.bin_width_m; }
  double frame_path_length_m(int i) const { return L_start_ + i * frame_length_m(); }  // start of frame i
  double frame_time_s(int i) const;  // start of frame i (unwarped time with `unwarp`)
  const TimeRange& range() const { return range_; }
  const std::vector<std::string>& channels() const { return names_; }
  // Default panels left out because their channel holds no light (the caller says so).
  const std::vector<std::string>& dark_channels() const { return dark_; }
  const VideoSettings& settings() const { return s_; }
  double fps() const { return s_.fps; }

  // The panel strip of frame i: P panels of W s x H s with kGap black columns between them,
  // no text. frame(i) and the contact sheet both show exactly these pixels.
  Rgb8Image panels(int i) const;
  Rgb8Image frame(int i) const;  // layout.h, "Video frame"
  ColourBar colour_bar(int i) const;
  // "W m^-2 sr^-1 per 33.4 ps": the unit of a frame's values (radiance summed over the frame).
  std::string unit() const;

  // The first panel's weight of pixel (y, x) over (unwarped) path lengths [L0, L1), metres.
  float value_at(std::size_t y, std::size_t x, double L0, double L1) const { return value(0, y, x, L0, L1); }

 private:
  float value(int panel, std::size_t y, std::size_t x, double L0, double L1) const;
  const TransientVolume& vol_;
  VideoSettings s_;
  std::vector<int> panels_;  // channel indices
  std::vector<std::string> names_, dark_;
  TimeRange range_;
  double L_start_ = 0;  // path length of frame 0, m
  int frames_ = 0;
  double exposure_ = 1;
  std::vector<double> exposures_;  // per frame, with normalize_per_frame
};

using ProgressFn = std::function<void(std::int64_t done, std::int64_t total)>;

// Encodes the video with Debian's ffmpeg (H.264, yuv420p) to `out_mp4` and, when `png_dir` is
// not empty, also writes frame_00000.png... there. Throws naming ffmpeg's exit status.
void write_video(const VideoRenderer& r, const std::string& out_mp4, const std::string& png_dir,
                 const ProgressFn& progress = {});

// Contact sheet: `tiles` frames in a grid of `columns` (0: ceil(sqrt(tiles))) columns.
struct SheetSettings {
  int tiles = 0;
  int columns = 0;
  void validate() const;  // throws std::invalid_argument naming the field and option
};

// The frames a sheet of n tiles shows out of `frames`: i_k = round(k (F - 1) / (n - 1)),
// k = 0 .. n - 1; n = 1: the middle frame round((F - 1) / 2). Halves round up.
std::vector<int> sheet_frames(int frames, int n);

// The sheet image (layout.h, "Contact sheet"); tile k is panels(sheet_frames(F, n)[k]).
// Throws std::invalid_argument when the video has fewer frames than tiles, or when frames are
// normalised one by one (a sheet has one colour bar).
Rgb8Image contact_sheet(const VideoRenderer& r, const SheetSettings& s);
void write_sheet(const VideoRenderer& r, const SheetSettings& s, const std::string& out_png);

}  // namespace tof::video
