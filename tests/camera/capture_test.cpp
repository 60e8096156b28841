// camera/capture.h: a capture of an analytic scene (a Lambertian plane facing the camera at a
// known distance) gives the known range through the N-bucket estimate, the unwrapping and the
// measurement; the measurement's noise sigma is the sensor noise model's (docs/sensor.md); the
// noise is fixed by the seed and no output depends on the thread count.
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "camera/capture.h"
#include "test_scenes.h"
#include "tof/conventions.h"

namespace {

using tof::kPi;
using tof::kSpeedOfLight;
namespace camera = tof::camera;

constexpr double kDistance = 4.0;  // m, the plane z = -kDistance
constexpr double kYfovDeg = 20.0;

tof::scene::Scene plane_scene() {
  tof::scene::Scene s;
  s.file = "plane";
  const int m = tof::render::test::add_material(s, {0.8f, 0.8f, 0.8f}, 0.0f, 1.0f);
  const float z = -static_cast<float>(kDistance);
  tof::render::test::add_quad(s, {-40, -40, z}, {80, 0, 0}, {0, 80, 0}, m);  // normal +z, towards the camera
  return s;
}

camera::Rig plane_rig(int width, int height) {
  camera::Rig rig;
  rig.width = width;
  rig.height = height;
  rig.frequencies_hz = {20e6, 50e6};  // unambiguous 7.49 m and 3.00 m; together c / (2 * 10 MHz) = 15 m
  rig.render.spp = 16;
  rig.render.max_bounces = 1;  // a single plane: direct light only
  rig.render.brdf = tof::render::BrdfModel::Lambertian;
  camera::CameraSpec spec;  // at the origin, looking along -z
  spec.yfov_deg = kYfovDeg;
  rig.camera = spec;
  return rig;
}

// The range (half the path camera -> plane -> emitter at the camera) through the centre of pixel
// (col, row) of a pinhole camera with square pixels whose vertical field of view spans the
// image height (docs/formats.md "intrinsics"; row 0 at the top).
double true_range(int col, int row, int width, int height) {
  const double fy = 0.5 * height / std::tan(0.5 * kYfovDeg * kPi / 180.0);
  const double x = (col + 0.5 - 0.5 * width) / fy, y = (row + 0.5 - 0.5 * height) / fy;
  return kDistance * std::sqrt(x * x + y * y + 1.0);
}

double wrapped(double r, double f) { return std::fmod(r, kSpeedOfLight / (2 * f)); }

tof::sensor::SensorRig lockin_sensor(bool noise) {
  tof::sensor::SensorRig s;  // lock-in, sinusoid codes, CamSim pixel
  s.noise = noise;
  s.pixel.read_noise_e = 20.0;
  return s;
}

TEST(Capture, PlaneAtKnownDistanceGivesItsRange) {
  const int W = 8, H = 6;
  camera::Rig rig = plane_rig(W, H);
  // The estimate is the phase of the pixel's mean phasor over its jittered samples: the range
  // varies across a corner pixel with a std of about 12 mm, so its mean over 1024 samples is
  // within 0.4 mm (std) of the centre's.
  rig.render.spp = 1024;
  const camera::Capture c = camera::capture(plane_scene(), rig, {});
  ASSERT_EQ(c.render.width, W);
  const std::size_t P = W * H;
  ASSERT_EQ(c.estimates.range.size(), 2 * P);
  ASSERT_TRUE(c.unwrapped.has_value());
  ASSERT_TRUE(c.unwrapped->error.empty()) << c.unwrapped->error;
  const tof::Measurement& m = c.measurement;
  ASSERT_EQ(m.kind, tof::MeasurementKind::Phasor);
  ASSERT_EQ(m.S, 2);
  EXPECT_EQ(m.noise_sigma, 0.0);  // the minimal sensor adds no noise
  constexpr double kTol = 2e-3;   // 5 std of the sample mean, and the second-order footprint term (1 mm)
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      const std::size_t p = static_cast<std::size_t>(row) * W + col;
      const double r = true_range(col, row, W, H);
      for (std::size_t f = 0; f < 2; ++f) {
        const double fr = rig.frequencies_hz[f];
        EXPECT_NEAR(c.estimates.range[f * P + p], wrapped(r, fr), kTol) << "pixel " << p << " f " << fr;
        // The measurement: M = a exp(-j 2 pi f 2 r / c), so r = -arg(M) c / (4 pi f) mod c / (2 f).
        double phi = -std::arg(std::complex<double>(m.phasors[p * 2 + f]));
        if (phi < 0) phi += 2 * kPi;
        EXPECT_NEAR(phi * kSpeedOfLight / (4 * kPi * fr), wrapped(r, fr), kTol) << "pixel " << p;
      }
      EXPECT_GT(r, kSpeedOfLight / (2 * rig.frequencies_hz[1]));  // 50 MHz alone wraps
      EXPECT_NEAR(c.unwrapped->range_m[p], r, kTol) << "pixel " << p;
      EXPECT_EQ(c.unwrapped->status[p], 0) << "pixel " << p;  // Status::Ok
    }
}

