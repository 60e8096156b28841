#include "sim/render/settings_json.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace tof::render {

using nlohmann::json;

namespace {

const char* brdf_name(BrdfModel b) { return b == BrdfModel::Lambertian ? "lambertian" : "gltf"; }

const char* profile_name(scene::Emitter::Profile p) {
  switch (p) {
    case scene::Emitter::Profile::Uniform: return "uniform";
    case scene::Emitter::Profile::KhrSpot: return "khr_spot";
    case scene::Emitter::Profile::CosinePower: return "cosine_power";
  }
  return "uniform";
}

// Reads the keys of one JSON object, remembering which it knows, so that an unknown key
// (a typo) is an error naming its pointer.
class Reader {
 public:
  Reader(const json& j, std::string where, std::string pointer)
      : j_(j), where_(std::move(where)), ptr_(std::move(pointer)) {
    if (!j_.is_object()) fail(ptr_, "expected an object, got " + j_.dump());
  }
  [[noreturn]] void fail(const std::string& ptr, const std::string& msg) const {
    throw std::invalid_argument(where_ + ": " + (ptr.empty() ? "/" : ptr) + ": " + msg);
  }
  std::string ptr(const std::string& key) const { return ptr_ + "/" + key; }
  const json* find(const std::string& key) {
    known_.push_back(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  void get_int(const std::string& key, int& out, long long lo) {
    if (const json* v = find(key)) {
      if (!v->is_number_integer()) fail(ptr(key), "expected an integer, got " + v->dump());
      const long long x = v->get<long long>();
      if (x < lo || x > 2147483647LL)
        fail(ptr(key), "expected an integer >= " + std::to_string(lo) + ", got " + v->dump());
      out = static_cast<int>(x);
    }
  }
  void get_u64(const std::string& key, std::uint64_t& out) {
    if (const json* v = find(key)) {
      if (!v->is_number_unsigned() && !(v->is_number_integer() && v->get<long long>() >= 0))
        fail(ptr(key), "expected a non-negative integer, got " + v->dump());
      out = v->get<std::uint64_t>();
    }
  }
  void get_double(const std::string& key, double& out) {
    if (const json* v = find(key)) {
      if (!v->is_number()) fail(ptr(key), "expected a number, got " + v->dump());
      out = v->get<double>();
      if (!std::isfinite(out)) fail(ptr(key), "expected a finite number, got " + v->dump());
    }
  }
  void get_bool(const std::string& key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) fail(ptr(key), "expected true or false, got " + v->dump());
      out = v->get<bool>();
    }
  }
  template <class E>
  void get_enum(const std::string& key, E& out, const std::vector<std::pair<const char*, E>>& names) {
    if (const json* v = find(key)) {
      std::string list;
      for (const auto& [n, e] : names) {
        if (v->is_string() && v->get<std::string>() == n) {
          out = e;
          return;
        }
        list += (list.empty() ? "" : ", ") + std::string(n);
      }
      fail(ptr(key), "expected one of " + list + ", got " + v->dump());
    }
  }
  // Fails on any key never asked for.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool ok = false;
      for (const std::string& k : known_) ok = ok || k == it.key();
      if (!ok) {
        std::string list;
        for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
        fail(ptr(it.key()), "unknown key (known: " + list + ")");
      }
    }
  }
  const std::string& where() const { return where_; }

 private:
  const json& j_;
  std::string where_, ptr_;
  std::vector<std::string> known_;
};

}  // namespace

json settings_to_json(const RenderSettings& s) {
  return json{{"width", s.width},
              {"height", s.height},
              {"spp", s.spp},
              {"seed", s.seed},
              {"threads", s.threads},
              {"max_bounces", s.max_bounces},
              {"rr_start", s.rr_start},
              {"frequencies_hz", s.frequencies_hz},
              {"steady", s.steady},
              {"transient",
               {{"enabled", s.transient.enabled},
                {"start_m", s.transient.start_m},
                {"bin_width_m", s.transient.bin_width_m},
                {"bins", s.transient.bins}}},
              {"tile_size", s.tile_size},
              {"brdf", brdf_name(s.brdf)}};
}

