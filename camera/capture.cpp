#include "camera/capture.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "camera/measurement.h"
#include "camera/memory.h"
#include "tof/check.h"
#include "tof/conventions.h"
#include "tof/solvers/four_bucket.h"
#include "tof/solvers/unwrap.h"

namespace tof::camera {
namespace {

// Throws naming the array and the first bad element when `v` holds a NaN or an infinity: a
// value overflowed (an absurd intensity, frequency or noise level) and nothing is written.
template <class T>
void require_finite(const std::vector<T>& v, const char* name) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    bool ok;
    if constexpr (std::is_same_v<T, std::complex<float>>)
      ok = std::isfinite(v[i].real()) && std::isfinite(v[i].imag());
    else
      ok = std::isfinite(v[i]);
    if (!ok)
      throw std::runtime_error(std::string(name) + ": element " + std::to_string(i) + " of " +
                               std::to_string(v.size()) +
                               " is not finite (a value in the scene or rig is too large to compute with); "
                               "nothing was written");
  }
}

// Light beyond the histogram axis is counted, not stored: a warning when it is not negligible.
void warn_lost_light(const render::RenderResult& res, std::vector<std::string>& warnings) {
  if (res.transient.empty() || res.steady.empty()) return;
  const std::size_t npix = static_cast<std::size_t>(res.width) * res.height;
  double total = 0;
  for (std::size_t p = 0; p < npix; ++p) total += res.steady[p];
  const double lost = total > 0 ? res.stats.transient_out_of_range_weight / total : 0;
  if (lost > 1e-3) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%.3g %% of the light lies outside the transient axis [%.4g, %.4g) m of path length "
                  "(set --t-start / --bin-width / --bins)",
                  100 * lost, res.axis.start_m, res.axis.start_m + res.axis.bins * res.axis.bin_width_m);
    warnings.push_back(buf);
  }
}

Saturation saturation_of(const CameraFrames& frames, std::size_t npix, std::vector<std::string>& warnings) {
  Saturation s;
  if (!frames.has_sensor) return s;
  s.mask.assign(npix, 0);
  for (std::size_t i = 0; i < frames.flags.size(); ++i)
    if (frames.flags[i]) ++s.samples, s.mask[i % npix] |= frames.flags[i];
  s.pixels =
      static_cast<std::size_t>(std::count_if(s.mask.begin(), s.mask.end(), [](std::uint8_t v) { return v != 0; }));
  s.pixel_fraction = npix ? static_cast<double>(s.pixels) / npix : 0.0;
  s.sample_fraction = frames.flags.empty() ? 0.0 : static_cast<double>(s.samples) / frames.flags.size();
  if (s.pixel_fraction > kSaturationWarnFraction) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%.3g %% of the pixels have a saturated or clipped sample (saturation_mask.npy); their ranges "
                  "are not to be trusted: lower the exposure or emitter power, or use auto_exposure",
                  100 * s.pixel_fraction);
    warnings.push_back(buf);
  }
  return s;
}

// The render description the measurement builder reads (the same fields as meta.json).
nlohmann::json description(const Rig& rig, const render::RenderResult& res, const CameraFrames& frames) {
  return {{"width", res.width},
          {"height", res.height},
          {"frequencies_hz", res.frequencies_hz},
          {"rig_frequencies_hz", rig.frequencies_hz},
          {"phase_offsets_rad", frames.offsets},
          {"sensor", frames.meta}};
}

