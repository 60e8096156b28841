#include "sim/render/settings_json.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tof/json_fields.h"

namespace tof::render {

using nlohmann::json;

namespace {

const char* brdf_name(BrdfModel b) { return b == BrdfModel::Lambertian ? "lambertian" : "gltf"; }

}  // namespace

const char* profile_name(scene::Emitter::Profile p) {
  switch (p) {
    case scene::Emitter::Profile::Uniform: return "uniform";
    case scene::Emitter::Profile::KhrSpot: return "khr_spot";
    case scene::Emitter::Profile::CosinePower: return "cosine_power";
  }
  return "uniform";
}

json settings_to_json(const RenderSettings& s) {
  return json{{"width", s.width},
              {"height", s.height},
              {"spp", s.spp},
              {"first_sample", s.first_sample},
              {"seed", s.seed},
              {"threads", s.threads},
              {"max_bounces", s.max_bounces},
              {"rr_start", s.rr_start},
              {"frequencies_hz", s.frequencies_hz},
              {"steady", s.steady},
              {"transient",
               {{"enabled", s.transient.enabled},
                {"start_m", s.transient.start_m},
                {"bin_width_m", s.transient.bin_width_m},
                {"bins", s.transient.bins}}},
              {"tile_size", s.tile_size},
              {"brdf", brdf_name(s.brdf)},
              {"max_returns", s.max_returns},
              {"return_depth", s.return_depth},
              {"path_classes", s.path_classes},
              {"bounce_classes", s.bounce_classes},
              {"rough_transmission", s.rough_transmission},
              {"sampler", s.sampler == RenderSampler::Sobol ? "sobol" : "independent"}};
}

RenderSettings settings_from_json(const json& j, const std::string& where, const std::string& pointer) {
  RenderSettings s;
  tof::json::Fields r(j, where, pointer);
  r.get_int("width", s.width, 1);
  r.get_int("height", s.height, 1);
  r.get_int("spp", s.spp, 1);
  if (s.spp > kMaxSpp)
    r.fail("spp", "expected an integer in [1, " + std::to_string(kMaxSpp) + "], got " + std::to_string(s.spp));
  r.get_int("first_sample", s.first_sample, 0);
  r.get("seed", s.seed);
  r.get_int("threads", s.threads, 0);
  r.get_int("max_bounces", s.max_bounces, 1);
  r.get_int("rr_start", s.rr_start, 1);
  if (r.get("frequencies_hz", s.frequencies_hz)) {
    for (std::size_t i = 0; i < s.frequencies_hz.size(); ++i)
      if (!(s.frequencies_hz[i] > 0 && s.frequencies_hz[i] <= kMaxFrequencyHz))
        r.fail("frequencies_hz", i, "expected a frequency in (0, 1e13] Hz, got " + json(s.frequencies_hz[i]).dump());
  }
  r.get("steady", s.steady);
  if (auto t = r.object("transient")) {
    t->get("enabled", s.transient.enabled);
    t->get("start_m", s.transient.start_m);
    if (t->get("bin_width_m", s.transient.bin_width_m) && s.transient.bin_width_m > 0 &&
        s.transient.bin_width_m < kMinBinWidthM)
      t->fail("bin_width_m",
              "expected a bin width >= 1e-6 m (or <= 0 for the default), got " + json(s.transient.bin_width_m).dump());
    t->get_int("bins", s.transient.bins, 0);
    if (s.transient.bins > kMaxBins)
      t->fail("bins",
              "expected at most " + std::to_string(kMaxBins) + " bins, got " + std::to_string(s.transient.bins));
    t->finish();
  }
  r.get_int("tile_size", s.tile_size, 1);
  if (s.tile_size > kMaxTileSize)
    r.fail("tile_size",
           "expected an integer in [1, " + std::to_string(kMaxTileSize) + "], got " + std::to_string(s.tile_size));
  r.get_int("max_returns", s.max_returns, 0);
  r.get_int("return_depth", s.return_depth, 0);
  r.get("path_classes", s.path_classes);
  r.get("bounce_classes", s.bounce_classes);
  r.get("rough_transmission", s.rough_transmission);
  r.get_enum<RenderSampler>("sampler", s.sampler,
                            {{"sobol", RenderSampler::Sobol}, {"independent", RenderSampler::Independent}});
  r.get_enum<BrdfModel>("brdf", s.brdf, {{"gltf", BrdfModel::Gltf}, {"lambertian", BrdfModel::Lambertian}});
  r.finish();
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + (pointer.empty() ? "/" : pointer) + ": " + e.what());
  }
  return s;
}

json emitter_settings_to_json(const CameraEmitterSettings& s) {
  return json{{"baseline_m", {s.baseline_m.x, s.baseline_m.y, s.baseline_m.z}},
              {"intensity_w_sr", s.intensity_w_sr},
              {"cone_half_angle", s.cone_half_angle},
              {"profile", profile_name(s.profile)},
              {"exponent", s.exponent}};
}

CameraEmitterSettings emitter_settings_from_json(const json& j, const std::string& where, const std::string& pointer) {
  CameraEmitterSettings s;
  tof::json::Fields r(j, where, pointer);
  std::vector<double> b;
  if (r.get("baseline_m", b)) {
    if (b.size() != 3) r.fail("baseline_m", "expected an array of 3 numbers (metres), got " + std::to_string(b.size()));
    s.baseline_m = {b[0], b[1], b[2]};
    for (std::size_t i = 0; i < 3; ++i)
      if (!(std::abs(b[i]) <= kMaxBaselineM))
        r.fail("baseline_m", i, "expected an offset in [-1000, 1000] m, got " + json(b[i]).dump());
  }
  r.get_checked(
      "intensity_w_sr", s.intensity_w_sr, [](double v) { return v >= 0 && v <= kMaxEmitterIntensityWsr; },
      "a number in [0, 1e12] W/sr");
  r.get_checked(
      "cone_half_angle", s.cone_half_angle, [](double v) { return v > 0 && v <= 3.14159265358979323846; },
      "an angle in (0, pi] radians");
  r.get_enum<scene::Emitter::Profile>("profile", s.profile,
                                      {{"uniform", scene::Emitter::Profile::Uniform},
                                       {"khr_spot", scene::Emitter::Profile::KhrSpot},
                                       {"cosine_power", scene::Emitter::Profile::CosinePower}});
  r.get_checked(
      "exponent", s.exponent, [](double v) { return v >= 0; }, "a number >= 0");
  r.finish();
  return s;
}

void to_json(json& j, const RenderSettings& s) { j = settings_to_json(s); }
void from_json(const json& j, RenderSettings& s) { s = settings_from_json(j); }

}  // namespace tof::render
