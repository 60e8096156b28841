#include "tools/video/video.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "tof/sparse_transient.h"

#include "tof/conventions.h"
#include "tof/json_fields.h"
#include "tools/io/atomic_file.h"
#include "tools/io/exr.h"
#include "tools/io/npy.h"

namespace tof::video {
namespace fs = std::filesystem;

namespace {

constexpr int kLabelBar = 18;  // pixels above each panel for its channel name
constexpr int kTimeBar = 20;   // pixels below the panels for the time stamp
constexpr int kGap = 4;        // pixels between panels
constexpr int kFontSize = 13;

// Integral over [a, b) of the piecewise-constant path-length density whose bin t holds `h[t]`
// (the weight of start + t w <= L < start + (t + 1) w): exact fractional bin overlap.
double integrate(const float* h, std::size_t T, double start, double w, double a, double b) {
  const double t0 = std::max(0.0, (a - start) / w), t1 = std::min(static_cast<double>(T), (b - start) / w);
  if (!(t1 > t0)) return 0;
  double sum = 0;
  for (std::size_t k = static_cast<std::size_t>(t0); k < T && static_cast<double>(k) < t1; ++k) {
    const double lo = std::max(t0, static_cast<double>(k)), hi = std::min(t1, static_cast<double>(k + 1));
    sum += h[k] * (hi - lo);
  }
  return sum;
}

double tone(double x, double exposure, double gamma) {
  if (!(x > 0) || !(exposure > 0)) return 0;
  return std::pow(std::min(1.0, x / exposure), 1.0 / gamma);
}

double percentile_of_positive(std::vector<float> v, double pct) {
  v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !(x > 0); }), v.end());
  if (v.empty()) return 1;  // an all-dark video: any exposure shows it black
  const auto k = static_cast<std::size_t>(std::clamp(pct / 100.0, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

const char* font_path() {
  static const char* const candidates[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                           "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"};
  for (const char* p : candidates)
    if (fs::exists(p)) return p;
  return "DejaVuSans";  // OpenImageIO's own font search
}

// Draws white text with its top-left corner at (x, y).
void draw_text(Rgb8Image& img, int x, int y, const std::string& text) {
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
  OIIO::ImageBuf buf(spec, img.rgb.data());
  const float white[3] = {1, 1, 1};
  if (!OIIO::ImageBufAlgo::render_text(buf, x, y, text, kFontSize, font_path(), white,
                                       OIIO::ImageBufAlgo::TextAlignX::Left, OIIO::ImageBufAlgo::TextAlignY::Top))
    throw std::runtime_error("cannot draw text \"" + text + "\" (" + buf.geterror() +
                             "); install Debian's fonts-dejavu-core (tools/setup.sh --plot)");
}

void write_png(const std::string& path, const Rgb8Image& img) {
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

std::string time_label(double t_s, double span_s, bool unwarped) {
  char buf[64];
  if (span_s < 2e-9)
    std::snprintf(buf, sizeof buf, "t = %.1f ps", t_s * 1e12);
  else
    std::snprintf(buf, sizeof buf, "t = %.3f ns", t_s * 1e9);
  return std::string(buf) + (unwarped ? " (unwarped)" : "");
}

}  // namespace

int TransientVolume::channel_index(const std::string& name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {
void add_distance_gt(TransientVolume& v, const std::string& dir);
}  // namespace

TransientVolume read_transient(const std::string& dir) {
  TransientVolume v;
  v.dir = dir;
  const std::string meta_path = (fs::path(dir) / "meta.json").string();
  const nlohmann::json meta = json::read_file(meta_path);
  json::Fields m(meta, meta_path);
  int W = 0, H = 0;
  m.require("width", W);
  m.require("height", H);
  m.require("channels", v.channels);
  auto t = m.object("transient");
  if (!t)
    throw json::JsonError(meta_path, "/transient", "the render kept no transient: rerun `tof render` with --transient");
  int bins = 0;
  t->require("start_m", v.start_m);
  t->require("bin_width_m", v.bin_width_m);
  t->require("bins", bins);
  if (!(v.bin_width_m > 0)) t->fail("bin_width_m", "expected a bin width > 0");
  v.W = static_cast<std::size_t>(W);
  v.H = static_cast<std::size_t>(H);
  v.T = static_cast<std::size_t>(bins);
  const std::string tp = (fs::path(dir) / "transient.npy").string();
  const fs::path offsets = fs::path(dir) / "transient_offsets.npy";
  if (!fs::exists(tp) && fs::exists(offsets)) {
    // Only the sparse rows were written (--transient-format sparse): expanded here.
    SparseTransient st;
    st.channels = static_cast<int>(v.channels.size());
    st.pixels = v.H * v.W;
    st.bins = static_cast<int>(v.T);
    st.offsets = io::read_npy(offsets.string()).as<std::uint64_t>();
    st.bin = io::read_npy((fs::path(dir) / "transient_bins.npy").string()).as<std::uint32_t>();
    st.values = io::read_npy((fs::path(dir) / "transient_values.npy").string()).as<float>();
    st.check(offsets.parent_path().string() + "/transient_{offsets,bins,values}.npy");
    v.data = st.dense();
    add_distance_gt(v, dir);
    return v;
  }
  const io::NpyArray a = io::read_npy(tp);
  const std::vector<std::size_t> want{v.channels.size(), v.H, v.W, v.T};
  if (a.shape != want)
    throw std::runtime_error(tp + ": expected shape (" + std::to_string(want[0]) + ", " + std::to_string(want[1]) +
                             ", " + std::to_string(want[2]) + ", " + std::to_string(want[3]) + ") as meta.json says");
  v.data = a.as<float>();
  add_distance_gt(v, dir);
  return v;
}

namespace {
// The ground-truth distances beside the histogram, when the folder has them.
void add_distance_gt(TransientVolume& v, const std::string& dir) {
  const fs::path dp = fs::path(dir) / "distance_gt.npy";
  if (fs::exists(dp)) {
    v.distance_gt = io::read_npy(dp.string()).as<float>();
    if (v.distance_gt.size() != v.H * v.W)
      throw std::runtime_error(dp.string() + ": expected (H, W) as meta.json says");
  }
}
}  // namespace

void VideoSettings::validate() const {
  if (!(fps > 0 && fps <= 1000)) throw std::invalid_argument("video fps: expected a number in (0, 1000]");
  if (scale < 1 || scale > 16) throw std::invalid_argument("video scale: expected an integer in [1, 16]");
  if (bins_per_frame < 1) throw std::invalid_argument("video bins_per_frame: expected an integer >= 1");
  if (!(exposure_percentile > 0 && exposure_percentile <= 100))
    throw std::invalid_argument("video exposure_percentile: expected a number in (0, 100]");
  if (!(gamma > 0)) throw std::invalid_argument("video gamma: expected a number > 0");
}

void StreakSettings::validate() const {
  if (!(exposure_percentile > 0 && exposure_percentile <= 100))
    throw std::invalid_argument("streak exposure_percentile: expected a number in (0, 100]");
  if (!(gamma > 0)) throw std::invalid_argument("streak gamma: expected a number > 0");
}

void colormap(Colormap m, double v, std::uint8_t rgb[3]) {
  v = std::clamp(v, 0.0, 1.0);
  double c[3] = {v, v, v};
  if (m == Colormap::Cubehelix) {
    // Green 2011 eq. 2: start s = 0.5, rotations r = -1.5, hue h = 1.2, gamma 1.
    const double phi = 2 * kPi * (0.5 / 3 + 1 - 1.5 * v), a = 1.2 * v * (1 - v) / 2;
    const double cp = std::cos(phi), sp = std::sin(phi);
    c[0] = v + a * (-0.14861 * cp + 1.78277 * sp);
    c[1] = v + a * (-0.29227 * cp - 0.90649 * sp);
    c[2] = v + a * (1.97294 * cp);
  }
  for (int i = 0; i < 3; ++i) rgb[i] = static_cast<std::uint8_t>(std::lround(255 * std::clamp(c[i], 0.0, 1.0)));
}

VideoRenderer::VideoRenderer(const TransientVolume& vol, const VideoSettings& s) : vol_(vol), s_(s) {
  s_.validate();
  std::vector<std::string> want = s_.channels;
  if (want.empty())
    for (const char* n : {"total", "direct", "inter_reflection", "subsurface", "fluorescence"})
      if (vol.channel_index(n) >= 0) want.emplace_back(n);
  for (const std::string& n : want) {
    const int c = vol.channel_index(n);
    if (c < 0) {
      std::string list;
      for (const auto& k : vol.channels) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument(vol.dir + ": no channel \"" + n + "\" (the render has: " + list + ")");
    }
    panels_.push_back(c);
    names_.push_back(n);
  }
  if (panels_.empty()) throw std::invalid_argument(vol.dir + ": no channel to show");
  if (s_.unwarp && vol.distance_gt.empty())
    throw std::invalid_argument(vol.dir + ": --unwarp needs distance_gt.npy (camera-to-surface distances)");

  // Bins [t_lo, t_hi) hold the light of the shown channels (all bins without `crop`).
  const double w = vol.bin_width_m;
  std::size_t t_lo = s_.crop ? vol.T : 0, t_hi = s_.crop ? 0 : vol.T;
  if (s_.crop)
    for (int c : panels_)
      for (std::size_t i = 0; i < vol.H * vol.W; ++i) {
        const float* h = &vol.data[(static_cast<std::size_t>(c) * vol.H * vol.W + i) * vol.T];
        for (std::size_t t = 0; t < vol.T; ++t)
          if (h[t] != 0) {
            t_lo = std::min(t_lo, t);
            t_hi = std::max(t_hi, t + 1);
          }
      }
  if (t_hi <= t_lo) t_lo = 0, t_hi = vol.T;  // no light at all: show the whole (dark) axis
  double d_min = 0, d_max = 0;
  if (s_.unwarp) {
    bool any = false;
    for (float d : vol.distance_gt)
      if (d > 0) {
        d_min = any ? std::min<double>(d_min, d) : d;
        d_max = any ? std::max<double>(d_max, d) : d;
        any = true;
      }
  }
  // Unwarped path length L - d(pixel) covers [L(t_lo) - d_max, L(t_hi) - d_min).
  L_start_ = vol.start_m + static_cast<double>(t_lo) * w - d_max;
  const double span = static_cast<double>(t_hi - t_lo) * w;
  const double frame_len = s_.bins_per_frame * w;
  frames_ = std::max(1, static_cast<int>(std::ceil((span + d_max - d_min) / frame_len - 1e-9)));

  // One exposure for the whole video, from the first (total) panel's frame values.
  std::vector<float> vals;
  vals.reserve(static_cast<std::size_t>(frames_) * vol.H * vol.W);
  for (int i = 0; i < frames_; ++i)
    for (std::size_t y = 0; y < vol.H; ++y)
      for (std::size_t x = 0; x < vol.W; ++x)
        vals.push_back(value(0, y, x, L_start_ + i * frame_len, L_start_ + (i + 1) * frame_len));
  exposure_ = percentile_of_positive(std::move(vals), s_.exposure_percentile);
}

double VideoRenderer::frame_time_s(int i) const {
  return (L_start_ + i * s_.bins_per_frame * vol_.bin_width_m) / kSpeedOfLight;
}

float VideoRenderer::value(int panel, std::size_t y, std::size_t x, double L0, double L1) const {
  const double d = s_.unwarp ? vol_.distance_gt[y * vol_.W + x] : 0.0;
  if (s_.unwarp && !(d > 0)) return 0;  // no surface to unwarp against
  const float* h = vol_.pixel(static_cast<std::size_t>(panels_[static_cast<std::size_t>(panel)]), y, x);
  return static_cast<float>(integrate(h, vol_.T, vol_.start_m, vol_.bin_width_m, L0 + d, L1 + d));
}

Rgb8Image VideoRenderer::frame(int i) const {
  const int pw = static_cast<int>(vol_.W) * s_.scale, ph = static_cast<int>(vol_.H) * s_.scale;
  const int P = static_cast<int>(panels_.size());
  Rgb8Image img;
  img.width = P * pw + (P - 1) * kGap;
  img.height = kLabelBar + ph + kTimeBar;
  img.width += img.width % 2;  // H.264 in yuv420p needs even sizes
  img.height += img.height % 2;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 0);
  const double frame_len = s_.bins_per_frame * vol_.bin_width_m;
  const double L0 = L_start_ + i * frame_len, L1 = L0 + frame_len;
  for (int p = 0; p < P; ++p) {
    const int x0 = p * (pw + kGap);
    for (std::size_t y = 0; y < vol_.H; ++y)
      for (std::size_t x = 0; x < vol_.W; ++x) {
        std::uint8_t c[3];
        colormap(s_.colormap, tone(value(p, y, x, L0, L1), exposure_, s_.gamma), c);
        for (int dy = 0; dy < s_.scale; ++dy)
          for (int dx = 0; dx < s_.scale; ++dx) {
            const std::size_t o =
                (static_cast<std::size_t>(kLabelBar + static_cast<int>(y) * s_.scale + dy) * img.width + x0 +
                 static_cast<int>(x) * s_.scale + dx) *
                3;
            img.rgb[o] = c[0];
            img.rgb[o + 1] = c[1];
            img.rgb[o + 2] = c[2];
          }
      }
    draw_text(img, x0 + 2, 2, names_[static_cast<std::size_t>(p)]);
  }
  const double span_s = frames_ * frame_len / kSpeedOfLight;
  draw_text(img, 2, kLabelBar + ph + 3, time_label(frame_time_s(i), span_s, s_.unwarp));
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
      write_png((fs::path(png_dir) / name).string(), img);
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

void write_streak(const TransientVolume& vol, const StreakSettings& s, const std::string& out) {
  s.validate();
  const int y = s.row < 0 ? static_cast<int>(vol.H / 2) : s.row;
  if (y >= static_cast<int>(vol.H))
    throw std::invalid_argument(vol.dir + ": row " + std::to_string(y) + " outside the image (height " +
                                std::to_string(vol.H) + ")");
  VideoSettings vs;
  vs.channels = {s.channel};
  vs.unwarp = s.unwarp;
  vs.exposure_percentile = s.exposure_percentile;
  vs.gamma = s.gamma;
  vs.crop = s.crop;
  vs.scale = 1;
  const VideoRenderer r(vol, vs);  // resolves the channel and the (unwarped) time axis
  const int W = static_cast<int>(vol.W), T = r.frames();
  std::vector<float> xt(static_cast<std::size_t>(W) * T);
  const double w = vol.bin_width_m;
  for (int t = 0; t < T; ++t)
    for (int x = 0; x < W; ++x) {
      const double L0 = r.frame_time_s(t) * kSpeedOfLight;
      xt[static_cast<std::size_t>(t) * W + x] =
          r.value_at(static_cast<std::size_t>(y), static_cast<std::size_t>(x), L0, L0 + w);
    }
  if (fs::path(out).extension() == ".exr") {
    io::write_exr(out, W, T, {"Y"}, xt);
    return;
  }
  const double exposure = percentile_of_positive(xt, s.exposure_percentile);
  Rgb8Image img;
  img.width = W;
  img.height = T;
  img.rgb.resize(xt.size() * 3);
  for (std::size_t i = 0; i < xt.size(); ++i) colormap(s.colormap, tone(xt[i], exposure, s.gamma), &img.rgb[i * 3]);
  write_png(out, img);
}

}  // namespace tof::video
