#include "tools/video/colour_bar.h"

#include <algorithm>
#include <cmath>

#include "tools/video/layout.h"

namespace tof::video {
namespace {

constexpr int kLabelPad = 6;  // pixels kept free between two tick labels

int tick_column(const ColourBar& b, double v, int length) {
  const double y = tone(b.map, v, b.exposure, b.shape);
  return static_cast<int>(std::lround(y * (length - 1)));
}

// Left edge of a label of width w centred on column c of a bar starting at `x0` in an image
// `width` wide, moved inside the image when it would stick out.
int label_left(int x0, int c, int w, int width) { return std::clamp(x0 + c - w / 2, 2, std::max(2, width - 2 - w)); }

// Decades of the log map as "1e-3" (all alike), other values as compact numbers.
std::string tick_label(const ColourBar& b, double v) {
  if (b.map == ToneMap::Log && v > 0) {
    const double n = std::log10(v);
    if (std::fabs(n - std::round(n)) < 1e-9) return power_of_ten_label(static_cast<int>(std::lround(n)));
  }
  return format_value(v);
}

}  // namespace

std::vector<double> colour_bar_ticks(const ColourBar& b, int length) {
  if (length < 2 || !(b.exposure > 0)) return {};
  const double E = b.exposure;
  std::vector<double> candidates;  // in order of preference
  if (b.map == ToneMap::Log) {
    const double lo = E * std::pow(10.0, -b.shape.decades);
    const int top = static_cast<int>(std::floor(std::log10(E) + 1e-9));
    const int bottom = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
    if (bottom <= top) {
      candidates.push_back(std::pow(10.0, top));
      if (bottom < top) candidates.push_back(std::pow(10.0, bottom));
      for (int n = top - 1; n > bottom; --n) candidates.push_back(std::pow(10.0, n));
    }
    if (bottom >= top) candidates.insert(candidates.end(), {E, lo});  // fewer than two decades: the ends too
  } else {
    // Values on the bar: [0, E] (gamma) or [0, 19 E] (filmic, up to tone 0.95).
    const double hi = b.map == ToneMap::Gamma ? E : 19 * E;
    const int n_hi = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
    candidates.push_back(0);
    for (double k : {1.0, 5.0, 2.0})
      for (int n = n_hi; n >= n_hi - 2; --n) {
        const double v = k * std::pow(10.0, n);
        if (v <= hi * (1 + 1e-9)) candidates.push_back(v);
      }
  }
  // Greedy: keep a candidate when its label's box overlaps no kept label's box.
  struct Kept {
    double v;
    int x0, x1;
  };
  std::vector<Kept> kept;
  for (double v : candidates) {
    const int c = tick_column(b, v, length), w = text_width(tick_label(b, v));
    const int x0 = label_left(layout::kBarInset, c, w, length + 2 * layout::kBarInset) - kLabelPad / 2;
    const int x1 = x0 + w + kLabelPad;
    bool free = true;
    for (const Kept& k : kept) free = free && (x1 <= k.x0 || x0 >= k.x1) && k.v != v;
    if (free) kept.push_back({v, x0, x1});
  }
  std::vector<double> out;
  for (const Kept& k : kept) out.push_back(k.v);
  std::sort(out.begin(), out.end());
  return out;
}

void draw_colour_bar(Rgb8Image& img, const ColourBar& b) {
  const int top = img.height - layout::kBarBlock, length = img.width - 2 * layout::kBarInset;
  const std::uint8_t black[3] = {0, 0, 0}, white[3] = {255, 255, 255};
  fill(img, {0, top, img.width, img.height}, black);
  if (length < 2) return;
  for (int j = 0; j < length; ++j) {
    std::uint8_t c[3];
    colormap(b.colormap, static_cast<double>(j) / (length - 1), c);
    fill(img,
         {layout::kBarInset + j, top + layout::kBarTop, layout::kBarInset + j + 1,
          top + layout::kBarTop + layout::kBarThickness},
         c);
  }
  const Box block{0, top, img.width, img.height};
  const int tick_y = top + layout::kBarTop + layout::kBarThickness;
  for (double v : colour_bar_ticks(b, length)) {
    const int c = tick_column(b, v, length), x = layout::kBarInset + c;
    fill(img, {x, tick_y, x + 1, tick_y + layout::kTickLength}, white);
    const std::string label = tick_label(b, v);
    draw_text(img, label_left(layout::kBarInset, c, text_width(label), img.width), top + layout::kTickLabelTop, label,
              Align::Left, block);
  }
  draw_text(img, layout::kBarInset, top + layout::kUnitTop, b.unit, Align::Left, block);
  draw_text(img, layout::kBarInset, top + layout::kNoteTop, b.note, Align::Left, block);
}

}  // namespace tof::video
