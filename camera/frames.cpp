#include "camera/frames.h"

#include <stdexcept>

#include "sim/sensor/lockin.h"
#include "sim/sensor/sensor_json.h"
#include "sim/sensor/sensor_rig.h"

namespace tof::camera {

std::uint64_t noise_seed(std::uint64_t render_seed) { return render_seed ^ 0x5E4D5E4D5E4D5E4DULL; }

CameraFrames make_camera_frames(const Rig& rig, const render::RenderResult& res, std::uint64_t noise_seed) {
  CameraFrames out;
  const std::size_t H = res.height, W = res.width, P = H * W;
  const std::size_t Frig = rig.frequencies_hz.size();
  out.offsets = sensor::resolved_offsets(rig.lockin, Frig);
  const std::size_t Q = rig.lockin.phase_steps;

  if (!rig.sensor) {
    // The minimal sensor: rendered frequencies are exactly the rig's (settings_for_rig).
    const sensor::Frames fr = sensor::correlate(res.phasors.data(), res.steady.data(), static_cast<int>(Frig),
                                                res.height, res.width, rig.lockin);
    out.shape = {Frig, Q, H, W};
    out.axes = "F,Q,H,W";
    out.unit = "radiance units (kappa = 1), noise-free";
    out.frames = fr.samples;
    out.lockin = fr.samples;
    out.meta = {{"model", "lock-in, c_q = kappa (D + A cos(theta_q - phi)), kappa = 1, no noise"},
                {"frames_channel", "total"}};
    return out;
  }

  // Auto exposure resolves to a fixed exposure first, so everything below (noise, meta.json
  // electrons_per_radiance, exposure_s) sees the exposure the frames were taken at.
  sensor::SensorRig sr = *rig.sensor;
  const SparseTransient* hist = res.transient.empty() ? nullptr : &res.transient;  // channel 0 = total
  const std::vector<float> clean =
      sensor::clean_samples(sr, rig.frequencies_hz, out.offsets, res.frequencies_hz, res.phasors.data(),
                            res.steady.data(), P, hist, 0, res.axis.start_m, res.axis.bin_width_m);
  const std::size_t S = P > 0 ? clean.size() / P : 0;
  const double gate = sensor::gate_mean(sr, rig.frequencies_hz);
  const double max_exposure = sr.pixel.exposure_s;
  sr.pixel.exposure_s = sensor::auto_exposure_s(sr, clean, S, res.width, res.height, res.emitter.intensity, gate);
  sensor::NoisyFrames nf = sensor::sense(sr, clean, S, res.width, res.height, res.emitter.intensity, gate, noise_seed);
  out.has_sensor = true;
  out.frames = std::move(nf.dn);
  out.clean_e = std::move(nf.clean_e);
  out.noisy_e = std::move(nf.noisy_e);
  out.flags = std::move(nf.flags);
  out.unit = "DN (ADC counts); frames_electrons.npy / frames_clean.npy in electrons";
  switch (sr.mode) {
    case sensor::SensorMode::LockIn:
      out.shape = {Frig, Q, H, W};
      out.axes = "F,Q,H,W";
      out.lockin = out.noisy_e;
      break;
    case sensor::SensorMode::Coded:
      out.shape = {S, H, W};
      out.axes = "N,H,W (sample n at delay n T / N)";
      out.offsets.clear();
      break;
    case sensor::SensorMode::Impulse:
      out.shape = {S, H, W};
      out.axes = "T,H,W (time bins, sensor.sample_delays_s)";
      out.offsets.clear();
      break;
  }
  out.meta =
      sensor::sensor_meta(sr, rig.frequencies_hz, out.offsets, res.axis.start_m, res.axis.bin_width_m, res.axis.bins);
  out.meta["frames_channel"] = "total";
  out.meta["exposure_s"] = sr.pixel.exposure_s;
  out.meta["exposure"] = sr.pixel.auto_exposure ? nlohmann::json{{"mode", "auto"},
                                                                 {"max_exposure_s", max_exposure},
                                                                 {"fill", sr.pixel.auto_exposure_fill},
                                                                 {"percentile", 100 * sensor::kAutoExposureQuantile}}
                                                : nlohmann::json{{"mode", "fixed"}};
  return out;
}

}  // namespace tof::camera
