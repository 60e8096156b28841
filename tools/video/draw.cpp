#include "tools/video/draw.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "tools/io/atomic_file.h"
#include "tools/video/layout.h"

namespace tof::video {
namespace fs = std::filesystem;

namespace {

const char* font_path() {
  static const char* const candidates[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                           "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"};
  for (const char* p : candidates)
    if (fs::exists(p)) return p;
  return "DejaVuSans";  // OpenImageIO's own font search
}

[[noreturn]] void no_font(const std::string& text, const std::string& why) {
  throw std::runtime_error("cannot draw text \"" + text + "\" (" + why +
                           "); install Debian's fonts-dejavu-core (tools/setup.sh --plot)");
}

}  // namespace

int text_width(const std::string& text) {
  if (text.empty()) return 0;
  const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, layout::kFontSize, font_path());
  if (!r.defined()) no_font(text, OIIO::geterror());
  return r.width();
}

void draw_text(Rgb8Image& img, int x, int y, const std::string& text, Align align, const Box& clip) {
  const Box c{std::max(0, clip.x0), std::max(0, clip.y0), std::min(img.width, clip.x1), std::min(img.height, clip.y1)};
  if (text.empty() || c.x1 <= c.x0 || c.y1 <= c.y0) return;
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
  OIIO::ImageBuf buf(spec, img.rgb.data());
  const float white[3] = {1, 1, 1};
  const auto ax = align == Align::Left    ? OIIO::ImageBufAlgo::TextAlignX::Left
                  : align == Align::Right ? OIIO::ImageBufAlgo::TextAlignX::Right
                                          : OIIO::ImageBufAlgo::TextAlignX::Center;
  if (!OIIO::ImageBufAlgo::render_text(buf, x, y, text, layout::kFontSize, font_path(), white, ax,
                                       OIIO::ImageBufAlgo::TextAlignY::Top, 0, OIIO::ROI(c.x0, c.x1, c.y0, c.y1)))
    no_font(text, buf.geterror());
}

void fill(Rgb8Image& img, const Box& box, const std::uint8_t rgb[3]) {
  for (int y = std::max(0, box.y0); y < std::min(img.height, box.y1); ++y)
    for (int x = std::max(0, box.x0); x < std::min(img.width, box.x1); ++x) std::memcpy(img.at(x, y), rgb, 3);
}

void blit(Rgb8Image& dst, const Rgb8Image& src, int x, int y) {
  if (x < 0 || y < 0 || x + src.width > dst.width || y + src.height > dst.height)
    throw std::logic_error("blit: source image does not fit");
  for (int r = 0; r < src.height; ++r)
    std::memcpy(dst.at(x, y + r), src.at(0, r), static_cast<std::size_t>(src.width) * 3);
}

Rgb8Image crop(const Rgb8Image& img, const Box& box) {
  if (box.x0 < 0 || box.y0 < 0 || box.x1 > img.width || box.y1 > img.height || box.x1 < box.x0 || box.y1 < box.y0)
    throw std::logic_error("crop: box outside the image");
  Rgb8Image out(box.x1 - box.x0, box.y1 - box.y0);
  for (int r = 0; r < out.height; ++r)
    std::memcpy(out.at(0, r), img.at(box.x0, box.y0 + r), static_cast<std::size_t>(out.width) * 3);
  return out;
}

void write_image(const std::string& path, const Rgb8Image& img) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) io::ensure_directory(parent.string());
  const std::string tmp = io::temporary_name(path);
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) throw std::runtime_error(path + ": OpenImageIO cannot write this format: " + OIIO::geterror());
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
  const bool ok = out->open(tmp, spec) && out->write_image(OIIO::TypeDesc::UINT8, img.rgb.data()) && out->close();
  if (!ok) {
    const std::string why = out->geterror();
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": write failed: " + why);
  }
  io::commit_temporary(tmp, path);
}

std::string format_value(double v) {
  if (v == 0) return "0";
  char buf[32];
  const double a = std::fabs(v);
  if (a >= 1e-3 && a < 1e4) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.2e", v);  // d.dde[+-]xx
  std::string s = buf;
  const std::size_t e = s.find('e');
  std::string mant = s.substr(0, e), ex = s.substr(e + 1);
  while (mant.find('.') != std::string::npos && (mant.back() == '0' || mant.back() == '.')) {
    const bool dot = mant.back() == '.';
    mant.pop_back();
    if (dot) break;
  }
  const char sign = ex[0];
  std::string digits = ex.substr(1);
  while (digits.size() > 1 && digits[0] == '0') digits.erase(0, 1);
  return mant + "e" + (sign == '-' ? "-" : "") + digits;
}

std::string power_of_ten_label(int n) {
  if (n >= 0 && n <= 3) return std::to_string(static_cast<int>(std::lround(std::pow(10.0, n))));
  return "1e" + std::to_string(n);
}

}  // namespace tof::video
