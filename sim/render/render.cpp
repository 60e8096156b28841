// The transient path tracer: unidirectional paths from the camera with next-event
// estimation to the ToF emitter; every contribution carries its optical path length.
// Estimator, units and conventions: docs/rendering.md; materials: docs/materials.md.
#include "sim/render/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "sim/render/bsdf.h"
#include "sim/render/embree_scene.h"
#include "sim/render/medium.h"
#include "sim/render/path_classes.h"
#include "sim/render/render_detail.h"
#include "sim/render/rng.h"
#include "sim/render/rough_dielectric.h"
#include "tof/conventions.h"

namespace tof::render {

namespace {

// Orthonormal basis around n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
struct Frame {
  glm::dvec3 t, b, n;
  explicit Frame(const glm::dvec3& nn) : n(nn) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double bb = n.x * n.y * a;
    t = {1.0 + sign * n.x * n.x * a, sign * bb, -sign * n.x};
    b = {bb, sign + n.y * n.y * a, -n.y};
  }
  glm::dvec3 to_local(const glm::dvec3& v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
  glm::dvec3 to_world(const glm::dvec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

// Everything the integrator needs about a hit.
struct Surface {
  glm::dvec3 p;    // world position from the barycentrics (double)
  glm::dvec3 ng;   // unit geometric normal (counter-clockwise front)
  glm::dvec3 ns;   // unit shading normal (interpolated vertex normals)
  BsdfParams bsdf;
  int object_id = -1;
  int material_id = -1;
  // Delta (smooth) parts, only ever set in a scene with specular materials:
  double sheet = 0;     // transmission factor t of a thin smooth sheet (0 = none)
  double ior = 1.5;     // its index of refraction
  bool mirror = false;  // metallic 1, roughness 0: a perfect mirror
  int medium = -1;      // solid: index into MediaTable::media of the interior
  double solid = 0;     // probability of the solid's smooth interface (transmission factor, 1 for subsurface)
  // Fluorescent Lambertian lobe f = fl_albedo / pi, only set in a scene with fluorescence.
  double fl_albedo = 0;
  double fl_tau = 0;
  // Lambertian diffuse transmission f_t = dt_rgb / pi to the other side (KHR_materials_
  // diffuse_transmission), only set in a scene with it; the BRDF's diffuse term is scaled by 1 - dt.
  glm::dvec3 dt_rgb{0.0};
  bool translucent = false;
  // Rough dielectric (sheet or solid interface, rough_dielectric.h): mixture weight t of the
  // microfacet transmission model (sheet = solid = 0 then), only set with rough_transmission.
  double rough_t = 0;
  double p_delta() const { return mirror ? 1.0 : sheet > 0 ? sheet : solid; }
};

// Upper bounds that keep delta chains finite (two facing mirrors, total internal reflection).
constexpr int kMaxDeltaEvents = 32;   // consecutive delta events (reset by a scattering event)
constexpr int kMaxShadowSheets = 32;  // interfaces crossed by one shadow ray
// First random dimensions of the delta-event choices (2 per vertex), of the medium events
// (4 per event: distance, 2 direction, roulette) and of fluorescence (2 per vertex: lobe, delay),
// far above the BRDF dims (4 per bounce from 2).
constexpr std::uint64_t kDeltaDims = 1u << 20;
constexpr std::uint64_t kMediumDims = 1u << 22;
constexpr std::uint64_t kFluorDims = 1u << 24;
constexpr std::uint64_t kDiffuseTransDims = 1u << 25;  // 1 per vertex: reflect / transmit lobe

// Path class of a contribution with n non-delta scattering events (render.h, Channel).
Channel path_class(int n, bool delta, bool medium, bool fluor) {
  if (fluor) return Channel::Fluorescence;
  if (medium) return Channel::Subsurface;
  return n >= 2 ? Channel::Indirect : delta ? Channel::Specular : Channel::Direct;
}

double mean3(const glm::dvec3& v) { return (v.x + v.y + v.z) / 3.0; }

// Refracted direction of wo (pointing away, on the side of unit n) into the medium of relative
// index eta = n_transmitted / n_incident (Snell's law); false under total internal reflection.
bool refract(const glm::dvec3& wo, const glm::dvec3& n, double eta, glm::dvec3& wt) {
  const double ci = glm::dot(wo, n);
  const double s2 = (1.0 - ci * ci) / (eta * eta);
  if (s2 >= 1.0) return false;
  const double ct = std::sqrt(1.0 - s2);
  wt = glm::normalize(-wo / eta + (ci / eta - ct) * n);
  return true;
}

class Integrator {
 public:
  Integrator(const scene::Scene& scene, const EmbreeScene& embree, const scene::Camera& camera,
             const scene::Emitter& emitter, const RenderSettings& s)
      : scene_(scene), emitter_(emitter), s_(s), embree_(embree) {
    cam_pos_ = glm::dvec3(camera.camera_to_world * glm::dvec4(0, 0, 0, 1));
    const glm::dmat3 r(camera.camera_to_world);
    right_ = glm::normalize(r * glm::dvec3(1, 0, 0));
    up_ = glm::normalize(r * glm::dvec3(0, 1, 0));
    forward_ = glm::normalize(r * glm::dvec3(0, 0, -1));
    // Square pixels at the output's aspect (intrinsics_for; the file's aspectRatio is not used).
    const Intrinsics K = intrinsics_for(camera, s.width, s.height);
    tan_y_ = 0.5 * s.height / K.fy;
    tan_x_ = 0.5 * s.width / K.fx;
    emitter_dir_ = glm::normalize(emitter.direction);
    emitter_mean_color_ = emitter.color;
    // Checked once per scene: without sheets, mirrors or solids no delta code path is entered,
    // without media no free-flight sampling, without fluorescence no fluorescent lobe.
    media_ = build_media(scene);
    for (const scene::Material& m : scene.materials) {
      if (m.transmission && m.transmission->factor > 0) specular_ = true;
      if (m.subsurface) specular_ = true;
      if (s.brdf != BrdfModel::Lambertian && m.metallic == 1.0f && m.roughness == 0.0f)
        specular_ = true;
      if (m.fluorescence) fluor_ = true;
      if (m.diffuse_transmission && m.diffuse_transmission->factor > 0) translucent_ = true;
      if (s.rough_transmission && s.brdf == BrdfModel::Gltf && m.transmission &&
          m.transmission->factor > 0 && m.roughness > 0 && !m.subsurface)
        rough_ = true;
    }
    scattering_ = media_.any_scattering;
  }

  const EmbreeScene& embree() const { return embree_; }
  const glm::dvec3& camera_position() const { return cam_pos_; }
  const glm::dvec3& forward() const { return forward_; }

  // Unit world direction of the camera ray through film point (col + sx, row + sy) in pixels,
  // row 0 at the top, column 0 at the left (thesis ch. 2 pinhole model).
  glm::dvec3 camera_dir(double x, double y) const {
    const double ndc_x = 2.0 * x / s_.width - 1.0;
    const double ndc_y = 1.0 - 2.0 * y / s_.height;
    return glm::normalize(ndc_x * tan_x_ * right_ + ndc_y * tan_y_ * up_ + forward_);
  }

  Surface surface(const Hit& h) const {
    const scene::Mesh& m = scene_.meshes[h.mesh];
    const glm::uvec3 tri = m.triangles[h.prim];
    const double b0 = 1.0 - h.u - h.v, b1 = h.u, b2 = h.v;
    Surface s;
    s.p = b0 * glm::dvec3(m.positions[tri.x]) + b1 * glm::dvec3(m.positions[tri.y]) +
          b2 * glm::dvec3(m.positions[tri.z]);
    s.ng = glm::dvec3(h.ng);
    s.ns = s.ng;
    if (m.normals.size() == m.positions.size()) {
      const glm::dvec3 n = b0 * glm::dvec3(m.normals[tri.x]) + b1 * glm::dvec3(m.normals[tri.y]) +
                           b2 * glm::dvec3(m.normals[tri.z]);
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
    // glTF default material: white, metallic 1, roughness 1.
    BsdfParams& b = s.bsdf;
    b.lambertian = s_.brdf == BrdfModel::Lambertian;
    const bool has_mat = m.material >= 0 && m.material < static_cast<int>(scene_.materials.size());
    if (has_mat) {
      const scene::Material& mat = scene_.materials[m.material];
      b.base_color = glm::dvec3(mat.base_color);
      b.metallic = mat.metallic;
      b.roughness = mat.roughness;
      if (has_uv && mat.base_color_texture >= 0 &&
          mat.base_color_texture < static_cast<int>(scene_.textures.size()))
        b.base_color *= glm::dvec3(glm::vec3(scene_.textures[mat.base_color_texture].sample(uv)));
      if (has_uv && mat.metallic_roughness_texture >= 0 &&
          mat.metallic_roughness_texture < static_cast<int>(scene_.textures.size())) {
        const glm::vec4 mr = scene_.textures[mat.metallic_roughness_texture].sample(uv);
        b.roughness *= mr.g;  // glTF: G = roughness, B = metallic
        b.metallic *= mr.b;
      }
    }
    b.metallic = std::clamp(b.metallic, 0.0, 1.0);
    b.roughness = std::clamp(b.roughness, 0.0, 1.0);
    if (specular_ && has_mat) {
      const scene::Material& mat = scene_.materials[m.material];
      const int md = media_.index[m.material];
      if (md >= 0) {
        s.medium = md;
        s.ior = media_.media[md].ior;
        // Subsurface: the whole surface is the smooth interface; a solid: its transmission factor.
        s.solid = mat.subsurface ? 1.0 : std::clamp(static_cast<double>(mat.transmission->factor), 0.0, 1.0);
        if (rough_ && !mat.subsurface && b.roughness > 0 && s.ior >= 1.0 + kRoughMinIorExcess)
          std::swap(s.rough_t, s.solid);
      } else if (mat.transmission && mat.transmission->factor > 0) {
        s.sheet = std::clamp(static_cast<double>(mat.transmission->factor), 0.0, 1.0);
        s.ior = std::max(1.0, static_cast<double>(mat.transmission->ior));
        if (rough_ && b.roughness > 0) std::swap(s.rough_t, s.sheet);
      } else if (!b.lambertian && b.metallic == 1.0 && b.roughness == 0.0) {
        s.mirror = true;
      }
    }
    if (translucent_ && has_mat && scene_.materials[m.material].diffuse_transmission) {
      // docs/materials.md: the diffuse lobe is split, (1 - dt) reflected, dt transmitted with
      // the transmission colour (dielectric part only: times 1 - metallic).
      const scene::DiffuseTransmission& d = *scene_.materials[m.material].diffuse_transmission;
      const double dt = std::clamp(static_cast<double>(d.factor), 0.0, 1.0);
      if (dt > 0) {
        b.diffuse_scale = 1.0 - dt;
        s.dt_rgb = dt * (1.0 - b.metallic) * glm::dvec3(d.color);
        s.translucent = mean3(s.dt_rgb) > 0;
      }
    }
    if (fluor_ && has_mat && scene_.materials[m.material].fluorescence) {
      // docs/materials.md: the fluorophore absorbs what the diffuse albedo does not reflect,
      // 1 - mean(base), and re-emits the quantum yield of it (Lambertian).
      const scene::Fluorescence& f = *scene_.materials[m.material].fluorescence;
      s.fl_albedo = f.quantum_yield * std::clamp(1.0 - mean3(b.base_color), 0.0, 1.0);
      s.fl_tau = f.lifetime_s;
    }
    return s;
  }

  // Radiant intensity of the emitter towards unit direction d (from the emitter), W/sr.
  double intensity(const glm::dvec3& d) const {
    const scene::Emitter& e = emitter_;
    if (e.type == scene::Emitter::Type::Point) return e.intensity;
    const double c = glm::dot(d, emitter_dir_);
    const double cos_outer = std::cos(e.outer_cone);
    if (c < cos_outer) return 0.0;
    switch (e.profile) {
      case scene::Emitter::Profile::Uniform: return e.intensity;
      case scene::Emitter::Profile::KhrSpot: {
        // KHR_lights_punctual: t = clamp((cos - cos_outer) / (cos_inner - cos_outer)), I t^2.
        const double scale = 1.0 / std::max(1e-3, std::cos(e.inner_cone) - cos_outer);
        const double t = std::clamp((c - cos_outer) * scale, 0.0, 1.0);
        return e.intensity * t * t;
      }
      case scene::Emitter::Profile::CosinePower:
        return c > 0 ? e.intensity * std::pow(c, e.exponent) : 0.0;
    }
    return 0.0;
  }

  struct RayCounts {
    std::uint64_t camera = 0, shadow = 0, extension = 0, delta = 0, sheet_shadow = 0, medium = 0,
                  fluor = 0;
  };

  // Turns both normals of sf to the side of wo (two-sided surfaces).
  static void orient(Surface& sf, const glm::dvec3& wo) {
    if (glm::dot(sf.ng, wo) < 0) sf.ng = -sf.ng;
    if (glm::dot(sf.ns, sf.ng) < 0) sf.ns = -sf.ns;
    if (glm::dot(sf.ns, wo) <= 0) sf.ns = sf.ng;  // grazing: shading normal unusable
  }

  double medium_ior(int cur) const { return cur >= 0 ? media_.media[cur].ior : 1.0; }

  // Transmittance (rgb) of the straight segment from `origin` (float spawn point of `from`,
  // inside medium `cur`, -1 = air) to the emitter: 0 when an opaque surface blocks it, else the
  // product over the interfaces crossed of t (1 - R_slab(cos)) base (thin sheet) or
  // t (1 - F(cos, n1 -> n2)) (smooth solid, exact dielectric Fresnel, 0 under total internal
  // reflection), times the Beer-Lambert transmittance of every segment inside a medium.
  // Refraction is ignored (straight line: docs/rendering.md, "NEE through solids", measured
  // bias). `extra_m` receives sum (n - 1) l over the segments inside media (optical path minus
  // geometric). Only called in scenes with delta materials.
  glm::dvec3 shadow_transmittance(glm::vec3 origin, glm::dvec3 from, int cur, RayCounts& rays,
                                  int& crossings, double& extra_m) const {
    glm::dvec3 T(1.0);
    extra_m = 0;
    for (int i = 0; i < kMaxShadowSheets; ++i) {
      const glm::dvec3 to_e = emitter_.position - glm::dvec3(origin);
      const Hit h = embree_.intersect(origin, glm::vec3(to_e), 0.0f, 1.0f - 1e-4f);
      if (!h.valid()) {
        if (cur >= 0) {
          const double seg = glm::length(emitter_.position - from);
          T *= media_.media[cur].transmittance(seg);
          extra_m += (media_.media[cur].ior - 1.0) * seg;
        }
        return T;
      }
      const Surface sf = surface(h);
      const double pd = sf.sheet > 0 ? sf.sheet : sf.solid;
      if (!(pd > 0)) return glm::dvec3(0.0);
      if (cur >= 0) {
        const double seg = glm::length(sf.p - from);
        T *= media_.media[cur].transmittance(seg);
        extra_m += (media_.media[cur].ior - 1.0) * seg;
      }
      const glm::dvec3 dir = glm::normalize(to_e);
      const double cos_i = std::abs(glm::dot(dir, sf.ns));
      if (sf.sheet > 0) {
        T *= sf.sheet * (1.0 - thin_slab_reflectance(cos_i, sf.ior)) * sf.bsdf.base_color;
      } else {
        const bool entering = cur != sf.medium;
        const double n1 = medium_ior(cur), n2 = entering ? sf.ior : 1.0;
        T *= sf.solid * (1.0 - fresnel_dielectric(cos_i, n2 / n1));
        cur = entering ? sf.medium : -1;
      }
      ++crossings;
      ++rays.sheet_shadow;
      ++rays.shadow;
      if (!(T.x + T.y + T.z > 0)) return glm::dvec3(0.0);
      const glm::dvec3 side = glm::dot(sf.ng, dir) > 0 ? sf.ng : -sf.ng;
      origin = offset_ray_origin(glm::vec3(sf.p), glm::vec3(side));
      from = sf.p;
    }
    return glm::dvec3(0.0);
  }

  // NEE at an oriented surface point in medium `cur`: the monochrome weights of beta * scale *
  // f * I cos / r^2 times the shadow transmittance, for the material's BRDF (w) and its
  // fluorescent lobe (w_fl); r = optical distance to the emitter. Zero when unlit.
  struct Nee {
    double w = 0, w_fl = 0, r = 0;
    int crossings = 0;  // interfaces crossed by the shadow ray (a delta event)
  };
  Nee nee(const Surface& sf, const Frame& frame, const glm::dvec3& wo_l, const glm::vec3& spawn,
          int cur, const glm::dvec3& beta, double scale, RayCounts& rays) const {
    // L = I(theta) f cos(theta_i) / r^2 (a point source is a delta in position and can only be
    // reached this way).
    Nee out;
    const glm::dvec3 epos = emitter_.position;
    const glm::dvec3 d = epos - sf.p;
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0)) return out;
    const double r = std::sqrt(r2);
    out.r = r;
    const glm::dvec3 wi = d / r;
    // Emitter behind the surface: only a translucent surface transmits (diffuse transmission).
    const bool through = !(glm::dot(sf.ng, wi) > 0);
    if (through && !sf.translucent && !(sf.rough_t > 0)) return out;
    const double intens = intensity(-wi);
    if (!(intens > 0)) return out;
    const glm::dvec3 wi_l = frame.to_local(wi);
    const double geo = intens * (through ? std::max(-wi_l.z, 0.0) : std::max(wi_l.z, 0.0)) / r2;
    // Same operation order as before these extensions (bit-identical legacy output).
    int cur_shadow = cur;  // medium the shadow ray starts in
    glm::dvec3 c = sf.rough_t > 0
                       ? beta * rough_mixture(sf, wo_l, wi_l, through, cur, cur_shadow) *
                             emitter_mean_color_ * geo
                       : beta * (through ? sf.dt_rgb / kPi : bsdf_eval(sf.bsdf, wo_l, wi_l)) *
                             emitter_mean_color_ * geo;
    const glm::vec3 org = through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
    if (specular_) c *= scale;
    double w = mean3(c);  // ToF is monochrome: mean of rgb
    glm::dvec3 cf(0.0);
    if (!through && sf.fl_albedo > 0 && wi_l.z > 0 && wo_l.z > 0) cf = beta * emitter_mean_color_ * geo * (scale * sf.fl_albedo / kPi);
    if (sf.rough_t > 0) cf *= 1.0 - sf.rough_t;  // the fluorescent lobe is part of the 1 - t rest
    if (!((w > 0 && std::isfinite(w)) || mean3(cf) > 0)) return out;
    ++rays.shadow;
    if (!specular_) {
      const glm::dvec3 to_e = epos - glm::dvec3(org);
      if (embree_.occluded(org, glm::vec3(to_e), 1.0f - 1e-4f)) return out;
      out.w = w > 0 && std::isfinite(w) ? w : 0.0;
      out.w_fl = mean3(cf);
      return out;
    }
    double extra = 0;
    const glm::dvec3 T = shadow_transmittance(org, sf.p, cur_shadow, rays, out.crossings, extra);
    out.r += extra;
    w = mean3(c * T);
    out.w = w > 0 && std::isfinite(w) ? w : 0.0;
    const double wf = mean3(cf * T);
    out.w_fl = wf > 0 && std::isfinite(wf) ? wf : 0.0;
    return out;
  }

  // Rough dielectric lobe of sf seen from medium `cur` in the frame oriented to wo: a sheet
  // (eta = its index, tinted by base colour) or a solid interface with eta = n_other / n_cur.
  RoughDielectric rough_lobe(const Surface& sf, int cur) const {
    RoughDielectric r;
    r.alpha = rough_alpha(sf.bsdf.roughness);
    r.thin = sf.medium < 0;
    if (r.thin) {
      r.eta = sf.ior;
      r.tint = sf.bsdf.base_color;
    } else {
      r.eta = (cur != sf.medium ? sf.ior : 1.0) / medium_ior(cur);
    }
    return r;
  }
  // f of a rough-transmission surface: (1 - t) (BRDF in front, diffuse transmission behind) +
  // t f_rough (docs/materials.md). `cur_after`: medium on the wi side.
  glm::dvec3 rough_mixture(const Surface& sf, const glm::dvec3& wo_l, const glm::dvec3& wi_l,
                           bool through, int cur, int& cur_after) const {
    const glm::dvec3 rest = through ? (sf.translucent ? sf.dt_rgb / kPi : glm::dvec3(0.0))
                                    : bsdf_eval(sf.bsdf, wo_l, wi_l);
    if (through && sf.medium >= 0) cur_after = cur != sf.medium ? sf.medium : -1;
    return (1.0 - sf.rough_t) * rest + sf.rough_t * rough_dielectric_eval(rough_lobe(sf, cur), wo_l, wi_l);
  }

  // NEE at a scattering point p inside medium `cur` for a path travelling along `dir`: beta *
  // phase(dir . wi) * I / r^2 * transmittance to the emitter (straight line).
  Nee nee_medium(const glm::dvec3& p, const glm::dvec3& dir, int cur, const glm::dvec3& beta,
                 RayCounts& rays) const {
    Nee out;
    const glm::dvec3 d = emitter_.position - p;
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0)) return out;
    const double r = std::sqrt(r2);
    const glm::dvec3 wi = d / r;
    const double intens = intensity(-wi);
    if (!(intens > 0)) return out;
    const glm::dvec3 c = beta * emitter_mean_color_ *
                         (intens * hg_phase(glm::dot(dir, wi), media_.media[cur].g) / r2);
    if (!(mean3(c) > 0)) return out;
    ++rays.shadow;
    double extra = 0;
    const glm::dvec3 T = shadow_transmittance(glm::vec3(p), p, cur, rays, out.crossings, extra);
    out.r = r + extra;
    const double w = mean3(c * T);
    out.w = w > 0 && std::isfinite(w) ? w : 0.0;
    return out;
  }

