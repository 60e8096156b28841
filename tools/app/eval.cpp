#include "tools/app/eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tof/conventions.h"
#include "tof/json_fields.h"
#include "tof/solvers/four_bucket.h"
#include "tools/io/atomic_file.h"
#include "tools/io/npy.h"

namespace tof::app {
namespace fs = std::filesystem;

ErrorStats error_stats(const std::vector<float>& est, const std::vector<float>& gt, const std::vector<bool>& valid,
                       double unambiguous) {
  std::vector<double> err;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    if (!valid[i]) continue;
    double e = static_cast<double>(est[i]) - gt[i];
    if (unambiguous > 0) e -= unambiguous * std::floor(e / unambiguous + 0.5);  // to [-U/2, U/2)
    err.push_back(e);
  }
  ErrorStats s;
  s.pixels = err.size();
  if (err.empty()) return s;
  double sum = 0, sq = 0;
  for (double e : err) {
    sum += e;
    sq += e * e;
  }
  s.mean = sum / err.size();
  s.rmse = std::sqrt(sq / err.size());
  std::vector<double> a(err.size());
  std::transform(err.begin(), err.end(), a.begin(), [](double e) { return std::abs(e); });
  std::sort(a.begin(), a.end());
  auto quantile = [&](double q) {
    return a[std::min(a.size() - 1, static_cast<std::size_t>(q * (a.size() - 1) + 0.5))];
  };
  s.median_abs = quantile(0.5);
  s.p95_abs = quantile(0.95);
  s.max_abs = a.back();
  return s;
}

FirstReturnScore score_first_return(const std::vector<float>& ranges, const std::vector<std::uint8_t>& k, std::size_t K,
                                    const std::vector<float>& range_gt) {
  FirstReturnScore s;
  const std::size_t P = range_gt.size();
  if (k.size() != P || ranges.size() != P * K || K == 0) {
    s.why_none = "the estimate's size does not match range_gt";
    return s;
  }
  std::vector<float> est, gt;
  for (std::size_t p = 0; p < P; ++p) {
    if (range_gt[p] > 0) ++s.surface_pixels;
    if (!first_return_scored(range_gt[p], k[p])) continue;
    est.push_back(ranges[p * K]);
    gt.push_back(range_gt[p]);
  }
  s.stats = error_stats(est, gt, std::vector<bool>(gt.size(), true), 0);
  if (s.stats.pixels == 0)
    s.why_none = s.surface_pixels == 0 ? "range_gt has no pixel with a surface (range_gt > 0)"
                                       : "none of the " + std::to_string(s.surface_pixels) +
                                             " pixels with a surface has a return (k >= 1); see the status counts";
  return s;
}

EvalReport evaluate_range(const std::string& dir) {
  const std::string meta_path = (fs::path(dir) / "meta.json").string();
  if (!fs::exists(meta_path))
    throw std::runtime_error(meta_path + ": missing (is " + dir + " a finished `tof render` folder?)");
  const nlohmann::json meta = json::read_file(meta_path);
  json::Fields m(meta, meta_path);
  EvalReport r;
  r.dir = dir;
  std::vector<double> rendered, freqs;
  m.require("width", r.width);
  m.require("height", r.height);
  m.require("frequencies_hz", rendered);
  freqs = rendered;
  m.get("rig_frequencies_hz", freqs);  // range_est.npy is per rig frequency
  const std::size_t npix = static_cast<std::size_t>(r.width) * r.height, F = freqs.size();
  if (!fs::exists(fs::path(dir) / "range_est.npy"))
    throw std::runtime_error((fs::path(dir) / "range_est.npy").string() +
                             ": missing (coded and impulse rigs have no four-bucket range to evaluate)");

  auto load = [&](const char* name, std::size_t count) {
    const std::string p = (fs::path(dir) / name).string();
    io::NpyArray a = io::read_npy(p);
    if (a.count() != count)
      throw std::runtime_error(p + ": expected " + std::to_string(count) + " elements, got " +
                               std::to_string(a.count()));
    return a;
  };
  const auto range_est = load("range_est.npy", F * npix).as<float>();
  const auto range_gt = load("range_gt.npy", npix).as<float>();
  std::vector<std::string> channels;
  m.require("channels", channels);
  const auto direct_it = std::find(channels.begin(), channels.end(), "direct");
  if (direct_it == channels.end()) m.fail("channels", "expected a \"direct\" channel");
  const std::size_t direct_channel = direct_it - channels.begin();
  const std::size_t FR = rendered.size();
  const auto phasors = load("phasors.npy", channels.size() * FR * npix).as<std::complex<float>>();

  std::vector<bool> valid(npix);
  for (std::size_t i = 0; i < npix; ++i) valid[i] = range_gt[i] > 0;
  r.gt_pixels = std::count(valid.begin(), valid.end(), true);
  for (std::size_t f = 0; f < F; ++f) {
    FrequencyEval fe;
    fe.frequency_hz = freqs[f];
    fe.unambiguous_m = unambiguous_range(freqs[f]);
    const std::vector<float> est(range_est.begin() + f * npix, range_est.begin() + (f + 1) * npix);
    fe.camera = error_stats(est, range_gt, valid, fe.unambiguous_m);
    std::vector<float> direct(npix);
    const std::size_t fi = std::find(rendered.begin(), rendered.end(), freqs[f]) - rendered.begin();
    if (fi == FR) m.fail("rig_frequencies_hz", f, "not among the rendered frequencies_hz");
    const std::size_t base = (direct_channel * FR + fi) * npix;
    for (std::size_t i = 0; i < npix; ++i) {
      const std::complex<double> h(phasors[base + i].real(), phasors[base + i].imag());
      direct[i] = static_cast<float>(solvers::phase_to_range(solvers::phasor_phase(h), freqs[f]));
    }
    fe.direct = error_stats(direct, range_gt, valid, fe.unambiguous_m);
    r.frequencies.push_back(fe);
  }
  return r;
}

