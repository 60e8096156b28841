// `tof render`: load a glTF scene, capture it with a rig (camera/capture.h: render, sensor
// frames, N-bucket estimate, unwrapped range, measurement) and write every output of
// docs/formats.md into one folder.
#pragma once

#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "camera/capture.h"
#include "camera/memory.h"
#include "camera/rig.h"
#include "sim/render/render.h"

namespace tof::app {

// The camera's names as the jobs spell them.
using camera::CameraSpec;
using camera::check_memory;
using camera::estimate_memory;
using camera::kSaturationWarnFraction;
using camera::load_rig;
using camera::make_camera;
using camera::render_settings;
using camera::resolve_viewpoint;
using camera::Rig;
using camera::validate;
using camera::vec3_field;
using camera::Viewpoint;

// The capture's options (seed, threads, histogram, camera override) and what to write where;
// run_render_job sets measurement_source to the folder's meta.json.
// How the time histogram is written: the dense (C, H, W, T) transient.npy, the sparse rows
// (transient_offsets / _bins / _values.npy), or both (docs/formats.md, "Transient").
enum class TransientFormat { Dense, Sparse, Both };

struct RenderJob : camera::CaptureOptions {
  std::string scene_path;
  std::string out_dir;
  Rig rig;  // already validated, CLI overrides applied
  bool write_exr = true;
  // A scene already loaded (and edited, e.g. by `tof dataset`); null: load scene_path.
  std::shared_ptr<const scene::Scene> scene;
  bool write_transient = true;  // transient.npy when the render kept a histogram
  TransientFormat transient_format = TransientFormat::Dense;
  bool crop_transient = false;  // store only the bins [lo, hi) that hold light (meta.json says)
  bool record_timing = true;    // false: meta.json stats.seconds is null (byte-identical reruns)
  // true: out_dir is complete or absent (io::TemporaryFolder: built as a hidden sibling, swapped
  // into place when complete; an existing out_dir is replaced only if it is a tof render folder
  // or empty). false: write straight into out_dir, which the caller made and commits itself
  // (tof dataset's item folders).
  bool atomic_folder = true;
  // The arrays to write, by file name without ".npy" (docs/formats.md); unset: every array of a
  // render folder. Two more are written only when listed: "frames_dn" (the frames as the
  // camera's integer DN, uint16; sensor rigs) and "mask" (H,W uint8, 1 = a surface with ground
  // truth and no saturated sample). An unknown name is refused before the render.
  std::optional<std::set<std::string>> outputs;
  // Sensor noise draws of the one render (>= 1): with N > 1, frames_dn.npy gets a leading axis N,
  // draw d with the noise seed noise_draw_seed(noise_seed(seed), d) (draw 0 = the capture's own).
  int noise_draws = 1;
  // Told one line before the render starts: the memory estimate (MemoryEstimate::summary).
  std::function<void(const std::string&)> note;
};

struct RenderJobSummary {
  render::RenderStats stats;
  int width = 0, height = 0;
  std::string camera_source;                // "scene /nodes/3", "rig", "command line"
  std::string emitter_source;               // "scene /nodes/5" or "camera (baseline ...)"
  std::vector<std::string> scene_warnings;  // the loader's (ignored features), also in meta.json
  // Sensor rigs: fraction of pixels with a saturated or clipped sample (saturation_mask.npy != 0),
  // also in meta.json "saturation"; a warning above kSaturationWarnFraction. -1: no sensor model.
  double saturated_fraction = -1;
  int spp = 0;                    // samples per pixel rendered (a noise target's final count)
  std::string noise_target_line;  // render::noise_target_summary, with a noise target
  double render_seconds = 0;      // the capture (render + sensor + estimates)
  double draw_seconds = 0;        // the noise_draws - 1 further sensor draws
};

inline constexpr int kMaxNoiseDraws = 1000;

// The noise seed of draw d of a capture whose own noise seed is `first` (draw 0 = first).
std::uint64_t noise_draw_seed(std::uint64_t first, int d);

// The names `RenderJob::outputs` accepts (every array a render folder can hold).
const std::vector<std::string>& output_names();

// True when `dir` may be replaced by a new render: it is empty or holds a meta.json of format
// "tof-render".
bool is_replaceable_render_folder(const std::string& dir);

// Runs the job. Throws scene::SceneError / std::runtime_error / std::invalid_argument with a
// message naming the file at fault. Refuses, before allocating, a render whose memory estimate
// exceeds the limit (camera::capture_settings), and writes nothing when the render produced a
// non-finite value. Every output is written to a temporary name and renamed when complete,
// meta.json last; with atomic_folder the whole folder appears at once, replacing the old one.
RenderJobSummary run_render_job(const RenderJob& job, const render::ProgressFn& progress);

}  // namespace tof::app
