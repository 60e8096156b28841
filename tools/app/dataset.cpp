#include "tools/app/dataset.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "sim/render/rng.h"
#include "sim/scene/gltf_loader.h"
#include "tof/json_fields.h"
#include "tof/rng.h"
#include "tools/app/render_job.h"
#include "tools/io/atomic_file.h"

namespace tof::app {
namespace fs = std::filesystem;

namespace {

// Random streams of one item (render::SampleStream keyed by manifest seed, item index, stream).
enum Stream : std::uint64_t { kChoice = 1, kPose = 2, kMaterials = 3, kRenderSeed = 4 };

double uniform(const Manifest& m, int index, Stream s, std::uint64_t dim) {
  return render::SampleStream(m.seed, static_cast<std::uint64_t>(index), s).get(dim);
}

std::uint64_t seed_bits(const Manifest& m, int index, Stream s) {
  return tof::mix64(m.seed ^ tof::mix64(static_cast<std::uint64_t>(index) * kGolden64 + s));
}

double lerp(double a, double b, double u) { return a + (b - a) * u; }

std::string resolve(const std::string& manifest, const std::string& p) {
  const fs::path q(p);
  return q.is_absolute() ? p : (fs::path(manifest).parent_path() / q).lexically_normal().string();
}

void range_field(json::Fields& f, const std::string& key, double& lo, double& hi, double min, double max, bool& set) {
  std::vector<double> v;
  if (!f.get(key, v)) return;
  if (v.size() != 2 || !(v[0] >= min && v[1] <= max && v[0] <= v[1]))
    f.fail(key, "expected [lo, hi] with " + std::to_string(min) + " <= lo <= hi <= " + std::to_string(max));
  lo = v[0];
  hi = v[1];
  set = true;
}

CameraSpec camera_field(json::Fields& f) {
  CameraSpec c;
  c.position = vec3_field(f, "position", c.position);
  c.target = vec3_field(f, "target", c.target);
  c.up = vec3_field(f, "up", c.up);
  f.get("yfov_deg", c.yfov_deg);
  if (!(c.yfov_deg > 0 && c.yfov_deg < 180)) f.fail("yfov_deg", "expected an angle in (0, 180) degrees");
  f.finish();
  return c;
}

nlohmann::json vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// Per-material random albedo and roughness (docs/formats.md "Dataset manifest").
void randomize_materials(scene::Scene& s, const Manifest& m, int index) {
  const MaterialRandomization& r = m.materials;
  if (!r.albedo && !r.roughness) return;
  std::uint64_t dim = 0;
  for (scene::Material& mat : s.materials) {
    for (int c = 0; c < 3; ++c) {
      const double u = uniform(m, index, kMaterials, dim++);
      if (r.albedo) mat.base_color[c] = static_cast<float>(lerp(r.albedo_min, r.albedo_max, u));
    }
    const double u = uniform(m, index, kMaterials, dim++);
    if (r.roughness) mat.roughness = static_cast<float>(lerp(r.roughness_min, r.roughness_max, u));
  }
}

}  // namespace

std::string item_name(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "item_%06d", index);
  return buf;
}

std::string temp_item_name(int index) {
  char buf[40];
  std::snprintf(buf, sizeof buf, ".item_%06d.tmp", index);
  return buf;
}

// "outputs": a list of array names, or "all"; absent: the training default (docs/datasets.md),
// frames in DN when every rig has a sensor.
void read_outputs(json::Fields& f, const nlohmann::json& j, bool all_rigs_have_sensors, Manifest& m) {
  if (!j.contains("outputs")) {
    m.outputs = {all_rigs_have_sensors ? "frames_dn" : "frames", "depth_gt", "mask"};
  } else if (j.at("outputs").is_string()) {
    std::string all;
    f.get("outputs", all);
    if (all != "all") f.fail("outputs", "expected \"all\" or a list of array names, got \"" + all + "\"");
  } else {
    f.get("outputs", m.outputs);
    if (m.outputs.empty()) f.fail("outputs", "expected at least one array name (or \"all\")");
    for (std::size_t i = 0; i < m.outputs.size(); ++i)
      if (std::find(output_names().begin(), output_names().end(), m.outputs[i]) == output_names().end())
        f.fail("outputs", i,
               "unknown array \"" + m.outputs[i] + "\" (known: " + fmt::format("{}", fmt::join(output_names(), ", ")) +
                   ")");
  }
  if (m.transient && !m.outputs.empty() &&
      std::find(m.outputs.begin(), m.outputs.end(), "transient") == m.outputs.end())
    m.outputs.push_back("transient");
}

