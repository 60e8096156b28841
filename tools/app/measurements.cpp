#include "tools/app/measurements.h"

#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "tof/json_fields.h"
#include "tools/io/npy.h"

namespace tof::app {
namespace fs = std::filesystem;

namespace {

void check_frequencies(const std::vector<double>& f, const std::string& file, const std::string& ptr) {
  if (f.empty()) throw json::JsonError(file, ptr, "expected at least one frequency");
  for (std::size_t i = 0; i < f.size(); ++i)
    if (!(f[i] > 0)) throw json::JsonError(file, ptr + "/" + std::to_string(i), "expected a frequency > 0 Hz");
}

PhasorData from_render(const fs::path& dir) {
  const std::string meta_path = (dir / "meta.json").string();
  const nlohmann::json meta = json::read_file(meta_path);
  json::Fields m(meta, meta_path);
  PhasorData d;
  d.source = dir.string() + " (tof render, channel total)";
  m.require("width", d.W);
  m.require("height", d.H);
  m.require("frequencies_hz", d.frequencies_hz);
  check_frequencies(d.frequencies_hz, meta_path, "/frequencies_hz");
  d.F = static_cast<int>(d.frequencies_hz.size());
  const std::string ph = (dir / "phasors.npy").string();
  const io::NpyArray a = io::read_npy(ph);
  const std::size_t npix = static_cast<std::size_t>(d.H) * d.W, F = d.F;
  if (a.shape.size() != 4 || a.shape[1] != F || a.shape[2] != static_cast<std::size_t>(d.H) ||
      a.shape[3] != static_cast<std::size_t>(d.W))
    throw std::runtime_error(ph + ": expected shape (C, " + std::to_string(F) + ", " + std::to_string(d.H) + ", " +
                             std::to_string(d.W) + ") as meta.json says");
  const auto all = a.as<std::complex<float>>();
  d.data.resize(npix * F);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t i = 0; i < npix; ++i) d.data[i * F + f] = all[f * npix + i];  // channel 0 = total
  const fs::path gt = dir / "range_gt.npy";
  if (fs::exists(gt)) {
    auto g = io::read_npy(gt.string()).as<float>();
    if (g.size() != npix) throw std::runtime_error(gt.string() + ": expected " + std::to_string(npix) + " values");
    d.range_gt = std::move(g);
  }
  return d;
}

PhasorData from_measurements(const fs::path& json_path, const fs::path& npy_path) {
  const std::string jp = json_path.string();
  const nlohmann::json j = json::read_file(jp);
  json::Fields f(j, jp);
  std::string kind;
  f.require("kind", kind);
  if (kind != "phasor")
    f.fail("kind", "expected \"phasor\" (kind \"" + kind + "\" is not read by this command yet)");
  PhasorData d;
  d.source = npy_path.string();
  f.require("frequencies_hz", d.frequencies_hz);
  check_frequencies(d.frequencies_hz, jp, "/frequencies_hz");
  std::string convention;
  if (f.get("convention", convention) && convention != "exp(-j 2 pi f 2 r / c)")
    f.fail("convention", "expected \"exp(-j 2 pi f 2 r / c)\" (conjugate your data otherwise)");
  std::string units;
  f.get("units", units);  // free text, recorded only
  f.finish();
  const io::NpyArray a = io::read_npy(npy_path.string());
  if (a.shape.size() != 3 || a.shape[2] != d.frequencies_hz.size())
    throw std::runtime_error(npy_path.string() + ": expected a complex64 array (H, W, F) with F = " +
                             std::to_string(d.frequencies_hz.size()) + " (the length of frequencies_hz)");
  d.H = static_cast<int>(a.shape[0]);
  d.W = static_cast<int>(a.shape[1]);
  d.F = static_cast<int>(a.shape[2]);
  d.data = a.as<std::complex<float>>();
  return d;
}

}  // namespace

PhasorData read_phasor_measurements(const std::string& path) {
  const fs::path p(path);
  if (fs::is_directory(p)) {
    if (fs::exists(p / "measurements.json")) return from_measurements(p / "measurements.json", p / "measurements.npy");
    if (fs::exists(p / "meta.json")) return from_render(p);
    throw std::runtime_error(path + ": neither measurements.json + measurements.npy nor a tof render folder (meta.json)");
  }
  if (p.extension() == ".json") return from_measurements(p, fs::path(p).replace_extension(".npy"));
  if (p.extension() == ".npy") return from_measurements(fs::path(p).replace_extension(".json"), p);
  throw std::runtime_error(path + ": expected a folder, a measurements .json or a .npy file");
}

}  // namespace tof::app