Unwrapped unwrap(const Rig& rig, const Estimates& est, std::size_t npix, int threads) {
  Unwrapped out;
  solvers::UnwrapSettings us;
  us.threads = threads;
  try {
    solvers::UnwrapFrame u = solvers::unwrap_frame(rig.frequencies_hz, est.phase, est.amplitude, npix, us);
    out.status.resize(npix);
    for (std::size_t i = 0; i < npix; ++i) out.status[i] = static_cast<std::uint8_t>(u.status[i]);
    out.range_m = std::move(u.range_m);
    out.confidence = std::move(u.confidence);
    out.unambiguous_range_m = u.unambiguous_range_m;
  } catch (const std::invalid_argument& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace

Viewpoint resolve_viewpoint(const scene::Scene& scene, const Rig& rig, const std::optional<CameraSpec>& camera_override,
                            const std::string& override_origin, const std::string& override_pointer) {
  Viewpoint v;
  if (camera_override) {
    v.camera = make_camera(*camera_override, override_origin, override_pointer);
    v.camera_source = override_origin;
  } else if (scene.camera) {
    v.camera = *scene.camera;
    v.camera_source = "scene " + scene.camera->loc.pointer;
  } else if (rig.camera) {
    v.camera = make_camera(*rig.camera, rig.file.empty() ? "rig" : rig.file);
    v.camera_source = "rig " + rig.file;
  } else {
    throw std::runtime_error(scene.file +
                             ": the default scene has no perspective camera node; give one in the rig "
                             "(/camera) or with --camera-position/--camera-target");
  }
  // The rig's lens (or the command line's --yfov, which sets it); named when it changed the camera.
  if (rig.yfov_deg && std::abs(v.camera.yfov - *rig.yfov_deg * kPi / 180.0) > 1e-12 * v.camera.yfov) {
    v.camera.yfov = *rig.yfov_deg * kPi / 180.0;
    v.camera_source += " with the field of view of rig " + (rig.file.empty() ? std::string("(built in)") : rig.file);
  }
  if (scene.emitter) {
    v.emitter = *scene.emitter;
    v.emitter_source = "scene " + scene.emitter->loc.pointer;
  } else {
    v.emitter = render::make_camera_emitter(v.camera, rig.emitter);
    v.emitter_source = "camera + baseline";
  }
  return v;
}

render::RenderSettings capture_settings(const Rig& rig, const CaptureOptions& o) {
  validate(rig);
  // The options' histogram replaces the rig's; a sensor that needs one keeps it enabled.
  render::RenderSettings rs = settings_for_rig(rig);
  rs.seed = o.seed;
  rs.threads = o.threads;
  const bool sensor_transient = rs.transient.enabled;
  rs.transient = o.transient;
  rs.transient.enabled = rs.transient.enabled || sensor_transient || o.noise_target.has_value();
  if (o.noise_target) o.noise_target->validate();
  check_memory(rig, rs);
  render::validate(rs);
  return rs;
}

Estimates n_bucket_estimates(const CameraFrames& fr, const std::vector<double>& freqs, std::size_t npix) {
  Estimates e;
  if (fr.lockin.empty()) return e;
  const std::size_t F = freqs.size(), Q = fr.offsets.empty() ? 0 : fr.offsets[0].size();
  e.amplitude.resize(F * npix);
  e.phase.resize(F * npix);
  e.range.resize(F * npix);
  std::vector<double> samples(Q);
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t i = 0; i < npix; ++i) {
      for (std::size_t q = 0; q < Q; ++q) samples[q] = fr.lockin[(f * Q + q) * npix + i];
      const auto r = solvers::n_bucket(samples, fr.offsets[f], freqs[f]);
      e.amplitude[f * npix + i] = static_cast<float>(r.amplitude);
      e.phase[f * npix + i] = static_cast<float>(r.phase);
      e.range[f * npix + i] = static_cast<float>(r.range);
    }
  }
  return e;
}

Capture capture(const scene::Scene& scene, const Rig& rig, const CaptureOptions& o,
                const render::ProgressFn& progress) {
  Capture c;
  c.settings = capture_settings(rig, o);
  c.view = resolve_viewpoint(scene, rig, o.camera_override, o.camera_override_origin, o.camera_override_pointer);
  if (o.noise_target) {
    render::NoiseTargetReport rep;
    c.render = render::render_to_noise_target(scene, c.view.camera, c.view.emitter, c.settings, *o.noise_target, rep,
                                              progress, o.on_noise_pass);
    c.settings.spp = rep.spp;  // what the histogram holds
    c.noise_report = rep;
  } else {
    c.render = render::render(scene, c.view.camera, c.view.emitter, c.settings, progress);
  }
  const render::RenderResult& res = c.render;
  const std::size_t npix = static_cast<std::size_t>(res.width) * res.height;
  c.warnings = res.warnings;
  if (c.noise_report && !c.noise_report->reached)
    c.warnings.push_back(render::noise_target_summary(*o.noise_target, *c.noise_report));
  warn_lost_light(res, c.warnings);

  // The camera sees the total channel. Noise draws use their own seed stream (docs/sensor.md).
  c.frames = make_camera_frames(rig, res, noise_seed(o.seed));
  c.estimates = n_bucket_estimates(c.frames, rig.frequencies_hz, npix);
  require_finite(res.phasors, "phasors.npy");
  require_finite(res.steady, "steady.npy");
  require_finite(res.transient.values, "transient.npy");
  require_finite(c.frames.frames, "frames.npy");
  require_finite(c.frames.noisy_e, "frames_electrons.npy");
  require_finite(c.estimates.amplitude, "amplitude_est.npy");
  c.saturation = saturation_of(c.frames, npix, c.warnings);

  RenderArrays ra;
  ra.phasors = &res.phasors;
  const bool has_estimates = !c.frames.lockin.empty();
  if (c.frames.has_sensor) ra.electrons = &c.frames.noisy_e;
  if (has_estimates) {
    ra.amplitude_est = &c.estimates.amplitude;
    ra.phase_est = &c.estimates.phase;
  }
  ra.range_gt = &res.gt.range;
  if (c.frames.has_sensor) ra.saturation_mask = &c.saturation.mask;
  c.measurement = measurement_from_render(description(rig, res, c.frames), o.measurement_source, ra);
  // The measurement covers the rendered frame (the builder's contract with the solvers).
  TOF_CHECK_EQ(c.measurement.H, c.settings.height);
  TOF_CHECK_EQ(c.measurement.W, c.settings.width);
  TOF_CHECK_EQ(
      c.measurement.kind == MeasurementKind::Phasor ? c.measurement.phasors.size() : c.measurement.samples.size(),
      npix * static_cast<std::size_t>(c.measurement.S));

  if (has_estimates && rig.frequencies_hz.size() >= 2) c.unwrapped = unwrap(rig, c.estimates, npix, o.threads);
  return c;
}

}  // namespace tof::camera
