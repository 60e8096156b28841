// `tof dataset` and `tof video` end to end through the executable: shards are
// disjoint and their union is the unsharded run byte for byte; a run killed in the middle of an
// item leaves no partial item and a rerun completes the rest; index.jsonl validates against
// docs/schemas/dataset-index.schema.json with an independent validator (python3-jsonschema).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <map>
#include <regex>
#include <thread>

#include <gtest/gtest.h>

#include "tests/cli_util.h"

namespace fs = std::filesystem;
using tof_test::run_shell;
using tof_test::run_tof;

extern char** environ;

namespace {

// Six items over two small scenes, random poses and materials; `spp` per quality.
fs::path write_manifest(const fs::path& dir, int items, int final_spp) {
  fs::create_directories(dir);
  const fs::path m = dir / "manifest.json";
  std::ofstream(m) << R"({
  "name": "test", "seed": 7, "items": )"
                   << items << R"(,
  "scenes": [")" << tof_test::source("scenes/corner.gltf")
                   << R"(", ")" << tof_test::source("scenes/plane.gltf") << R"("],
  "rigs": [")" << tof_test::source("scenes/rigs/quick.json")
                   << R"("],
  "poses": {"sampler": "random", "position_min": [1.2, 0.6, 1.2], "position_max": [2.2, 1.4, 2.2],
            "target_jitter_m": 0.1, "yfov_deg": [40, 60]},
  "materials": {"albedo": [0.2, 0.9], "roughness": [0.3, 1.0]},
  "quality_spp": {"preview": 4, "final": )"
                   << final_spp << R"(}
})";
  return m;
}

// Relative path -> bytes of every file under `root`.
std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> t;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) t[fs::relative(e.path(), root).string()] = tof_test::bytes(e.path());
  return t;
}

int count_rendered(const std::string& output) {
  std::smatch m;
  return std::regex_search(output, m, std::regex("(\\d+) items rendered")) ? std::stoi(m[1]) : -1;
}

}  // namespace

TEST(Dataset, ShardsAreDisjointAndTheirUnionIsTheUnshardedRun) {
  const fs::path dir = tof_test::temp_dir("dataset_shards");
  const fs::path manifest = write_manifest(dir, 7, 16);
  const auto whole = run_tof("dataset " + manifest.string() + " --out " + (dir / "whole").string() + " --threads 2");
  ASSERT_EQ(whole.status, 0) << whole.output;
  EXPECT_EQ(count_rendered(whole.output), 7);
  int total = 0;
  for (int k = 0; k < 3; ++k) {
    const auto r = run_tof("dataset " + manifest.string() + " --out " + (dir / "sharded").string() +
                           " --threads 1 --shard " + std::to_string(k) + "/3");
    ASSERT_EQ(r.status, 0) << r.output;
    // Items i with i mod 3 == k: 0 3 6 | 1 4 | 2 5.
    EXPECT_EQ(count_rendered(r.output), k == 0 ? 3 : 2) << r.output;
    total += count_rendered(r.output);
  }
  EXPECT_EQ(total, 7);  // disjoint and complete
  const auto a = tree(dir / "whole"), b = tree(dir / "sharded");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs between the sharded and unsharded runs";
  }
  // A rerun skips every finished item.
  const auto again = run_tof("dataset " + manifest.string() + " --out " + (dir / "whole").string());
  EXPECT_EQ(count_rendered(again.output), 0) << again.output;
  EXPECT_NE(again.output.find("7 already done"), std::string::npos) << again.output;
  fs::remove_all(dir);
}

TEST(Dataset, KilledMidItemLeavesNoPartialItemAndARerunCompletesTheRest) {
  const fs::path dir = tof_test::temp_dir("dataset_kill");
  // Items of a few hundred milliseconds so the kill lands inside one.
  const fs::path manifest = write_manifest(dir, 3, 600);
  const fs::path out = dir / "killed", ref = dir / "reference";
  const auto r = run_tof("dataset " + manifest.string() + " --out " + ref.string() + " --quality final --threads 1");
  ASSERT_EQ(r.status, 0) << r.output;

  const std::string bin = TOF_BIN, m = manifest.string(), o = out.string();
  const char* argv[] = {bin.c_str(), "dataset", m.c_str(),   "--out", o.c_str(),
                        "--quality", "final",   "--threads", "1",     nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, bin.c_str(), nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  // Wait until item 1 is rendering (its temporary folder exists), then kill without warning.
  const fs::path tmp1 = out / ".item_000001.tmp";
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(tmp1) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const bool caught = fs::exists(tmp1);
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(caught) << "item 1 never started";
  ASSERT_TRUE(WIFSIGNALED(st));
  // Only finished items under final names, each identical to the reference.
  const auto ref_tree = tree(ref);
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    if (n[0] == '.' || n == "manifest.json") continue;
    ASSERT_TRUE(e.is_directory() && n.rfind("item_", 0) == 0) << n;
    EXPECT_NE(n, "item_000001");  // it was killed
    for (const auto& [rel, bytes] : tree(e.path())) EXPECT_TRUE(ref_tree.at(n + "/" + rel) == bytes) << n << "/" << rel;
  }
  const auto rerun = run_tof("dataset " + manifest.string() + " --out " + o + " --quality final --threads 1");
  ASSERT_EQ(rerun.status, 0) << rerun.output;
  EXPECT_GE(count_rendered(rerun.output), 2);  // item 1 and item 2
  EXPECT_FALSE(fs::exists(tmp1));
  const auto done = tree(out);
  EXPECT_EQ(done.size(), ref_tree.size());
  for (const auto& [rel, bytes] : ref_tree) EXPECT_TRUE(done.count(rel) && done.at(rel) == bytes) << rel;
  fs::remove_all(dir);
}