Manifest load_manifest(const std::string& path) {
  const nlohmann::json j = json::read_file(path);
  json::Fields f(j, path);
  Manifest m;
  m.file = path;
  f.get("name", m.name);
  f.get("seed", m.seed);
  f.get_int("items", m.items, 1);
  if (m.items > kMaxItems)
    f.fail("items", "expected an integer in [1, " + std::to_string(kMaxItems) + "], got " + std::to_string(m.items));
  f.require("scenes", m.scenes);
  f.require("rigs", m.rigs);
  if (m.scenes.empty()) f.fail("scenes", "expected at least one glTF scene");
  if (m.rigs.empty()) f.fail("rigs", "expected at least one rig file");
  for (std::size_t i = 0; i < m.scenes.size(); ++i) {
    m.scenes[i] = resolve(path, m.scenes[i]);
    if (!fs::is_regular_file(m.scenes[i])) f.fail("scenes", i, "no such file: " + m.scenes[i]);
  }
  // Each rig read once (errors name the rig file and pointer); the checks below need only
  // whether it has a sensor.
  std::vector<std::string> sensorless;
  for (std::size_t i = 0; i < m.rigs.size(); ++i) {
    m.rigs[i] = resolve(path, m.rigs[i]);
    if (!fs::is_regular_file(m.rigs[i])) f.fail("rigs", i, "no such file: " + m.rigs[i]);
    if (!load_rig(m.rigs[i]).sensor) sensorless.push_back(m.rigs[i]);
  }
  if (auto p = f.object("poses")) {
    p->get_enum("sampler", m.poses.kind,
                {{"scene", PoseSampler::Kind::Scene},
                 {"list", PoseSampler::Kind::List},
                 {"random", PoseSampler::Kind::Random}});
    if (const nlohmann::json* list = p->raw("list")) {
      if (!list->is_array() || list->empty()) p->fail("list", "expected a non-empty array of camera objects");
      for (std::size_t i = 0; i < list->size(); ++i) {
        json::Fields c((*list)[i], path, p->pointer("list") + "/" + std::to_string(i));
        m.poses.list.push_back(camera_field(c));
      }
    }
    m.poses.position_min = vec3_field(*p, "position_min", m.poses.position_min);
    m.poses.position_max = vec3_field(*p, "position_max", m.poses.position_max);
    if (p->has("target")) m.poses.target = vec3_field(*p, "target", glm::dvec3(0.0));
    p->get_checked(
        "target_jitter_m", m.poses.target_jitter_m, [](double v) { return v >= 0; }, "a distance >= 0");
    bool fov = false;
    range_field(*p, "yfov_deg", m.poses.yfov_deg_min, m.poses.yfov_deg_max, 1, 179, fov);
    if (m.poses.kind == PoseSampler::Kind::List && m.poses.list.empty())
      p->fail("list", "sampler \"list\" needs a list of cameras");
    if (m.poses.kind == PoseSampler::Kind::Random &&
        !(m.poses.position_min.x <= m.poses.position_max.x && m.poses.position_min.y <= m.poses.position_max.y &&
          m.poses.position_min.z <= m.poses.position_max.z))
      p->fail("position_max", "expected position_min <= position_max in x, y and z");
    p->finish();
  }
  if (auto r = f.object("materials")) {
    range_field(*r, "albedo", m.materials.albedo_min, m.materials.albedo_max, 0, 1, m.materials.albedo);
    range_field(*r, "roughness", m.materials.roughness_min, m.materials.roughness_max, 0, 1, m.materials.roughness);
    r->finish();
  }
  if (auto n = f.object("noise")) {
    bool e = true;
    if (n->get("enabled", e)) m.noise.enabled = e;
    double v = 0;
    if (n->get_checked(
            "exposure_s", v, [](double x) { return x > 0; }, "a time > 0 s"))
      m.noise.exposure_s = v;
    if (n->get_checked(
            "read_noise_e", v, [](double x) { return x >= 0; }, "electrons >= 0"))
      m.noise.read_noise_e = v;
    n->finish();
    if (!sensorless.empty())
      f.fail("noise", "rig " + sensorless[0] + " has no \"sensor\" object, so there is no noise chain to set");
  }
  if (auto q = f.object("quality_spp")) {
    m.spp.clear();
    for (const auto& [k, v] : j.at("quality_spp").items()) {
      int spp = 0;
      q->get_int(k, spp, 1);
      m.spp.emplace_back(k, spp);
    }
  }
  f.get("quality", m.quality);
  if (std::none_of(m.spp.begin(), m.spp.end(), [&](const auto& p) { return p.first == m.quality; }))
    f.fail("quality", "expected a key of quality_spp, got \"" + m.quality + "\"");
  f.get("transient", m.transient);
  f.get("exr", m.exr);
  read_outputs(f, j, sensorless.empty(), m);
  f.get_int("noise_draws", m.noise_draws, 1);
  if (m.noise_draws > kMaxNoiseDraws)
    f.fail("noise_draws",
           "expected an integer in [1, " + std::to_string(kMaxNoiseDraws) + "], got " + std::to_string(m.noise_draws));
  if (m.noise_draws > 1 && !m.outputs.empty() &&
      std::find(m.outputs.begin(), m.outputs.end(), "frames_dn") == m.outputs.end())
    f.fail("noise_draws", "the draws are stored in frames_dn, which outputs does not list");
  if (m.noise_draws > 1 && !sensorless.empty())
    f.fail("noise_draws", "rig " + sensorless[0] + " has no \"sensor\" object: there is no noise to draw");
  if (auto s = f.object("split")) {
    Manifest::Split sp;
    for (auto [key, v] : {std::pair{"train", &sp.train}, std::pair{"val", &sp.val}, std::pair{"test", &sp.test}})
      s->get_checked(
          key, *v, [](double x) { return x >= 0 && x <= 1; }, "a fraction in [0, 1]");
    s->get("seed", sp.seed);
    if (std::abs(sp.train + sp.val + sp.test - 1.0) > 1e-9)
      s->fail("test", "expected train + val + test = 1, got " + fmt::format("{}", sp.train + sp.val + sp.test));
    s->finish();
    m.split = sp;
  }
  f.finish();
  return m;
}

