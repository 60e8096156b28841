// Tone maps and the colour bar (tools/video/tone_map.h, colour_bar.h). Expected values follow
// from the curves' formulas (docs/videos.md, "Tone maps"), not from the code's output.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tools/video/colour_bar.h"
#include "tools/video/layout.h"
#include "tools/video/tone_map.h"

using namespace tof;
using video::ToneMap;
namespace L = tof::video::layout;

TEST(VideoToneMap, InverseUndoesTheCurveWhereItIsNotClipped) {
  const double E = 3.7e-3;
  const video::ToneShape shape{2.2, 3};
  // Unclipped ranges: gamma (0, E), log (E 10^-D, E), filmic (0, inf) (here up to 1e4 E).
  const struct {
    ToneMap m;
    double lo, hi;
  } cases[] = {{ToneMap::Gamma, 1e-9 * E, E}, {ToneMap::Log, E * 1e-3, E}, {ToneMap::Filmic, 1e-9 * E, 1e4 * E}};
  for (const auto& c : cases)
    for (int i = 1; i < 200; ++i) {
      const double x = c.lo * std::pow(c.hi / c.lo, i / 200.0);
      const double y = video::tone(c.m, x, E, shape);
      ASSERT_GT(y, 0) << video::tone_map_name(c.m) << " " << x;
      ASSERT_LT(y, 1) << video::tone_map_name(c.m) << " " << x;
      EXPECT_NEAR(video::inverse_tone(c.m, y, E, shape) / x, 1.0, 1e-9) << video::tone_map_name(c.m) << " " << x;
    }
}

TEST(VideoToneMap, ValuesFollowTheFormulasAndClippedValuesMapToTheEnds) {
  const double E = 2.0;
  const video::ToneShape shape{2.0, 3};
  // gamma: y = min(1, x/E)^(1/g)
  EXPECT_NEAR(video::tone(ToneMap::Gamma, E / 4, E, shape), 0.5, 1e-15);
  EXPECT_EQ(video::tone(ToneMap::Gamma, E, E, shape), 1.0);
  EXPECT_EQ(video::tone(ToneMap::Gamma, 10 * E, E, shape), 1.0);
  // log: y = clamp(1 + log10(x/E)/D, 0, 1)
  EXPECT_NEAR(video::tone(ToneMap::Log, E / 10, E, shape), 2.0 / 3, 1e-15);
  EXPECT_NEAR(video::tone(ToneMap::Log, E / 100, E, shape), 1.0 / 3, 1e-15);
  EXPECT_EQ(video::tone(ToneMap::Log, E * 1e-3, E, shape), 0.0);
  EXPECT_EQ(video::tone(ToneMap::Log, E * 1e-5, E, shape), 0.0);
  EXPECT_EQ(video::tone(ToneMap::Log, 5 * E, E, shape), 1.0);
  EXPECT_NEAR(video::inverse_tone(ToneMap::Log, 0.5, E, shape), E * std::pow(10.0, -1.5), 1e-15);
  EXPECT_EQ(video::inverse_tone(ToneMap::Log, 0.0, E, shape), 0.0);
  // filmic (Reinhard): y = (x/E) / (1 + x/E); the top end is reached only at infinity.
  EXPECT_NEAR(video::tone(ToneMap::Filmic, E, E, shape), 0.5, 1e-15);
  EXPECT_NEAR(video::tone(ToneMap::Filmic, 3 * E, E, shape), 0.75, 1e-15);
  EXPECT_EQ(video::tone(ToneMap::Filmic, std::numeric_limits<double>::infinity(), E, shape), 1.0);
  EXPECT_EQ(video::inverse_tone(ToneMap::Filmic, 1.0, E, shape), std::numeric_limits<double>::infinity());
  // No light, negative or NaN values show black in every map.
  for (ToneMap m : {ToneMap::Gamma, ToneMap::Log, ToneMap::Filmic}) {
    EXPECT_EQ(video::tone(m, 0.0, E, shape), 0.0);
    EXPECT_EQ(video::tone(m, -1.0, E, shape), 0.0);
    EXPECT_EQ(video::tone(m, std::nan(""), E, shape), 0.0);
    EXPECT_EQ(video::inverse_tone(m, 0.0, E, shape), 0.0);
  }
}

