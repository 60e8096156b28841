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
  }
  return "unknown";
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
};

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
  }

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

  // Receives one contribution: weight w, optical path length L, channel.
  struct Sink {
    virtual void add(Channel ch, double w, double L) = 0;
  };
  struct RayCounts {
    std::uint64_t camera = 0, shadow = 0, extension = 0;
  };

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
    const glm::dvec3 epos = emitter_.position;
    for (int k = 1; k <= s_.max_bounces; ++k) {
      // Two-sided surfaces: both normals turned to the side the path arrives from.
      if (glm::dot(sf.ng, wo) < 0) sf.ng = -sf.ng;
      if (glm::dot(sf.ns, sf.ng) < 0) sf.ns = -sf.ns;
      if (glm::dot(sf.ns, wo) <= 0) sf.ns = sf.ng;  // grazing: shading normal unusable
      const Frame frame(sf.ns);
      const glm::dvec3 wo_l = frame.to_local(wo);
      const glm::vec3 spawn = offset_ray_origin(glm::vec3(sf.p), glm::vec3(sf.ng));

      // Next-event estimation: L = I(theta) f cos(theta_i) / r^2 (a point source is a delta
      // in position and can only be reached this way).
      const glm::dvec3 d = epos - sf.p;
      const double r2 = glm::dot(d, d);
      if (r2 > 0) {
        const double r = std::sqrt(r2);
        const glm::dvec3 wi = d / r;
        const double intens = glm::dot(sf.ng, wi) > 0 ? intensity(-wi) : 0.0;
        if (intens > 0) {
          const glm::dvec3 wi_l = frame.to_local(wi);
          const glm::dvec3 c = beta * bsdf_eval(sf.bsdf, wo_l, wi_l) * emitter_mean_color_ *
                               (intens * std::max(wi_l.z, 0.0) / r2);
          const double w = (c.x + c.y + c.z) / 3.0;  // ToF is monochrome: mean of rgb
          if (w > 0 && std::isfinite(w)) {
            ++rays.shadow;
            const glm::dvec3 to_e = epos - glm::dvec3(spawn);
            if (!embree_.occluded(spawn, glm::vec3(to_e), 1.0f - 1e-4f))
              sink.add(k == 1 ? Channel::Direct : Channel::Indirect, w, l_cam + r);
          }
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

 public:
  const glm::dvec3& forward() const { return forward_; }
};

// Per-pixel accumulators in double (Direct and Indirect only; Total = their sum at the end).
struct PixelAccum final : Integrator::Sink {
  int nf = 0, nt = 0;
  bool steady = false;
  const std::vector<double>* k = nullptr;  // 2 pi f / c per frequency
  TransientAxis axis;
  double acc[2] = {0, 0};
  std::vector<std::complex<double>> ph;  // [2][F]
  std::vector<double> hist;              // [2][T]
  std::uint64_t out_of_range = 0;
  double out_of_range_w = 0;

  void reset() {
    acc[0] = acc[1] = 0;
    std::fill(ph.begin(), ph.end(), std::complex<double>(0));
    std::fill(hist.begin(), hist.end(), 0.0);
  }
  void add(Channel ch, double w, double L) override {
    const int c = ch == Channel::Direct ? 0 : 1;
    acc[c] += w;
    for (int f = 0; f < nf; ++f) {
      // phase -2 pi f L / c: for L = 2d, phi = omega 2d / c (thesis sec. 2.2.1), sign per REFERENCE.md
      const double a = -(*k)[f] * L;
      ph[c * nf + f] += std::complex<double>(w * std::cos(a), w * std::sin(a));
    }
    if (nt > 0) {
      const double b = std::floor((L - axis.start_m) / axis.bin_width_m);
      if (b >= 0 && b < nt) {
        hist[c * nt + static_cast<int>(b)] += w;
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
    const double cells = static_cast<double>(s.width) * s.height * std::max(t.bins, 1) * kNumChannels;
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
  res.frequencies_hz = s.frequencies_hz;
  res.camera = camera;
  res.emitter = emitter;
  if (F > 0) res.phasors.assign(kNumChannels * F * npix, {0.0f, 0.0f});
  if (s.steady) res.steady.assign(kNumChannels * npix, 0.0f);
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
    res.transient.assign(kNumChannels * npix * T, 0.0f);
  }
  GroundTruth& gt = res.gt;
  gt.distance.assign(npix, 0.0f);
  gt.depth.assign(npix, 0.0f);
  gt.range.assign(npix, 0.0f);
  gt.normal.assign(3 * npix, 0.0f);
  gt.base_color.assign(3 * npix, 0.0f);
  gt.object_id.assign(npix, -1);
  gt.material_id.assign(npix, -1);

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
    acc.ph.resize(2 * F);
    acc.hist.resize(2 * static_cast<std::size_t>(T));
    TileStats& st = tile_stats[tile];
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const std::size_t pix = static_cast<std::size_t>(y) * W + x;
        acc.reset();
        for (int n = 0; n < s.spp; ++n) {
          const SampleStream rng(s.seed, pix, static_cast<std::uint64_t>(n));
          integ.trace(x + rng.get(0), y + rng.get(1), rng, acc, st.rays);
        }
        // Store: Total = Direct + Indirect, all divided by spp (box filter mean).
        if (s.steady) {
          const double d = acc.acc[0] * inv_spp, i = acc.acc[1] * inv_spp;
          res.steady[0 * npix + pix] = static_cast<float>(d + i);
          res.steady[1 * npix + pix] = static_cast<float>(d);
          res.steady[2 * npix + pix] = static_cast<float>(i);
        }
        for (int f = 0; f < F; ++f) {
          const std::complex<double> d = acc.ph[f] * inv_spp, i = acc.ph[F + f] * inv_spp;
          res.phasors[(0 * F + f) * npix + pix] = std::complex<float>(d + i);
          res.phasors[(1 * F + f) * npix + pix] = std::complex<float>(d);
          res.phasors[(2 * F + f) * npix + pix] = std::complex<float>(i);
        }
        for (int b = 0; b < T; ++b) {
          const double d = acc.hist[b] * inv_spp, i = acc.hist[T + b] * inv_spp;
          res.transient[(0 * npix + pix) * T + b] = static_cast<float>(d + i);
          res.transient[(1 * npix + pix) * T + b] = static_cast<float>(d);
          res.transient[(2 * npix + pix) * T + b] = static_cast<float>(i);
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
    res.stats.transient_out_of_range += st.oor;
    res.stats.transient_out_of_range_weight += st.oor_w;
  }
  res.stats.samples = static_cast<std::uint64_t>(npix) * s.spp;
  res.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tof::render
