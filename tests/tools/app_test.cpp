// tools/app: rig parsing and validation, unit parsing, error statistics.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tof/conventions.h"
#include "tof/json_fields.h"
#include "tools/app/eval.h"
#include "tools/app/rig.h"
#include "tools/app/units.h"

namespace {

using tof::app::rig_from_json;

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
      "emitter": {"baseline_m": [0.1, 0, 0], "cone_half_angle": 0.5235987755982988}})"), "r.json");
  EXPECT_EQ(rig.width, 32);
  EXPECT_EQ(rig.height, 120);  // default
  EXPECT_EQ(rig.frequencies_hz, (std::vector<double>{1e7, 3e7}));
  EXPECT_NEAR(rig.emitter.cone_half_angle, tof::kPi / 6, 1e-12);
  const auto again = rig_from_json(tof::app::rig_to_json(rig), "r2.json");
  EXPECT_EQ(tof::app::rig_to_json(again), tof::app::rig_to_json(rig));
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
  EXPECT_NE(error_of(R"({"render": {"width": 3}})").find("/render: 'width' belongs at the top level"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"transient": {"bins": -1}}})").find("r.json: /render/transient/bins"),
            std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("expected an object"), std::string::npos);
}

TEST(Rig, CameraLooksAtTheTarget) {
  // lookAt: the camera's -Z axis maps to the unit vector from position to target.
  tof::app::CameraSpec s;
  s.position = {1, 2, 3};
  s.target = {1, 2, -1};
  const auto cam = tof::app::make_camera(s, "test");
  const glm::dvec4 fwd = cam.camera_to_world * glm::dvec4(0, 0, -1, 0);
  const glm::dvec4 origin = cam.camera_to_world * glm::dvec4(0, 0, 0, 1);
  EXPECT_NEAR(fwd.z, -1.0, 1e-12);
  EXPECT_NEAR(origin.x, 1.0, 1e-12);
  EXPECT_NEAR(origin.y, 2.0, 1e-12);
  EXPECT_NEAR(origin.z, 3.0, 1e-12);
  s.target = s.position;
  EXPECT_THROW(tof::app::make_camera(s, "test"), std::invalid_argument);
}

TEST(Units, TimesBecomePathLengths) {
  // L = c t (conventions.md).
  EXPECT_DOUBLE_EQ(tof::app::parse_path_length("10ps"), 10e-12 * tof::kSpeedOfLight);
  EXPECT_DOUBLE_EQ(tof::app::parse_path_length("2ns"), 2e-9 * tof::kSpeedOfLight);
  EXPECT_DOUBLE_EQ(tof::app::parse_path_length("3mm"), 3e-3);
  EXPECT_DOUBLE_EQ(tof::app::parse_path_length("0.5"), 0.5);
  EXPECT_THROW(tof::app::parse_path_length("5 parsecs"), std::invalid_argument);
  EXPECT_THROW(tof::app::parse_path_length("ps"), std::invalid_argument);
}

// --seed -1 and --seed 2^64 both became 2^64 - 1 (strtoull's wrap and saturation): every
// out-of-range or malformed seed is refused naming the option and the range.
TEST(Units, SeedsOutsideTheRangeAreRefused) {
  using tof::app::parse_seed;
  EXPECT_EQ(parse_seed("0", "--seed"), 0u);
  EXPECT_EQ(parse_seed("18446744073709551615", "--seed"), 18446744073709551615ull);  // 2^64 - 1
  EXPECT_EQ(parse_seed("12345", "--seed"), 12345u);
  for (const char* bad : {"-1", "18446744073709551616", "99999999999999999999", "", "1.5", "+3", " 7", "0x10", "1e3"}) {
    try {
      parse_seed(bad, "--seed");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--seed: expected an integer in [0, 18446744073709551615]"), std::string::npos)
          << e.what();
    }
  }
}

