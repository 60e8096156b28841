// 8-bit RGB images, text (OpenImageIO render_text, DejaVu Sans) and PNG output for the
// images of tools/video. Text is clipped to a box so that it never overwrites image content
// outside its bar; output goes to a temporary name and is renamed (tools/io/atomic_file.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tof::video {

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel
  Rgb8Image() = default;
  Rgb8Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  std::uint8_t* at(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const std::uint8_t* at(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

// Half-open pixel box [x0, x1) x [y0, y1).
struct Box {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

enum class Align { Left, Center, Right };

// Draws white text whose top edge is at y and whose left edge, centre or right edge (`align`)
// is at x, changing only pixels inside `clip` (intersected with the image). Throws naming
// the text when no font can be loaded (Debian's fonts-dejavu-core).
void draw_text(Rgb8Image& img, int x, int y, const std::string& text, Align align, const Box& clip);

// Width in pixels of `text` as draw_text renders it.
int text_width(const std::string& text);

// Fills `box` (clipped to the image) with one colour.
void fill(Rgb8Image& img, const Box& box, const std::uint8_t rgb[3]);

// Copies all of `src` into `dst` with its top-left corner at (x, y); must fit.
void blit(Rgb8Image& dst, const Rgb8Image& src, int x, int y);

// The pixels of `box` (inside the image) as an image of their own.
Rgb8Image crop(const Rgb8Image& img, const Box& box);

// Writes an 8-bit RGB image (format from the extension, e.g. .png) through a temporary name.
// Throws std::runtime_error naming `path`; nothing is left under it then.
void write_image(const std::string& path, const Rgb8Image& img);

// Compact number for labels: three significant digits; for |v| >= 1e4 or < 1e-3 an exponent
// without padding or trailing zeros ("1e-5", "2.5e4"), otherwise plain ("0.012", "340").
std::string format_value(double v);

// "1e-3", "0.1" ... : the label of the decade 10^n (plain for 0 <= n <= 3, else "1e<n>").
std::string power_of_ten_label(int n);

}  // namespace tof::video