std::string format_table(const EvalReport& r) {
  std::string s = fmt::format("range error against ground truth: {} ({}x{}, {} pixels with a surface)\n", r.dir,
                              r.width, r.height, r.gt_pixels);
  s += fmt::format("{:>9} {:>9} {:<22} {:>10} {:>10} {:>10} {:>10}\n", "f [MHz]", "c/2f [m]", "estimate", "mean [mm]",
                   "RMSE [mm]", "med|e| mm", "p95|e| mm");
  for (const auto& f : r.frequencies) {
    auto row = [&](const char* name, const ErrorStats& e) {
      if (e.pixels == 0) {  // n/a, never a 0.000 that reads as a perfect score
        s += fmt::format("{:>9.3f} {:>9.3f} {:<22} {:>10} {:>10} {:>10} {:>10}\n", f.frequency_hz * 1e-6,
                         f.unambiguous_m, name, "n/a", "n/a", "n/a", "n/a");
        return;
      }
      s += fmt::format("{:>9.3f} {:>9.3f} {:<22} {:>10.3f} {:>10.3f} {:>10.3f} {:>10.3f}\n", f.frequency_hz * 1e-6,
                       f.unambiguous_m, name, e.mean * 1e3, e.rmse * 1e3, e.median_abs * 1e3, e.p95_abs * 1e3);
    };
    row("4-bucket (camera)", f.camera);
    row("4-bucket (direct only)", f.direct);
  }
  s += "camera: frames of the total light (multipath included); direct only: the same estimator on the direct "
       "channel.\n";
  if (r.gt_pixels == 0) s += "no pixel scored: range_gt has no pixel with a surface (range_gt > 0)\n";
  return s;
}

void write_eval(const EvalReport& r) {
  nlohmann::json j;
  j["dir"] = r.dir;
  j["gt_pixels"] = r.gt_pixels;
  if (r.gt_pixels == 0) j["why_no_pixels"] = "range_gt has no pixel with a surface (range_gt > 0)";
  std::string csv = "frequency_hz,unambiguous_m,estimate,pixels,mean_m,rmse_m,median_abs_m,p95_abs_m,max_abs_m\n";
  for (const auto& f : r.frequencies) {
    for (auto [name, e] : {std::pair{"camera", f.camera}, std::pair{"direct", f.direct}}) {
      const auto val = [&](double v) { return e.pixels > 0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
      j["rows"].push_back({{"frequency_hz", f.frequency_hz},
                           {"unambiguous_m", f.unambiguous_m},
                           {"estimate", name},
                           {"pixels", e.pixels},
                           {"mean_m", val(e.mean)},
                           {"rmse_m", val(e.rmse)},
                           {"median_abs_m", val(e.median_abs)},
                           {"p95_abs_m", val(e.p95_abs)},
                           {"max_abs_m", val(e.max_abs)}});
      csv += fmt::format("{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", f.frequency_hz, f.unambiguous_m, name,
                         e.pixels, e.mean, e.rmse, e.median_abs, e.p95_abs, e.max_abs);
    }
  }
  io::write_file_atomic((fs::path(r.dir) / "eval.json").string(), j.dump(2) + "\n");
  io::write_file_atomic((fs::path(r.dir) / "eval.csv").string(), csv);
}

}  // namespace tof::app
