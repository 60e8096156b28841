// camera/rig.h and camera/memory.h: rig parsing, validation errors, the JSON round trip, the
// pose of a CameraSpec and the memory estimate.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "camera/memory.h"
#include "camera/rig.h"
#include "sim/render/settings_json.h"
#include "tof/conventions.h"
#include "tof/json_fields.h"

namespace {

using tof::camera::rig_from_json;
using tof::camera::rig_to_json;

std::string error_of(const std::string& json_text) {
  try {
    rig_from_json(nlohmann::json::parse(json_text), "r.json");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Rig, DefaultsAndRoundTrip) {
  const auto rig = rig_from_json(nlohmann::json::parse(R"({"width": 32, "frequencies_hz": [1e7, 3e7],
      "emitter": {"baseline_m": [0.1, 0, 0], "cone_half_angle": 0.5235987755982988}})"),
                                 "r.json");
  EXPECT_EQ(rig.width, 32);
  EXPECT_EQ(rig.height, 120);  // default
  EXPECT_EQ(rig.frequencies_hz, (std::vector<double>{1e7, 3e7}));
  EXPECT_NEAR(rig.emitter.cone_half_angle, tof::kPi / 6, 1e-12);
  const auto again = rig_from_json(rig_to_json(rig), "r2.json");
  EXPECT_EQ(rig_to_json(again), rig_to_json(rig));
}

// Every shipped rig reads back from its own JSON form to the same rig (meta.json "rig" is a rig
// file), and the fields a file gives keep their values.
TEST(Rig, ShippedRigsRoundTrip) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(TOF_RIGS_DIR)) {
    if (e.path().extension() != ".json") continue;
    const tof::camera::Rig rig = tof::camera::load_rig(e.path().string());
    const nlohmann::json j = rig_to_json(rig);
    EXPECT_EQ(rig_to_json(rig_from_json(j, "again.json")), j) << e.path();
    const nlohmann::json file = tof::json::read_file(e.path().string());
    for (const char* k : {"width", "height", "frequencies_hz", "phase_steps"}) {
      if (file.contains(k)) {
        EXPECT_EQ(j[k], file[k]) << e.path() << " " << k;
      }
    }
    if (file.contains("render")) {
      for (const auto& [k, v] : file["render"].items()) {
        if (!v.is_object()) {
          EXPECT_EQ(j["render"][k], v) << e.path() << " /render/" << k;
        } else {
          for (const auto& [k2, v2] : v.items())
            EXPECT_EQ(j["render"][k][k2], v2) << e.path() << " /render/" << k << "/" << k2;
        }
      }
    }
    ++n;
  }
  EXPECT_GE(n, 10);
}

// A rig's render settings default to the renderer's: an empty rig renders exactly as
// render::RenderSettings{} at the rig's resolution and frequencies.
TEST(Rig, RenderDefaultsAreTheRenderersDefaults) {
  const tof::camera::Rig rig;
  tof::render::RenderSettings expect;
  expect.width = rig.width;
  expect.height = rig.height;
  expect.frequencies_hz = rig.frequencies_hz;
  EXPECT_EQ(tof::render::settings_to_json(tof::camera::render_settings(rig)), tof::render::settings_to_json(expect));
  // The rig's JSON "render" object holds no resolution, frequencies, seed or threads.
  const nlohmann::json r = rig_to_json(rig)["render"];
  for (const char* k : {"width", "height", "frequencies_hz", "seed", "threads"}) EXPECT_FALSE(r.contains(k)) << k;
  EXPECT_EQ(r["spp"], 64);
}