nlohmann::json manifest_to_json(const Manifest& m) {
  nlohmann::json j = {{"name", m.name}, {"seed", m.seed},       {"items", m.items},         {"scenes", m.scenes},
                      {"rigs", m.rigs}, {"quality", m.quality}, {"transient", m.transient}, {"exr", m.exr}};
  nlohmann::json spp = nlohmann::json::object();
  for (const auto& [k, v] : m.spp) spp[k] = v;
  j["quality_spp"] = spp;
  // Everything else that changes items, so that a resume under an edited manifest is refused.
  const PoseSampler& p = m.poses;
  nlohmann::json list = nlohmann::json::array();
  for (const CameraSpec& c : p.list)
    list.push_back(
        {{"position", vec(c.position)}, {"target", vec(c.target)}, {"up", vec(c.up)}, {"yfov_deg", c.yfov_deg}});
  const char* kinds[] = {"scene", "list", "random"};
  j["poses"] = {{"sampler", kinds[static_cast<int>(p.kind)]},
                {"list", list},
                {"position_min", vec(p.position_min)},
                {"position_max", vec(p.position_max)},
                {"target", p.target ? vec(*p.target) : nlohmann::json(nullptr)},
                {"target_jitter_m", p.target_jitter_m},
                {"yfov_deg", {p.yfov_deg_min, p.yfov_deg_max}}};
  const MaterialRandomization& r = m.materials;
  j["materials"] = {
      {"albedo", r.albedo ? nlohmann::json{r.albedo_min, r.albedo_max} : nlohmann::json(nullptr)},
      {"roughness", r.roughness ? nlohmann::json{r.roughness_min, r.roughness_max} : nlohmann::json(nullptr)}};
  auto opt = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  j["noise"] = {{"enabled", opt(m.noise.enabled)},
                {"exposure_s", opt(m.noise.exposure_s)},
                {"read_noise_e", opt(m.noise.read_noise_e)}};
  j["outputs"] = m.outputs.empty() ? nlohmann::json("all") : nlohmann::json(m.outputs);
  j["noise_draws"] = m.noise_draws;
  j["split"] = m.split ? nlohmann::json{{"train", m.split->train},
                                        {"val", m.split->val},
                                        {"test", m.split->test},
                                        {"seed", m.split->seed}}
                       : nlohmann::json(nullptr);
  return j;
}