TEST(VideoToneMap, PercentileIsTheNearestRankBelowOfThePositiveValues) {
  // Positive values 1 .. 100 (and zeros, ignored): index floor(0.5 (100 - 1)) = 49 -> 50.
  std::vector<float> v(100);
  for (int i = 0; i < 100; ++i) v[static_cast<std::size_t>(i)] = static_cast<float>(100 - i);
  v.insert(v.end(), 50, 0.0f);
  EXPECT_EQ(video::percentile_of_positive(v, 50), 50.0);
  EXPECT_EQ(video::percentile_of_positive(v, 100), 100.0);
  EXPECT_EQ(video::percentile_of_positive({0.0f, -1.0f}, 99), 1.0);  // nothing lit
}

TEST(VideoColourBar, LogTicksAreTheDecadesInsideTheBar) {
  video::ColourBar b;
  b.map = ToneMap::Log;
  b.shape.decades = 3;
  b.exposure = 3e-3;  // bar from 3e-6 to 3e-3: decades 1e-5, 1e-4, 1e-3
  const auto ticks = video::colour_bar_ticks(b, 600);
  ASSERT_EQ(ticks.size(), 3u);
  EXPECT_NEAR(ticks[0], 1e-5, 1e-20);
  EXPECT_NEAR(ticks[1], 1e-4, 1e-19);
  EXPECT_NEAR(ticks[2], 1e-3, 1e-18);
  b.exposure = 1e-3;  // both ends are decades: 1e-6 .. 1e-3
  EXPECT_EQ(video::colour_bar_ticks(b, 600).size(), 4u);
  // Gamma: 0 and values of the 1-2-5 sequence inside [0, E], increasing.
  b.map = ToneMap::Gamma;
  b.exposure = 0.37;
  const auto g = video::colour_bar_ticks(b, 600);
  ASSERT_GE(g.size(), 2u);
  EXPECT_EQ(g[0], 0.0);
  for (std::size_t i = 1; i < g.size(); ++i) {
    EXPECT_GT(g[i], g[i - 1]);
    EXPECT_LE(g[i], 0.37);
    const double m = g[i] / std::pow(10.0, std::floor(std::log10(g[i]) + 1e-9));
    EXPECT_TRUE(std::fabs(m - 1) < 1e-9 || std::fabs(m - 2) < 1e-9 || std::fabs(m - 5) < 1e-9) << g[i];
  }
}

TEST(VideoColourBar, BarColumnsShowTheColourMapFromZeroToOne) {
  video::Rgb8Image img(400, 100);
  video::ColourBar b;
  b.colormap = video::Colormap::Cubehelix;
  b.unit = "radiance, W m^-2 sr^-1 per 33.4 ps";
  b.note = "log tone map, 3 decades";
  video::draw_colour_bar(img, b);
  const int length = 400 - 2 * L::kBarInset, row = 100 - L::kBarBlock + L::kBarTop + L::kBarThickness / 2;
  for (int j = 0; j < length; ++j) {
    std::uint8_t want[3];
    video::colormap(b.colormap, static_cast<double>(j) / (length - 1), want);
    const std::uint8_t* got = img.at(L::kBarInset + j, row);
    ASSERT_TRUE(got[0] == want[0] && got[1] == want[1] && got[2] == want[2]) << j;
  }
  // Nothing is drawn above the block.
  for (int y = 0; y < 100 - L::kBarBlock; ++y)
    for (int x = 0; x < 400; ++x) ASSERT_EQ(img.at(x, y)[0] | img.at(x, y)[1] | img.at(x, y)[2], 0);
}

TEST(VideoColourBar, LabelsAreCompactNumbers) {
  EXPECT_EQ(video::power_of_ten_label(-3), "1e-3");
  EXPECT_EQ(video::power_of_ten_label(0), "1");
  EXPECT_EQ(video::power_of_ten_label(2), "100");
  EXPECT_EQ(video::power_of_ten_label(5), "1e5");
  EXPECT_EQ(video::format_value(2.5e4), "2.5e4");
  EXPECT_EQ(video::format_value(1e-5), "1e-5");
  EXPECT_EQ(video::format_value(0.012), "0.012");
  EXPECT_EQ(video::format_value(0), "0");
}
