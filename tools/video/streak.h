// Streak images: the x-t image of one image row of a `tof render --transient` folder
// (docs/videos.md, "Streak"). Time grows downwards; row k of the streak integrates the row's
// transient exactly over [start + k w, start + (k + 1) w) of (unwarped) path length.
#pragma once

#include <string>
#include <vector>

#include "tools/video/draw.h"
#include "tools/video/tone_map.h"
#include "tools/video/transient.h"

namespace tof::video {

struct StreakSettings {
  int row = -1;  // image row; < 0: the middle row H / 2
  std::string channel = "total";
  Colormap colormap = Colormap::Gray;
  bool unwarp = false;
  bool crop = true;                // time range from where the row's light is (transient.h)
  double energy_fraction = 0.999;  // of the row's energy kept by the range, (0, 1]
  ToneSettings tone;               // exposure from the streak's positive values
  double bin_width_ps = 0;         // time bin of the streak; 0: the render's bin width
  int scale = 1;                   // integer upscaling of the PNG's plot (nearest neighbour)
  void validate() const;           // throws std::invalid_argument naming the field and option
};

struct Streak {
  std::string dir, channel;
  int row = 0, W = 0, T = 0;  // T rows of the streak, after re-binning
  double start_m = 0, bin_width_m = 0;
  bool unwarp = false;
  TimeRange range;
  double exposure = 1;
  std::vector<float> values;  // (T, W) row-major: W m^-2 sr^-1 per streak bin
};

// The streak's values. Throws std::invalid_argument naming a row outside the image or a
// missing channel.
Streak make_streak(const TransientVolume& vol, const StreakSettings& s);

// The PNG image (layout.h, "Streak"): plot area, axes, title and colour bar.
Rgb8Image streak_image(const Streak& st, const StreakSettings& s);

// `out` ending in .exr gets the raw float values (one channel "Y", W x T) with the axis as
// header attributes (tof:start_s, tof:bin_width_s, tof:start_m, tof:bin_width_m, tof:row,
// tof:channel, tof:unwarped, tof:unit); any other extension OpenImageIO writes gets
// streak_image(). Returns the streak (its range for the report).
Streak write_streak(const TransientVolume& vol, const StreakSettings& s, const std::string& out);

}  // namespace tof::video