  // Delta part of an oriented surface with a delta lobe (sheet, mirror or solid interface seen
  // from medium `cur`): the direction and rgb weight of the reflected (reflect = true) or
  // transmitted branch, per unit probability of choosing the delta part at all. Mirror: F = base
  // + (1 - base)(1 - cos)^5 (glTF metal Fresnel); sheet: R_slab and (1 - R_slab) base
  // (thin_slab_reflectance); solid: exact dielectric F and 1 - F (fresnel_dielectric, relative
  // index n2 / n1), refracted by Snell's law. Throughput is basic radiance L / n^2, so refraction
  // carries no n^2 factor (it cancels between entering and leaving a solid).
  struct DeltaBranch {
    glm::dvec3 wi{0.0};
    glm::dvec3 weight{0.0};  // branch value (not divided by any choice probability)
    bool through = false;
    int medium_after = -1;   // medium the branch travels in
  };
  // Reflectance of the delta part of sf (for the reflect / transmit choice).
  double delta_reflectance(const Surface& sf, const glm::dvec3& wo, int cur) const {
    const double cos_o = glm::dot(wo, sf.ns);
    if (sf.medium >= 0) {
      const double n1 = medium_ior(cur), n2 = cur != sf.medium ? sf.ior : 1.0;
      return fresnel_dielectric(cos_o, n2 / n1);
    }
    return thin_slab_reflectance(cos_o, sf.ior);
  }
  DeltaBranch delta_branch(const Surface& sf, const glm::dvec3& wo, bool reflect, int cur) const {
    DeltaBranch b;
    b.medium_after = cur;
    const double cos_o = glm::dot(wo, sf.ns);
    if (!reflect) {
      b.through = true;
      if (sf.medium >= 0) {
        const bool entering = cur != sf.medium;
        const double n1 = medium_ior(cur), n2 = entering ? sf.ior : 1.0;
        if (!refract(wo, sf.ns, n2 / n1, b.wi)) return b;  // total internal reflection
        if (glm::dot(b.wi, sf.ng) >= 0) return b;
        b.weight = glm::dvec3(1.0 - fresnel_dielectric(cos_o, n2 / n1));
        b.medium_after = entering ? sf.medium : -1;
        return b;
      }
      b.wi = -wo;
      b.weight = (1.0 - thin_slab_reflectance(cos_o, sf.ior)) * sf.bsdf.base_color;
      return b;
    }
    b.wi = 2.0 * cos_o * sf.ns - wo;
    if (glm::dot(b.wi, sf.ng) <= 0) return b;  // shading normal sent it through: no branch
    if (sf.mirror) {
      const double m = std::pow(1.0 - std::clamp(cos_o, 0.0, 1.0), 5.0);
      b.weight = sf.bsdf.base_color + (glm::dvec3(1.0) - sf.bsdf.base_color) * m;
    } else {
      b.weight = glm::dvec3(delta_reflectance(sf, wo, cur));
    }
    return b;
  }