RenderSettings settings_from_json(const json& j, const std::string& where,
                                  const std::string& pointer) {
  RenderSettings s;
  Reader r(j, where, pointer);
  r.get_int("width", s.width, 1);
  r.get_int("height", s.height, 1);
  r.get_int("spp", s.spp, 1);
  r.get_u64("seed", s.seed);
  r.get_int("threads", s.threads, 0);
  r.get_int("max_bounces", s.max_bounces, 1);
  r.get_int("rr_start", s.rr_start, 1);
  if (const json* v = r.find("frequencies_hz")) {
    if (!v->is_array()) r.fail(r.ptr("frequencies_hz"), "expected an array of numbers, got " + v->dump());
    s.frequencies_hz.clear();
    for (std::size_t i = 0; i < v->size(); ++i) {
      const json& f = (*v)[i];
      const std::string p = r.ptr("frequencies_hz") + "/" + std::to_string(i);
      if (!f.is_number()) r.fail(p, "expected a number (Hz), got " + f.dump());
      const double x = f.get<double>();
      if (!(x > 0) || !std::isfinite(x)) r.fail(p, "expected a finite frequency > 0 Hz, got " + f.dump());
      s.frequencies_hz.push_back(x);
    }
  }
  r.get_bool("steady", s.steady);
  if (const json* v = r.find("transient")) {
    Reader t(*v, where, r.ptr("transient"));
    t.get_bool("enabled", s.transient.enabled);
    t.get_double("start_m", s.transient.start_m);
    t.get_double("bin_width_m", s.transient.bin_width_m);
    t.get_int("bins", s.transient.bins, 0);
    if (s.transient.bins > kMaxBins)
      t.fail(t.ptr("bins"), "expected at most " + std::to_string(kMaxBins) + " bins, got " +
                                std::to_string(s.transient.bins));
    t.finish();
  }
  r.get_int("tile_size", s.tile_size, 1);
  r.get_enum<BrdfModel>("brdf", s.brdf, {{"gltf", BrdfModel::Gltf}, {"lambertian", BrdfModel::Lambertian}});
  r.finish();
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + (pointer.empty() ? "/" : pointer) + ": " + e.what());
  }
  return s;
}

json emitter_settings_to_json(const CameraEmitterSettings& s) {
  return json{{"baseline_m", {s.baseline_m.x, s.baseline_m.y, s.baseline_m.z}},
              {"intensity_w_sr", s.intensity_w_sr},
              {"cone_half_angle", s.cone_half_angle},
              {"profile", profile_name(s.profile)},
              {"exponent", s.exponent}};
}

CameraEmitterSettings emitter_settings_from_json(const json& j, const std::string& where,
                                                 const std::string& pointer) {
  CameraEmitterSettings s;
  Reader r(j, where, pointer);
  if (const json* v = r.find("baseline_m")) {
    if (!v->is_array() || v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
        !(*v)[2].is_number())
      r.fail(r.ptr("baseline_m"), "expected an array of 3 numbers (metres), got " + v->dump());
    s.baseline_m = {(*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>()};
  }
  r.get_double("intensity_w_sr", s.intensity_w_sr);
  if (s.intensity_w_sr < 0) r.fail(r.ptr("intensity_w_sr"), "expected a number >= 0");
  r.get_double("cone_half_angle", s.cone_half_angle);
  if (!(s.cone_half_angle > 0) || s.cone_half_angle > 3.14159265358979323846)
    r.fail(r.ptr("cone_half_angle"), "expected an angle in (0, pi] radians");
  r.get_enum<scene::Emitter::Profile>("profile", s.profile,
                                      {{"uniform", scene::Emitter::Profile::Uniform},
                                       {"khr_spot", scene::Emitter::Profile::KhrSpot},
                                       {"cosine_power", scene::Emitter::Profile::CosinePower}});
  r.get_double("exponent", s.exponent);
  if (s.exponent < 0) r.fail(r.ptr("exponent"), "expected a number >= 0");
  r.finish();
  return s;
}

void to_json(json& j, const RenderSettings& s) { j = settings_to_json(s); }
void from_json(const json& j, RenderSettings& s) { s = settings_from_json(j); }

}  // namespace tof::render
