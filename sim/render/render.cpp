// The transient path tracer: unidirectional paths from the camera with next-event
// estimation to the ToF emitter; every contribution carries its optical path length.
// Estimator, units and conventions: docs/rendering.md.
#include "sim/render/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <stdexcept>
#include <string>

#include "sim/render/bsdf.h"
#include "sim/render/embree_scene.h"
#include "sim/render/render_detail.h"
#include "sim/render/rng.h"
#include "tof/conventions.h"

namespace tof::render {

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Total: return "total";
    case Channel::Direct: return "direct";
    case Channel::Indirect: return "inter_reflection";
    case Channel::Specular: return "specular";
    case Channel::Bounce2: return "bounce_2";
    case Channel::Bounce3: return "bounce_3";
    case Channel::Bounce4Plus: return "bounce_4plus";
  }
  return "unknown";
}

std::vector<std::string> channel_names(const RenderSettings& s) {
  const int C = s.path_classes ? kNumPathClassChannels : kNumChannels;
  std::vector<std::string> names;
  for (int c = 0; c < C; ++c) names.push_back(channel_name(static_cast<Channel>(c)));
  return names;
}

namespace {

[[noreturn]] void bad(const std::string& msg) { throw std::invalid_argument("render settings: " + msg); }

template <class T>
std::string str(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
    return buf;
  } else {
    return std::to_string(v);
  }
}

double point_box_distance(const glm::dvec3& p, const scene::Bounds& b) {
  const glm::dvec3 d = glm::max(glm::max(b.lo - p, p - b.hi), glm::dvec3(0.0));
  return glm::length(d);
}

double point_box_farthest(const glm::dvec3& p, const scene::Bounds& b) {
  const glm::dvec3 d = glm::max(glm::abs(p - b.lo), glm::abs(p - b.hi));
  return glm::length(d);
}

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
};

// Upper bounds that keep delta chains finite (two facing mirrors).
constexpr int kMaxDeltaEvents = 32;
constexpr int kMaxShadowSheets = 32;
// First random dimension of the delta-event choices (2 per vertex), far above the BRDF dims.
constexpr std::uint64_t kDeltaDims = 1u << 20;

