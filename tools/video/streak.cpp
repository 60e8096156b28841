#include "tools/video/streak.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "tof/conventions.h"
#include "tools/io/atomic_file.h"
#include "tools/io/exr.h"
#include "tools/video/colour_bar.h"
#include "tools/video/layout.h"

namespace tof::video {
namespace fs = std::filesystem;
using namespace layout;

namespace {

constexpr int kMinTickSpacing = 30;  // pixels between two labelled ticks of an axis

// The smallest of {1, 2, 5} x 10^n that is >= x (> 0).
double nice_ceil(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double k : {1.0, 2.0, 5.0, 10.0})
    if (k * p >= x * (1 - 1e-12)) return k * p;
  return 10 * p;
}

// The one of {1, 2, 5} x 10^n closest to x (> 0) in ratio.
double nice_round(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  double best = p;
  for (double k : {1.0, 2.0, 5.0, 10.0})
    if (std::fabs(std::log(k * p / x)) < std::fabs(std::log(best / x))) best = k * p;
  return best;
}

// Decimals that show multiples of `step` exactly (step a nice number).
int tick_decimals(double step) { return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))); }

std::string fixed_decimals(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::fabs(v) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : v);
  return buf;
}

// The folder's own name, also for "dir/" and "./dir".
std::string folder_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string n = p.filename().string();
  return n.empty() || n == "." ? fs::absolute(dir).lexically_normal().filename().string() : n;
}

// Ticks of a vertical axis over values [v0, v0 + span) drawn over `pixels` rows from `top`:
// multiples of a nice step at least kMinTickSpacing pixels apart. Returns (row, label).
std::vector<std::pair<int, std::string>> vertical_ticks(double v0, double span, int top, int pixels) {
  std::vector<std::pair<int, std::string>> out;
  if (!(span > 0) || pixels < 1) return out;
  const double step = nice_ceil(span * kMinTickSpacing / pixels);
  const int dec = tick_decimals(step);
  for (double k = std::ceil(v0 / step - 1e-9); k * step <= v0 + span * (1 + 1e-12); k += 1) {
    const double v = k * step;
    const int row = top + static_cast<int>(std::lround((v - v0) / span * pixels));
    if (row <= top + pixels) out.emplace_back(std::min(row, top + pixels - 1), fixed_decimals(v, dec));
  }
  return out;
}

}  // namespace

void StreakSettings::validate() const {
  tone.validate("streak");
  if (!(energy_fraction > 0 && energy_fraction <= 1))
    throw std::invalid_argument("streak energy_fraction (--energy-fraction): expected a number in (0, 1]");
  if (!(bin_width_ps >= 0 && std::isfinite(bin_width_ps)))
    throw std::invalid_argument("streak bin_width_ps (--bin-width-ps): expected a time bin > 0 ps (0: the render's)");
  if (scale < 1 || scale > 16) throw std::invalid_argument("streak scale (--scale): expected an integer in [1, 16]");
  if (channel.empty()) throw std::invalid_argument("streak channel (--channel): expected a channel name");
}

Streak make_streak(const TransientVolume& vol, const StreakSettings& s) {
  s.validate();
  Streak st;
  st.dir = vol.dir;
  st.channel = s.channel;
  st.unwarp = s.unwarp;
  st.row = s.row < 0 ? static_cast<int>(vol.H / 2) : s.row;
  if (st.row >= static_cast<int>(vol.H))
    throw std::invalid_argument(vol.dir + ": row " + std::to_string(st.row) + " outside the image (height " +
                                std::to_string(vol.H) + ")");
  std::vector<std::string> names{s.channel};
  const int c = resolve_channels(vol, names)[0];
  if (s.unwarp && vol.distance_gt.empty())
    throw std::invalid_argument(vol.dir + ": --unwarp needs distance_gt.npy (camera-to-surface distances)");
  const auto y = static_cast<std::size_t>(st.row);
  st.range = choose_time_range(vol, {c}, y, y + 1, s.crop, s.energy_fraction, s.unwarp);
  st.bin_width_m = s.bin_width_ps > 0 ? delay_to_path_length(s.bin_width_ps * 1e-12) : vol.bin_width_m;
  st.start_m = st.range.start_m(vol);
  const double rows = std::ceil(st.range.span_m(vol) / st.bin_width_m - 1e-9);
  if (!(rows <= 1 << 20 && rows * static_cast<double>(vol.W) <= 1 << 26))  // bounded memory (256 MB of values)
    throw std::invalid_argument("streak bin_width_ps (--bin-width-ps): the range would need " +
                                std::to_string(static_cast<long long>(std::min(rows, 1e18))) +
                                " time rows (at most 2^20, and 2^26 values); choose a wider bin");
  st.W = static_cast<int>(vol.W);
  st.T = std::max(1, static_cast<int>(rows));
  st.values.resize(static_cast<std::size_t>(st.W) * st.T);
  for (int t = 0; t < st.T; ++t) {
    const double L0 = st.start_m + t * st.bin_width_m;
    for (int x = 0; x < st.W; ++x)
      st.values[static_cast<std::size_t>(t) * st.W + x] =
          static_cast<float>(window_value(vol, c, y, static_cast<std::size_t>(x), L0, L0 + st.bin_width_m, s.unwarp));
  }
  st.exposure = s.tone.exposure > 0 ? s.tone.exposure : percentile_of_positive(st.values, s.tone.exposure_percentile);
  return st;
}

