#include "tools/app/cli_options.h"

#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/render/render.h"

namespace tof::app {

glm::dvec3 parse_vec3(const std::vector<double>& v, const char* option) {
  if (v.size() != 3) throw std::invalid_argument(std::string(option) + ": expected X,Y,Z");
  return {v[0], v[1], v[2]};
}

void add_rig_options(CLI::App* sub, RigOptions& o) {
  sub->add_option("--rig", o.rig, "Sensor rig JSON (scenes/rigs/*.json)")->check(CLI::ExistingFile);
  sub->add_option("--width", o.width, "Image width in pixels (overrides the rig)");
  sub->add_option("--height", o.height, "Image height in pixels (overrides the rig)");
  sub->add_option("--spp", o.spp, "Samples per pixel (overrides the rig)");
  sub->add_option("--sampler", o.sampler,
                  "Random numbers of the path tracer: sobol (Owen-scrambled, the default) or independent "
                  "(overrides the rig; docs/rendering.md)")
      ->check(CLI::IsMember({"sobol", "independent"}));
  sub->add_option("--seed", o.seed_text,
                  "Random seed in [0, 2^64 - 1]; the same seed gives the same outputs for any --threads");
  sub->add_option("--threads", o.threads, "Worker threads (0 = all cores)");
}

void check_range(const std::optional<int>& v, const char* option, long long lo, long long hi) {
  if (v && (*v < lo || *v > hi))
    throw std::invalid_argument(std::string(option) + ": expected an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(*v));
}

Rig rig_with_overrides(const RigOptions& o) {
  check_range(o.width, "--width", 1, 16384);
  check_range(o.height, "--height", 1, 16384);
  check_range(o.spp, "--spp", 1, render::kMaxSpp);
  check_range(o.threads, "--threads", 0, 4096);
  o.seed();  // refuses an out-of-range --seed before any work
  Rig rig = o.rig.empty() ? Rig{} : camera::load_rig(o.rig);
  if (o.width) rig.width = *o.width;
  if (o.height) rig.height = *o.height;
  if (o.spp) rig.render.spp = *o.spp;
  if (!o.sampler.empty())
    rig.render.sampler = o.sampler == "sobol" ? render::RenderSampler::Sobol : render::RenderSampler::Independent;
  return rig;
}

}  // namespace tof::app