// Path class of a contribution with n non-delta scattering events (render.h, Channel).
Channel path_class(int n, bool delta) {
  return n >= 2 ? Channel::Indirect : delta ? Channel::Specular : Channel::Direct;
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
    const double aspect = camera.aspect_ratio > 0 ? camera.aspect_ratio
                                                  : static_cast<double>(s.width) / s.height;
    tan_y_ = std::tan(0.5 * camera.yfov);
    tan_x_ = tan_y_ * aspect;
    emitter_dir_ = glm::normalize(emitter.direction);
    emitter_mean_color_ = emitter.color;
    // Checked once per scene: without sheets or mirrors no delta code path is entered.
    for (const scene::Material& m : scene.materials) {
      if (m.transmission && m.transmission->factor > 0) specular_ = true;
      if (s.brdf != BrdfModel::Lambertian && m.metallic == 1.0f && m.roughness == 0.0f)
        specular_ = true;
    }
  }

  bool specular_scene() const { return specular_; }

  const EmbreeScene& embree() const { return embree_; }
  const glm::dvec3& camera_position() const { return cam_pos_; }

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
    if (m.material >= 0 && m.material < static_cast<int>(scene_.materials.size())) {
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
    if (specular_ && m.material >= 0 && m.material < static_cast<int>(scene_.materials.size())) {
      const scene::Material& mat = scene_.materials[m.material];
      if (mat.transmission && mat.transmission->factor > 0) {
        s.sheet = std::clamp(static_cast<double>(mat.transmission->factor), 0.0, 1.0);
        s.ior = std::max(1.0, static_cast<double>(mat.transmission->ior));
      } else if (!b.lambertian && b.metallic == 1.0 && b.roughness == 0.0) {
        s.mirror = true;
      }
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

  // Receives one contribution: weight w, optical path length L, path class ch (Direct,
  // Indirect or Specular) with n non-delta scattering events.
  struct Sink {
    virtual void add(Channel ch, int n, double w, double L) = 0;
  };
  struct RayCounts {
    std::uint64_t camera = 0, shadow = 0, extension = 0, delta = 0, sheet_shadow = 0;
  };

  // Turns both normals of sf to the side of wo (two-sided surfaces).
  static void orient(Surface& sf, const glm::dvec3& wo) {
    if (glm::dot(sf.ng, wo) < 0) sf.ng = -sf.ng;
    if (glm::dot(sf.ns, sf.ng) < 0) sf.ns = -sf.ns;
    if (glm::dot(sf.ns, wo) <= 0) sf.ns = sf.ng;  // grazing: shading normal unusable
  }

  // Transmittance (rgb) from `origin` to the emitter: 0 when an opaque surface blocks the
  // segment, else the product over the thin smooth sheets crossed of t (1 - R_slab(cos)) base
  // (thin_slab_reflectance). Only called in scenes with delta materials.
  glm::dvec3 shadow_transmittance(glm::vec3 origin, RayCounts& rays, int& sheets) const {
    glm::dvec3 T(1.0);
    for (int i = 0; i < kMaxShadowSheets; ++i) {
      const glm::dvec3 to_e = emitter_.position - glm::dvec3(origin);
      const Hit h = embree_.intersect(origin, glm::vec3(to_e), 0.0f, 1.0f - 1e-4f);
      if (!h.valid()) return T;
      const Surface sf = surface(h);
      if (!(sf.sheet > 0)) return glm::dvec3(0.0);
      const glm::dvec3 dir = glm::normalize(to_e);
      const double cos_i = std::abs(glm::dot(dir, sf.ns));
      T *= sf.sheet * (1.0 - thin_slab_reflectance(cos_i, sf.ior)) * sf.bsdf.base_color;
      ++sheets;
      ++rays.sheet_shadow;
      ++rays.shadow;
      const glm::dvec3 side = glm::dot(sf.ng, dir) > 0 ? sf.ng : -sf.ng;
      origin = offset_ray_origin(glm::vec3(sf.p), glm::vec3(side));
    }
    return glm::dvec3(0.0);
  }

  // NEE at an oriented surface point: the monochrome weight of beta * scale * f * I cos / r^2
  // times the shadow transmittance, and the emitter distance r. Returns 0 when unlit.
  double nee(const Surface& sf, const Frame& frame, const glm::dvec3& wo_l, const glm::vec3& spawn,
             const glm::dvec3& beta, double scale, RayCounts& rays, int& sheets,
             double& r_out) const {
    // L = I(theta) f cos(theta_i) / r^2 (a point source is a delta in position and can only be
    // reached this way).
    const glm::dvec3 epos = emitter_.position;
    const glm::dvec3 d = epos - sf.p;
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0)) return 0.0;
    const double r = std::sqrt(r2);
    r_out = r;
    const glm::dvec3 wi = d / r;
    const double intens = glm::dot(sf.ng, wi) > 0 ? intensity(-wi) : 0.0;
    if (!(intens > 0)) return 0.0;
    const glm::dvec3 wi_l = frame.to_local(wi);
    glm::dvec3 c = beta * bsdf_eval(sf.bsdf, wo_l, wi_l) * emitter_mean_color_ *
                   (intens * std::max(wi_l.z, 0.0) / r2);
    if (specular_) c *= scale;
    double w = (c.x + c.y + c.z) / 3.0;  // ToF is monochrome: mean of rgb
    if (!(w > 0 && std::isfinite(w))) return 0.0;
    ++rays.shadow;
    if (!specular_) {
      const glm::dvec3 to_e = epos - glm::dvec3(spawn);
      return embree_.occluded(spawn, glm::vec3(to_e), 1.0f - 1e-4f) ? 0.0 : w;
    }
    const glm::dvec3 T = shadow_transmittance(spawn, rays, sheets);
    c *= T;
    w = (c.x + c.y + c.z) / 3.0;
    return w > 0 && std::isfinite(w) ? w : 0.0;
  }

  // Delta part of an oriented surface with a delta lobe (sheet or mirror): the direction and
  // rgb weight of the reflected (reflect = true) or transmitted branch, per unit probability of
  // choosing the delta part at all. Mirror: F = base + (1 - base)(1 - cos)^5 (glTF metal
  // Fresnel); sheet: R_slab and (1 - R_slab) base (thin_slab_reflectance).
  struct DeltaBranch {
    glm::dvec3 wi{0.0};
    glm::dvec3 weight{0.0};  // branch value (not divided by any choice probability)
    bool through = false;
  };
  DeltaBranch delta_branch(const Surface& sf, const glm::dvec3& wo, bool reflect) const {
    DeltaBranch b;
    const double cos_o = glm::dot(wo, sf.ns);
    if (!reflect) {
      b.wi = -wo;
      b.through = true;
      b.weight = (1.0 - thin_slab_reflectance(cos_o, sf.ior)) * sf.bsdf.base_color;
      return b;
    }
    b.wi = 2.0 * cos_o * sf.ns - wo;
    if (glm::dot(b.wi, sf.ng) <= 0) return b;  // shading normal sent it through: no branch
    if (sf.mirror) {
      const double m = std::pow(1.0 - std::clamp(cos_o, 0.0, 1.0), 5.0);
      b.weight = sf.bsdf.base_color + (glm::dvec3(1.0) - sf.bsdf.base_color) * m;
    } else {
      b.weight = glm::dvec3(thin_slab_reflectance(cos_o, sf.ior));
    }
    return b;
  }

  // One camera sample through film point (x, y); dims from `rng` starting at 2.
  void trace(double x, double y, const SampleStream& rng, Sink& sink, RayCounts& rays) const {
    const glm::dvec3 dir0 = camera_dir(x, y);
    ++rays.camera;
    Hit hit = embree_.intersect(glm::vec3(cam_pos_), glm::vec3(dir0));
    if (!hit.valid()) return;
    Surface sf = surface(hit);
    glm::dvec3 wo = -dir0;
    double l_cam = glm::length(sf.p - cam_pos_);  // |x_k -> ... -> camera|
    glm::dvec3 beta(1.0);
    bool delta_path = false;  // a delta event on the camera path so far
    int ndelta = 0, vertex = 0;
    // k = index of the current non-delta scattering event (delta events do not count).
    for (int k = 1; k <= s_.max_bounces; ++vertex) {
      orient(sf, wo);
      const Frame frame(sf.ns);
      const glm::dvec3 wo_l = frame.to_local(wo);
      const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));
      const double p_delta = specular_ ? (sf.mirror ? 1.0 : sf.sheet) : 0.0;

      // Next-event estimation on the non-delta part (weight 1 - p_delta).
      if (p_delta < 1.0) {
        int sheets = 0;
        double r = 0;
        const double w = nee(sf, frame, wo_l, spawn, beta, 1.0 - p_delta, rays, sheets, r);
        if (w > 0) sink.add(path_class(k, delta_path || sheets > 0), k, w, l_cam + r);
      }

      // Delta event, chosen with probability p_delta, then reflect / transmit with
      // probability R / T (weights divided by the choice probabilities).
      if (p_delta > 0) {
        const std::uint64_t ddim = kDeltaDims + 2 * static_cast<std::uint64_t>(vertex);
        if (p_delta >= 1.0 || rng.get(ddim) < p_delta) {
          if (++ndelta > kMaxDeltaEvents) break;
          DeltaBranch b;
          if (sf.mirror) {
            b = delta_branch(sf, wo, true);
          } else {
            const double R = thin_slab_reflectance(glm::dot(wo, sf.ns), sf.ior);
            const bool refl = rng.get(ddim + 1) < R;
            b = delta_branch(sf, wo, refl);
            b.weight /= refl ? R : 1.0 - R;
          }
          if (!(b.weight.x + b.weight.y + b.weight.z > 0)) break;
          beta *= b.weight;
          delta_path = true;
          ++rays.delta;
          ++rays.extension;
          const glm::vec3 org =
              b.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
          hit = embree_.intersect(org, glm::vec3(b.wi));
          if (!hit.valid()) break;
          const glm::dvec3 prev = sf.p;
          sf = surface(hit);
          l_cam += glm::length(sf.p - prev);  // thin sheets add no optical path
          wo = -b.wi;
          continue;  // k unchanged
        }
      }
      if (k == s_.max_bounces) break;

      // Extend the path by sampling the BRDF.
      const std::uint64_t dim = 2 + 4 * static_cast<std::uint64_t>(k - 1);
      const BsdfSample bs = bsdf_sample(sf.bsdf, wo_l, rng.get(dim), rng.get(dim + 1),
                                        rng.get(dim + 2));
      if (!bs.valid) break;
      const glm::dvec3 wi = frame.to_world(bs.wi);
      if (glm::dot(wi, sf.ng) <= 0) break;  // shading normal sent it through the surface
      beta *= bs.weight;
      if (k >= s_.rr_start) {
        const double q = std::min(1.0, std::max({beta.x, beta.y, beta.z}));
        if (!(rng.get(dim + 3) < q)) break;
        beta /= q;
      }
      ++rays.extension;
      hit = embree_.intersect(spawn, glm::vec3(wi));
      if (!hit.valid()) break;
      const glm::dvec3 prev = sf.p;
      sf = surface(hit);
      l_cam += glm::length(sf.p - prev);
      wo = -wi;
      ++k;
    }
  }

  // One discrete return: range L/2 (m) and amplitude.
  struct Return {
    double range = 0, amp = 0;
  };
  // Deterministic delta tree of the ray origin + t dir (issue 5 item 3): at every vertex the NEE
  // value of the non-delta part (as trace() computes it, with the delta weights of the branch
  // instead of sampled choices), then both delta branches up to `depth` delta events.
  void returns_tree(const glm::vec3& origin, const glm::dvec3& prev_p, const glm::dvec3& dir,
                    double l_cam, const glm::dvec3& beta, int depth, std::vector<Return>& out,
                    RayCounts& rays) const {
    ++rays.extension;
    const Hit hit = embree_.intersect(origin, glm::vec3(dir));
    if (!hit.valid()) return;
    Surface sf = surface(hit);
    const glm::dvec3 wo = -dir;
    l_cam += glm::length(sf.p - prev_p);
    orient(sf, wo);
    const Frame frame(sf.ns);
    const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));
    const double p_delta = specular_ ? (sf.mirror ? 1.0 : sf.sheet) : 0.0;
    if (p_delta < 1.0) {
      int sheets = 0;
      double r = 0;
      const double w = nee(sf, frame, frame.to_local(wo), spawn, beta, 1.0 - p_delta, rays, sheets, r);
      if (w > 0) out.push_back({0.5 * (l_cam + r), w});
    }
    if (p_delta > 0 && depth > 0) {
      for (int refl = 1; refl >= 0; --refl) {
        if (sf.mirror && !refl) continue;
        const DeltaBranch b = delta_branch(sf, wo, refl == 1);
        const glm::dvec3 w = beta * p_delta * b.weight;
        if (!(w.x + w.y + w.z > 0)) continue;
        const glm::vec3 org =
            b.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
        returns_tree(org, sf.p, b.wi, l_cam, w, depth - 1, out, rays);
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
  bool specular_ = false;  // the scene has thin transmissive sheets or perfect mirrors

 public:
  const glm::dvec3& forward() const { return forward_; }
};

// Per-pixel accumulators in double, slots kSlots: 0 direct, 1 inter_reflection, 2 specular,
// 3 bounce_2, 4 bounce_3, 5 bounce_4plus. Total = (direct + inter_reflection) + specular at the
// end; the output channel of slot i is i + 1.
constexpr int kSlots = kNumPathClassChannels - 1;
struct PixelAccum final : Integrator::Sink {
  int nf = 0, nt = 0;
  bool steady = false;
  const std::vector<double>* k = nullptr;  // 2 pi f / c per frequency
  TransientAxis axis;
  double acc[kSlots] = {};
  std::vector<std::complex<double>> ph;  // [kSlots][F]
  std::vector<double> hist;              // [kSlots][T]
  std::uint64_t out_of_range = 0;
  double out_of_range_w = 0;

  void reset() {
    std::fill(std::begin(acc), std::end(acc), 0.0);
    std::fill(ph.begin(), ph.end(), std::complex<double>(0));
    std::fill(hist.begin(), hist.end(), 0.0);
  }
  void add(Channel ch, int n, double w, double L) override {
    const int c = ch == Channel::Direct ? 0 : ch == Channel::Indirect ? 1 : 2;
    const int cb = n >= 2 ? 1 + std::min(n, 4) : -1;  // bounce slot (inter-reflection only)
    acc[c] += w;
    if (cb >= 0) acc[cb] += w;
    for (int f = 0; f < nf; ++f) {
      // phase -2 pi f L / c: for L = 2d, phi = omega 2d / c (thesis sec. 2.2.1), sign per REFERENCE.md
      const double a = -(*k)[f] * L;
      const std::complex<double> z(w * std::cos(a), w * std::sin(a));
      ph[c * nf + f] += z;
      if (cb >= 0) ph[cb * nf + f] += z;
    }
    if (nt > 0) {
      const double b = std::floor((L - axis.start_m) / axis.bin_width_m);
      if (b >= 0 && b < nt) {
        hist[c * nt + static_cast<int>(b)] += w;
        if (cb >= 0) hist[cb * nt + static_cast<int>(b)] += w;
      } else {
        ++out_of_range;
        out_of_range_w += w;
      }
    }
  }
};

}  // namespace