std::vector<std::string> item_splits(const Manifest& m) {
  if (!m.split) return {};
  // Items ranked by a hash of (split seed, index): the first round(train N) are train, the next
  // round(val N) val, the rest test. A pure function of (items, fractions, seed): every shard
  // computes the same split.
  std::vector<std::pair<std::uint64_t, int>> rank(static_cast<std::size_t>(m.items));
  for (int i = 0; i < m.items; ++i) rank[i] = {mix64(m.split->seed ^ mix64(static_cast<std::uint64_t>(i) + 1)), i};
  std::sort(rank.begin(), rank.end());
  const auto n_train = static_cast<std::size_t>(std::llround(m.split->train * m.items));
  const auto n_val = static_cast<std::size_t>(std::llround(m.split->val * m.items));
  std::vector<std::string> out(rank.size());
  for (std::size_t pos = 0; pos < rank.size(); ++pos)
    out[rank[pos].second] = pos < n_train ? "train" : pos < n_train + n_val ? "val" : "test";
  return out;
}

ItemPlan plan_item(const Manifest& m, int index) {
  ItemPlan p;
  p.index = index;
  const auto pick = [&](std::size_t n, std::uint64_t dim) {
    return std::min(n - 1, static_cast<std::size_t>(uniform(m, index, kChoice, dim) * static_cast<double>(n)));
  };
  p.scene = m.scenes[pick(m.scenes.size(), 0)];
  p.rig = m.rigs[pick(m.rigs.size(), 1)];
  p.render_seed = seed_bits(m, index, kRenderSeed);
  p.material_seed = seed_bits(m, index, kMaterials);
  const PoseSampler& s = m.poses;
  if (s.kind == PoseSampler::Kind::List) {
    p.camera = s.list[static_cast<std::size_t>(index) % s.list.size()];
  } else if (s.kind == PoseSampler::Kind::Random) {
    CameraSpec c;
    for (int a = 0; a < 3; ++a) c.position[a] = lerp(s.position_min[a], s.position_max[a], uniform(m, index, kPose, a));
    c.yfov_deg = lerp(s.yfov_deg_min, s.yfov_deg_max, uniform(m, index, kPose, 3));
    glm::dvec3 jitter(0.0);
    for (int a = 0; a < 3; ++a) jitter[a] = s.target_jitter_m * (2 * uniform(m, index, kPose, 4 + a) - 1);
    c.target = s.target.value_or(glm::dvec3(0.0)) + jitter;  // no target: filled from the scene bounds
    p.camera = c;
  }
  return p;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> s.index >> slash >> s.count) || slash != '/' || !in.eof() || s.count < 1 || s.index < 0 ||
      s.index >= s.count)
    throw std::invalid_argument("--shard " + text + ": expected k/n with 0 <= k < n, e.g. 0/4");
  return s;
}