// An empty frequencies_hz failed only after the arrays were written, in a message naming a
// meta.json that did not exist; frequencies of 1e308 Hz and baselines of 1e308 m gave NaNs.
TEST(Rig, AbsurdOrEmptyValuesAreRefusedUpFront) {
  EXPECT_NE(error_of(R"({"frequencies_hz": []})").find("r.json: /frequencies_hz: expected at least one"), std::string::npos)
      << error_of(R"({"frequencies_hz": []})");
  EXPECT_NE(error_of(R"({"frequencies_hz": [2e7, 1e308]})").find("r.json: /frequencies_hz/1"), std::string::npos);
  EXPECT_NE(error_of(R"({"emitter": {"baseline_m": [0, 1e308, 0]}})").find("/emitter/baseline_m/1"), std::string::npos);
  EXPECT_NE(error_of(R"({"phase_steps": 100000})").find("1024"), std::string::npos) << error_of(R"({"phase_steps": 100000})");
  // The structs validate the same after a CLI override.
  tof::app::Rig rig;
  rig.emitter.baseline_m = {1e308, 0, 0};
  EXPECT_THROW(tof::app::validate(rig), std::invalid_argument);
  rig = tof::app::Rig{};
  rig.frequencies_hz.clear();
  EXPECT_THROW(tof::app::validate(rig), std::invalid_argument);
}

// The memory estimate counts at least the arrays the render must hold, computed here from the
// shapes of docs/formats.md, and refuses (with the numbers) what exceeds the limit.
TEST(Rig, MemoryEstimateCoversTheArraysAndRefusesWhatCannotFit) {
  tof::app::Rig rig;
  rig.width = 64;
  rig.height = 48;
  rig.frequencies_hz = {2e7, 5e7};
  tof::render::RenderSettings rs = tof::app::render_settings(rig);
  rs.transient.enabled = true;
  rs.transient.bins = 500;
  const double npix = 64.0 * 48, C = 3;  // total, direct, inter_reflection
  const double transient = 4 * C * npix * 500, phasors = 8 * C * 2 * npix, frames = 4 * 2 * 4 * npix;
  const auto m = tof::app::estimate_memory(rig, rs);
  EXPECT_GE(m.total(), transient + phasors + frames);
  EXPECT_LE(m.total(), 4 * (transient + phasors + frames));  // an estimate, not a multiple of it
  EXPECT_GT(m.limit_bytes, 0);
  EXPECT_NE(m.summary().find("memory: about"), std::string::npos);
  EXPECT_NO_THROW(tof::app::check_memory(rig, rs));
  // 4000 x 4000 px x 3 channels x 600000 bins x 4 B = 1.15e14 B: beyond any machine's limit.
  rig.width = rig.height = 4000;
  rs = tof::app::render_settings(rig);
  rs.transient.enabled = true;
  rs.transient.bins = 600000;
  EXPECT_GT(tof::app::estimate_memory(rig, rs).total(), 1.15e14);
  try {
    tof::app::check_memory(rig, rs);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("would need about"), std::string::npos) << w;
    EXPECT_NE(w.find("limit"), std::string::npos) << w;
    EXPECT_NE(w.find("600000 bins"), std::string::npos) << w;
  }
}

TEST(ErrorStats, WrapsAtTheUnambiguousRange) {
  // An estimate of 0.1 m for a truth of 7.4 m at U = 7.5 m is 0.2 m off, not -7.3 m.
  const std::vector<float> est{0.1f, 2.0f, 5.0f}, gt{7.4f, 2.0f, 0.0f};
  const std::vector<bool> valid{true, true, false};
  const auto s = tof::app::error_stats(est, gt, valid, 7.5);
  EXPECT_EQ(s.pixels, 2u);
  EXPECT_NEAR(s.mean, 0.1, 1e-6);
  EXPECT_NEAR(s.rmse, std::sqrt(0.2 * 0.2 / 2), 1e-6);
  EXPECT_NEAR(s.max_abs, 0.2, 1e-6);
}

TEST(JsonFields, ParseErrorsNameTheFile) {
  try {
    tof::json::parse("{\"a\": ", "x.json");
    FAIL();
  } catch (const tof::json::JsonError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.json: /: not valid JSON", 0), 0u) << e.what();
  }
}

}  // namespace