void validate(const RenderSettings& s) {
  if (s.width <= 0) bad("width must be > 0, got " + str(s.width));
  if (s.height <= 0) bad("height must be > 0, got " + str(s.height));
  if (s.spp <= 0) bad("spp must be > 0, got " + str(s.spp));
  if (s.threads < 0) bad("threads must be >= 0 (0 = all), got " + str(s.threads));
  if (s.max_bounces < 1) bad("max_bounces must be >= 1, got " + str(s.max_bounces));
  if (s.rr_start < 1) bad("rr_start must be >= 1, got " + str(s.rr_start));
  if (s.tile_size <= 0) bad("tile_size must be > 0, got " + str(s.tile_size));
  if (s.max_returns > 255) bad("max_returns must be <= 255, got " + str(s.max_returns));
  if (s.return_depth < 0 || s.return_depth > 16)
    bad("return_depth must be in [0, 16], got " + str(s.return_depth));
  for (std::size_t i = 0; i < s.frequencies_hz.size(); ++i) {
    const double f = s.frequencies_hz[i];
    if (!(f > 0) || !std::isfinite(f))
      bad("frequencies_hz[" + str(i) + "] must be finite and > 0, got " + str(f));
  }
  const TransientSettings& t = s.transient;
  if (std::isnan(t.start_m) || std::isinf(t.start_m))
    bad("transient.start_m must be finite (or < 0 for the default), got " + str(t.start_m));
  if (std::isnan(t.bin_width_m) || std::isinf(t.bin_width_m))
    bad("transient.bin_width_m must be finite (or <= 0 for the default), got " +
        str(t.bin_width_m));
  if (t.bins > kMaxBins)
    bad("transient.bins must be <= " + str(kMaxBins) + ", got " + str(t.bins));
  if (t.enabled) {
    const double cells = static_cast<double>(s.width) * s.height * std::max(t.bins, 1) *
                         (s.path_classes ? kNumPathClassChannels : kNumChannels);
    if (cells > 2e9) bad("transient histogram too large: width*height*bins*channels = " + str(cells));
  }
}

