// camera/measurement.h: the measurement builder on hand-written render descriptions: the
// sample kinds' forward model (bin-centre time axis, the PSF widened by the bin), their
// per-pixel noise (Poisson variance = mean electrons, plus read noise^2, docs/sensor.md) and
// errors that name the file and JSON pointer.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "camera/measurement.h"

namespace {

using tof::camera::measurement_from_render;
using tof::camera::RenderArrays;

// Two pixels, four samples, sample-major (S, P) as frames_electrons.npy.
const std::vector<float> kElectrons{100, 0, 200, 0, 300, 0, 400, 16};

nlohmann::json impulse_meta() {
  return {{"width", 2},
          {"height", 1},
          {"sensor",
           {{"mode", "impulse"},
            {"pixel", {{"read_noise_e", 5.0}}},
            {"sample_delays_s", {1.0e-9, 1.1e-9, 1.2e-9, 1.3e-9}},
            {"total_sigma_s", 50e-12}}}};
}

TEST(MeasurementBuilder, ImpulseIsATimeSeriesOnBinCentres) {
  RenderArrays a;
  a.electrons = &kElectrons;
  const std::vector<std::uint8_t> sat{0, 3};
  a.saturation_mask = &sat;
  const tof::Measurement m = measurement_from_render(impulse_meta(), "m.json", a);
  ASSERT_EQ(m.kind, tof::MeasurementKind::TimeSeries);
  EXPECT_EQ(m.S, 4);
  const double dt = 0.1e-9;
  EXPECT_NEAR(m.dt_s, dt, 1e-24);
  EXPECT_NEAR(m.t0_s, 1.0e-9 + 0.5 * dt, 1e-24);  // a bin's integral sampled at its centre
  // A Gaussian of std s integrated over a bin of width dt: the box adds variance dt^2 / 12.
  EXPECT_NEAR(m.psf_sigma_s, std::sqrt(50e-12 * 50e-12 + dt * dt / 12), 1e-24);
  EXPECT_EQ(m.samples, (std::vector<float>{100, 200, 300, 400, 0, 0, 0, 16}));  // pixel-major (P, S)
  ASSERT_EQ(m.noise_sigma_map.size(), 2u);
  EXPECT_NEAR(m.noise_sigma_map[0], std::sqrt(250.0 + 25.0), 1e-4);  // mean electrons 250, read 5
  EXPECT_NEAR(m.noise_sigma_map[1], std::sqrt(4.0 + 25.0), 1e-4);
  EXPECT_EQ(m.units, "electrons");
  EXPECT_EQ(m.invalid, (std::vector<std::uint8_t>{0, 1}));  // bit 1: saturated
}

TEST(MeasurementBuilder, CodedIsACorrelationWithTheCodesPhiHat) {
  const double T = 1.0 / 20e6;
  const nlohmann::json meta = {{"width", 2},
                               {"height", 1},
                               {"sensor",
                                {{"mode", "coded"},
                                 {"noise", false},
                                 {"sample_delays_s", {0.0, T / 4, T / 2, 3 * T / 4}},
                                 {"period_s", T},
                                 {"phi_hat", {{"m_min", -1}, {"re", {0.1, 0.5, 0.1}}, {"im", {0.0, 0.0, 0.0}}}}}}};
  RenderArrays a;
  a.electrons = &kElectrons;
  const tof::Measurement m = measurement_from_render(meta, "m.json", a);
  ASSERT_EQ(m.kind, tof::MeasurementKind::Correlation);
  EXPECT_NEAR(m.sample_period_s, T / 4, 1e-20);
  EXPECT_EQ(m.period_s, T);
  ASSERT_EQ(m.phi_hat.size(), 3u);
  EXPECT_EQ(m.phi_hat[1], std::complex<double>(0.5, 0.0));
  EXPECT_TRUE(m.offset);                                     // ambient and dark electrons
  EXPECT_EQ(m.noise_sigma_map, (std::vector<float>{0, 0}));  // noise off
  EXPECT_EQ(m.noise_sigma, 0.0);
}

std::string error_of(const nlohmann::json& meta, const RenderArrays& a) {
  try {
    measurement_from_render(meta, "out/meta.json", a);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(MeasurementBuilder, ErrorsNameTheFileAndPointer) {
  RenderArrays a;
  a.electrons = &kElectrons;
  nlohmann::json meta = impulse_meta();
  meta["sensor"]["mode"] = "sonar";
  EXPECT_EQ(error_of(meta, a).rfind("out/meta.json: /sensor/mode: expected lockin, coded or impulse", 0), 0u)
      << error_of(meta, a);
  meta = impulse_meta();
  meta["sensor"]["sample_delays_s"] = {1e-9, 1.1e-9};  // 2 x 2 elements, 8 given
  EXPECT_NE(error_of(meta, a).find("frames_electrons.npy missing or not of the 4 elements"), std::string::npos)
      << error_of(meta, a);
  const double T = 1.0 / 20e6;
  meta = {{"width", 2},
          {"height", 1},
          {"sensor",
           {{"mode", "coded"},
            {"sample_delays_s", {0.0, T / 4, T / 3, 3 * T / 4}},
            {"period_s", T},
            {"phi_hat", {{"m_min", -1}, {"re", {0.1, 0.5, 0.1}}, {"im", {0.0, 0.0, 0.0}}}}}}};
  EXPECT_EQ(error_of(meta, a).rfind("out/meta.json: /sensor/sample_delays_s/2: expected uniform delays", 0), 0u)
      << error_of(meta, a);
  // Lock-in: one offset list per rig frequency.
  meta = {{"width", 2},
          {"height", 1},
          {"rig_frequencies_hz", {2e7, 5e7}},
          {"phase_offsets_rad", {{0.0, 1.0}}},
          {"sensor", {{"mode", "lockin"}, {"sample_delays_s", {0.0, 1e-9, 2e-9, 3e-9}}}}};
  EXPECT_EQ(error_of(meta, a).rfind("out/meta.json: /phase_offsets_rad: expected one offset list per rig frequency", 0),
            0u)
      << error_of(meta, a);
  // No sensor: the phasors of every rendered frequency must be there.
  meta = {{"width", 2}, {"height", 1}, {"frequencies_hz", {2e7}}};
  EXPECT_NE(error_of(meta, a).find("phasors.npy missing"), std::string::npos) << error_of(meta, a);
}

}  // namespace