namespace {

// Renders one item into `tmp` (a fresh folder) and writes its item.json.
RenderJobSummary render_item(const Manifest& m, const ItemPlan& plan, const std::string& quality, int threads,
                             const std::string& tmp, std::map<std::string, std::shared_ptr<const scene::Scene>>& scenes,
                             const std::string& split) {
  auto& cached = scenes[plan.scene];
  if (!cached) cached = std::make_shared<const scene::Scene>(scene::load_gltf(plan.scene));
  auto s = std::make_shared<scene::Scene>(*cached);
  randomize_materials(*s, m, plan.index);

  RenderJob job;
  job.scene_path = plan.scene;
  job.scene = s;
  job.out_dir = tmp;
  job.rig = load_rig(plan.rig);
  for (const auto& [k, v] : m.spp)
    if (k == quality) job.rig.render.spp = v;
  if (job.rig.sensor) {
    if (m.noise.enabled) job.rig.sensor->noise = *m.noise.enabled;
    if (m.noise.exposure_s) job.rig.sensor->pixel.exposure_s = *m.noise.exposure_s;
    if (m.noise.read_noise_e) job.rig.sensor->pixel.read_noise_e = *m.noise.read_noise_e;
  }
  validate(job.rig);
  job.seed = plan.render_seed;
  job.threads = threads;
  job.transient = job.rig.render.transient;
  job.transient.enabled = job.transient.enabled || m.transient;
  job.crop_transient = true;
  job.write_transient = m.transient;
  job.write_exr = m.exr;
  if (!m.outputs.empty()) job.outputs = std::set<std::string>(m.outputs.begin(), m.outputs.end());
  job.noise_draws = m.noise_draws;
  job.record_timing = false;  // item files must not depend on the machine or the shard
  job.atomic_folder = false;  // tmp is this item's own temporary folder, renamed by run_dataset
  if (plan.camera) {
    CameraSpec c = *plan.camera;
    if (m.poses.kind == PoseSampler::Kind::Random && !m.poses.target) {
      const glm::dvec3 centre = 0.5 * (glm::dvec3(s->bounds.lo) + glm::dvec3(s->bounds.hi));
      c.target += centre;  // looking at the content
    }
    job.camera_override = c;
    // The manifest's file name only: item files must not depend on how its path was spelt.
    job.camera_override_origin = fs::path(m.file).filename().string() + " item " + std::to_string(plan.index) + " pose";
    job.camera_override_pointer = "/poses";
  }
  const RenderJobSummary rs = run_render_job(job, {});

  const nlohmann::json meta = json::read_file((fs::path(tmp) / "meta.json").string());
  nlohmann::json item = {{"index", plan.index},
                         {"name", item_name(plan.index)},
                         {"scene", plan.scene},
                         {"rig", plan.rig},
                         {"quality", quality},
                         {"seed", plan.render_seed},
                         {"width", meta.at("width")},
                         {"height", meta.at("height")},
                         {"intrinsics", meta.at("intrinsics")},
                         {"camera_to_world", meta.at("camera_to_world")},
                         {"channels", meta.at("channels")},
                         {"frequencies_hz", meta.at("rig_frequencies_hz")},
                         {"noise_draws", m.noise_draws}};
  item["split"] = m.split ? nlohmann::json(split) : nlohmann::json(nullptr);
  if (plan.camera) {
    const CameraSpec& c = *job.camera_override;
    item["pose"] = {
        {"position", vec(c.position)}, {"target", vec(c.target)}, {"up", vec(c.up)}, {"yfov_deg", c.yfov_deg}};
  } else {
    item["pose"] = nullptr;  // the scene's camera; camera_to_world holds it
  }
  nlohmann::json mats = nlohmann::json::array();
  if (m.materials.albedo || m.materials.roughness)
    for (const scene::Material& mat : s->materials)
      mats.push_back({{"name", mat.name},
                      {"base_color", {mat.base_color.r, mat.base_color.g, mat.base_color.b}},
                      {"roughness", mat.roughness}});
  item["materials"] = mats;
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [name, info] : meta.at("arrays").items()) files[name] = info;
  item["files"] = files;
  io::write_file_atomic((fs::path(tmp) / "item.json").string(), item.dump(2) + "\n");
  return rs;
}