  // One camera sample through film point (x, y); dims from `rng` starting at 2.
  void trace(double x, double y, const SampleStream& rng, ContributionSink& sink,
             RayCounts& rays) const {
    const glm::dvec3 dir0 = camera_dir(x, y);
    ++rays.camera;
    Hit hit = embree_.intersect(glm::vec3(cam_pos_), glm::vec3(dir0));
    glm::dvec3 pos = cam_pos_, dir = dir0;  // start of the current segment, its direction
    int cur = -1;                           // medium of the current segment (-1 = air)
    double l_cam = 0;                       // optical length |x_k -> ... -> camera|
    glm::dvec3 beta(1.0);
    bool delta_path = false;   // a delta event on the camera path so far
    bool medium_path = false;  // a medium scattering event so far
    FluorTrace fl;             // fluorescent events so far
    int ndelta = 0, vertex = 0, mevent = 0;
    // k = index of the current non-delta scattering event (delta events do not count).
    int k = 1;
    auto classify = [&](int n, bool delta) {
      return path_class(n, delta, medium_path, fl.count > 0);
    };
    while (true) {
      // Segment from pos along dir to the hit, inside medium cur: free flight (scattering media),
      // Beer-Lambert absorption, optical length n l.
      Surface sf;
      double seg = std::numeric_limits<double>::infinity();
      if (hit.valid()) {
        sf = surface(hit);
        seg = glm::length(sf.p - pos);
      }
      if (cur >= 0) {
        const Medium& M = media_.media[cur];
        if (scattering_ && M.scatters()) {
          const std::uint64_t mdim = kMediumDims + 4 * static_cast<std::uint64_t>(mevent);
          const double t = -std::log(1.0 - rng.get(mdim)) / M.sigma_t();
          if (t < seg) {
            // Scattering event at pos + t dir: weight sigma_s / sigma_t (free-flight pdf
            // sigma_t exp(-sigma_t t) against transmittance exp(-sigma_t t) times sigma_s).
            ++mevent;
            ++rays.medium;
            pos += t * dir;
            l_cam += M.ior * t;
            beta *= M.rgb_transmittance(t) * (M.sigma_s / M.sigma_t());
            medium_path = true;
            ndelta = 0;
            const Nee ne = nee_medium(pos, dir, cur, beta, rays);
            if (ne.w > 0) sink.add(classify(k, true), k, ne.w, l_cam + ne.r, fl.count ? &fl : nullptr);
            if (k == s_.max_bounces) break;
            if (k >= s_.rr_start) {
              const double q = std::min(1.0, std::max({beta.x, beta.y, beta.z}));
              if (!(rng.get(mdim + 3) < q)) break;
              beta /= q;
            }
            dir = hg_sample(dir, M.g, rng.get(mdim + 1), rng.get(mdim + 2));
            ++k;
            ++rays.extension;
            hit = embree_.intersect(glm::vec3(pos), glm::vec3(dir));
            continue;
          }
        }
        if (!hit.valid()) break;
        // Survived the free flight (probability exp(-sigma_t l) = its transmittance): only the
        // rgb absorption of KHR_materials_volume remains.
        beta *= M.rgb_transmittance(seg);
        l_cam += M.ior * seg;
      } else {
        if (!hit.valid()) break;
        l_cam += seg;
      }
      const glm::dvec3 wo = -dir;
      orient(sf, wo);
      const Frame frame(sf.ns);
      const glm::dvec3 wo_l = frame.to_local(wo);
      const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));
      const double p_delta = specular_ ? sf.p_delta() : 0.0;
      pos = sf.p;

