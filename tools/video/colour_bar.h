// The colour bar under every video frame, contact sheet and streak (layout.h, "Colour bar
// block"): the colour map over the tone curve's output, with tick labels in the values' units.
#pragma once

#include <string>
#include <vector>

#include "tools/video/draw.h"
#include "tools/video/tone_map.h"

namespace tof::video {

struct ColourBar {
  ToneMap map = ToneMap::Log;
  ToneShape shape;
  double exposure = 1;
  Colormap colormap = Colormap::Gray;
  std::string unit;  // e.g. "radiance, W m^-2 sr^-1 per 33.4 ps"
  std::string note;  // e.g. "log tone map, 3 decades; per-frame normalised"
};

// The tick values of a bar `length` pixels long, in increasing order, chosen so that their
// labels do not overlap: for the log map the powers of ten in [E 10^-D, E] (the two ends of
// bar too when fewer than two powers of ten fall inside); for gamma and filmic 0 and the values
// {1, 5, 2} x 10^n on the bar (filmic: up to tone = 0.95), preferred in that order.
std::vector<double> colour_bar_ticks(const ColourBar& bar, int length);

// Draws the bar block into the last layout::kBarBlock rows of `img` (which it fills black
// first): bar column j (of length L = width - 2 kBarInset) shows tone value j / (L - 1); the
// tick of value v is at column round(tone(v) (L - 1)).
void draw_colour_bar(Rgb8Image& img, const ColourBar& bar);

}  // namespace tof::video
