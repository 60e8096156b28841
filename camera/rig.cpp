#include "camera/rig.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "camera/memory.h"
#include "sim/render/settings_json.h"
#include "sim/sensor/sensor_json.h"
#include "tof/conventions.h"
#include "tof/json_fields.h"

namespace tof::camera {
namespace {

constexpr double kDeg = kPi / 180.0;

// The render keys that belong to the camera or the capture, not to a rig's "render" object.
constexpr const char* kNotRigRenderKeys[] = {"width", "height", "frequencies_hz", "seed", "threads"};

std::string where(const Rig& rig, const std::string& pointer) {
  return (rig.file.empty() ? std::string("rig") : rig.file) + ": " + pointer + ": ";
}

// The render fields a rig sets (RigRender), one list for both directions: RigRender <->
// render::RenderSettings, whose fields of the same names they are.
template <class From, class To>
void copy_rig_render_fields(const From& a, To& b) {
  b.spp = a.spp;
  b.max_bounces = a.max_bounces;
  b.rr_start = a.rr_start;
  b.steady = a.steady;
  b.transient = a.transient;
  b.tile_size = a.tile_size;
  b.brdf = a.brdf;
  b.max_returns = a.max_returns;
  b.return_depth = a.return_depth;
  b.path_classes = a.path_classes;
  b.bounce_classes = a.bounce_classes;
  b.rough_transmission = a.rough_transmission;
  b.sampler = a.sampler;
}

RigRender rig_render(const render::RenderSettings& s) {
  RigRender r;
  copy_rig_render_fields(s, r);
  return r;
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
      bad("/frequencies_hz/" + std::to_string(i),
          "expected a frequency in (0, 1e13] Hz, got " + nlohmann::json(rig.frequencies_hz[i]).dump());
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
  if (!(e.cone_half_angle > 0) || e.cone_half_angle > kPi)
    bad("/emitter/cone_half_angle", "expected an angle in (0, pi] radians");
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(e.baseline_m[i]) <= render::kMaxBaselineM))
      bad("/emitter/baseline_m/" + std::to_string(i),
          "expected an offset in [-1000, 1000] m, got " + nlohmann::json(e.baseline_m[i]).dump());
  if (rig.camera && !(rig.camera->yfov_deg > 0 && rig.camera->yfov_deg < 180))
    bad("/camera/yfov_deg", "expected an angle in (0, 180) degrees");
  if (rig.yfov_deg && !(*rig.yfov_deg > 0 && *rig.yfov_deg < 180))
    bad("/yfov_deg", "expected an angle in (0, 180) degrees, got " + nlohmann::json(*rig.yfov_deg).dump());
  check_memory(rig, settings_for_rig(rig));  // the rig's own histogram; capture_settings checks the final one
}

Rig rig_from_json(const nlohmann::json& j, const std::string& file) {
  Rig rig;
  rig.file = file;
  json::Fields f(j, file);
  f.get("name", rig.name);
  f.get("width", rig.width);
  f.get("height", rig.height);
  double yfov = 0;
  if (f.get("yfov_deg", yfov)) rig.yfov_deg = yfov;
  f.get("frequencies_hz", rig.frequencies_hz);
  f.get("phase_steps", rig.lockin.phase_steps);
  f.get("phase_offsets_rad", rig.lockin.phase_offsets);
  // "render": the render settings that belong to a rig (sampling, bounces, brdf, transient);
  // resolution and frequencies are the sensor's and live at the top level.
  if (const nlohmann::json* r = f.raw("render")) {
    if (r->is_object())
      for (const char* k : kNotRigRenderKeys)
        if (r->contains(k))
          f.fail("render", std::string("'") + k + "' belongs at the top level of a rig (or on the command line)");
    rig.render = rig_render(render::settings_from_json(*r, file, "/render"));
  }
  if (const nlohmann::json* sj = f.raw("sensor")) rig.sensor = sensor::sensor_rig_from_json(*sj, file, "/sensor");
  if (const nlohmann::json* e = f.raw("emitter"))
    rig.emitter = render::emitter_settings_from_json(*e, file, "/emitter");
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

Rig load_rig(const std::string& path) { return rig_from_json(json::read_file(path), path); }

nlohmann::json rig_to_json(const Rig& rig) {
  nlohmann::json j;
  j["name"] = rig.name;
  j["width"] = rig.width;
  j["height"] = rig.height;
  if (rig.yfov_deg) j["yfov_deg"] = *rig.yfov_deg;
  j["frequencies_hz"] = rig.frequencies_hz;
  j["phase_steps"] = rig.lockin.phase_steps;
  if (!rig.lockin.phase_offsets.empty()) j["phase_offsets_rad"] = rig.lockin.phase_offsets;
  nlohmann::json r = render::settings_to_json(render_settings(rig));
  for (const char* k : kNotRigRenderKeys) r.erase(k);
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

render::RenderSettings render_settings(const Rig& rig) {
  render::RenderSettings s;
  s.width = rig.width;
  s.height = rig.height;
  s.frequencies_hz = rig.frequencies_hz;
  copy_rig_render_fields(rig.render, s);
  return s;
}

render::RenderSettings settings_for_rig(const Rig& rig) {
  render::RenderSettings s = render_settings(rig);
  if (rig.sensor) {
    // Render the union of the rig's frequencies and the harmonics its code needs.
    for (double f : sensor::required_frequencies(*rig.sensor, rig.frequencies_hz))
      if (std::find(s.frequencies_hz.begin(), s.frequencies_hz.end(), f) == s.frequencies_hz.end())
        s.frequencies_hz.push_back(f);
    if (sensor::needs_transient(*rig.sensor)) s.transient.enabled = true;
  }
  return s;
}

}  // namespace tof::camera