void write_index(const std::string& out_dir, int& lines) {
  std::vector<std::pair<int, std::string>> items;
  for (const auto& e : fs::directory_iterator(out_dir)) {
    const std::string n = e.path().filename().string();
    if (!e.is_directory() || n.rfind("item_", 0) != 0) continue;
    const fs::path ij = e.path() / "item.json";
    if (!fs::exists(ij)) continue;
    const nlohmann::json j = json::read_file(ij.string());
    items.emplace_back(j.at("index").get<int>(), j.dump());
  }
  std::sort(items.begin(), items.end());
  std::string text;
  for (const auto& [i, line] : items) text += line + "\n";
  io::write_file_atomic((fs::path(out_dir) / "index.jsonl").string(), text);
  lines = static_cast<int>(items.size());
}

}  // namespace

DatasetSummary run_dataset(const Manifest& m, const DatasetOptions& o, const DatasetProgressFn& progress) {
  const std::string quality = o.quality.value_or(m.quality);
  if (std::none_of(m.spp.begin(), m.spp.end(), [&](const auto& p) { return p.first == quality; }))
    throw std::invalid_argument("--quality " + quality + ": not a key of the manifest's quality_spp");
  io::ensure_directory(o.out_dir);
  DatasetSummary sum;
  const auto t0 = std::chrono::steady_clock::now();
  if (!o.index_only) {
    // A killed run leaves only hidden temporary folders: remove this shard's (their items rerun).
    for (const auto& e : fs::directory_iterator(o.out_dir)) {
      const std::string n = e.path().filename().string();
      if (e.is_directory() && n.rfind(".item_", 0) == 0) {
        const int idx = std::atoi(n.c_str() + 6);
        if (idx % o.shard.count == o.shard.index) fs::remove_all(e.path());
      }
    }
    nlohmann::json mj = manifest_to_json(m);
    mj["quality"] = quality;  // the one rendered (--quality beats the manifest's)
    const fs::path mf = fs::path(o.out_dir) / "manifest.json";
    if (!fs::exists(mf)) {
      io::write_file_atomic(mf.string(), mj.dump(2) + "\n");
    } else {
      const nlohmann::json old = json::read_file(mf.string());
      std::string differs;
      for (const auto& [k, v] : mj.items())
        if (!old.contains(k) || old.at(k) != v) differs += (differs.empty() ? "" : ", ") + k;
      for (const auto& [k, v] : old.items())
        if (!mj.contains(k)) differs += (differs.empty() ? "" : ", ") + k;
      if (!differs.empty())
        throw std::runtime_error(mf.string() + ": this folder holds a dataset of another manifest (it differs in " +
                                 differs + "); resuming would mix items of both: use a new --out");
    }
    std::vector<int> mine;
    for (int i = o.shard.index; i < m.items; i += o.shard.count) mine.push_back(i);
    sum.planned = static_cast<int>(mine.size());
    std::map<std::string, std::shared_ptr<const scene::Scene>> scenes;
    const std::vector<std::string> splits = item_splits(m);
    int done = 0;
    for (int i : mine) {
      const fs::path final_dir = fs::path(o.out_dir) / item_name(i);
      if (fs::exists(final_dir / "item.json")) {
        ++sum.skipped;
      } else {
        const fs::path tmp = fs::path(o.out_dir) / temp_item_name(i);
        fs::remove_all(tmp);
        io::ensure_directory(tmp.string());  // exists while the item renders: a kill leaves only it
        try {
          const RenderJobSummary rs = render_item(m, plan_item(m, i), quality, o.threads, tmp.string(), scenes,
                                                  splits.empty() ? "" : splits[i]);
          sum.render_seconds += rs.render_seconds;
          sum.draw_seconds += rs.draw_seconds;
        } catch (...) {
          std::error_code ec;
          fs::remove_all(tmp, ec);  // a failed item leaves nothing behind (a kill leaves only tmp)
          throw;
        }
        io::commit_temporary(tmp.string(), final_dir.string());
        ++sum.rendered;
      }
      ++done;
      if (progress)
        progress(done, sum.planned, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  write_index(o.out_dir, sum.indexed);
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  sum.peak_rss_kb = ru.ru_maxrss;
  return sum;
}

}  // namespace tof::app
