// `tof dataset`: synthetic multipath datasets from a JSON manifest
// (docs/formats.md "Dataset manifest" and "Dataset folder").
//
// Contract:
//  - item i is a pure function of (manifest, i): its scene, rig, pose, material draw and
//    render/noise seeds come from a counter-based hash of (manifest seed, i), never from the order
//    in which items run, so shards (i mod n == k) are disjoint and their union is the unsharded
//    run, file for file and byte for byte;
//  - an item is rendered into a temporary folder and renamed to item_NNNNNN when complete; a
//    rerun skips finished items and deletes temporary folders left by killed runs;
//  - index.jsonl lists every finished item (one JSON object per line, ordered by index), rebuilt
//    atomically at the end of every run (and by --index-only).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "camera/rig.h"

namespace tof::app {

struct PoseSampler {
  enum class Kind { Scene, List, Random } kind = Kind::Scene;  // Scene: the scene's (or rig's) camera
  std::vector<camera::CameraSpec> list;                        // List: item i uses list[i mod size]
  glm::dvec3 position_min{0.0}, position_max{0.0};             // Random: uniform in this box
  std::optional<glm::dvec3> target;                            // Random: default = scene bounds centre
  double target_jitter_m = 0;                                  // uniform in a cube of this half-width
  double yfov_deg_min = 50, yfov_deg_max = 50;
};

struct MaterialRandomization {
  bool albedo = false, roughness = false;
  double albedo_min = 0, albedo_max = 1;        // each base-colour channel uniform in [min, max]
  double roughness_min = 0, roughness_max = 1;  // perceptual roughness uniform in [min, max]
};

struct NoiseOverride {
  std::optional<bool> enabled;       // the rig sensor's noise switch
  std::optional<double> exposure_s;  // per phase image / code sample
  std::optional<double> read_noise_e;
};

// Upper bound on a manifest's item count (docs/datasets.md): more is a typo, not a dataset.
inline constexpr int kMaxItems = 1000000;

struct Manifest {
  std::string file;  // where it was read from; scene and rig paths are relative to its folder
  std::string name = "dataset";
  std::uint64_t seed = 1;
  int items = 1;
  std::vector<std::string> scenes, rigs;  // resolved paths
  PoseSampler poses;
  MaterialRandomization materials;
  NoiseOverride noise;
  std::string quality = "preview";  // a key of spp
  std::vector<std::pair<std::string, int>> spp{{"preview", 16}, {"final", 256}};
  bool transient = false;  // store transient.npy, cropped to the bins holding light
  bool exr = false;        // also the EXR files of `tof render`
  // The arrays each item stores (RenderJob::outputs names); empty: every array of a render
  // folder ("outputs": "all"). Default: frames_dn (frames when a rig has no sensor), depth_gt, mask.
  std::vector<std::string> outputs;
  int noise_draws = 1;  // sensor noise draws of each item's one render (frames_dn's leading axis)
  // Deterministic train / val / test split (fractions summing to 1, by a seeded permutation of
  // the item indices); absent: no split in the index.
  struct Split {
    double train = 0, val = 0, test = 0;
    std::uint64_t seed = 0;
  };
  std::optional<Split> split;
};

// The split of every item ("train", "val" or "test", by index) under m.split; empty without a split.
std::vector<std::string> item_splits(const Manifest& m);

// Reads and validates a manifest. Errors name the file and JSON pointer; unknown keys are errors.
Manifest load_manifest(const std::string& path);
nlohmann::json manifest_to_json(const Manifest& m);

// What item `index` is: chosen deterministically from (manifest seed, index).
struct ItemPlan {
  int index = 0;
  std::string scene, rig;
  std::optional<camera::CameraSpec> camera;  // nullopt: the scene's camera (PoseSampler::Scene)
  std::uint64_t render_seed = 0;
  std::uint64_t material_seed = 0;
};
ItemPlan plan_item(const Manifest& m, int index);

struct Shard {
  int index = 0, count = 1;  // items with i mod count == index
};
Shard parse_shard(const std::string& text);  // "k/n", 0 <= k < n; throws naming the option

struct DatasetOptions {
  std::string out_dir;
  Shard shard;
  int threads = 0;
  std::optional<std::string> quality;  // beats the manifest's
  bool index_only = false;             // rebuild index.jsonl from the finished items only
};

struct DatasetSummary {
  int planned = 0, rendered = 0, skipped = 0;
  int indexed = 0;  // lines of index.jsonl (finished items of every shard)
  double seconds = 0;
  long peak_rss_kb = 0;       // getrusage ru_maxrss of this process
  double render_seconds = 0;  // the items' captures (render + sensor), summed
  double draw_seconds = 0;    // their further noise draws (noise_draws - 1 each), summed
};

using DatasetProgressFn = std::function<void(int done, int total, double seconds)>;

DatasetSummary run_dataset(const Manifest& m, const DatasetOptions& o, const DatasetProgressFn& progress);

// "item_000042", and ".item_000042.tmp" where it renders
std::string item_name(int index);
std::string temp_item_name(int index);

}  // namespace tof::app
