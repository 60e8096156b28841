#include "tools/video/transient.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "tof/conventions.h"
#include "tof/json_fields.h"
#include "tof/sparse_transient.h"
#include "tools/io/npy.h"

namespace tof::video {
namespace fs = std::filesystem;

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

int TransientVolume::channel_index(const std::string& name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return static_cast<int>(i);
  return -1;
}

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

std::vector<int> resolve_channels(const TransientVolume& vol, std::vector<std::string>& names,
                                  std::vector<std::string>* dark) {
  if (names.empty())
    for (const char* n : {"total", "direct", "inter_reflection", "subsurface", "fluorescence"}) {
      const int c = vol.channel_index(n);
      if (c < 0) continue;
      // A path class without any light (subsurface in a scene without media) is no panel.
      const float* h = vol.pixel(static_cast<std::size_t>(c), 0, 0);
      const bool any = std::any_of(h, h + vol.H * vol.W * vol.T, [](float v) { return v != 0; });
      if (any || std::string(n) == "total")
        names.emplace_back(n);
      else if (dark)
        dark->emplace_back(n);
    }
  std::vector<int> out;
  for (const std::string& n : names) {
    const int c = vol.channel_index(n);
    if (c < 0) {
      std::string list;
      for (const auto& k : vol.channels) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument(vol.dir + ": no channel \"" + n + "\" (the render has: " + list + ")");
    }
    out.push_back(c);
  }
  if (out.empty()) throw std::invalid_argument(vol.dir + ": no channel to show");
  return out;
}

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

double window_value(const TransientVolume& vol, int c, std::size_t y, std::size_t x, double L0, double L1,
                    bool unwarp) {
  const double d = unwarp ? vol.distance_gt[y * vol.W + x] : 0.0;
  if (unwarp && !(d > 0)) return 0;  // no surface to unwarp against
  return integrate(vol.pixel(static_cast<std::size_t>(c), y, x), vol.T, vol.start_m, vol.bin_width_m, L0 + d, L1 + d);
}

double TimeRange::start_m(const TransientVolume&) const { return start; }

double TimeRange::span_m(const TransientVolume&) const { return span; }

namespace {

// The bins [first, end) of a histogram of `lit` flags and first-channel `energy`: from the first
// lit bin to the first bin at which the cumulative energy reaches the fraction (at least one
// bin; fraction 1: the last lit bin). Returns false when nothing is lit.
bool light_window(const std::vector<char>& lit, const std::vector<double>& energy, double energy_fraction,
                  std::size_t& first, std::size_t& end) {
  const std::size_t T = lit.size();
  std::size_t lo = T, hi = 0;
  for (std::size_t t = 0; t < T; ++t)
    if (lit[t]) lo = std::min(lo, t), hi = t + 1;
  if (hi <= lo) return false;
  first = lo;
  end = hi;
  double total = 0;
  for (double e : energy) total += e;
  if (energy_fraction < 1 && total > 0) {
    double sum = 0;
    for (std::size_t t = 0; t < T; ++t) {
      sum += energy[t];
      if (sum >= energy_fraction * total) {
        end = std::clamp(t + 1, lo + 1, hi);
        break;
      }
    }
  }
  return true;
}

}  // namespace

TimeRange choose_time_range(const TransientVolume& vol, const std::vector<int>& channels, std::size_t row0,
                            std::size_t row1, bool crop, double energy_fraction, bool unwarp) {
  if (unwarp && vol.distance_gt.size() != vol.H * vol.W)
    throw std::invalid_argument(vol.dir + ": --unwarp needs distance_gt.npy (camera-to-surface distances)");
  TimeRange r;
  const std::size_t T = vol.T;
  const double w = vol.bin_width_m;
  if (unwarp) {
    bool any = false;
    for (std::size_t y = row0; y < row1; ++y)
      for (std::size_t x = 0; x < vol.W; ++x) {
        const double d = vol.distance_gt[y * vol.W + x];
        if (!(d > 0)) continue;
        r.d_min = any ? std::min(r.d_min, d) : d;
        r.d_max = any ? std::max(r.d_max, d) : d;
        any = true;
      }
  }
  // Per bin of the camera axis (unwarp: of the unwarped axis from U0, wide enough for every
  // pixel's shifted histogram): does any channel hold light, and the first channel's
  // energy (sum over pixels). A shifted bin's weight is split over the two unwarped bins it
  // overlaps, as window_value integrates it.
  // The unwarped grid starts at the earliest unwarped light, so that a range starts exactly there.
  double U0 = vol.start_m - r.d_max;
  if (unwarp) {
    bool found = false;
    for (int c : channels)
      for (std::size_t y = row0; y < row1; ++y)
        for (std::size_t x = 0; x < vol.W; ++x) {
          const double d = vol.distance_gt[y * vol.W + x];
          const float* h = vol.pixel(static_cast<std::size_t>(c), y, x);
          std::size_t t = 0;
          while (t < T && h[t] == 0) ++t;
          if (!(d > 0) || t == T) continue;
          const double u = vol.start_m + static_cast<double>(t) * w - d;
          U0 = found ? std::min(U0, u) : u;
          found = true;
        }
  }
  const std::size_t NU = unwarp ? T + static_cast<std::size_t>(std::ceil((r.d_max - r.d_min) / w)) + 2 : T;
  std::vector<char> lit(T, 0), ulit(unwarp ? NU : 0, 0);
  std::vector<double> energy(T, 0.0), uenergy(unwarp ? NU : 0, 0.0);
  for (std::size_t k = 0; k < channels.size(); ++k)
    for (std::size_t y = row0; y < row1; ++y)
      for (std::size_t x = 0; x < vol.W; ++x) {
        const float* h = vol.pixel(static_cast<std::size_t>(channels[k]), y, x);
        const double d = unwarp ? vol.distance_gt[y * vol.W + x] : 0.0;
        const double shift = (vol.start_m - d - U0) / w;  // unwarped bin position of camera bin 0
        for (std::size_t t = 0; t < T; ++t) {
          if (h[t] == 0) continue;
          lit[t] = 1;
          if (k == 0 && h[t] > 0) energy[t] += h[t];
          if (!unwarp || !(d > 0)) continue;
          const double pos = shift + static_cast<double>(t);
          const auto u = static_cast<std::size_t>(std::max(0.0, std::floor(pos)));
          const double f = pos - std::floor(pos);
          if (u >= NU) continue;
          ulit[u] = 1;
          if (f > 0 && u + 1 < NU) ulit[u + 1] = 1;
          if (k == 0 && h[t] > 0) {
            uenergy[u] += (1 - f) * h[t];
            if (u + 1 < NU) uenergy[u + 1] += f * h[t];
          }
        }
      }
  std::size_t first = 0, end = T;
  r.any_light = light_window(lit, energy, energy_fraction, first, end);
  if (!crop || !r.any_light) first = 0, end = T;
  r.first_bin = first;
  r.end_bin = end;
  double total = 0, kept = 0;
  for (std::size_t t = 0; t < T; ++t) total += energy[t], kept += t >= first && t < end ? energy[t] : 0.0;
  r.start = vol.start_m + static_cast<double>(first) * w;
  r.span = static_cast<double>(end - first) * w;
  if (unwarp) {
    std::size_t ufirst = 0, uend = NU;
    const bool ulight = light_window(ulit, uenergy, energy_fraction, ufirst, uend);
    if (!crop || !ulight) {
      // The whole axis, shifted by every distance: [L(0) - d_max, L(T) - d_min).
      r.start = vol.start_m - r.d_max;
      r.span = static_cast<double>(T) * w + (r.d_max - r.d_min);
      kept = total;
    } else {
      r.start = U0 + static_cast<double>(ufirst) * w;
      r.span = static_cast<double>(uend - ufirst) * w;
      double utotal = 0;
      kept = 0;
      for (std::size_t u = 0; u < NU; ++u) utotal += uenergy[u], kept += u >= ufirst && u < uend ? uenergy[u] : 0.0;
      total = utotal;
    }
  }
  r.energy_kept = total > 0 ? kept / total : 1;
  return r;
}

int decimals_for(double step) {
  if (!(step > 0)) return 3;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)) + 1, 3, 6);
}

std::string time_stamp(double L_m, double step_m, bool unwarped) {
  char buf[96];
  const double t_ns = path_length_to_delay(L_m) * 1e9, step_ns = path_length_to_delay(step_m) * 1e9;
  std::snprintf(buf, sizeof buf, "t = %.*f ns   L = %.*f m", decimals_for(step_ns), t_ns, decimals_for(step_m), L_m);
  return std::string(buf) + (unwarped ? " (unwarped)" : "");
}

std::string duration_label(double seconds) {
  char buf[32];
  const double ps = seconds * 1e12;
  if (std::fabs(ps) < 999.5)
    std::snprintf(buf, sizeof buf, "%.3g ps", ps);
  else
    std::snprintf(buf, sizeof buf, "%.3g ns", ps * 1e-3);
  return buf;
}

}  // namespace tof::video
