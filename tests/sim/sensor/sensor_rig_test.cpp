// Rig files scenes/rigs/*.json (sensor part), their JSON reader, and the rig-level chain.
#include <cmath>
#include <complex>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/sensor/codes.h"
#include "sim/sensor/measure.h"
#include "sim/sensor/sensor_json.h"
#include "sim/sensor/sensor_rig.h"
#include "tof/conventions.h"
#include "tof/json_fields.h"

namespace {

using namespace tof::sensor;

nlohmann::json load(const std::string& name) {
  const std::string path = std::string(TOF_RIGS_DIR) + "/" + name + ".json";
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return tof::json::parse(ss.str(), path);
}

std::vector<std::vector<double>> offsets_of(const nlohmann::json& rig) {
  const std::size_t F = rig["frequencies_hz"].size();
  if (rig.contains("phase_offsets_rad")) return rig["phase_offsets_rad"].get<std::vector<std::vector<double>>>();
  const int Q = rig.value("phase_steps", 4);
  std::vector<double> even(Q);
  for (int q = 0; q < Q; ++q) even[q] = tof::kTwoPi * q / Q;
  return std::vector<std::vector<double>>(F, even);
}

const char* kRigs[] = {"kinect-v2",    "pmd-4tap",  "sweep-77",       "kinect-one-52-72",
                       "coded-mseq31", "fli-coded", "impulse-streak", "spad"};

TEST(Rigs, AllParseAndListTheFrequenciesTheyNeed) {
  // The lead's parser accepts these top-level keys plus "sensor" (report): anything else is an error.
  const std::set<std::string> allowed{
      "name",   "width",   "height", "frequencies_hz", "phase_steps", "phase_offsets_rad",
      "render", "emitter", "camera", "sensor",         "yfov_deg"};
  for (const char* name : kRigs) {
    const auto j = load(name);
    for (auto it = j.begin(); it != j.end(); ++it) EXPECT_TRUE(allowed.count(it.key())) << name << ": " << it.key();
    EXPECT_EQ(j["name"], name);
    const auto r = sensor_rig_from_json(j["sensor"], name);
    const auto f = j["frequencies_hz"].get<std::vector<double>>();
    EXPECT_NO_THROW(find_frequencies(f, required_frequencies(r, f))) << name;
    EXPECT_EQ(needs_transient(r), r.mode == SensorMode::Impulse) << name;
    if (needs_transient(r)) {
      EXPECT_TRUE(j["render"]["transient"]["enabled"].get<bool>()) << name;
    }
    const auto meta = sensor_meta(r, f, offsets_of(j), 1.0, 0.003, 100);
    EXPECT_TRUE(meta.contains("sample_delays_s")) << name;
    // Round trip: to_json then from_json gives the same JSON.
    EXPECT_EQ(sensor_rig_to_json(sensor_rig_from_json(sensor_rig_to_json(r), "rt")), sensor_rig_to_json(r)) << name;
  }
}

TEST(Rigs, NumbersFromTheIssueAndReference) {
  {  // Kinect v2 (libfreenect2): 16/80/120 MHz x 3 steps 0, 2pi/3, 4pi/3, 512x424, 11 bit, 32767.
    const auto j = load("kinect-v2");
    EXPECT_EQ(j["width"], 512);
    EXPECT_EQ(j["height"], 424);
    EXPECT_EQ(j["frequencies_hz"].get<std::vector<double>>(), (std::vector<double>{16e6, 80e6, 120e6}));
    for (const auto& o : offsets_of(j)) {
      ASSERT_EQ(o.size(), 3u);
      EXPECT_NEAR(o[1], tof::kTwoPi / 3, 1e-11);
      EXPECT_NEAR(o[2], 2 * tof::kTwoPi / 3, 1e-11);
    }
    const auto r = sensor_rig_from_json(j["sensor"], "kinect-v2");
    EXPECT_EQ(r.pixel.adc_bits, 11);
    EXPECT_EQ(saturation_code(r.pixel), 32767);
  }
  {  // sweep-77: n * 0.7937 MHz, n = 1..77 (thesis ch. 3).
    const auto f = load("sweep-77")["frequencies_hz"].get<std::vector<double>>();
    ASSERT_EQ(f.size(), 77u);
    for (int n = 1; n <= 77; ++n) EXPECT_NEAR(f[n - 1], n * 0.7937e6, 1e-3);
  }
  {  // kinect-one-52-72: 20 frequencies from 52 to 72 MHz (thesis ch. 5).
    const auto f = load("kinect-one-52-72")["frequencies_hz"].get<std::vector<double>>();
    ASSERT_EQ(f.size(), 20u);
    EXPECT_NEAR(f.front(), 52e6, 1e-3);
    EXPECT_NEAR(f.back(), 72e6, 1e-3);
  }
  {  // coded-mseq31: the seed's M-sequence (eq. 4.15), N = 59, Omega = 29.
    const auto r = sensor_rig_from_json(load("coded-mseq31")["sensor"], "coded-mseq31");
    const auto spec = correlation_spec(r);
    std::vector<std::uint8_t> b;
    for (double v : spec.illumination.chips) b.push_back(static_cast<std::uint8_t>(v));
    EXPECT_EQ(chips_to_string(b), "0101110110001111100110100100001");
    EXPECT_EQ(r.samples, 59);
    EXPECT_EQ(r.harmonics, 29);
  }
  {  // fli-coded: sample period 78.12 ps (thesis ch. 6.5), M0 = 31.
    const auto r = sensor_rig_from_json(load("fli-coded")["sensor"], "fli-coded");
    EXPECT_NEAR(period_s(correlation_spec(r)) / r.samples, 78.12e-12, 1e-17);
    EXPECT_EQ(r.harmonics, 31);
  }
  {  // impulse-streak: 2 ps bins, sigma 3 ps; spad: 50 ps jitter.
    const auto s = sensor_rig_from_json(load("impulse-streak")["sensor"], "impulse-streak");
    EXPECT_EQ(s.impulse.bin_width_s, 2e-12);
    EXPECT_EQ(total_sigma_s(s.impulse), 3e-12);
    EXPECT_EQ(sensor_rig_from_json(load("spad")["sensor"], "spad").impulse.response_sigma_s, 50e-12);
  }
}

TEST(SensorJson, ErrorsNameTheFileAndPointer) {
  auto j = load("kinect-v2")["sensor"];
  j["pixel"]["bogus"] = 1;
  try {
    sensor_rig_from_json(j, "k.json");
    FAIL();
  } catch (const tof::json::JsonError& e) {
    EXPECT_EQ(e.pointer(), "/sensor/pixel/bogus");
    EXPECT_NE(std::string(e.what()).find("k.json"), std::string::npos);
  }
  j = load("coded-mseq31")["sensor"];
  j["code"]["chips"] = "01x";
  j["code"].erase("lfsr");
  EXPECT_THROW(sensor_rig_from_json(j, "c.json"), tof::json::JsonError);
  j = load("kinect-v2")["sensor"];
  j["pixel"]["quantum_efficiency"] = 2.0;
  try {
    sensor_rig_from_json(j, "k.json");
    FAIL();
  } catch (const tof::json::JsonError& e) {
    EXPECT_EQ(e.pointer(), "/sensor/pixel/quantum_efficiency");
  }
  j = load("kinect-v2")["sensor"];
  j["mode"] = "streak";
  EXPECT_THROW(sensor_rig_from_json(j, "k.json"), tof::json::JsonError);
}

// An LFSR of degree 24 hung (16.7 M chips x harmonics for phi-hat), degree 32 ended in
// bad_alloc; a read noise of 1e300 electrons gave Inf frames. Each is refused at its pointer
// with the limit (docs/sensor.md), and the struct validation refuses them too.
TEST(SensorJson, AbsurdCodesAndCountsAreRefused) {
  auto pointer_of = [](const nlohmann::json& j) -> std::string {
    try {
      sensor_rig_from_json(j, "c.json");
    } catch (const tof::json::JsonError& e) {
      return e.pointer() + " " + e.what();
    }
    return "";
  };
  auto j = load("coded-mseq31")["sensor"];
  j["code"]["lfsr"] = {{"degree", 24}};
  std::string e = pointer_of(j);
  EXPECT_EQ(e.rfind("/sensor/code/lfsr/degree ", 0), 0u) << e;
  EXPECT_NE(e.find("2..16"), std::string::npos) << e;
  j["code"]["lfsr"] = {{"degree", kMaxLfsrDegree}};
  EXPECT_EQ(pointer_of(j), "");  // the limit itself is accepted
  j = load("coded-mseq31")["sensor"];
  j["code"].erase("lfsr");
  j["code"]["chips"] = std::string(kMaxChips + 1, '1');
  EXPECT_EQ(pointer_of(j).rfind("/sensor/code/chips ", 0), 0u);
  j = load("kinect-v2")["sensor"];
  j["pixel"]["read_noise_e"] = 1e300;
  EXPECT_EQ(pointer_of(j).rfind("/sensor/pixel/read_noise_e ", 0), 0u);
  j["pixel"]["read_noise_e"] = 3.0;
  j["pixel"]["full_well_e"] = 1e300;
  EXPECT_EQ(pointer_of(j).rfind("/sensor/pixel/full_well_e ", 0), 0u);
  SensorSettings px;
  px.read_noise_e = 1e300;
  EXPECT_THROW(validate(px), std::invalid_argument);
  CodeSpec c;
  c.kind = CodeKind::Chips;
  c.lfsr_degree = 24;
  c.chip_rate_hz = 1e8;
  EXPECT_THROW(make_code(c, 0), std::invalid_argument);
}

TEST(SensorRigChain, CodedRigOnAPlaneMatchesDirectEvaluation) {
  // coded-mseq31 through clean_samples (route (b)) vs y_n = w phi_M(t_n - tau) (band-limited phi,
  // same harmonics): one return at range 2.3 m.
  const auto j = load("coded-mseq31");
  const auto r = sensor_rig_from_json(j["sensor"], "coded-mseq31");
  const auto f = j["frequencies_hz"].get<std::vector<double>>();
  const double tau = tof::range_to_delay(2.3), w = 0.8;
  std::vector<std::complex<float>> H;
  for (double fi : f) H.push_back(std::polar<float>(w, static_cast<float>(-tof::kTwoPi * std::fmod(fi * tau, 1.0))));
  const float D = static_cast<float>(w);
  const auto y = clean_samples(r, f, {}, f, H.data(), &D, 1, nullptr, 0, 0, 0);
  ASSERT_EQ(y.size(), 59u);
  const auto spec = correlation_spec(r);
  const auto ph = phi_hat(spec, 29);
  const auto t = sample_delays(r, f, {});
  for (int n = 0; n < 59; ++n) EXPECT_NEAR(y[n], w * phi_from_coefficients(ph, period_s(spec), t[n] - tau), 2e-6);
}

TEST(SensorRigChain, SquareWaveLockInWigglesAsTheoryPredicts) {
  // 50 % square illumination and gate: phi is a triangle. Four buckets on a triangle give, for
  // x = tau/T in [0, 1/4]: I = 1 - 4x, Q = 4x (times contrast), so the phase error is
  // e(x) = atan2(4x, 1 - 4x) - 2 pi x, maximal where (1-4x)^2 + 16x^2 = 2/pi (closed form below).
  // Simulated with 301 harmonics (truncation error of the samples ~ 1e-3 relative).
  SensorRig r = sensor_rig_from_json(load("pmd-4tap")["sensor"], "pmd-4tap");
  r.code.kind = CodeKind::Square;
  r.harmonics = 301;
  const double f0 = 20e6;
  const std::vector<double> rf{f0};
  const auto need = required_frequencies(r, rf);
  ASSERT_EQ(need.size(), 301u);
  const std::vector<std::vector<double>> offs{{0, tof::kPi / 2, tof::kPi, 3 * tof::kPi / 2}};
  const double xs = (8.0 - std::sqrt(64.0 - 128.0 * (1.0 - 2.0 / tof::kPi))) / 64.0;
  const double e_max = std::atan2(4 * xs, 1 - 4 * xs) - tof::kTwoPi * xs;
  double worst = 0;
  for (int k = 0; k < 40; ++k) {
    const double x = (k + 0.5) / 160.0, tau = x / f0;  // x in (0, 1/4)
    std::vector<std::complex<float>> H;
    for (double fi : need)
      H.push_back(std::polar<float>(1.0f, static_cast<float>(-tof::kTwoPi * std::fmod(fi * tau, 1.0))));
    const float D = 1.0f;
    const auto c = clean_samples(r, rf, offs, need, H.data(), &D, 1, nullptr, 0, 0, 0);
    const double est = std::atan2(c[1] - c[3], c[0] - c[2]);
    const double theory = std::atan2(4 * x, 1 - 4 * x) - tof::kTwoPi * x;
    EXPECT_NEAR(est - tof::kTwoPi * x, theory, 2e-3) << x;
    worst = std::max(worst, std::abs(est - tof::kTwoPi * x));
  }
  EXPECT_NEAR(worst, std::abs(e_max), 3e-3);
  std::printf("square-wave wiggle: max phase error %.4f rad (theory %.4f rad) = %.2f cm of range at 20 MHz\n", worst,
              std::abs(e_max), 100 * tof::kSpeedOfLight * std::abs(e_max) / (4 * tof::kPi * f0));
}

TEST(SensorRigChain, NoiseFreeFourBucketRangeIsExactAndElectronsAreCounted) {
  // pmd-4tap, noise off, one pixel, return at range r with radiance w: samples in electrons are
  // k (phi_0 w + 2 Re(phi_1 H e^{j theta})) + ambient x gate mean; four-bucket range = r.
  SensorRig r = sensor_rig_from_json(load("pmd-4tap")["sensor"], "pmd-4tap");
  r.noise = false;
  const double f0 = 20e6, range = 3.217, w = 1e-3;
  const std::vector<double> rf{f0};
  const std::vector<std::vector<double>> offs{{0, tof::kPi / 2, tof::kPi, 3 * tof::kPi / 2}};
  const std::complex<float> H =
      std::polar<float>(w, static_cast<float>(-4 * tof::kPi * f0 * range / tof::kSpeedOfLight));
  const float D = static_cast<float>(w);
  const auto clean = clean_samples(r, rf, offs, rf, &H, &D, 1, nullptr, 0, 0, 0);
  const auto fr = sense(r, clean, 4, 1, 1, 1.0, gate_mean(r, rf), 5);
  const auto& e = fr.clean_e;
  const double phase = std::atan2(e[1] - e[3], e[0] - e[2]);
  double est = tof::kSpeedOfLight * phase / (4 * tof::kPi * f0);
  if (est < 0) est += tof::unambiguous_range(f0);
  EXPECT_NEAR(est, range, 1e-4);  // float electrons (~1e-7 relative) -> < 0.1 mm
  // Mean of the four samples = k w phi_0 + ambient * gate (phi_0 = gate mean = 1/2 for the sinusoid).
  const double k = electrons_per_radiance(r.pixel);
  EXPECT_NEAR(0.25 * (e[0] + e[1] + e[2] + e[3]), 0.5 * (k * w + ambient_electrons(r.pixel)), 0.05);
  for (int q = 0; q < 4; ++q) EXPECT_EQ(fr.noisy_e[q], std::min(e[q], 100000.0f));
}

TEST(SensorRigChain, AutoExposureFillsTheWellAtThePercentilePixel) {
  // Every electron term is proportional to the exposure (noise.h camera equation), so after auto
  // exposure the 99.9th-percentile pixel's brightest clean sample (nearest rank 999 of 1000:
  // the second brightest pixel) holds exactly fill x full well, and no pixel at or below it
  // saturates. Clean radiance of pixel p, sample n: (p + 1) (n + 1) x 1e-3 (a ramp, shuffled
  // by a fixed permutation so the rank does not follow the index).
  SensorRig r = sensor_rig_from_json(load("pmd-4tap")["sensor"], "pmd-4tap");
  r.noise = false;
  r.pixel.ambient = AmbientPreset::None;
  const int W = 40, H = 25;
  const std::size_t P = W * H, S = 2;
  std::vector<float> clean(S * P);
  for (std::size_t p = 0; p < P; ++p) {
    const std::size_t v = (p * 389) % P;  // 389 is prime to 1000: a permutation of 0..999
    for (std::size_t n = 0; n < S; ++n) clean[n * P + p] = static_cast<float>((v + 1) * (n + 1) * 1e-3);
  }
  const double t0 = r.pixel.exposure_s;
  EXPECT_EQ(auto_exposure_s(r, clean, S, W, H, 1.0, 1.0), t0);  // off: the exposure as given
  r.pixel.auto_exposure = true;
  r.pixel.auto_exposure_fill = 0.8;
  const double k0 = electrons_per_radiance(r.pixel);
  const double eq = k0 * 999 * 2 * 1e-3;  // second-brightest pixel's sample n = 1, at t0
  const double t = auto_exposure_s(r, clean, S, W, H, 1.0, 1.0);
  ASSERT_GT(eq, r.pixel.full_well_e);  // the test scene saturates at t0, so the exposure must shrink
  EXPECT_NEAR(t, t0 * 0.8 * r.pixel.full_well_e / eq, 1e-6 * t);  // float radiances: ~1e-7
  r.pixel.exposure_s = t;
  const auto fr = sense(r, clean, S, W, H, 1.0, 1.0, 7);
  int saturated = 0;
  double second = 0;
  for (std::size_t i = 0; i < S * P; ++i) saturated += fr.flags[i] & kFlagSaturated;
  for (std::size_t p = 0; p < P; ++p)
    if ((p * 389) % P == 998) second = fr.clean_e[P + p];  // ramp value 999, sample n = 1
  EXPECT_EQ(saturated, 0);
  EXPECT_NEAR(second, 0.8 * r.pixel.full_well_e, 1e-5 * r.pixel.full_well_e);
  // A dim scene keeps the longest exposure.
  r.pixel.exposure_s = t0;
  for (float& v : clean) v *= 1e-9f;
  EXPECT_EQ(auto_exposure_s(r, clean, S, W, H, 1.0, 1.0), t0);
}

}  // namespace
