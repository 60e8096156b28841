#include "sim/render/surface.h"

#include <algorithm>
#include <cmath>

namespace tof::render {

namespace {

// Base colour, metallic and roughness of material `mat` at texture coordinate uv (glTF:
// metallicRoughness texture G = roughness, B = metallic), clamped to [0, 1].
void resolve_brdf(const scene::Scene& scene, const scene::Material* mat, bool has_uv, const glm::vec2& uv,
                  BsdfParams& b) {
  if (mat) {
    b.base_color = glm::dvec3(mat->base_color);
    b.metallic = mat->metallic;
    b.roughness = mat->roughness;
    if (has_uv && mat->base_color_texture >= 0 && mat->base_color_texture < static_cast<int>(scene.textures.size()))
      b.base_color *= glm::dvec3(glm::vec3(scene.textures[mat->base_color_texture].sample(uv)));
    if (has_uv && mat->metallic_roughness_texture >= 0 &&
        mat->metallic_roughness_texture < static_cast<int>(scene.textures.size())) {
      const glm::vec4 mr = scene.textures[mat->metallic_roughness_texture].sample(uv);
      b.roughness *= mr.g;
      b.metallic *= mr.b;
    }
  }
  b.metallic = std::clamp(b.metallic, 0.0, 1.0);
  b.roughness = std::clamp(b.roughness, 0.0, 1.0);
}

// The delta part (mirror, smooth sheet, smooth solid interface) or, with rough transmission,
// the rough dielectric lobe that replaces a sheet's or solid's smooth part.
void resolve_dielectric(const scene::Material& mat, int material, const MediaTable& media, bool rough,
                        SurfaceBsdf& bsdf) {
  const BsdfParams& b = bsdf.brdf.p;
  SpecularLobe& sp = bsdf.specular;
  double rough_t = 0;
  const int md = media.index[material];
  if (md >= 0) {
    sp.kind = SpecularLobe::Kind::Interface;
    sp.medium = md;
    sp.ior = media.media[md].ior;
    // Subsurface: the whole surface is the smooth interface; a solid: its transmission factor.
    sp.weight = mat.subsurface ? 1.0 : std::clamp(static_cast<double>(mat.transmission->factor), 0.0, 1.0);
    if (rough && !mat.subsurface && b.roughness > 0 && sp.ior >= 1.0 + kRoughMinIorExcess)
      std::swap(rough_t, sp.weight);
  } else if (mat.transmission && mat.transmission->factor > 0) {
    sp.kind = SpecularLobe::Kind::ThinSheet;
    sp.weight = std::clamp(static_cast<double>(mat.transmission->factor), 0.0, 1.0);
    sp.ior = std::max(1.0, static_cast<double>(mat.transmission->ior));
    if (rough && b.roughness > 0) std::swap(rough_t, sp.weight);
  } else if (!b.lambertian && b.metallic == 1.0 && b.roughness == 0.0) {
    sp.kind = SpecularLobe::Kind::Mirror;
    sp.weight = 1.0;
  }
  sp.base = b.base_color;
  if (rough_t > 0) {
    sp.kind = SpecularLobe::Kind::None;  // the smooth part is replaced by the rough lobe
    bsdf.rough_t = rough_t;
    bsdf.rough.alpha = rough_alpha(b.roughness);
    bsdf.rough.thin = sp.medium < 0;
    if (bsdf.rough.thin) {
      bsdf.rough.eta = sp.ior;
      bsdf.rough.tint = b.base_color;
    }
  }
}

// docs/materials.md: the diffuse lobe is split, (1 - dt) reflected, dt transmitted with the
// transmission colour (dielectric part only: times 1 - metallic).
void resolve_diffuse_transmission(const scene::DiffuseTransmission& d, SurfaceBsdf& bsdf) {
  const double dt = std::clamp(static_cast<double>(d.factor), 0.0, 1.0);
  if (!(dt > 0)) return;
  bsdf.brdf.p.diffuse_scale = 1.0 - dt;
  bsdf.diffuse_t.rgb = dt * (1.0 - bsdf.brdf.p.metallic) * glm::dvec3(d.color);
}

}  // namespace

SceneFeatures scene_features(const scene::Scene& scene, const MediaTable& media, const RenderSettings& s) {
  SceneFeatures f;
  for (const scene::Material& m : scene.materials) {
    if (m.transmission && m.transmission->factor > 0) f.specular = true;
    if (m.subsurface) f.specular = true;
    if (s.brdf != BrdfModel::Lambertian && m.metallic == 1.0f && m.roughness == 0.0f) f.specular = true;
    if (m.fluorescence) f.fluorescence = true;
    if (m.diffuse_transmission && m.diffuse_transmission->factor > 0) f.translucent = true;
    if (s.rough_transmission && s.brdf == BrdfModel::Gltf && m.transmission && m.transmission->factor > 0 &&
        m.roughness > 0 && !m.subsurface)
      f.rough = true;
  }
  f.scattering = media.any_scattering;
  return f;
}

Surface resolve_surface(const scene::Scene& scene, const MediaTable& media, const SceneFeatures& features,
                        BrdfModel brdf, const Hit& h) {
  const scene::Mesh& m = scene.meshes[h.mesh];
  const glm::uvec3 tri = m.triangles[h.prim];
  const double b0 = 1.0 - h.u - h.v, b1 = h.u, b2 = h.v;
  Surface s;
  s.p = b0 * glm::dvec3(m.positions[tri.x]) + b1 * glm::dvec3(m.positions[tri.y]) + b2 * glm::dvec3(m.positions[tri.z]);
  s.ng = glm::dvec3(h.ng);
  s.ns = s.ng;
  if (m.normals.size() == m.positions.size()) {
    const glm::dvec3 n =
        b0 * glm::dvec3(m.normals[tri.x]) + b1 * glm::dvec3(m.normals[tri.y]) + b2 * glm::dvec3(m.normals[tri.z]);
    const double len = glm::length(n);
    if (len > 0 && std::isfinite(len)) s.ns = n / len;
  }
  glm::vec2 uv(0.0f);
  const bool has_uv = m.uvs.size() == m.positions.size();
  if (has_uv)
    uv = static_cast<float>(b0) * m.uvs[tri.x] + static_cast<float>(b1) * m.uvs[tri.y] +
         static_cast<float>(b2) * m.uvs[tri.z];
  s.object_id = m.object_id;
  s.material_id = m.material;
  const bool has_mat = m.material >= 0 && m.material < static_cast<int>(scene.materials.size());
  const scene::Material* mat = has_mat ? &scene.materials[m.material] : nullptr;
  SurfaceBsdf& bsdf = s.bsdf;
  bsdf.brdf.p.lambertian = brdf == BrdfModel::Lambertian;
  resolve_brdf(scene, mat, has_uv, uv, bsdf.brdf.p);
  if (features.specular && mat) resolve_dielectric(*mat, m.material, media, features.rough, bsdf);
  if (features.translucent && mat && mat->diffuse_transmission)
    resolve_diffuse_transmission(*mat->diffuse_transmission, bsdf);
  if (features.fluorescence && mat) bsdf.fluor = fluorescent_lobe(*mat, bsdf.base_color());
  return s;
}

}  // namespace tof::render