      // Next-event estimation on the non-delta part (weight 1 - p_delta).
      if (p_delta < 1.0) {
        const Nee ne = nee(sf, frame, wo_l, spawn, cur, beta, 1.0 - p_delta, rays);
        if (ne.w > 0)
          sink.add(classify(k, delta_path || ne.crossings > 0), k, ne.w, l_cam + ne.r,
                   fl.count ? &fl : nullptr);
        if (ne.w_fl > 0 && fl.count < kMaxFluorEvents) {
          // Fluorescent re-emission at this vertex: its delay sampled for the histogram.
          FluorTrace f2 = fl;
          f2.tau[f2.count++] = sf.fl_tau;
          const double u = rng.get(kFluorDims + 2 * static_cast<std::uint64_t>(vertex) + 1);
          f2.delay_m += kSpeedOfLight * sf.fl_tau * -std::log(1.0 - u);
          ++rays.fluor;
          sink.add(Channel::Fluorescence, k, ne.w_fl, l_cam + ne.r, &f2);
        }
      }

      // Delta event, chosen with probability p_delta, then reflect / transmit with
      // probability R / T (weights divided by the choice probabilities).
      if (p_delta > 0) {
        const std::uint64_t ddim = kDeltaDims + 2 * static_cast<std::uint64_t>(vertex);
        ++vertex;
        if (p_delta >= 1.0 || rng.get(ddim) < p_delta) {
          if (++ndelta > kMaxDeltaEvents) break;
          DeltaBranch b;
          if (sf.mirror) {
            b = delta_branch(sf, wo, true, cur);
          } else {
            const double R = delta_reflectance(sf, wo, cur);
            const bool refl = rng.get(ddim + 1) < R;
            b = delta_branch(sf, wo, refl, cur);
            b.weight /= refl ? R : 1.0 - R;
          }
          if (!(b.weight.x + b.weight.y + b.weight.z > 0)) break;
          beta *= b.weight;
          delta_path = true;
          ++rays.delta;
          ++rays.extension;
          const glm::vec3 org =
              b.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
          cur = b.medium_after;
          dir = b.wi;
          hit = embree_.intersect(org, glm::vec3(b.wi));
          continue;  // k unchanged
        }
      } else {
        ++vertex;
      }
      if (k == s_.max_bounces) break;

