// Tone maps: display value y in [0, 1] of a radiance x >= 0 at exposure E > 0
// (docs/videos.md, "Tone maps", has the formulas and their inverses), and the colour maps
// that turn y into a pixel. Display code only: nothing here changes a measured value.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tof::video {

enum class ToneMap {
  Gamma,   // y = min(1, x/E)^(1/g)
  Log,     // y = clamp(1 + log10(x/E) / D, 0, 1): D decades below E, dim late light visible
  Filmic,  // Reinhard: y = (x/E) / (1 + x/E), never clips at the top
};

struct ToneShape {
  double gamma = 2.2;  // g of ToneMap::Gamma
  double decades = 4;  // D of ToneMap::Log: 4 keeps the late inter-reflection tail of a video visible (docs/videos.md)
};

// y of x; x <= 0 or not finite, and E not > 0, give 0. Clipped ends map to exactly 0 / 1.
double tone(ToneMap m, double x, double exposure, const ToneShape& shape = {});

// The x that tone() maps to y, for y in [0, 1]: gamma x = E y^g; log x = E 10^(D (y - 1))
// for y in (0, 1] and 0 for y <= 0 (every x <= E 10^-D shows as 0); filmic x = E y / (1 - y),
// +infinity at y = 1. inverse_tone(tone(x)) == x wherever the curve is not clipped.
double inverse_tone(ToneMap m, double y, double exposure, const ToneShape& shape = {});

const char* tone_map_name(ToneMap m);                     // "gamma", "log", "filmic"
std::string describe(ToneMap m, const ToneShape& shape);  // e.g. "log tone map, 3 decades"

// How the exposure E of a video or streak is chosen, and the curve.
struct ToneSettings {
  ToneMap map = ToneMap::Log;
  ToneShape shape;
  double exposure = 0;                // > 0: E fixed by the user; 0: from the percentile
  double exposure_percentile = 99.5;  // of the positive values (docs/videos.md, "Exposure")
  // Throws std::invalid_argument naming `who`'s field and its option, e.g.
  // "video decades (--decades): expected a number in (0, 30]".
  void validate(const std::string& who) const;
};

// The `pct` percentile (nearest rank below, over the sorted positive values) of the positive
// entries of v; 1 when there are none (an all-dark image shows black at any exposure).
double percentile_of_positive(std::vector<float> v, double pct);

enum class Colormap { Gray, Cubehelix };

// Perceptual colour of v in [0, 1]: gray (255 v rounded), or cubehelix (D. A. Green 2011,
// Bull. Astr. Soc. India 39, 289, eq. 2; start 0.5, rotations -1.5, hue 1.2), whose luminance
// rises monotonically.
void colormap(Colormap m, double v, std::uint8_t rgb[3]);

}  // namespace tof::video
