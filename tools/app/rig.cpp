#include "tools/app/rig.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "sim/render/settings_json.h"
#include "sim/sensor/sensor_json.h"
#include "tools/app/camera_frames.h"
#include "tof/json_fields.h"

namespace tof::app {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string where(const Rig& rig, const std::string& pointer) {
  return (rig.file.empty() ? std::string("rig") : rig.file) + ": " + pointer + ": ";
}

}  // namespace

glm::dvec3 vec3_field(json::Fields& f, const std::string& key, glm::dvec3 def) {
  std::vector<double> v;
  if (!f.get(key, v)) return def;
  if (v.size() != 3) f.fail(key, "expected an array of 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

scene::Camera make_camera(const CameraSpec& spec, const std::string& origin, const std::string& pointer) {
  const glm::dvec3 forward = spec.target - spec.position;
  if (glm::length(forward) <= 0 || glm::length(glm::cross(forward, spec.up)) <= 1e-12 * glm::length(forward))
    throw std::invalid_argument(origin + ": camera target must differ from position and not lie along up");
  scene::Camera cam;
  // lookAt gives world->camera (camera looks along -Z); its inverse is camera_to_world.
  cam.camera_to_world = glm::inverse(glm::lookAt(spec.position, spec.target, spec.up));
  cam.yfov = spec.yfov_deg * kDeg;
  cam.aspect_ratio = 0;
  cam.loc = {origin, pointer};
  return cam;
}

void validate(const Rig& rig) {
  auto bad = [&](const std::string& ptr, const std::string& msg) {
    throw std::invalid_argument(where(rig, ptr) + msg);
  };
  if (rig.width <= 0 || rig.width > 16384) bad("/width", "expected an integer in [1, 16384]");
  if (rig.height <= 0 || rig.height > 16384) bad("/height", "expected an integer in [1, 16384]");
  const bool lockin = !rig.sensor || rig.sensor->mode == sensor::SensorMode::LockIn;
  if (lockin && rig.frequencies_hz.empty())
    bad("/frequencies_hz", "expected at least one modulation frequency for a lock-in rig, got an empty list");
  for (std::size_t i = 0; i < rig.frequencies_hz.size(); ++i)
    if (!(rig.frequencies_hz[i] > 0) || !(rig.frequencies_hz[i] <= render::kMaxFrequencyHz))
      bad("/frequencies_hz/" + std::to_string(i), "expected a frequency in (0, 1e13] Hz, got " +
                                                      nlohmann::json(rig.frequencies_hz[i]).dump());
  try {
    sensor::validate(rig.lockin, rig.frequencies_hz.size());
  } catch (const std::invalid_argument& e) {
    bad("/", e.what());
  }
  try {
    render::validate(render_settings(rig));
  } catch (const std::invalid_argument& e) {
    bad("/render", e.what());
  }
  const auto& e = rig.emitter;
  if (!(e.intensity_w_sr >= 0 && e.intensity_w_sr <= render::kMaxEmitterIntensityWsr))
    bad("/emitter/intensity_w_sr", "expected a number in [0, 1e12] W/sr");
  if (!(e.cone_half_angle > 0) || e.cone_half_angle > 3.14159265358979323846)
    bad("/emitter/cone_half_angle", "expected an angle in (0, pi] radians");
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(e.baseline_m[i]) <= render::kMaxBaselineM))
      bad("/emitter/baseline_m/" + std::to_string(i),
          "expected an offset in [-1000, 1000] m, got " + nlohmann::json(e.baseline_m[i]).dump());
  if (rig.camera && !(rig.camera->yfov_deg > 0 && rig.camera->yfov_deg < 180))
    bad("/camera/yfov_deg", "expected an angle in (0, 180) degrees");
  check_memory(rig, settings_for_rig(rig));  // the rig's own histogram; run_render_job checks the final one
}

Rig rig_from_json(const nlohmann::json& j, const std::string& file) {
  Rig rig;
  rig.file = file;
  json::Fields f(j, file);
  f.get("name", rig.name);
  f.get("width", rig.width);
  f.get("height", rig.height);
  f.get("frequencies_hz", rig.frequencies_hz);
  f.get("phase_steps", rig.lockin.phase_steps);
  f.get("phase_offsets_rad", rig.lockin.phase_offsets);
  // "render": the render settings that belong to a rig (sampling, bounces, brdf, transient);
  // resolution and frequencies are the sensor's and live at the top level.
  if (const nlohmann::json* r = f.raw("render")) {
    if (r->is_object())
      for (const char* k : {"width", "height", "frequencies_hz", "seed", "threads"})
        if (r->contains(k))
          f.fail("render", std::string("'") + k + "' belongs at the top level of a rig (or on the command line)");
    rig.render = render::settings_from_json(*r, file, "/render");
  }
  if (const nlohmann::json* sj = f.raw("sensor")) rig.sensor = sensor::sensor_rig_from_json(*sj, file, "/sensor");
  if (const nlohmann::json* e = f.raw("emitter")) rig.emitter = render::emitter_settings_from_json(*e, file, "/emitter");
  if (auto c = f.object("camera")) {
    CameraSpec spec;
    spec.position = vec3_field(*c, "position", spec.position);
    spec.target = vec3_field(*c, "target", spec.target);
    spec.up = vec3_field(*c, "up", spec.up);
    c->get("yfov_deg", spec.yfov_deg);
    c->finish();
    rig.camera = spec;
  }
  f.finish();
  validate(rig);
  return rig;
}