TransientAxis transient_axis(const scene::Bounds& b, const glm::dvec3& cam, const glm::dvec3& em,
                             const RenderSettings& s) {
  const TransientSettings& t = s.transient;
  const double lmin = point_box_distance(cam, b) + point_box_distance(em, b);
  const glm::dvec3 diag = b.hi - b.lo;
  const double lmax = point_box_farthest(cam, b) + point_box_farthest(em, b) +
                      (s.max_bounces - 1) * glm::length(diag);
  TransientAxis a;
  a.start_m = t.start_m >= 0 ? t.start_m : lmin;
  const double span = std::max(lmax - a.start_m, 0.0);
  if (t.bin_width_m > 0) {
    a.bin_width_m = t.bin_width_m;
  } else {
    const double base = kSpeedOfLight * 10e-12;  // 10 ps of path length, ~3 mm
    const int nb = t.bins > 0 ? t.bins : kMaxDefaultBins;
    a.bin_width_m = std::max(base, span / nb);
    if (t.bins > 0) a.bin_width_m = std::max(span / nb, 1e-9);
  }
  if (t.bins > 0) {
    a.bins = t.bins;
  } else {
    a.bins = std::max(1, static_cast<int>(std::ceil(span / a.bin_width_m)));
    // Guard against a float rounding pushing the farthest path into bin `bins`.
    if (a.start_m + a.bins * a.bin_width_m <= lmax) ++a.bins;
  }
  return a;
}

