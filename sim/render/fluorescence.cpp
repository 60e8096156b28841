#include "sim/render/fluorescence.h"

#include <algorithm>
#include <stdexcept>

#include "sim/render/lobes.h"
#include "sim/render/render_detail.h"

namespace tof::render {

BsdfSample FluorescentLobe::sample(const glm::dvec3& wo, double u1, double u2) const {
  BsdfSample s;
  if (wo.z <= 0) return s;
  s.wi = sample_cosine_hemisphere(u1, u2);
  s.pdf = pdf_cosine_hemisphere(s.wi);
  s.weight = glm::dvec3(albedo);
  s.valid = true;
  return s;
}

FluorescentLobe fluorescent_lobe(const scene::Material& m, const glm::dvec3& base) {
  FluorescentLobe l;
  if (!m.fluorescence) return l;
  l.albedo = m.fluorescence->quantum_yield * std::clamp(1.0 - mean3(base), 0.0, 1.0);
  l.tau = m.fluorescence->lifetime_s;
  return l;
}

void check_fluorescence(const scene::Scene& scene) {
  for (const scene::Material& m : scene.materials)
    if (m.fluorescence &&
        !(m.fluorescence->lifetime_s >= scene::kMinLifetime && m.fluorescence->lifetime_s <= scene::kMaxLifetime))
      throw std::invalid_argument(m.loc.str() + ": fluorescence lifetime must be in [1e-15, 1] s, got " +
                                  str(m.fluorescence->lifetime_s));
}

double max_fluorescence_lifetime(const scene::Scene& scene) {
  double tau_max = 0;
  for (const scene::Material& m : scene.materials)
    if (m.fluorescence) tau_max = std::max(tau_max, m.fluorescence->lifetime_s);
  return tau_max;
}

}  // namespace tof::render
