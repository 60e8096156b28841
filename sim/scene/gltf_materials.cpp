// glTF materials and textures -> scene::Material / scene::Texture (glTF 2.0 sec. 3.9,
// KHR_materials_* extensions, the project's TOF_materials_* extensions, docs/materials.md).
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/scene/gltf_loader_impl.h"
#include "sim/scene/gltf_prepass.h"

namespace tof::scene::detail {

int Loader::texture_for(const tinygltf::TextureInfo& info, bool srgb, const std::string& ptr) {
  if (info.index < 0) return -1;
  if (static_cast<size_t>(info.index) >= m_.textures.size()) fail(ptr + "/index", "texture index out of range");
  if (info.texCoord != 0)
    warn(ptr + "/texCoord", "only TEXCOORD_0 is read; texCoord " + std::to_string(info.texCoord) + " uses TEXCOORD_0");
  if (info.extensions.count("KHR_texture_transform")) warn(ptr + "/extensions/KHR_texture_transform", "ignored");
  const tinygltf::Texture& t = m_.textures[static_cast<size_t>(info.index)];
  const std::string tptr = idx("/textures", static_cast<size_t>(info.index));
  if (t.source < 0 || static_cast<size_t>(t.source) >= m_.images.size())
    fail(tptr + "/source", "image index " + std::to_string(t.source) + " missing or out of range");
  const auto key = std::make_pair(t.source, srgb);
  if (auto it = texture_cache_.find(key); it != texture_cache_.end()) return it->second;
  const tinygltf::Image& im = m_.images[static_cast<size_t>(t.source)];
  const std::string iptr = idx("/images", static_cast<size_t>(t.source));
  if (im.image.empty() || im.width <= 0 || im.height <= 0)
    fail(iptr, "image could not be loaded or decoded" +
                   (im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? std::string() : " ('" + im.uri + "')"));
  if (static_cast<std::uint64_t>(im.width) * static_cast<std::uint64_t>(im.height) > kMaxTexturePixels)
    fail(iptr, std::to_string(im.width) + " x " + std::to_string(im.height) + " pixels exceed the limit of " +
                   std::to_string(kMaxTexturePixels));
  const int bytes = im.bits == 16 ? 2 : im.bits == 8 ? 1 : 0;
  if (bytes == 0 || im.component < 1 || im.component > 4 ||
      im.image.size() != static_cast<size_t>(im.width) * im.height * im.component * bytes)
    fail(iptr, "unsupported decoded image layout (bits " + std::to_string(im.bits) + ", components " +
                   std::to_string(im.component) + ")");
  Texture tex;
  tex.width = im.width;
  tex.height = im.height;
  tex.loc = {path_, iptr};
  tex.rgba.assign(static_cast<size_t>(im.width) * im.height * 4, 1.0f);
  auto srgb_to_linear = [](double c) {  // IEC 61966-2-1 sRGB EOTF
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const size_t npx = static_cast<size_t>(im.width) * im.height;
  for (size_t px = 0; px < npx; ++px) {
    double ch[4] = {0, 0, 0, 1};
    for (int c = 0; c < im.component; ++c) {
      const unsigned char* q = &im.image[(px * im.component + c) * bytes];
      ch[c] = bytes == 1 ? q[0] / 255.0 : (q[0] | (q[1] << 8)) / 65535.0;
    }
    if (im.component <= 2) {  // grey (+ alpha)
      if (im.component == 2) ch[3] = ch[1];
      ch[1] = ch[2] = ch[0];
    }
    for (int c = 0; c < 4; ++c)
      tex.rgba[px * 4 + c] = static_cast<float>(srgb && c < 3 ? srgb_to_linear(ch[c]) : ch[c]);
  }
  s_.textures.push_back(std::move(tex));
  const int id = static_cast<int>(s_.textures.size()) - 1;
  texture_cache_[key] = id;
  return id;
}

// KHR_materials_transmission / _ior / _volume / _diffuse_transmission and the project extensions
// TOF_materials_fluorescence / TOF_materials_subsurface (docs/materials.md).
// Every bad value fails with its JSON pointer; unknown keys and ignored textures are warned.
void Loader::parse_material_extensions(const tinygltf::Material& gm, const std::string& mptr, Material& mat) {
  auto ext = [&](const char* name) -> const tinygltf::Value* {
    auto it = gm.extensions.find(name);
    if (it == gm.extensions.end()) return nullptr;
    if (!it->second.IsObject()) fail(mptr + "/extensions/" + name, "expected an object");
    return &it->second;
  };
  // Reads key `k` of object `v` (pointer `ptr`) as a number that satisfies `ok`, or `def`.
  auto number = [&](const tinygltf::Value& v, const std::string& ptr, const char* k, double def, auto ok,
                    const char* what) {
    if (!v.Has(k)) return def;
    const tinygltf::Value& x = v.Get(k);
    const std::string p = ptr + "/" + k;
    if (!x.IsNumber()) fail(p, std::string("expected ") + what);
    const double d = x.GetNumberAsDouble();
    if (!std::isfinite(d) || !ok(d)) fail(p, std::string("expected ") + what + ", got " + num(d));
    return d;
  };
  auto unit_ok = [](double d) { return d >= 0.0 && d <= 1.0; };
  auto color = [&](const tinygltf::Value& v, const std::string& ptr, const char* k) {
    glm::vec3 c(1.0f);
    if (!v.Has(k)) return c;
    const tinygltf::Value& x = v.Get(k);
    const std::string p = ptr + "/" + k;
    if (!x.IsArray() || x.ArrayLen() != 3) fail(p, "expected an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      const tinygltf::Value& e = x.Get(i);
      const std::string pi = p + "/" + std::to_string(i);
      if (!e.IsNumber()) fail(pi, "expected a number in [0, 1]");
      const double d = e.GetNumberAsDouble();
      if (!(d >= 0.0 && d <= 1.0)) fail(pi, "expected a number in [0, 1], got " + num(d));
      c[i] = static_cast<float>(d);
    }
    return c;
  };
  auto check_keys = [&](const tinygltf::Value& v, const std::string& ptr, std::initializer_list<const char*> keys,
                        std::initializer_list<const char*> textures) {
    for (const std::string& k : v.Keys()) {
      if (std::find_if(keys.begin(), keys.end(), [&](const char* q) { return k == q; }) != keys.end()) continue;
      if (std::find_if(textures.begin(), textures.end(), [&](const char* q) { return k == q; }) != textures.end())
        warn(ptr + "/" + k, "texture ignored (the factor alone is used)");
      else if (k != "extensions" && k != "extras")
        warn(ptr + "/" + k, "unknown key ignored");
    }
  };

  const tinygltf::Value* tr = ext("KHR_materials_transmission");
  const tinygltf::Value* ior = ext("KHR_materials_ior");
  const tinygltf::Value* vol = ext("KHR_materials_volume");
  const tinygltf::Value* dt = ext("KHR_materials_diffuse_transmission");
  const std::string eptr = mptr + "/extensions/";
  double ior_value = 1.5;
  if (ior) {
    const std::string p = eptr + "KHR_materials_ior";
    check_keys(*ior, p, {"ior"}, {});
    ior_value = number(
        *ior, p, "ior", 1.5, [](double d) { return d >= 1.0 && d <= kMaxIor; }, "a number in [1, 10]");
  }
  mat.ior = static_cast<float>(ior_value);
  if (tr) {
    const std::string p = eptr + "KHR_materials_transmission";
    check_keys(*tr, p, {"transmissionFactor"}, {"transmissionTexture"});
    Transmission t;
    t.factor = static_cast<float>(number(*tr, p, "transmissionFactor", 0.0, unit_ok, "a number in [0, 1]"));
    t.ior = static_cast<float>(ior_value);
    if (vol) {
      const std::string q = eptr + "KHR_materials_volume";
      check_keys(*vol, q, {"thicknessFactor", "attenuationDistance", "attenuationColor"}, {"thicknessTexture"});
      t.thickness = static_cast<float>(number(
          *vol, q, "thicknessFactor", 0.0, [](double d) { return d >= 0.0; }, "a number >= 0"));
      t.attenuation_distance = static_cast<float>(number(
          *vol, q, "attenuationDistance", std::numeric_limits<double>::infinity(),
          [](double d) { return d >= kMinAttenuationDistance; }, "a number >= 1e-09 (metres)"));
      t.attenuation_color = color(*vol, q, "attenuationColor");
      t.thin_walled = t.thickness == 0.0f;  // KHR_materials_volume: thickness 0 = thin-walled
    }
    mat.transmission = t;
  } else if (vol) {
    warn(eptr + "KHR_materials_volume", "ignored without KHR_materials_transmission");
  }
  if (dt) {
    const std::string p = eptr + "KHR_materials_diffuse_transmission";
    check_keys(*dt, p, {"diffuseTransmissionFactor", "diffuseTransmissionColorFactor"},
               {"diffuseTransmissionTexture", "diffuseTransmissionColorTexture"});
    DiffuseTransmission d;
    d.factor = static_cast<float>(number(*dt, p, "diffuseTransmissionFactor", 0.0, unit_ok, "a number in [0, 1]"));
    d.color = color(*dt, p, "diffuseTransmissionColorFactor");
    mat.diffuse_transmission = d;
  }
  // Project extensions: every key is checked (unknown keys warned by check_keys).
  if (const tinygltf::Value* fl = ext("TOF_materials_fluorescence")) {
    const std::string p = eptr + "TOF_materials_fluorescence";
    check_keys(*fl, p, {"lifetime_s", "quantum_yield"}, {});
    if (!fl->Has("lifetime_s")) fail(p + "/lifetime_s", "missing (expected a number > 0, seconds)");
    Fluorescence f;
    f.lifetime_s = number(
        *fl, p, "lifetime_s", 0.0, [](double d) { return d >= kMinLifetime && d <= kMaxLifetime; },
        "a number in [1e-15, 1] (seconds)");
    f.quantum_yield = number(
        *fl, p, "quantum_yield", 1.0, [](double d) { return d > 0.0 && d <= 1.0; }, "a number in (0, 1]");
    mat.fluorescence = f;
  }
  if (const tinygltf::Value* ss = ext("TOF_materials_subsurface")) {
    const std::string p = eptr + "TOF_materials_subsurface";
    check_keys(*ss, p, {"sigma_s_per_m", "sigma_a_per_m", "g"}, {});
    Subsurface m;
    // 0 or in [kMinSigma, kMaxSigma]: a free flight of mean 1/sigma must stay inside the
    // coordinate range, and sigma_s / sigma_t must be a finite ratio.
    auto coeff = [](double d) { return d == 0.0 || (d >= kMinSigma && d <= kMaxSigma); };
    m.sigma_s_per_m = number(*ss, p, "sigma_s_per_m", 0.0, coeff, "0 or a number in [1e-06, 1e+09] (1/m)");
    m.sigma_a_per_m = number(*ss, p, "sigma_a_per_m", 0.0, coeff, "0 or a number in [1e-06, 1e+09] (1/m)");
    m.g = number(
        *ss, p, "g", 0.0, [](double d) { return d > -1.0 && d < 1.0; }, "a number in (-1, 1)");
    mat.subsurface = m;
  }
}

void Loader::convert_materials() {
  const auto& known = detail::supported_required_extensions();
  for (size_t i = 0; i < m_.materials.size(); ++i) {
    const tinygltf::Material& gm = m_.materials[i];
    const std::string mptr = idx("/materials", i);
    const auto& pbr = gm.pbrMetallicRoughness;
    const std::string pptr = mptr + "/pbrMetallicRoughness";
    Material mat;
    mat.name = gm.name;
    mat.loc = {path_, mptr};
    auto unit = [&](double v, const std::string& ptr) {
      if (!(v >= 0.0 && v <= 1.0)) fail(ptr, "expected a number in [0, 1], got " + std::to_string(v));
      return static_cast<float>(v);
    };
    if (!pbr.baseColorFactor.empty()) {
      if (pbr.baseColorFactor.size() != 4) fail(pptr + "/baseColorFactor", "expected 4 numbers");
      for (int c = 0; c < 3; ++c)
        mat.base_color[c] =
            unit(pbr.baseColorFactor[static_cast<size_t>(c)], idx(pptr + "/baseColorFactor", static_cast<size_t>(c)));
      unit(pbr.baseColorFactor[3], pptr + "/baseColorFactor/3");
    }
    mat.metallic = unit(pbr.metallicFactor, pptr + "/metallicFactor");
    mat.roughness = unit(pbr.roughnessFactor, pptr + "/roughnessFactor");
    mat.base_color_texture = texture_for(pbr.baseColorTexture, true, pptr + "/baseColorTexture");
    mat.base_color_texcoord = pbr.baseColorTexture.index >= 0 ? pbr.baseColorTexture.texCoord : 0;
    mat.metallic_roughness_texture =
        texture_for(pbr.metallicRoughnessTexture, false, pptr + "/metallicRoughnessTexture");
    mat.double_sided = gm.doubleSided;
    if (gm.alphaMode != "OPAQUE") warn(mptr + "/alphaMode", "alpha ignored (treated as OPAQUE)");
    for (const auto& [name, value] : gm.extensions) {
      if (std::find(known.begin(), known.end(), name) != known.end())
        mat.extensions.push_back(name);
      else
        warn(mptr + "/extensions/" + name, "material extension ignored");
    }
    parse_material_extensions(gm, mptr, mat);
    s_.materials.push_back(std::move(mat));
  }
}

}  // namespace tof::scene::detail