// sigma_M^2 = E|M - M_clean|^2 = (4 / Q^2) sum_q var(c_q), var(c_q) = e_q + read^2 (shot noise of
// the clean electrons plus read noise, docs/sensor.md), averaged over the rig frequencies.
TEST(Capture, MeasurementNoiseSigmaIsTheSensorNoiseModel) {
  const int W = 32, H = 24;
  camera::Rig rig = plane_rig(W, H);
  rig.sensor = lockin_sensor(true);
  const camera::Capture noisy = camera::capture(plane_scene(), rig, {});
  rig.sensor = lockin_sensor(false);
  const camera::Capture clean = camera::capture(plane_scene(), rig, {});
  const std::size_t P = W * H, F = 2, Q = 4;
  const tof::Measurement& m = noisy.measurement;
  ASSERT_EQ(m.noise_sigma_map.size(), P);
  ASSERT_EQ(noisy.frames.clean_e.size(), F * Q * P);
  ASSERT_EQ(clean.frames.noisy_e, noisy.frames.clean_e);  // noise off: the clean electrons
  const double read = rig.sensor->pixel.read_noise_e;
  double err2 = 0, var = 0;
  for (std::size_t p = 0; p < P; ++p) {
    double model = 0;  // mean over f of (4 / Q^2) sum_q (clean e + read^2)
    for (std::size_t f = 0; f < F; ++f) {
      double v = 0;
      for (std::size_t q = 0; q < Q; ++q) v += noisy.frames.clean_e[(f * Q + q) * P + p] + read * read;
      model += 4.0 * v / (Q * Q) / F;
      err2 += std::norm(std::complex<double>(m.phasors[p * F + f]) -
                        std::complex<double>(clean.measurement.phasors[p * F + f])) /
              F;
    }
    ASSERT_GT(model, 1e3);  // thousands of electrons: the shot noise dominates
    // The camera estimates e_q by the measured (noisy) electrons: sum_q e_q ~ 8000 e here, off by
    // ~90 e (std), so sigma is within 0.5 % (std) of the model's; 3 % is 6 std.
    EXPECT_NEAR(m.noise_sigma_map[p], std::sqrt(model), 0.03 * std::sqrt(model)) << "pixel " << p;
    var += m.noise_sigma_map[p] * m.noise_sigma_map[p];
  }
  // The sigma describes the actual noise: the mean squared phasor error over 768 pixels x 2
  // frequencies (exponential per value: relative std 1 / sqrt(1536) = 2.6 %) is sigma^2, 4 std.
  EXPECT_NEAR(err2 / var, 1.0, 0.1);
  EXPECT_GT(m.noise_sigma, 0.0);
}

TEST(Capture, NoiseSeedFixesTheFrames) {
  camera::Rig rig = plane_rig(16, 12);
  rig.sensor = lockin_sensor(true);
  camera::CaptureOptions o;
  o.seed = 7;
  const camera::Capture a = camera::capture(plane_scene(), rig, o);
  const camera::Capture b = camera::capture(plane_scene(), rig, o);
  EXPECT_EQ(a.frames.noisy_e, b.frames.noisy_e);
  EXPECT_EQ(a.frames.frames, b.frames.frames);
  EXPECT_EQ(a.measurement.phasors, b.measurement.phasors);
  EXPECT_EQ(a.measurement.noise_sigma_map, b.measurement.noise_sigma_map);
  // Another seed: other noise draws (the noise, noisy - clean, differs, not only the render).
  o.seed = 8;
  const camera::Capture c = camera::capture(plane_scene(), rig, o);
  ASSERT_EQ(c.frames.noisy_e.size(), a.frames.noisy_e.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.frames.noisy_e.size(); ++i)
    if (a.frames.noisy_e[i] - a.frames.clean_e[i] != c.frames.noisy_e[i] - c.frames.clean_e[i]) ++differ;
  EXPECT_GT(differ, a.frames.noisy_e.size() * 9 / 10);
  // The noise stream is not the renderer's.
  EXPECT_NE(camera::noise_seed(7), 7u);
  EXPECT_NE(camera::noise_seed(7), camera::noise_seed(8));
}