      // Extend the path by sampling the BRDF, or (fluorescent surface) the fluorescent lobe, or
      // (translucent surface) the diffuse transmission lobe.
      const std::uint64_t dim = 2 + 4 * static_cast<std::uint64_t>(k - 1);
      glm::dvec3 wi;
      glm::vec3 org = spawn;
      // The elastic part: BRDF sample, or with probability pt the Lambertian transmission lobe
      // (cosine sampled on the back side: f_t cos / pdf = dt_rgb). Weight divided by the choice.
      auto elastic = [&](glm::dvec3& w_out) -> bool {
        double pt = 0;
        if (sf.translucent) {
          const double at = mean3(sf.dt_rgb);
          const double ar = (1.0 - sf.bsdf.metallic) * sf.bsdf.diffuse_scale * mean3(sf.bsdf.base_color) +
                            sf.bsdf.metallic + 0.04;
          pt = std::clamp(at / (at + ar), 0.1, 0.9);
          if (rng.get(kDiffuseTransDims + static_cast<std::uint64_t>(vertex - 1)) < pt) {
            glm::dvec3 l = sample_cosine_hemisphere(rng.get(dim + 1), rng.get(dim + 2));
            l.z = -l.z;
            wi = frame.to_world(l);
            if (glm::dot(wi, sf.ng) >= 0) return false;
            w_out = sf.dt_rgb / pt;
            org = offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng));
            return true;
          }
        }
        const BsdfSample bs = bsdf_sample(sf.bsdf, wo_l, rng.get(dim), rng.get(dim + 1), rng.get(dim + 2));
        if (!bs.valid) return false;
        wi = frame.to_world(bs.wi);
        if (glm::dot(wi, sf.ng) <= 0) return false;  // shading normal sent it through the surface
        w_out = pt > 0 ? bs.weight / (1.0 - pt) : bs.weight;
        return true;
      };
      // Rough transmission surface: its microfacet dielectric lobe with probability t (u for the
      // lobe choice and the reflect / transmit choice from this vertex's unused delta dims, so
      // that as roughness -> 0 the choices match the smooth surface's), else the rest / (1 - t).
      double rest_scale = 1.0;
      bool rough_event = false;
      if (sf.rough_t > 0) {
        const std::uint64_t rdim = kDeltaDims + 2 * static_cast<std::uint64_t>(vertex - 1);
        if (sf.rough_t >= 1.0 || rng.get(rdim) < sf.rough_t) {
          const BsdfSample bs = rough_dielectric_sample(rough_lobe(sf, cur), wo_l, rng.get(rdim + 1),
                                                        rng.get(dim + 1), rng.get(dim + 2));
          if (!bs.valid) break;
          wi = frame.to_world(bs.wi);
          const bool through = bs.wi.z < 0;
          if ((glm::dot(wi, sf.ng) < 0) != through) break;  // shading normal disagrees: no path
          beta *= bs.weight;
          if (through) {
            org = offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng));
            if (sf.medium >= 0) cur = cur != sf.medium ? sf.medium : -1;
          }
          rough_event = true;
        } else {
          rest_scale = 1.0 / (1.0 - sf.rough_t);
        }
      }
      if (rough_event) {
        // direction and weight set above
      } else if (sf.fl_albedo > 0) {
        const double pf = std::clamp(sf.fl_albedo / (sf.fl_albedo + mean3(sf.bsdf.base_color)), 0.1, 0.9);
        const std::uint64_t fdim = kFluorDims + 2 * static_cast<std::uint64_t>(vertex - 1);
        if (rng.get(fdim) < pf) {
          if (fl.count >= kMaxFluorEvents || wo_l.z <= 0) break;
          // Lambertian re-emission, cosine sampled: f cos / pdf = fl_albedo.
          wi = frame.to_world(sample_cosine_hemisphere(rng.get(dim + 1), rng.get(dim + 2)));
          if (glm::dot(wi, sf.ng) <= 0) break;
          beta *= sf.fl_albedo / pf;
          fl.tau[fl.count++] = sf.fl_tau;
          fl.delay_m += kSpeedOfLight * sf.fl_tau * -std::log(1.0 - rng.get(fdim + 1));
          ++rays.fluor;
        } else {
          glm::dvec3 w;
          if (!elastic(w)) break;
          beta *= w / (1.0 - pf);
        }
      } else {
        glm::dvec3 w;
        if (!elastic(w)) break;
        beta *= w;
      }
      if (rest_scale != 1.0) beta *= rest_scale;
      if (k >= s_.rr_start) {
        const double q = std::min(1.0, std::max({beta.x, beta.y, beta.z}));
        if (!(rng.get(dim + 3) < q)) break;
        beta /= q;
      }
      ++rays.extension;
      ndelta = 0;
      dir = wi;
      hit = embree_.intersect(org, glm::vec3(wi));
      ++k;
    }
  }

  // One discrete return: range L/2 (m) and amplitude.
  struct Return {
    double range = 0, amp = 0;
  };
  // Deterministic delta tree of the ray origin + t dir in medium `cur`: at
  // every vertex the NEE value of the non-delta part (as trace() computes it, with the delta
  // weights of the branch instead of sampled choices, elastic BRDF only), then both delta
  // branches (reflection and refraction at solids) up to `depth` delta events. Segments inside a
  // medium count n l and attenuate by the ballistic (unscattered) transmittance.
  void returns_tree(const glm::vec3& origin, const glm::dvec3& prev_p, const glm::dvec3& dir,
                    double l_cam, glm::dvec3 beta, int depth, int cur, std::vector<Return>& out,
                    RayCounts& rays) const {
    ++rays.extension;
    const Hit hit = embree_.intersect(origin, glm::vec3(dir));
    if (!hit.valid()) return;
    Surface sf = surface(hit);
    const glm::dvec3 wo = -dir;
    const double seg = glm::length(sf.p - prev_p);
    if (cur >= 0) {
      l_cam += media_.media[cur].ior * seg;
      beta *= media_.media[cur].transmittance(seg);
      // A branch carrying less than kMinReturnThroughput of the camera ray (the ballistic path
      // through a scattering medium: exp(-sigma_t l)) has no return a solver could find.
      if (std::max({beta.x, beta.y, beta.z}) < kMinReturnThroughput) return;
    } else {
      l_cam += seg;
    }
    orient(sf, wo);
    const Frame frame(sf.ns);
    const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));
    const double p_delta = specular_ ? sf.p_delta() : 0.0;
    if (p_delta < 1.0) {
      const Nee ne = nee(sf, frame, frame.to_local(wo), spawn, cur, beta, 1.0 - p_delta, rays);
      if (ne.w > 0) out.push_back({0.5 * (l_cam + ne.r), ne.w});
    }
    if (p_delta > 0 && depth > 0) {
      for (int refl = 1; refl >= 0; --refl) {
        if (sf.mirror && !refl) continue;
        const DeltaBranch b = delta_branch(sf, wo, refl == 1, cur);
        const glm::dvec3 w = beta * p_delta * b.weight;
        if (!(w.x + w.y + w.z > 0)) continue;
        const glm::vec3 org =
            b.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
        returns_tree(org, sf.p, b.wi, l_cam, w, depth - 1, b.medium_after, out, rays);
      }
    }
  }

 private:
  const scene::Scene& scene_;
  const scene::Emitter& emitter_;
  const RenderSettings& s_;
  const EmbreeScene& embree_;
  glm::dvec3 cam_pos_, right_, up_, forward_;
  double tan_x_ = 1, tan_y_ = 1;
  glm::dvec3 emitter_dir_;
  glm::dvec3 emitter_mean_color_;
  MediaTable media_;
  bool specular_ = false;    // the scene has sheets, mirrors, solids or subsurface media
  bool scattering_ = false;  // some medium scatters (free-flight sampling entered)
  bool fluor_ = false;       // some material fluoresces
  bool translucent_ = false; // some material has diffuse transmission
  bool rough_ = false;       // some material has rough transmission (settings.rough_transmission)
};

}  // namespace

