#include "sim/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tof::scene {

glm::vec4 Texture::sample(glm::vec2 uv) const {
  if (width <= 0 || height <= 0) return glm::vec4(1.0f);
  // Texel centres at (i + 0.5) / width; REPEAT wrap on both axes.
  const float x = uv.x * static_cast<float>(width) - 0.5f;
  const float y = uv.y * static_cast<float>(height) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float tx = x - fx, ty = y - fy;
  auto wrap = [](long i, int n) { long m = i % n; return static_cast<int>(m < 0 ? m + n : m); };
  const long ix = static_cast<long>(fx), iy = static_cast<long>(fy);
  const int x0 = wrap(ix, width), x1 = wrap(ix + 1, width);
  const int y0 = wrap(iy, height), y1 = wrap(iy + 1, height);
  auto at = [&](int px, int py) {
    const float* p = &rgba[(static_cast<size_t>(py) * width + px) * 4];
    return glm::vec4(p[0], p[1], p[2], p[3]);
  };
  return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x1, y0)) +
         ty * ((1 - tx) * at(x0, y1) + tx * at(x1, y1));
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
