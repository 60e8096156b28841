#include "tools/video/video.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "tof/conventions.h"
#include "tools/io/atomic_file.h"
#include "tools/video/layout.h"

namespace tof::video {
namespace fs = std::filesystem;
using namespace layout;

namespace {

// POSIX shell single quoting.
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  for (std::size_t i = 0; i <= p.size();) {
    const std::size_t j = std::min(p.find(':', i), p.size());
    if (j > i && fs::exists(fs::path(p.substr(i, j - i)) / exe)) return true;
    i = j + 1;
  }
  return false;
}

int round_up_even(int v) { return v + v % 2; }

// Channel names over the panels of one strip whose left edge is x; each name is clipped to its
// panel's column (up to the next panel, or to `right` for the last) and to the label bar.
void draw_labels(Rgb8Image& img, int x, int panel_width, const std::vector<std::string>& names, int right) {
  const int P = static_cast<int>(names.size());
  for (int p = 0; p < P; ++p) {
    const int x0 = x + p * (panel_width + kGap);
    const int x1 = p + 1 < P ? x0 + panel_width + kGap : right;
    draw_text(img, x0 + 2, 2, names[static_cast<std::size_t>(p)], Align::Left, {x0, 0, x1, kLabelBar});
  }
}

}  // namespace

void VideoSettings::validate() const {
  if (!(fps > 0 && fps <= 1000)) throw std::invalid_argument("video fps (--fps): expected a number in (0, 1000]");
  if (scale < 1 || scale > 16) throw std::invalid_argument("video scale (--scale): expected an integer in [1, 16]");
  if (bins_per_frame < 1)
    throw std::invalid_argument("video bins_per_frame (--bins-per-frame): expected an integer >= 1");
  tone.validate("video");
  if (!(energy_fraction > 0 && energy_fraction <= 1))
    throw std::invalid_argument("video energy_fraction (--energy-fraction): expected a number in (0, 1]");
  if (normalize_per_frame && tone.exposure > 0)
    throw std::invalid_argument(
        "video normalize_per_frame (--normalize-per-frame): a fixed --exposure leaves nothing to normalise");
}

void SheetSettings::validate() const {
  if (tiles < 1 || tiles > 1024) throw std::invalid_argument("sheet tiles (--sheet): expected an integer in [1, 1024]");
  if (columns < 0 || columns > tiles)
    throw std::invalid_argument("sheet columns (--sheet-columns): expected an integer in [1, --sheet]");
}

VideoRenderer::VideoRenderer(const TransientVolume& vol, const VideoSettings& s) : vol_(vol), s_(s) {
  s_.validate();
  names_ = s_.channels;
  panels_ = resolve_channels(vol, names_, &dark_);
  if (s_.unwarp && vol.distance_gt.empty())
    throw std::invalid_argument(vol.dir + ": --unwarp needs distance_gt.npy (camera-to-surface distances)");
  range_ = choose_time_range(vol, panels_, 0, vol.H, s_.crop, s_.energy_fraction, s_.unwarp);
  L_start_ = range_.start_m(vol);
  frames_ = std::max(1, static_cast<int>(std::ceil(range_.span_m(vol) / frame_length_m() - 1e-9)));

  if (s_.tone.exposure > 0) {
    exposure_ = s_.tone.exposure;
    return;
  }
  // The exposure from the first (total) panel's frame values: of the whole video, so that it
  // does not flicker, or of each frame with normalize_per_frame.
  const std::size_t n = vol.H * vol.W;
  std::vector<float> vals;
  vals.reserve(static_cast<std::size_t>(frames_) * n);
  for (int i = 0; i < frames_; ++i) {
    const double L0 = frame_path_length_m(i), L1 = L0 + frame_length_m();
    for (std::size_t y = 0; y < vol.H; ++y)
      for (std::size_t x = 0; x < vol.W; ++x) vals.push_back(value(0, y, x, L0, L1));
    if (s_.normalize_per_frame)
      exposures_.push_back(percentile_of_positive(
          std::vector<float>(vals.end() - static_cast<std::ptrdiff_t>(n), vals.end()), s_.tone.exposure_percentile));
  }
  exposure_ = percentile_of_positive(std::move(vals), s_.tone.exposure_percentile);
}