RenderResult render(const scene::Scene& scene, const scene::Camera& camera,
                    const scene::Emitter& emitter, const RenderSettings& s,
                    const ProgressFn& progress) {
  validate(s);
  const EmbreeScene embree(scene);
  return render_with(scene, embree, camera, emitter, s, progress);
}

Intrinsics intrinsics_for(const scene::Camera& camera, int width, int height) {
  Intrinsics k;
  k.fy = 0.5 * height / std::tan(0.5 * camera.yfov);
  k.fx = k.fy;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

namespace {

// The render's entry checks of what the scene's loader does not see: a camera or emitter from
// the command line, a rig or a dataset pose (ranges of scene.h). Throws std::invalid_argument
// naming the camera's or emitter's origin.
void check_viewpoint(const scene::Camera& camera, const scene::Emitter& emitter) {
  auto where = [](const scene::SourceLoc& loc, const char* what) {
    return std::string(what) + (loc.str().empty() ? std::string() : " (" + loc.str() + ")");
  };
  auto in_range = [](const glm::dvec3& p) {
    return std::abs(p.x) <= scene::kMaxCoordinate && std::abs(p.y) <= scene::kMaxCoordinate &&
           std::abs(p.z) <= scene::kMaxCoordinate;
  };
  auto vec = [](const glm::dvec3& p) { return "(" + str(p.x) + ", " + str(p.y) + ", " + str(p.z) + ")"; };
  const std::string range = " is outside the supported range |x|, |y|, |z| <= 1e+07 m (docs/scenes.md)";
  const glm::dvec3 cam(camera.camera_to_world[3]);
  if (!in_range(cam)) throw std::invalid_argument(where(camera.loc, "camera") + ": position " + vec(cam) + range);
  if (!(camera.yfov >= scene::kMinYfov && camera.yfov <= scene::kMaxYfov))
    throw std::invalid_argument(where(camera.loc, "camera") + ": yfov must be in [1e-05, pi - 1e-05] rad, got " +
                                str(camera.yfov));
  if (!in_range(emitter.position))
    throw std::invalid_argument(where(emitter.loc, "emitter") + ": position " + vec(emitter.position) + range);
  if (!(emitter.intensity >= 0 && emitter.intensity <= scene::kMaxIntensity))
    throw std::invalid_argument(where(emitter.loc, "emitter") + ": intensity must be in [0, 1e+12] W/sr, got " +
                                str(emitter.intensity));
  for (int c = 0; c < 3; ++c)
    if (!(emitter.color[c] >= 0 && emitter.color[c] <= 1))
      throw std::invalid_argument(where(emitter.loc, "emitter") + ": colour must be in [0, 1], got " +
                                  str(emitter.color[c]));
}

}  // namespace

RenderResult render_with(const scene::Scene& scene, const EmbreeScene& embree,
                         const scene::Camera& camera, const scene::Emitter& emitter,
                         const RenderSettings& s, const ProgressFn& progress) {
  validate(s);
  check_viewpoint(camera, emitter);
  for (const scene::Material& m : scene.materials)  // the histogram's delay tail must stay finite
    if (m.fluorescence && !(m.fluorescence->lifetime_s >= scene::kMinLifetime &&
                            m.fluorescence->lifetime_s <= scene::kMaxLifetime))
      throw std::invalid_argument(m.loc.str() + ": fluorescence lifetime must be in [1e-15, 1] s, got " +
                                  str(m.fluorescence->lifetime_s));
  if (emitter.type == scene::Emitter::Type::Spot && !(glm::length(emitter.direction) > 0))
    bad("spot emitter direction must be non-zero");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(emitter.position[i]) || !std::isfinite(emitter.direction[i]))
      bad("emitter position and direction must be finite");
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(camera.camera_to_world[i][j])) bad("camera_to_world must be finite");
  const auto t0 = std::chrono::steady_clock::now();

  const Integrator integ(scene, embree, camera, emitter, s);
  const int W = s.width, H = s.height, F = static_cast<int>(s.frequencies_hz.size());
  const std::size_t npix = static_cast<std::size_t>(W) * H;

  RenderResult res;
  res.width = W;
  res.height = H;
  res.channels = channel_names(s);
  const int C = static_cast<int>(res.channels.size());
  const bool classes = s.path_classes;
  res.frequencies_hz = s.frequencies_hz;
  res.camera = camera;
  res.emitter = emitter;
  res.intrinsics = intrinsics_for(camera, W, H);
  const double out_aspect = static_cast<double>(W) / H;
  if (camera.aspect_ratio > 0 && std::abs(camera.aspect_ratio / out_aspect - 1.0) > 1e-3) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  ": camera aspectRatio %.6g differs from the output's %dx%d (%.6g); rendered with "
                  "square pixels at %.6g, yfov kept (docs/conventions.md)",
                  camera.aspect_ratio, W, H, out_aspect, out_aspect);
    res.warnings.push_back((camera.loc.str().empty() ? std::string("camera") : camera.loc.str()) + buf);
  }
  if (F > 0) res.phasors.assign(C * F * npix, {0.0f, 0.0f});
  if (s.steady) res.steady.assign(C * npix, 0.0f);
  int T = 0;
  if (s.transient.enabled) {
    // Bounds recomputed from the meshes, so that a hand-built scene needs no compute_bounds.
    scene::Bounds bounds{glm::dvec3(std::numeric_limits<double>::infinity()),
                         glm::dvec3(-std::numeric_limits<double>::infinity())};
    for (const scene::Mesh& m : scene.meshes)
      for (const glm::vec3& p : m.positions) {
        bounds.lo = glm::min(bounds.lo, glm::dvec3(p));
        bounds.hi = glm::max(bounds.hi, glm::dvec3(p));
      }
    if (bounds.lo.x > bounds.hi.x) bounds = scene::Bounds{};
    double tau_max = 0;
    for (const scene::Material& m : scene.materials)
      if (m.fluorescence) tau_max = std::max(tau_max, m.fluorescence->lifetime_s);
    res.axis = transient_axis(bounds, integ.camera_position(), emitter.position, s,
                              kFluorescenceTailLifetimes * kSpeedOfLight * tau_max);
    if (s.transient.start_m < 0 && !(s.transient.bin_width_m > 0) && s.transient.bins <= 0) {
      // All defaults: the geometric bound, tightened to where a pilot finds the light.
      res.axis = pilot_default_axis(res.axis, s, [&](double x, double y, const SampleStream& rng, ContributionSink& sink) {
        Integrator::RayCounts rays;
        integ.trace(x, y, rng, sink, rays);
      });
    }
    T = res.axis.bins;
    res.transient.assign(C * npix * T, 0.0f);
  }
  GroundTruth& gt = res.gt;
  gt.distance.assign(npix, 0.0f);
  gt.depth.assign(npix, 0.0f);
  gt.range.assign(npix, 0.0f);
  gt.normal.assign(3 * npix, 0.0f);
  gt.base_color.assign(3 * npix, 0.0f);
  gt.object_id.assign(npix, -1);
  gt.material_id.assign(npix, -1);
  const int K = std::max(0, s.max_returns);
  gt.max_returns = K;
  gt.returns.assign(npix * K * 2, 0.0f);
  gt.returns_count.assign(npix, 0);

  std::vector<double> kf(F);
  for (int f = 0; f < F; ++f) kf[f] = kTwoPi * s.frequencies_hz[f] / kSpeedOfLight;

  const int ts = s.tile_size;
  const int ntx = (W + ts - 1) / ts, nty = (H + ts - 1) / ts;
  const int ntiles = ntx * nty;
  struct TileStats {
    Integrator::RayCounts rays;
    std::uint64_t oor = 0;
    double oor_w = 0;
  };
  std::vector<TileStats> tile_stats(ntiles);
  std::atomic<std::int64_t> done{0};
  const double inv_spp = 1.0 / s.spp;

  auto run_tile = [&](int tile) {
    const int x0 = (tile % ntx) * ts, y0 = (tile / ntx) * ts;
    const int x1 = std::min(x0 + ts, W), y1 = std::min(y0 + ts, H);
    PixelAccum acc;
    acc.init(F, T, &kf, res.axis, s.bounce_classes);
    TileStats& st = tile_stats[tile];
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const std::size_t pix = static_cast<std::size_t>(y) * W + x;
        acc.reset();
        for (int n = 0; n < s.spp; ++n) {
          const SampleStream rng(s.seed, pix, static_cast<std::uint64_t>(n));
          integ.trace(x + rng.get(0), y + rng.get(1), rng, acc, st.rays);
        }
        acc.store(res, pix, npix, inv_spp, classes);
        st.oor += acc.out_of_range;
        st.oor_w += acc.out_of_range_w * inv_spp;
        acc.out_of_range = 0;
        acc.out_of_range_w = 0;

        // Ground truth from the ray through the pixel centre.
        const glm::dvec3 dir = integ.camera_dir(x + 0.5, y + 0.5);
        ++st.rays.camera;
        const Hit h = integ.embree().intersect(glm::vec3(integ.camera_position()), glm::vec3(dir));
        if (h.valid()) {
          const Surface sf = integ.surface(h);
          const glm::dvec3 v = sf.p - integ.camera_position();
          gt.distance[pix] = static_cast<float>(glm::length(v));
          gt.depth[pix] = static_cast<float>(glm::dot(v, integ.forward()));
          gt.range[pix] = static_cast<float>(
              0.5 * (glm::length(emitter.position - sf.p) + glm::length(v)));
          glm::dvec3 n = sf.ns;
          if (glm::dot(n, -dir) < 0) n = -n;
          glm::dvec3 bc = sf.bsdf.base_color;
          for (int c = 0; c < 3; ++c) {
            gt.normal[3 * pix + c] = static_cast<float>(n[c]);
            gt.base_color[3 * pix + c] = static_cast<float>(bc[c]);
          }
          gt.object_id[pix] = sf.object_id;
          gt.material_id[pix] = sf.material_id;
        }
        if (K > 0) {
          std::vector<Integrator::Return> ret;
          Integrator::RayCounts uncounted;  // ground-truth rays are not in RenderStats
          integ.returns_tree(glm::vec3(integ.camera_position()), integ.camera_position(), dir, 0.0,
                             glm::dvec3(1.0), s.return_depth, -1, ret, uncounted);
          // Keep the K largest amplitudes (ties: shorter range first), then sort by range.
          std::sort(ret.begin(), ret.end(), [](const auto& a, const auto& b) {
            return a.amp != b.amp ? a.amp > b.amp : a.range < b.range;
          });
          if (static_cast<int>(ret.size()) > K) ret.resize(K);
          std::sort(ret.begin(), ret.end(), [](const auto& a, const auto& b) {
            return a.range != b.range ? a.range < b.range : a.amp > b.amp;
          });
          for (std::size_t q = 0; q < ret.size(); ++q) {
            gt.returns[(pix * K + q) * 2] = static_cast<float>(ret[q].range);
            gt.returns[(pix * K + q) * 2 + 1] = static_cast<float>(ret[q].amp);
          }
          gt.returns_count[pix] = static_cast<std::uint8_t>(ret.size());
        }
      }
    const std::int64_t now = done.fetch_add((x1 - x0) * (y1 - y0)) + (x1 - x0) * (y1 - y0);
    if (progress) progress(now, static_cast<std::int64_t>(npix));
  };

  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, ntiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) run_tile(t);
    });
  });

  // Reduce per-tile statistics in tile order (deterministic).
  for (const TileStats& st : tile_stats) {
    res.stats.camera_rays += st.rays.camera;
    res.stats.shadow_rays += st.rays.shadow;
    res.stats.extension_rays += st.rays.extension;
    res.stats.specular_events += st.rays.delta;
    res.stats.sheet_shadow_hits += st.rays.sheet_shadow;
    res.stats.medium_events += st.rays.medium;
    res.stats.fluorescence_events += st.rays.fluor;
    res.stats.transient_out_of_range += st.oor;
    res.stats.transient_out_of_range_weight += st.oor_w;
  }
  res.stats.samples = static_cast<std::uint64_t>(npix) * s.spp;
  res.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tof::render