TEST(Capture, ThreadCountDoesNotChangeTheBytes) {
  camera::Rig rig = plane_rig(24, 16);
  rig.sensor = lockin_sensor(true);
  camera::CaptureOptions o;
  o.seed = 3;
  o.threads = 1;
  const camera::Capture a = camera::capture(plane_scene(), rig, o);
  o.threads = 2;
  const camera::Capture b = camera::capture(plane_scene(), rig, o);
  EXPECT_EQ(a.render.phasors, b.render.phasors);
  EXPECT_EQ(a.render.steady, b.render.steady);
  EXPECT_EQ(a.frames.frames, b.frames.frames);
  EXPECT_EQ(a.frames.noisy_e, b.frames.noisy_e);
  EXPECT_EQ(a.estimates.range, b.estimates.range);
  ASSERT_TRUE(a.unwrapped && b.unwrapped);
  EXPECT_EQ(a.unwrapped->range_m, b.unwrapped->range_m);
  EXPECT_EQ(a.unwrapped->status, b.unwrapped->status);
  EXPECT_EQ(a.measurement.phasors, b.measurement.phasors);
  EXPECT_EQ(a.measurement.noise_sigma_map, b.measurement.noise_sigma_map);
}

// The viewpoint: the override beats the rig's camera; without any camera the error names the
// scene; the measurement's errors name the capture's source.
// A rig's yfov_deg is its lens: it replaces the field of view of whichever camera is used, so
// the intrinsics are fy = (H / 2) / tan(yfov / 2) whatever the scene or pose says; the source says so.
TEST(Capture, RigFieldOfViewIsImposedOverAnyCamera) {
  camera::Rig rig = plane_rig(8, 6);
  rig.file = "k.json";
  rig.yfov_deg = 60.0;
  const tof::scene::Scene s = plane_scene();
  camera::CameraSpec pose;
  pose.position = {0, 0, 1};
  pose.yfov_deg = 20.0;
  for (const auto& over : {std::optional<camera::CameraSpec>{}, std::optional<camera::CameraSpec>{pose}}) {
    const camera::Viewpoint v = camera::resolve_viewpoint(s, rig, over, "pose", "/poses/0");
    EXPECT_NEAR(v.camera.yfov, tof::kPi / 3, 1e-15);
    EXPECT_NE(v.camera_source.find("with the field of view of rig k.json"), std::string::npos) << v.camera_source;
    const tof::render::Intrinsics K = tof::render::intrinsics_for(v.camera, 8, 6);
    EXPECT_NEAR(K.fy, 3.0 / std::tan(tof::kPi / 6), 1e-12);
  }
  const nlohmann::json j = camera::rig_to_json(rig);
  EXPECT_EQ(j.at("yfov_deg"), 60.0);
  EXPECT_EQ(camera::rig_from_json(j, "again.json").yfov_deg, 60.0);
  nlohmann::json bad = j;
  bad["yfov_deg"] = 180;
  try {
    camera::rig_from_json(bad, "bad.json");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: /yfov_deg: expected an angle in (0, 180) degrees"),
              std::string::npos)
        << e.what();
  }
}

TEST(Capture, ViewpointAndErrorsNameTheirSource) {
  camera::Rig rig = plane_rig(4, 3);
  rig.file = "r.json";
  const tof::scene::Scene s = plane_scene();
  EXPECT_EQ(camera::resolve_viewpoint(s, rig, std::nullopt).camera_source, "rig r.json");
  camera::CameraSpec spec;
  spec.position = {0, 0, 1};
  EXPECT_EQ(camera::resolve_viewpoint(s, rig, spec, "poses.json", "/poses/0").camera_source, "poses.json");
  EXPECT_EQ(camera::resolve_viewpoint(s, rig, std::nullopt).emitter_source, "camera + baseline");
  rig.camera.reset();
  try {
    camera::resolve_viewpoint(s, rig, std::nullopt);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("plane: ", 0), 0u) << e.what();
  }
  // A frequency the rig allows but the measurement model does not (below 1 Hz).
  rig = plane_rig(4, 3);
  rig.frequencies_hz = {0.5};
  camera::CaptureOptions o;
  o.measurement_source = "out/meta.json";
  try {
    camera::capture(s, rig, o);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()).rfind("out/meta.json: /frequencies_hz/0: expected a frequency", 0), 0u) << e.what();
  }
}

}  // namespace