TEST(Rig, ErrorsNameTheJsonPointer) {
  EXPECT_NE(error_of(R"({"widht": 3})").find("r.json: /widht: unknown key (known: "), std::string::npos);
  EXPECT_NE(error_of(R"({"width": "wide"})").find("r.json: /width: expected an integer"), std::string::npos);
  EXPECT_NE(error_of(R"({"frequencies_hz": [1e7, -5]})").find("/frequencies_hz/1"), std::string::npos);
  EXPECT_NE(error_of(R"({"emitter": {"baseline_m": [1, 2]}})").find("/emitter/baseline_m"), std::string::npos);
  EXPECT_NE(error_of(R"({"emitter": {"profile": "gauss"}})").find("/emitter/profile"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"spp": 0}})").find("/render/spp"), std::string::npos);
  EXPECT_NE(error_of(R"({"phase_steps": 2})").find("phase_steps"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"yfov_deg": 190}})").find("/camera/yfov_deg"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"width": 3}})").find("/render: 'width' belongs at the top level"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"seed": 3}})").find("/render: 'seed' belongs at the top level"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"transient": {"bins": -1}}})").find("r.json: /render/transient/bins"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"sensor": {"mode": "sonar"}})").find("r.json: /sensor/mode"), std::string::npos)
      << error_of(R"({"sensor": {"mode": "sonar"}})");
  EXPECT_NE(error_of(R"({"camera": {"up": [0, 1]}})").find("r.json: /camera/up: expected an array of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("expected an object"), std::string::npos);
}

TEST(Rig, CameraLooksAtTheTarget) {
  // lookAt: the camera's -Z axis maps to the unit vector from position to target.
  tof::camera::CameraSpec s;
  s.position = {1, 2, 3};
  s.target = {1, 2, -1};
  const auto cam = tof::camera::make_camera(s, "test");
  const glm::dvec4 fwd = cam.camera_to_world * glm::dvec4(0, 0, -1, 0);
  const glm::dvec4 origin = cam.camera_to_world * glm::dvec4(0, 0, 0, 1);
  EXPECT_NEAR(fwd.z, -1.0, 1e-12);
  EXPECT_NEAR(origin.x, 1.0, 1e-12);
  EXPECT_NEAR(origin.y, 2.0, 1e-12);
  EXPECT_NEAR(origin.z, 3.0, 1e-12);
  EXPECT_NEAR(cam.yfov, 50.0 * tof::kPi / 180.0, 1e-15);
  s.target = s.position;
  EXPECT_THROW(tof::camera::make_camera(s, "test"), std::invalid_argument);
}

// An empty frequencies_hz failed only after the arrays were written, in a message naming a
// meta.json that did not exist; frequencies of 1e308 Hz and baselines of 1e308 m gave NaNs.
TEST(Rig, AbsurdOrEmptyValuesAreRefusedUpFront) {
  EXPECT_NE(error_of(R"({"frequencies_hz": []})").find("r.json: /frequencies_hz: expected at least one"),
            std::string::npos)
      << error_of(R"({"frequencies_hz": []})");
  EXPECT_NE(error_of(R"({"frequencies_hz": [2e7, 1e308]})").find("r.json: /frequencies_hz/1"), std::string::npos);
  EXPECT_NE(error_of(R"({"emitter": {"baseline_m": [0, 1e308, 0]}})").find("/emitter/baseline_m/1"), std::string::npos);
  EXPECT_NE(error_of(R"({"phase_steps": 100000})").find("1024"), std::string::npos)
      << error_of(R"({"phase_steps": 100000})");
  // The structs validate the same after a CLI override.
  tof::camera::Rig rig;
  rig.emitter.baseline_m = {1e308, 0, 0};
  EXPECT_THROW(tof::camera::validate(rig), std::invalid_argument);
  rig = tof::camera::Rig{};
  rig.frequencies_hz.clear();
  EXPECT_THROW(tof::camera::validate(rig), std::invalid_argument);
  rig = tof::camera::Rig{};
  rig.render.spp = 0;
  try {
    tof::camera::validate(rig);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("rig: /render: ", 0), 0u) << e.what();
  }
}

// The memory estimate counts at least the arrays the render must hold, computed here from the
// shapes of docs/formats.md, and refuses (with the numbers) what exceeds the limit.
TEST(Rig, MemoryEstimateCoversTheArraysAndRefusesWhatCannotFit) {
  tof::camera::Rig rig;
  rig.width = 64;
  rig.height = 48;
  rig.frequencies_hz = {2e7, 5e7};
  tof::render::RenderSettings rs = tof::camera::render_settings(rig);
  rs.transient.enabled = true;
  rs.transient.bins = 500;
  const double npix = 64.0 * 48, C = 3;  // total, direct, inter_reflection
  // The sparse histogram holds at most one entry (a bin, C floats) per bin a pixel's samples can
  // touch: min(bins, spp x max_bounces) per pixel.
  const double entries = npix * std::min(500.0, static_cast<double>(rs.spp) * rs.max_bounces);
  const double transient = entries * (4 + 4 * C), phasors = 8 * C * 2 * npix, frames = 4 * 2 * 4 * npix;
  const auto m = tof::camera::estimate_memory(rig, rs);
  EXPECT_GE(m.total(), transient + phasors + frames);
  EXPECT_LE(m.total(), 4 * (transient + phasors + frames));  // an estimate, not a multiple of it
  EXPECT_GT(m.limit_bytes, 0);
  EXPECT_NE(m.summary().find("memory: about"), std::string::npos);
  EXPECT_NO_THROW(tof::camera::check_memory(rig, rs));
  // 4000 x 4000 px x min(600000 bins, 64 spp x 6 bounces) entries x (4 + 3 x 4) B = 9.8e10 B:
  // beyond the limit of the machines this runs on (half of physical memory).
  rig.width = rig.height = 4000;
  rs = tof::camera::render_settings(rig);
  rs.transient.enabled = true;
  rs.transient.bins = 600000;
  ASSERT_EQ(rs.spp * rs.max_bounces, 384);
  EXPECT_GT(tof::camera::estimate_memory(rig, rs).total(), 9.8e10);
  try {
    tof::camera::check_memory(rig, rs);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("would need about"), std::string::npos) << w;
    EXPECT_NE(w.find("limit"), std::string::npos) << w;
    EXPECT_NE(w.find("600000 bins"), std::string::npos) << w;
  }
}

}  // namespace
