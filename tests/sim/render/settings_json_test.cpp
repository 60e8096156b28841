// JSON form of RenderSettings: round trip, defaults, located errors.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/render/settings_json.h"

namespace tof::render {
namespace {

using nlohmann::json;

std::string error_of(const json& j) {
  try {
    settings_from_json(j, "rig.json", "/render");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// to_json then from_json gives back every field (the two are written to mirror each other).
TEST(SettingsJson, RoundTrip) {
  RenderSettings s;
  s.width = 33;
  s.height = 21;
  s.spp = 7;
  s.seed = 0xFFFFFFFFFFFFULL;
  s.threads = 3;
  s.max_bounces = 4;
  s.rr_start = 2;
  s.frequencies_hz = {20e6, 100e6};
  s.steady = false;
  s.transient = {true, 1.5, 0.004, 300};
  s.tile_size = 8;
  s.brdf = BrdfModel::Lambertian;
  s.max_returns = 7;
  s.return_depth = 2;
  s.path_classes = true;
  s.bounce_classes = {2, 5, 9};
  s.sampler = RenderSampler::Independent;  // not the default
  const RenderSettings r = settings_from_json(json::parse(settings_to_json(s).dump()));
  EXPECT_EQ(r.sampler, RenderSampler::Independent);
  EXPECT_EQ(settings_from_json(json{{"sampler", "sobol"}}).sampler, RenderSampler::Sobol);
  EXPECT_NE(error_of(json{{"sampler", "halton"}}).find("sampler"), std::string::npos);
  EXPECT_EQ(r.bounce_classes, (std::vector<int>{2, 5, 9}));
  EXPECT_NE(error_of(json{{"bounce_classes", {2, 2}}})
                .find("/render: render settings: bounce_classes must be strictly ascending"),
            std::string::npos)
      << error_of(json{{"bounce_classes", {2, 2}}});
  EXPECT_EQ(r.max_returns, 7);
  EXPECT_EQ(r.return_depth, 2);
  EXPECT_TRUE(r.path_classes);
  EXPECT_EQ(r.width, 33);
  EXPECT_EQ(r.height, 21);
  EXPECT_EQ(r.spp, 7);
  EXPECT_EQ(r.seed, s.seed);
  EXPECT_EQ(r.threads, 3);
  EXPECT_EQ(r.max_bounces, 4);
  EXPECT_EQ(r.rr_start, 2);
  EXPECT_EQ(r.frequencies_hz, s.frequencies_hz);
  EXPECT_FALSE(r.steady);
  EXPECT_TRUE(r.transient.enabled);
  EXPECT_EQ(r.transient.start_m, 1.5);
  EXPECT_EQ(r.transient.bin_width_m, 0.004);
  EXPECT_EQ(r.transient.bins, 300);
  EXPECT_EQ(r.tile_size, 8);
  EXPECT_EQ(r.brdf, BrdfModel::Lambertian);
}

// Missing keys keep the in-class defaults (render.h).
TEST(SettingsJson, MissingKeysKeepDefaults) {
  const RenderSettings d;
  const RenderSettings r = settings_from_json(json{{"spp", 3}, {"transient", {{"enabled", true}}}});
  EXPECT_EQ(r.spp, 3);
  EXPECT_EQ(r.width, d.width);
  EXPECT_EQ(r.max_bounces, d.max_bounces);
  EXPECT_TRUE(r.transient.enabled);
  EXPECT_EQ(r.transient.bins, d.transient.bins);
}

// Errors name the file and the JSON pointer of the offending key.
TEST(SettingsJson, ErrorsNameThePointer) {
  EXPECT_NE(error_of(json{{"sp", 3}}).find("rig.json: /render/sp: unknown key"), std::string::npos)
      << error_of(json{{"sp", 3}});
  EXPECT_NE(error_of(json{{"transient", {{"bins", "x"}}}}).find("/render/transient/bins: expected an integer"),
            std::string::npos);
  EXPECT_NE(error_of(json{{"transient", {{"bin_width", 1}}}}).find("/render/transient/bin_width: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(json{{"spp", 0}}).find("/render/spp: expected an integer >= 1"), std::string::npos);
  EXPECT_NE(error_of(json{{"frequencies_hz", {20e6, -1}}}).find("/render/frequencies_hz/1"), std::string::npos);
  EXPECT_NE(error_of(json{{"brdf", "phong"}}).find("/render/brdf: expected one of gltf, lambertian"),
            std::string::npos);
  EXPECT_NE(error_of(json{{"steady", 1}}).find("/render/steady: expected true or false"), std::string::npos);
  EXPECT_NE(error_of(json::array()).find("/render: expected an object"), std::string::npos);
}

// Values beyond the documented limits (docs/formats.md "Limits") overflowed or ran for days:
// tile_size 2147483647 rendered black (int overflow in the tile loop), a frequency of 1e308 Hz
// gave NaN phasors, a baseline of 1e308 m Inf positions. Each is refused at its pointer.
TEST(SettingsJson, AbsurdValuesAreRefusedAtTheirPointer) {
  auto has = [](const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; };
  std::string e = error_of(json{{"tile_size", 2147483647}});
  EXPECT_TRUE(has(e, "/render/tile_size") && has(e, "4096")) << e;
  e = error_of(json{{"spp", 2147483647}});
  EXPECT_TRUE(has(e, "/render/spp") && has(e, "1048576")) << e;
  e = error_of(json{{"frequencies_hz", {20e6, 1e308}}});
  EXPECT_TRUE(has(e, "/render/frequencies_hz/1") && has(e, "1e13")) << e;
  e = error_of(json{{"transient", {{"bin_width_m", 1e-12}}}});
  EXPECT_TRUE(has(e, "/render/transient/bin_width_m") && has(e, "1e-6")) << e;
  // At the limits themselves the values are accepted.
  EXPECT_EQ(error_of(json{{"tile_size", kMaxTileSize}, {"spp", kMaxSpp}, {"frequencies_hz", {kMaxFrequencyHz}}}), "");
  try {
    emitter_settings_from_json(json{{"baseline_m", {1e308, 0, 0}}}, "rig.json", "/emitter");
    FAIL() << "no error";
  } catch (const std::exception& ex) {
    EXPECT_TRUE(has(ex.what(), "/emitter/baseline_m/0")) << ex.what();
  }
  // The settings struct's own validation (used by every caller) has the same bounds.
  RenderSettings s;
  s.tile_size = 2147483647;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = RenderSettings{};
  s.frequencies_hz = {1e308};
  EXPECT_THROW(validate(s), std::invalid_argument);
}

// A bin width far below the scene's span: the bin count was computed in int and wrapped (1e-12 m
// over a few metres became 2 bins). The axis must refuse what needs more than kMaxBins.
TEST(SettingsJson, TinyBinWidthOverflowIsRefusedNotWrapped) {
  RenderSettings s;
  s.transient.enabled = true;
  s.transient.bin_width_m = kMinBinWidthM;                     // valid on its own
  const scene::Bounds box{glm::dvec3(-1e3), glm::dvec3(1e3)};  // ~7 km of path: 7e9 bins of 1 um
  EXPECT_THROW(transient_axis(box, glm::dvec3(0, 0, 5e3), glm::dvec3(0, 0, 5e3), s, 0), std::invalid_argument);
  // A span that fits: bins = ceil(span / width) (+1 guard bin), computed here independently.
  s.transient.bin_width_m = 0.01;
  s.max_bounces = 1;
  const scene::Bounds unit{glm::dvec3(0), glm::dvec3(1)};
  const TransientAxis a = transient_axis(unit, glm::dvec3(0.5, 0.5, 3), glm::dvec3(0.5, 0.5, 3), s, 0);
  const double lmin = 2 * 2.0, lmax = 2 * std::sqrt(0.25 + 0.25 + 9.0);
  EXPECT_DOUBLE_EQ(a.start_m, lmin);
  EXPECT_GE(a.bins, static_cast<int>(std::ceil((lmax - lmin) / 0.01)));
  EXPECT_LE(a.bins, static_cast<int>(std::ceil((lmax - lmin) / 0.01)) + 1);
}

TEST(SettingsJson, EmitterSettings) {
  CameraEmitterSettings s;
  s.baseline_m = {0.1, -0.02, 0};
  s.profile = scene::Emitter::Profile::CosinePower;
  s.exponent = 3;
  const CameraEmitterSettings r = emitter_settings_from_json(emitter_settings_to_json(s));
  EXPECT_EQ(r.baseline_m, s.baseline_m);
  EXPECT_EQ(r.profile, s.profile);
  EXPECT_EQ(r.exponent, 3);
  try {
    emitter_settings_from_json(json{{"baseline_m", {1, 2}}}, "rig.json", "/emitter");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rig.json: /emitter/baseline_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace tof::render