Rgb8Image streak_image(const Streak& st, const StreakSettings& s) {
  const int sc = s.scale, pw = st.W * sc, ph = st.T * sc;
  const int left = kStreakLeft, top = kStreakHeader, right = left + pw, bottom = top + ph;
  Rgb8Image img(std::max(left + pw + kStreakRight, kMinWidth), kStreakHeader + ph + kStreakBottom + kBarBlock);
  const int axes_end = img.height - kBarBlock;  // text of the axes stays above the colour bar block
  for (int t = 0; t < st.T; ++t)
    for (int x = 0; x < st.W; ++x) {
      std::uint8_t c[3];
      colormap(s.colormap,
               tone(s.tone.map, st.values[static_cast<std::size_t>(t) * st.W + x], st.exposure, s.tone.shape), c);
      fill(img, {left + x * sc, top + t * sc, left + (x + 1) * sc, top + (t + 1) * sc}, c);
    }
  const std::uint8_t gray[3] = {128, 128, 128}, white[3] = {255, 255, 255};
  fill(img, {left - 1, top - 1, right + 1, top}, gray);  // the frame, outside the plot area
  fill(img, {left - 1, bottom, right + 1, bottom + 1}, gray);
  fill(img, {left - 1, top, left, bottom}, gray);
  fill(img, {right, top, right + 1, bottom}, gray);

  std::string title = folder_name(st.dir) + "   row " + std::to_string(st.row) + "   " + st.channel + "   " +
                      describe(s.tone.map, s.tone.shape);
  if (st.unwarp) title += "   unwarped";
  draw_text(img, 2, 2, title, Align::Left, {0, 0, img.width, 20});
  draw_text(img, left - 2, 20, st.unwarp ? "t' (ns)" : "t (ns)", Align::Right, {0, 20, left - 1, top - 1});
  draw_text(img, right + 2, 20, st.unwarp ? "L' (m)" : "L (m)", Align::Left, {right + 1, 20, img.width, top - 1});

  // Time (ns) on the left and path length (m) on the right, each with its own nice steps.
  const double span_m = st.T * st.bin_width_m;
  const Box left_margin{0, top - 6, left - 1, axes_end}, right_margin{right + 1, top - 6, img.width, axes_end};
  for (const auto& [row, label] :
       vertical_ticks(path_length_to_delay(st.start_m) * 1e9, path_length_to_delay(span_m) * 1e9, top, ph)) {
    fill(img, {left - 1 - kStreakTick, row, left - 1, row + 1}, white);
    if (row - 7 >= top - 4)  // a label higher up would run into the axis name
      draw_text(img, left - kStreakTick - 4, row - 7, label, Align::Right, left_margin);
  }
  for (const auto& [row, label] : vertical_ticks(st.start_m, span_m, top, ph)) {
    fill(img, {right + 1, row, right + 1 + kStreakTick, row + 1}, white);
    if (row - 7 >= top - 4) draw_text(img, right + kStreakTick + 4, row - 7, label, Align::Left, right_margin);
  }
  // Pixel columns: about W / 5 apart, wider when the labels would not fit.
  const int step = static_cast<int>(
      std::max(nice_round(std::max(1.0, st.W / 5.0)), nice_ceil(static_cast<double>(kMinTickSpacing) / sc)));
  const Box below{0, bottom + 1, img.width, axes_end};
  for (int col = 0; col < st.W; col += step) {
    const int x = left + col * sc + sc / 2;
    fill(img, {x, bottom + 1, x + 1, bottom + 1 + kStreakTick}, white);
    draw_text(img, x, bottom + kStreakTick + 2, std::to_string(col), Align::Center, below);
  }
  draw_text(img, left + pw / 2, bottom + 19, "pixel column", Align::Center, below);

  ColourBar bar;
  bar.map = s.tone.map;
  bar.shape = s.tone.shape;
  bar.exposure = st.exposure;
  bar.colormap = s.colormap;
  bar.unit = "radiance, W m^-2 sr^-1 per " + duration_label(path_length_to_delay(st.bin_width_m));
  char pct[48];
  std::snprintf(pct, sizeof pct, "E = %.4gth percentile", s.tone.exposure_percentile);
  bar.note = describe(s.tone.map, s.tone.shape) + "; " + (s.tone.exposure > 0 ? "E fixed (--exposure)" : pct);
  draw_colour_bar(img, bar);
  return img;
}

Streak write_streak(const TransientVolume& vol, const StreakSettings& s, const std::string& out) {
  Streak st = make_streak(vol, s);
  if (fs::path(out).extension() == ".exr") {
    const fs::path parent = fs::path(out).parent_path();
    if (!parent.empty()) io::ensure_directory(parent.string());
    io::write_exr(out, st.W, st.T, {"Y"}, st.values,
                  {{"tof:start_s", path_length_to_delay(st.start_m)},
                   {"tof:bin_width_s", path_length_to_delay(st.bin_width_m)},
                   {"tof:start_m", st.start_m},
                   {"tof:bin_width_m", st.bin_width_m},
                   {"tof:row", st.row},
                   {"tof:channel", st.channel},
                   {"tof:unwarped", st.unwarp ? 1 : 0},
                   {"tof:unit", std::string("W m^-2 sr^-1 per bin; x = pixel column, y = time bin (downwards)")}});
    return st;
  }
  write_image(out, streak_image(st, s));
  return st;
}

}  // namespace tof::video
