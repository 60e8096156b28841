#include "camera/memory.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace tof::camera {
namespace {

std::string bytes_text(double b) {
  char buf[64];
  if (b < 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else
    std::snprintf(buf, sizeof buf, "%.3g GiB", b / (1024.0 * 1024 * 1024));
  return buf;
}

}  // namespace

double memory_limit_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  const double phys =
      pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 4.0 * (1ull << 30);
  return 0.5 * phys;
}

std::string MemoryEstimate::summary() const {
  return "memory: about " + bytes_text(total()) + " (render " + bytes_text(render_bytes) + ", sensor " +
         bytes_text(sensor_bytes) + ", output buffers " + bytes_text(output_bytes) + "), limit " +
         bytes_text(limit_bytes) + " (half of physical memory)";
}

MemoryEstimate estimate_memory(const Rig& rig, const render::RenderSettings& rs) {
  // In double: the point is to refuse sizes whose product would overflow size_t.
  const double npix = static_cast<double>(rs.width) * rs.height;
  const double C = static_cast<double>(render::channel_names(rs).size());
  const double F = static_cast<double>(rs.frequencies_hz.size());  // rig frequencies and the code's harmonics
  double S = static_cast<double>(rig.frequencies_hz.size()) * rig.lockin.phase_steps;  // samples per pixel
  if (rig.sensor && rig.sensor->mode == sensor::SensorMode::Coded) S = rig.sensor->samples;
  if (rig.sensor && rig.sensor->mode == sensor::SensorMode::Impulse)
    S = rig.sensor->impulse.bins > 0 ? rig.sensor->impulse.bins : render::kMaxDefaultBins;
  const double T = rs.transient.enabled ? (rs.transient.bins > 0 ? rs.transient.bins : render::kMaxDefaultBins) : 0;
  const double returns = std::max(rs.max_returns, 0);
  MemoryEstimate m;
  // The histogram is sparse (tof/sparse_transient.h): at most one entry per bin a pixel's
  // samples touch (spp x max_bounces contributions), 4 + 4 C bytes each, held twice while the
  // tiles are gathered, plus a dense scratch row per bin in each thread's tile accumulator.
  const double entries = npix * std::min(T, static_cast<double>(rs.spp) * std::max(rs.max_bounces, 1));
  const double threads = rs.threads > 0 ? rs.threads : std::max(1u, std::thread::hardware_concurrency());
  const double transient = T > 0 ? 2 * entries * (4 + 4 * C) + 8 * npix + threads * T * (8 * C + 1) : 0;
  const double phasors = 8 * C * F * npix, steady = 4 * C * npix;
  const double gt = npix * (4 * 3 + 4 * 3 + 4 * 3 + 8 * returns + 4 + 4 + 1);  // ranges, normal, colour, returns, ids
  m.render_bytes = transient + phasors + steady + gt;
  const double frames = 4 * S * npix;
  m.sensor_bytes = frames * (rig.sensor ? 3.25 : 1.0) + 12 * static_cast<double>(rig.frequencies_hz.size()) * npix;
  // Writing: an encoded copy of the array being written, at most the largest one, plus the EXR's
  // interleaved copy of the frames
  // (the dense transient.npy is streamed from the sparse rows in chunks of 4 MiB).
  m.output_bytes = std::max({phasors, frames}) + frames;
  m.limit_bytes = memory_limit_bytes();
  return m;
}

void check_memory(const Rig& rig, const render::RenderSettings& rs) {
  const MemoryEstimate m = estimate_memory(rig, rs);
  if (m.total() <= m.limit_bytes) return;
  throw std::invalid_argument(
      (rig.file.empty() ? std::string("rig") : rig.file) + ": /: this render would need about " +
      bytes_text(m.total()) + " (render " + bytes_text(m.render_bytes) + ", sensor " + bytes_text(m.sensor_bytes) +
      ", output buffers " + bytes_text(m.output_bytes) + "), more than the limit " + bytes_text(m.limit_bytes) +
      " (half of physical memory); reduce --width/--height, --bins (transient: " + std::to_string(rs.width) + "x" +
      std::to_string(rs.height) + " px x " + std::to_string(render::channel_names(rs).size()) + " channels x " +
      std::to_string(rs.transient.enabled ? std::max(rs.transient.bins, 0) : 0) +
      " bins), --frequencies or --phase-steps");
}

}  // namespace tof::camera