scene::Emitter make_camera_emitter(const scene::Camera& camera, const CameraEmitterSettings& s) {
  scene::Emitter e;
  e.type = scene::Emitter::Type::Spot;
  e.position = glm::dvec3(camera.camera_to_world * glm::dvec4(s.baseline_m, 1.0));
  e.direction = glm::normalize(glm::dmat3(camera.camera_to_world) * glm::dvec3(0, 0, -1));
  e.intensity = s.intensity_w_sr;
  e.profile = s.profile;
  e.inner_cone = 0.0;
  e.outer_cone = s.cone_half_angle;
  e.exponent = s.exponent;
  e.loc = {"camera emitter", ""};
  return e;
}

RenderResult render(const scene::Scene& scene, const scene::Camera& camera,
                    const scene::Emitter& emitter, const RenderSettings& s,
                    const ProgressFn& progress) {
  validate(s);
  const EmbreeScene embree(scene);
  return render_with(scene, embree, camera, emitter, s, progress);
}

RenderResult render_with(const scene::Scene& scene, const EmbreeScene& embree,
                         const scene::Camera& camera, const scene::Emitter& emitter,
                         const RenderSettings& s, const ProgressFn& progress) {
  validate(s);
  if (!(camera.yfov > 0 && camera.yfov < kPi))
    bad("camera yfov must be in (0, pi), got " + str(camera.yfov));
  if (!(emitter.intensity >= 0) || !std::isfinite(emitter.intensity))
    bad("emitter intensity must be finite and >= 0, got " + str(emitter.intensity));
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
    res.axis = transient_axis(bounds, integ.camera_position(), emitter.position, s);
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
    acc.nf = F;
    acc.nt = T;
    acc.k = &kf;
    acc.axis = res.axis;
    acc.ph.resize(kSlots * F);
    acc.hist.resize(kSlots * static_cast<std::size_t>(T));
    TileStats& st = tile_stats[tile];
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const std::size_t pix = static_cast<std::size_t>(y) * W + x;
        acc.reset();
        for (int n = 0; n < s.spp; ++n) {
          const SampleStream rng(s.seed, pix, static_cast<std::uint64_t>(n));
          integ.trace(x + rng.get(0), y + rng.get(1), rng, acc, st.rays);
        }
        // Store: Total = (Direct + Indirect) + Specular, all divided by spp (box filter mean).
        if (s.steady) {
          const double d = acc.acc[0] * inv_spp, i = acc.acc[1] * inv_spp, sp = acc.acc[2] * inv_spp;
          res.steady[0 * npix + pix] = static_cast<float>(d + i + sp);
          if (classes) {
            for (int c = 0; c < kSlots; ++c)
              res.steady[(c + 1) * npix + pix] = static_cast<float>(acc.acc[c] * inv_spp);
          } else {
            res.steady[1 * npix + pix] = static_cast<float>(d + sp);
            res.steady[2 * npix + pix] = static_cast<float>(i);
          }
        }
        for (int f = 0; f < F; ++f) {
          const std::complex<double> d = acc.ph[f] * inv_spp, i = acc.ph[F + f] * inv_spp,
                                     sp = acc.ph[2 * F + f] * inv_spp;
          res.phasors[(0 * F + f) * npix + pix] = std::complex<float>(d + i + sp);
          if (classes) {
            for (int c = 0; c < kSlots; ++c)
              res.phasors[((c + 1) * F + f) * npix + pix] =
                  std::complex<float>(acc.ph[c * F + f] * inv_spp);
          } else {
            res.phasors[(1 * F + f) * npix + pix] = std::complex<float>(d + sp);
            res.phasors[(2 * F + f) * npix + pix] = std::complex<float>(i);
          }
        }
        for (int b = 0; b < T; ++b) {
          const double d = acc.hist[b] * inv_spp, i = acc.hist[T + b] * inv_spp,
                       sp = acc.hist[2 * T + b] * inv_spp;
          res.transient[(0 * npix + pix) * T + b] = static_cast<float>(d + i + sp);
          if (classes) {
            for (int c = 0; c < kSlots; ++c)
              res.transient[((c + 1) * npix + pix) * T + b] =
                  static_cast<float>(acc.hist[c * T + b] * inv_spp);
          } else {
            res.transient[(1 * npix + pix) * T + b] = static_cast<float>(d + sp);
            res.transient[(2 * npix + pix) * T + b] = static_cast<float>(i);
          }
        }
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
                             glm::dvec3(1.0), s.return_depth, ret, uncounted);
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
    res.stats.transient_out_of_range += st.oor;
    res.stats.transient_out_of_range_weight += st.oor_w;
  }
  res.stats.samples = static_cast<std::uint64_t>(npix) * s.spp;
  res.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tof::render
