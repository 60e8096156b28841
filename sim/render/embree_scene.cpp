// Embree 3 behind one file pair: device + scene with RAII, errors turned
// into exceptions, closest-hit and occlusion queries, robust ray offsets.
#include "sim/render/embree_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace tof::render {

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error";
}

// Throws unless Embree can take the ray (its ray.valid() assertion aborts the process).
void check_ray(const glm::vec3& origin, const glm::vec3& dir, float tnear, float tfar) {
  bool ok = !std::isnan(tnear) && !std::isnan(tfar);
  for (int a = 0; a < 3; ++a)
    ok = ok && std::abs(origin[a]) <= kMaxRayCoordinate && std::abs(dir[a]) <= kMaxRayCoordinate;
  if (!ok) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "embree: ray outside the supported range (origin %g %g %g, direction %g %g %g, "
                  "t in [%g, %g]; |components| <= %g)",
                  origin.x, origin.y, origin.z, dir.x, dir.y, dir.z, tnear, tfar, kMaxRayCoordinate);
    throw std::runtime_error(buf);
  }
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Our own copies of the geometry, shared with Embree (rtcSetSharedGeometryBuffer); the
  // vertex arrays carry one padding element because Embree may read 16 bytes per vertex.
  std::vector<std::vector<float>> vertices;         // per mesh, 3 floats per vertex (+pad)
  std::vector<std::vector<std::uint32_t>> indices;  // per mesh, 3 per triangle
  // First error reported by the device error callback, checked after every build call.
  std::mutex mutex;
  std::string error;

  static void on_error(void* user, RTCError code, const char* str) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->mutex);
    if (self->error.empty()) self->error = std::string("embree: ") + error_name(code) + ": " + (str ? str : "");
  }
  // Throws the recorded error, if any. Called on the building thread only.
  void check(const char* what) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error.empty()) throw std::runtime_error(error + " (during " + what + ")");
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

EmbreeScene::EmbreeScene(const scene::Scene& s) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.device = rtcNewDevice(nullptr);
  if (!m.device)
    throw std::runtime_error(std::string("embree: cannot create device: ") + error_name(rtcGetDeviceError(nullptr)));
  // Registered first thing, so that every later error is caught.
  rtcSetDeviceErrorFunction(m.device, &Impl::on_error, &m);

  m.scene = rtcNewScene(m.device);
  m.check("rtcNewScene");
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);

  m.vertices.resize(s.meshes.size());
  m.indices.resize(s.meshes.size());
  for (std::size_t i = 0; i < s.meshes.size(); ++i) {
    const scene::Mesh& mesh = s.meshes[i];
    if (mesh.triangles.empty() || mesh.positions.empty()) continue;  // id i stays unused
    std::vector<float>& vb = m.vertices[i];
    vb.resize(mesh.positions.size() * 3 + 4, 0.0f);
    for (std::size_t k = 0; k < mesh.positions.size(); ++k) {
      const glm::vec3& p = mesh.positions[k];
      if (!(std::abs(p.x) <= scene::kMaxCoordinate && std::abs(p.y) <= scene::kMaxCoordinate &&
            std::abs(p.z) <= scene::kMaxCoordinate))
        throw std::runtime_error("embree: mesh " + std::to_string(i) + " (" + mesh.loc.str() + ") has vertex " +
                                 std::to_string(k) + " non-finite or outside |coordinate| <= 1e7 m (docs/scenes.md)");
      vb[3 * k] = p.x;
      vb[3 * k + 1] = p.y;
      vb[3 * k + 2] = p.z;
    }
    std::vector<std::uint32_t>& ib = m.indices[i];
    ib.resize(mesh.triangles.size() * 3);
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
      const glm::uvec3& t = mesh.triangles[k];
      if (t.x >= mesh.positions.size() || t.y >= mesh.positions.size() || t.z >= mesh.positions.size())
        throw std::runtime_error("embree: mesh " + std::to_string(i) + " (" + mesh.loc.str() +
                                 ") has a vertex index out of range");
      ib[3 * k] = t.x;
      ib[3 * k + 1] = t.y;
      ib[3 * k + 2] = t.z;
    }
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    m.check("rtcNewGeometry");
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vb.data(), 0, 3 * sizeof(float),
                               mesh.positions.size());
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, ib.data(), 0,
                               3 * sizeof(std::uint32_t), mesh.triangles.size());
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(m.scene, geom, static_cast<unsigned>(i));
    rtcReleaseGeometry(geom);
    m.check("geometry setup");
  }
  rtcCommitScene(m.scene);
  m.check("rtcCommitScene");
}

EmbreeScene::~EmbreeScene() = default;

Hit EmbreeScene::intersect(const glm::vec3& origin, const glm::vec3& dir, float tnear, float tfar) const {
  tfar = std::min(tfar, kMaxRayLength);
  check_ray(origin, dir, tnear, tfar);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = origin.x;
  rh.ray.org_y = origin.y;
  rh.ray.org_z = origin.z;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.mesh = static_cast<int>(rh.hit.geomID);
  h.prim = static_cast<int>(rh.hit.primID);
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  // The counter-clockwise normal from our own copy of the vertices, so that its orientation
  // does not depend on Embree's internal edge convention.
  const std::uint32_t* tri = &impl_->indices[h.mesh][3 * static_cast<std::size_t>(h.prim)];
  const float* vb = impl_->vertices[h.mesh].data();
  const glm::vec3 p0(vb[3 * tri[0]], vb[3 * tri[0] + 1], vb[3 * tri[0] + 2]);
  const glm::vec3 p1(vb[3 * tri[1]], vb[3 * tri[1] + 1], vb[3 * tri[1] + 2]);
  const glm::vec3 p2(vb[3 * tri[2]], vb[3 * tri[2] + 1], vb[3 * tri[2] + 2]);
  const glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
  const float len = glm::length(n);
  h.ng = len > 0.0f ? n / len : glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  if (!(len > 0.0f)) h.ng = glm::normalize(h.ng);
  return h;
}

bool EmbreeScene::occluded(const glm::vec3& origin, const glm::vec3& dir, float tmax) const {
  tmax = std::min(tmax, kMaxRayLength);
  check_ray(origin, dir, 0.0f, tmax);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  ray.org_x = origin.x;
  ray.org_y = origin.y;
  ray.org_z = origin.z;
  ray.dir_x = dir.x;
  ray.dir_y = dir.y;
  ray.dir_z = dir.z;
  ray.tnear = 0.0f;
  ray.tfar = tmax;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &ray);
  return ray.tfar == -std::numeric_limits<float>::infinity();
}

glm::vec3 offset_ray_origin(const glm::vec3& p, const glm::vec3& n) {
  // Ray Tracing Gems, ch. 6 "A Fast and Robust Method for Avoiding Self-Intersection".
  constexpr float kOrigin = 1.0f / 32.0f;
  constexpr float kFloatScale = 1.0f / 65536.0f;
  constexpr float kIntScale = 256.0f;
  glm::vec3 out;
  for (int a = 0; a < 3; ++a) {
    const int of = static_cast<int>(kIntScale * n[a]);
    const int bits = std::bit_cast<int>(p[a]);
    const float pi = std::bit_cast<float>(bits + (p[a] < 0.0f ? -of : of));
    out[a] = std::fabs(p[a]) < kOrigin ? p[a] + kFloatScale * n[a] : pi;
  }
  return out;
}

}  // namespace tof::render
