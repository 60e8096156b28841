// tools/app: unit parsing, error statistics (the rig's tests are in tests/camera).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tof/conventions.h"
#include "tof/json_fields.h"
#include "tools/app/eval.h"
#include "tools/app/units.h"

namespace {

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
      EXPECT_NE(std::string(e.what()).find("--seed: expected an integer in [0, 18446744073709551615]"),
                std::string::npos)
          << e.what();
    }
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
