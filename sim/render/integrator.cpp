#include "sim/render/integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/render/fluorescence.h"
#include "tof/conventions.h"

namespace tof::render {

namespace {

// Russian roulette: survive with probability q = min(1, max rgb of beta), then beta / q.
bool roulette(glm::dvec3& beta, double u) {
  const double q = std::min(1.0, std::max({beta.x, beta.y, beta.z}));
  if (!(u < q)) return false;
  beta /= q;
  return true;
}

}  // namespace

// The state of one camera path between the steps of trace().
struct Integrator::PathState {
  Hit hit;                        // the hit ending the current segment
  glm::dvec3 pos{0.0}, dir{0.0};  // start of the current segment, its direction
  int cur = -1;                   // medium of the current segment (-1 = air)
  double l_cam = 0;               // optical length |x_k -> ... -> camera|
  glm::dvec3 beta{1.0};
  bool delta_path = false;   // a delta event on the camera path so far
  bool medium_path = false;  // a medium scattering event so far
  FluorTrace fl;             // fluorescent events so far
  int ndelta = 0;            // consecutive delta events
  int vertex = 0;            // surface vertices so far (slot of the per-vertex dimensions)
  int mevent = 0;            // medium scattering events so far
  int k = 1;                 // index of the current non-delta scattering event
  Channel classify(int n, bool delta) const { return path_class(n, delta, medium_path, fl.count > 0); }
  const FluorTrace* fluor() const { return fl.count ? &fl : nullptr; }
};

Integrator::Integrator(const scene::Scene& scene, const EmbreeScene& embree, const scene::Camera& camera,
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
  media_ = build_media(scene);
  features_ = scene_features(scene, media_, s);
}

inline double Integrator::intensity(const glm::dvec3& d) const {
  const scene::Emitter& e = emitter_;
  if (e.type == scene::Emitter::Type::Point) return e.intensity;
  const double c = glm::dot(d, emitter_dir_);
  const double cos_outer = std::cos(e.outer_cone);
  if (c < cos_outer) return 0.0;
  switch (e.profile) {
    case scene::Emitter::Profile::Uniform: return e.intensity;
    case scene::Emitter::Profile::KhrSpot: {
      // KHR_lights_punctual: t = clamp((cos - cos_outer) / (cos_inner - cos_outer)), I t^2.
      const double scale = 1.0 / std::max(kMinSpotConeCosSpan, std::cos(e.inner_cone) - cos_outer);
      const double t = std::clamp((c - cos_outer) * scale, 0.0, 1.0);
      return e.intensity * t * t;
    }
    case scene::Emitter::Profile::CosinePower: return c > 0 ? e.intensity * std::pow(c, e.exponent) : 0.0;
  }
  return 0.0;
}

// Transmittance (rgb) of the straight segment from `origin` (float spawn point of `from`,
// inside medium `cur`, -1 = air) to the emitter: 0 when an opaque surface blocks it, else the
// product over the interfaces crossed of SpecularLobe::straight_transmittance, times the
// Beer-Lambert transmittance of every segment inside a medium. Refraction is ignored (straight
// line: docs/rendering.md, "NEE through solids", measured bias). `extra_m` receives
// sum (n - 1) l over the segments inside media (optical path minus geometric). Only called in
// scenes with delta materials.
inline glm::dvec3 Integrator::shadow_transmittance(glm::vec3 origin, glm::dvec3 from, int cur, RayCounts& rays,
                                                   int& crossings, double& extra_m) const {
  glm::dvec3 T(1.0);
  extra_m = 0;
  for (int i = 0; i < kMaxShadowSheets; ++i) {
    const glm::dvec3 to_e = emitter_.position - glm::dvec3(origin);
    const Hit h = embree_.intersect(origin, glm::vec3(to_e), 0.0f, kShadowRayEnd);
    if (!h.valid()) {
      if (cur >= 0) {
        const double seg = glm::length(emitter_.position - from);
        T *= media_.media[cur].transmittance(seg);
        extra_m += (media_.media[cur].ior - 1.0) * seg;
      }
      return T;
    }
    const Surface sf = surface(h);
    const SpecularLobe& sp = sf.bsdf.specular;
    if (!(sp.shadow_weight() > 0)) return glm::dvec3(0.0);
    if (cur >= 0) {
      const double seg = glm::length(sf.p - from);
      T *= media_.media[cur].transmittance(seg);
      extra_m += (media_.media[cur].ior - 1.0) * seg;
    }
    const glm::dvec3 dir = glm::normalize(to_e);
    const double cos_i = std::abs(glm::dot(dir, sf.ns));
    const double n_cur = medium_ior(cur);
    T *= sp.straight_transmittance(cos_i, cur, n_cur);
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

Nee Integrator::nee(const Surface& sf, const Frame& frame, const glm::dvec3& wo_l, const glm::vec3& spawn, int cur,
                    const glm::dvec3& beta, double scale, RayCounts& rays) const {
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
  // Emitter behind the surface: only a transmitting surface passes it on.
  const bool through = !(glm::dot(sf.ng, wi) > 0);
  if (through && !sf.bsdf.transmits()) return out;
  const double intens = intensity(-wi);
  if (!(intens > 0)) return out;
  const glm::dvec3 wi_l = frame.to_local(wi);
  const double geo = intens * (through ? std::max(-wi_l.z, 0.0) : std::max(wi_l.z, 0.0)) / r2;
  int cur_shadow = cur;  // medium the shadow ray starts in
  glm::dvec3 c = beta * sf.bsdf.eval(wo_l, wi_l, through, cur, medium_ior(cur), cur_shadow) * emitter_mean_color_ * geo;
  const glm::vec3 org = through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
  if (features_.specular) c *= scale;
  double w = mean3(c);  // ToF is monochrome: mean of rgb
  glm::dvec3 cf(0.0);
  const double f_fl = sf.bsdf.fluorescent_eval(wo_l, wi_l, through, scale);
  if (f_fl > 0) {
    cf = beta * emitter_mean_color_ * geo * f_fl;
    cf *= sf.bsdf.fluorescent_share();
  }
  if (!((w > 0 && std::isfinite(w)) || mean3(cf) > 0)) return out;
  ++rays.shadow;
  if (!features_.specular) {
    const glm::dvec3 to_e = epos - glm::dvec3(org);
    if (embree_.occluded(org, glm::vec3(to_e), kShadowRayEnd)) return out;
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

// NEE at a scattering point p inside medium `cur` for a path travelling along `dir`: beta *
// phase(dir . wi) * I / r^2 * transmittance to the emitter (straight line).
inline Nee Integrator::nee_medium(const glm::dvec3& p, const glm::dvec3& dir, int cur, const glm::dvec3& beta,
                                  RayCounts& rays) const {
  Nee out;
  const glm::dvec3 d = emitter_.position - p;
  const double r2 = glm::dot(d, d);
  if (!(r2 > 0)) return out;
  const double r = std::sqrt(r2);
  const glm::dvec3 wi = d / r;
  const double intens = intensity(-wi);
  if (!(intens > 0)) return out;
  const glm::dvec3 c = beta * emitter_mean_color_ * (intens * hg_phase(glm::dot(dir, wi), media_.media[cur].g) / r2);
  if (!(mean3(c) > 0)) return out;
  ++rays.shadow;
  double extra = 0;
  const glm::dvec3 T = shadow_transmittance(glm::vec3(p), p, cur, rays, out.crossings, extra);
  out.r = r + extra;
  const double w = mean3(c * T);
  out.w = w > 0 && std::isfinite(w) ? w : 0.0;
  return out;
}

// The segment from st.pos along st.dir to the hit (at distance seg), inside medium st.cur:
// free flight (scattering media: a scattering event with NEE, then a phase-function sample),
// Beer-Lambert absorption, optical length n l. Surface: the path reached the surface.
inline Integrator::Step Integrator::medium_step(PathState& st, const Surface& sf, double seg, const Sampler& sampler,
                                                ContributionSink& sink, RayCounts& rays) const {
  if (st.cur < 0) {
    if (!st.hit.valid()) return Step::End;
    st.l_cam += seg;
    return Step::Surface;
  }
  const Medium& M = media_.media[st.cur];
  if (features_.scattering && M.scatters()) {
    const std::uint64_t ev = static_cast<std::uint64_t>(st.mevent);
    const double t = M.sample_distance(sampler.get_1d(DimBlock::Medium, ev, dims::kDistance));
    if (t < seg) {
      // Scattering event at pos + t dir (Medium::scattering_weight).
      ++st.mevent;
      ++rays.medium;
      st.pos += t * st.dir;
      st.l_cam += M.ior * t;
      st.beta *= M.scattering_weight(t);
      st.medium_path = true;
      st.ndelta = 0;
      const Nee ne = nee_medium(st.pos, st.dir, st.cur, st.beta, rays);
      if (ne.w > 0) sink.add(st.classify(st.k, true), st.k, ne.w, st.l_cam + ne.r, st.fluor());
      if (st.k == s_.max_bounces) return Step::End;
      if (st.k >= s_.rr_start && !roulette(st.beta, sampler.get_1d(DimBlock::Medium, ev, dims::kMediumRoulette)))
        return Step::End;
      const glm::dvec2 u = sampler.get_2d(DimBlock::Medium, ev, dims::kPhase1);
      st.dir = hg_sample(st.dir, M.g, u.x, u.y);
      ++st.k;
      ++rays.extension;
      st.hit = embree_.intersect(glm::vec3(st.pos), glm::vec3(st.dir));
      return Step::Continue;
    }
  }
  if (!st.hit.valid()) return Step::End;
  // Survived the free flight (probability exp(-sigma_t l) = its transmittance): only the
  // rgb absorption of KHR_materials_volume remains.
  st.beta *= M.rgb_transmittance(seg);
  st.l_cam += M.ior * seg;
  return Step::Surface;
}

// Next-event estimation on the non-delta part (weight 1 - p_delta) of the oriented surface,
// and the fluorescent re-emission of the vertex with its delay sampled for the histogram.
inline void Integrator::surface_nee(PathState& st, const Surface& sf, const Frame& frame, const glm::dvec3& wo_l,
                                    const glm::vec3& spawn, double p_delta, const Sampler& sampler,
                                    ContributionSink& sink, RayCounts& rays) const {
  const Nee ne = nee(sf, frame, wo_l, spawn, st.cur, st.beta, 1.0 - p_delta, rays);
  if (ne.w > 0) sink.add(st.classify(st.k, st.delta_path || ne.crossings > 0), st.k, ne.w, st.l_cam + ne.r, st.fluor());
  if (ne.w_fl > 0 && !st.fl.full()) {
    FluorTrace f2 = st.fl;
    add_fluorescent_event(f2, sf.bsdf.fluor.tau,
                          sampler.get_1d(DimBlock::Fluorescence, static_cast<std::uint64_t>(st.vertex), dims::kDelay));
    ++rays.fluor;
    sink.add(Channel::Fluorescence, st.k, ne.w_fl, st.l_cam + ne.r, &f2);
  }
}

// Delta event, chosen with probability p_delta, then reflect / transmit (SurfaceBsdf::
// sample_delta). Continue: the path follows the delta branch (k unchanged); Surface: the delta
// part was not chosen (or there is none), the vertex scatters.
inline Integrator::Step Integrator::delta_step(PathState& st, const Surface& sf, const glm::vec3& spawn, double p_delta,
                                               const Sampler& sampler, RayCounts& rays) const {
  const VertexSampler u(sampler, st.k, st.vertex);
  ++st.vertex;
  if (!(p_delta > 0)) return Step::Surface;
  if (!(p_delta >= 1.0 || u.vertex(DimBlock::Delta, dims::kDeltaChoice) < p_delta)) return Step::Surface;
  if (++st.ndelta > kMaxDeltaEvents) return Step::End;
  const DeltaBranch b = sf.bsdf.sample_delta(-st.dir, sf.ns, sf.ng, u, st.cur, medium_ior(st.cur));
  if (!(b.weight.x + b.weight.y + b.weight.z > 0)) return Step::End;
  st.beta *= b.weight;
  st.delta_path = true;
  ++rays.delta;
  ++rays.extension;
  const glm::vec3 org = b.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
  st.cur = b.medium_after;
  st.dir = b.wi;
  st.hit = embree_.intersect(org, glm::vec3(b.wi));
  return Step::Continue;
}

// Extends the path by sampling the non-delta part of the BSDF, then Russian roulette. False:
// the path ends.
inline bool Integrator::scatter_step(PathState& st, const Surface& sf, const Frame& frame, const glm::dvec3& wo_l,
                                     const glm::vec3& spawn, const Sampler& sampler, RayCounts& rays) const {
  const VertexSampler u(sampler, st.k, st.vertex - 1);
  const ScatterSample s = sf.bsdf.sample(wo_l, frame, sf.ng, u, st.cur, medium_ior(st.cur), !st.fl.full());
  if (!s.valid) return false;
  st.beta *= s.weight;
  if (s.fluorescent) {
    add_fluorescent_event(st.fl, sf.bsdf.fluor.tau, u.vertex(DimBlock::Fluorescence, dims::kDelay));
    ++rays.fluor;
  }
  if (st.k >= s_.rr_start && !roulette(st.beta, u.bounce(dims::kRoulette))) return false;
  ++rays.extension;
  st.ndelta = 0;
  st.dir = s.wi;
  st.cur = s.medium_after;
  const glm::vec3 org = s.through ? offset_ray_origin(glm::vec3(sf.p), glm::vec3(-sf.ng)) : spawn;
  st.hit = embree_.intersect(org, glm::vec3(s.wi));
  ++st.k;
  return true;
}

void Integrator::trace(double x, double y, const Sampler& sampler, ContributionSink& sink, RayCounts& rays) const {
  PathState st;
  const glm::dvec3 dir0 = camera_dir(x, y);
  ++rays.camera;
  st.hit = embree_.intersect(glm::vec3(cam_pos_), glm::vec3(dir0));
  st.pos = cam_pos_;
  st.dir = dir0;
  while (true) {
    Surface sf = st.hit.valid() ? surface(st.hit) : Surface{};
    const double seg = st.hit.valid() ? glm::length(sf.p - st.pos) : std::numeric_limits<double>::infinity();
    const Step m = medium_step(st, sf, seg, sampler, sink, rays);
    if (m == Step::End) break;
    if (m == Step::Continue) continue;
    orient(sf, -st.dir);
    const Frame frame(sf.ns);
    const glm::dvec3 wo_l = frame.to_local(-st.dir);
    const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));
    const double p_delta = features_.specular ? sf.bsdf.delta_probability() : 0.0;
    st.pos = sf.p;
    if (p_delta < 1.0) surface_nee(st, sf, frame, wo_l, spawn, p_delta, sampler, sink, rays);
    const Step d = delta_step(st, sf, spawn, p_delta, sampler, rays);
    if (d == Step::End) break;
    if (d == Step::Continue) continue;
    if (st.k == s_.max_bounces) break;
    if (!scatter_step(st, sf, frame, wo_l, spawn, sampler, rays)) break;
  }
}

}  // namespace tof::render
