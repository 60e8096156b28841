#include "sim/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tof::scene {

glm::vec4 Texture::sample(glm::vec2 uv) const {
  if (width <= 0 || height <= 0) return glm::vec4(1.0f);
  // Texel centres at (i + 0.5) / width; REPEAT wrap on both axes.
  // In double, and the integer texel reduced modulo the size before any conversion, so that
  // no finite uv can overflow an integer (the loader bounds |uv| by kMaxTexcoord anyway).
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return glm::vec4(1.0f);
  const double x = static_cast<double>(uv.x) * width - 0.5;
  const double y = static_cast<double>(uv.y) * height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float tx = static_cast<float>(x - fx), ty = static_cast<float>(y - fy);
  auto wrap = [](double i, int n) {
    const double m = std::fmod(i, static_cast<double>(n));  // exact, in (-n, n)
    const int k = static_cast<int>(m);
    return k < 0 ? k + n : k;
  };
  const int x0 = wrap(fx, width), x1 = (x0 + 1) % width;
  const int y0 = wrap(fy, height), y1 = (y0 + 1) % height;
  auto at = [&](int px, int py) {
    const float* p = &rgba[(static_cast<size_t>(py) * width + px) * 4];
    return glm::vec4(p[0], p[1], p[2], p[3]);
  };
  return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x1, y0)) + ty * ((1 - tx) * at(x0, y1) + tx * at(x1, y1));
}

void compute_bounds(Scene& scene) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  glm::dvec3 lo(inf), hi(-inf);
  for (const Mesh& m : scene.meshes)
    for (const glm::vec3& p : m.positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
  if (lo.x > hi.x) lo = hi = glm::dvec3(0.0);
  scene.bounds = {lo, hi};
}

}  // namespace tof::scene
