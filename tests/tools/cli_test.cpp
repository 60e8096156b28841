// End-to-end runs of the `tof` executable: outputs read back by numpy (an independent
// reader), range against ground truth, failures that leave nothing behind.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/cli_util.h"
#include "tools/io/npy.h"

namespace fs = std::filesystem;

namespace {

using tof_test::CliRun;
using tof_test::temp_dir;
CliRun run(const std::string& args) { return tof_test::run_tof(args); }

std::string scene(const std::string& name) { return tof_test::source("scenes/" + name); }

bool have_numpy() { return std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") == 0; }

TEST(Cli, HelpEverywhere) {
  for (const char* sub : {"", "render ", "eval ", "solve ", "calibrate ", "bench ", "bench render ", "bench solvers ",
                          "video ", "streak ", "dataset "}) {
    const CliRun r = run(std::string(sub) + "--help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << r.output;
  }
}

TEST(Cli, RenderPlaneWritesTheDocumentedFiles) {
  const fs::path out = temp_dir("plane");
  const CliRun r = run("render " + scene("plane.gltf") +
                       " --width 24 --height 16 --spp 4 --frequencies 20e6,30e6 --transient "
                       "--seed 3 --out " +
                       out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f :
       {"meta.json", "phasors.npy", "steady.npy", "transient.npy", "frames.npy", "range_est.npy", "range_gt.npy",
        "depth_gt.npy", "distance_gt.npy", "steady.exr", "frames.exr", "range.exr", "phasors.exr"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  if (have_numpy()) {
    const std::string check =
        "/usr/bin/python3 " + std::string(TOF_SOURCE_DIR) + "/tests/tools/check_render_outputs.py " + out.string();
    EXPECT_EQ(std::system(check.c_str()), 0);
  }
  // A single plane has no inter-reflection, so the frames hold one return per pixel, spread
  // over the pixel's footprint. The four-bucket phase of a sum of positively weighted phasors
  // lies within the hull of their phases, so the estimate lies within the ranges the footprint
  // covers: gt +- half the range step to the neighbouring pixel centres (we allow the full step).
  const auto est = tof::io::read_npy((out / "range_est.npy").string()).as<float>();
  const auto gt = tof::io::read_npy((out / "range_gt.npy").string()).as<float>();
  const int W = 24, H = 16;
  int checked = 0;
  for (int y = 1; y + 1 < H; ++y)
    for (int x = 1; x + 1 < W; ++x) {
      const float g = gt[y * W + x];
      float step = 0;
      bool all_hit = g > 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const float n = gt[(y + dy) * W + x + dx];
          all_hit = all_hit && n > 0;
          step = std::max(step, std::abs(n - g));
        }
      if (!all_hit) continue;
      ++checked;
      EXPECT_NEAR(est[y * W + x], g, step + 1e-5f) << "pixel " << x << "," << y;
    }
  EXPECT_GT(checked, (W - 2) * (H - 2) / 2);
  const CliRun e = run("eval " + out.string());
  EXPECT_EQ(e.status, 0) << e.output;
  EXPECT_NE(e.output.find("RMSE"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "eval.csv"));
  fs::remove_all(out);
}

// The sparse histogram (only the bins that hold light) and the dense transient.npy of the same
// run hold the same numbers bin for bin, and each pixel's bins sum to its steady value.
TEST(Cli, SparseTransientEqualsDenseBinForBin) {
  const fs::path out = temp_dir("sparse");
  const CliRun r = run(
      "render " + scene("cornell-corner.gltf") + " --rig " + tof_test::source("scenes/rigs/cornell-corner.json") +
      " --width 20 --height 16 --spp 8 --transient --transient-format both --t-start 0 --seed 2 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const tof::io::NpyArray dense = tof::io::read_npy((out / "transient.npy").string());
  const auto d = dense.as<float>();
  const auto off = tof::io::read_npy((out / "transient_offsets.npy").string()).as<std::uint64_t>();
  const auto bins = tof::io::read_npy((out / "transient_bins.npy").string()).as<std::uint32_t>();
  const auto vals = tof::io::read_npy((out / "transient_values.npy").string()).as<float>();
  const auto steady = tof::io::read_npy((out / "steady.npy").string()).as<float>();
  ASSERT_EQ(dense.shape.size(), 4u);
  const std::size_t C = dense.shape[0], P = dense.shape[1] * dense.shape[2], T = dense.shape[3];
  ASSERT_EQ(off.size(), P + 1);
  ASSERT_EQ(vals.size(), bins.size() * C);
  std::vector<float> expanded(C * P * T, 0.0f);
  for (std::size_t p = 0; p < P; ++p)
    for (std::uint64_t i = off[p]; i < off[p + 1]; ++i) {
      ASSERT_LT(bins[i], T);
      if (i > off[p]) {
        ASSERT_GT(bins[i], bins[i - 1]) << "pixel " << p;
      }
      for (std::size_t c = 0; c < C; ++c) expanded[(c * P + p) * T + bins[i]] = vals[i * C + c];
    }
  EXPECT_EQ(expanded, d);
  std::size_t lit = 0;
  for (std::size_t c = 0; c < C; ++c)
    for (std::size_t p = 0; p < P; ++p) {
      double sum = 0;
      for (std::size_t t = 0; t < T; ++t) sum += d[(c * P + p) * T + t];
      EXPECT_NEAR(sum, steady[c * P + p], 1e-5 * steady[c * P + p] + 1e-12) << "channel " << c << " pixel " << p;
      lit += steady[c * P + p] > 0;
    }
  EXPECT_GT(lit, P);                  // several channels hold light: the comparison is not vacuous
  EXPECT_LT(bins.size(), P * T / 4);  // and the sparse rows are sparse
  fs::remove_all(out);
}

TEST(Cli, FourBucketRangeOnANoiseFreePlaneIsExact) {
  // scenes/plane.gltf: a Lambertian plane z = 0 (4 x 4 m). A camera at (0.3, -0.2, 2) with a
  // 0.05 degree field of view sees a footprint under 1 mm wide, over which the range varies by
  // < 1e-7 m, so the four-bucket range of the frames must equal the ground-truth range L/2 to
  // 1e-6 m, with the emitter at the camera and offset by a 5 cm baseline. Below
  // c/2f = 7.49 m at 20 MHz, so no wrapping.
  for (const char* baseline : {"0,0,0", "0.05,0.02,0"}) {
    const fs::path out = temp_dir("exact");
    const CliRun r = run("render " + scene("plane.gltf") +
                         " --width 3 --height 3 --spp 16 --max-bounces 1 --frequencies 20e6 --no-exr"
                         " --camera-position 0.3,-0.2,2 --camera-target 0.3,-0.2,0 --yfov 0.05 --baseline " +
                         baseline + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const auto est = tof::io::read_npy((out / "range_est.npy").string()).as<float>();
    const auto gt = tof::io::read_npy((out / "range_gt.npy").string()).as<float>();
    ASSERT_EQ(gt.size(), 9u);
    for (int i = 0; i < 9; ++i) {
      EXPECT_NEAR(est[i], gt[i], 1e-6) << baseline << " pixel " << i;
      EXPECT_GT(gt[i], 1.99f);
    }
    fs::remove_all(out);
  }
}

TEST(Cli, SolveReadsACameraMeasurementPair) {
  // A 2x3 frame of two returns each, written in the documented measurements.npy/.json form
  // from the docs/conventions.md model M(f) = sum a_k exp(-j 4 pi f r_k / c); matrix pencil with
  // K = 2 must find both ranges (noise-free: to 1e-5 m, float32 data).
  const fs::path d = temp_dir("meas");
  fs::create_directories(d);
  const int H = 2, W = 3, F = 11;
  std::vector<double> freqs;
  for (int n = 0; n < F; ++n) freqs.push_back(10e6 + n * 10e6);
  std::vector<std::complex<float>> m(H * W * F);
  auto r1 = [](int i) { return 0.5 + 0.1 * i; };
  auto r2 = [](int i) { return 3.0 + 0.2 * i; };
  for (int i = 0; i < H * W; ++i)
    for (int n = 0; n < F; ++n) {
      const double w = 4 * 3.14159265358979323846 * freqs[n] / 299792458.0;
      const std::complex<double> v =
          1.0 * std::polar(1.0, -w * r1(i)) + std::complex<double>(0.2, 0.3) * std::polar(1.0, -w * r2(i));
      m[i * F + n] = std::complex<float>(v);
    }
  tof::io::write_npy((d / "measurements.npy").string(), {2, 3, static_cast<std::size_t>(F)}, m);
  {
    std::ofstream j(d / "measurements.json");
    j << R"({"kind": "phasor", "frequencies_hz": [)";
    for (int n = 0; n < F; ++n) j << (n ? "," : "") << freqs[n];
    j << "]}";
  }
  const fs::path out = d / "solved";
  const CliRun r = run("solve " + d.string() + " --method mpencil --K 2 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto ranges = tof::io::read_npy((out / "ranges.npy").string());
  ASSERT_EQ(ranges.shape, (std::vector<std::size_t>{2, 3, 2}));
  const auto rv = ranges.as<float>();
  const auto status = tof::io::read_npy((out / "status.npy").string()).as<std::uint8_t>();
  for (int i = 0; i < H * W; ++i) {
    EXPECT_NEAR(rv[i * 2], r1(i), 1e-5) << i;
    EXPECT_NEAR(rv[i * 2 + 1], r2(i), 1e-5) << i;
    EXPECT_EQ(status[i], 0) << i;
  }
  EXPECT_TRUE(fs::exists(out / "solve.json"));
  // A wrong kind names its JSON pointer; an unknown method lists the valid ones.
  { std::ofstream(d / "measurements.json") << R"({"kind": "phasors", "frequencies_hz": [1e7]})"; }
  const CliRun bad = run("solve " + d.string() + " --out " + (d / "x").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("measurements.json: /kind"), std::string::npos) << bad.output;
  const CliRun bm = run("solve " + d.string() + " --method music --out " + (d / "x").string());
  EXPECT_NE(bm.status, 0);
  EXPECT_NE(bm.output.find("mpencil"), std::string::npos) << bm.output;
  EXPECT_FALSE(fs::exists(d / "x" / "solve.json"));
  fs::remove_all(d);
}

TEST(Cli, SensorRigWritesNoisyAndCleanFrames) {
  // kinect-v2 (scenes/rigs/kinect-v2.json): 3 frequencies x 3 phase steps, noise on. frames.npy
  // holds DN, frames_clean.npy the noise-free electrons; the same seed gives the same bytes
  // at any thread count (render and noise are seeded), another seed different frames.
  const fs::path a = temp_dir("kv2a"), b = temp_dir("kv2b"), c = temp_dir("kv2c");
  const std::string common = "render " + scene("plane.gltf") + " --rig " + std::string(TOF_SOURCE_DIR) +
                             "/scenes/rigs/kinect-v2.json --width 16 --height 12 --spp 4 --no-exr ";
  ASSERT_EQ(run(common + "--seed 5 --threads 1 --out " + a.string()).status, 0);
  ASSERT_EQ(run(common + "--seed 5 --threads 2 --out " + b.string()).status, 0);
  ASSERT_EQ(run(common + "--seed 6 --out " + c.string()).status, 0);
  const auto fa = tof::io::read_npy((a / "frames.npy").string());
  EXPECT_EQ(fa.shape, (std::vector<std::size_t>{3, 3, 12, 16}));
  for (const char* f : {"frames_clean.npy", "frames_electrons.npy", "saturation.npy", "saturation_mask.npy"})
    EXPECT_TRUE(fs::exists(a / f)) << f;
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_EQ(bytes(a / "frames.npy"), bytes(b / "frames.npy"));
  EXPECT_EQ(bytes(a / "frames_clean.npy"), bytes(b / "frames_clean.npy"));
  EXPECT_NE(bytes(a / "frames_electrons.npy"), bytes(c / "frames_electrons.npy"));
  if (have_numpy()) {
    const std::string check =
        "/usr/bin/python3 " + std::string(TOF_SOURCE_DIR) + "/tests/tools/check_render_outputs.py " + a.string();
    EXPECT_EQ(std::system(check.c_str()), 0);
  }
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(Cli, SameSeedSameBytesAtAnyThreadCount) {
  const fs::path a = temp_dir("t1"), b = temp_dir("t2");
  const std::string common = "render " + scene("corner.gltf") + " --width 16 --height 12 --spp 4 --no-exr --seed 9 ";
  ASSERT_EQ(run(common + "--threads 1 --out " + a.string()).status, 0);
  ASSERT_EQ(run(common + "--threads 2 --out " + b.string()).status, 0);
  for (const char* f : {"phasors.npy", "steady.npy", "frames.npy", "range_est.npy"}) {
    std::ifstream fa(a / f, std::ios::binary), fb(b / f, std::ios::binary);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// EXR headers carried OpenImageIO's wall-clock capDate, so `"exr": true` dataset items were not
// byte-reproducible. Two renders a second apart must give identical EXR bytes.
TEST(Cli, SameSeedSameExrBytes) {
  const fs::path a = temp_dir("e1"), b = temp_dir("e2");
  const std::string common = "render " + scene("plane.gltf") + " --width 8 --height 6 --spp 1 --seed 4 ";
  ASSERT_EQ(run(common + "--out " + a.string()).status, 0);
  ::sleep(1);  // a clock stamp would differ (the second resolution of capDate); no time is asserted
  ASSERT_EQ(run(common + "--out " + b.string()).status, 0);
  for (const char* f : {"steady.exr", "frames.exr", "range.exr", "phasors.exr"}) {
    std::ifstream fa(a / f, std::ios::binary), fb(b / f, std::ios::binary);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_FALSE(sa.str().empty()) << f;
    EXPECT_EQ(sa.str(), sb.str()) << f;
    EXPECT_EQ(sa.str().find("capDate"), std::string::npos) << f;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Cli, BadSceneFailsCleanlyAndLeavesNothing) {
  const fs::path d = temp_dir("bad");
  fs::create_directories(d);
  {
    std::ofstream(d / "broken.gltf")
        << R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}], "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]})";
  }
  const fs::path out = d / "out";
  const CliRun r = run("render " + (d / "broken.gltf").string() + " --out " + out.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("broken.gltf"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/meshes/0/primitives/0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "meta.json"));
  // A bad rig names its JSON pointer.
  { std::ofstream(d / "rig.json") << R"({"frequencies_hz": [2e7, "fast"]})"; }
  const CliRun q =
      run("render " + scene("plane.gltf") + " --rig " + (d / "rig.json").string() + " --out " + out.string());
  EXPECT_NE(q.status, 0);
  EXPECT_NE(q.output.find("/frequencies_hz/1"), std::string::npos) << q.output;
  EXPECT_FALSE(fs::exists(out / "meta.json"));
  fs::remove_all(d);
}

}  // namespace

// --noise-target through the CLI: meta.json records the passes and the final spp, the samples
// in stats match it, a target met on corner.gltf's total channel is reported, and the noise
// knobs without the target are refused naming the options.
TEST(Cli, NoiseTargetRecordsItsPassesInMeta) {
  const fs::path dir = tof_test::temp_dir("noise_target");
  const auto r = tof_test::run_tof("render " + tof_test::source("scenes/corner.gltf") +
                                   " --width 24 --height 18 --spp 4 --bins 32 --noise-target 0.3 --noise-channel total"
                                   " --noise-window-bins 2 --threads 2 --out " +
                                   (dir / "r").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("noise target 0.3 of total (2-bin windows, 90 th percentile) reached"), std::string::npos)
      << r.output;
  const auto meta = tof_test::read_json(dir / "r" / "meta.json");
  const auto& nt = meta["noise_target"];
  ASSERT_TRUE(nt.is_object()) << meta.dump(1);
  EXPECT_TRUE(nt["reached"].get<bool>());
  EXPECT_EQ(nt["stop"], "target");
  EXPECT_LE(nt["noise"].get<double>(), 0.3);
  EXPECT_EQ(nt["window_bins"], 2);
  ASSERT_GE(nt["passes"].size(), 1u);
  EXPECT_EQ(nt["passes"].back()["spp"], nt["spp"]);
  EXPECT_EQ(meta["spp"], nt["spp"]);
  EXPECT_EQ(meta["stats"]["samples"].get<long long>(), 24LL * 18 * nt["spp"].get<long long>());
  EXPECT_TRUE(fs::exists(dir / "r" / "transient.npy"));  // the target turns the histogram on

  const auto bad = tof_test::run_tof("render " + tof_test::source("scenes/corner.gltf") +
                                     " --width 8 --height 6 --max-spp 64 --out " + (dir / "bad").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("go with --noise-target"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  const auto zero = tof_test::run_tof("render " + tof_test::source("scenes/corner.gltf") +
                                      " --width 8 --height 6 --noise-target 0 --out " + (dir / "zero").string());
  EXPECT_NE(zero.status, 0);
  EXPECT_NE(zero.output.find("--noise-target: noise target: relative_noise must be in (0, 10)"), std::string::npos)
      << zero.output;
  fs::remove_all(dir);
}
