#include "test_scenes.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <utility>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

namespace tof::render::test {

int add_material(scene::Scene& s, glm::vec3 base, float metallic, float roughness) {
  scene::Material m;
  m.base_color = base;
  m.metallic = metallic;
  m.roughness = roughness;
  s.materials.push_back(m);
  return static_cast<int>(s.materials.size()) - 1;
}

void add_quad(scene::Scene& s, glm::vec3 c, glm::vec3 a, glm::vec3 b, int material) {
  scene::Mesh m;
  m.positions = {c, c + a, c + a + b, c + b};
  const glm::vec3 n = glm::normalize(glm::cross(a, b));
  m.normals = {n, n, n, n};
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.material = material;
  m.object_id = static_cast<int>(s.meshes.size());
  s.meshes.push_back(m);
  scene::compute_bounds(s);
}

void add_box(scene::Scene& s, glm::vec3 lo, glm::vec3 hi, int material) {
  scene::Mesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Faces as quads (a, b, c, d) counter-clockwise seen from outside.
  const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : q) {
    m.triangles.push_back(glm::uvec3(f[0], f[1], f[2]));
    m.triangles.push_back(glm::uvec3(f[0], f[2], f[3]));
  }
  m.material = material;
  m.object_id = static_cast<int>(s.meshes.size());
  s.meshes.push_back(m);
  scene::compute_bounds(s);
}

void add_inward_icosphere(scene::Scene& s, glm::vec3 centre, float r, int levels, int material) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<glm::uvec3> f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<unsigned, unsigned>, unsigned> mid;
    auto midpoint = [&](unsigned a, unsigned b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      const unsigned i = static_cast<unsigned>(v.size() - 1);
      mid[key] = i;
      return i;
    };
    std::vector<glm::uvec3> nf;
    for (const auto& tri : f) {
      const unsigned a = midpoint(tri.x, tri.y), b = midpoint(tri.y, tri.z), c = midpoint(tri.z, tri.x);
      nf.push_back({tri.x, a, c});
      nf.push_back({tri.y, b, a});
      nf.push_back({tri.z, c, b});
      nf.push_back({a, b, c});
    }
    f = std::move(nf);
  }
  scene::Mesh m;
  for (const auto& p : v) {
    m.positions.push_back(centre + r * p);
    m.normals.push_back(-p);  // inward
  }
  for (const auto& tri : f) m.triangles.push_back({tri.x, tri.z, tri.y});  // flip winding
  m.material = material;
  m.object_id = static_cast<int>(s.meshes.size());
  s.meshes.push_back(m);
  scene::compute_bounds(s);
}

scene::Camera look_at(glm::dvec3 eye, glm::dvec3 target, double yfov) {
  scene::Camera c;
  c.camera_to_world = glm::inverse(glm::lookAt(eye, target, glm::dvec3(0, 1, 0)));
  c.yfov = yfov;
  return c;
}

scene::Emitter point_emitter(glm::dvec3 p, double intensity) {
  scene::Emitter e;
  e.type = scene::Emitter::Type::Point;
  e.position = p;
  e.intensity = intensity;
  return e;
}

double mesh_area(const scene::Mesh& m) {
  double a = 0;
  for (const auto& t : m.triangles)
    a += 0.5 * glm::length(glm::cross(glm::dvec3(m.positions[t.y] - m.positions[t.x]),
                                      glm::dvec3(m.positions[t.z] - m.positions[t.x])));
  return a;
}

void expect_channels_partition(const RenderResult& a, int transient_stride) {
  const std::size_t npix = static_cast<std::size_t>(a.width) * a.height, F = a.frequencies_hz.size();
  const std::size_t T = a.transient.empty() ? 0 : static_cast<std::size_t>(a.axis.bins);
  const std::vector<float> transient = a.transient.dense();
  const int parts[5] = {1, 2, 3, 7, 8};  // direct, inter_reflection, specular, subsurface, fluorescence
  for (std::size_t p = 0; p < npix; ++p) {
    const double tol = 1e-6 * a.steady[p] + 1e-30;
    double sum = 0;
    for (int c : parts) sum += a.steady[c * npix + p];
    EXPECT_NEAR(a.steady[p], sum, tol) << "pixel " << p;
    EXPECT_NEAR(a.steady[2 * npix + p], a.steady[4 * npix + p] + a.steady[5 * npix + p] + a.steady[6 * npix + p], tol);
    for (std::size_t f = 0; f < F && !a.phasors.empty(); ++f) {
      std::complex<double> z = 0;
      for (int c : parts) z += std::complex<double>(a.phasors[(c * F + f) * npix + p]);
      EXPECT_LT(std::abs(std::complex<double>(a.phasors[f * npix + p]) - z), tol) << "pixel " << p << " f " << f;
    }
    for (std::size_t t = 0; t < T; t += static_cast<std::size_t>(transient_stride)) {
      double h = 0;
      for (int c : parts) h += transient[(c * npix + p) * T + t];
      EXPECT_NEAR(transient[p * T + t], h, tol) << "pixel " << p << " bin " << t;
    }
  }
}

RenderResult render_thread_invariant(const scene::Scene& sc, const scene::Camera& cam, const scene::Emitter& em,
                                     RenderSettings s) {
  s.threads = 1;
  s.tile_size = 8;
  RenderResult a = render(sc, cam, em, s);
  s.threads = 2;
  s.tile_size = 3;
  const RenderResult b = render(sc, cam, em, s);
  EXPECT_EQ(a.steady, b.steady);
  EXPECT_EQ(a.phasors, b.phasors);
  EXPECT_EQ(a.transient, b.transient);
  EXPECT_EQ(a.gt.returns, b.gt.returns);
  EXPECT_EQ(a.stats.specular_events, b.stats.specular_events);
  EXPECT_EQ(a.stats.sheet_shadow_hits, b.stats.sheet_shadow_hits);
  EXPECT_EQ(a.stats.medium_events, b.stats.medium_events);
  EXPECT_EQ(a.stats.fluorescence_events, b.stats.fluorescence_events);
  return a;
}

}  // namespace tof::render::test