Rig load_rig(const std::string& path) {
  return rig_from_json(json::read_file(path), path);
}

nlohmann::json rig_to_json(const Rig& rig) {
  nlohmann::json j;
  j["name"] = rig.name;
  j["width"] = rig.width;
  j["height"] = rig.height;
  j["frequencies_hz"] = rig.frequencies_hz;
  j["phase_steps"] = rig.lockin.phase_steps;
  if (!rig.lockin.phase_offsets.empty()) j["phase_offsets_rad"] = rig.lockin.phase_offsets;
  nlohmann::json r = render::settings_to_json(rig.render);
  for (const char* k : {"width", "height", "frequencies_hz", "seed", "threads"}) r.erase(k);
  j["render"] = r;
  j["emitter"] = render::emitter_settings_to_json(rig.emitter);
  if (rig.sensor) j["sensor"] = sensor::sensor_rig_to_json(*rig.sensor);
  if (rig.camera) {
    const auto& c = *rig.camera;
    j["camera"] = {{"position", {c.position.x, c.position.y, c.position.z}},
                   {"target", {c.target.x, c.target.y, c.target.z}},
                   {"up", {c.up.x, c.up.y, c.up.z}},
                   {"yfov_deg", c.yfov_deg}};
  }
  return j;
}

double memory_limit_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  const double phys = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 4.0 * (1ull << 30);
  return 0.5 * phys;
}

namespace {

std::string bytes_text(double b) {
  char buf[64];
  if (b < 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else std::snprintf(buf, sizeof buf, "%.3g GiB", b / (1024.0 * 1024 * 1024));
  return buf;
}

}  // namespace

std::string MemoryEstimate::summary() const {
  return "memory: about " + bytes_text(total()) + " (render " + bytes_text(render_bytes) + ", sensor " +
         bytes_text(sensor_bytes) + ", output buffers " + bytes_text(output_bytes) + "), limit " + bytes_text(limit_bytes) +
         " (half of physical memory)";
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
  const double transient = 4 * C * npix * T, phasors = 8 * C * F * npix, steady = 4 * C * npix;
  const double gt = npix * (4 * 3 + 4 * 3 + 4 * 3 + 8 * returns + 4 + 4 + 1);  // ranges, normal, colour, returns, ids
  m.render_bytes = transient + phasors + steady + gt;
  const double frames = 4 * S * npix;
  m.sensor_bytes = frames * (rig.sensor ? 3.25 : 1.0) + 12 * static_cast<double>(rig.frequencies_hz.size()) * npix;
  // Writing: an encoded copy of the array being written, at most the largest one (and the crop
  // of the transient), plus the EXR's interleaved copy of the frames.
  m.output_bytes = std::max({transient * (rs.transient.enabled ? 2.0 : 0.0), phasors, frames}) + frames;
  m.limit_bytes = memory_limit_bytes();
  return m;
}

void check_memory(const Rig& rig, const render::RenderSettings& rs) {
  const MemoryEstimate m = estimate_memory(rig, rs);
  if (m.total() <= m.limit_bytes) return;
  throw std::invalid_argument(
      where(rig, "/") + "this render would need about " + bytes_text(m.total()) + " (render " + bytes_text(m.render_bytes) +
      ", sensor " + bytes_text(m.sensor_bytes) + ", output buffers " + bytes_text(m.output_bytes) + "), more than the limit " +
      bytes_text(m.limit_bytes) + " (half of physical memory); reduce --width/--height, --bins (transient: " +
      std::to_string(rs.width) + "x" + std::to_string(rs.height) + " px x " + std::to_string(render::channel_names(rs).size()) +
      " channels x " + std::to_string(rs.transient.enabled ? std::max(rs.transient.bins, 0) : 0) +
      " bins), --frequencies or --phase-steps");
}

render::RenderSettings render_settings(const Rig& rig) {
  render::RenderSettings s = rig.render;
  s.width = rig.width;
  s.height = rig.height;
  s.frequencies_hz = rig.frequencies_hz;
  return s;
}

}  // namespace tof::app