TEST(Dataset, IndexValidatesAgainstItsDocumentedSchema) {
  const fs::path dir = tof_test::temp_dir("dataset_schema");
  const fs::path manifest = write_manifest(dir, 4, 16);
  const auto r = run_tof("dataset " + manifest.string() + " --out " + (dir / "d").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string check = "/usr/bin/python3 " + tof_test::source("tools/dataset/check_index.py") + " ";
  const auto ok = run_shell(check + (dir / "d").string() + " --items 4");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_EQ(ok.output, "4\n");
  // The validator rejects a line without intrinsics (so the test above can fail).
  const fs::path idx = dir / "d" / "index.jsonl";
  std::string text = tof_test::bytes(idx);
  const std::size_t at = text.find("\"intrinsics\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "\"intrinsicz\"");
  std::ofstream(idx, std::ios::trunc) << text;
  const auto bad = run_shell(check + (dir / "d").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("index.jsonl:1"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

// Training items: the default outputs are the camera's DN frames, depth and mask; noise_draws
// draws the sensor noise N times over one render (so the draws share the clean signal: without
// noise they are identical, and with it their mean is nearer the clean frames than one draw is,
// by about sqrt(N)); the split gives round(f N) items per part, the same for every shard.
TEST(Dataset, NoiseDrawsOutputsAndSplit) {
  const fs::path dir = tof_test::temp_dir("dataset_draws");
  fs::create_directories(dir);
  auto manifest = [&](const std::string& name, const std::string& extra) {
    const fs::path m = dir / (name + ".json");
    std::ofstream(m) << R"({"name": ")" << name << R"(", "seed": 4, "items": 4, "scenes": [")"
                     << tof_test::source("scenes/plane.gltf") << R"("], "rigs": [")"
                     << tof_test::source("scenes/rigs/kinect-v2.json") << R"("], "quality_spp": {"preview": 1},)"
                     << extra << "}";
    return m;
  };
  // Kinect v2 at 512x424 would take a while: the plane at 1 spp keeps it short.
  const fs::path m1 = manifest(
      "draws", R"("noise_draws": 6, "outputs": ["frames_dn", "frames_flat", "frames_clean", "depth_gt", "mask"],
      "split": {"train": 0.5, "val": 0.25, "test": 0.25, "seed": 9})");
  const auto r = run_tof("dataset " + m1.string() + " --out " + (dir / "d").string() + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("noise draws: 6 per render"), std::string::npos) << r.output;
  const std::string check = "/usr/bin/python3 " + tof_test::source("tests/dataset/check_draws.py") + " " +
                            (dir / "d").string() + " 6 test,train,train,val";
  const auto c = run_shell(check);
  EXPECT_EQ(c.status, 0) << c.output;
  std::printf("%s", c.output.c_str());
  // Without noise the draws are the same frames: the render is shared, only the noise is drawn.
  const fs::path m2 = manifest("quiet", R"("noise_draws": 3, "noise": {"enabled": false})");
  ASSERT_EQ(run_tof("dataset " + m2.string() + " --out " + (dir / "q").string() + " --threads 2").status, 0);
  const auto q =
      run_shell("/usr/bin/python3 -c \"import numpy as np; f = np.load('" + (dir / "q").string() +
                "/item_000000/frames_dn.npy'); assert f.shape[0] == 3 and (f == f[0]).all() and f.max() > 0\"");
  EXPECT_EQ(q.status, 0) << q.output;
  // An unknown output is refused by its JSON pointer before any render.
  const fs::path m3 = manifest("bad", R"("outputs": ["frames_dn", "depth"])");
  const auto b = run_tof("dataset " + m3.string() + " --out " + (dir / "b").string());
  EXPECT_NE(b.status, 0);
  EXPECT_NE(b.output.find("bad.json: /outputs/1: unknown array \"depth\""), std::string::npos) << b.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "item_000000"));
  fs::remove_all(dir);
}

TEST(Dataset, ManifestErrorsNameTheFileAndPointer) {
  const fs::path dir = tof_test::temp_dir("dataset_errors");
  fs::create_directories(dir);
  const fs::path m = dir / "bad.json";
  std::ofstream(m) << R"({"scenes": [")" << tof_test::source("scenes/plane.gltf") << R"("], "rigs": [")"
                   << tof_test::source("scenes/rigs/quick.json") << R"("], "poses": {"sampler": "orbit"}})";
  const auto r = run_tof("dataset " + m.string() + " --out " + (dir / "d").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("bad.json: /poses/sampler: expected one of scene, list, random"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "d"));
  const fs::path good = write_manifest(dir / "good", 2, 16);
  const auto s = run_tof("dataset " + good.string() + " --out " + (dir / "d").string() + " --shard 3/3");
  EXPECT_NE(s.status, 0);
  EXPECT_NE(s.output.find("--shard 3/3"), std::string::npos) << s.output;
  fs::remove_all(dir);
}