double VideoRenderer::frame_time_s(int i) const { return path_length_to_delay(frame_path_length_m(i)); }

float VideoRenderer::value(int panel, std::size_t y, std::size_t x, double L0, double L1) const {
  return static_cast<float>(window_value(vol_, panels_[static_cast<std::size_t>(panel)], y, x, L0, L1, s_.unwarp));
}

Rgb8Image VideoRenderer::panels(int i) const {
  if (i < 0 || i >= frames_) throw std::out_of_range("video frame " + std::to_string(i) + " outside [0, frames)");
  const int sc = s_.scale, pw = static_cast<int>(vol_.W) * sc, ph = static_cast<int>(vol_.H) * sc;
  const int P = static_cast<int>(panels_.size());
  Rgb8Image img(P * pw + (P - 1) * kGap, ph);
  const double L0 = frame_path_length_m(i), L1 = L0 + frame_length_m(), E = frame_exposure(i);
  for (int p = 0; p < P; ++p)
    for (std::size_t y = 0; y < vol_.H; ++y)
      for (std::size_t x = 0; x < vol_.W; ++x) {
        std::uint8_t c[3];
        colormap(s_.colormap, tone(s_.tone.map, value(p, y, x, L0, L1), E, s_.tone.shape), c);
        const int x0 = p * (pw + kGap) + static_cast<int>(x) * sc, y0 = static_cast<int>(y) * sc;
        fill(img, {x0, y0, x0 + sc, y0 + sc}, c);
      }
  return img;
}

std::string VideoRenderer::unit() const {
  return "W m^-2 sr^-1 per " + duration_label(path_length_to_delay(frame_length_m()));
}

ColourBar VideoRenderer::colour_bar(int i) const {
  ColourBar b;
  b.map = s_.tone.map;
  b.shape = s_.tone.shape;
  b.exposure = frame_exposure(i);
  b.colormap = s_.colormap;
  b.unit = "radiance, " + unit();
  char pct[48];
  std::snprintf(pct, sizeof pct, "E = %.4gth percentile", s_.tone.exposure_percentile);
  b.note = describe(s_.tone.map, s_.tone.shape) + "; " +
           (s_.tone.exposure > 0     ? std::string("E fixed (--exposure)")
            : s_.normalize_per_frame ? std::string("per-frame normalised")
                                     : std::string(pct));
  return b;
}

Rgb8Image VideoRenderer::frame(int i) const {
  const Rgb8Image strip = panels(i);
  const int pw = static_cast<int>(vol_.W) * s_.scale, ph = strip.height;
  Rgb8Image img(round_up_even(std::max(strip.width, kMinWidth)), round_up_even(kLabelBar + ph + kTimeBar + kBarBlock));
  blit(img, strip, 0, kLabelBar);
  draw_labels(img, 0, pw, names_, img.width);
  draw_text(img, 2, kLabelBar + ph + 3, time_stamp(frame_path_length_m(i), frame_length_m(), s_.unwarp), Align::Left,
            {0, kLabelBar + ph, img.width, kLabelBar + ph + kTimeBar});
  draw_colour_bar(img, colour_bar(i));
  return img;
}

void write_video(const VideoRenderer& r, const std::string& out_mp4, const std::string& png_dir,
                 const ProgressFn& progress) {
  if (!on_path("ffmpeg"))
    throw std::runtime_error(out_mp4 + ": ffmpeg not found on PATH; install Debian's ffmpeg (tools/setup.sh --plot)");
  if (!png_dir.empty()) io::ensure_directory(png_dir);
  const fs::path parent = fs::path(out_mp4).parent_path();
  if (!parent.empty()) io::ensure_directory(parent.string());
  const Rgb8Image first = r.frame(0);
  const std::string tmp = io::temporary_name(out_mp4);
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g", r.fps());
  const std::string command = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " + std::to_string(first.width) +
                              "x" + std::to_string(first.height) + " -r " + fps +
                              " -i - -an -c:v libx264 -pix_fmt yuv420p -crf 18 -f mp4 " + quote(tmp);
  auto* old = std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg must give an error, not kill us
  FILE* pipe = ::popen(command.c_str(), "w");
  if (!pipe) {
    std::signal(SIGPIPE, old);
    throw std::runtime_error(out_mp4 + ": cannot start ffmpeg");
  }
  bool ok = true;
  for (int i = 0; i < r.frames() && ok; ++i) {
    const Rgb8Image img = i == 0 ? first : r.frame(i);
    ok = std::fwrite(img.rgb.data(), 1, img.rgb.size(), pipe) == img.rgb.size();
    if (ok && !png_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", i);
      write_image((fs::path(png_dir) / name).string(), img);
    }
    if (progress) progress(i + 1, r.frames());
  }
  const int status = ::pclose(pipe);
  std::signal(SIGPIPE, old);
  if (!ok || status != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(out_mp4 + ": ffmpeg failed (exit status " + std::to_string(status) +
                             ") running: " + command);
  }
  io::commit_temporary(tmp, out_mp4);
}

std::vector<int> sheet_frames(int frames, int n) {
  if (frames < 1 || n < 1) return {};
  const std::int64_t F1 = frames - 1;
  if (n == 1) return {static_cast<int>((F1 + 1) / 2)};  // round(F1 / 2), halves up
  std::vector<int> out;
  for (std::int64_t k = 0; k < n; ++k)  // round(k F1 / (n - 1)) = floor((2 k F1 + n - 1) / (2 (n - 1)))
    out.push_back(static_cast<int>((2 * k * F1 + (n - 1)) / (2 * (n - 1))));
  return out;
}

Rgb8Image contact_sheet(const VideoRenderer& r, const SheetSettings& s) {
  s.validate();
  if (r.settings().normalize_per_frame)
    throw std::invalid_argument(
        "--sheet: a contact sheet has one colour bar, so its frames need one exposure; drop --normalize-per-frame");
  if (s.tiles > r.frames())
    throw std::invalid_argument("--sheet " + std::to_string(s.tiles) + ": the video has only " +
                                std::to_string(r.frames()) +
                                " frames (fewer tiles, a smaller --bins-per-frame or a larger --energy-fraction)");
  const std::vector<int> idx = sheet_frames(r.frames(), s.tiles);
  const int N = s.tiles;
  const int C = s.columns > 0 ? s.columns : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(N)) - 1e-9));
  const int R = (N + C - 1) / C;
  std::vector<Rgb8Image> tiles;
  for (int i : idx) tiles.push_back(r.panels(i));
  const int tw = tiles[0].width, th = tiles[0].height, cell = std::max(tw, kMinCellWidth);
  const int P = static_cast<int>(r.channels().size()), pw = (tw - (P - 1) * kGap) / P;
  Rgb8Image img(std::max(C * cell + (C - 1) * kSheetGap, kMinWidth), kLabelBar + R * (th + kTimeBar) + kBarBlock);
  for (int c = 0; c < std::min(C, N); ++c) {
    const int x = c * (cell + kSheetGap);
    draw_labels(img, x, pw, r.channels(), x + cell);
  }
  for (int k = 0; k < N; ++k) {
    const int x = (k % C) * (cell + kSheetGap), y = kLabelBar + (k / C) * (th + kTimeBar);
    blit(img, tiles[static_cast<std::size_t>(k)], x, y);
    const int i = idx[static_cast<std::size_t>(k)];
    draw_text(img, x + 2, y + th + 3, time_stamp(r.frame_path_length_m(i), r.frame_length_m(), false), Align::Left,
              {x, y + th, x + cell, y + th + kTimeBar});
  }
  ColourBar bar = r.colour_bar(idx[0]);
  if (r.settings().unwarp) bar.note += "; unwarped times";
  draw_colour_bar(img, bar);
  return img;
}

void write_sheet(const VideoRenderer& r, const SheetSettings& s, const std::string& out_png) {
  std::string ext = fs::path(out_png).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".png")
    throw std::invalid_argument(out_png + ": a contact sheet (--sheet) is written as PNG: name it *.png");
  write_image(out_png, contact_sheet(r, s));
}

}  // namespace tof::video
